//! The `bridge-dynamics` binary: flags and env, tracing, bind, graceful shutdown. Nothing else.

use bridge_dynamics::http::{self, AppState, Config};
use clap::{Parser, ValueEnum};
use std::time::Duration;

/// mimalloc: the engine's refinements and the answers' serialisation allocate many small,
/// short-lived buffers, which glibc's allocator serves several times slower.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum LogFormat {
    Text,
    Json,
}

/// Free vibration and moving-load response of suspension bridges (Hayashikawa 1983), over HTTP.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Args {
    /// Address to listen on.
    #[arg(long, env = "BRIDGE_DYNAMICS_ADDR", default_value = "0.0.0.0:8080")]
    addr: String,
    /// Compute workers (concurrent engine jobs); default: the number of cores.
    #[arg(long, env = "BRIDGE_DYNAMICS_WORKERS")]
    workers: Option<usize>,
    /// Jobs that may wait for a worker before requests are refused with 503; default 2 x workers.
    #[arg(long, env = "BRIDGE_DYNAMICS_QUEUE")]
    queue: Option<usize>,
    /// Per-request deadline in seconds.
    #[arg(long, env = "BRIDGE_DYNAMICS_DEADLINE_SECS", default_value_t = 30.0)]
    deadline_secs: f64,
    /// Largest request body in bytes.
    #[arg(long, env = "BRIDGE_DYNAMICS_BODY_LIMIT", default_value_t = 1 << 20)]
    body_limit: usize,
    /// Largest number of modes per request.
    #[arg(long, env = "BRIDGE_DYNAMICS_MAX_MODES", default_value_t = 2000)]
    max_modes: usize,
    /// Largest answer one request may produce, in output values (numbers: JSON array entries,
    /// CSV cells); about 80 bytes each at the peak while the answer is built.
    #[arg(long, env = "BRIDGE_DYNAMICS_MAX_OUTPUT_VALUES", default_value_t = http::state::DEFAULT_MAX_OUTPUT_VALUES)]
    max_output_values: u64,
    /// MiB of answers built and not yet taken by their clients, over all requests; an answer
    /// that finds no room within 5 s is a 503.
    #[arg(long, env = "BRIDGE_DYNAMICS_OUTPUT_BUDGET_MIB", default_value_t = 256)]
    output_budget_mib: u64,
    /// Seconds a client may take to send a request head (from its first byte, or from accept
    /// for the first request); the connection is closed after that.
    #[arg(
        long,
        env = "BRIDGE_DYNAMICS_HEADER_READ_TIMEOUT_SECS",
        default_value_t = 10.0
    )]
    header_read_timeout_secs: f64,
    /// Seconds a kept-alive connection may stay idle (no request in flight, no byte received).
    #[arg(
        long,
        env = "BRIDGE_DYNAMICS_IDLE_TIMEOUT_SECS",
        default_value_t = 60.0
    )]
    idle_timeout_secs: f64,
    /// Seconds a response may wait for a client that does not read it before it is abandoned.
    #[arg(
        long,
        env = "BRIDGE_DYNAMICS_WRITE_TIMEOUT_SECS",
        default_value_t = 30.0
    )]
    write_timeout_secs: f64,
    /// Open connections at most (lowered to the open-files limit less 64); beyond it a new
    /// connection gets a 503 problem and is closed.
    #[arg(long, env = "BRIDGE_DYNAMICS_MAX_CONNECTIONS", default_value_t = 4096)]
    max_connections: usize,
    /// Listen backlog (connections the kernel queues before they are accepted; capped by
    /// net.core.somaxconn).
    #[arg(long, env = "BRIDGE_DYNAMICS_LISTEN_BACKLOG", default_value_t = 1024)]
    listen_backlog: u32,
    /// An origin (scheme://host[:port]) allowed to call the service from a browser (CORS);
    /// repeatable, or comma-separated in the env variable; `*` allows any. Default: none.
    #[arg(
        long = "cors-allow-origin",
        env = "BRIDGE_DYNAMICS_CORS_ALLOW_ORIGIN",
        value_delimiter = ',',
        value_name = "ORIGIN"
    )]
    cors_allow_origin: Vec<String>,
    /// Log format.
    #[arg(
        long,
        env = "BRIDGE_DYNAMICS_LOG_FORMAT",
        value_enum,
        default_value = "text"
    )]
    log_format: LogFormat,
    /// Probe mode for container health checks: GET this http://host:port/path URL, exit 0 on a
    /// 2xx answer within 3 s, 1 otherwise (no server is started).
    #[arg(long, value_name = "URL")]
    probe: Option<String>,
}

