//! The speed-independent modal model of a moving-load computation: every mode's deflection on
//! every span as a sum of exponential terms and a polynomial in `xi = x / L` (Table 1's
//! eigenfunctions rewritten). The per-axle closed forms of an earlier engine (one axle at a
//! time, each crossing of a support split in closed form) are kept for the unit tests: an
//! independent check of the march by aggregates that shares none of its event handling.

use super::kernels::poly_kernel;
#[cfg(test)]
use super::kernels::{exp_kernel, free_step};
use crate::engine::modes::Mode;
use crate::engine::span::ShapeTerm;
use crate::model::Bridge;
use num_complex::Complex64 as C64;

/// Below this `|kappa|` an `Entire` term is expanded as a polynomial in `xi` (degree
/// `2 TAYLOR_ORDER + 1`): the neglected term is `|kappa|^6 / 12! < 3e-21` relative, while the
/// exponential form would lose `eps / sqrt|kappa|` to cancellation.
const KAPPA_POLY: f64 = 1e-2;
const TAYLOR_ORDER: usize = 6;

/// A mode whose deflection on a span is nowhere above this fraction of its peak (over all
/// spans) does not move that span: its terms there are the rounding residue of an exact zero
/// (a mode antisymmetric within one span of a hinged girder has `H_p = 0` and leaves the other
/// spans at rest; on the paper's bridge 228 of the 801 span shapes of the modes to 30 Hz are
/// 1e-11 to 1e-17 of their mode's peak, the rest above 1e-6). Such a span gets no force terms:
/// no work in the march, and an effect on any output below this fraction of the mode's share.
const NEGLIGIBLE_SPAN: f64 = 1e-11;

/// An upper bound of `|sum of terms|` on `xi` in [0, 1].
fn term_bound(terms: &[ShapeTerm]) -> f64 {
    terms
        .iter()
        .map(|t| match *t {
            ShapeTerm::Constant(c) => c.abs(),
            ShapeTerm::Entire { kappa, c, s } => {
                let nu = kappa.abs().sqrt();
                if kappa < 0.0 {
                    // |cos| <= 1, |sin(nu xi) / nu| <= min(xi, 1 / nu).
                    c.abs() + s.abs() * (1.0 / nu).min(1.0)
                } else if nu < 1e-4 {
                    (c.abs() + s.abs()) * (1.0 + kappa)
                } else {
                    c.abs() * nu.cosh() + s.abs() * nu.sinh() / nu
                }
            }
            // Each exponential is at most 1 on the span (lambda > 0).
            ShapeTerm::Exponential { left, right, .. } => left.abs() + right.abs(),
        })
        .sum()
}

/// The largest `|sum of terms|` over 17 evenly spaced `xi` (a lower bound of the peak).
fn sampled_peak(terms: &[ShapeTerm]) -> f64 {
    (0..=16)
        .map(|j| {
            let xi = j as f64 / 16.0;
            terms.iter().map(|t| t.value(xi)).sum::<f64>().abs()
        })
        .fold(0.0, f64::max)
}

/// One term `Re[a exp(z (xi - xi_ref))]` of a mode's deflection on a span.
#[derive(Debug, Clone, Copy)]
pub(super) struct ExpTerm {
    pub(super) a: C64,
    pub(super) z: C64,
    pub(super) xi_ref: f64,
}

impl ExpTerm {
    pub(super) fn amplitude(&self, xi: f64) -> C64 {
        if self.z.im == 0.0 {
            self.a * (self.z.re * (xi - self.xi_ref)).exp()
        } else {
            self.a * (self.z * (xi - self.xi_ref)).exp()
        }
    }
}

/// Largest length of the polynomial part of a span force: `2 TAYLOR_ORDER + 2` for a mode's
/// deflection, one more for its running integral ([`ModalSystem::integrated`]).
pub(super) const POLY_MAX: usize = 2 * TAYLOR_ORDER + 3;

/// A mode's deflection on one span as exponentials plus a polynomial in `xi = x / L`.
#[derive(Debug, Clone, Default)]
pub(super) struct SpanForce {
    pub(super) exps: Vec<ExpTerm>,
    pub(super) poly: Vec<f64>,
}

