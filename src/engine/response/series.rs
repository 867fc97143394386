//! Exact evaluations inside an interval of a march from the Taylor series of its state at
//! the interval's start.
//!
//! Between two events every modal force is one sum of exponentials (Eq. 32's forcing of the
//! aggregates, [`Course::force_series`]), so the modal coordinate `q_m`, the solution of
//! `q'' + 2 zeta omega q' + omega^2 q = F` from its state, is an entire function whose Taylor
//! coefficients follow from the forces' by the modal equation itself:
//! `(n + 1)(n + 2) a_(n+2) = f_n - 2 zeta omega (n + 1) a_(n+1) - omega^2 a_n`. Over an
//! interval short against the fastest exponent (`rate x reach <= 1`, and the march's samples
//! are far denser) the series is summed to rounding with about twenty terms: no truncation
//! above the last bit, so an evaluation is the closed form's value, for a few dozen
//! multiplications instead of a step's kernels (exponentials of every term). Every candidate
//! maximum of every output in the interval shares one series.

use super::march::{Course, MarchState};

/// Largest `exponent x reach` a series is built for (beyond it the exact evaluation takes a
/// step with its own kernels).
const MOST_REACH: f64 = 1.0;
/// Below this relative size the series' tail is rounding (`2^-60`).
const ROUNDING: f64 = 8.7e-19;
/// The highest derivative an evaluation takes (`q''''` for an acceleration's `y''`).
const HIGHEST: usize = 4;
/// Most terms of a series.
const MOST_TERMS: usize = 64;

/// The Taylor series of a march's modal coordinates (or forces) over `[t0, t0 + reach]`.
#[derive(Debug, Clone)]
pub(super) struct Series {
    /// Per mode of the system (the plan's filled): the coefficients in powers of `t - t0`.
    coef: Vec<Vec<f64>>,
    /// The series holds for `0 <= t - t0 <= reach`.
    reach: f64,
}

/// The number of terms after which `x^n / n! e^x` is below [`ROUNDING`], plus the derivatives'
/// (each differentiation shifts the tail by one power).
fn terms(x: f64) -> usize {
    let (mut n, mut tail) = (0, x.exp());
    while tail > ROUNDING {
        n += 1;
        tail *= x / n as f64;
    }
    n + HIGHEST + 1
}

impl Series {
    /// The series of `state` (at `state.t`) over `reach`: of the modal coordinates `q_m` when
    /// `dynamic` (the march's modal equation), else of the modal forces `F_m` (a static march
    /// at unit speed). `None` where it would not be exact: an event within `reach`, generic
    /// modes, or an interval too long for the fastest exponent.
    pub(super) fn new(
        course: &Course,
        state: &MarchState,
        reach: f64,
        dynamic: bool,
    ) -> Option<Self> {
        let sys = course.sys();
        let active = course.active();
        let omega = if dynamic {
            active.iter().map(|&m| sys.omega[m]).fold(0.0, f64::max)
        } else {
            0.0
        };
        let x = course.largest_rate(state).max(omega) * reach;
        if !(x <= MOST_REACH && reach >= 0.0) {
            return None;
        }
        let len = terms(x);
        if len > MOST_TERMS {
            return None;
        }
        let mut coef = vec![Vec::new(); sys.n()];
        if !course.force_series(state, reach, len, &mut coef) {
            return None;
        }
        if dynamic {
            for &m in active {
                let (f, [q, v]) = (std::mem::take(&mut coef[m]), state.st[m]);
                let (c, w2) = (
                    2.0 * sys.zeta[m] * sys.omega[m],
                    sys.omega[m] * sys.omega[m],
                );
                let mut a = vec![0.0; len];
                a[0] = q;
                if len > 1 {
                    a[1] = v;
                }
                for n in 0..len.saturating_sub(2) {
                    let k = (n + 1) as f64;
                    a[n + 2] = (f[n] - c * k * a[n + 1] - w2 * a[n]) / (k * (k + 1.0));
                }
                coef[m] = a;
            }
        }
        Some(Series { coef, reach })
    }

    /// Whether `tau` (from the interval's start) lies within the series' reach.
    pub(super) fn holds(&self, tau: f64) -> bool {
        (0.0..=self.reach).contains(&tau)
    }

