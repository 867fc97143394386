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
//! and decaying exponentials. The Duhamel integral (Eq. 32) of each against the damped kernel is
//! elementary ([`kernels`]); the resonant case (a forcing frequency equal to `omega_m`, e.g.
//! Frýba's `alpha = 1`) is its limit, and no exponential ever grows.
//!
//! A train is a sum of such forces with delays. All its axles follow the same path at the same
//! speed, so the engine marches *aggregates* ([`march`]): per span and shape term, the sum over
//! the axles on the span, which advances by one multiplication per step and changes only when an
//! axle crosses a support. A train costs about what one force costs, and every value reported is
//! the closed form at its time (no time-stepping error, no interpolation). The outputs at all
//! measuring points are dense products per block of samples ([`respond`]); maxima are located
//! from the samples and their derivatives and refined on the closed form ([`maxima`]).
//!
//! The module's files, one concern each: [`kernels`] (Duhamel pieces), [`modal`] (the modal
//! system: shape terms per span, per-axle closed forms), [`march`] (the march by aggregates),
//! [`maxima`] (candidates and their refinement), [`damping`] (modal damping, EN 1991-2),
//! [`prepared`] (what does not depend on the speed: points, influence lines, static maxima),
//! [`respond`] (one speed), [`cost`] (work estimates).

mod cost;
mod damping;
mod dense;
mod extremes;
mod free_bound;
mod grid;
mod kernels;
mod march;
mod maxima;
mod modal;
mod modal_static;
mod prepared;
mod refine;
mod respond;
mod screen;
mod sections;
mod series;
mod supports;
mod towers;

pub use cost::{CrossingWork, envelope_seconds, response_seconds, statics_seconds, sweep_seconds};
pub use damping::{BridgeType, Damping, en1991_damping_ratio};
pub(crate) use extremes::Envelope as RowEnvelope;
pub(crate) use extremes::Precedence;
pub use extremes::{Crossing, Enveloped, ExtremeValues, Extremes, QuantityCritical};
pub(crate) use maxima::brent_min;
pub use prepared::LEAST_PATCH;
pub(crate) use prepared::{
    CableStatics, PointStatics, Prepared, check_axles, check_patch, check_patch_on,
};
pub(crate) use sections::static_case as sections_static_case;
pub use sections::{
    SectionCritical, SectionEnvelope, SectionQuantity, SectionResponse, SectionSpacing,
    section_count, section_points,
};
pub(crate) use supports::support_rotations;
pub use supports::{Support, SupportRotationResponse, SupportSide, support_row_count};
pub use towers::{TowerQuantity, TowerTop, TowerTopResponse};

use super::modes::Mode;
use crate::model::{Bridge, Theory};
use rayon::prelude::*;

/// Largest estimated work a single call (response, sweep or envelope) accepts, in core-seconds
/// (see [`cost`]): a 30 s deadline on 2 cores.
pub const DEFAULT_COST_LIMIT: f64 = 60.0;

/// Default number of history samples over the forced phase (load on the bridge).
pub const DEFAULT_SAMPLES: usize = 401;

/// Default number of history samples over the free-vibration window.
pub const DEFAULT_FREE_SAMPLES: usize = 101;
/// Samples per period of the fastest mode in the maximum search of a crossing that spans
/// more than [`FEW_PERIODS`] of them (by default: [`ResponseOptions::samples_per_period`]).
/// The derivative is known at every sample, so each
/// interval (a quarter of the shortest period) holds at most one sign change of the fastest
/// component's derivative (they are half a period apart), the cubic Hermite estimate of a
/// peak between samples is within `(pi/2)^4 / 384`, 1.6 %, of that component's amplitude,
/// and every candidate that could hold the maximum is refined on the exact solution.
pub const SAMPLES_PER_PERIOD: f64 = 4.0;
/// Samples per period of the fastest mode of a crossing that spans at most [`FEW_PERIODS`] of
/// them: its samples are cheap next to the refinement of its maxima (exact evaluations, whose
/// Newton iterations start closer on a finer grid).
pub const SAMPLES_PER_PERIOD_FEW: f64 = 8.0;
/// See [`SAMPLES_PER_PERIOD_FEW`].
pub const FEW_PERIODS: f64 = 200.0;
/// The least [`ResponseOptions::samples_per_period`]: three samples per period still keep
/// the derivative's sign changes of the fastest component in separate intervals.
const LEAST_SAMPLES_PER_PERIOD: f64 = 3.0;
/// The largest [`ResponseOptions::samples_per_period`] (a check of the search, not a need).
const MOST_SAMPLES_PER_PERIOD: f64 = 64.0;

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
    /// Each axle's force spread uniformly over this length (m, `> 0`), centred on the axle:
    /// the distribution through sleepers and ballast of EN 1991-2 6.3.6.2 (Fig. 6.5). `None`:
    /// point forces, as in the paper. With a patch, time counts from the first patch's front
    /// edge reaching the bridge, and a reported position is that edge's.
    pub patch: Option<f64>,
}

