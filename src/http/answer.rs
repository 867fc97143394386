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
//! * **large answers streamed**: an answer of at least [`STREAM_MIN_SCALARS`] values is not
//!   built whole: once the job has its result (and its pool worker is free), the result is
//!   serialised (and gzip'd when asked) on the blocking pool in chunks of 64 KiB, at most four
//!   of them waiting for the client ([`Rendered::Stream`]). A slow client slows the writer (the
//!   bytes in flight stay bounded); the result itself counts against the output budget until
//!   the body is sent or dropped. The request's deadline still applies: past it (or when the
//!   client goes), the writer stops and the connection is closed before the body's end, which
//!   a client sees as a truncated answer (a chunked body without its last chunk). A streamed
//!   answer has no `Content-Length`; a whole one keeps it.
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
/// Answers of at least this many values (numbers, strings) are streamed (about a megabyte of
/// JSON).
pub const STREAM_MIN_SCALARS: usize = 50_000;
/// The chunks of a streamed answer.
const CHUNK: usize = 64 << 10;
/// Chunks of a streamed answer waiting for the client, at most.
const CHUNKS_IN_FLIGHT: usize = 4;
/// Bytes a streamed answer holds besides its source: its chunks (in flight, being filled) and
/// the gzip state.
pub const STREAM_BUFFERS: usize = CHUNK * (CHUNKS_IN_FLIGHT + 2) + (256 << 10);
/// The memory of a result per value of its answer (a number in a `Vec<f64>`), for the budget.
const BYTES_PER_SCALAR: usize = 8;

/// Writes an answer's body.
pub type Writer = Box<dyn FnOnce(&mut dyn Write) -> std::io::Result<()> + Send>;

/// A job's answer body: built whole, or written as it is sent.
pub enum Rendered {
    /// The bytes.
    Whole(Vec<u8>),
    /// A writer of the body from a result of about `held` bytes.
    Stream { held: usize, write: Writer },
}

impl Rendered {
    /// A JSON answer, streamed when large; `non_finite()` when a number is NaN or infinite
    /// (serde_json would write `null`).
    pub fn json<T: serde::Serialize + Send + 'static>(
        dto: T,
        non_finite: impl FnOnce() -> Problem,
    ) -> Result<Rendered, Problem> {
        let n = super::finite::scalars(&dto).map_err(|_| non_finite())?;
        Rendered::text(n, json_writer(dto))
    }

    /// A text answer of `scalars` values written by `write`, streamed when large.
    pub fn text(scalars: usize, write: Writer) -> Result<Rendered, Problem> {
        if scalars < STREAM_MIN_SCALARS {
            let mut v = Vec::new();
            // Writing to memory fails only with the writer's own error (a serialiser's).
            write(&mut v).map_err(|e| Problem::internal(e.to_string()))?;
            Ok(Rendered::Whole(v))
        } else {
            Ok(Rendered::Stream {
                held: scalars.saturating_mul(BYTES_PER_SCALAR),
                write,
            })
        }
    }

    /// The whole body (a stream of progress lines embeds it in its last line).
    pub fn into_bytes(self) -> std::io::Result<Vec<u8>> {
        match self {
            Rendered::Whole(v) => Ok(v),
            Rendered::Stream { write, .. } => {
                let mut v = Vec::new();
                write(&mut v)?;
                Ok(v)
            }
        }
    }

    /// A whole body gzip'd when asked and large enough (call it on the pool: see [`encode`]);
    /// a stream is gzip'd as it is written.
    pub fn encode(self, gzip: bool) -> Encoded {
        match self {
            Rendered::Whole(v) => {
                let (body, gzipped) = encode(v, gzip);
                Encoded::Whole { body, gzipped }
            }
            Rendered::Stream { held, write } => Encoded::Stream { held, write, gzip },
        }
    }
}

/// The writer of `dto` as JSON.
pub fn json_writer<T: serde::Serialize + Send + 'static>(dto: T) -> Writer {
    Box::new(move |w| serde_json::to_writer(w, &dto).map_err(std::io::Error::other))
}

/// A [`Rendered`] answer after the pool's part of its encoding.
pub enum Encoded {
    /// The bytes, and whether they are gzip'd.
    Whole { body: Vec<u8>, gzipped: bool },
    /// To be written (and gzip'd when `gzip`) as it is sent.
    Stream {
        held: usize,
        write: Writer,
        gzip: bool,
    },
}

/// A streamed body: `write` run on the blocking pool into chunks sent as the client takes them,
/// gzip'd when `gzip`. Past `until` (the request's deadline), or once the client is gone, the
/// writer stops and the body ends in an error (the connection is closed before its end).
pub fn stream_body(write: Writer, gzip: bool, until: std::time::Instant) -> Body {
    let (tx, mut rx) = tokio::sync::mpsc::channel::<std::io::Result<Bytes>>(CHUNKS_IN_FLIGHT);
    let handle = tokio::runtime::Handle::current();
    tokio::task::spawn_blocking(move || {
        let chunks = Chunks {
            tx: tx.clone(),
            buf: Vec::with_capacity(CHUNK),
            until,
            handle,
        };
        let written = if gzip {
            let mut z = flate2::write::GzEncoder::new(chunks, flate2::Compression::fast());
            write(&mut z)
                .and_then(|()| z.finish())
                .and_then(Chunks::last)
        } else {
            let mut chunks = chunks;
            write(&mut chunks).and_then(|()| chunks.last())
        };
        if let Err(e) = written {
            // The body ends in an error, not cleanly: the client must not take a truncated
            // answer for a whole one.
            let _ = tx.blocking_send(Err(e));
        }
    });
    Body::from_stream(futures_util::stream::poll_fn(move |cx| rx.poll_recv(cx)))
}

/// The writer of a streamed body: full chunks go to the body as the client takes them.
struct Chunks {
    tx: tokio::sync::mpsc::Sender<std::io::Result<Bytes>>,
    buf: Vec<u8>,
    until: std::time::Instant,
    handle: tokio::runtime::Handle,
}

impl Chunks {
    /// Sends the chunk filled so far, waiting for room until the deadline.
    fn send(&mut self) -> std::io::Result<()> {
        let chunk = Bytes::from(std::mem::replace(&mut self.buf, Vec::with_capacity(CHUNK)));
        let left = self
            .until
            .saturating_duration_since(std::time::Instant::now());
        let tx = &self.tx;
        match self
            .handle
            .block_on(async { tokio::time::timeout(left, tx.send(Ok(chunk))).await })
        {
            Ok(Ok(())) => Ok(()),
            Ok(Err(_)) => Err(std::io::Error::new(
                std::io::ErrorKind::BrokenPipe,
                "the client went away",
            )),
            Err(_) => Err(std::io::Error::new(
                std::io::ErrorKind::TimedOut,
                "the request's deadline passed while its answer was being sent",
            )),
        }
    }

    /// Sends what is left.
    fn last(mut self) -> std::io::Result<()> {
        if self.buf.is_empty() {
            Ok(())
        } else {
            self.send()
        }
    }
}

impl Write for Chunks {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.buf.extend_from_slice(data);
        if self.buf.len() >= CHUNK {
            self.send()?;
        }
        Ok(data.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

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
