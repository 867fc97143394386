//! The OpenAPI 3.1 document, generated from the types and handlers the service uses, and the
//! committed copy (`openapi/openapi.json`) that `GET /openapi.json` serves byte for byte.
//! `tests/it/spec_drift.rs` fails when they differ (regenerate with
//! `UPDATE_OPENAPI=1 cargo test --test it spec_drift`).

use super::api::*;
use super::api_motion::*;
use super::{handlers, motion};
use utoipa::OpenApi;

/// The committed document, served as is.
pub const COMMITTED: &str = include_str!("../../openapi/openapi.json");

/// The API document.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "bridge-dynamics",
        description = "Free vibration and moving-load response of multi-span suspension bridges with a \
Timoshenko stiffening girder, after Hayashikawa (1983). Units: any consistent system; loads are weights \
(force per length), mass per length is dead_load / gravity; time in s, omega in rad/s, frequency in Hz. \
Deflections and loads are positive downward. Every error is application/problem+json (RFC 9457).",
        license(name = "MIT")
    ),
    paths(
        handlers::modes,
        motion::response,
        motion::sweep,
        handlers::examples_list,
        handlers::example_get,
        handlers::openapi_json,
        handlers::healthz,
        handlers::readyz,
        handlers::metrics,
    ),
    components(schemas(
        ModesRequest, ModesResponse, ResponseRequest, ResponseResponse, SweepRequest, SweepResponse,
        ProblemDto, FieldProblem, FormatParam
    )),
    tags(
        (name = "analysis", description = "Free vibration and moving loads"),
        (name = "examples", description = "The paper's example bridge as ready requests"),
        (name = "documentation", description = "This document"),
        (name = "operations", description = "Probes and metrics"),
    )
)]
pub struct ApiDoc;

/// The generated document as JSON.
pub fn spec_value() -> serde_json::Value {
    serde_json::to_value(ApiDoc::openapi()).unwrap_or_default()
}

/// The generated document as the committed file should hold it (pretty, trailing newline).
pub fn spec_pretty() -> String {
    let mut s = serde_json::to_string_pretty(&spec_value()).unwrap_or_default();
    s.push('\n');
    s
}
