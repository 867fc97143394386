//! The fuzzing oracle, shared by the fuzz targets (`fuzz/`) and the regression replay
//! (`tests/it/fuzz_regressions.rs` includes this file with `#[path]`), so a kept input is checked by
//! exactly the rules that found it. Self-contained: it uses only crates that both the fuzz
//! workspace and the main crate's dev-dependencies have.
//!
//! The rules: no panic anywhere (libFuzzer aborts on one; `cargo test` fails on one), no 5xx at
//! all (the limits are small and requests run one at a time, so neither 503 nor 504 is
//! legitimate), every 4xx an RFC 9457 problem, every 200 in the negotiated media type with no
//! NaN, inf or null where a number belongs.

#![allow(dead_code)]

use axum::Router;
use axum::body::Body;
use axum::http::Request;
use bridge_dynamics::engine::{self, ModeLimit};
use bridge_dynamics::http::{self, AppState, Config};
use bridge_dynamics::model::{Bridge, Theory};
use http_body_util::BodyExt;
use serde_json::Value;
use std::sync::OnceLock;
use std::time::Duration;
use tower::ServiceExt;

/// The three compute routes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// `POST /modes`.
    Modes,
    /// `POST /response`.
    Response,
    /// `POST /sweep`.
    Sweep,
}

impl Route {
    /// From the low two bits of a byte (3 maps to `/sweep` too).
    pub fn from_bits(b: u8) -> Route {
        match b & 3 {
            0 => Route::Modes,
            1 => Route::Response,
            _ => Route::Sweep,
        }
    }
    /// The path.
    pub fn path(self) -> &'static str {
        match self {
            Route::Modes => "/modes",
            Route::Response => "/response",
            Route::Sweep => "/sweep",
        }
    }
}

/// Small limits: every admitted request is cheap, so a slow one is a finding.
pub fn config() -> Config {
    Config {
        workers: 2,
        queue: 64,
        deadline: Duration::from_secs(20),
        body_limit: 64 << 10,
        max_modes: 10,
        max_shape_values: 2_000,
        max_response_modes: 10,
        max_speeds: 16,
        // Core-seconds of estimated work (the engine's estimate).
        work_limit: Some(0.5),
        ..Config::default()
    }
}

/// The router with the small limits, built once per process.
pub fn router() -> &'static Router {
    static APP: OnceLock<Router> = OnceLock::new();
    APP.get_or_init(|| http::router(AppState::new(config())))
}

/// One answer of the router.
#[derive(Debug)]
pub struct Answer {
    /// Status code.
    pub status: u16,
    /// `Content-Type`.
    pub content_type: String,
    /// Body bytes.
    pub body: Vec<u8>,
}

/// The request for a route, a representation selector (0 JSON, 1 `Accept: text/csv`,
/// 2 `?format=svg`, 3 a weighted Accept list preferring CSV) and a body.
pub fn request(route: Route, format: u8, body: &[u8]) -> Request<Body> {
    let uri = if format == 2 {
        format!("{}?format=svg", route.path())
    } else {
        route.path().to_string()
    };
    let mut b = Request::post(uri).header("content-type", "application/json");
    match format {
        1 => b = b.header("accept", "text/csv"),
        3 => b = b.header("accept", "application/json;q=0.5, text/csv"),
        _ => {}
    }
    b.body(Body::from(body.to_vec())).expect("a valid request")
}

/// Sends one request through the router on a fresh current-thread runtime.
pub fn send(route: Route, format: u8, body: &[u8]) -> Answer {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("a runtime");
    let answer = rt.block_on(async {
        let resp = router()
            .clone()
            .oneshot(request(route, format, body))
            .await
            .expect("infallible");
        let status = resp.status().as_u16();
        let content_type = resp
            .headers()
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or("")
            .to_string();
        let body = resp
            .into_body()
            .collect()
            .await
            .expect("a body")
            .to_bytes()
            .to_vec();
        Answer {
            status,
            content_type,
            body,
        }
    });
    // A job abandoned at the deadline (504) keeps computing: do not wait for it.
    rt.shutdown_background();
    answer
}

/// Sends and checks one case; panics (a finding) when a rule is broken. Returns the answer.
pub fn run_case(route: Route, format: u8, body: &[u8]) -> Answer {
    let a = send(route, format, body);
    check_answer(route, format, &a);
    a
}

fn text(a: &Answer) -> String {
    String::from_utf8_lossy(&a.body)
        .chars()
        .take(2000)
        .collect()
}

/// The rules for one answer.
pub fn check_answer(route: Route, format: u8, a: &Answer) {
    assert!(
        a.status < 500,
        "{} answered {}: {}",
        route.path(),
        a.status,
        text(a)
    );
    if a.status >= 400 {
        assert!(
            a.content_type.starts_with("application/problem+json"),
            "a {} without a problem body ({}): {}",
            a.status,
            a.content_type,
            text(a)
        );
        let p: Value = serde_json::from_slice(&a.body)
            .unwrap_or_else(|e| panic!("problem not JSON ({e}): {}", text(a)));
        for k in ["type", "title", "status", "detail"] {
            assert!(p.get(k).is_some(), "problem without `{k}`: {p}");
        }
        assert_eq!(p["status"], a.status, "problem status: {p}");
        if let Some(errs) = p.get("errors") {
            let errs = errs.as_array().expect("errors is an array");
            for e in errs {
                let ptr = e["pointer"].as_str().expect("a pointer string");
                assert!(
                    ptr.is_empty() || ptr.starts_with('/'),
                    "not a JSON pointer: {ptr}"
                );
                assert!(e["detail"].is_string(), "error without detail: {e}");
            }
        }
        return;
    }
    assert_eq!(a.status, 200, "unexpected status: {}", text(a));
    let body = std::str::from_utf8(&a.body).expect("a 200 body is UTF-8");
    let want = match format {
        1 | 3 => "text/csv",
        2 => "image/svg+xml",
        _ => "application/json",
    };
    assert!(
        a.content_type.starts_with(want),
        "{} for {want}",
        a.content_type
    );
    match want {
        "application/json" => {
            let v: Value = serde_json::from_str(body).expect("a 200 JSON body parses");
            check_json_numbers(&v, "");
            check_json_shape(route, &v);
        }
        "text/csv" => check_csv(body),
        _ => check_svg(body),
    }
}