impl MovingLoad {
    /// The paper's load: one force `P` at speed `v`.
    pub fn single(force: f64, speed: f64) -> Self {
        MovingLoad {
            axles: vec![Axle { offset: 0.0, force }],
            speed,
            patch: None,
        }
    }

    /// The same axles at another speed.
    pub fn at_speed(&self, speed: f64) -> Self {
        MovingLoad {
            axles: self.axles.clone(),
            speed,
            patch: self.patch,
        }
    }

    /// Distance from the front of the load to its back: from the first to the last axle, plus
    /// a patch's length.
    pub fn length(&self) -> f64 {
        self.axles.iter().map(|a| a.offset).fold(0.0, f64::max) + self.patch.unwrap_or(0.0)
    }

    /// What the march carries, `(offset, force)` from the front of the load: the axles, or,
    /// for a patch of length `b`, each patch's two edges, `+P / b` at its front and `-P / b`
    /// at its back (the system of [`modal::ModalSystem::integrated`], in which an edge exerts
    /// its weight times the running integral of the mode: the difference of the two is the
    /// patch's exact modal force).
    pub(crate) fn marched(&self) -> Vec<(f64, f64)> {
        match self.patch {
            None => self.axles.iter().map(|a| (a.offset, a.force)).collect(),
            Some(b) => self
                .axles
                .iter()
                .flat_map(|a| [(a.offset, a.force / b), (a.offset + b, -a.force / b)])
                .collect(),
        }
    }
}

/// The free-vibration window after the last axle has left the bridge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FreeWindow {
    /// A number of fundamental periods `2 pi / omega_1` of the modes given (default 3).
    Periods(f64),
    /// A duration in seconds.
    Seconds(f64),
}

