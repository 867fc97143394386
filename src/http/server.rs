//! The connection layer: an accept loop over hyper-util's connection builder with the router as
//! the service (axum's `serve` sets no timer), so that every connection is bounded:
//!
//! * **header-read timeout** (default 10 s): a connection that has not finished a request head
//!   this long after its first byte (or after it was accepted, for its first request) is closed;
//! * **idle keep-alive timeout** (default 60 s): a kept-alive connection with no request in
//!   flight and no byte received this long is closed;
//! * **write timeout** (default 30 s): a response whose bytes the client has not taken for this
//!   long (a reader that stopped reading) is abandoned and the connection closed;
//! * **a cap on open connections** (default 4096, lowered to the process's file-descriptor limit
//!   less a reserve): beyond it a connection is answered at once with a 503 problem and closed,
//!   or, when even the few refusal slots are taken, closed on accept;
//! * **a listen backlog** of its own (default 1024; the kernel caps it at `somaxconn`).
//!
//! Hyper's own `header_read_timeout` restarts its clock as soon as a response is written, so it
//! would close every idle keep-alive connection at the header timeout; here it is only a backstop
//! at the longer of the two timeouts, and each connection's watchdog applies the rules above from
//! what it sees: bytes read, requests in flight, writes that make no progress.
//!
//! **Shutdown** (the `shutdown` future resolves): the listener closes at once (no new
//! connection), new jobs are refused, connections without a request in flight (idle, half-sent
//! heads, connect-only) are closed at once, the others finish their request (keep-alive off) for
//! at most `drain` (the job deadline), after which every connection still open is closed. So
//! [`serve_with`] returns within `drain` plus a tick of the signal, whatever the clients do.

use super::guards::RateLimited;
use super::state::AppState;
use axum::Router;
use axum::body::{Body, Bytes, HttpBody};
use axum::extract::Request;
use hyper::body::{Frame, Incoming, SizeHint};
use hyper_util::rt::{TokioExecutor, TokioIo, TokioTimer};
use hyper_util::server::conn::auto;
use std::io;
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};
use tokio::io::{AsyncRead, AsyncWrite, AsyncWriteExt, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore, watch};
use tower::ServiceExt;

/// Connection limits of the server.
#[derive(Debug, Clone)]
pub struct ServerOptions {
    /// A request head must be complete this long after its first byte (or after the connection
    /// was accepted, for its first request).
    pub header_read_timeout: Duration,
    /// A kept-alive connection with nothing in flight is closed after this long without a byte.
    pub idle_timeout: Duration,
    /// A response the client takes no byte of for this long is abandoned.
    pub write_timeout: Duration,
    /// Open connections at most (see [`effective_max_connections`]).
    pub max_connections: usize,
    /// Listen backlog (pending, not yet accepted connections).
    pub backlog: u32,
    /// After the shutdown signal, requests in flight get this long to finish.
    pub drain: Duration,
}

impl Default for ServerOptions {
    fn default() -> Self {
        ServerOptions {
            header_read_timeout: Duration::from_secs(10),
            idle_timeout: Duration::from_secs(60),
            write_timeout: Duration::from_secs(30),
            max_connections: 4096,
            backlog: 1024,
            drain: Duration::from_secs(30),
        }
    }
}

/// File descriptors kept free of connections (listener, epoll, stdio, refusals, logs).
pub const FD_RESERVE: u64 = 64;
/// Connections answered with a 503 and closed at the same time, at most, beyond the cap.
const REFUSAL_SLOTS: usize = 32;

/// The soft limit on open files of this process, where the platform tells it.
pub fn open_files_limit() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max open files"))?;
    let soft = line.split_whitespace().nth(3)?;
    soft.parse().ok()
}

/// The connection cap actually applied: the configured one, lowered so that connections
/// (plus a reserve) always fit the file-descriptor limit; at least 1.
pub fn effective_max_connections(configured: usize) -> usize {
    let by_fds =
        open_files_limit().map_or(usize::MAX, |l| l.saturating_sub(FD_RESERVE).max(1) as usize);
    configured.min(by_fds).max(1)
}

/// A listener on `addr` (host:port, resolved) with the given backlog and `SO_REUSEADDR`.
pub async fn bind(addr: &str, backlog: u32) -> io::Result<TcpListener> {
    let mut last = io::Error::new(io::ErrorKind::InvalidInput, "no address to bind");
    for a in tokio::net::lookup_host(addr).await? {
        let socket = if a.is_ipv4() {
            tokio::net::TcpSocket::new_v4()?
        } else {
            tokio::net::TcpSocket::new_v6()?
        };
        socket.set_reuseaddr(true)?;
        match socket.bind(a).and_then(|()| socket.listen(backlog)) {
            Ok(l) => return Ok(l),
            Err(e) => last = e,
        }
    }
    Err(last)
}

