//! The closed-form pieces of Duhamel's integral (Eq. 32) for the damped modal equation
//! `q'' + 2 zeta omega q' + omega^2 q = f(t)`, whose impulse response is
//! `g(t) = (exp(p1 t) - exp(p2 t)) / (2 i omega_d)`, `p1,2 = -zeta omega +- i omega_d`.
//!
//! Every forcing the engine meets is a sum of `Re[A exp(s u)]` (the shape terms of
//! [`super::modal::SpanForce`] seen by a load moving at constant speed) and polynomials in `u`;
//! their zero-state responses are elementary. The entire functions `phi_k` keep the resonant
//! case `s = p` (Frýba's `alpha = 1`) a limit rather than a division by zero.

use num_complex::Complex64 as C64;

#[cfg(test)]
/// `exp(z) - 1` without cancellation.
pub(super) fn expm1c(z: C64) -> C64 {
    let em1 = z.re.exp_m1();
    let s = (0.5 * z.im).sin();
    C64::new(em1 * z.im.cos() - 2.0 * s * s, (em1 + 1.0) * z.im.sin())
}

#[cfg(test)]
/// `phi_1(z) = (exp(z) - 1) / z`, entire (1 at 0).
pub(super) fn phi1(z: C64) -> C64 {
    if z.norm_sqr() < 1e-10 {
        C64::new(1.0, 0.0) + z * (0.5 + z / 6.0)
    } else {
        expm1c(z) / z
    }
}

/// `out[k - 1] = phi_k(z) = sum_j z^j / (j + k)!` for `k = 1..=out.len()`.
///
/// For `|z| <= 7`, the highest order by its series, then downward by `phi_k = z phi_(k+1) +
/// 1/k!` (a step scales an error in `phi_(k+1)` by about `|z| / (k + 1)` relative to `phi_k`);
/// beyond, upward by `phi_k = (phi_(k-1) - 1/(k-1)!) / z` from `exp(z)` (which loses about
/// `k / |z|` per step). Both stay within 1e-13 of every order up to 15 where they meet (1e-15
/// for `|z| <= 4`, where the upward recurrence this replaced from `|z| = 2` on lost up to
/// eight digits), and one series serves every order: the zero-state polynomials' cost per
/// axle and step.
pub(super) fn phis(z: C64, out: &mut [C64]) {
    let n = out.len();
    if n == 0 {
        return;
    }
    if z.norm_sqr() <= 49.0 {
        // 1 / n!
        let inv_fact_n = (1..=n).fold(1.0, |f, k| f / k as f64);
        let mut term = C64::new(inv_fact_n, 0.0);
        let mut sum = term;
        for j in 1..120 {
            term = term * z * INV_INT[j + n];
            sum += term;
            // |term| < 1e-18 |sum|, without square roots.
            if term.norm_sqr() < 1e-36 * sum.norm_sqr() {
                break;
            }
        }
        out[n - 1] = sum;
        let mut inv_fact = inv_fact_n; // 1 / (k + 1)!
        for k in (1..n).rev() {
            inv_fact *= (k + 1) as f64;
            out[k - 1] = z * out[k] + inv_fact;
        }
    } else {
        // Upward recurrence phi_k = (phi_{k-1} - 1/(k-1)!) / z.
        let mut prev = z.exp();
        let mut inv_fact = 1.0;
        for (i, o) in out.iter_mut().enumerate() {
            let k = i + 1;
            let cur = (prev - inv_fact) / z;
            inv_fact /= k as f64;
            *o = cur;
            prev = cur;
        }
    }
}

