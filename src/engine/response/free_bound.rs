//! A proof that the rest of the free window cannot hold a maximum: a bound of the free
//! vibration at every point over the rest of the window, checked before each block of it.
//!
//! Once the last axle has left, mode `m` vibrates freely, `q_m(t0 + tau) = Re[c_m e^{p_m tau}]`
//! with `p_m = -zeta_m omega_m + i omega_d,m` (Eq. 32 without its right-hand side), so the
//! deflection at a point is `y(tau) = sum_m V_m(x_r) Re[c_m e^{p_m tau}]` and the acceleration
//! the same sum with `c_m p_m^2`. The triangle inequality, `|y| <= sum_m |V_m| |c_m|`, is
//! loose where a few slow modes carry most of the free motion (a long-span bridge after a
//! train: its lowest modes, a tenth of a hertz, barely decay over the window), and then it
//! never proves anything. So the bound is split:
//! - the **low modes** (up to [`LOW_RATIO`] times the fundamental) are summed exactly at
//!   [`LOW_SAMPLES_PER_PERIOD`] samples per period of the fastest of them over the whole
//!   window, once; the largest `|y|` from each sample on (a suffix maximum), plus the largest
//!   rise between samples (`max|y''| h^2 / 8`, since `y' = 0` at an interior peak), bounds
//!   them over the rest of the window from any time on;
//! - the **other modes** keep the triangle inequality, from the state at the check (they
//!   decay within seconds).

use super::prepared::Prepared;
use nalgebra::DMatrix;
use num_complex::Complex64 as C64;

/// The low modes are those up to this multiple of the fundamental frequency.
const LOW_RATIO: f64 = 40.0;
/// At most this many low modes (the rest go to the triangle inequality).
const MOST_LOW: usize = 96;
/// Samples per period of the fastest low mode.
const LOW_SAMPLES_PER_PERIOD: f64 = 16.0;
/// At most this many samples of the low modes' sums.
const MOST_LOW_SAMPLES: usize = 4096;
/// Relative allowance for the rounding of the sampled sums (far above it).
const ROUNDING: f64 = 1e-12;

/// The bound over the rest of a free window that starts at `t0` (see the module's comment).
pub(super) struct FreeBound {
    t0: f64,
    /// The low modes' sample interval.
    h: f64,
    /// Whether mode `m` is a low mode.
    low: Vec<bool>,
    /// `[deflection, acceleration][point][j]`: the low modes' largest `|y|` over samples `j..`
    /// plus their largest rise between samples.
    suffix: [Vec<Vec<f64>>; 2],
}

/// `c_m` of `q_m(t0 + tau) = Re[c_m e^{p_m tau}]` from the state `[q, q']` at `t0`.
pub(super) fn amplitude(p: C64, wd: f64, [q, v]: [f64; 2]) -> C64 {
    C64::new(q, -(v - p.re * q) / wd)
}

