//! The routes: each its handler and its own checks.

pub mod modes;
pub mod sweep;