/// What the server is doing, for its connections.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Serving,
    Draining,
    Closing,
}

/// Serves until `shutdown` resolves with the default connection limits ([`serve_with`] for
/// others); then refuses new jobs, closes idle connections and lets in-flight requests
/// finish within the job deadline.
pub async fn serve(
    listener: tokio::net::TcpListener,
    state: Arc<AppState>,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let options = ServerOptions {
        drain: state.config.deadline,
        ..ServerOptions::default()
    };
    serve_with(listener, state, options, shutdown).await
}

/// Serves `app`'s state until `shutdown` resolves, then drains (see the module documentation).
pub async fn serve_with(
    listener: TcpListener,
    state: Arc<AppState>,
    options: ServerOptions,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
) -> io::Result<()> {
    let app = super::router(state.clone());
    let cap = effective_max_connections(options.max_connections);
    let slots = Arc::new(Semaphore::new(cap));
    let refusals = Arc::new(Semaphore::new(REFUSAL_SLOTS));
    let (phase_tx, phase_rx) = watch::channel(Phase::Serving);
    let options = Arc::new(options);
    let mut errors = RateLimited::new(Duration::from_secs(5));
    tokio::pin!(shutdown);
    loop {
        let accepted = tokio::select! {
            () = &mut shutdown => break,
            a = listener.accept() => a,
        };
        let stream = match accepted {
            Ok((s, _)) => s,
            Err(e) => {
                // Out of descriptors or memory, or a connection reset before accept: never spin.
                if let Some(skipped) = errors.allow() {
                    tracing::warn!(error = %e, skipped, "accept failed");
                }
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let _ = stream.set_nodelay(true);
        match slots.clone().try_acquire_owned() {
            Ok(permit) => {
                state.metrics.connection_opened();
                tokio::spawn(connection(
                    stream,
                    app.clone(),
                    state.clone(),
                    options.clone(),
                    phase_rx.clone(),
                    permit,
                ));
            }
            Err(_) => {
                state.metrics.connection_refused();
                if let Ok(p) = refusals.clone().try_acquire_owned() {
                    tokio::spawn(refuse(stream, p));
                }
                // else: dropped, closed at once.
            }
        }
    }
    drop(listener);
    state.jobs.begin_shutdown();
    tracing::info!(
        open_connections = cap - slots.available_permits(),
        drain_s = options.drain.as_secs_f64(),
        "shutting down: listener closed, idle connections closed, in-flight requests finishing"
    );
    let _ = phase_tx.send(Phase::Draining);
    let all = u32::try_from(cap).unwrap_or(u32::MAX);
    if tokio::time::timeout(options.drain, slots.acquire_many(all))
        .await
        .is_err()
    {
        tracing::warn!(
            open_connections = cap - slots.available_permits(),
            "drain time over: closing the connections still open"
        );
        let _ = phase_tx.send(Phase::Closing);
        let _ = tokio::time::timeout(Duration::from_secs(2), slots.acquire_many(all)).await;
    }
    Ok(())
}

/// Answers a connection beyond the cap with a 503 problem and closes it (within about 1.3 s:
/// a refusal slot is not held long by a client that never sends or closes).
async fn refuse(mut stream: TcpStream, _slot: OwnedSemaphorePermit) {
    const BODY: &str = concat!(
        r#"{"type":"/problems/overloaded","#,
        r#""title":"The server is busy","status":503,"#,
        r#""detail":"too many open connections; retry later"}"#
    );
    let head = format!(
        "HTTP/1.1 503 Service Unavailable\r\ncontent-type: application/problem+json\r\n\
         retry-after: 1\r\nconnection: close\r\ncontent-length: {}\r\n\r\n{BODY}",
        BODY.len()
    );
    let write = async {
        stream.write_all(head.as_bytes()).await?;
        stream.shutdown().await
    };
    if tokio::time::timeout(Duration::from_secs(1), write)
        .await
        .is_ok()
    {
        // Read what the client sent, so that closing does not reset the answer away.
        let mut sink = [0u8; 4096];
        let drain = async {
            use tokio::io::AsyncReadExt;
            let mut total = 0usize;
            while total < 64 << 10 {
                match stream.read(&mut sink).await {
                    Ok(0) | Err(_) => break,
                    Ok(n) => total += n,
                }
            }
        };
        let _ = tokio::time::timeout(Duration::from_millis(250), drain).await;
    }
}

/// Milliseconds since a connection's start; `NONE` for "not set".
const NONE: u64 = u64::MAX;

/// What one connection's watchdog knows, updated by its I/O and its requests.
#[derive(Debug)]
struct Activity {
    start: Instant,
    /// Requests dispatched and not yet answered in full (their response body not dropped).
    active: AtomicU64,
    /// Requests dispatched so far.
    served: AtomicU64,
    /// When the connection last had nothing in flight.
    idle_since: AtomicU64,
    /// First byte of a request head read while nothing was in flight.
    head_started: AtomicU64,
    /// Since when a write has been waiting for the client to read.
    write_blocked: AtomicU64,
    /// When a write last took bytes.
    last_write: AtomicU64,
}

impl Activity {
    fn new() -> Self {
        Activity {
            start: Instant::now(),
            active: AtomicU64::new(0),
            served: AtomicU64::new(0),
            idle_since: AtomicU64::new(0),
            head_started: AtomicU64::new(NONE),
            write_blocked: AtomicU64::new(NONE),
            last_write: AtomicU64::new(0),
        }
    }
    fn now(&self) -> u64 {
        self.start.elapsed().as_millis() as u64
    }
    fn on_read(&self) {
        if self.active.load(Ordering::SeqCst) == 0 {
            let now = self.now();
            let _ =
                self.head_started
                    .compare_exchange(NONE, now, Ordering::SeqCst, Ordering::SeqCst);
        }
    }
    fn on_request(&self) {
        self.active.fetch_add(1, Ordering::SeqCst);
        self.served.fetch_add(1, Ordering::SeqCst);
        self.head_started.store(NONE, Ordering::SeqCst);
    }
    fn on_answered(&self) {
        if self.active.fetch_sub(1, Ordering::SeqCst) == 1 {
            self.idle_since.store(self.now(), Ordering::SeqCst);
            self.head_started.store(NONE, Ordering::SeqCst);
        }
    }
    fn in_flight(&self) -> bool {
        self.active.load(Ordering::SeqCst) > 0
    }
    /// Nothing in flight and nothing waiting to be written: closing loses no byte.
    fn quiet(&self) -> bool {
        !self.in_flight() && self.write_blocked.load(Ordering::SeqCst) == NONE
    }
    /// Why the connection should be closed now, if it should.
    fn expired(&self, o: &ServerOptions) -> Option<&'static str> {
        let now = self.now();
        let ms = |d: Duration| d.as_millis() as u64;
        let blocked = self.write_blocked.load(Ordering::SeqCst);
        if blocked != NONE {
            // A write waits for the client: only the write timeout applies.
            return (now.saturating_sub(blocked) > ms(o.write_timeout))
                .then_some("write timeout: the client does not read its answer");
        }
        if self.in_flight() {
            return None;
        }
        let head = self.head_started.load(Ordering::SeqCst);
        if head != NONE {
            return (now.saturating_sub(head) > ms(o.header_read_timeout))
                .then_some("header read timeout");
        }
        // The tail of an answer may still be written after its body is done.
        let since = self
            .idle_since
            .load(Ordering::SeqCst)
            .max(self.last_write.load(Ordering::SeqCst));
        let idle = now.saturating_sub(since);
        if self.served.load(Ordering::SeqCst) == 0 {
            (idle > ms(o.header_read_timeout)).then_some("header read timeout (no request)")
        } else {
            (idle > ms(o.idle_timeout)).then_some("idle keep-alive timeout")
        }
    }
}

/// The socket, reporting reads and stalled writes to the watchdog.
struct Watched {
    inner: TcpStream,
    activity: Arc<Activity>,
}

impl AsyncRead for Watched {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        let before = buf.filled().len();
        let r = Pin::new(&mut self.inner).poll_read(cx, buf);
        if matches!(r, Poll::Ready(Ok(()))) && buf.filled().len() > before {
            self.activity.on_read();
        }
        r
    }
}

