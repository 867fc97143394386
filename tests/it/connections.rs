//! The connection layer on a real socket (loopback, random port): header-read and idle
//! timeouts, the connection cap, and a shutdown that ends whatever the clients do. Timeouts are
//! short here; every bound asserted is generous (no test measures speed).

use bridge_dynamics::http::server::{ServerOptions, serve_with};
use bridge_dynamics::http::{AppState, Config};
use std::net::SocketAddr;
use std::time::{Duration, Instant};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

struct Server {
    addr: SocketAddr,
    stop: Option<oneshot::Sender<()>>,
    task: JoinHandle<std::io::Result<()>>,
}

impl Server {
    async fn start(options: ServerOptions) -> Server {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let (tx, rx) = oneshot::channel::<()>();
        let st = AppState::new(Config::default());
        let task = tokio::spawn(serve_with(listener, st, options, async move {
            let _ = rx.await;
        }));
        Server {
            addr,
            stop: Some(tx),
            task,
        }
    }
    /// Signals shutdown and returns how long serving took to end.
    async fn stop(mut self) -> Duration {
        let t0 = Instant::now();
        self.stop.take().unwrap().send(()).unwrap();
        tokio::time::timeout(Duration::from_secs(30), self.task)
            .await
            .expect("serve did not end")
            .unwrap()
            .unwrap();
        t0.elapsed()
    }
}

fn short() -> ServerOptions {
    ServerOptions {
        header_read_timeout: Duration::from_millis(400),
        idle_timeout: Duration::from_millis(2500),
        write_timeout: Duration::from_secs(5),
        max_connections: 64,
        backlog: 128,
        drain: Duration::from_secs(20),
    }
}

/// Reads until the server closes (or `limit` passes: then panics); returns the bytes.
async fn read_until_closed(s: &mut TcpStream, limit: Duration) -> Vec<u8> {
    let mut buf = Vec::new();
    match tokio::time::timeout(limit, s.read_to_end(&mut buf)).await {
        Ok(_) => buf,
        Err(_) => panic!("the server kept the connection open for {limit:?}"),
    }
}

/// One GET on an open connection; returns the head and body text (reads one response).
async fn get_on(s: &mut TcpStream, path: &str) -> String {
    s.write_all(format!("GET {path} HTTP/1.1\r\nhost: x\r\n\r\n").as_bytes())
        .await
        .unwrap();
    let mut buf = vec![0u8; 64 << 10];
    let mut got = Vec::new();
    loop {
        let n = tokio::time::timeout(Duration::from_secs(10), s.read(&mut buf))
            .await
            .expect("no answer")
            .unwrap();
        assert!(n > 0, "closed before the answer");
        got.extend_from_slice(&buf[..n]);
        let text = String::from_utf8_lossy(&got).to_string();
        if let Some(i) = text.find("\r\n\r\n") {
            let len: usize = text[..i]
                .lines()
                .find_map(|l| {
                    l.to_ascii_lowercase()
                        .strip_prefix("content-length:")
                        .map(|v| v.trim().parse().unwrap())
                })
                .unwrap_or(0);
            if got.len() >= i + 4 + len {
                return text;
            }
        }
    }
}

#[tokio::test]
async fn a_half_sent_head_is_closed_after_the_header_timeout() {
    let srv = Server::start(short()).await;
    let mut s = TcpStream::connect(srv.addr).await.unwrap();
    s.write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\nx-slow:")
        .await
        .unwrap();
    let t0 = Instant::now();
    let _ = read_until_closed(&mut s, Duration::from_secs(15)).await;
    assert!(t0.elapsed() >= Duration::from_millis(300));
    // The server still answers others.
    let mut s2 = TcpStream::connect(srv.addr).await.unwrap();
    assert!(
        get_on(&mut s2, "/healthz")
            .await
            .starts_with("HTTP/1.1 200")
    );
    srv.stop().await;
}

#[tokio::test]
async fn a_connect_only_connection_is_closed_after_the_header_timeout() {
    let srv = Server::start(short()).await;
    let mut s = TcpStream::connect(srv.addr).await.unwrap();
    let _ = read_until_closed(&mut s, Duration::from_secs(15)).await;
    srv.stop().await;
}

