//! Hardening under abuse (issue 13), through the real router: bounded metrics, problem bodies
//! everywhere, CORS, request ids, security headers, CSV formula injection, memory bounds.

use crate::support::http::*;
use axum::body::Body;
use axum::http::{Request, StatusCode};

// ---------------------------------------------------------------------------------------------
// Bounded metrics
// ---------------------------------------------------------------------------------------------

#[tokio::test]
async fn metrics_record_unknown_methods_as_other() {
    let app = app();
    for i in 0..50 {
        let m = format!("RANDOM{i}XYZ");
        let a = send(
            &app,
            Request::builder()
                .method(m.as_str())
                .uri(format!("/nowhere/{i}"))
                .body(Body::empty())
                .unwrap(),
        )
        .await;
        assert!(a.status.is_client_error(), "{}", a.status);
    }
    let long = "M".repeat(10_000);
    let _ = send(
        &app,
        Request::builder()
            .method(long.as_str())
            .uri("/modes")
            .body(Body::empty())
            .unwrap(),
    )
    .await;
    let t = get(&app, "/metrics").await.text();
    assert!(!t.contains("RANDOM"), "a client's method became a label");
    assert!(!t.contains("MMMM"), "a client's method became a label");
    assert!(!t.contains("/nowhere"), "a client's path became a label");
    assert!(t.contains("method=\"other\""), "{t}");
    let series = t
        .lines()
        .filter(|l| l.starts_with("bridge_http_requests_total{"))
        .count();
    assert!(series <= 4, "{series} request series:\n{t}");
    assert!(t.len() < 20_000, "metrics grew to {} bytes", t.len());
}

#[tokio::test]
async fn metrics_keep_standard_methods() {
    let app = app();
    let _ = send(
        &app,
        Request::delete("/healthz").body(Body::empty()).unwrap(),
    )
    .await;
    let t = get(&app, "/metrics").await.text();
    assert!(
        t.contains("method=\"DELETE\",route=\"/healthz\",status=\"405\""),
        "{t}"
    );
    assert!(t.contains("bridge_answer_bytes_in_flight 0\n"), "{t}");
    assert!(t.contains("bridge_answer_bytes_budget 268435456\n"), "{t}");
    assert!(t.contains("bridge_connections_open"), "{t}");
}

// ---------------------------------------------------------------------------------------------
// Problem bodies everywhere
// ---------------------------------------------------------------------------------------------

/// A request body that never sends a byte.
struct Stall;

impl axum::body::HttpBody for Stall {
    type Data = axum::body::Bytes;
    type Error = std::convert::Infallible;
    fn poll_frame(
        self: std::pin::Pin<&mut Self>,
        _: &mut std::task::Context<'_>,
    ) -> std::task::Poll<Option<Result<http_body::Frame<Self::Data>, Self::Error>>> {
        std::task::Poll::Pending
    }
}

#[tokio::test(start_paused = true)]
async fn the_request_timeout_is_a_problem() {
    // Paused clock: the timeout fires as soon as everything waits.
    let app = app();
    let a = send(
        &app,
        Request::post("/modes")
            .header("content-type", "application/json")
            .body(Body::new(Stall))
            .unwrap(),
    )
    .await;
    let p = a.problem(408);
    assert!(
        p["type"].as_str().unwrap().ends_with("/request-timeout"),
        "{p}"
    );
}

#[tokio::test]
async fn an_oversized_content_length_is_413_before_the_body() {
    let app = app();
    for uri in ["/modes", "/response", "/sweep", "/nowhere"] {
        // The body never comes: only an answer from the headers can end this.
        let a = tokio::time::timeout(
            std::time::Duration::from_secs(20),
            send(
                &app,
                Request::post(uri)
                    .header("content-type", "application/json")
                    .header("content-length", "1000000000000000")
                    .body(Body::new(Stall))
                    .unwrap(),
            ),
        )
        .await
        .expect("the server waited for the body");
        let p = a.problem(413);
        assert!(
            p["detail"].as_str().unwrap().contains("1000000000000000"),
            "{p}"
        );
    }
}

