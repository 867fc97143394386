//! The integration tests, in one binary: one module per concern, the shared support in
//! `support/`. One binary links the crate once; sixteen binaries linked it sixteen times, which
//! was most of a fresh `cargo test`. Run one module with `cargo test --test it <module>::`, for
//! example `cargo test --test it spec_drift`.

mod support;

mod api;
mod as_built;
mod as_built_api;
mod bad_inputs;
mod cable_force;
mod closed_forms;
mod connections;
mod contract;
mod cross_check_fe;
mod envelope_rows;
mod fuzz_regressions;
mod hardening;
mod modes_cost;
mod modes_engine;
mod moving_load;
mod patch_loads;
mod properties;
mod second_spectrum;
mod sections;
mod spec_drift;
mod static_lines;
mod statics_bridges;
mod support_rotations;
mod sweep_trains;
mod table3;
mod time_integration;
mod tower_tops;
