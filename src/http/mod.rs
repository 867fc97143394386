//! The HTTP layer (axum): thin. Parse, validate, run on the bounded pool, render.
//!
//! Imports run one way: [`routes`] (one file per route: its handler, its own checks, its job)
//! -> [`pipeline`] (the one compute pipeline: negotiate, parse, check, run, answer) -> [`dto`]
//! (request/response types per route, serde + utoipa, and their conversion to the model).
//!
//! * [`validate`]: field-level checks of a body against the generated schema (every field);
//! * [`jobs`]: the bounded blocking pool; [`state`]: the configuration and shared state;
//! * [`problem`]: RFC 9457 errors; [`metrics`]: Prometheus text; [`render`]: SVG and CSV;
//! * [`examples`]: the built-in requests; [`openapi`]: the generated and committed spec;
//! * [`cutoff`]: `max_frequency` (Hz or `"en1990"`), the expected mode count and the
//!   `mode_cutoff` of every response;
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
pub mod pipeline;
pub mod problem;
pub mod render;
pub mod routes;
pub mod server;
pub mod state;
pub mod stream;
pub mod validate;

use axum::Router;
use axum::extract::{DefaultBodyLimit, MatchedPath, Request, State};
use axum::http::{HeaderName, HeaderValue, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use problem::Problem;
pub use state::{AppState, Config};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tower_http::compression::CompressionLayer;
use tower_http::compression::predicate::{DefaultPredicate, NotForContentType, Predicate};
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::TraceLayer;

impl AppState {
    /// State for a configuration, its bodies checked against the service's OpenAPI document.
    pub fn new(config: Config) -> Arc<Self> {
        AppState::with_validator(config, openapi::validator())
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
        .route("/response", post(routes::response::response))
        .route("/sweep", post(routes::sweep::sweep))
        .route("/examples", get(routes::examples::examples_list))
        .route("/examples/{name}", get(routes::examples::example_get))
        .route("/problems/{type}", get(routes::ops::problem_type_get))
        .route("/openapi.json", get(routes::ops::openapi_json))
        .route("/healthz", get(routes::ops::healthz))
        .route("/readyz", get(routes::ops::readyz))
        .route("/metrics", get(routes::ops::metrics))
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