/// Value and first two derivatives of a polynomial (coefficients ascending) at `x`.
pub(super) fn poly3(c: &[f64], x: f64) -> (f64, f64, f64) {
    let (mut p, mut d1, mut d2) = (0.0, 0.0, 0.0);
    for &ck in c.iter().rev() {
        d2 = d2 * x + 2.0 * d1;
        d1 = d1 * x + p;
        p = p * x + ck;
    }
    (p, d1, d2)
}

/// Taylor coefficients at `x0` of the polynomial `c` (ascending), into `out[..c.len()]`.
pub(super) fn taylor_shift(c: &[f64], x0: f64, out: &mut [f64; POLY_MAX]) {
    let n = c.len();
    out[..n].copy_from_slice(c);
    for i in 0..n {
        for j in (i..n - 1).rev() {
            out[j] += x0 * out[j + 1];
        }
    }
}

impl SpanForce {
    pub(super) fn from_terms(terms: &[ShapeTerm]) -> SpanForce {
        let mut f = SpanForce::default();
        let mut poly = [0.0; POLY_MAX];
        let mut used = 0usize;
        for t in terms {
            match *t {
                ShapeTerm::Constant(c) => {
                    poly[0] += c;
                    used = used.max(1);
                }
                ShapeTerm::Entire { kappa, c, s } => {
                    if kappa.abs() < KAPPA_POLY {
                        // C = sum kappa^j xi^2j / (2j)!, S = sum kappa^j xi^(2j+1) / (2j+1)!.
                        let mut kj = 1.0;
                        let mut fact = 1.0; // (2j)!
                        for j in 0..=TAYLOR_ORDER {
                            poly[2 * j] += c * kj / fact;
                            poly[2 * j + 1] += s * kj / (fact * (2 * j + 1) as f64);
                            fact *= ((2 * j + 1) * (2 * j + 2)) as f64;
                            kj *= kappa;
                        }
                        used = poly.len();
                    } else if kappa < 0.0 {
                        let mu = (-kappa).sqrt();
                        f.exps.push(ExpTerm {
                            a: C64::new(c, -s / mu),
                            z: C64::new(0.0, mu),
                            xi_ref: 0.0,
                        });
                    } else {
                        let nu = kappa.sqrt();
                        for (a, z) in [(0.5 * (c + s / nu), nu), (0.5 * (c - s / nu), -nu)] {
                            f.exps.push(ExpTerm {
                                a: C64::new(a, 0.0),
                                z: C64::new(z, 0.0),
                                xi_ref: 0.0,
                            });
                        }
                    }
                }
                ShapeTerm::Exponential {
                    lambda,
                    left,
                    right,
                } => {
                    f.exps.push(ExpTerm {
                        a: C64::new(left, 0.0),
                        z: C64::new(-lambda, 0.0),
                        xi_ref: 0.0,
                    });
                    f.exps.push(ExpTerm {
                        a: C64::new(right, 0.0),
                        z: C64::new(lambda, 0.0),
                        xi_ref: 1.0,
                    });
                }
            }
        }
        f.exps.retain(|e| e.a.norm() > 0.0);
        f.poly = poly[..used].to_vec();
        while f.poly.last() == Some(&0.0) {
            f.poly.pop();
        }
        f
    }

    /// Value and first two derivatives with respect to `xi`.
    pub(super) fn value3(&self, xi: f64) -> (f64, f64, f64) {
        let (mut f, mut f1, mut f2) = poly3(&self.poly, xi);
        for e in &self.exps {
            let a = e.amplitude(xi);
            let az = a * e.z;
            f += a.re;
            f1 += az.re;
            f2 += (az * e.z).re;
        }
        (f, f1, f2)
    }
}