#[tokio::test]
async fn a_head_trickled_byte_by_byte_is_cut_at_the_header_timeout() {
    let srv = Server::start(short()).await;
    let mut s = TcpStream::connect(srv.addr).await.unwrap();
    let head = b"GET /healthz HTTP/1.1\r\nhost: x\r\nx-pad: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\r\n\r\n";
    let t0 = Instant::now();
    let mut closed = false;
    for b in head {
        if s.write_all(&[*b]).await.is_err() {
            closed = true;
            break;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
        if t0.elapsed() > Duration::from_secs(15) {
            break;
        }
    }
    if !closed {
        let got = read_until_closed(&mut s, Duration::from_secs(15)).await;
        assert!(
            !String::from_utf8_lossy(&got).starts_with("HTTP/1.1 200"),
            "a head trickled over {:?} was served",
            t0.elapsed()
        );
    }
    srv.stop().await;
}

#[tokio::test]
async fn keep_alive_outlives_the_header_timeout_and_ends_at_the_idle_timeout() {
    let srv = Server::start(short()).await;
    let mut s = TcpStream::connect(srv.addr).await.unwrap();
    assert!(get_on(&mut s, "/healthz").await.starts_with("HTTP/1.1 200"));
    // Idle for longer than the header timeout, shorter than the idle timeout: still open.
    tokio::time::sleep(Duration::from_millis(1000)).await;
    assert!(get_on(&mut s, "/healthz").await.starts_with("HTTP/1.1 200"));
    let t0 = Instant::now();
    let _ = read_until_closed(&mut s, Duration::from_secs(20)).await;
    assert!(
        t0.elapsed() >= Duration::from_millis(2000),
        "{:?}",
        t0.elapsed()
    );
    srv.stop().await;
}

#[tokio::test]
async fn connections_beyond_the_cap_get_a_503_problem() {
    let srv = Server::start(ServerOptions {
        max_connections: 2,
        header_read_timeout: Duration::from_secs(20),
        ..short()
    })
    .await;
    let mut held = Vec::new();
    for _ in 0..2 {
        let mut s = TcpStream::connect(srv.addr).await.unwrap();
        assert!(get_on(&mut s, "/healthz").await.starts_with("HTTP/1.1 200"));
        held.push(s);
    }
    let mut s = TcpStream::connect(srv.addr).await.unwrap();
    let _ = s
        .write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n")
        .await;
    let got = read_until_closed(&mut s, Duration::from_secs(10)).await;
    let text = String::from_utf8_lossy(&got);
    assert!(text.starts_with("HTTP/1.1 503"), "{text}");
    assert!(text.contains("application/problem+json"), "{text}");
    assert!(
        text.to_ascii_lowercase().contains("retry-after: 1"),
        "{text}"
    );
    // A slot frees: served again.
    drop(held.pop());
    let mut ok = false;
    for _ in 0..50 {
        let mut s = TcpStream::connect(srv.addr).await.unwrap();
        if get_on(&mut s, "/healthz").await.starts_with("HTTP/1.1 200") {
            ok = true;
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    assert!(ok, "no slot freed after a client left");
    let mut m = TcpStream::connect(srv.addr).await;
    drop(held);
    if let Ok(m) = m.as_mut() {
        let t = get_on(m, "/metrics").await;
        if t.starts_with("HTTP/1.1 200") {
            assert!(t.contains("bridge_connections_refused_total"), "{t}");
        }
    }
    srv.stop().await;
}

#[tokio::test]
async fn shutdown_ends_at_once_with_half_open_and_idle_connections() {
    // A long drain: only requests in flight may use it; these connections have none.
    let srv = Server::start(ServerOptions {
        header_read_timeout: Duration::from_secs(60),
        idle_timeout: Duration::from_secs(60),
        drain: Duration::from_secs(60),
        ..short()
    })
    .await;
    let mut half = TcpStream::connect(srv.addr).await.unwrap();
    half.write_all(b"GET /healthz HTTP/1.1\r\nhost:")
        .await
        .unwrap();
    let _connect_only = TcpStream::connect(srv.addr).await.unwrap();
    let mut idle = TcpStream::connect(srv.addr).await.unwrap();
    assert!(
        get_on(&mut idle, "/healthz")
            .await
            .starts_with("HTTP/1.1 200")
    );
    tokio::time::sleep(Duration::from_millis(200)).await;
    let took = srv.stop().await;
    assert!(took < Duration::from_secs(20), "shutdown took {took:?}");
    let _ = read_until_closed(&mut half, Duration::from_secs(10)).await;
    let _ = read_until_closed(&mut idle, Duration::from_secs(10)).await;
}

#[tokio::test]
async fn shutdown_lets_a_request_in_flight_finish_then_ends_at_the_drain_time() {
    let srv = Server::start(ServerOptions {
        header_read_timeout: Duration::from_secs(60),
        drain: Duration::from_secs(2),
        ..short()
    })
    .await;
    let addr = srv.addr;
    // In flight: a POST whose body never arrives in full.
    let mut stalled = TcpStream::connect(addr).await.unwrap();
    stalled
        .write_all(
            b"POST /modes HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n\
              content-length: 1000\r\n\r\n{\"bridge\":",
        )
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    let took = srv.stop().await;
    // Ends by the drain time (2 s) plus the close, long before the request timeout (40 s).
    assert!(took < Duration::from_secs(15), "shutdown took {took:?}");
    let _ = read_until_closed(&mut stalled, Duration::from_secs(10)).await;
    // The listener is closed.
    assert!(
        TcpStream::connect(addr).await.is_err() || get_on_closed(addr).await,
        "still accepting after shutdown"
    );
}

async fn get_on_closed(addr: SocketAddr) -> bool {
    let Ok(mut s) = TcpStream::connect(addr).await else {
        return true;
    };
    let _ = s
        .write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n")
        .await;
    let mut buf = Vec::new();
    matches!(
        tokio::time::timeout(Duration::from_secs(5), s.read_to_end(&mut buf)).await,
        Ok(Ok(0)) | Ok(Err(_))
    )
}

/// Connects with a small receive buffer, so that the server's writes wait for the reader.
async fn slow_reader(addr: SocketAddr) -> TcpStream {
    let sock = tokio::net::TcpSocket::new_v4().unwrap();
    sock.set_recv_buffer_size(32 << 10).unwrap();
    sock.connect(addr).await.unwrap()
}

/// Reads a whole `connection: close` answer at about `rate` bytes per second; its length.
async fn read_slowly(s: &mut TcpStream, rate: usize) -> usize {
    let mut total = 0;
    let mut buf = vec![0u8; rate / 10];
    loop {
        let n = tokio::time::timeout(Duration::from_secs(20), s.read(&mut buf))
            .await
            .expect("stalled")
            .unwrap_or(0);
        if n == 0 {
            return total;
        }
        total += n;
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

const BUNDLE: &[u8] =
    b"GET /docs/swagger-ui-bundle.js HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n";

async fn bundle_len(addr: SocketAddr) -> usize {
    let mut s = TcpStream::connect(addr).await.unwrap();
    s.write_all(BUNDLE).await.unwrap();
    read_until_closed(&mut s, Duration::from_secs(20))
        .await
        .len()
}

#[tokio::test]
async fn a_slow_reader_gets_a_whole_answer_that_outlasts_the_idle_timeout() {
    let srv = Server::start(short()).await;
    let full = bundle_len(srv.addr).await;
    assert!(full > 1_000_000, "{full}");
    let mut s = slow_reader(srv.addr).await;
    s.write_all(BUNDLE).await.unwrap();
    let t0 = Instant::now();
    // About 4 s of reading at 400 KB/s, past the idle timeout (2.5 s) once the body is queued.
    let got = read_slowly(&mut s, 400_000).await;
    assert_eq!(got, full, "cut after {:?}", t0.elapsed());
    srv.stop().await;
}

#[tokio::test]
async fn shutdown_lets_an_answer_being_written_finish() {
    let srv = Server::start(ServerOptions {
        drain: Duration::from_secs(20),
        ..short()
    })
    .await;
    let full = bundle_len(srv.addr).await;
    let mut s = slow_reader(srv.addr).await;
    s.write_all(BUNDLE).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    let stop = tokio::spawn(srv.stop());
    let got = read_slowly(&mut s, 400_000).await;
    assert_eq!(got, full, "the answer was cut by the shutdown");
    let took = stop.await.unwrap();
    assert!(took < Duration::from_secs(20), "{took:?}");
}

#[tokio::test]
async fn a_client_that_does_not_read_is_dropped_after_the_write_timeout() {
    let srv = Server::start(ServerOptions {
        write_timeout: Duration::from_secs(1),
        ..short()
    })
    .await;
    // About 40 MB of JSON, far more than the socket buffers hold.
    let mut body = bridge_dynamics::http::examples::get("innoshima-response")
        .unwrap()
        .body
        .clone();
    body["points"] = (0..100)
        .map(|i| serde_json::json!({"span": 2, "x": 7.7 * i as f64}))
        .collect();
    body["samples"] = 3000.into();
    body["free_samples"] = 900.into();
    body["moments"] = true.into();
    body["accelerations"] = true.into();
    let body = serde_json::to_vec(&body).unwrap();
    let sock = tokio::net::TcpSocket::new_v4().unwrap();
    sock.set_recv_buffer_size(4 << 10).unwrap();
    let mut s = sock.connect(srv.addr).await.unwrap();
    s.write_all(
        format!(
            "POST /response HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n\
             content-length: {}\r\n\r\n",
            body.len()
        )
        .as_bytes(),
    )
    .await
    .unwrap();
    s.write_all(&body).await.unwrap();
    // Never read; the server gives up on the write and counts it.
    let mut dropped = false;
    for _ in 0..120 {
        tokio::time::sleep(Duration::from_millis(250)).await;
        let mut m = TcpStream::connect(srv.addr).await.unwrap();
        let t = get_on(&mut m, "/metrics").await;
        if t.contains("bridge_connections_timed_out_total 1") {
            dropped = true;
            break;
        }
    }
    assert!(dropped, "a client that never reads was kept");
    // What it can still read ends well short of the answer, with the close.
    let got = read_until_closed(&mut s, Duration::from_secs(20)).await;
    assert!(got.len() < 30_000_000, "{} bytes", got.len());
    // The streamed answer's writer stopped and gave its share of the output budget back.
    let mut released = false;
    for _ in 0..40 {
        let mut m = TcpStream::connect(srv.addr).await.unwrap();
        if get_on(&mut m, "/metrics")
            .await
            .contains("bridge_answer_bytes_in_flight 0\n")
        {
            released = true;
            break;
        }
        tokio::time::sleep(Duration::from_millis(250)).await;
    }
    assert!(released, "the dropped answer still holds the budget");
    srv.stop().await;
}

/// A streamed answer is bound by the request's deadline: a client that reads too slowly to take
/// it in time gets a truncated body (the chunked body's last chunk never comes) and the
/// connection closed, soon after the deadline, however long the write timeout.
#[tokio::test]
async fn a_streamed_answer_is_cut_at_the_deadline() {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let (tx, rx) = oneshot::channel::<()>();
    let st = AppState::new(Config {
        deadline: Duration::from_secs(3),
        ..Config::default()
    });
    let options = ServerOptions {
        write_timeout: Duration::from_secs(60),
        idle_timeout: Duration::from_secs(60),
        ..short()
    };
    let task = tokio::spawn(serve_with(listener, st, options, async move {
        let _ = rx.await;
    }));
    let mut body = bridge_dynamics::http::examples::get("innoshima-response")
        .unwrap()
        .body
        .clone();
    body["points"] = (0..100)
        .map(|i| serde_json::json!({"span": 2, "x": 7.7 * i as f64}))
        .collect();
    body["samples"] = 3000.into();
    body["accelerations"] = true.into();
    let body = serde_json::to_vec(&body).unwrap();
    let mut s = slow_reader(addr).await;
    s.write_all(
        format!(
            "POST /response HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n\
             connection: close\r\ncontent-length: {}\r\n\r\n",
            body.len()
        )
        .as_bytes(),
    )
    .await
    .unwrap();
    s.write_all(&body).await.unwrap();
    let t0 = Instant::now();
    // 200 KB/s: the answer (about 20 MB) would take minutes.
    let got = read_slowly(&mut s, 200_000).await;
    let took = t0.elapsed();
    assert!(took < Duration::from_secs(30), "{took:?}");
    assert!(got > 0 && got < 15_000_000, "{got} bytes");
    let _ = tx.send(());
    let _ = tokio::time::timeout(Duration::from_secs(30), task).await;
}