impl FreeWindow {
    /// The window in seconds, with `omega1` the lowest circular frequency of the modes used.
    pub fn seconds(&self, omega1: f64) -> Result<f64, ResponseError> {
        let d = match *self {
            FreeWindow::Periods(n) => n * 2.0 * std::f64::consts::PI / omega1,
            FreeWindow::Seconds(s) => s,
        };
        if d.is_finite() && d >= 0.0 {
            Ok(d)
        } else {
            Err(ResponseError::InvalidOptions(format!(
                "free window must be >= 0, got {d}"
            )))
        }
    }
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
    /// Bending moments `M = -E I Theta'` (sagging positive) at the points (histories and
    /// extrema).
    pub moments: bool,
    /// Vertical accelerations at the points (histories and extrema).
    pub accelerations: bool,
    /// Largest estimated work accepted, in core-seconds ([`response_seconds`],
    /// [`sweep_seconds`], [`envelope_seconds`]).
    pub cost_limit: f64,
    /// Progress counting (crossings) and cooperative cancellation.
    pub progress: super::progress::ProgressHandle,
    /// Whether the free window's own extremes are wanted (`free_max`, and the extremes of
    /// accelerations that fall after the load has left). Without (an envelope, which needs only
    /// the largest deflection and acceleration magnitude over both phases), the free window is
    /// cut where the amplitudes of the free vibration prove at every point that the rest of it
    /// cannot exceed what was found (checked before every block of samples; the high modes
    /// decay within seconds); `free_max` is then the largest deflection over both phases.
    pub free_extremes: bool,
    /// The additional horizontal cable force `H_p(t)` of every cable unknown (extremes,
    /// statics and histories, [`Response::cable_force`]); ignored without a cable.
    pub cable_force: bool,
    /// The tower tops (hinged saddles only; [`Response::tower_tops`]): the horizontal force
    /// `H_p,j+1 - H_p,j` on each, its displacement and the base moment (Eqs. 7-9, see
    /// [`towers`](self::towers)). Refused for roller saddles and without a cable.
    pub tower_tops: bool,
    /// Sections along the girder ([`Response::sections`], see [`sections`](self::sections)):
    /// their deflection, sagging moment, shear and acceleration extremes, exact statics and
    /// Eq. (33); empty for none. [`section_points`] lays them out.
    pub sections: Vec<MeasuringPoint>,
    /// The support rotations ([`Response::support_rotations`]): the track's slope `eta'` and
    /// the bending rotation `Theta` on either side of every support, and their kinks (see
    /// [`supports`](self::supports)).
    pub support_rotations: bool,
    /// Samples per period of the fastest mode in the maximum search (at least 3; by default,
    /// `None`, [`SAMPLES_PER_PERIOD`] or [`SAMPLES_PER_PERIOD_FEW`]). The maxima do not depend
    /// on it: every candidate is refined on the closed form. Tests raise it to check that.
    pub samples_per_period: Option<f64>,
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
            progress: Default::default(),
            free_extremes: true,
            cable_force: false,
            tower_tops: false,
            sections: Vec::new(),
            support_rotations: false,
            samples_per_period: None,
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
    /// Bending moment `M = -E I Theta'` (sagging positive), when asked for.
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
    /// Largest magnitude of the static modal moment (`v -> 0`, same modes), signed, refined on
    /// the closed form over the load's travel (as the deflection's modal static maximum).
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

/// The additional horizontal cable force `H_p(t)` of one cable unknown (Eqs. 4-9): the whole
/// cable for roller saddles (Eq. 6), one span's segment for hinged ones (Eq. 7). With the
/// mass-normalised modes it is `sum_m H_p,m q_m(t)`, `H_p,m` the modes' `cable_force`.
#[derive(Debug, Clone, PartialEq)]
pub struct CableForceResponse {
    /// The cable unknown (0-based): 0 for roller saddles, the span index for hinged ones.
    pub unknown: usize,
    /// Largest `H_p` over the forced phase and the free window.
    pub max: Extremum,
    /// Smallest `H_p` over the forced phase and the free window.
    pub min: Extremum,
    /// Largest static `H_p` with the same modes (`v -> 0`): `sum_m H_p,m F_m / omega_m^2`
    /// (`position` is the leading axle's; `time` is it over the speed).
    pub static_max: Extremum,
    /// Smallest static `H_p` with the same modes.
    pub static_min: Extremum,
    /// Largest exact static `H_p` (influence line, no modal truncation).
    pub static_exact_max: Extremum,
    /// Smallest exact static `H_p`.
    pub static_exact_min: Extremum,
    /// Eq. (33) on the side (max or min) of the larger static magnitude,
    /// `100 (max - static_max) / static_max` (or the same of the minima), in percent; `None`
    /// where that static extreme is 0.
    pub amplification: Option<f64>,
    /// Histories (`dynamic`, `static_modal`, `static_exact`; no moment or acceleration), when
    /// asked for.
    pub history: Option<PointHistory>,
}

/// The response of the bridge to one moving load.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// The cable forces, one per cable unknown, when asked for ([`ResponseOptions::cable_force`]);
    /// empty otherwise and without a cable.
    pub cable_force: Vec<CableForceResponse>,
    /// The tower tops, one per tower in order, when asked for ([`ResponseOptions::tower_tops`]);
    /// empty otherwise.
    pub tower_tops: Vec<TowerTopResponse>,
    /// The sections' envelopes, one per section of [`ResponseOptions::sections`] in order;
    /// empty without.
    pub sections: Vec<SectionResponse>,
    /// The supports, one per support in order (0 the left abutment), when asked for
    /// ([`ResponseOptions::support_rotations`]); empty otherwise.
    pub support_rotations: Vec<SupportRotationResponse>,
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
    #[error(
        "estimated work of {cost:.3} core-seconds exceeds the limit of {limit:.3} core-seconds"
    )]
    TooExpensive {
        /// Estimated work in core-seconds.
        cost: f64,
        /// The limit in core-seconds.
        limit: f64,
    },
    /// The static solution failed (a singular structure).
    #[error("static solution: {0}")]
    Statics(String),
    /// The caller cancelled the job ([`super::progress::Progress::cancel`]).
    #[error("the computation was cancelled")]
    Cancelled,
}

