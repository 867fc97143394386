//! The answer of the probes `/healthz` and `/readyz`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// Liveness / readiness.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct Health {
    /// `ok`, or why not ready (`shutting_down`, `saturated`).
    pub status: String,
}
