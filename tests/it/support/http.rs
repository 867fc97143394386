//! Shared helpers of the HTTP tests: the real router driven through `tower::ServiceExt::oneshot`.

use axum::Router;
use axum::body::Body;
use axum::http::{HeaderMap, Request, StatusCode};
use bridge_dynamics::http::{self, AppState, Config};
use http_body_util::BodyExt;
use serde_json::Value;
use std::sync::Arc;
use tower::ServiceExt;

/// An answer.
pub struct Answer {
    pub status: StatusCode,
    pub headers: HeaderMap,
    pub body: Vec<u8>,
}

impl Answer {
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&self.body)))
    }
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
    pub fn content_type(&self) -> String {
        self.headers
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or("")
            .to_string()
    }
    /// Asserts an RFC 9457 problem with this status; returns the body.
    pub fn problem(&self, status: u16) -> Value {
        assert_eq!(self.status.as_u16(), status, "body: {}", self.text());
        assert!(
            self.content_type().starts_with("application/problem+json"),
            "content type {}",
            self.content_type()
        );
        let p = self.json();
        for k in ["type", "title", "status", "detail"] {
            assert!(p.get(k).is_some(), "problem without {k}: {p}");
        }
        assert_eq!(p["status"], status);
        p
    }
    /// The pointers of a validation problem.
    pub fn pointers(&self) -> Vec<String> {
        self.json()["errors"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|e| e["pointer"].as_str().unwrap_or("").to_string())
                    .collect()
            })
            .unwrap_or_default()
    }
}

pub fn state(config: Config) -> Arc<AppState> {
    AppState::new(config)
}

pub fn app() -> Router {
    http::router(state(Config::default()))
}

pub async fn send(app: &Router, req: Request<Body>) -> Answer {
    let resp = app.clone().oneshot(req).await.expect("infallible");
    let status = resp.status();
    let headers = resp.headers().clone();
    let body = resp
        .into_body()
        .collect()
        .await
        .expect("body")
        .to_bytes()
        .to_vec();
    Answer {
        status,
        headers,
        body,
    }
}

pub async fn get(app: &Router, uri: &str) -> Answer {
    send(app, Request::get(uri).body(Body::empty()).unwrap()).await
}

pub async fn post_json(app: &Router, uri: &str, body: &Value) -> Answer {
    post_raw(
        app,
        uri,
        "application/json",
        serde_json::to_vec(body).unwrap(),
    )
    .await
}

pub async fn post_raw(app: &Router, uri: &str, content_type: &str, body: Vec<u8>) -> Answer {
    send(
        app,
        Request::post(uri)
            .header("content-type", content_type)
            .body(Body::from(body))
            .unwrap(),
    )
    .await
}

pub async fn post_accept(app: &Router, uri: &str, accept: &str, body: &Value) -> Answer {
    send(
        app,
        Request::post(uri)
            .header("content-type", "application/json")
            .header("accept", accept)
            .body(Body::from(serde_json::to_vec(body).unwrap()))
            .unwrap(),
    )
    .await
}

/// A built-in example body.
pub fn example(name: &str) -> Value {
    bridge_dynamics::http::examples::get(name)
        .unwrap_or_else(|| panic!("no example {name}"))
        .body
        .clone()
}

/// Posts a JSON body with `Accept: application/x-ndjson`; the response with its body unread.
pub async fn post_stream(app: &Router, uri: &str, body: &Value) -> axum::response::Response {
    app.clone()
        .oneshot(
            Request::post(uri)
                .header("content-type", "application/json")
                .header("accept", "application/x-ndjson")
                .body(Body::from(serde_json::to_vec(body).unwrap()))
                .unwrap(),
        )
        .await
        .expect("infallible")
}

/// The lines of an NDJSON body, each parsed; every line must end with a newline.
pub fn ndjson_lines(body: &[u8]) -> Vec<Value> {
    let text = String::from_utf8_lossy(body);
    assert!(
        text.ends_with('\n'),
        "the stream must end with a newline: {text}"
    );
    text.lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("line not JSON ({e}): {l}")))
        .collect()
}

/// The value of a counter or gauge line `name{labels} v` (or `name v`) in `/metrics`.
pub async fn metric(app: &Router, series: &str) -> f64 {
    let t = get(app, "/metrics").await.text();
    t.lines()
        .find_map(|l| l.strip_prefix(series)?.strip_prefix(' ')?.parse().ok())
        .unwrap_or_else(|| panic!("no series {series} in /metrics:\n{t}"))
}
