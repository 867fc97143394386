//! Request and response types of the HTTP API (serde + utoipa), one file per route (`modes`,
//! `response`, `sweep`, `examples`, `ops`), with what more than one of them shares below them
//! (`common`, `bridge`, `cutoff`, `load`, `envelope`, `study`, `problem`), and their conversion
//! to and from the model and engine types. An engine never sees one of these.

pub mod bridge;
pub mod common;
pub mod cutoff;
pub mod envelope;
pub mod examples;
pub mod load;
pub mod modes;
pub mod ops;
pub mod problem;
pub mod response;
pub mod sections;
pub mod study;
pub mod supports;
pub mod sweep;
