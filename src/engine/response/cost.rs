//! Work estimates of moving-load computations in core-seconds, for refusing a request before it
//! runs.
//!
//! One crossing costs, per sample of its march, a pass over the shape terms of the modes on the
//! occupied spans (forced phase only), the free transition and the column of every marched
//! mode, and the dense products of the outputs at the points; per axle event, one pass over the
//! terms of two spans; and per point, the trackers of its maxima and their refinement. The
//! sample counts are those the engine itself will use ([`phase_samples`]), so the estimate
//! follows the time of the computation: the constants were calibrated against the release build
//! on the project's 2-core machine (`examples/calibrate_cost.rs`; the estimate and the measured
//! time of every benchmark case agree within a factor of 2, figures in the README).

use super::modal::polynomial_modes;
use super::respond::{BLOCK, MAX_SEARCH_SAMPLES};
use super::{MovingLoad, ResponseError, ResponseOptions};
use crate::engine::modes::Mode;
use crate::model::Bridge;

/// Samples per block of the march (a checkpoint each).
const BLOCK_SAMPLES: f64 = BLOCK as f64;

/// Seconds per marched mode, occupied span and forced step (the aggregates' pass).
const SPAN_PASS: f64 = 3.2e-9;
/// Seconds per marched mode and sample (free transition, step overhead).
const MODE_SAMPLE: f64 = 3.5e-9;
/// Seconds per marched mode, quantity and sample (the output columns).
const MODE_QUANTITY: f64 = 0.8e-9;
/// Seconds per marched mode, point and quantity and sample (the dense products).
const PRODUCT: f64 = 0.12e-9;
/// Seconds per point, quantity and sample (the trackers).
const TRACKER: f64 = 5.5e-9;
/// Seconds per marched mode and axle event (an axle's piece over part of a step).
const EVENT: f64 = 0.13e-6;
/// Seconds per point and quantity of refinement (Newton on the closed form from a checkpoint).
const REFINE: f64 = 0.6e-6;
/// Seconds per crossing, whatever its size (kernels, set-up).
const FIXED: f64 = 200e-6;
/// Seconds per axle event whatever the modes (the event's step taken alone, the shared
/// pieces looked up).
const EVENT_FIXED: f64 = 2.5e-6;
/// Seconds per point of a computation's preparation (its influence line and modal values).
const PREPARE_POINT: f64 = 0.05e-3;
/// Seconds per polynomial mode ([`super::modal::polynomial_modes`]) and axle event, marched
/// or marched again from a checkpoint by an evaluation of the closed form: its Taylor shifts
/// and its zero-state integrals (`calibrate_cost polynomial`).
const POLY_EVENT: f64 = 0.5e-6;
/// Evaluations of the closed form per row whose accelerations are refined, each marching
/// half a block's events again from its checkpoint on average (an acceleration's extremes sit
/// at kinks, where axles cross supports, and slow modes put a whole crossing in one block)
/// (`calibrate_cost polynomial`, HSLM-A1 on a 770 m span of twelve such modes: 33 ms with one
/// point, 110 ms with nine, 1.2 ms without accelerations).
const ACCELERATION_EVALUATIONS: f64 = 40.0;
/// Block re-marches per crossing with accelerations, whatever its rows (the same
/// measurement).
const ACCELERATION_CROSSING: f64 = 22.0;
/// A patch load's march against a point load's of as many axles, per step: every mode has
/// a polynomial part (the running integral of its constant term), marched per mode.
const PATCH_SPAN_PASS: f64 = 2.0;
/// A patch load's event (an edge's piece) against a point axle's: the polynomial part's
/// zero-state integrals per mode.
const PATCH_EVENT: f64 = 1.6;
/// The share of the free window an envelope marches: only the largest values over both phases
/// matter there, and the free window's bound (`free_bound`) proves most of it cannot hold them
/// (on the paper's bridge with every mode to 30 Hz, 36 % of its samples are marched).
const FREE_WINDOW_MARCHED: f64 = 0.4;
/// Influence-line evaluations of a patch's exact static value against a point axle's one (a
/// Gauss rule on each piece, partly tabulated).
const PATCH_STATIC: f64 = 12.0;

/// The least sample counts of the two phases, `(forced, free)`: the history samples asked for,
/// or, without histories, none beyond what the maximum search needs ([`phase_samples`]: eight
/// [`super::SAMPLES_PER_PERIOD`]
/// or [`super::SAMPLES_PER_PERIOD_FEW`] per period of the fastest mode by default, two steps per span crossing).
pub(super) fn least_samples(options: &ResponseOptions, histories: bool) -> (usize, usize) {
    if histories {
        (options.samples, options.free_samples)
    } else {
        (2, 2)
    }
}