#[tokio::test]
async fn a_content_encoded_body_is_415() {
    let app = app();
    let body = serde_json::to_vec(&example("innoshima-hinged-hinged-n")).unwrap();
    for enc in ["gzip", "br", "deflate, gzip", "x-unknown"] {
        let a = send(
            &app,
            Request::post("/modes")
                .header("content-type", "application/json")
                .header("content-encoding", enc)
                .body(Body::from(body.clone()))
                .unwrap(),
        )
        .await;
        a.problem(415);
        assert_eq!(a.headers["accept-encoding"], "identity");
    }
    // identity is the absence of a coding.
    let a = send(
        &app,
        Request::post("/modes")
            .header("content-type", "application/json")
            .header("content-encoding", "identity")
            .body(Body::from(body))
            .unwrap(),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
}

// ---------------------------------------------------------------------------------------------
// CORS, request ids, security headers, CSV
// ---------------------------------------------------------------------------------------------

fn with_origins(origins: &[&str]) -> axum::Router {
    bridge_dynamics::http::router(state(bridge_dynamics::http::Config {
        cors_allow_origins: origins.iter().map(|s| s.to_string()).collect(),
        ..bridge_dynamics::http::Config::default()
    }))
}

fn preflight(uri: &str, origin: &str) -> Request<Body> {
    Request::builder()
        .method("OPTIONS")
        .uri(uri)
        .header("origin", origin)
        .header("access-control-request-method", "POST")
        .header("access-control-request-headers", "content-type")
        .body(Body::empty())
        .unwrap()
}

#[tokio::test]
async fn cors_preflights_are_answered_for_allowed_origins_only() {
    let app = with_origins(&["https://design.example", "http://localhost:3000"]);
    for uri in ["/modes", "/response", "/sweep"] {
        let a = send(&app, preflight(uri, "https://design.example")).await;
        assert!(a.status.is_success(), "{uri}: {} {}", a.status, a.text());
        assert_eq!(
            a.headers["access-control-allow-origin"],
            "https://design.example"
        );
        let methods = a.headers["access-control-allow-methods"].to_str().unwrap();
        assert!(methods.contains("POST"), "{methods}");
        let hdrs = a.headers["access-control-allow-headers"]
            .to_str()
            .unwrap()
            .to_ascii_lowercase();
        assert!(hdrs.contains("content-type"), "{hdrs}");
    }
    // A real request from an allowed origin carries the header, even as a problem.
    let a = send(
        &app,
        Request::post("/modes")
            .header("origin", "http://localhost:3000")
            .header("content-type", "application/json")
            .body(Body::from("{}"))
            .unwrap(),
    )
    .await;
    a.problem(422);
    assert_eq!(
        a.headers["access-control-allow-origin"],
        "http://localhost:3000"
    );
    // Another origin gets no grant.
    let a = send(&app, preflight("/modes", "https://evil.example")).await;
    assert!(a.headers.get("access-control-allow-origin").is_none());
}

#[tokio::test]
async fn cors_is_off_by_default() {
    let app = app();
    let a = send(&app, preflight("/modes", "https://design.example")).await;
    assert!(a.headers.get("access-control-allow-origin").is_none());
    a.problem(405);
}

#[tokio::test]
async fn request_ids_are_generated_echoed_and_bounded() {
    let app = app();
    let a = get(&app, "/healthz").await;
    let id = a.headers["x-request-id"].to_str().unwrap().to_string();
    assert!(id.len() >= 16, "{id}");
    let b = get(&app, "/healthz").await;
    assert_ne!(b.headers["x-request-id"], id.as_str());
    let mine = send(
        &app,
        Request::get("/nowhere")
            .header("x-request-id", "client-42")
            .body(Body::empty())
            .unwrap(),
    )
    .await;
    mine.problem(404);
    assert_eq!(mine.headers["x-request-id"], "client-42");
    let long = "a".repeat(5000);
    let l = send(
        &app,
        Request::get("/healthz")
            .header("x-request-id", long.as_str())
            .body(Body::empty())
            .unwrap(),
    )
    .await;
    let got = l.headers["x-request-id"].to_str().unwrap();
    assert!(got.len() <= 128 && got != long, "{}", got.len());
}

#[tokio::test]
async fn nosniff_everywhere_and_a_strict_csp_on_the_docs() {
    let app = app();
    for uri in [
        "/healthz",
        "/metrics",
        "/openapi.json",
        "/examples",
        "/nowhere",
        "/docs/",
    ] {
        let a = get(&app, uri).await;
        assert_eq!(a.headers["x-content-type-options"], "nosniff", "{uri}");
        assert!(a.headers.get("content-security-policy").is_some(), "{uri}");
    }
    let p = post_raw(&app, "/modes", "text/plain", b"x".to_vec()).await;
    p.problem(415);
    assert_eq!(p.headers["x-content-type-options"], "nosniff");
    let docs = get(&app, "/docs/").await;
    let csp = docs.headers["content-security-policy"].to_str().unwrap();
    for d in [
        "default-src 'self'",
        "script-src 'self'",
        "frame-ancestors 'none'",
        "object-src 'none'",
    ] {
        assert!(csp.contains(d), "{csp}");
    }
    assert!(!csp.contains("unsafe-eval"), "{csp}");
    // The UI needs no inline script: every script of its page is a file of the binary, served
    // under the same policy.
    let html = docs.text();
    assert!(!html.contains("<script>"), "inline script in the docs page");
    for src in html.split("<script src=\"").skip(1) {
        let file = src.split('"').next().unwrap().trim_start_matches("./");
        let a = get(&app, &format!("/docs/{file}")).await;
        assert_eq!(a.status, StatusCode::OK, "{file}");
        assert!(
            a.content_type().contains("javascript"),
            "{file}: {}",
            a.content_type()
        );
    }
    let api = get(&app, "/examples").await;
    assert!(
        api.headers["content-security-policy"]
            .to_str()
            .unwrap()
            .contains("default-src 'none'")
    );
}

#[tokio::test]
async fn csv_text_cells_cannot_start_a_formula() {
    let app = app();
    let mut body = example("railway-span-hslm-envelope");
    body["speeds"] = serde_json::json!({"from": 40.0, "to": 44.0, "step": 2.0});
    body["envelope"]["trains"] = serde_json::json!([]);
    body["envelope"]["custom_trains"] = serde_json::json!([
        {"name": "=HYPERLINK(\"http://evil.example\",\"x\")", "axles": [{"offset": 0.0, "force": 100.0}]},
        {"name": "@cmd", "axles": [{"offset": 0.0, "force": 100.0}]},
    ]);
    let a = post_accept(&app, "/sweep", "text/csv", &body).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let text = a.text();
    assert!(
        text.contains("\"'=HYPERLINK(\"\"http://evil.example\"\",\"\"x\"\")\""),
        "{text}"
    );
    assert!(text.contains("\"'@cmd\""), "{text}");
    for line in text.lines() {
        for cell in line.split(',') {
            assert!(
                !cell.starts_with(['=', '@']),
                "formula cell {cell} in {line}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Memory bound per request
// ---------------------------------------------------------------------------------------------

fn points_on(span: usize, length: f64, n: usize) -> serde_json::Value {
    serde_json::Value::Array(
        (0..n)
            .map(|i| serde_json::json!({"span": span, "x": length * i as f64 / n as f64}))
            .collect(),
    )
}

fn assert_output_limit(a: &Answer) {
    let p = a.problem(422);
    assert!(
        p["type"].as_str().unwrap().ends_with("/limit-exceeded"),
        "{p}"
    );
    assert_eq!(p["limit"], 2_000_000.0, "{p}");
    assert!(p["value"].as_f64().unwrap() > 2e6, "{p}");
    assert!(
        p["detail"].as_str().unwrap().contains("output limit"),
        "{p}"
    );
}

#[tokio::test]
async fn a_response_with_a_huge_answer_is_refused_before_computing() {
    // The issue's 4 KB request: 100 points, 20,001 + 20,001 samples, moments and accelerations
    // (a 372 MB answer, 1.3 GB at the peak).
    let app = app();
    let mut body = example("innoshima-response");
    body["points"] = points_on(2, 770.0, 100);
    body["samples"] = 20001.into();
    body["free_samples"] = 20001.into();
    body["moments"] = true.into();
    body["accelerations"] = true.into();
    for accept in ["application/json", "text/csv", "image/svg+xml"] {
        assert_output_limit(&post_accept(&app, "/response", accept, &body).await);
    }
    // Histories off in JSON: the answer is maxima only, within the limit.
    body["histories"] = false.into();
    body["samples"] = 401.into();
    body["free_samples"] = 101.into();
    let a = post_json(&app, "/response", &body).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
}

#[tokio::test]
async fn an_envelope_with_a_huge_table_is_refused_before_computing() {
    let app = app();
    let mut body = example("railway-span-hslm-envelope");
    body["points"] = points_on(1, 25.0, 100);
    body["speeds"] = serde_json::json!({"from": 40.0, "to": 100.0, "step": 0.03});
    assert_output_limit(&post_json(&app, "/sweep", &body).await);
}

#[tokio::test]
async fn modes_points_are_limited() {
    let app = app();
    let mut body = example("innoshima-hinged-hinged-n");
    body["points"] = points_on(2, 770.0, 1001);
    let a = post_json(&app, "/modes", &body).await;
    a.problem(422);
    assert_eq!(a.pointers(), vec!["/points"]);
    assert!(a.json()["detail"].as_str().unwrap().contains("1000"));
}

#[tokio::test]
async fn problems_quote_a_bounded_prefix_of_a_large_value() {
    let app = app();
    let key = "k".repeat(900_000);
    let mut body = example("innoshima-hinged-hinged-n");
    body[key.as_str()] = 1.into();
    body["bridge"]["girder"] = "g".repeat(50_000).into();
    let a = post_json(&app, "/modes", &body).await;
    a.problem(422);
    assert!(a.body.len() < 4096, "a {} byte problem", a.body.len());
    let long = "x".repeat(20_000);
    for uri in [
        format!("/examples/{long}"),
        format!("/nowhere/{long}"),
        format!("/modes?{long}=1"),
        format!("/modes?format={long}"),
    ] {
        let a = get(&app, &uri).await;
        assert!(a.status.is_client_error());
        assert!(
            a.body.len() < 4096,
            "{uri:.40}: a {} byte problem",
            a.body.len()
        );
    }
    let mut req = example("railway-span-hslm-envelope");
    req["envelope"]["trains"] = serde_json::json!([long.clone()]);
    let a = post_json(&app, "/sweep", &req).await;
    a.problem(422);
    assert!(a.body.len() < 4096, "a {} byte problem", a.body.len());
}

// ---------------------------------------------------------------------------------------------
// Large answers: gzip'd on the pool, counted against the output budget
// ---------------------------------------------------------------------------------------------

#[tokio::test]
async fn large_answers_are_gzipped_once_and_match_the_plain_ones() {
    use std::io::Read;
    let app = app();
    let mut body = example("innoshima-response");
    body["samples"] = 4001.into();
    let plain = post_json(&app, "/response", &body).await;
    assert_eq!(plain.status, StatusCode::OK, "{}", plain.text());
    assert!(plain.headers.get("content-encoding").is_none());
    for accept in ["application/json", "text/csv"] {
        let z = send(
            &app,
            Request::post("/response")
                .header("content-type", "application/json")
                .header("accept", accept)
                .header("accept-encoding", "gzip")
                .body(Body::from(serde_json::to_vec(&body).unwrap()))
                .unwrap(),
        )
        .await;
        assert_eq!(z.status, StatusCode::OK);
        assert_eq!(z.headers["content-encoding"], "gzip");
        let mut out = Vec::new();
        flate2::read::GzDecoder::new(&z.body[..])
            .read_to_end(&mut out)
            .expect("one gzip layer");
        if accept == "application/json" {
            let a: serde_json::Value = serde_json::from_slice(&out).unwrap();
            assert_eq!(a, plain.json());
        } else {
            assert!(String::from_utf8(out).unwrap().starts_with("time_s,"));
        }
    }
}

/// A large answer is written as it is sent (no Content-Length, chunked), and it is the whole
/// answer: every history complete, in JSON, CSV and gzip'd JSON alike.
#[tokio::test]
async fn large_answers_are_streamed_whole() {
    use std::io::Read;
    let app = app();
    let mut body = example("innoshima-response");
    body["points"] = (0..40)
        .map(|i| serde_json::json!({"span": 2, "x": 19.0 * i as f64 + 1.0}))
        .collect();
    body["samples"] = 2001.into();
    body["free_samples"] = 201.into();
    body["accelerations"] = true.into();
    let post = |accept: &str, gzip: bool| {
        let r = Request::post("/response")
            .header("content-type", "application/json")
            .header("accept", accept);
        let r = if gzip {
            r.header("accept-encoding", "gzip")
        } else {
            r
        };
        r.body(Body::from(serde_json::to_vec(&body).unwrap()))
            .unwrap()
    };
    let resp = tower::ServiceExt::oneshot(app.clone(), post("application/json", false))
        .await
        .unwrap();
    assert_eq!(resp.status(), StatusCode::OK);
    assert!(resp.headers().get("content-length").is_none());
    assert!(
        axum::body::HttpBody::size_hint(resp.body())
            .exact()
            .is_none(),
        "a streamed answer has no length"
    );
    let plain = send(&app, post("application/json", false)).await;
    let v = plain.json();
    let samples = v["time"].as_array().unwrap().len();
    assert_eq!(
        samples,
        2001 + 201 - 1,
        "forced and free samples, the shared one once"
    );
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 40);
    for p in points {
        for series in ["dynamic", "static", "static_exact", "acceleration"] {
            let h = p["history"][series].as_array().unwrap();
            assert_eq!(h.len(), samples, "{series}");
            assert!(h.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)));
        }
    }
    let z = send(&app, post("application/json", true)).await;
    assert_eq!(z.status, StatusCode::OK);
    assert_eq!(z.headers["content-encoding"], "gzip");
    let mut out = Vec::new();
    flate2::read::GzDecoder::new(&z.body[..])
        .read_to_end(&mut out)
        .expect("one gzip stream, whole");
    let unzipped: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(unzipped, v);
    let c = send(&app, post("text/csv", false)).await;
    assert_eq!(c.status, StatusCode::OK);
    let text = c.text();
    assert!(text.starts_with("time_s,"));
    assert_eq!(text.lines().count(), samples + 1);
    assert!(text.ends_with("\r\n"));
}

#[tokio::test]
async fn compute_answers_keep_their_content_length() {
    let app = app();
    let body = example("innoshima-hinged-hinged-n");
    let resp = tower::ServiceExt::oneshot(
        app.clone(),
        Request::post("/modes")
            .header("content-type", "application/json")
            .body(Body::from(serde_json::to_vec(&body).unwrap()))
            .unwrap(),
    )
    .await
    .unwrap();
    assert_eq!(resp.status(), StatusCode::OK);
    let hint = axum::body::HttpBody::size_hint(resp.body());
    assert!(hint.exact().is_some_and(|n| n > 0), "{hint:?}");
}

#[tokio::test]
async fn static_bodies_are_gzipped_once_and_kept() {
    use std::io::Read;
    let app = app();
    for path in ["/openapi.json", "/docs/", "/docs/swagger-ui-bundle.js"] {
        let get = |gzip: bool| {
            let r = Request::get(path);
            let r = if gzip {
                r.header("accept-encoding", "gzip")
            } else {
                r
            };
            r.body(Body::empty()).unwrap()
        };
        let plain = send(&app, get(false)).await;
        assert_eq!(plain.status, StatusCode::OK, "{path}");
        assert!(plain.headers.get("content-encoding").is_none(), "{path}");
        let first = send(&app, get(true)).await;
        let second = send(&app, get(true)).await;
        assert_eq!(first.status, StatusCode::OK, "{path}");
        assert_eq!(first.headers["content-encoding"], "gzip", "{path}");
        assert_eq!(first.headers["vary"], "accept-encoding", "{path}");
        // Kept: the second answer is the same bytes, not compressed again.
        assert_eq!(first.body, second.body, "{path}");
        let mut out = Vec::new();
        flate2::read::GzDecoder::new(&first.body[..])
            .read_to_end(&mut out)
            .expect("one gzip layer");
        assert_eq!(out, plain.body, "{path}");
        assert!(first.body.len() < plain.body.len(), "{path}");
        // Whole bytes, with their length known (the streaming compressor's length is not).
        let resp = tower::ServiceExt::oneshot(app.clone(), get(true))
            .await
            .unwrap();
        let hint = axum::body::HttpBody::size_hint(resp.body());
        assert_eq!(hint.exact(), Some(first.body.len() as u64), "{path}");
    }
}

/// A request that schemathesis generated: a 770 m span of shear modulus 1 kPa (every mode's
/// shape has a polynomial part, marched term by term per axle), the ten HSLM trains over the
/// 31 speeds of an alpha grid, accelerations. Its work was estimated at 0.12 core-seconds and
/// took about 9 (18 before the zero-state series was shortened): accepted under a small work
/// limit, it ran past the deadline. Now it is estimated with its polynomial modes (7.5
/// core-seconds; `calibrate_cost polynomial`: 8.5 measured on one core) and refused before it
/// runs where the limit is below that, accepted where it is above.
#[tokio::test]
async fn polynomial_modes_are_in_the_work_estimate() {
    let body: serde_json::Value =
        serde_json::from_str(include_str!("data/polynomial-modes-envelope.json")).unwrap();
    let limited = |work: f64| {
        bridge_dynamics::http::router(state(bridge_dynamics::http::Config {
            work_limit: Some(work),
            ..bridge_dynamics::http::Config::default()
        }))
    };
    let a = post_json(&limited(4.0), "/sweep", &body).await;
    assert_eq!(a.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", a.text());
    let p = a.json();
    let detail = p["detail"].as_str().unwrap();
    assert!(detail.contains("estimated work"), "{detail}");
    assert!(detail.contains("limit of 4.000 core-seconds"), "{detail}");
    // Its estimate is within twice the 8.5 core-seconds measured, either way.
    let estimate: f64 = detail
        .split("estimated work of ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap();
    assert!((4.25..=17.0).contains(&estimate), "{estimate}");
}
