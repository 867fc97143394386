//! The answer of `GET /examples`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// One built-in example.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct ExampleSummary {
    /// Name, for `GET /examples/{name}`.
    pub name: String,
    /// What it is.
    pub description: String,
    /// The route its body is for.
    pub route: String,
}

/// The built-in examples.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct ExampleList {
    /// The examples.
    pub examples: Vec<ExampleSummary>,
}