/// The running integral `g0 + L int_0^xi F` of a span force `F` on a span of length `l`, and
/// its value at the span's end (see [`ModalSystem::integrated`]).
fn integral(f: &SpanForce, l: f64, g0: f64) -> (SpanForce, f64) {
    let mut constant = g0;
    let mut at_end = g0;
    let exps: Vec<ExpTerm> = f
        .exps
        .iter()
        .map(|e| {
            let a = e.a * l / e.z;
            // The term's integral from 0: `(a / z) exp(z (xi - xi_ref))` less its value at 0.
            let start = (a * (-e.z * e.xi_ref).exp()).re;
            let end = (a * (e.z * (1.0 - e.xi_ref)).exp()).re;
            constant -= start;
            at_end += end - start;
            ExpTerm {
                a,
                z: e.z,
                xi_ref: e.xi_ref,
            }
        })
        .collect();
    let mut poly = vec![constant];
    for (k, p) in f.poly.iter().enumerate() {
        let c = l * p / (k + 1) as f64;
        poly.push(c);
        at_end += c;
    }
    while poly.last() == Some(&0.0) {
        poly.pop();
    }
    (SpanForce { exps, poly }, at_end)
}

/// `Re[a b]`.
#[inline(always)]
pub(super) fn re_mul(a: C64, b: C64) -> f64 {
    a.re * b.re - a.im * b.im
}

/// The speed-independent part of the modal model.
#[derive(Debug, Clone)]
pub(super) struct ModalSystem {
    pub(super) omega: Vec<f64>,
    pub(super) zeta: Vec<f64>,
    pub(super) wd: Vec<f64>,
    pub(super) p1: Vec<C64>,
    /// `[mode][span]`.
    pub(super) force: Vec<Vec<SpanForce>>,
    pub(super) span_start: Vec<f64>,
    pub(super) span_length: Vec<f64>,
    pub(super) total: f64,
    /// The longest polynomial part of any span force (the stride of per-mode polynomial lists).
    pub(super) poly_len: usize,
    /// Per mode: the longest polynomial part of its span forces (the march's polynomial kernels
    /// need no more: 2 for most modes of an integrated system, against `poly_len` of up to 15).
    pub(super) mode_poly_len: Vec<usize>,
    /// The exponential terms of every span force, flattened span by span and, within a span,
    /// mode by mode: `block[s * n + m]` is the range of mode `m` on span `s`.
    pub(super) term: Vec<ExpTerm>,
    pub(super) block: Vec<(usize, usize)>,
    /// `[s * n + m]`: the polynomial part when it is a constant (or nothing: 0), else `None`.
    pub(super) poly_const: Vec<Option<f64>>,
    /// Whether the last span is the track beyond the bridge's right end, of unbounded length
    /// (the [`ModalSystem::integrated`] system of a uniform load's edges): a load on it stays,
    /// it is left by no event, and it is not part of the bridge (`total` ends before it).
    pub(super) beyond: bool,
}

/// The modes whose shape has a polynomial part on some span (a near-degenerate basis,
/// [`KAPPA_POLY`]; more than a constant): the modes the march carries term by term per axle
/// (the `generic` ones of `march`), each event and each step a Taylor shift and a series of
/// zero-state integrals.
pub(super) fn polynomial_modes(modes: &[Mode]) -> usize {
    modes
        .iter()
        .filter(|m| {
            m.spans.iter().any(|s| {
                s.deflection_terms().iter().any(|t| {
                    matches!(*t, ShapeTerm::Entire { kappa, c, s } if kappa.abs() < KAPPA_POLY && (c != 0.0 || s != 0.0))
                })
            })
        })
        .count()
}

impl ModalSystem {
    pub(super) fn new(bridge: &Bridge, modes: &[Mode], zeta: &[f64]) -> Self {
        let mut span_start = Vec::new();
        let mut acc = 0.0;
        let span_length: Vec<f64> = bridge.spans().iter().map(|s| s.length).collect();
        for l in &span_length {
            span_start.push(acc);
            acc += l;
        }
        let force: Vec<Vec<SpanForce>> = modes
            .iter()
            .map(|m| {
                let terms: Vec<Vec<ShapeTerm>> =
                    m.spans.iter().map(|s| s.deflection_terms()).collect();
                let peak = terms.iter().map(|t| sampled_peak(t)).fold(0.0, f64::max);
                terms
                    .iter()
                    .map(|t| {
                        if term_bound(t) <= NEGLIGIBLE_SPAN * peak {
                            SpanForce::default()
                        } else {
                            SpanForce::from_terms(t)
                        }
                    })
                    .collect()
            })
            .collect();
        let omega: Vec<f64> = modes.iter().map(|m| m.omega).collect();
        ModalSystem::from_forces(&omega, zeta, force, span_start, span_length, acc, false)
    }

