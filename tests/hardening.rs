//! Hardening under abuse (issue 13), through the real router: bounded metrics, problem bodies
//! everywhere, CORS, request ids, security headers, CSV formula injection, memory bounds.

mod http_support;

use axum::body::Body;
use axum::http::Request;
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