impl Watched {
    fn note_write<T>(&self, r: &Poll<io::Result<T>>) {
        let w = &self.activity.write_blocked;
        match r {
            Poll::Pending => {
                let _ = w.compare_exchange(
                    NONE,
                    self.activity.now(),
                    Ordering::SeqCst,
                    Ordering::SeqCst,
                );
            }
            Poll::Ready(_) => {
                w.store(NONE, Ordering::SeqCst);
                self.activity
                    .last_write
                    .store(self.activity.now(), Ordering::SeqCst);
            }
        }
    }
}

impl AsyncWrite for Watched {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        let r = Pin::new(&mut self.inner).poll_write(cx, buf);
        self.note_write(&r);
        r
    }
    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        let r = Pin::new(&mut self.inner).poll_write_vectored(cx, bufs);
        self.note_write(&r);
        r
    }
    fn is_write_vectored(&self) -> bool {
        self.inner.is_write_vectored()
    }
    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let r = Pin::new(&mut self.inner).poll_flush(cx);
        self.note_write(&r);
        r
    }
    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.inner).poll_shutdown(cx)
    }
}

/// Decrements the in-flight count when a response body is dropped (sent or abandoned).
struct Answered(Arc<Activity>);

impl Drop for Answered {
    fn drop(&mut self) {
        self.0.on_answered();
    }
}