    /// The system of the same modes under forces `force[mode][span]`, with the derived lists.
    fn from_forces(
        omega: &[f64],
        zeta: &[f64],
        force: Vec<Vec<SpanForce>>,
        span_start: Vec<f64>,
        span_length: Vec<f64>,
        total: f64,
        beyond: bool,
    ) -> Self {
        let poly_len = force
            .iter()
            .flatten()
            .map(|f| f.poly.len())
            .max()
            .unwrap_or(0);
        let mode_poly_len = force
            .iter()
            .map(|spans| spans.iter().map(|f| f.poly.len()).max().unwrap_or(0))
            .collect();
        let wd: Vec<f64> = omega
            .iter()
            .zip(zeta)
            .map(|(w, z)| w * (1.0 - z * z).sqrt())
            .collect();
        let n = omega.len();
        let mut term = Vec::new();
        let mut block = vec![(0, 0); n * span_length.len()];
        for s in 0..span_length.len() {
            for m in 0..n {
                let b0 = term.len();
                term.extend(force[m][s].exps.iter());
                block[s * n + m] = (b0, term.len());
            }
        }
        let mut poly_const = vec![None; n * span_length.len()];
        for s in 0..span_length.len() {
            for m in 0..n {
                poly_const[s * n + m] = match force[m][s].poly.len() {
                    0 => Some(0.0),
                    1 => Some(force[m][s].poly[0]),
                    _ => None,
                };
            }
        }
        ModalSystem {
            omega: omega.to_vec(),
            zeta: zeta.to_vec(),
            p1: omega
                .iter()
                .zip(zeta)
                .zip(&wd)
                .map(|((w, z), d)| C64::new(-z * w, *d))
                .collect(),
            wd,
            force,
            span_start,
            span_length,
            total,
            poly_len,
            mode_poly_len,
            term,
            block,
            poly_const,
            beyond,
        }
    }

    /// The system of a uniform load's *edges* ([`super::patch`]): the same modes, each span's
    /// force the running integral of the mode along the girder from the bridge's left end,
    /// `G_m(x) = int_0^x V_m(s) ds`, so that an edge of weight `w` at `x` exerts `w G_m(x)` and
    /// a patch of intensity `w` from `x_r` to `x_f` exerts `w (G_m(x_f) - G_m(x_r))`, its exact
    /// modal force. Past the bridge's right end the integral keeps its total, `G_m(L)`: one more
    /// span, of unbounded length ([`ModalSystem::beyond`]), whose force is that constant.
    ///
    /// On a span of length `L` with `V = sum Re[a exp(z (xi - xi_ref))] + sum_k p_k xi^k`,
    /// `G(xi) = G(0) + L sum Re[(a / z) (exp(z (xi - xi_ref)) - exp(-z xi_ref))]
    /// + L sum_k p_k xi^(k + 1) / (k + 1)`: the same exponentials (`|z| >= 0.1`, the smaller
    /// ones are polynomials, [`KAPPA_POLY`]) and a polynomial one degree higher.
    pub(super) fn integrated(&self) -> ModalSystem {
        let ns = self.span_length.len();
        let force: Vec<Vec<SpanForce>> = self
            .force
            .iter()
            .map(|spans| {
                let mut at_start = 0.0;
                let mut out = Vec::with_capacity(ns + 1);
                for (f, &l) in spans.iter().zip(&self.span_length) {
                    let (g, total) = integral(f, l, at_start);
                    out.push(g);
                    at_start = total;
                }
                out.push(SpanForce {
                    exps: Vec::new(),
                    poly: if at_start != 0.0 {
                        vec![at_start]
                    } else {
                        Vec::new()
                    },
                });
                out
            })
            .collect();
        let mut span_start = self.span_start.clone();
        span_start.push(self.total);
        let mut span_length = self.span_length.clone();
        span_length.push(f64::INFINITY);
        ModalSystem::from_forces(
            &self.omega,
            &self.zeta,
            force,
            span_start,
            span_length,
            self.total,
            true,
        )
    }