impl FreeBound {
    /// The bound for the free vibration from the modal state `st` (`[q, q']` per mode) at
    /// `t0`, every axle gone, over a window ending at `t_end`, at the points of `prep`, for the
    /// marched modes `active`.
    pub(super) fn new(
        prep: &Prepared,
        active: &[usize],
        t0: f64,
        st: &[[f64; 2]],
        t_end: f64,
    ) -> Self {
        let sys = &prep.sys;
        let mut low = vec![false; sys.n()];
        let mut modes: Vec<usize> = active.to_vec();
        modes.sort_by(|&a, &b| sys.omega[a].total_cmp(&sys.omega[b]));
        modes.retain(|&m| sys.omega[m] <= LOW_RATIO * prep.omega1);
        modes.truncate(MOST_LOW);
        let fastest = modes.last().map_or(0.0, |&m| sys.omega[m]);
        let span = (t_end - t0).max(0.0);
        let n = if fastest > 0.0 {
            let per = LOW_SAMPLES_PER_PERIOD * fastest / (2.0 * std::f64::consts::PI);
            ((span * per).ceil() as usize).clamp(1, MOST_LOW_SAMPLES)
        } else {
            1
        };
        let h = span / n as f64;
        for &m in &modes {
            low[m] = true;
        }
        // Columns j = 0..=n: Re[c e^{p t_j}] and Re[c p^2 e^{p t_j}] of each low mode (rows),
        // by exact powers of the step factor.
        let k = modes.len();
        let (mut zd, mut za) = (DMatrix::zeros(k, n + 1), DMatrix::zeros(k, n + 1));
        let mut rise = vec![[0.0; 2]; k];
        for (i, &m) in modes.iter().enumerate() {
            let p = sys.p1[m];
            let c = amplitude(p, sys.wd[m], st[m]);
            let step = (p * h).exp();
            let mut z = c;
            let p2 = p * p;
            for j in 0..=n {
                zd[(i, j)] = z.re;
                za[(i, j)] = (z * p2).re;
                z *= step;
            }
            let w2 = sys.omega[m] * sys.omega[m];
            // `|y''|` of the mode's term is at most `|c| omega^2` (`|p| = omega`, decaying).
            rise[i] = [c.norm() * w2, c.norm() * w2 * w2];
        }
        let np = prep.points.len();
        let v = DMatrix::from_fn(np, k, |p, i| prep.points[p].v[modes[i]]);
        let (yd, ya) = (&v * &zd, &v * &za);
        let suffix = [(&yd, 0), (&ya, 1)].map(|(y, q)| {
            (0..np)
                .map(|p| {
                    let vr = &prep.points[p].v;
                    let (mut slack, mut size) = (0.0, 0.0);
                    for (i, &m) in modes.iter().enumerate() {
                        slack += vr[m].abs() * rise[i][q];
                        size += vr[m].abs() * rise[i][q] / sys.omega[m].powi(2);
                    }
                    let extra = slack * h * h / 8.0 + ROUNDING * size;
                    let mut out = vec![0.0; n + 1];
                    let mut best = 0.0f64;
                    for j in (0..=n).rev() {
                        best = best.max(y[(p, j)].abs());
                        out[j] = best + extra;
                    }
                    out
                })
                .collect()
        });
        FreeBound { t0, h, low, suffix }
    }

    /// Upper bounds `[deflection, acceleration]` of `|y|` at point `p` over the rest of the
    /// window from time `t` on, where the free vibration has the modal state `st`.
    pub(super) fn at(
        &self,
        prep: &Prepared,
        active: &[usize],
        t: f64,
        st: &[[f64; 2]],
        p: usize,
    ) -> [f64; 2] {
        let sys = &prep.sys;
        let vr = &prep.points[p].v;
        let j = if self.h > 0.0 {
            (((t - self.t0) / self.h).floor().max(0.0) as usize).min(self.suffix[0][p].len() - 1)
        } else {
            0
        };
        let mut out = [self.suffix[0][p][j], self.suffix[1][p][j]];
        for &m in active.iter().filter(|&&m| !self.low[m]) {
            let a = amplitude(sys.p1[m], sys.wd[m], st[m]).norm() * vr[m].abs();
            out[0] += a;
            out[1] += a * sys.omega[m] * sys.omega[m];
        }
        out
    }
}

