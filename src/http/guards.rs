//! Request guards that answer before a body is read, and the response headers every answer
//! carries.
//!
//! * A `Content-Length` over the body limit is a 413 problem at once (the body is never awaited:
//!   a client announcing 10^15 bytes is not held until the request timeout).
//! * A request `Content-Encoding` other than `identity` is a 415 problem with
//!   `Accept-Encoding: identity` (RFC 7694): request bodies are never decompressed, so a gzip'd
//!   body is refused rather than parsed as garbage (400) or, with plain JSON under a stated
//!   coding, silently accepted.

use super::problem::Problem;
use super::state::AppState;
use axum::extract::{Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::sync::Arc;
use std::time::{Duration, Instant};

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

// ---------------------------------------------------------------------------------------------
// CORS, request ids, security headers, the trace span
// ---------------------------------------------------------------------------------------------

/// The request id header.
pub const REQUEST_ID: &str = "x-request-id";

/// Longest client-given request id echoed (longer or non-printable ones are replaced).
pub const REQUEST_ID_MAX: usize = 128;

/// The CORS layer for an allow-list of origins (`None` without origins: no CORS headers, and a
/// preflight is a 405 like any OPTIONS). Preflights are answered for GET and POST with the
/// headers a browser client sends; problems and `Retry-After` are readable cross-origin.
pub fn cors(origins: &[String]) -> Result<Option<tower_http::cors::CorsLayer>, String> {
    use axum::http::{HeaderName, Method};
    use tower_http::cors::{AllowOrigin, CorsLayer};
    if origins.is_empty() {
        return Ok(None);
    }
    let mut list = Vec::with_capacity(origins.len());
    for o in origins {
        let o = o.trim().trim_end_matches('/');
        if o == "*" {
            list.clear();
            break;
        }
        let host = o
            .strip_prefix("https://")
            .or_else(|| o.strip_prefix("http://"));
        if host.is_none_or(|h| h.is_empty() || h.contains(['/', ' ', ','])) {
            return Err(format!(
                "CORS origin `{o}` is not http(s)://host[:port] (or *)"
            ));
        }
        list.push(
            HeaderValue::from_str(o)
                .map_err(|_| format!("CORS origin `{o}` is not a header value"))?,
        );
    }
    let allow = if list.is_empty() {
        AllowOrigin::any()
    } else {
        AllowOrigin::list(list)
    };
    Ok(Some(
        CorsLayer::new()
            .allow_origin(allow)
            .allow_methods([Method::GET, Method::POST])
            .allow_headers([
                header::CONTENT_TYPE,
                header::ACCEPT,
                HeaderName::from_static(REQUEST_ID),
            ])
            .expose_headers([
                header::RETRY_AFTER,
                header::CONTENT_TYPE,
                HeaderName::from_static(REQUEST_ID),
            ])
            .max_age(std::time::Duration::from_secs(600)),
    ))
}

/// Drops a client's request id that is too long or not printable ASCII, so that one is
/// generated instead (every log line carries it).
pub async fn sanitize_request_id(mut req: Request) -> Request {
    let bad = req.headers().get(REQUEST_ID).is_some_and(|v| {
        let b = v.as_bytes();
        b.is_empty() || b.len() > REQUEST_ID_MAX || !b.iter().all(|c| c.is_ascii_graphic())
    });
    if bad {
        req.headers_mut().remove(REQUEST_ID);
    }
    req
}

/// The Content-Security-Policy of the interactive docs: the Swagger UI loads its scripts, styles
/// and images from the binary, its icons as data: URIs, and fetches the spec (and "try it out")
/// from this origin; React sets style attributes, so styles allow inline.
pub const DOCS_CSP: &str = "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; \
     img-src 'self' data:; font-src 'self' data:; connect-src 'self'; object-src 'none'; \
     base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

/// The Content-Security-Policy of every other answer (JSON, CSV, SVG, problems): nothing loads,
/// nothing runs, nothing frames it (an SVG opened directly cannot run script).
pub const API_CSP: &str = "default-src 'none'; frame-ancestors 'none'";

/// Headers on every answer: `X-Content-Type-Options: nosniff` and the CSP of its path.
pub async fn security_headers(req: Request, next: Next) -> Response {
    let docs = req.uri().path().starts_with("/docs");
    let mut resp = next.run(req).await;
    let h = resp.headers_mut();
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(if docs { DOCS_CSP } else { API_CSP }),
    );
    resp
}

/// The trace span of a request, at INFO so that its fields (the request id first) are on every
/// log line written while it is served; the method and path are bounded.
pub fn request_span(req: &axum::http::Request<axum::body::Body>) -> tracing::Span {
    let id = req
        .headers()
        .get(REQUEST_ID)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("-");
    tracing::info_span!(
        "request",
        request_id = %id,
        method = super::metrics::method_label(req.method()),
        path = %super::problem::bounded(req.uri().path()),
    )
}

/// Logs a failed answer: a shed 503 at WARN, at most once a second (with the count held back),
/// any other 5xx at ERROR.
pub fn on_failure(
    class: tower_http::classify::ServerErrorsFailureClass,
    latency: std::time::Duration,
    _: &tracing::Span,
) {
    use std::sync::Mutex;
    use tower_http::classify::ServerErrorsFailureClass as C;
    static SHED: Mutex<Option<RateLimited>> = Mutex::new(None);
    let ms = latency.as_secs_f64() * 1e3;
    match class {
        C::StatusCode(StatusCode::SERVICE_UNAVAILABLE) => {
            let mut g = SHED.lock().unwrap_or_else(|e| e.into_inner());
            let limiter =
                g.get_or_insert_with(|| RateLimited::new(std::time::Duration::from_secs(1)));
            if let Some(skipped) = limiter.allow() {
                tracing::warn!(
                    status = 503,
                    latency_ms = ms,
                    similar_not_logged = skipped,
                    "request shed (503): the server is busy or shutting down"
                );
            }
        }
        C::StatusCode(s) => {
            tracing::error!(status = s.as_u16(), latency_ms = ms, "response failed")
        }
        C::Error(e) => tracing::error!(error = %e, latency_ms = ms, "response failed"),
    }
}

/// Lets an event through at most once per period; tells how many were held back meanwhile.
#[derive(Debug)]
pub struct RateLimited {
    period: Duration,
    last: Option<Instant>,
    skipped: u64,
}

impl RateLimited {
    /// A limiter of one event per `period`.
    pub fn new(period: Duration) -> Self {
        RateLimited {
            period,
            last: None,
            skipped: 0,
        }
    }
    /// `Some(skipped since the last one)` when this event may be logged.
    pub fn allow(&mut self) -> Option<u64> {
        let now = Instant::now();
        if self
            .last
            .is_some_and(|t| now.duration_since(t) < self.period)
        {
            self.skipped += 1;
            return None;
        }
        self.last = Some(now);
        Some(std::mem::take(&mut self.skipped))
    }
}
