//! The refinement of a crossing's extremes on the closed form, after its march: every
//! tracker's candidates ([`Tracker::finish`]) evaluated exactly from the march's checkpoints
//! ([`Evaluator`]), the cable-like rows' (cable forces, towers, support rotations, sections)
//! in chunks that may run in parallel, each chunk with its own evaluator.

use super::ResponseError;
use super::march::{Course, MarchState, StepKernels};
use super::maxima::{ExactEval, Tolerance, Tracker};
use super::modal::{ModalSystem, derivatives};
use super::sections::Bounds;
use super::series::Series;
use crate::engine::progress::ProgressHandle;
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};

/// A quantity at a point.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Quantity {
    /// The deflection (or any row's value: a cable force, a section's moment or shear).
    Deflection,
    /// The bending moment at a point.
    Moment,
    /// The acceleration (the value row's second derivative).
    Acceleration,
}

/// `(y, y', y'')` of a quantity with modal weights `w` (per mode) from the modal state and
/// forces.
fn quantity3(
    sys: &ModalSystem,
    active: &[usize],
    w: &[f64],
    q: Quantity,
    st: &[[f64; 2]],
    f: &[[f64; 3]],
) -> (f64, f64, f64) {
    let o = if q == Quantity::Acceleration { 2 } else { 0 };
    let mut out = (0.0, 0.0, 0.0);
    for &m in active {
        let d = derivatives(sys.omega[m], sys.zeta[m], st[m], f[m]);
        out.0 += w[m] * d[o];
        out.1 += w[m] * d[o + 1];
        out.2 += w[m] * d[o + 2];
    }
    out
}

/// One phase of uniform steps: the forced phase (load on the bridge) or the free window.
pub(super) struct Phase {
    /// Its start.
    pub(super) t0: f64,
    /// Its end.
    pub(super) t1: f64,
    /// Its steps.
    pub(super) n: usize,
    /// Its step.
    pub(super) h: f64,
    /// The kernels of a step.
    pub(super) kern: StepKernels,
    /// The kernels of the last step, when it is shorter (a grid aligned to the train).
    pub(super) last: Option<StepKernels>,
}

impl Phase {
    /// The time of sample `j` (`0..=n`), the same however it is reached.
    pub(super) fn time(&self, j: usize) -> f64 {
        if j == self.n {
            self.t1
        } else {
            self.t0 + j as f64 * self.h
        }
    }
}

/// Where a candidate maximum can be evaluated exactly: the march state at sample `j0 - steps`
/// of phase `phase`, `steps` before the candidate's interval starts at sample `j0`.
#[derive(Clone)]
pub(super) struct Ctx {
    pub(super) ck: Arc<MarchState>,
    pub(super) steps: usize,
    pub(super) j0: usize,
    pub(super) phase: usize,
}

/// Most march states the [`Evaluator`] keeps (then it starts again: a bound on memory for
/// curves with very many candidates).
const MOST_CACHED_STATES: usize = 4096;

/// Exact evaluations inside a march, from candidates' checkpoints: the state at the start of
/// every candidate's interval is marched once from its block's checkpoint and kept, and a
/// later interval of the same block is marched on from the nearest state before it, so that
/// the refinement of every extreme of every row marches each block at most once, whatever
/// order the rows are refined in.
pub(super) struct Evaluator<'a> {
    course: &'a Course<'a>,
    phases: &'a [Phase],
    /// The series other evaluators of the same refinement computed, if any share them.
    shared: Option<&'a SharedSeries>,
    /// Per checkpoint (its address; the `Arc` is held, so the address stays its own): the
    /// states `steps` after it, by `steps`.
    states: HashMap<usize, (Arc<MarchState>, BTreeMap<usize, MarchState>)>,
    cached: usize,
    /// Per candidate interval (its checkpoint's address and steps): its series, if it holds
    /// (the checkpoint held, so the address stays its own).
    series: HashMap<(usize, usize), KeptSeries>,
    forces: Vec<[f64; 3]>,
}

/// A candidate interval's series (`None` where none holds), with the checkpoint it starts
/// from.
type KeptSeries = (Arc<MarchState>, Arc<Option<Series>>);

/// The series of the evaluators of one refinement that run in parallel: each interval's is
/// computed once, by the first evaluator that meets it (the same series whichever: it is a
/// function of the interval's start state alone). At most [`MOST_CACHED_STATES`] are kept.
pub(super) type SharedSeries = Mutex<HashMap<(usize, usize), KeptSeries>>;

