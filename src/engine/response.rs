//! Moving-load response by modal superposition, in closed form (paper, section 5, Eqs. 29-33).
//!
//! A force `P` moves at constant speed `v` over the bridge, entering span 1 at `t = 0` with the
//! bridge at rest (assumption 5). With the mass-normalised modes of [`super::modes`] (`M_m = 1`,
//! see the paper notes on Eqs. 25-28 and 31) the modal equations are
//!
//! `q_m'' + 2 zeta_m omega_m q_m' + omega_m^2 q_m = P V_ms(v t_s)`  (Eqs. 30-31, damping added),
//!
//! and the deflection at a measuring point is `eta(x_r, t) = sum_m V_mr(x_r) q_m(t)` (Eq. 29).
//! While the load is on span `s` the force is a sum of the shape's terms
//! ([`super::span::ShapeTerm`]): constants, `cos/sin` or `cosh/sinh` of `sqrt(|kappa|) x / L`,
//! and decaying exponentials. The Duhamel integral (Eq. 32) of each against the damped kernel
//! `exp(-zeta omega u) sin(omega_d u) / omega_d` is elementary; it is written with the entire
//! function `phi_1(z) = (exp(z) - 1) / z`, so the resonant case (a forcing frequency equal to
//! `omega_m`, e.g. Frýba's `alpha = 1`) is its limit without any special branch, and no
//! exponential ever grows. Terms with `|kappa|` near zero are expanded as polynomials in `x / L`
//! and integrated with the functions `phi_k`. The state `(q, q')` is carried exactly from one
//! span to the next and, after the load has left, the motion is free (damped) vibration.
//!
//! Trains are sums of such forces with delays (each axle enters at its own time); the engine
//! propagates the exact modal state from one sample time to the next, so every value it reports
//! is the closed form evaluated at that time (no time-stepping error), and maxima are refined
//! between samples by Brent's method on the closed form itself.

use super::modes::Mode;
use super::statics::InfluenceLine;
use crate::model::{Bridge, Theory};

/// Largest work a single call accepts, in units of [`response_cost`] (mode x axle x sample
/// evaluations): about one to two seconds on one core.
pub const DEFAULT_COST_LIMIT: u64 = 200_000_000;

/// Default number of history samples over the forced phase (load on the bridge).
pub const DEFAULT_SAMPLES: usize = 401;

/// Default number of history samples over the free-vibration window.
pub const DEFAULT_FREE_SAMPLES: usize = 101;

/// Relative time tolerance of every refined maximum: the time of a maximum is located to
/// `MAXIMUM_TIME_TOLERANCE` times the duration of its phase. The curve is smooth there, so the
/// value is exact to rounding (its error is `|eta''| dt^2 / 2`).
pub const MAXIMUM_TIME_TOLERANCE: f64 = 1e-10;

/// A measuring point: span index (0-based, `bridge.spans()[span]`) and `x` from its left end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuringPoint {
    /// Span index, 0-based.
    pub span: usize,
    /// Distance from the span's left end, `0 <= x <= L`.
    pub x: f64,
}

/// One axle of a moving load: its distance behind the first axle and its force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axle {
    /// Distance behind the leading axle (>= 0); the axle enters span 1 at `offset / v`.
    pub offset: f64,
    /// Force, positive downward, in the bridge's force unit.
    pub force: f64,
}

/// A moving load: one or more axles at a constant speed.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingLoad {
    /// The axles (at least one). The leading axle should have offset 0.
    pub axles: Vec<Axle>,
    /// Speed `v > 0`.
    pub speed: f64,
}

impl MovingLoad {
    /// The paper's load: one force `P` at speed `v`.
    pub fn single(force: f64, speed: f64) -> Self {
        MovingLoad {
            axles: vec![Axle { offset: 0.0, force }],
            speed,
        }
    }

    /// The same axles at another speed.
    pub fn at_speed(&self, speed: f64) -> Self {
        MovingLoad {
            axles: self.axles.clone(),
            speed,
        }
    }

    /// Distance from the first to the last axle.
    pub fn length(&self) -> f64 {
        self.axles.iter().map(|a| a.offset).fold(0.0, f64::max)
    }
}

/// Bridge types of EN 1991-2 Table 6.6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BridgeType {
    /// Steel and composite: `zeta = 0.5 + 0.125 (20 - L)` % below 20 m, 0.5 % above.
    SteelComposite,
    /// Prestressed concrete: `1.0 + 0.07 (20 - L)` % below 20 m, 1.0 % above.
    PrestressedConcrete,
    /// Filler beam and reinforced concrete: `1.5 + 0.07 (20 - L)` % below 20 m, 1.5 % above.
    FillerBeamReinforcedConcrete,
}