/// The sample counts of one crossing: `(forced intervals, history stride, free intervals,
/// history stride)`, exactly as the engine samples it. An axle meets at most one support per
/// step (see `march`): the forced steps are no longer than half the shortest span's crossing.
#[allow(clippy::too_many_arguments)]
pub(super) fn phase_samples(
    tf: f64,
    window: f64,
    omega: f64,
    v: f64,
    shortest_span: f64,
    samples: usize,
    free_samples: usize,
    density: Option<f64>,
) -> (usize, usize, usize, usize) {
    let periods = tf * omega / (2.0 * std::f64::consts::PI);
    let density = density.unwrap_or(if periods <= super::FEW_PERIODS {
        super::SAMPLES_PER_PERIOD_FEW
    } else {
        super::SAMPLES_PER_PERIOD
    });
    let out_f = samples - 1;
    let out_w = free_samples - 1;
    let crossing = (2.0 * tf * v / shortest_span).ceil() as usize;
    let kf = intervals_for(tf, omega, out_f.max(crossing), density).div_ceil(out_f);
    let kw = intervals_for(window, omega, out_w, density).div_ceil(out_w);
    let nw = if window > 0.0 { out_w * kw } else { 0 };
    // Saturating: a speed so small that the crossing's duration is not finite (5e-324 m/s)
    // asks for more samples than a usize holds; the estimate must then be huge (a 422), not
    // an overflow (a panic with overflow checks, a wrapped and wrong estimate without).
    (out_f.saturating_mul(kf), kf, nw, kw)
}

/// Sample intervals over `duration` for the fastest mode `omega`: `density` per period, at
/// least `minimum`, at most [`MAX_SEARCH_SAMPLES`].
pub(super) fn intervals_for(duration: f64, omega: f64, minimum: usize, density: f64) -> usize {
    let n = (duration * omega / (2.0 * std::f64::consts::PI) * density).ceil();
    (n.min(MAX_SEARCH_SAMPLES as f64) as usize)
        .max(minimum)
        .max(1)
}

/// The shape of one crossing's computation, known before it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossingWork {
    /// Forced-phase samples of the march.
    pub forced_samples: usize,
    /// Free-window samples marched (for an envelope, the share it is expected to march).
    pub free_samples: usize,
    /// Marched modes (at most the modes given).
    pub modes: usize,
    /// Output rows of the dense products: the measuring points, plus one per cable unknown
    /// with [`ResponseOptions::cable_force`], per tower with `tower_tops` and per support
    /// rotation row (each a deflection-like row with its trackers).
    pub points: usize,
    /// The sections' rows (three per section: deflection, moment, shear), which take fewer
    /// products and trackers than a point ([`SECTION_QUANTITIES`]).
    pub section_rows: usize,
    /// Quantities per point and sample (deflection and its rate, 2 more with accelerations,
    /// 3 more with moments, 1 more for static curves).
    pub quantities: usize,
    /// Mean number of spans an axle is on over the forced phase.
    pub occupied_spans: f64,
    /// Axle events (an axle, or a patch's edge, entering or leaving a span).
    pub events: usize,
    /// Whether the load is spread over patches (its edges marched, [`MovingLoad::patch`]).
    pub patch: bool,
    /// Modes with polynomial parts ([`super::modal::polynomial_modes`]), marched term by
    /// term per axle event.
    pub polynomial_modes: usize,
    /// Points whose accelerations are refined (0 without accelerations; the sections'
    /// accelerations, passed over on their bounds in most blocks of a sweep or an envelope,
    /// are in [`SECTION_QUANTITIES`]).
    pub acceleration_rows: usize,
}

impl CrossingWork {
    /// The work of `load` crossing `bridge` with `modes`, `points` measuring points and
    /// `options` (`histories`: whether histories are recorded).
    pub fn new(
        bridge: &Bridge,
        modes: &[Mode],
        points: usize,
        load: &MovingLoad,
        options: &ResponseOptions,
        histories: bool,
    ) -> Result<CrossingWork, ResponseError> {
        let polynomial = polynomial_modes(modes);
        Self::with_polynomial(bridge, modes, points, load, options, histories, polynomial)
    }