    /// `(y, y', y'')` at `tau` of `y = sum_m w_m x_m^(order)` (`x` the series' coordinates,
    /// `order` <= 2 derivatives of them; `w` indexed by mode, over the plan's modes `active`).
    pub(super) fn eval(
        &self,
        active: &[usize],
        w: &[f64],
        order: usize,
        tau: f64,
    ) -> (f64, f64, f64) {
        let len = active.first().map_or(0, |&m| self.coef[m].len());
        // The weighted sum's coefficients, then each derivative by Horner's rule with its
        // falling factorials.
        let mut b = [0.0; MOST_TERMS];
        for &m in active {
            let (wm, c) = (w[m], &self.coef[m]);
            for n in order..len {
                b[n] += wm * c[n];
            }
        }
        // `y = sum_k c_k tau^k` with `c_k = b_(k+order) (k + order)! / k!`, and its two
        // derivatives, by one Horner pass.
        let falling = |n: usize| -> f64 { (n + 1 - order..=n).map(|i| i as f64).product() };
        let (mut y, mut y1, mut y2) = (0.0, 0.0, 0.0);
        for n in (order..len).rev() {
            y2 = y2 * tau + y1;
            y1 = y1 * tau + y;
            y = y * tau + b[n] * falling(n);
        }
        (y, y1, 2.0 * y2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::response::march::Plan;
    use crate::engine::response::modal::{ModalSystem, derivatives};
    use crate::engine::{ModeLimit, natural_modes};
    use crate::examples::innoshima;
    use crate::model::{Connection, Girder, Theory};

    /// The series against a step with its own kernels (the march's exact evaluation), inside
    /// every interval of a train's crossing of the paper's bridge with damping, for the
    /// modal coordinates (deflection-like and acceleration-like weights) and, at unit speed,
    /// the modal forces: to 1e-12 of each curve's peak, wherever a series is built (every
    /// interval without an event, which is most of them).
    #[test]
    fn series_are_the_closed_form() {
        let b = innoshima(Girder::Hinged, Connection::Hinged, 10455.6);
        let limit = ModeLimit {
            max_modes: Some(16),
            max_omega: None,
        };
        let modes = natural_modes(&b, Theory::default(), limit).unwrap().modes;
        let sys = ModalSystem::new(&b, &modes, &vec![0.02; modes.len()]);
        let plan = Plan::new(&sys, (0..sys.n()).collect());
        let axles = [(0.0, 1.0), (3.1, 0.8), (40.0, 1.3), (47.5, 0.6)];
        // Weights with every mode, of either sign.
        let w: Vec<f64> = (0..sys.n()).map(|m| (1.0 + m as f64).sin()).collect();
        for (v, dynamic) in [(37.0, true), (1.0, false)] {
            let course = Course::new(&sys, &plan, v, &axles);
            let steps = 400;
            let h = (sys.total + 47.5) / v / steps as f64;
            let kern = course.kernels(h, dynamic, None);
            let mut state = course.start();
            let (mut built, mut worst, mut peak) = (0, [[0.0f64; 3]; 2], [[0.0f64; 3]; 2]);
            let mut f = vec![[0.0; 3]; sys.n()];
            let exact = |st: &MarchState, tau: f64, f: &mut Vec<[f64; 3]>| {
                let mut st = st.clone();
                if tau > 0.0 {
                    let k = course.kernels(tau, dynamic, Some(&st));
                    let t1 = st.t + tau;
                    course.step(&k, &mut st, t1, None);
                }
                course.forces(&st, f);
                let mut out = [[0.0; 3]; 2];
                for &m in course.active() {
                    let d = if dynamic {
                        derivatives(sys.omega[m], sys.zeta[m], st.st[m], f[m])
                    } else {
                        [f[m][0], f[m][1], f[m][2], 0.0, 0.0]
                    };
                    for (o, row) in out.iter_mut().enumerate() {
                        for i in 0..3 {
                            row[i] += w[m] * d[2 * o * usize::from(dynamic) + i];
                        }
                    }
                }
                out
            };
            for j in 0..steps {
                if let Some(series) = Series::new(&course, &state, h, dynamic) {
                    built += 1;
                    for tau in [0.0, 0.13 * h, 0.5 * h, 0.91 * h, h] {
                        let e = exact(&state, tau, &mut f);
                        for o in 0..if dynamic { 2 } else { 1 } {
                            let s = series.eval(course.active(), &w, 2 * o, tau);
                            for (i, (a, b)) in [s.0, s.1, s.2].iter().zip(e[o]).enumerate() {
                                peak[o][i] = peak[o][i].max(b.abs());
                                worst[o][i] = worst[o][i].max((a - b).abs());
                            }
                        }
                    }
                }
                course.step(&kern, &mut state, (j + 1) as f64 * h, None);
            }
            assert!(built > steps / 2, "{built} series of {steps}");
            for o in 0..if dynamic { 2 } else { 1 } {
                for i in 0..3 {
                    assert!(peak[o][i] > 0.0, "{v}: {peak:?}");
                    assert!(worst[o][i] <= 1e-12 * peak[o][i], "{v}: {worst:?} {peak:?}");
                }
            }
            eprintln!("speed {v}: {built} series, worst {worst:?} of {peak:?}");
        }
    }
}