/// A minimal HTTP/1.1 GET over TCP (the runtime image has no curl).
fn probe(url: &str) -> bool {
    use std::io::{Read, Write};
    let Some(rest) = url.strip_prefix("http://") else {
        return false;
    };
    let (hostport, path) = rest
        .split_once('/')
        .map_or((rest, "/".to_string()), |(h, p)| (h, format!("/{p}")));
    let timeout = Duration::from_secs(3);
    let Some(addr) = std::net::ToSocketAddrs::to_socket_addrs(hostport)
        .ok()
        .and_then(|mut a| a.next())
    else {
        return false;
    };
    let Ok(mut s) = std::net::TcpStream::connect_timeout(&addr, timeout) else {
        return false;
    };
    let _ = s.set_read_timeout(Some(timeout));
    let _ = s.set_write_timeout(Some(timeout));
    let req = format!("GET {path} HTTP/1.1\r\nHost: {hostport}\r\nConnection: close\r\n\r\n");
    if s.write_all(req.as_bytes()).is_err() {
        return false;
    }
    let mut head = [0u8; 12];
    s.read_exact(&mut head).is_ok() && head.starts_with(b"HTTP/1.1 2")
}

fn main() -> std::io::Result<()> {
    let args = Args::parse();
    if let Some(url) = &args.probe {
        std::process::exit(if probe(url) { 0 } else { 1 });
    }
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt().with_env_filter(filter);
    match args.log_format {
        LogFormat::Text => builder.init(),
        LogFormat::Json => builder.json().init(),
    }
    let mut config = Config::default();
    if let Some(w) = args.workers {
        config.workers = w.max(1);
        config.queue = 2 * config.workers;
    }
    if let Some(q) = args.queue {
        config.queue = q;
    }
    if !(args.deadline_secs.is_finite() && args.deadline_secs > 0.0) {
        eprintln!("--deadline-secs must be > 0");
        std::process::exit(2);
    }
    config.deadline = Duration::from_secs_f64(args.deadline_secs);
    let seconds = |name: &str, v: f64| -> Duration {
        if !(v.is_finite() && v > 0.0 && v < 1e6) {
            eprintln!("--{name} must be > 0 (seconds)");
            std::process::exit(2);
        }
        Duration::from_secs_f64(v)
    };
    let server_options = http::server::ServerOptions {
        header_read_timeout: seconds("header-read-timeout-secs", args.header_read_timeout_secs),
        idle_timeout: seconds("idle-timeout-secs", args.idle_timeout_secs),
        write_timeout: seconds("write-timeout-secs", args.write_timeout_secs),
        max_connections: args.max_connections.max(1),
        backlog: args.listen_backlog.max(1),
        drain: config.deadline,
    };
    config.body_limit = args.body_limit;
    config.max_modes = args.max_modes;
    config.max_output_values = args.max_output_values;
    config.output_budget_bytes = args.output_budget_mib.clamp(1, 1 << 20) << 20;
    config.cors_allow_origins = args
        .cors_allow_origin
        .iter()
        .map(|o| o.trim().to_string())
        .filter(|o| !o.is_empty())
        .collect();
    if let Err(e) = http::guards::cors(&config.cors_allow_origins) {
        eprintln!("--cors-allow-origin: {e}");
        std::process::exit(2);
    }

    // The async runtime only parses and renders; engine jobs run on the blocking pool, gated by
    // the service's own semaphore, so a few async threads are enough.
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(config.workers.clamp(2, 8))
        .max_blocking_threads(config.workers + 4)
        .enable_all()
        .build()?;
    // Serving ends at most the drain time (the job deadline) after the signal, with every
    // connection closed; engine jobs abandoned at their deadline are not waited for beyond a
    // short grace, so the process exits within deadline + 5 s whatever the clients do.
    let served = runtime.block_on(async move {
        let listener = http::server::bind(&args.addr, server_options.backlog).await?;
        tracing::info!(
            addr = %listener.local_addr()?,
            workers = config.workers,
            queue = config.queue,
            deadline_s = config.deadline.as_secs_f64(),
            body_limit = config.body_limit,
            max_connections = http::server::effective_max_connections(server_options.max_connections),
            header_read_timeout_s = server_options.header_read_timeout.as_secs_f64(),
            idle_timeout_s = server_options.idle_timeout.as_secs_f64(),
            "bridge-dynamics listening"
        );
        let state = AppState::new(config);
        http::server::serve_with(listener, state, server_options, shutdown_signal()).await
    });
    runtime.shutdown_timeout(Duration::from_secs(2));
    tracing::info!("stopped");
    served
}

async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = term => {},
    }
    tracing::info!("signal received");
}