#[cfg(test)]
/// Zero-state response at the end of a step of length `h` to the force `Re[A exp(s u)]`,
/// `0 <= u <= h`, with `A` the amplitude at `u = 0` (or at `u = h` when `end_ref`, used when
/// `Re s > 0` so no exponential grows): `(q, q') = (Re[A kq], Re[A kv])`.
///
/// Duhamel with `h(t) = (exp(p1 t) - exp(p2 t)) / (p1 - p2)`, `p1,2 = -zeta omega +- i omega_d`:
/// `J(p) = int_0^h exp(p (h - u)) exp(s u) du = h exp(p h) phi_1((s - p) h) = h exp(s h) phi_1((p - s) h)`,
/// whichever has the bounded exponential; resonance `s = p` is `phi_1(0) = 1`.
pub(super) fn exp_kernel(p1: C64, wd: f64, s: C64, h: f64, end_ref: bool) -> (C64, C64) {
    let p2 = p1.conj();
    let jt = |p: C64| -> C64 {
        if end_ref {
            h * phi1((p - s) * h)
        } else if s.re >= p.re {
            (s * h).exp() * h * phi1((p - s) * h)
        } else {
            (p * h).exp() * h * phi1((s - p) * h)
        }
    };
    let j1 = jt(p1);
    // For a real exponent J(conj p) = conj J(p): half the transcendental work.
    let j2 = if s.im == 0.0 { j1.conj() } else { jt(p2) };
    let d = C64::new(0.0, 2.0 * wd);
    ((j1 - j2) / d, (p1 * j1 - p2 * j2) / d)
}

/// `1 / i` for the series of [`phis`] (a product, not a division, per term).
const INV_INT: [f64; 160] = {
    let mut t = [0.0; 160];
    let mut i = 1;
    while i < 160 {
        t[i] = 1.0 / i as f64;
        i += 1;
    }
    t
};

/// `ph[k] = k! h^(k+1) phi_(k+1)(p h)` for `k < n` (`N >= n` entries on the stack, the rest
/// 0): the zero-state integrals `int_0^h exp(p (h - u)) u^k du`.
pub(super) fn poly_kernel<const N: usize>(p1: C64, h: f64, n: usize) -> [C64; N] {
    let mut ph = [C64::new(0.0, 0.0); N];
    phis(p1 * h, &mut ph[..n]);
    let mut f = h; // k! h^(k+1)
    for (k, v) in ph[..n].iter_mut().enumerate() {
        *v *= f;
        f *= (k + 1) as f64 * h;
    }
    ph
}

/// The free vibration's transition over `t`, `[a, b, c, d]` with `(q, v) -> (a q + b v,
/// c q + d v)` ([`free_step`] of the unit states), and `exp(p1 t)`, from one exponential and
/// one sine-cosine pair (the marched modes' part of every step's kernels).
pub(super) fn free_transition(omega: f64, zeta: f64, wd: f64, t: f64) -> ([f64; 4], C64) {
    let e = (-zeta * omega * t).exp();
    let (sn, cs) = (wd * t).sin_cos();
    let (es, ec) = (e * sn / wd, e * cs);
    let zw = zeta * omega;
    (
        [ec + zw * es, es, -omega * omega * es, ec - zw * es],
        C64::new(e * cs, e * sn),
    )
}

/// Free (damped) vibration over `t` from `(q, v)` (the tests' per-axle closed form, and the
/// check of [`free_transition`]).
#[cfg(test)]
pub(super) fn free_step(omega: f64, zeta: f64, wd: f64, t: f64, q: f64, v: f64) -> (f64, f64) {
    let e = (-zeta * omega * t).exp();
    let (sn, cs) = (wd * t).sin_cos();
    (
        e * (q * cs + (v + zeta * omega * q) / wd * sn),
        e * (v * cs - (omega * omega * q + zeta * omega * v) / wd * sn),
    )
}
/// `phi_1(z) = sum_k z^k / (k + 1)!` by its series, for `|z| <= 1/4` (13 terms reach rounding).
#[inline]
fn phi1_series(z: C64) -> C64 {
    let mut acc = C64::new(1.0 / 87_178_291_200.0, 0.0); // 1 / 14!
    let mut k = 13;
    while k >= 1 {
        // 1 / k!
        acc = acc * z + INV_FACT[k];
        k -= 1;
    }
    acc
}

/// `1 / k!` for `k = 0..=14`.
const INV_FACT: [f64; 15] = {
    let mut t = [1.0; 15];
    let mut k = 1;
    while k < 15 {
        t[k] = t[k - 1] / k as f64;
        k += 1;
    }
    t
};