impl<'a> Evaluator<'a> {
    /// An evaluator with nothing kept yet, for a system of `n` modes, sharing its series with
    /// the evaluators of `shared`, if any.
    pub(super) fn new(
        course: &'a Course<'a>,
        phases: &'a [Phase],
        n: usize,
        shared: Option<&'a SharedSeries>,
    ) -> Self {
        Evaluator {
            course,
            phases,
            shared,
            states: HashMap::new(),
            cached: 0,
            series: HashMap::new(),
            forces: vec![[0.0; 3]; n],
        }
    }

    /// The state `ctx.steps` steps after the candidate's checkpoint (the start of its interval),
    /// marched from the nearest state kept before it and kept (lent, not cloned: a state
    /// holds every span's aggregates).
    fn start(&mut self, ctx: &Ctx) -> &MarchState {
        if self.cached >= MOST_CACHED_STATES {
            self.states.clear();
            self.series.clear();
            self.cached = 0;
        }
        let (_, by_steps) = self
            .states
            .entry(Arc::as_ptr(&ctx.ck) as usize)
            .or_insert_with(|| (ctx.ck.clone(), BTreeMap::new()));
        if !by_steps.contains_key(&ctx.steps) {
            let (from, mut st) = match by_steps.range(..ctx.steps).next_back() {
                Some((&k, st)) => (k, st.clone()),
                None => (0, (*ctx.ck).clone()),
            };
            let phase = &self.phases[ctx.phase];
            let jc = ctx.j0 - ctx.steps;
            let at: Vec<f64> = (from + 1..=ctx.steps).map(|i| phase.time(jc + i)).collect();
            self.course.march(&phase.kern, &mut st, &at, None, None, 0);
            by_steps.insert(ctx.steps, st);
            self.cached += 1;
        }
        &by_steps[&ctx.steps]
    }

    /// `(y, y', y'')` of a quantity with weights `w` at time `t` inside the candidate `ctx`:
    /// from the Taylor series of the interval's start state where it holds ([`Series`]: the
    /// same closed form, summed to rounding, shared by every candidate of the interval),
    /// else by a step from that state with its own kernels.
    pub(super) fn eval(&mut self, ctx: &Ctx, t: f64, w: &[f64], q: Quantity) -> (f64, f64, f64) {
        let phase = &self.phases[ctx.phase];
        let tau = t - phase.time(ctx.j0);
        let key = (Arc::as_ptr(&ctx.ck) as usize, ctx.steps);
        if !self.series.contains_key(&key) {
            let found = self
                .shared
                .and_then(|s| s.lock().expect("not poisoned").get(&key).cloned());
            let kept = match found {
                Some(kept) => kept,
                None => {
                    let (course, reach) =
                        (self.course, phase.time(ctx.j0 + 1) - phase.time(ctx.j0));
                    let series = Arc::new(Series::new(course, self.start(ctx), reach, true));
                    let kept = (ctx.ck.clone(), series);
                    if let Some(s) = self.shared {
                        let mut all = s.lock().expect("not poisoned");
                        if all.len() >= MOST_CACHED_STATES {
                            all.clear();
                        }
                        all.entry(key).or_insert_with(|| kept.clone());
                    }
                    kept
                }
            };
            self.series.insert(key, kept);
        }
        if let Some(series) = self.series[&key].1.as_ref()
            && series.holds(tau)
        {
            let order = if q == Quantity::Acceleration { 2 } else { 0 };
            return series.eval(self.course.active(), w, order, tau);
        }
        let mut st = self.start(ctx).clone();
        if tau > 0.0 {
            let k = self.course.kernels(tau, true, Some(&st));
            self.course.step(&k, &mut st, t, None);
        }
        self.course.forces(&st, &mut self.forces);
        quantity3(
            self.course.sys(),
            self.course.active(),
            w,
            q,
            &st.st,
            &self.forces,
        )
    }
}

