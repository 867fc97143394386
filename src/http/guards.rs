//! Request guards that answer before a body is read, and the response headers every answer
//! carries.
//!
//! * A `Content-Length` over the body limit is a 413 problem at once (the body is never awaited:
//!   a client announcing 10^15 bytes is not held until the request timeout).
//! * A request `Content-Encoding` other than `identity` is a 415 problem with
//!   `Accept-Encoding: identity` (RFC 7694): request bodies are never decompressed, so a gzip'd
//!   body is refused rather than parsed as garbage (400) or, with plain JSON under a stated
//!   coding, silently accepted.

use super::AppState;
use super::problem::Problem;
use axum::extract::{Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::sync::Arc;

/// Refuses, before anything reads the body, a request whose `Content-Length` exceeds the body
/// limit (413) or whose body is content-encoded (415).
pub async fn early_refusals(State(st): State<Arc<AppState>>, req: Request, next: Next) -> Response {
    if let Some(p) = refusal(&st, &req) {
        return p;
    }
    next.run(req).await
}

fn refusal(st: &AppState, req: &Request) -> Option<Response> {
    let h = req.headers();
    let limit = st.config.body_limit;
    for v in h.get_all(header::CONTENT_LENGTH) {
        let announced = v.to_str().ok().and_then(|s| s.trim().parse::<u128>().ok());
        if announced.is_some_and(|n| n > limit as u128) {
            let mut p = Problem::too_large(limit);
            p.detail = format!(
                "the request announces a body of {} bytes (Content-Length), over the limit of \
                 {limit} bytes",
                super::problem::bounded(v.to_str().unwrap_or(""))
            );
            let mut r = p.into_response();
            r.headers_mut()
                .insert(header::CONNECTION, HeaderValue::from_static("close"));
            return Some(r);
        }
    }
    let encodings: Vec<String> = h
        .get_all(header::CONTENT_ENCODING)
        .iter()
        .flat_map(|v| {
            String::from_utf8_lossy(v.as_bytes())
                .split(',')
                .map(|s| s.trim().to_ascii_lowercase())
                .filter(|s| !s.is_empty())
                .collect::<Vec<_>>()
        })
        .collect();
    if let Some(bad) = encodings.iter().find(|e| e.as_str() != "identity") {
        let mut p = Problem::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported-content-encoding",
            "The request body must not be content-encoded",
            format!(
                "Content-Encoding `{}` is not accepted: request bodies are read as they are \
                 (identity only); send the JSON uncompressed (the body limit applies to it)",
                super::problem::bounded(bad)
            ),
        );
        p.retry_after = None;
        let mut r = p.into_response();
        r.headers_mut().insert(
            header::ACCEPT_ENCODING,
            HeaderValue::from_static("identity"),
        );
        return Some(r);
    }
    None
}
