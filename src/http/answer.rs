//! Answer bodies of the compute routes, off the async threads and inside the deadline:
//!
//! * **gzip on the pool**: a large answer for a client that accepts gzip is compressed by the
//!   job itself (on the blocking pool, within the job's deadline), so that the async threads
//!   that answer `/healthz` never compress tens of megabytes, and no answer is still being
//!   produced after its deadline. Smaller answers are left to the compression layer.
//! * **the output budget**: the bytes of answers built and not yet taken by their clients are
//!   bounded globally ([`OutputBudget`]); an answer waits a little for room, then is a 503.
//!   A client that stops reading is dropped by the connection's write timeout, which frees its
//!   share.
//! * **static bodies gzip'd once**: the OpenAPI document and the Swagger UI's files (a megabyte
//!   of script) are compressed once per path, on the blocking pool, and served from memory
//!   after that ([`precompressed_static`]): a stream of `GET /docs` never compresses on the async
//!   threads.

use super::problem::Problem;
use axum::body::{Body, Bytes, HttpBody};
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::Response;
use hyper::body::{Frame, SizeHint};
use std::io::Write;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// Answers at least this large are compressed on the pool.
pub const POOL_GZIP_MIN: usize = 16 << 10;

/// Whether the client accepts gzip (`Accept-Encoding: gzip` or `*`, with q > 0).
pub fn wants_gzip(headers: &HeaderMap) -> bool {
    headers
        .get_all(header::ACCEPT_ENCODING)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .any(|item| {
            let mut parts = item.split(';');
            let coding = parts.next().unwrap_or("").trim().to_ascii_lowercase();
            let q = parts
                .filter_map(|p| p.trim().strip_prefix("q=").map(str::to_string))
                .next()
                .and_then(|q| q.trim().parse::<f64>().ok())
                .unwrap_or(1.0);
            (coding == "gzip" || coding == "*") && q > 0.0
        })
}

/// A body, gzip'd when asked and large enough (on the calling thread: call it on the pool).
/// Returns the bytes and whether they are gzip'd.
pub fn encode(body: Vec<u8>, gzip: bool) -> (Vec<u8>, bool) {
    if !gzip || body.len() < POOL_GZIP_MIN {
        return (body, false);
    }
    match gzip_bytes(&body, flate2::Compression::fast()) {
        Ok(z) => (z, true),
        Err(_) => (body, false),
    }
}

/// `data` gzip'd at `level` (on the calling thread).
fn gzip_bytes(data: &[u8], level: flate2::Compression) -> std::io::Result<Vec<u8>> {
    let mut enc = flate2::write::GzEncoder::new(Vec::with_capacity(data.len() / 4), level);
    enc.write_all(data)?;
    enc.finish()
}

/// Marks a response whose body is already gzip'd (the compression layer leaves it alone).
pub fn mark_gzip(resp: &mut Response) {
    let h = resp.headers_mut();
    h.insert(header::CONTENT_ENCODING, HeaderValue::from_static("gzip"));
    h.insert(header::VARY, HeaderValue::from_static("accept-encoding"));
}

/// Whether a path's answer is a static body (the same bytes for every request).
fn is_static(path: &str) -> bool {
    path == "/openapi.json" || path.starts_with("/docs/")
}

/// At most this many static bodies are kept compressed (the Swagger UI has about ten files).
const STATIC_BODIES: usize = 64;

/// Static bodies by path: the plain length (a check) and the gzip'd bytes.
type StaticCache = std::sync::Mutex<std::collections::HashMap<String, (usize, Bytes)>>;

fn static_cache() -> &'static StaticCache {
    static CACHE: std::sync::OnceLock<StaticCache> = std::sync::OnceLock::new();
    CACHE.get_or_init(Default::default)
}

/// Serves the static bodies gzip'd (when the client accepts gzip), each compressed once, on the
/// blocking pool, at the best level, and kept; the compression layer then leaves them alone.
pub async fn precompressed_static(
    req: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    let path = req.uri().path().to_string();
    let wanted = is_static(&path)
        && (req.method() == axum::http::Method::GET || req.method() == axum::http::Method::HEAD)
        && wants_gzip(req.headers());
    let resp = next.run(req).await;
    if !wanted
        || resp.status() != axum::http::StatusCode::OK
        || resp.headers().contains_key(header::CONTENT_ENCODING)
    {
        return resp;
    }
    let (mut parts, body) = resp.into_parts();
    // Static bodies are in memory already: collecting them does not wait on anything.
    let Ok(plain) = axum::body::to_bytes(body, usize::MAX).await else {
        return axum::response::IntoResponse::into_response(
            axum::http::StatusCode::INTERNAL_SERVER_ERROR,
        );
    };
    let cached = static_cache().lock().ok().and_then(|c| {
        c.get(&path)
            .filter(|(n, _)| *n == plain.len())
            .map(|(_, z)| z.clone())
    });
    let gz = match cached {
        Some(z) => z,
        None => {
            let len = plain.len();
            let data = plain.clone();
            let z =
                tokio::task::spawn_blocking(move || gzip_bytes(&data, flate2::Compression::best()))
                    .await;
            let Ok(Ok(z)) = z else {
                return Response::from_parts(parts, Body::from(plain));
            };
            let z = Bytes::from(z);
            if let Ok(mut c) = static_cache().lock()
                && (c.len() < STATIC_BODIES || c.contains_key(&path))
            {
                c.insert(path, (len, z.clone()));
            }
            z
        }
    };
    parts.headers.remove(header::CONTENT_LENGTH);
    let mut resp = Response::from_parts(parts, Body::from(gz));
    mark_gzip(&mut resp);
    resp
}