impl From<super::progress::Cancelled> for ResponseError {
    fn from(_: super::progress::Cancelled) -> Self {
        ResponseError::Cancelled
    }
}

/// The checks every crossing shares: a finite speed `> 0` and at least 2 samples per phase.
pub(super) fn check_crossing(
    load: &MovingLoad,
    options: &ResponseOptions,
) -> Result<(), ResponseError> {
    let v = load.speed;
    if !(v.is_finite() && v > 0.0) {
        return Err(ResponseError::InvalidSpeed(v));
    }
    check_patch(load.patch)?;
    if options.samples < 2 || options.free_samples < 2 {
        return Err(ResponseError::InvalidOptions(
            "samples and free_samples must be >= 2".into(),
        ));
    }
    if let Some(density) = options.samples_per_period
        && !(LEAST_SAMPLES_PER_PERIOD..=MOST_SAMPLES_PER_PERIOD).contains(&density)
    {
        return Err(ResponseError::InvalidOptions(format!(
            "samples_per_period must lie in [{LEAST_SAMPLES_PER_PERIOD}, {MOST_SAMPLES_PER_PERIOD}], got {density}"
        )));
    }
    Ok(())
}

fn extremum_finite(e: &Extremum) -> bool {
    e.value.is_finite() && e.time.is_finite() && e.position.is_finite()
}

/// A cable-like row's result (a cable force, a tower's or a support's row, a section's
/// quantity) is finite throughout.
fn cable_finite(c: &CableForceResponse) -> bool {
    [
        &c.max,
        &c.min,
        &c.static_max,
        &c.static_min,
        &c.static_exact_max,
        &c.static_exact_min,
    ]
    .into_iter()
    .all(extremum_finite)
        && c.amplification.is_none_or(f64::is_finite)
        && c.history.as_ref().is_none_or(|h| {
            h.dynamic
                .iter()
                .chain(&h.static_modal)
                .chain(&h.static_exact)
                .all(|x| x.is_finite())
        })
}

fn all_finite(r: &Response) -> bool {
    let ex = extremum_finite;
    r.points.iter().all(|p| {
        ex(&p.dynamic_max)
            && ex(&p.static_max)
            && ex(&p.static_exact_max)
            && ex(&p.free_max)
            && p.amplification.is_finite()
            && p.moment
                .is_none_or(|m| ex(&m.max) && ex(&m.min) && m.static_extreme.is_finite())
            && p.acceleration.is_none_or(|a| ex(&a.max) && ex(&a.min))
            && p.history.as_ref().is_none_or(|h| {
                h.dynamic
                    .iter()
                    .chain(&h.static_modal)
                    .chain(&h.static_exact)
                    .all(|x| x.is_finite())
                    && h.moment
                        .as_ref()
                        .is_none_or(|m| m.iter().all(|x| x.is_finite()))
                    && h.acceleration
                        .as_ref()
                        .is_none_or(|m| m.iter().all(|x| x.is_finite()))
            })
    }) && r
        .exit_state
        .iter()
        .all(|s| s[0].is_finite() && s[1].is_finite())
        && r.sections.iter().all(|s| {
            [&s.deflection, &s.moment, &s.shear]
                .into_iter()
                .all(cable_finite)
                && ex(&s.acceleration.max)
                && ex(&s.acceleration.min)
        })
        && r.cable_force.iter().all(cable_finite)
}