    pub(super) fn n(&self) -> usize {
        self.omega.len()
    }

    #[cfg(test)]
    pub(super) fn span_end(&self, s: usize) -> f64 {
        self.span_start[s] + self.span_length[s]
    }

    /// Span index and `xi` of a position `x` on the bridge (`None` off the bridge; past its
    /// right end, the track beyond when the system has it, at `xi = 0`).
    pub(super) fn locate(&self, x: f64) -> Option<(usize, f64)> {
        let end = if self.beyond {
            f64::INFINITY
        } else {
            self.total
        };
        if !(x > 0.0 && x < end) {
            return None;
        }
        let mut s = self
            .span_start
            .partition_point(|&st| st <= x)
            .saturating_sub(1);
        s = s.min(self.span_length.len() - 1);
        Some((
            s,
            ((x - self.span_start[s]) / self.span_length[s]).clamp(0.0, 1.0),
        ))
    }

    #[cfg(test)]
    /// Zero-state `(q, q')` of mode `m` at the end of an interval of length `delta` during which a
    /// unit force moves at speed `v` on span `s` from `xi0` (closed form, any `delta`). Its
    /// polynomial part repeats [`ModalSystem::poly_zero_state`] on purpose: this per-axle form
    /// is the unit tests' reference for the march and shares none of its code.
    pub(super) fn zero_state(
        &self,
        m: usize,
        s: usize,
        v: f64,
        xi0: f64,
        delta: f64,
    ) -> (f64, f64) {
        let f = &self.force[m][s];
        let r = v / self.span_length[s];
        let (p1, wd) = (self.p1[m], self.wd[m]);
        let (mut q, mut qd) = (0.0, 0.0);
        for e in &f.exps {
            let rate = e.z * r;
            let end_ref = rate.re > 0.0;
            let amp = e.amplitude(if end_ref { xi0 + r * delta } else { xi0 });
            let (kq, kv) = exp_kernel(p1, wd, rate, delta, end_ref);
            q += re_mul(amp, kq);
            qd += re_mul(amp, kv);
        }
        if !f.poly.is_empty() {
            // Taylor coefficients at xi0, then in u: b_k = d_k r^k.
            let mut d = [0.0; POLY_MAX];
            taylor_shift(&f.poly, xi0, &mut d);
            let ph = poly_kernel::<POLY_MAX>(p1, delta, f.poly.len());
            let mut rk = 1.0;
            for (k, phk) in ph[..f.poly.len()].iter().enumerate() {
                let b = d[k] * rk;
                q += b * phk.im / wd;
                qd += b * (p1 * phk).im / wd;
                rk *= r;
            }
        }
        (q, qd)
    }

