//! The static modal curves ("static, same modes": `sum_m V_m(x_r) F_m(x) / omega_m^2`, the
//! static part of Eq. (33)) of many outputs over the leading axle's position `x`, and their
//! maxima, refined on the closed form.
//!
//! The modal forces `F_m(x)` of the load are marched at unit speed (the time of the march is
//! the leading axle's position) and every curve at a chunk of positions is one dense product.
//! An output and its negative (a cable force's maximum and minimum) are one curve whose
//! maximum and minimum are tracked together ([`Tracker::push_pair_block`]). A candidate's
//! exact evaluations march from the nearest kept state (one every [`CHUNK`] positions, and
//! every candidate's start once marched, at most [`MOST_KEPT`]), so the states are not copied
//! at every position.

use super::MovingLoad;
use super::march::{Course, MarchState};
use super::maxima::{Tolerance, Tracker};
use super::prepared::{Carried, ModalShape, PointData, Prepared, StaticPositions};
use super::series::Series;
use nalgebra::DMatrix;
use std::collections::{BTreeMap, HashMap};

/// Positions per dense product and between kept states.
const CHUNK: usize = 64;

/// A curve: output `out` (with its sign), and the output that is its negative, if any (the
/// next one), whose maximum is the curve's minimum negated.
#[derive(Clone, Copy)]
struct Curve {
    out: usize,
    negative: Option<usize>,
}

/// The curves of `outs` that have a modal static ([`PointData::modal_static`]).
fn curves(outs: &[(&PointData, f64)]) -> Vec<Curve> {
    let mut curves = Vec::new();
    let mut p = 0;
    while p < outs.len() {
        let negative = outs.get(p + 1).and_then(|&(next, sign)| {
            (std::ptr::eq(next, outs[p].0) && sign == -outs[p].1).then_some(p + 1)
        });
        if outs[p].0.modal_static() {
            curves.push(Curve { out: p, negative });
        }
        p += if negative.is_some() { 2 } else { 1 };
    }
    curves
}

/// Most candidates' start states (and series) kept at once; beyond, they are dropped and
/// marched again from the checkpoints (a bound on memory whatever the candidates).
const MOST_KEPT: usize = 4096;

/// The states of the march at the positions, kept as needed for exact evaluations.
struct States<'a> {
    course: &'a Course<'a>,
    kern: &'a super::march::StepKernels,
    xs: &'a [f64],
    /// The state at every [`CHUNK`]-th position.
    checkpoints: Vec<MarchState>,
    /// The state at the candidates' starts marched so far (at most [`MOST_KEPT`]).
    kept: BTreeMap<usize, MarchState>,
}

impl States<'_> {
    /// The state at position `j`: marched from the nearest kept state or checkpoint before
    /// it, as the march itself went (the same steps, the same state).
    fn at(&mut self, j: usize) -> MarchState {
        if let Some(st) = self.kept.get(&j) {
            return st.clone();
        }
        let c = j / CHUNK;
        let (from, st) = match self.kept.range(c * CHUNK..j).next_back() {
            Some((&from, st)) => (from, st),
            None => (c * CHUNK, &self.checkpoints[c]),
        };
        let mut st = st.clone();
        for &x in &self.xs[from + 1..=j] {
            self.course.step(self.kern, &mut st, x, None);
        }
        if self.kept.len() >= MOST_KEPT {
            self.kept.clear();
        }
        self.kept.insert(j, st.clone());
        st
    }
}

/// The first `used` values of column `c`.
fn column(g: &DMatrix<f64>, c: usize, used: usize) -> &[f64] {
    let start = c * g.nrows();
    &g.as_slice()[start..start + used]
}

