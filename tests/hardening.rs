//! Hardening under abuse (issue 13), through the real router: bounded metrics, problem bodies
//! everywhere, CORS, request ids, security headers, CSV formula injection, memory bounds.

mod http_support;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use http_support::*;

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