    #[cfg(test)]
    /// Adds to `state` (modes `modes`) the zero-state response over `[t, t + h]` of one axle
    /// (`delay`, `force`) at speed `v`, in closed form, crossing span boundaries as needed.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn axle_exact(
        &self,
        modes: &[usize],
        state: &mut [[f64; 2]],
        v: f64,
        t: f64,
        h: f64,
        delay: f64,
        force: f64,
    ) {
        let x0 = v * (t - delay);
        let x1 = v * (t + h - delay);
        let end = if self.beyond {
            f64::INFINITY
        } else {
            self.total
        };
        if x1 <= 0.0 || x0 >= end {
            return;
        }
        for s in 0..self.span_length.len() {
            let (a, b) = (self.span_start[s], self.span_end(s));
            let xa = x0.max(a);
            let xb = x1.min(b);
            if xb <= xa {
                continue;
            }
            let full = xa == x0 && xb == x1;
            let delta = if full { h } else { (xb - xa) / v };
            let rest = if full { 0.0 } else { (x1 - xb) / v };
            let xi0 = (xa - a) / self.span_length[s];
            for &m in modes {
                let (mut dq, mut dv) = self.zero_state(m, s, v, xi0, delta);
                if rest > 0.0 {
                    (dq, dv) = free_step(self.omega[m], self.zeta[m], self.wd[m], rest, dq, dv);
                }
                state[m][0] += force * dq;
                state[m][1] += force * dv;
            }
        }
    }

    #[cfg(test)]
    /// The exact state at `t + h` from the state at `t` (modes `modes`), axles `(delay, force)`.
    pub(super) fn advance_exact(
        &self,
        modes: &[usize],
        state: &mut [[f64; 2]],
        v: f64,
        axles: &[(f64, f64)],
        t: f64,
        h: f64,
    ) {
        for &m in modes {
            let (q, qd) = free_step(
                self.omega[m],
                self.zeta[m],
                self.wd[m],
                h,
                state[m][0],
                state[m][1],
            );
            state[m] = [q, qd];
        }
        for &(delay, force) in axles {
            self.axle_exact(modes, state, v, t, h, delay, force);
        }
    }

    #[cfg(test)]
    /// Modal forces and their first two time derivatives at `t` (modes `modes`):
    /// `F_m(t) = sum_a P_a V_m(v (t - delay_a))`.
    pub(super) fn forcing3(
        &self,
        modes: &[usize],
        v: f64,
        axles: &[(f64, f64)],
        t: f64,
        out: &mut [[f64; 3]],
    ) {
        for &m in modes {
            out[m] = [0.0; 3];
        }
        for &(delay, force) in axles {
            if let Some((s, xi)) = self.locate(v * (t - delay)) {
                let r = v / self.span_length[s];
                for &m in modes {
                    let (f, f1, f2) = self.force[m][s].value3(xi);
                    out[m][0] += force * f;
                    out[m][1] += force * f1 * r;
                    out[m][2] += force * f2 * r * r;
                }
            }
        }
    }
}

/// Time derivatives `q, q', q'', q''', q''''` of a mode from its state and its force's
/// derivatives `F, F', F''` (the modal equation and its derivatives).
#[inline(always)]
pub(super) fn derivatives(omega: f64, zeta: f64, st: [f64; 2], f: [f64; 3]) -> [f64; 5] {
    let (w2, c) = (omega * omega, 2.0 * zeta * omega);
    let q2 = f[0] - c * st[1] - w2 * st[0];
    let q3 = f[1] - c * q2 - w2 * st[1];
    let q4 = f[2] - c * q3 - w2 * q2;
    [st[0], st[1], q2, q3, q4]
}
impl ModalSystem {
    /// The jump of mode `m`'s force shape's slope `dV_m/dx` at boundary `b` (0: the bridge's
    /// left end; the number of spans: its right end), from the span before to the span after:
    /// an axle of force `P` crossing it at speed `v` makes the modal force's rate jump by
    /// `P v` times this.
    pub(super) fn slope_jump(&self, m: usize, b: usize) -> f64 {
        let ns = self.span_length.len();
        let after = if b < ns {
            self.force[m][b].value3(0.0).1 / self.span_length[b]
        } else {
            0.0
        };
        let before = if b > 0 {
            self.force[m][b - 1].value3(1.0).1 / self.span_length[b - 1]
        } else {
            0.0
        };
        after - before
    }

    /// The poles of mode `m`.
    #[inline]
    pub(super) fn poles(&self, m: usize) -> super::kernels::Poles {
        super::kernels::Poles {
            p1: self.p1[m],
            wd: self.wd[m],
        }
    }