/// What every crossing of `load` shares, whatever its speed: the prepared computation (with its
/// cable forces when `options.cable_force`, then its towers' top forces when
/// `options.tower_tops`), the load's static maxima at the points and those of the cable forces
/// and tower forces (in `prep.cables`' order).
pub(crate) fn prepare_load(
    bridge: &Bridge,
    theory: &Theory,
    modes: &[Mode],
    load: &MovingLoad,
    points: &[MeasuringPoint],
    options: &ResponseOptions,
) -> Result<(Prepared, Vec<PointStatics>, Vec<CableStatics>), ResponseError> {
    let prep = prepare(bridge, theory, modes, points, options)?;
    let samples = prep.static_samples();
    let statics = prep.static_maxima(load, samples, options.moments);
    let cable_statics = prep.cable_statics(load, samples);
    Ok((prep, statics, cable_statics))
}

/// The prepared computation of every crossing of a call, whatever the load: the points, then
/// in `prep.cables`' order the cable forces when `options.cable_force`, the towers' top forces
/// when `options.tower_tops`, the support rotations' rows when `options.support_rotations`
/// and the sections' rows (refused: tower tops without hinged saddles).
pub(crate) fn prepare(
    bridge: &Bridge,
    theory: &Theory,
    modes: &[Mode],
    points: &[MeasuringPoint],
    options: &ResponseOptions,
) -> Result<Prepared, ResponseError> {
    check_tower_tops(bridge, options)?;
    let mut prep = Prepared::new(bridge, theory, modes, points, &options.damping)?;
    if options.cable_force {
        prep = prep.with_cable_force(bridge, theory, modes)?;
    }
    if options.tower_tops {
        prep = prep.with_tower_tops(bridge, theory, modes)?;
    }
    if options.support_rotations {
        prep = prep.with_support_rotations(bridge, theory, modes)?;
    }
    // The sections' rows end `cables` (see `sections`).
    prep.with_sections(bridge, theory, modes, &options.sections)
}

/// Tower tops need towers in the cable equations: hinged saddles.
fn check_tower_tops(bridge: &Bridge, options: &ResponseOptions) -> Result<(), ResponseError> {
    let hinged = bridge
        .cable()
        .is_some_and(|c| c.connection == crate::model::Connection::Hinged);
    if options.tower_tops && !hinged {
        return Err(ResponseError::InvalidOptions(
            "tower_tops needs hinged saddles (with roller saddles no tower takes a horizontal \
             force)"
                .into(),
        ));
    }
    Ok(())
}

/// Splits the support rotations' rows (the last `prep.support_rows`) off a result's cable
/// forces into its support rotations, then the towers' force rows (after `prep.towers_from`)
/// into its tower tops.
pub(crate) fn split_tower_tops(bridge: &Bridge, prep: &Prepared, r: &mut Response) {
    if prep.support_rows > 0 {
        let rows = r
            .cable_force
            .split_off(r.cable_force.len() - prep.support_rows);
        let rows = rows.into_iter().map(TowerQuantity::from).collect();
        r.support_rotations = supports::support_rotations(bridge.spans().len(), rows);
    }
    if r.cable_force.len() > prep.towers_from {
        let rows = r.cable_force.split_off(prep.towers_from);
        r.tower_tops = towers::tower_tops(bridge, rows);
    }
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
    check_axles(&load.axles)?;
    check_patch_on(bridge, load.patch)?;
    if !(load.speed.is_finite() && load.speed > 0.0) {
        return Err(ResponseError::InvalidSpeed(load.speed));
    }
    cost::check(
        response_seconds(bridge, modes, points.len(), load, options)?,
        options.cost_limit,
    )?;
    options.progress.plan(1);
    options.progress.check()?;
    let prep = prepare(bridge, theory, modes, points, options)?;
    let samples = prep.static_samples();
    let statics = respond::LoadStatics::Beside(samples);
    // On a worker of the pool, so that the statics computed beside the march take its other
    // worker (and no more threads than cores run).
    let mut r =
        rayon::scope(|_| respond::respond(&prep, load, options, statics, options.histories, true))?;
    options.progress.advance(1);
    if !all_finite(&r) {
        return Err(ResponseError::InvalidOptions(
            "the response is not finite (numerical failure); please report".into(),
        ));
    }
    split_tower_tops(bridge, &prep, &mut r);
    Ok(r)
}