    /// [`CrossingWork::new`] where `modes` have `polynomial` polynomial modes (counted once
    /// for all the speeds of a sweep: each count reads every mode's shape terms).
    fn with_polynomial(
        bridge: &Bridge,
        modes: &[Mode],
        points: usize,
        load: &MovingLoad,
        options: &ResponseOptions,
        histories: bool,
        polynomial: usize,
    ) -> Result<CrossingWork, ResponseError> {
        super::check_crossing(load, options)?;
        let v = load.speed;
        let lengths: Vec<f64> = bridge.spans().iter().map(|s| s.length).collect();
        let total: f64 = lengths.iter().sum();
        let shortest = lengths.iter().copied().fold(f64::INFINITY, f64::min);
        let len = load.length();
        let omega1 = modes.iter().map(|m| m.omega).fold(f64::INFINITY, f64::min);
        let omega = modes.iter().map(|m| m.omega).fold(0.0, f64::max);
        let window = options.free_window.seconds(omega1)?;
        let tf = (total + len) / v;
        let (least_f, least_w) = least_samples(options, histories);
        let density = options.samples_per_period;
        let (nf, _, nw, _) =
            phase_samples(tf, window, omega, v, shortest, least_f, least_w, density);
        let quantities =
            2 + if options.accelerations || !options.sections.is_empty() {
                2
            } else {
                0
            } + if options.moments { 3 } else { 0 }
                + usize::from(histories || options.moments);
        // The free window is cut where it provably cannot hold the maxima (see `respond`).
        let may_cut =
            !options.free_extremes && !options.moments && cable_rows(bridge, options) == 0;
        let nw = if may_cut {
            (nw as f64 * FREE_WINDOW_MARCHED).ceil() as usize
        } else {
            nw
        };
        Ok(CrossingWork {
            forced_samples: nf,
            free_samples: nw,
            modes: modes.len(),
            points: points + cable_rows(bridge, options),
            section_rows: section_rows(options),
            quantities,
            occupied_spans: (total + lengths.len() as f64 * len) / (total + len),
            events: load.marched().len() * (lengths.len() + 1),
            patch: load.patch.is_some(),
            polynomial_modes: polynomial,
            // An envelope's crossings refine only the accelerations that can be its largest:
            // about one point's (`calibrate_cost polynomial`: nine points' envelope 8.9
            // core-seconds against one's 7.8).
            acceleration_rows: match (options.accelerations, options.free_extremes) {
                (false, _) => 0,
                (true, true) => points,
                (true, false) => points.min(1),
            },
        })
    }

    /// The estimated time on one core, in seconds.
    pub fn core_seconds(&self) -> f64 {
        let (m, q) = (self.modes as f64, self.quantities as f64);
        // A section row as a share of a point's quantities.
        let p = self.points as f64 + self.section_rows as f64 * SECTION_QUANTITIES / q;
        let samples = self.forced_samples as f64 + self.free_samples as f64;
        let (pass, event) = if self.patch {
            (SPAN_PASS * PATCH_SPAN_PASS, EVENT * PATCH_EVENT)
        } else {
            (SPAN_PASS, EVENT)
        };
        FIXED
            + self.forced_samples as f64 * m * self.occupied_spans * pass
            + samples
                * (m * (MODE_SAMPLE + q * MODE_QUANTITY) + m * p * q * PRODUCT + p * q * TRACKER)
            + self.events as f64 * (m * event + EVENT_FIXED)
            + p * q * m * REFINE
            + self.polynomial_seconds()
    }

    /// The polynomial modes' work: every event marched, and again by the refinement of the
    /// accelerations from their blocks' checkpoints (a block's share of the events each).
    fn polynomial_seconds(&self) -> f64 {
        let g = self.polynomial_modes as f64;
        let events = self.events as f64;
        let block_share = (BLOCK_SAMPLES / self.forced_samples.max(1) as f64).min(1.0);
        let evaluations = if self.acceleration_rows > 0 {
            ACCELERATION_CROSSING + self.acceleration_rows as f64 * ACCELERATION_EVALUATIONS * 0.5
        } else {
            0.0
        };
        g * events * POLY_EVENT * (1.0 + evaluations * block_share)
    }
}

/// The cable-force outputs of a computation: one per cable unknown when asked for, one per
/// tower (its top force, a row like a cable force's) with tower tops, and the support
/// rotations' rows ([`super::support_row_count`]).
fn cable_rows(bridge: &Bridge, options: &ResponseOptions) -> usize {
    let cables = if options.cable_force {
        bridge.cable_unknowns()
    } else {
        0
    };
    cables
        + usize::from(options.tower_tops) * bridge.towers().len()
        + usize::from(options.support_rotations) * super::support_row_count(bridge.spans().len())
}