#[cfg(test)]
/// `J(s, p, d) = int_0^d exp(p (d - u)) exp(s u) du`, given `es = exp(s d)` and `ep = exp(p d)`:
/// `(es - ep) / (s - p)` away from resonance, `d ep phi_1((s - p) d)` near it (no cancellation,
/// and exact at `s = p`).
#[inline]
pub(super) fn duhamel(s: C64, p: C64, d: f64, es: C64, ep: C64) -> C64 {
    let z = (s - p) * d;
    if z.norm_sqr() <= 0.0625 {
        ep * d * phi1_series(z)
    } else {
        (es - ep) / (s - p)
    }
}

/// `s - p` and its inverse, for a rate `s` and a pole `p` that meet in many kernels.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Gap {
    d: C64,
    inv: C64,
}

impl Gap {
    /// The gap `s - p` (`s != p`; a resonant pair keeps a zero inverse and is always summed
    /// by its series).
    pub(super) fn new(s: C64, p: C64) -> Gap {
        let d = s - p;
        let inv = if d.norm_sqr() > 0.0 {
            d.inv()
        } else {
            C64::new(0.0, 0.0)
        };
        Gap { d, inv }
    }

    /// `J(s, p, d)` of [`duhamel`] with the gap known.
    #[inline]
    pub(super) fn duhamel(&self, d: f64, es: C64, ep: C64) -> C64 {
        let z = self.d * d;
        if z.norm_sqr() <= 0.0625 {
            ep * d * phi1_series(z)
        } else {
            (es - ep) * self.inv
        }
    }
}

/// The poles of one mode: `p1 = -zeta omega + i omega_d` and `omega_d`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Poles {
    /// `p1` (its conjugate is `p2`).
    pub p1: C64,
    /// `omega_d = omega sqrt(1 - zeta^2)`.
    pub wd: f64,
}

impl Poles {
    /// `exp(p1 d)`.
    #[inline]
    pub fn exp(&self, d: f64) -> C64 {
        let (sn, cs) = (self.wd * d).sin_cos();
        C64::new(cs, sn) * (self.p1.re * d).exp()
    }

    #[cfg(test)]
    /// Zero-state `(q, q')` per unit complex amplitude at `u = 0` of the forcing `exp(s u)` over
    /// `[0, d]`, given `es = exp(s d)` and `ep = exp(p1 d)`: the response to `Re[A exp(s u)]` is
    /// `(Re[A kq], Re[A kv])`.
    #[inline]
    pub fn complex_kernel(&self, s: C64, d: f64, es: C64, ep: C64) -> (C64, C64) {
        let gaps = [Gap::new(s, self.p1), Gap::new(s, self.p1.conj())];
        self.complex_kernel_gaps(gaps, d, es, ep)
    }

    /// [`Poles::complex_kernel`] with the gaps `s - p1`, `s - p2` known.
    #[inline]
    pub fn complex_kernel_gaps(&self, g: [Gap; 2], d: f64, es: C64, ep: C64) -> (C64, C64) {
        let p2 = self.p1.conj();
        let j1 = g[0].duhamel(d, es, ep);
        let j2 = g[1].duhamel(d, es, ep.conj());
        // Division by 2 i omega_d.
        let f = 0.5 / self.wd;
        let (a, b) = (j1 - j2, self.p1 * j1 - p2 * j2);
        (C64::new(a.im * f, -a.re * f), C64::new(b.im * f, -b.re * f))
    }

    /// Zero-state `(kq, kv)` for a real rate `s` and a real amplitude (`J(p2) = conj J(p1)`),
    /// with the gap `s - p1` known.
    #[inline]
    pub fn real_kernel_gap(&self, g: Gap, d: f64, es: f64, ep: C64) -> (f64, f64) {
        let j1 = g.duhamel(d, C64::new(es, 0.0), ep);
        (j1.im / self.wd, (self.p1 * j1).im / self.wd)
    }