/// The order in which the crossings of a sweep or an envelope are computed (the answers do
/// not depend on it: see [`fold_by_speed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CrossingOrder {
    /// In the order given.
    AsGiven,
    /// The fastest first (ties in the order given).
    FastestFirst,
}

impl CrossingOrder {
    /// Fastest first where the crossings share the sections' bounds
    /// ([`Prepared::section_bounds`]): the largest responses, which the fastest crossings
    /// mostly give, raise them early and spare the later crossings most refinements (the
    /// 12-mode HSLM envelope with 123 sections makes 64.6k exact evaluations in its crossings
    /// instead of 156k). As given otherwise: a sweep's slowest crossings, its longest, come
    /// first in its rising speeds and do not keep a worker busy at the end.
    pub(crate) fn of(prep: &Prepared) -> CrossingOrder {
        if prep.section_count > 0 {
            CrossingOrder::FastestFirst
        } else {
            CrossingOrder::AsGiven
        }
    }
}

/// `f(i)` for every `i` of `speeds`, in parallel, computed in `order`, each folded into `acc`
/// by `add(acc, i, f(i))` as soon as it is done (under a lock), so that the results are never
/// all held at once: an envelope's memory does not grow with its crossings. `add` must give
/// the same `acc` whatever order it is called in (see [`Precedence`]).
pub(crate) fn fold_by_speed<T: Send, A: Send>(
    speeds: &[f64],
    order: CrossingOrder,
    f: impl Fn(usize) -> T + Sync,
    acc: A,
    add: impl Fn(&mut A, usize, T) + Sync,
) -> A {
    let acc = std::sync::Mutex::new(acc);
    let run = |i: usize| {
        let r = f(i);
        add(&mut acc.lock().unwrap_or_else(|e| e.into_inner()), i, r);
    };
    match order {
        CrossingOrder::AsGiven => (0..speeds.len()).into_par_iter().for_each(run),
        CrossingOrder::FastestFirst => {
            let mut order: Vec<usize> = (0..speeds.len()).collect();
            order.sort_by(|&a, &b| speeds[b].total_cmp(&speeds[a]).then(a.cmp(&b)));
            order.into_par_iter().for_each(run);
        }
    }
    acc.into_inner().unwrap_or_else(|e| e.into_inner())
}

/// The first error in index order of some folded crossings ([`fold_by_speed`]), whatever
/// order they were computed in.
#[derive(Debug, Default)]
pub(crate) struct FirstError(Option<(usize, ResponseError)>);

impl FirstError {
    /// Keeps crossing `i`'s error if it comes first.
    pub(crate) fn keep(&mut self, i: usize, e: ResponseError) {
        if self.0.as_ref().is_none_or(|(j, _)| i < *j) {
            self.0 = Some((i, e));
        }
    }

    /// `Err` with the first error kept, if any.
    pub(crate) fn result(self) -> Result<(), ResponseError> {
        match self.0 {
            Some((_, e)) => Err(e),
            None => Ok(()),
        }
    }
}

/// Maxima only (no histories, no exit state) at one speed, for sweeps and envelopes;
/// `cable_statics` one per cable force of `prep` ([`Prepared::cable_statics`]). The towers'
/// force rows stay in the result's `cable_force`, after `prep.towers_from`, then the support
/// rotations' (the last `prep.support_rows`; [`split_tower_tops`]).
pub(crate) fn maxima_at_speed(
    prep: &Prepared,
    load: &MovingLoad,
    options: &ResponseOptions,
    statics: &[PointStatics],
    cable_statics: &[CableStatics],
) -> Result<Response, ResponseError> {
    options.progress.check()?;
    let given = respond::LoadStatics::Given(statics, cable_statics);
    let r = respond::respond(prep, load, options, given, false, false)?;
    options.progress.advance(1);
    if !all_finite(&r) {
        return Err(ResponseError::InvalidOptions(
            "the response is not finite (numerical failure); please report".into(),
        ));
    }
    Ok(r)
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