/// The sections' rows (three per section).
fn section_rows(options: &ResponseOptions) -> usize {
    super::sections::ROWS * options.sections.len()
}

/// Products and trackers per section row and sample, in quantities of a point: a
/// deflection row's four (with its acceleration's), a moment's and a shear's two (value and
/// rate), each with one pair of trackers; as measured (`calibrate_cost sections`), half of
/// that, because a row is passed over on its bound in most blocks of a sweep's or an
/// envelope's crossings and a single crossing's section rows share the block's products.
const SECTION_QUANTITIES: f64 = 8.0 / 3.0 * 0.5;

/// A section row's static work against a point's curve ([`statics_seconds`]): one curve per
/// row (its minimum is its maximum's negated), the lines' shared closed form (one solve of
/// the redundants per position for all the rows), and no preparation of its own.
const SECTION_STATICS: f64 = 0.5;

/// Refuses a job whose estimate exceeds the limit (both in core-seconds).
pub(super) fn check(estimate: f64, limit: f64) -> Result<(), ResponseError> {
    if estimate > limit {
        Err(ResponseError::TooExpensive {
            cost: estimate,
            limit,
        })
    } else {
        Ok(())
    }
}

/// Seconds per point, axle and position sample of the exact static curve (an influence line
/// evaluation).
const STATIC_CURVE: f64 = 0.1e-6;
/// Seconds per point, axle and position of a lookup in a tabulated static curve (the grid
/// aligned to the train, `grid::static_grid`).
const STATIC_LOOKUP: f64 = 2e-9;
/// Evaluations of the exact static curve per point and axle in the refinement of its maximum
/// (Brent's method on the closed form).
const STATIC_REFINE: f64 = 40.0;
/// An envelope's crossing against a single crossing of the same size, as measured
/// (`calibrate_cost`: the ten HSLM-A trains at 61 speeds, 12-267 modes): it looks for the
/// largest values over both phases only, so its trackers keep less and most of its free window
/// is cut. Patch loads (whose crossings march every mode's polynomial part) keep their full
/// estimate: the envelope of the ten trains on rail supports and patches measured 50 CPU-seconds
/// against 47 estimated with this share applied.
const ENVELOPE_CROSSING: f64 = 0.6;
/// Refinement crossings per point and criterion of an envelope (the coarse speeds of its
/// candidates' brackets, shared, and Brent's method).
const REFINEMENT_CROSSINGS: f64 = 9.0;

/// Core-seconds of the speed-independent part of one load: the static maxima (a force march
/// and the exact influence-line curve under every axle).
pub fn statics_seconds(bridge: &Bridge, modes: &[Mode], points: usize, load: &MovingLoad) -> f64 {
    let omega1 = modes.iter().map(|m| m.omega).fold(f64::INFINITY, f64::min);
    let omega = modes.iter().map(|m| m.omega).fold(0.0, f64::max);
    let n = 64.0 * bridge.spans().len() as f64 + 16.0 * (omega / omega1).sqrt();
    let n = n.min(20_000.0);
    let per_eval = if load.patch.is_some() {
        PATCH_STATIC * STATIC_CURVE
    } else {
        STATIC_CURVE
    };
    // The exact curve as the engine computes it: on the grid aligned to the train when that
    // is cheaper (its offset classes' tables and a lookup per axle and position), else every
    // axle at every position; then the refinement.
    let total: f64 = bridge.spans().iter().map(|s| s.length).sum();
    let xmax = total + load.length();
    let lengths: Vec<f64> = bridge.spans().iter().map(|s| s.length).collect();
    let samples = super::grid::static_positions(n as usize, load.axles.len(), &lengths, xmax);
    let dx = xmax / (samples - 1) as f64;
    let axles = load.axles.len() as f64;
    let curve = match super::grid::load_static_grid(load, dx, xmax, total, samples) {
        Some(g) => {
            g.remainder.len() as f64 * (total / g.step + 2.0) * per_eval
                + g.class.len() as f64 * (xmax / g.step + 1.0) * STATIC_LOOKUP
        }
        None => samples as f64 * axles * per_eval,
    };
    // The static modal march over the positions (a train's at least its floor).
    let march = n.max(samples as f64) * modes.len() as f64 * 2e-9;
    points as f64 * (curve + STATIC_REFINE * axles * per_eval + march + PREPARE_POINT)
}