/// Viscous modal damping (the paper has none: assumption 4).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Damping {
    /// Undamped, as in the paper.
    #[default]
    None,
    /// One ratio `zeta` (fraction of critical, `0 <= zeta < 1`) for every mode.
    Ratio(f64),
    /// One ratio per mode, in the order of the modes given (as many as modes).
    PerMode(Vec<f64>),
    /// EN 1991-2 Table 6.6 lower bound by span length in metres (requires a bridge that states
    /// its units, see [`super::trains::ForceUnit`]); `span_length` defaults to the longest span.
    En1991 {
        /// The bridge type of Table 6.6.
        bridge_type: BridgeType,
        /// Span length `L` in m; `None`: the bridge's longest span.
        span_length: Option<f64>,
    },
}

/// The free-vibration window after the last axle has left the bridge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FreeWindow {
    /// A number of fundamental periods `2 pi / omega_1` of the modes given (default 3).
    Periods(f64),
    /// A duration in seconds.
    Seconds(f64),
}

impl Default for FreeWindow {
    fn default() -> Self {
        FreeWindow::Periods(3.0)
    }
}

/// What to compute besides the deflection maxima.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseOptions {
    /// Modal damping.
    pub damping: Damping,
    /// History samples over the forced phase, uniform in time (so in load position), both ends
    /// included (>= 2). The maxima never depend on it: they use their own, finer grid.
    pub samples: usize,
    /// History samples over the free window, both ends included (>= 2).
    pub free_samples: usize,
    /// The free-vibration window.
    pub free_window: FreeWindow,
    /// Return the histories (otherwise only the maxima).
    pub histories: bool,
    /// Bending moments `E I Theta'` at the points (histories and extrema).
    pub moments: bool,
    /// Vertical accelerations at the points (histories and extrema).
    pub accelerations: bool,
    /// Largest [`response_cost`] accepted.
    pub cost_limit: u64,
}

impl Default for ResponseOptions {
    fn default() -> Self {
        ResponseOptions {
            damping: Damping::None,
            samples: DEFAULT_SAMPLES,
            free_samples: DEFAULT_FREE_SAMPLES,
            free_window: FreeWindow::default(),
            histories: true,
            moments: false,
            accelerations: false,
            cost_limit: DEFAULT_COST_LIMIT,
        }
    }
}

/// An extreme value and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Extremum {
    /// The value (signed).
    pub value: f64,
    /// Time since the first axle entered span 1 (s).
    pub time: f64,
    /// Position of the first axle from the bridge's left end at that time (`v t`).
    pub position: f64,
}

/// Histories at one point, on the sample times of [`Response::time`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointHistory {
    /// Dynamic deflection, positive downward (Eq. 29).
    pub dynamic: Vec<f64>,
    /// Static deflection with the same modes (`v -> 0`): `sum_m V_m(x_r) F_m(t) / omega_m^2`,
    /// the paper's broken line (zero once the load has left).
    pub static_modal: Vec<f64>,
    /// Exact static deflection (influence line, no modal truncation).
    pub static_exact: Vec<f64>,
    /// Bending moment `E I Theta'` (paper's sign), when asked for.
    pub moment: Option<Vec<f64>>,
    /// Vertical acceleration, positive downward, when asked for.
    pub acceleration: Option<Vec<f64>>,
}

/// Bending-moment extrema at a point (dynamic, over the forced phase and the free window).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MomentExtrema {
    /// Largest moment.
    pub max: Extremum,
    /// Smallest moment.
    pub min: Extremum,
    /// Largest magnitude of the static modal moment (`v -> 0`, same modes), signed.
    pub static_extreme: f64,
}

/// Acceleration extrema at a point (over the forced phase and the free window).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AccelerationExtrema {
    /// Largest downward acceleration.
    pub max: Extremum,
    /// Largest upward acceleration (most negative value).
    pub min: Extremum,
    /// Largest magnitude, `max(|max|, |min|)`.
    pub peak: f64,
}

/// The response at one measuring point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResponse {
    /// The point.
    pub point: MeasuringPoint,
    /// Maximum deflection while the load is on the bridge (forced phase), positive downward:
    /// `eta_d,max` of Eq. (33).
    pub dynamic_max: Extremum,
    /// Maximum of the static modal curve (same modes): `eta_s,max` of Eq. (33).
    pub static_max: Extremum,
    /// Maximum of the exact static curve (influence line, no truncation).
    pub static_exact_max: Extremum,
    /// Eq. (33): `100 (dynamic_max - static_max) / static_max`, in percent (0 when
    /// `static_max` is 0).
    pub amplification: f64,
    /// Maximum deflection over the free window after the last axle has left.
    pub free_max: Extremum,
    /// Bending-moment extrema, when asked for.
    pub moment: Option<MomentExtrema>,
    /// Acceleration extrema, when asked for.
    pub acceleration: Option<AccelerationExtrema>,
    /// Histories, when asked for.
    pub history: Option<PointHistory>,
}