/// The (max, min) trackers of one quantity, refined on the closed form. With `peak_only`
/// (only the larger magnitude is asked for: `free_extremes` off), the side that cannot reach
/// the other's refined magnitude keeps its best sample unrefined.
pub(super) fn refine_pair(
    [mx, mn]: [Tracker<Ctx>; 2],
    eval: &mut ExactEval<'_, Ctx>,
    tol: Tolerance,
    peak_only: bool,
) -> RefinedPair {
    if !peak_only {
        return (mx.finish(eval, tol), mn.finish(eval, tol));
    }
    if mx.upper() >= mn.upper() {
        let a = mx.finish(eval, tol);
        let b = if mn.upper() > a.1.abs() {
            mn.finish(eval, tol)
        } else {
            mn.best()
        };
        (a, b)
    } else {
        let b = mn.finish(eval, tol);
        let a = if mx.upper() > b.1.abs() {
            mx.finish(eval, tol)
        } else {
            mx.best()
        };
        (a, b)
    }
}

/// One cable-like row's (max, min) trackers to refine: its modal weights and quantity, and
/// for a section's row or acceleration its place `i` in the envelope's [`Bounds`] (its
/// maximum `i`, its minimum `i + 1`) with the modal static extreme on each side (0: none).
pub(super) struct RowRefinement<'a> {
    /// The maximum's and the minimum's trackers.
    pub(super) pair: [Tracker<Ctx>; 2],
    /// `V_m` of the row (per mode).
    pub(super) weights: &'a [f64],
    /// What the row's trackers followed: its value or its second derivative.
    pub(super) quantity: Quantity,
    /// A section's: `(i, max side's modal static, min side's)`.
    pub(super) bounds: Option<(usize, f64, f64)>,
}

/// A row's refined `((t, max), (t, min))`.
pub(super) type RefinedPair = ((f64, f64), (f64, f64));

/// Rows refined per chunk when the rows are refined in parallel (each chunk marches again
/// the states its candidates start from: neighbouring rows, whose candidates share blocks,
/// share a chunk).
const ROWS_PER_CHUNK: usize = 48;

/// The refined `((t, max), (t, min))` of every row, in order. In parallel (`parallel`: a
/// single crossing, whose statics take the pool's other worker meanwhile) by chunks of
/// [`ROWS_PER_CHUNK`], each with its own course (`new_course`: the course's event cache is
/// the thread's own) and [`Evaluator`]; else one after the other on `course` with one
/// evaluator (an envelope's crossings already fill the pool).
#[allow(clippy::too_many_arguments)]
pub(super) fn refine_rows<'c>(
    rows: Vec<RowRefinement<'_>>,
    course: &Course<'c>,
    new_course: impl Fn() -> Course<'c> + Sync,
    phases: &[Phase],
    bounds: &Bounds,
    tol: Tolerance,
    progress: &ProgressHandle,
    parallel: bool,
) -> Result<Vec<RefinedPair>, ResponseError> {
    let n = course.sys().n();
    let shared = SharedSeries::default();
    let chunk =
        |course: &Course<'_>, rows: Vec<RowRefinement<'_>>, shared: Option<&SharedSeries>| {
            let mut ev = Evaluator::new(course, phases, n, shared);
            rows.into_iter()
                .map(|r| {
                    progress.check()?;
                    Ok(refine_row(r, &mut ev, bounds, tol))
                })
                .collect::<Result<Vec<_>, ResponseError>>()
        };
    if !parallel || rows.len() <= ROWS_PER_CHUNK {
        return chunk(course, rows, None);
    }
    let chunks: Vec<Vec<_>> = rows
        .into_par_iter()
        .chunks(ROWS_PER_CHUNK)
        .map(|rows| chunk(&new_course(), rows, Some(&shared)))
        .collect::<Result<_, _>>()?;
    Ok(chunks.into_iter().flatten().collect())
}

/// One row's refined extremes: a section's only where they can count in an envelope
/// ([`Bounds::refine`]), any other's always.
fn refine_row(
    row: RowRefinement<'_>,
    ev: &mut Evaluator<'_>,
    bounds: &Bounds,
    tol: Tolerance,
) -> RefinedPair {
    let RowRefinement {
        pair,
        weights,
        quantity,
        bounds: place,
    } = row;
    let mut eval = |c: &Ctx, _: f64, t: f64| ev.eval(c, t, weights, quantity);
    match place {
        Some((i, vs, vs2)) => {
            let [mx, mn] = pair;
            (
                bounds.refine(i, mx, 1.0, vs, &mut eval, tol),
                bounds.refine(i + 1, mn, -1.0, vs2, &mut eval, tol),
            )
        }
        None => refine_pair(pair, &mut eval, tol, false),
    }
}