/// Core-seconds of [`super::moving_load_response`].
pub fn response_seconds(
    bridge: &Bridge,
    modes: &[Mode],
    points: usize,
    load: &MovingLoad,
    options: &ResponseOptions,
) -> Result<f64, ResponseError> {
    let w = CrossingWork::new(bridge, modes, points, load, options, options.histories)?;
    Ok(w.core_seconds() + load_statics_seconds(bridge, modes, points, load, options))
}

/// Core-seconds of a load's statics: the points', the cable-like rows' (two curves each, the
/// maximum and the minimum) and the sections' rows' ([`SECTION_STATICS`]).
fn load_statics_seconds(
    bridge: &Bridge,
    modes: &[Mode],
    points: usize,
    load: &MovingLoad,
    options: &ResponseOptions,
) -> f64 {
    let curves = points + 2 * cable_rows(bridge, options);
    let one = statics_seconds(bridge, modes, 1, load);
    // A train's curves have too many breaks to be searched piece by piece: every sampled
    // peak near the best is refined by Brent's method, at kinks mostly (about 64 evaluations
    // of every axle per row on HSLM-A1, against 20 for a point's curve).
    let train = if load.axles.len() > 1 && load.patch.is_none() {
        TRAIN_SECTION_REFINE * load.axles.len() as f64 * STATIC_CURVE
    } else {
        0.0
    };
    // `statics_seconds` is per curve: `curves` of them cost `curves` times one.
    curves as f64 * one
        + section_rows(options) as f64 * (SECTION_STATICS * (one - PREPARE_POINT) + train)
}

/// Evaluations of every axle per section row of a train's exact static refinement beyond a
/// point curve's share ([`SECTION_STATICS`] of [`STATIC_REFINE`]), as measured.
const TRAIN_SECTION_REFINE: f64 = 45.0;

/// Core-seconds of a sweep of `load` over `speeds` (0 is the static case: free).
pub fn sweep_seconds(
    bridge: &Bridge,
    modes: &[Mode],
    points: usize,
    load: &MovingLoad,
    speeds: &[f64],
    options: &ResponseOptions,
) -> Result<f64, ResponseError> {
    let polynomial = polynomial_modes(modes);
    sweep_seconds_of(bridge, modes, points, load, speeds, options, polynomial)
}

/// [`sweep_seconds`] where `modes` have `polynomial` polynomial modes.
fn sweep_seconds_of(
    bridge: &Bridge,
    modes: &[Mode],
    points: usize,
    load: &MovingLoad,
    speeds: &[f64],
    options: &ResponseOptions,
    polynomial: usize,
) -> Result<f64, ResponseError> {
    let mut total = load_statics_seconds(bridge, modes, points, load, options);
    for &v in speeds.iter().filter(|&&v| v != 0.0) {
        let load = load.at_speed(v);
        total += CrossingWork::with_polynomial(
            bridge, modes, points, &load, options, false, polynomial,
        )?
        .core_seconds();
    }
    Ok(total)
}

/// Core-seconds of an envelope of `trains` (axle lists) over `speeds`, the refinement of its
/// critical speeds included.
pub fn envelope_seconds(
    bridge: &Bridge,
    modes: &[Mode],
    points: usize,
    trains: &[MovingLoad],
    speeds: &[f64],
    options: &ResponseOptions,
) -> Result<f64, ResponseError> {
    // An envelope's crossings look for the largest values over both phases only (see
    // `trains::envelope`): their free windows are cut.
    let options = &ResponseOptions {
        free_extremes: false,
        ..options.clone()
    };
    let polynomial = polynomial_modes(modes);
    let mut total = 0.0;
    let mut crossings = 0usize;
    for t in trains {
        total += sweep_seconds_of(bridge, modes, points, t, speeds, options, polynomial)?;
        crossings += speeds.len();
    }
    let criteria = if options.accelerations { 3.0 } else { 2.0 };
    let refinement = (criteria * points as f64 * REFINEMENT_CROSSINGS).min(crossings as f64);
    // Patch loads keep their full estimate, and so do polynomial modes (their marches, not
    // cut, dominate), in their share of the modes.
    let polynomial = polynomial as f64 / modes.len().max(1) as f64;
    let share = if trains.iter().any(|t| t.patch.is_some()) {
        1.0
    } else {
        ENVELOPE_CROSSING + (1.0 - ENVELOPE_CROSSING) * polynomial
    };
    let grid = share * total.max(0.0);
    Ok(grid + grid / crossings.max(1) as f64 * refinement)
}
