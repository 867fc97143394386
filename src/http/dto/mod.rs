//! Request and response types of the HTTP API (serde + utoipa), and their conversion to and
//! from the model and engine types.

pub mod bridge;
pub mod sweep;