/// The response of the bridge to one moving load.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Sample times (s): `samples` over the forced phase `[0, forced_duration]`, then
    /// `free_samples - 1` over the free window (its first time is the end of the forced phase).
    /// Empty without histories.
    pub time: Vec<f64>,
    /// Position of the leading axle from the bridge's left end at each sample time, `v t`.
    pub position: Vec<f64>,
    /// Number of the samples in `time` that belong to the forced phase.
    pub forced_samples: usize,
    /// Duration of the forced phase: `(total length + train length) / v`.
    pub forced_duration: f64,
    /// Duration of the free window after it (s).
    pub free_window: f64,
    /// The damping ratio used for each mode.
    pub damping_ratios: Vec<f64>,
    /// `(q_m, q_m')` of every mode when the last axle leaves the bridge (the free vibration's
    /// initial state; zero in every mode at Frýba's `alpha = 1/3` or `1/5`).
    pub exit_state: Vec<[f64; 2]>,
    /// Relative time tolerance of the maxima ([`MAXIMUM_TIME_TOLERANCE`]).
    pub maximum_time_tolerance: f64,
    /// One entry per measuring point, in order.
    pub points: Vec<PointResponse>,
}

/// Why a response cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResponseError {
    /// No modes were given.
    #[error("no modes: the modal superposition needs at least one mode")]
    NoModes,
    /// The speed is not a finite number > 0.
    #[error("speed must be finite and > 0, got {0}")]
    InvalidSpeed(f64),
    /// A measuring point is off the bridge.
    #[error("measuring point {index}: {detail}")]
    InvalidPoint {
        /// Index in the list of points.
        index: usize,
        /// What is wrong.
        detail: String,
    },
    /// The load (axles) is invalid.
    #[error("load: {0}")]
    InvalidLoad(String),
    /// The damping is invalid.
    #[error("damping: {0}")]
    InvalidDamping(String),
    /// Sampling or window options are invalid.
    #[error("options: {0}")]
    InvalidOptions(String),
    /// Built-in data with units of their own need a bridge that states its units.
    #[error("units: {0}")]
    Units(String),
    /// The request would cost more than the limit.
    #[error("estimated cost {cost} exceeds the limit {limit} (modes x axles x speeds x samples)")]
    TooExpensive {
        /// Estimated cost.
        cost: u64,
        /// The limit.
        limit: u64,
    },
    /// The static solution failed (a singular structure).
    #[error("static solution: {0}")]
    Statics(String),
}

/// Work estimate of a response or sweep, in mode x axle x sample evaluations, for checking a
/// request against a limit before running it. `samples` is the number of history samples asked
/// for per speed; the maximum search uses at least [`search_samples`] of its own.
pub fn response_cost(
    modes: usize,
    axles: usize,
    speeds: usize,
    points: usize,
    samples: usize,
) -> u64 {
    let per_eval = (modes.max(1) as u64) * (axles.max(1) as u64);
    let grid = samples.max(DEFAULT_SAMPLES) as u64 * 4;
    per_eval * grid * speeds.max(1) as u64 + (points.max(1) as u64) * grid * speeds.max(1) as u64
}

/// The number of samples the maximum search uses for one phase of duration `duration` with the
/// given modes: enough to resolve every mode that matters (12 samples per period), at least
/// `minimum`, at most 200 000.
pub fn search_samples(modes: &[Mode], duration: f64, minimum: usize) -> usize {
    let omega_max = modes.iter().map(|m| m.omega).fold(0.0, f64::max);
    let per_period = 12.0;
    let n = (duration * omega_max / (2.0 * std::f64::consts::PI) * per_period).ceil();
    (n.min(200_000.0) as usize).max(minimum).max(2)
}

/// Response of the bridge to a moving load at the measuring points (Eqs. 29-33), with the modes
/// given (mass-normalised, as [`super::natural_modes`] returns them) and the theory they were
/// computed with (for the exact static influence line of [`super::statics`]).
pub fn moving_load_response(
    bridge: &Bridge,
    theory: &Theory,
    modes: &[Mode],
    load: &MovingLoad,
    points: &[MeasuringPoint],
    options: &ResponseOptions,
) -> Result<Response, ResponseError> {
    let _ = (bridge, theory, modes, load, points, options);
    let _: Option<InfluenceLine> = None;
    Err(ResponseError::InvalidOptions("not implemented yet".into()))
}

/// The static deflection at a point with the given modes under a unit force at `(span, x)`:
/// `sum_m V_m(x_r) V_m(x) / omega_m^2` (the `v -> 0` limit of Eq. 32).
pub fn modal_static_deflection(
    modes: &[Mode],
    point: MeasuringPoint,
    load_span: usize,
    load_x: f64,
) -> f64 {
    modes
        .iter()
        .map(|m| {
            m.deflection(point.span, point.x) * m.deflection(load_span, load_x)
                / (m.omega * m.omega)
        })
        .sum()
}