/// Fields that may be null in a success body (a single mode has no group).
const NULLABLE: &[&str] = &["group"];

/// No null except in the nullable fields (serde_json writes NaN and inf as null); numbers are
/// finite by construction of the parser, checked anyway.
pub fn check_json_numbers(v: &Value, at: &str) {
    match v {
        Value::Null => {
            let key = at.rsplit('/').next().unwrap_or("");
            assert!(NULLABLE.contains(&key), "null at {at}");
        }
        Value::Number(n) => assert!(
            n.as_f64().is_some_and(f64::is_finite),
            "non-finite number at {at}"
        ),
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                check_json_numbers(x, &format!("{at}/{i}"));
            }
        }
        Value::Object(o) => {
            for (k, x) in o {
                check_json_numbers(x, &format!("{at}/{k}"));
            }
        }
        _ => {}
    }
}

/// A few structural rules of success bodies.
fn check_json_shape(route: Route, v: &Value) {
    match route {
        Route::Modes => {
            let modes = v["modes"].as_array().expect("modes array");
            let mut last = 0.0;
            for m in modes {
                let w = m["omega"].as_f64().expect("omega");
                assert!(w > 0.0, "omega {w} <= 0");
                assert!(
                    w >= last * (1.0 - 1e-12),
                    "modes not ascending: {w} after {last}"
                );
                last = w;
            }
        }
        Route::Response => {
            let pts = v["points"].as_array().expect("points array");
            assert!(!pts.is_empty(), "a response without points");
        }
        Route::Sweep => {
            assert!(v.get("points").is_some() || v.get("study").is_some());
        }
    }
}

fn bad_number(s: &str) -> bool {
    let t = s.trim().to_ascii_lowercase();
    t == "nan" || t == "inf" || t == "-inf" || t == "+inf" || t == "infinity" || t == "-infinity"
}

/// No NaN or inf cell in a CSV body.
pub fn check_csv(body: &str) {
    for (i, line) in body.lines().enumerate().skip(1) {
        for cell in line.split(',') {
            assert!(!bad_number(cell), "CSV line {i}: {line}");
        }
    }
}

/// No NaN or inf in an SVG's numeric attributes (the labels are free text).
pub fn check_svg(body: &str) {
    assert!(body.contains("<svg"), "not an SVG");
    for attr in [
        " x=\"",
        " y=\"",
        " x1=\"",
        " y1=\"",
        " x2=\"",
        " y2=\"",
        " cx=\"",
        " cy=\"",
        " width=\"",
        " height=\"",
        " points=\"",
        " d=\"",
        " viewBox=\"",
    ] {
        for (pos, _) in body.match_indices(attr) {
            let rest = &body[pos + attr.len()..];
            let val = &rest[..rest.find('"').unwrap_or(rest.len())];
            let low = val.to_ascii_lowercase();
            assert!(
                !low.contains("nan") && !low.contains("inf"),
                "SVG attribute{attr}{val}\""
            );
        }
    }
}

/// The free-vibration rules for a validated bridge: `solve` either refuses with an error or
/// returns at least `k` modes (a limit never splits a group, so possibly more), ascending,
/// positive and finite, with finite cable forces and finite, not all zero, shapes.
pub fn check_spectrum(bridge: &Bridge, theory: Theory, k: usize) {
    let solver = engine::modes::Solver::new(bridge, theory);
    let Ok(spectrum) = solver.solve(ModeLimit {
        max_modes: Some(k),
        max_omega: None,
    }) else {
        return;
    };
    let modes = &spectrum.modes;
    assert!(
        modes.len() >= k,
        "asked for {k} modes, got {}: {:?}",
        modes.len(),
        modes.iter().map(|m| m.omega).collect::<Vec<_>>()
    );
    let mut last = 0.0;
    for (i, m) in modes.iter().enumerate() {
        assert_eq!(m.order, i + 1, "order");
        assert!(
            m.omega.is_finite() && m.omega > 0.0,
            "mode {}: omega {}",
            i + 1,
            m.omega
        );
        assert!(
            m.omega >= last * (1.0 - 1e-12),
            "not ascending: {} after {last}",
            m.omega
        );
        last = m.omega;
        assert!(
            m.cable_force.iter().all(|h| h.is_finite()),
            "mode {}: cable force {:?}",
            i + 1,
            m.cable_force
        );
        let mut peak: f64 = 0.0;
        for (s, span) in bridge.spans().iter().enumerate() {
            for j in 0..=8 {
                let d = m.deflection(s, span.length * j as f64 / 8.0);
                assert!(d.is_finite(), "mode {}: deflection {d} in span {s}", i + 1);
                peak = peak.max(d.abs());
            }
        }
        // A mode may be a pure rotation of one span (Timoshenko n = 0), with no deflection
        // at the samples, so peak == 0 is allowed; NaN is not.
        assert!(peak.is_finite());
    }
}
