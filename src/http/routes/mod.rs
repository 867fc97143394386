//! The routes, one file each (`modes`, `response`, `sweep`, `examples`, `ops`): its handler, its
//! own checks and its job; what more than one of them shares below them (`checks`, `moving`).
//! Every compute route runs through [`pipeline`](super::pipeline).

pub mod checks;
pub mod examples;
pub mod modes;
pub mod moving;
pub mod ops;
pub mod response;
pub mod sweep;