    /// The polynomial part of [`ModalSystem::zero_state`]: zero-state `(q, q')` of mode `m` at
    /// the end of an interval `delta` during which a unit force moves at speed `v` on span `s`
    /// from `xi0`, counting only the span force's polynomial in `xi`.
    pub(super) fn poly_zero_state(
        &self,
        m: usize,
        s: usize,
        v: f64,
        xi0: f64,
        delta: f64,
    ) -> (f64, f64) {
        let f = &self.force[m][s];
        if f.poly.is_empty() || delta <= 0.0 {
            return (0.0, 0.0);
        }
        let r = v / self.span_length[s];
        let (p1, wd) = (self.p1[m], self.wd[m]);
        let mut d = [0.0; POLY_MAX];
        taylor_shift(&f.poly, xi0, &mut d);
        let ph = poly_kernel::<POLY_MAX>(p1, delta, f.poly.len());
        let (mut q, mut qd, mut rk) = (0.0, 0.0, 1.0);
        for (k, phk) in ph[..f.poly.len()].iter().enumerate() {
            let b = d[k] * rk;
            q += b * phk.im / wd;
            qd += b * (p1 * phk).im / wd;
            rk *= r;
        }
        (q, qd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::quadrature;
    use crate::engine::{ModeLimit, natural_modes};
    use crate::examples::innoshima;
    use crate::model::{Connection, Girder, Theory};

    /// `int_x0^x1 V_m` of the point system, by Gauss-Legendre on each span's part (8 panels of
    /// 16 points): the reference of the integrated system, sharing none of its algebra.
    fn integral_by_quadrature(sys: &ModalSystem, m: usize, x0: f64, x1: f64) -> f64 {
        let mut sum = 0.0;
        for s in 0..sys.span_length.len() {
            let (a, b) = (x0.max(sys.span_start[s]), x1.min(sys.span_end(s)));
            if b <= a {
                continue;
            }
            let l = sys.span_length[s];
            let (xa, xb) = ((a - sys.span_start[s]) / l, (b - sys.span_start[s]) / l);
            let f = &sys.force[m][s];
            sum += (b - a) * quadrature::integrate(8, |u| f.value3(xa + u * (xb - xa)).0);
        }
        sum
    }

    /// The edges of a patch in the integrated system exert the patch's modal force, its
    /// integral over the mode's deflection: patches of 0.6 m to 60 m entering the bridge,
    /// inside a span, across each tower and leaving the bridge (the front edge on the track
    /// beyond), for every mode to 58 rad/s of the paper's bridge (generic modes included), to
    /// 1e-12 of `|V|max b`.
    #[test]
    fn integrated_edges_exert_the_patch_integral() {
        let b = innoshima(Girder::Hinged, Connection::Hinged, 10455.6);
        let limit = ModeLimit {
            max_modes: None,
            max_omega: Some(58.0),
        };
        let modes = natural_modes(&b, Theory::default(), limit).unwrap().modes;
        let sys = ModalSystem::new(&b, &modes, &vec![0.01; modes.len()]);
        let edges = sys.integrated();
        assert!(edges.beyond && !sys.beyond);
        assert_eq!(edges.span_length.len(), sys.span_length.len() + 1);
        assert!(
            (0..sys.span_length.len())
                .any(|s| (0..sys.n()).any(|m| edges.poly_const[s * sys.n() + m].is_none())),
            "the integrals of the constant terms are polynomials"
        );
        let all: Vec<usize> = (0..sys.n()).collect();
        let total = sys.total;
        let towers = [sys.span_start[1], sys.span_start[2]];
        let (mut checked, mut worst) = (0, 0.0f64);
        for &len in &[0.6, 2.5, 60.0] {
            let fronts = [
                0.3 * len,
                len,
                200.0,
                towers[0] + 0.4 * len,
                towers[1] + 0.9 * len,
                total - 0.2 * len,
                total + 0.5 * len,
                total + 0.999 * len,
            ];
            for &xf in &fronts {
                let mut out = vec![[0.0; 3]; sys.n()];
                // Unit speed: the delay is the offset; the front edge at `xf` at `t = xf`.
                edges.forcing3(
                    &all,
                    1.0,
                    &[(0.0, 1.0 / len), (len, -1.0 / len)],
                    xf,
                    &mut out,
                );
                for (m, got) in out.iter().enumerate() {
                    let got = got[0];
                    let want = integral_by_quadrature(&sys, m, xf - len, xf) / len;
                    let vmax = (0..=64)
                        .map(|k| k as f64 / 64.0 * total)
                        .filter_map(|x| sys.locate(x))
                        .map(|(s, xi)| sys.force[m][s].value3(xi).0.abs())
                        .fold(0.0, f64::max);
                    worst = worst.max((got - want).abs() / vmax);
                    assert!(
                        (got - want).abs() <= 1e-12 * vmax * (1.0 + total / len * 1e-3),
                        "mode {m}, patch {len} m, front at {xf}: {} vs {want} (|V| {vmax})",
                        got
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{checked}");
        println!("{checked} patch forces, worst error {worst:.1e} of |V|max");
    }
}
