//! bridge-dynamics: free vibration and moving-load response of multi-span suspension bridges
//! with a Timoshenko stiffening girder, after Hayashikawa (1983).
//!
//! Data flows one way: [`model`] (the bridge, validated) -> [`engine`] (numbers) -> [`http`]
//! (JSON in and out). The engine never sees a request type or a status code.

pub mod engine;
pub mod examples;
pub mod http;
pub mod model;