/// The global budget of answer bytes in flight (built and not yet sent), in KiB permits.
#[derive(Debug)]
pub struct OutputBudget {
    permits: Arc<Semaphore>,
    kib: u32,
    wait: Duration,
}

impl OutputBudget {
    /// A budget of `bytes`; an answer waits at most `wait` for room.
    pub fn new(bytes: u64, wait: Duration) -> Self {
        let kib = u32::try_from((bytes / 1024).max(1)).unwrap_or(u32::MAX >> 3);
        OutputBudget {
            permits: Arc::new(Semaphore::new(kib as usize)),
            kib,
            wait,
        }
    }
    /// The budget's gauges in Prometheus text.
    pub fn exposition(&self) -> String {
        format!(
            "# HELP bridge_answer_bytes_in_flight Bytes of answers built and not yet sent (KiB granularity).\n\
             # TYPE bridge_answer_bytes_in_flight gauge\n\
             bridge_answer_bytes_in_flight {}\n\
             # HELP bridge_answer_bytes_budget Bound of bridge_answer_bytes_in_flight.\n\
             # TYPE bridge_answer_bytes_budget gauge\n\
             bridge_answer_bytes_budget {}\n",
            self.in_flight_kib() * 1024,
            u64::from(self.kib) * 1024
        )
    }
    /// KiB of answers in flight now.
    pub fn in_flight_kib(&self) -> u64 {
        u64::from(self.kib) - self.permits.available_permits() as u64
    }
    /// Room for an answer of `len` bytes (an answer larger than the whole budget waits for all
    /// of it), or a 503 when there is none within the wait. The wait never runs past the
    /// request's deadline (`left` of it remains): a 504 then, never a late answer.
    pub async fn reserve(
        &self,
        len: usize,
        left: Duration,
        deadline: Duration,
    ) -> Result<OwnedSemaphorePermit, Problem> {
        let need = u32::try_from(len.div_ceil(1024))
            .unwrap_or(u32::MAX)
            .clamp(1, self.kib);
        let wait = self.wait.min(left);
        match tokio::time::timeout(wait, self.permits.clone().acquire_many_owned(need)).await {
            Ok(Ok(p)) => Ok(p),
            _ if wait < self.wait => Err(Problem::deadline(deadline.as_secs_f64())),
            _ => Err(Problem::overloaded(
                "too many large answers are waiting for their clients to read them; retry later",
                1,
            )),
        }
    }
}

/// Keeps `permit` until the response body is dropped (sent in full, or its connection gone).
pub fn hold(resp: Response, permit: OwnedSemaphorePermit) -> Response {
    resp.map(|b| {
        Body::new(Held {
            inner: b,
            _permit: permit,
        })
    })
}

/// A body that keeps a permit while it lives; everything else is the inner body's (its exact
/// size too, so the answer keeps its Content-Length).
struct Held {
    inner: Body,
    _permit: OwnedSemaphorePermit,
}

impl HttpBody for Held {
    type Data = Bytes;
    type Error = axum::Error;
    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Bytes>, axum::Error>>> {
        Pin::new(&mut self.inner).poll_frame(cx)
    }
    fn is_end_stream(&self) -> bool {
        self.inner.is_end_stream()
    }
    fn size_hint(&self) -> SizeHint {
        self.inner.size_hint()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gzip_is_asked_by_coding_and_q() {
        let h = |v: &str| {
            let mut m = HeaderMap::new();
            m.insert(header::ACCEPT_ENCODING, HeaderValue::from_str(v).unwrap());
            m
        };
        assert!(wants_gzip(&h("gzip")));
        assert!(wants_gzip(&h("br, gzip;q=0.5")));
        assert!(wants_gzip(&h("*")));
        assert!(!wants_gzip(&h("gzip;q=0")));
        assert!(!wants_gzip(&h("br, identity")));
        assert!(!wants_gzip(&HeaderMap::new()));
    }

    #[test]
    fn small_answers_are_left_to_the_layer() {
        let (b, z) = encode(b"{}".to_vec(), true);
        assert!(!z && b == b"{}");
        let big = vec![b'7'; POOL_GZIP_MIN * 4];
        let (b, z) = encode(big.clone(), true);
        assert!(z && b.len() < big.len());
        let (b, z) = encode(big.clone(), false);
        assert!(!z && b == big);
    }

    #[tokio::test]
    async fn the_budget_bounds_answers_in_flight() {
        let budget = OutputBudget::new(64 << 10, Duration::from_millis(50));
        let (left, deadline) = (Duration::from_secs(30), Duration::from_secs(30));
        let a = budget.reserve(40 << 10, left, deadline).await.unwrap();
        assert_eq!(budget.in_flight_kib(), 40);
        // No room for another 40 KiB: 503 after the wait.
        let p = budget.reserve(40 << 10, left, deadline).await.unwrap_err();
        assert_eq!(p.status.as_u16(), 503);
        // Unless the deadline comes first: 504.
        let p = budget
            .reserve(40 << 10, Duration::from_millis(10), deadline)
            .await
            .unwrap_err();
        assert_eq!(p.status.as_u16(), 504);
        // An answer larger than the whole budget waits for all of it, then runs alone.
        drop(a);
        let b = budget.reserve(1 << 30, left, deadline).await.unwrap();
        assert_eq!(budget.in_flight_kib(), 64);
        drop(b);
        assert_eq!(budget.in_flight_kib(), 0);
    }
}
