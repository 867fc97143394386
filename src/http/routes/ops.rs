//! The operations and documentation routes: liveness, readiness, metrics, the OpenAPI document
//! and the problem types.

use crate::http::dto::ops::Health;
use crate::http::dto::problem::{
    PROBLEM_TYPES, ProblemDto, ProblemTypeDoc, TYPE_BASE, problem_type,
};
use crate::http::problem::{Problem, bounded};
use crate::http::state::AppState;
use axum::extract::{Path, State};
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use std::sync::Arc;

/// The committed document, served as is.
pub const COMMITTED: &str = include_str!("../../../openapi/openapi.json");

/// Liveness.
///
/// The process answers: 200 as long as it runs, in milliseconds even while the compute pool is
/// full (a liveness probe; readiness is `/readyz`).
#[utoipa::path(get, path = "/healthz", tag = "operations", operation_id = "getHealth",
    responses((status = 200, description = "Alive", body = Health)))]
pub async fn healthz() -> axum::Json<Health> {
    axum::Json(Health {
        status: "ok".to_string(),
    })
}

/// Readiness.
///
/// 200 when a new job would be taken; 503 (a problem, with `Retry-After`) while shutting down
/// or while the compute pool and its queue are full.
#[utoipa::path(get, path = "/readyz", tag = "operations", operation_id = "getReadiness",
    responses(
        (status = 200, description = "Ready", body = Health),
        (status = 503, description = "Shutting down or saturated", body = ProblemDto,
            content_type = "application/problem+json")))]
pub async fn readyz(State(st): State<Arc<AppState>>) -> Result<axum::Json<Health>, Problem> {
    if st.jobs.is_shutting_down() {
        return Err(Problem::overloaded(
            "shutting_down: the server is shutting down",
            1,
        ));
    }
    if st.jobs.saturated() {
        return Err(Problem::overloaded(
            "saturated: the compute pool and its queue are full",
            1,
        ));
    }
    Ok(axum::Json(Health {
        status: "ok".to_string(),
    }))
}

/// Prometheus metrics.
///
/// The Prometheus text exposition format 0.0.4: requests by route and status, latency and job
/// histograms, the pool's queue and workers, shed and cancelled jobs, connections, answer bytes
/// in flight.
#[utoipa::path(get, path = "/metrics", tag = "operations", operation_id = "getMetrics",
    responses((status = 200, description = "Prometheus text", body = String,
        content_type = "text/plain; version=0.0.4; charset=utf-8")))]
pub async fn metrics(State(st): State<Arc<AppState>>) -> Response {
    let j = &st.jobs;
    let ready = !j.is_shutting_down() && !j.saturated();
    let mut text = st.metrics.render(
        j.workers(),
        j.running(),
        j.waiting(),
        j.queue_limit(),
        ready,
    );
    text.push_str(&st.output.exposition());
    let mut r = text.into_response();
    r.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/plain; version=0.0.4; charset=utf-8"),
    );
    r
}

/// This OpenAPI document.
///
/// The committed OpenAPI 3.1 document (`openapi/openapi.json`), byte for byte: the one the
/// code generates (a test fails when they differ).
#[utoipa::path(get, path = "/openapi.json", tag = "documentation", operation_id = "getOpenApi",
    responses((status = 200, description = "The OpenAPI document", body = Object)))]
pub async fn openapi_json() -> Response {
    let mut r = COMMITTED.into_response();
    r.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    r
}

/// One problem type.
///
/// What a problem's `type` (`/problems/{type}`) means: its title, statuses and description.
#[utoipa::path(get, path = "/problems/{type}", tag = "documentation", operation_id = "getProblemType",
    params(("type" = String, Path, description = "The last segment of a problem's `type`, e.g. `validation`")),
    responses(
        (status = 200, description = "The problem type", body = ProblemTypeDoc),
        (status = 404, description = "No such problem type", body = ProblemDto,
            content_type = "application/problem+json")))]
pub async fn problem_type_get(
    Path(slug): Path<String>,
) -> Result<axum::Json<ProblemTypeDoc>, Problem> {
    problem_type(&slug)
        .map(|t| {
            axum::Json(ProblemTypeDoc {
                type_: format!("{TYPE_BASE}{}", t.slug),
                title: t.title.to_string(),
                statuses: t.statuses.to_vec(),
                description: t.description.to_string(),
            })
        })
        .ok_or_else(|| {
            let names: Vec<&str> = PROBLEM_TYPES.iter().map(|t| t.slug).collect();
            Problem::not_found(format!(
                "no problem type `{}`; there are: {}",
                bounded(&slug),
                names.join(", ")
            ))
        })
}