/// Frames of an answer handed to hyper at most this large: hyper asks for the next one only
/// when its write buffer has room, so an answer's body (and what it holds: the in-flight mark,
/// the output budget) lives until nearly all of it is written, not just queued.
const CHUNK: usize = 64 << 10;

/// A response body cut into frames of at most [`CHUNK`] bytes (zero-copy), marking the request
/// answered when it is dropped.
struct Chunked {
    inner: Body,
    rest: Bytes,
    _answered: Answered,
}

impl HttpBody for Chunked {
    type Data = Bytes;
    type Error = axum::Error;
    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Bytes>, axum::Error>>> {
        if !self.rest.is_empty() {
            let n = self.rest.len().min(CHUNK);
            let head = self.rest.split_to(n);
            return Poll::Ready(Some(Ok(Frame::data(head))));
        }
        match Pin::new(&mut self.inner).poll_frame(cx) {
            Poll::Ready(Some(Ok(frame))) => match frame.into_data() {
                Ok(mut data) if data.len() > CHUNK => {
                    let head = data.split_to(CHUNK);
                    self.rest = data;
                    Poll::Ready(Some(Ok(Frame::data(head))))
                }
                Ok(data) => Poll::Ready(Some(Ok(Frame::data(data)))),
                Err(frame) => Poll::Ready(Some(Ok(frame))),
            },
            other => other,
        }
    }
    fn is_end_stream(&self) -> bool {
        self.rest.is_empty() && self.inner.is_end_stream()
    }
    fn size_hint(&self) -> SizeHint {
        let inner = self.inner.size_hint();
        let rest = self.rest.len() as u64;
        let mut h = SizeHint::new();
        h.set_lower(inner.lower() + rest);
        if let Some(u) = inner.upper() {
            h.set_upper(u + rest);
        }
        h
    }
}

/// One connection: hyper's HTTP/1 state machine, its watchdog and the shutdown phases.
async fn connection(
    stream: TcpStream,
    app: Router,
    state: Arc<AppState>,
    options: Arc<ServerOptions>,
    mut phase: watch::Receiver<Phase>,
    _slot: OwnedSemaphorePermit,
) {
    let activity = Arc::new(Activity::new());
    let io = TokioIo::new(Watched {
        inner: stream,
        activity: activity.clone(),
    });
    let act = activity.clone();
    let service = hyper::service::service_fn(move |req: Request<Incoming>| {
        act.on_request();
        let guard = Answered(act.clone());
        let app = app.clone();
        async move {
            let resp = app.oneshot(req.map(Body::new)).await?;
            Ok::<_, std::convert::Infallible>(resp.map(|b| {
                Body::new(Chunked {
                    inner: b,
                    rest: Bytes::new(),
                    _answered: guard,
                })
            }))
        }
    });
    let mut builder = auto::Builder::new(TokioExecutor::new());
    builder
        .http1()
        .timer(TokioTimer::new())
        .keep_alive(true)
        // A backstop only: hyper restarts it after every response (see the module docs).
        .header_read_timeout(
            options.header_read_timeout.max(options.idle_timeout) + Duration::from_secs(1),
        );
    let conn = builder.serve_connection(io, service);
    tokio::pin!(conn);
    let shortest = options
        .header_read_timeout
        .min(options.idle_timeout)
        .min(options.write_timeout);
    let mut tick = tokio::time::interval(
        (shortest / 4).clamp(Duration::from_millis(50), Duration::from_millis(1000)),
    );
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut draining = false;
    loop {
        tokio::select! {
            r = conn.as_mut() => {
                if let Err(e) = r {
                    tracing::debug!(error = %e, "connection ended with an error");
                }
                break;
            }
            _ = tick.tick() => {
                if let Some(why) = activity.expired(&options) {
                    tracing::debug!(reason = why, "closing connection");
                    state.metrics.connection_timed_out();
                    break;
                }
                if draining && activity.quiet() {
                    break;
                }
            }
            changed = phase.changed() => {
                let now = if changed.is_ok() { *phase.borrow_and_update() } else { Phase::Closing };
                match now {
                    Phase::Serving => {}
                    Phase::Draining => {
                        if activity.quiet() {
                            break;
                        }
                        draining = true;
                        conn.as_mut().graceful_shutdown();
                    }
                    Phase::Closing => break,
                }
            }
        }
    }
    state.metrics.connection_closed();
}
