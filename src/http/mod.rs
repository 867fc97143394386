//! The HTTP layer (axum): thin. Parse, validate, run on the bounded pool, render.
//!
//! * [`dto`]: request/response types (serde + utoipa) and their conversion to the model;
//! * [`validate`]: field-level checks of a body against the generated schema (every field);
//! * [`routes`]: one function per route; [`jobs`]: the bounded blocking pool;
//! * [`problem`]: RFC 9457 errors; [`metrics`]: Prometheus text; [`render`]: SVG and CSV;
//! * [`examples`]: the built-in requests; [`openapi`]: the generated and committed spec;
//! * [`cutoff`]: `max_frequency` (Hz or `"en1990"`) and the `mode_cutoff` of every response;
//! * [`stream`]: `application/x-ndjson` progress streams of `/response` and `/sweep`.

pub mod answer;
pub mod cutoff;
pub mod dto;
pub mod examples;
pub mod finite;
pub mod guards;
pub mod jobs;
pub mod limits;
pub mod metrics;
pub mod openapi;
pub mod problem;
pub mod render;
pub mod routes;
pub mod server;
pub mod stream;
pub mod validate;

use axum::Router;
use axum::extract::{DefaultBodyLimit, MatchedPath, Request, State};
use axum::http::{HeaderName, HeaderValue, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use problem::Problem;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tower_http::compression::CompressionLayer;
use tower_http::compression::predicate::{DefaultPredicate, NotForContentType, Predicate};
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::TraceLayer;

/// Server limits and pool configuration.
#[derive(Debug, Clone)]
pub struct Config {
    /// Compute workers (concurrent engine jobs).
    pub workers: usize,
    /// Jobs that may wait for a worker; beyond, 503 at once.
    pub queue: usize,
    /// Per-request deadline of a job (waiting included).
    pub deadline: Duration,
    /// Largest accepted request body in bytes.
    pub body_limit: usize,
    /// Largest number of modes one request may ask for (directly or through max_frequency).
    pub max_modes: usize,
    /// Largest number of shape values (modes x samples) one /modes response may carry.
    pub max_shape_values: usize,
    /// Largest number of modes in a moving-load superposition (/response, /sweep).
    pub max_response_modes: usize,
    /// Largest number of speeds in one sweep.
    pub max_speeds: usize,
    /// Largest estimated work of one moving-load request in core-seconds (the engine's
    /// estimate, `engine::response::cost`); `None`: the deadline times the cores one job may
    /// use (a job runs on one worker and uses rayon's pool, one thread per core, inside it).
    pub work_limit: Option<f64>,
    /// Largest answer, in output values (numbers), one request may produce (see [`limits`]).
    pub max_output_values: u64,
    /// Bytes of answers built and not yet taken by their clients, at most (all requests).
    pub output_budget_bytes: u64,
    /// Origins allowed to call the service from a browser (CORS); empty: none.
    pub cors_allow_origins: Vec<String>,
}

impl Config {
    /// The work limit in core-seconds.
    pub fn work_limit(&self) -> f64 {
        self.work_limit.unwrap_or_else(|| {
            let cores = rayon::current_num_threads().max(1);
            self.deadline.as_secs_f64() * cores as f64
        })
    }

    /// The work limit of a computation that runs on one core (the mode solve, which is
    /// serial), in core-seconds: [`Self::work_limit`] over the cores a job may use, the
    /// deadline by default, so that what is accepted alone finishes within the deadline.
    pub fn serial_work_limit(&self) -> f64 {
        self.work_limit() / rayon::current_num_threads().max(1) as f64
    }
}

impl Default for Config {
    fn default() -> Self {
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        Config {
            workers: cores,
            queue: 2 * cores,
            deadline: Duration::from_secs(30),
            body_limit: 1 << 20,
            max_modes: 2000,
            max_shape_values: 200_000,
            max_response_modes: 500,
            max_speeds: 2001,
            work_limit: None,
            max_output_values: limits::DEFAULT_MAX_OUTPUT_VALUES,
            output_budget_bytes: 256 << 20,
            cors_allow_origins: Vec::new(),
        }
    }
}

/// Shared state of the service.
#[derive(Debug)]
pub struct AppState {
    /// The limits.
    pub config: Config,
    /// The compute pool.
    pub jobs: jobs::Jobs,
    /// The metrics.
    pub metrics: Arc<metrics::Metrics>,
    /// Answer bytes in flight.
    pub output: answer::OutputBudget,
}

impl AppState {
    /// State for a configuration.
    pub fn new(config: Config) -> Arc<Self> {
        let metrics = Arc::new(metrics::Metrics::default());
        let jobs = jobs::Jobs::new(
            config.workers,
            config.queue,
            config.deadline,
            metrics.clone(),
        );
        let output = answer::OutputBudget::new(config.output_budget_bytes, Duration::from_secs(5));
        Arc::new(AppState {
            config,
            jobs,
            metrics,
            output,
        })
    }
}

/// The router with every route and layer, for a state.
pub fn router(state: Arc<AppState>) -> Router {
    let body_limit = state.config.body_limit;
    // Slow clients: the whole exchange gets the job deadline plus a margin for reading the body.
    let request_timeout = state.config.deadline + Duration::from_secs(10);
    // The origins were checked when the configuration was read (main); a bad one here is none.
    let cors = tower::util::option_layer(
        guards::cors(&state.config.cors_allow_origins).unwrap_or_else(|e| {
            tracing::error!(error = %e, "CORS disabled");
            None
        }),
    );
    let swagger = utoipa_swagger_ui::SwaggerUi::new("/docs")
        .config(utoipa_swagger_ui::Config::new(["/openapi.json"]));
    Router::new()
        .route("/modes", post(routes::modes::modes))
        .route("/response", post(routes::sweep::response))
        .route("/sweep", post(routes::sweep::sweep))
        .route("/examples", get(routes::modes::examples_list))
        .route("/examples/{name}", get(routes::modes::example_get))
        .route("/problems/{type}", get(routes::modes::problem_type_get))
        .route("/openapi.json", get(routes::modes::openapi_json))
        .route("/healthz", get(routes::modes::healthz))
        .route("/readyz", get(routes::modes::readyz))
        .route("/metrics", get(routes::modes::metrics))
        .merge(swagger)
        .fallback(fallback)
        .method_not_allowed_fallback(method_not_allowed)
        .layer(DefaultBodyLimit::max(body_limit))
        .layer(middleware::map_response(problemify))
        // Static bodies compressed once and kept (inside the compression layer, which then
        // leaves them alone).
        .layer(middleware::from_fn(answer::precompressed_static))
        // Never the NDJSON stream: a compressor holds its lines back.
        .layer(CompressionLayer::new().gzip(true).compress_when(
            DefaultPredicate::new().and(NotForContentType::const_new(stream::NDJSON)),
        ))
        .layer(tower_http::timeout::TimeoutLayer::with_status_code(
            StatusCode::REQUEST_TIMEOUT,
            request_timeout,
        ))
        // Again outside the timeout: its 408 becomes a problem too.
        .layer(middleware::map_response(problemify))
        .layer(middleware::from_fn_with_state(
            state.clone(),
            guards::early_refusals,
        ))
        .layer(cors)
        .layer(middleware::from_fn_with_state(state.clone(), observe))
        .layer(tower_http::catch_panic::CatchPanicLayer::custom(
            panic_response,
        ))
        .layer(middleware::from_fn(guards::security_headers))
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(guards::request_span)
                .on_failure(guards::on_failure),
        )
        .layer(PropagateRequestIdLayer::new(HeaderName::from_static(
            guards::REQUEST_ID,
        )))
        .layer(SetRequestIdLayer::new(
            HeaderName::from_static(guards::REQUEST_ID),
            MakeRequestUuid,
        ))
        .layer(middleware::map_request(guards::sanitize_request_id))
        .with_state(state)
}

