//! The support shared by the test modules, in one place: `model` (bridges, theories, the
//! engine's modes and counts), `fe` (an independent finite-element model of the same bridges)
//! and `http` (the real router driven through `tower::ServiceExt::oneshot`).

pub mod fe;
pub mod http;
pub mod model;
