//! The amplification factor of Eq. (33) against speed or against the speed parameter `alpha` of
//! Eq. (34), for several measuring points at once, in parallel over speeds (rayon), with the
//! modes computed once by the caller.
//!
//! Eq. (34) as read in the paper notes: `alpha = mu_r(omega_1) v / (L_r omega_1)`, `omega_1` the
//! lowest circular frequency, `mu_r(omega_1) = sqrt(-kappa_2)` of span `r`'s wave parameters at
//! `omega_1` (Table 1's `mu`), `L_r` its length. For a simply supported span `mu = pi` and
//! `alpha = pi v / (L omega_1)`. `alpha = 0` is the static case: `delta = 0` by definition.

use super::modes::Mode;
use super::response::{MeasuringPoint, MovingLoad, ResponseError, ResponseOptions};
use crate::model::{Bridge, Theory};

/// The speeds of a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedGrid {
    /// Speeds `from, from + step, ..., to` (both included, `0 < from <= to`, `step > 0`).
    Speeds {
        /// First speed.
        from: f64,
        /// Last speed.
        to: f64,
        /// Step.
        step: f64,
    },
    /// Speed parameters `alpha` of Eq. (34) (`0 <= from <= to`, `step > 0`), taken in span
    /// `span` (0-based).
    Alpha {
        /// First alpha (may be 0: the static case).
        from: f64,
        /// Last alpha.
        to: f64,
        /// Step.
        step: f64,
        /// The span `r` of Eq. (34), 0-based.
        span: usize,
    },
}

/// The paper's diagrams (Figs. 9-12): `0 <= alpha <= 0.40` in steps of 0.0025 (161 speeds).
pub fn paper_alpha_grid(span: usize) -> SpeedGrid {
    SpeedGrid::Alpha {
        from: 0.0,
        to: 0.40,
        step: 0.0025,
        span,
    }
}

/// Statement of the definition of alpha used, for the record.
pub const ALPHA_DEFINITION: &str = "alpha = mu_r(omega_1) v / (L_r omega_1) (Eq. 34 as read in the paper notes): \
omega_1 the lowest circular frequency of the modes used, mu_r = sqrt(-kappa_2) of span r at omega_1 \
(Table 1's mu), L_r that span's length; pi v / (L omega_1) for a simply supported span";

/// One point's results along the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// The point.
    pub point: MeasuringPoint,
    /// Eq. (33) in percent at each speed (0 at alpha = 0).
    pub amplification: Vec<f64>,
    /// Maximum dynamic deflection in the forced phase at each speed (the static maximum at 0).
    pub dynamic_max: Vec<f64>,
    /// Maximum deflection over the free window at each speed (0 at speed 0).
    pub free_max: Vec<f64>,
    /// Maximum of the static modal curve (independent of the speed).
    pub static_max: f64,
    /// Maximum of the exact static curve.
    pub static_exact_max: f64,
}

/// A sweep over speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Speeds (0 where alpha = 0).
    pub speed: Vec<f64>,
    /// `alpha` of Eq. (34) at each speed (in span `alpha_span`).
    pub alpha: Vec<f64>,
    /// The span (0-based) alpha is defined in.
    pub alpha_span: usize,
    /// `alpha / v`: `mu_r(omega_1) / (L_r omega_1)`.
    pub alpha_per_speed: f64,
    /// The definition of alpha ([`ALPHA_DEFINITION`]).
    pub alpha_definition: &'static str,
    /// One entry per point, in order.
    pub points: Vec<SweepPoint>,
}

/// `mu_r(omega_1) / (L_r omega_1)`: alpha per unit speed (Eq. 34) in span `span` (0-based).
pub fn alpha_per_speed(bridge: &Bridge, theory: &Theory, omega1: f64, span: usize) -> f64 {
    let s = &bridge.spans()[span];
    let w = super::span::WaveParameters::new(
        s,
        bridge.gravity(),
        bridge.cable_tension(),
        theory,
        omega1,
    );
    let mu = (-w.kappa[1]).max(0.0).sqrt();
    mu / (s.length * omega1)
}

/// The speeds of a grid (`alpha` converted with [`alpha_per_speed`] when needed), with the
/// alpha of each; errors on an empty or invalid grid.
pub fn grid_speeds(
    bridge: &Bridge,
    theory: &Theory,
    modes: &[Mode],
    grid: &SpeedGrid,
) -> Result<(Vec<f64>, Vec<f64>, usize, f64), ResponseError> {
    let _ = (bridge, theory, modes, grid);
    Err(ResponseError::InvalidOptions("not implemented yet".into()))
}

/// Eq. (33) against speed or alpha at several points, in parallel over the speeds. `load` gives
/// the axles (its speed is ignored). Histories are never returned here.
pub fn sweep(
    bridge: &Bridge,
    theory: &Theory,
    modes: &[Mode],
    grid: &SpeedGrid,
    load: &MovingLoad,
    points: &[MeasuringPoint],
    options: &ResponseOptions,
) -> Result<Sweep, ResponseError> {
    let _ = (bridge, theory, modes, grid, load, points, options);
    Err(ResponseError::InvalidOptions("not implemented yet".into()))
}