async fn fallback(req: Request) -> Problem {
    Problem::not_found(format!(
        "no route {} {}; see GET /openapi.json or /docs",
        problem::bounded(req.method().as_str()),
        problem::bounded(req.uri().path())
    ))
}

async fn method_not_allowed(req: Request) -> Problem {
    Problem::method_not_allowed(format!(
        "{} is not allowed on {}",
        problem::bounded(req.method().as_str()),
        problem::bounded(req.uri().path())
    ))
}

fn panic_response(_: Box<dyn std::any::Any + Send + 'static>) -> Response {
    tracing::error!("a handler panicked");
    Problem::internal("the request failed unexpectedly").into_response()
}

/// Last resort: any error response that is not a problem yet (from a layer or the framework)
/// becomes one, with the same status.
async fn problemify(resp: Response) -> Response {
    let status = resp.status();
    if !(status.is_client_error() || status.is_server_error()) {
        return resp;
    }
    let is_problem = resp
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes().starts_with(problem::PROBLEM_JSON.as_bytes()));
    if is_problem {
        return resp;
    }
    let allow = resp.headers().get(header::ALLOW).cloned();
    let mut p = if status == StatusCode::REQUEST_TIMEOUT {
        Problem::new(
            status,
            "request-timeout",
            "The request took too long",
            "the request was not received and answered within the server's request timeout \
             (the job deadline plus 10 s); send the body promptly",
        )
    } else {
        let detail = status.canonical_reason().unwrap_or("error").to_string();
        Problem::new(status, "http", "HTTP error", detail)
    };
    if status == StatusCode::SERVICE_UNAVAILABLE {
        p.retry_after = Some(1);
    }
    let mut out = p.into_response();
    if let Some(a) = allow {
        out.headers_mut().insert(header::ALLOW, a);
    }
    out
}

/// Records metrics for every request.
async fn observe(State(st): State<Arc<AppState>>, req: Request, next: Next) -> Response {
    let start = Instant::now();
    let method = metrics::method_label(req.method());
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map(|m| m.as_str().to_string())
        .unwrap_or_else(|| {
            if req.uri().path().starts_with("/docs") {
                "/docs".to_string()
            } else {
                "unmatched".to_string()
            }
        });
    let mut resp = next.run(req).await;
    st.metrics.request(
        method,
        &route,
        resp.status().as_u16(),
        start.elapsed().as_secs_f64(),
    );
    resp.headers_mut()
        .entry(header::CACHE_CONTROL)
        .or_insert(HeaderValue::from_static("no-store"));
    resp
}

/// Serves until `shutdown` resolves with the default connection limits ([`server::serve_with`]
/// for others); then refuses new jobs, closes idle connections and lets in-flight requests
/// finish within the job deadline.
pub async fn serve(
    listener: tokio::net::TcpListener,
    state: Arc<AppState>,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let options = server::ServerOptions {
        drain: state.config.deadline,
        ..server::ServerOptions::default()
    };
    server::serve_with(listener, state, options, shutdown).await
}
