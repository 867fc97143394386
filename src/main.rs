//! The `bridge-dynamics` binary: flags and env, tracing, bind, graceful shutdown. Nothing else.

use bridge_dynamics::http::{self, AppState, Config};
use clap::{Parser, ValueEnum};
use std::time::Duration;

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
    /// Log format.
    #[arg(
        long,
        env = "BRIDGE_DYNAMICS_LOG_FORMAT",
        value_enum,
        default_value = "text"
    )]
    log_format: LogFormat,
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
    config.body_limit = args.body_limit;
    config.max_modes = args.max_modes;

    // The async runtime only parses and renders; engine jobs run on the blocking pool, gated by
    // the service's own semaphore, so a few async threads are enough.
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(config.workers.clamp(2, 8))
        .max_blocking_threads(config.workers + 4)
        .enable_all()
        .build()?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(&args.addr).await?;
        tracing::info!(
            addr = %listener.local_addr()?,
            workers = config.workers,
            queue = config.queue,
            deadline_s = config.deadline.as_secs_f64(),
            body_limit = config.body_limit,
            "bridge-dynamics listening"
        );
        let state = AppState::new(config);
        http::serve(listener, state, shutdown_signal()).await
    })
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