impl Prepared {
    /// The maxima `(position, value)` of `sign` times the static modal curves of quantity
    /// `shape` of the outputs `outs` (each with its sign) under `load`, sampled at the
    /// positions `at` and refined to its tolerance in the position; `(0, 0)` for an output
    /// without a modal static.
    pub(super) fn modal_static_maxima(
        &self,
        outs: &[(&PointData, f64)],
        shape: ModalShape,
        carried: Carried,
        load: &MovingLoad,
        at: &StaticPositions,
    ) -> Vec<(f64, f64)> {
        let (xs, dx, tol) = (&at.xs[..], at.dx, at.tol);
        let (sys, plan) = self.marched(load, carried);
        let active = &plan.active;
        let n = xs.len();
        let course = Course::new(sys, plan, 1.0, &load.marched());
        let kern = course.kernels(dx, false, None);
        let curves = curves(outs);
        let weights: Vec<Vec<f64>> = curves
            .iter()
            .map(|c| self.weights_of(outs[c.out].0, outs[c.out].1, shape))
            .collect();
        let w = DMatrix::from_fn(curves.len(), active.len(), |c, k| weights[c][active[k]]);
        // The curves' kinks (see `Tracker::push_across`; unit speed).
        let kinks = course.kinks(&weights.iter().map(|w| &w[..]).collect::<Vec<_>>());
        let mut trackers: Vec<[Tracker<usize>; 2]> = curves
            .iter()
            .map(|_| [Tracker::new(1.0), Tracker::new(-1.0)])
            .collect();
        let mut f = vec![[0.0; 3]; sys.n()];
        let mut state = course.start();
        let mut checkpoints = Vec::with_capacity(n.div_ceil(CHUNK));
        // The curves and their slopes at a chunk of positions as two dense products, (chunk x
        // curves) = (chunk x modes) (modes x curves), each curve's samples contiguous.
        let (mut f0, mut f1) = (
            DMatrix::zeros(active.len(), CHUNK),
            DMatrix::zeros(active.len(), CHUNK),
        );
        let (mut g0, mut g1) = (
            DMatrix::zeros(CHUNK, curves.len()),
            DMatrix::zeros(CHUNK, curves.len()),
        );
        let mut insides = Vec::with_capacity(CHUNK);
        for start in (0..n).step_by(CHUNK) {
            let end = (start + CHUNK).min(n);
            insides.clear();
            for (b, j) in (start..end).enumerate() {
                if j > 0 {
                    course.step(&kern, &mut state, xs[j], None);
                }
                if b == 0 {
                    checkpoints.push(state.clone());
                }
                // The events the step to `x` meets (from its start on, before its end).
                insides.push(if j > 0 {
                    kinks.in_step(xs[j - 1], xs[j])
                } else {
                    0..0
                });
                course.forces(&state, &mut f);
                for (k, &m) in active.iter().enumerate() {
                    f0[(k, b)] = f[m][0];
                    f1[(k, b)] = f[m][1];
                }
            }
            let used = end - start;
            super::dense::gemm_transposed(&w, &f0, &mut g0);
            super::dense::gemm_transposed(&w, &f1, &mut g1);
            // Position 0 alone (a block continues a sample), then the rest of the chunk.
            let first = usize::from(start == 0);
            for (c, [mx, mn]) in trackers.iter_mut().enumerate() {
                let (y, dy) = (column(&g0, c, used), column(&g1, c, used));
                for range in [0..first, first..used] {
                    if range.is_empty() {
                        continue;
                    }
                    let r0 = range.start;
                    Tracker::push_pair_block_across(
                        mx,
                        mn,
                        &xs[start + r0..start + range.end],
                        &y[range.clone()],
                        &dy[range.clone()],
                        |b| kinks.of(c, insides[r0 + b].clone()),
                        // The interval before the sample starts at the previous position.
                        |b| (start + r0 + b).saturating_sub(1),
                    );
                }
            }
        }
        let mut states = States {
            course: &course,
            kern: &kern,
            xs,
            checkpoints,
            kept: BTreeMap::new(),
        };
        let mut f3 = vec![[0.0; 3]; sys.n()];
        let mut series: HashMap<usize, Option<Series>> = HashMap::new();
        let mut out = vec![(0.0, 0.0); outs.len()];
        for ((curve, [mx, mn]), c) in curves.iter().zip(trackers).zip(&weights) {
            let mut eval = |&j0: &usize, x0: f64, x: f64| {
                // The interval's series (see `Series`), else a step with its own kernels.
                if series.len() >= MOST_KEPT {
                    series.clear();
                }
                let series = series.entry(j0).or_insert_with(|| {
                    let reach = xs.get(j0 + 1).map_or(0.0, |x1| x1 - xs[j0]);
                    Series::new(&course, &states.at(j0), reach, false)
                });
                if let Some(s) = series
                    && s.holds(x - x0)
                {
                    return s.eval(active, c, 0, x - x0);
                }
                let mut st = states.at(j0);
                if x > x0 {
                    let k = course.kernels(x - x0, false, Some(&st));
                    course.step(&k, &mut st, x, None);
                }
                course.forces(&st, &mut f3);
                active.iter().fold((0.0, 0.0, 0.0), |acc, &m| {
                    (
                        acc.0 + c[m] * f3[m][0],
                        acc.1 + c[m] * f3[m][1],
                        acc.2 + c[m] * f3[m][2],
                    )
                })
            };
            out[curve.out] = mx.finish(&mut eval, Tolerance::exact(tol));
            if let Some(q) = curve.negative {
                let (x, v) = mn.finish(&mut eval, Tolerance::exact(tol));
                out[q] = (x, -v);
            }
        }
        out
    }
}