/// `[q, q', q'']` of mode `m` of `sys` at `tau` after the state `[q0, v0]`, every axle gone:
/// the free vibration in its textbook real form (`e^{-zeta omega t}` times `cos`/`sin` of the
/// damped frequency, no complex amplitude), for the tests of the bounds built on `amplitude`.
#[cfg(test)]
pub(super) fn textbook_free(
    sys: &super::modal::ModalSystem,
    m: usize,
    [q0, v0]: [f64; 2],
    tau: f64,
) -> [f64; 3] {
    let (w, z, wd) = (sys.omega[m], sys.zeta[m], sys.wd[m]);
    let (e, (s, c)) = ((-z * w * tau).exp(), (wd * tau).sin_cos());
    let q = e * (q0 * c + (v0 + z * w * q0) / wd * s);
    let v = e * (v0 * c - (z * w * v0 + w * w * q0) / wd * s);
    [q, v, -2.0 * z * w * v - w * w * q]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::response::Damping;
    use crate::engine::{ModeLimit, natural_modes};
    use crate::examples::{INNOSHIMA_TOWER_FORCE, innoshima_hslm_points, innoshima_kn};
    use crate::model::{Connection, Girder, Theory};

    /// The bound holds over the rest of the window from every check time, against the free
    /// vibration summed mode by mode in its textbook real form (`e^{-zeta omega t}` times
    /// `cos`/`sin` of the damped frequency, no complex amplitude), sampled 32 times per
    /// period of the fastest mode; and it proves more than the triangle inequality does, on
    /// the paper's bridge in kN with 120 modes, 0.5 % damping and a state of every mode moving.
    #[test]
    fn bounds_the_free_vibration_over_the_rest_of_the_window() {
        let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
        let th = Theory::default();
        let limit = ModeLimit {
            max_modes: Some(120),
            max_omega: None,
        };
        let modes = natural_modes(&b, th, limit).unwrap().modes;
        let points = innoshima_hslm_points();
        let prep = Prepared::new(&b, &th, &modes, &points, &Damping::Ratio(0.005)).unwrap();
        let sys = &prep.sys;
        let n = sys.n();
        let active: Vec<usize> = (0..n).collect();
        // A deterministic spread of phases, the amplitudes falling with the frequency as
        // after a train (accelerations like `1 / omega`: the slow modes carry the motion).
        let mut seed = 12345u64;
        let mut unit = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let st: Vec<[f64; 2]> = (0..n)
            .map(|m| {
                let w = sys.omega[m];
                [unit() / w.powi(3), unit() / w.powi(2)]
            })
            .collect();
        let (t0, window) = (40.0, 3.0 * 2.0 * std::f64::consts::PI / prep.omega1);
        let bound = FreeBound::new(&prep, &active, t0, &st, t0 + window);
        let wmax = sys.omega.iter().copied().fold(0.0, f64::max);
        let samples = (window * wmax / (2.0 * std::f64::consts::PI) * 32.0).ceil() as usize;
        let free = |m: usize, tau: f64| textbook_free(sys, m, st[m], tau);
        let mut tighter = 0;
        for p in 0..points.len() {
            let vr = &prep.points[p].v;
            // Every 1/8 of the window: the state there, and the bound from there on.
            for check in 0..8 {
                let tau0 = window * check as f64 / 8.0;
                let st_at: Vec<[f64; 2]> = (0..n)
                    .map(|m| [free(m, tau0)[0], free(m, tau0)[1]])
                    .collect();
                let [bd, ba] = bound.at(&prep, &active, t0 + tau0, &st_at, p);
                let (mut yd, mut ya) = (0.0f64, 0.0f64);
                let first = (tau0 / window * samples as f64).ceil() as usize;
                for j in first..=samples {
                    let tau = window * j as f64 / samples as f64;
                    let (mut d, mut a) = (0.0, 0.0);
                    for (m, &w) in vr.iter().enumerate() {
                        let [q, _, q2] = free(m, tau);
                        d += w * q;
                        a += w * q2;
                    }
                    yd = yd.max(d.abs());
                    ya = ya.max(a.abs());
                }
                assert!(
                    bd >= yd && ba >= ya,
                    "point {p} from {tau0}: bounds {bd}, {ba} below {yd}, {ya}"
                );
                if check == 0 {
                    let triangle: f64 = (0..n)
                        .map(|m| {
                            vr[m].abs()
                                * sys.omega[m].powi(2)
                                * amplitude(sys.p1[m], sys.wd[m], st[m]).norm()
                        })
                        .sum();
                    if ba < 0.8 * triangle {
                        tighter += 1;
                    }
                }
            }
        }
        assert_eq!(
            tighter,
            points.len(),
            "the split bound proves more than the triangle inequality"
        );
    }
}