    /// Free vibration over `d` from `(q, q')`, given `ep = exp(p1 d)`.
    #[inline]
    pub fn free(&self, ep: C64, q: f64, v: f64) -> (f64, f64) {
        // q(t) = Re[c exp(p1 t)] with c = q - i (v - Re(p1) q) / omega_d.
        let c = C64::new(q, -(v - self.p1.re * q) / self.wd);
        let a = c * ep;
        (a.re, (a * self.p1).re)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`phis`] against each order's own series (summed far beyond rounding) and the closed
    /// form `phi_1 = (exp(z) - 1) / z`, in every direction, for the orders the zero-state
    /// polynomials take: to 1e-14 up to `|z| = 4`, 2e-13 beyond (the series up to 7.01, past
    /// the switch to the upward recurrence; further out, where their terms grow too large
    /// before they fall, `phi_1` alone).
    #[test]
    fn phis_are_each_orders_series() {
        let own = |z: C64, k: usize| -> C64 {
            let mut term = C64::new((1..=k).fold(1.0, |f, i| f / i as f64), 0.0);
            let mut sum = term;
            for j in 1..200 {
                term = term * z / (j + k) as f64;
                sum += term;
            }
            sum
        };
        for r in [
            0.0, 1e-9, 0.01, 0.3, 1.0, 1.99, 2.0, 2.01, 2.5, 3.0, 4.0, 6.0, 7.0, 7.01, 9.0, 15.0,
            30.0,
        ] {
            for a in 0..24 {
                let z = C64::from_polar(r, a as f64 * std::f64::consts::PI / 12.0);
                let mut out = vec![C64::new(0.0, 0.0); super::super::modal::POLY_MAX];
                phis(z, &mut out);
                // (Beyond, the orders' own series lose digits to their growing terms.)
                for (i, got) in out.iter().enumerate().filter(|_| r <= 7.01) {
                    let want = own(z, i + 1);
                    let e = (got - want).norm() / want.norm();
                    let tol = if r <= 4.0 { 1e-14 } else { 2e-13 };
                    assert!(
                        e < tol,
                        "phi_{} at {z}: {got} against {want} ({e:e})",
                        i + 1
                    );
                }
                if r > 0.0 {
                    let closed = expm1c(z) / z;
                    assert!((out[0] - closed).norm() < 2e-13 * closed.norm(), "{z}");
                }
            }
        }
    }

    /// The series and the difference quotient of `J` agree where both are accurate, and the
    /// kernels agree with [`exp_kernel`] (an independent arrangement of the same integral).
    #[test]
    fn duhamel_forms_agree() {
        let p = C64::new(-0.01, 3.0);
        for &(s, d) in &[
            (C64::new(0.0, 2.9), 0.3),
            (C64::new(0.5, 0.0), 0.2),
            (C64::new(-1.5, 0.0), 0.1),
            (C64::new(0.0, 3.0), 1.0),
        ] {
            let (es, ep) = ((s * d).exp(), (p * d).exp());
            let near = ep * d * phi1((s - p) * d);
            let j = duhamel(s, p, d, es, ep);
            assert!(
                (j - near).norm() < 1e-14 * near.norm().max(1e-300),
                "{s} {d}"
            );
            let poles = Poles { p1: p, wd: p.im };
            let (kq, kv) = poles.complex_kernel(s, d, es, ep);
            let (rq, rv) = exp_kernel(p, p.im, s, d, false);
            assert!((kq - rq).norm() < 1e-13 * rq.norm().max(1e-12), "{kq} {rq}");
            assert!((kv - rv).norm() < 1e-13 * rv.norm().max(1e-12), "{kv} {rv}");
            let (q, v) = poles.free(ep, 0.3, -0.7);
            let (fq, fv) = free_step(
                p.im.hypot(p.re),
                -p.re / p.im.hypot(p.re),
                p.im,
                d,
                0.3,
                -0.7,
            );
            assert!(
                (q - fq).abs() < 1e-14 && (v - fv).abs() < 1e-13,
                "{q} {fq} {v} {fv}"
            );
            // The transition of the marched modes: the free steps of the unit states, and
            // `exp(p1 d)`.
            let w = p.im.hypot(p.re);
            let ([a, b, c, e], ep1) = free_transition(w, -p.re / w, p.im, d);
            let ((a0, c0), (b0, e0)) = (
                free_step(w, -p.re / w, p.im, d, 1.0, 0.0),
                free_step(w, -p.re / w, p.im, d, 0.0, 1.0),
            );
            for (x, y) in [(a, a0), (b, b0), (c, c0), (e, e0)] {
                assert!((x - y).abs() < 1e-14 * (1.0 + y.abs()), "{x} {y}");
            }
            assert!((ep1 - ep).norm() < 1e-15, "{ep1} {ep}");
        }
    }
}
