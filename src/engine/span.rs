//! Per-span wave parameters (Eq. 17) and a scaled basis of the span's homogeneous solutions
//! (Table 1), valid in all three regimes of Table 1 and across their edges.
//!
//! With `xi = x / L` and `kappa = lambda^2`, the homogeneous deflection of a span is a combination
//! of `exp(+-sqrt(kappa) xi)` for the two roots `kappa_1 > kappa_2` of the characteristic equation
//! (Eq. 16 for the paper's model, its exact counterpart otherwise). Instead of Table 1's
//! `cos, sin, cosh, sinh` with ratios `R_p`, `R_s` that become infinite at `mu = 0` or `nu = 0`,
//! each root contributes two functions that are entire in `kappa`:
//!
//! * `kappa <= 1`: `V = C(kappa, xi)`, `Theta = g S(kappa, xi) / L` and `V = kappa S(kappa, xi)`,
//!   `Theta = g C(kappa, xi) / L`, with `C = cosh(sqrt(kappa) xi)`, `S = sinh(sqrt(kappa) xi) /
//!   sqrt(kappa)` (cos and sin for `kappa < 0`, `1` and `xi` at 0);
//! * `kappa > 1`: the decaying exponentials `exp(-sqrt(kappa) xi)` and `exp(-sqrt(kappa) (1 - xi))`,
//!   bounded by 1 on the span, so high modes of long spans never overflow.
//!
//! Here `g(kappa) = (1 + c^2 s^2) kappa + b^2 s^2` comes from the slope relation of Table 1,
//! `Theta' = (1 + c^2 s^2) V_h'' + (b^2 s^2 / L^2) V_h` (Eq. 12). The particular solution is
//! Table 1's constant `g H_p / (omega^2 H_w)` with `Theta = 0`.

use crate::model::{Bridge, GirderModel, Span, Theory};

/// `kappa` above which the exponential (scaled) pair is used.
const KAPPA_EXPONENTIAL: f64 = 1.0;

/// Dimensionless parameters of one span at one circular frequency (Eq. 17).
#[derive(Debug, Clone, Copy)]
pub struct WaveParameters {
    /// `b^2 = w L^4 omega^2 / (g E I)` (Eq. 17a, with the printed typo corrected).
    pub b2: f64,
    /// `c^2 = H_w L^2 / (E I)` (Eq. 17b).
    pub c2: f64,
    /// `r^2 = I / (A L^2)` (Eq. 17c), 0 without rotary inertia.
    pub r2: f64,
    /// `s^2 = E I / (k A G L^2)` (Eq. 17d), 0 without shear deformation.
    pub s2: f64,
    /// The two roots `kappa_1 >= kappa_2` of the characteristic equation in `kappa = lambda^2`.
    pub kappa: [f64; 2],
}

impl WaveParameters {
    /// Eq. (17) and the roots of Eq. (16) (paper) or of the exact elimination.
    pub fn new(span: &Span, gravity: f64, cable_tension: f64, theory: &Theory, omega: f64) -> Self {
        let ei = span.bending_stiffness();
        let l2 = span.length * span.length;
        let b2 = span.dead_load * l2 * l2 * omega * omega / (gravity * ei);
        let c2 = cable_tension * l2 / ei;
        let r2 = if theory.rotary_inertia {
            span.moment_of_inertia / (span.area * l2)
        } else {
            0.0
        };
        let s2 = if theory.shear_deformation {
            ei / (span.shear_stiffness() * l2)
        } else {
            0.0
        };
        let cs = c2 * s2;
        // a kappa^2 + p kappa - q = 0
        let (a, p) = match theory.model {
            GirderModel::Paper => (1.0, b2 * (r2 + s2) - c2),
            GirderModel::Exact => (1.0 + cs, b2 * s2 - c2 + b2 * r2 * (1.0 + cs)),
        };
        let q = b2 * (1.0 - b2 * r2 * s2);
        let disc = (p * p + 4.0 * a * q).max(0.0).sqrt();
        // Cancellation-free roots (validation guarantees a real pair).
        let (k1, k2) = if p >= 0.0 {
            let k2 = -(p + disc) / (2.0 * a);
            (2.0 * q / (p + disc), k2)
        } else {
            let k1 = (disc - p) / (2.0 * a);
            (k1, -2.0 * q / (disc - p))
        };
        WaveParameters {
            b2,
            c2,
            r2,
            s2,
            kappa: [k1, k2],
        }
    }

    /// `g(kappa) = (1 + c^2 s^2) kappa + b^2 s^2`: the slope factor of Table 1 (`R L` times `mu` or `nu`).
    pub fn slope_factor(&self, kappa: f64) -> f64 {
        (1.0 + self.c2 * self.s2) * kappa + self.b2 * self.s2
    }

    /// `h(kappa) = c^2 kappa + b^2`: with `kappa - g(kappa) = -s^2 h(kappa)`, the factor of a basis
    /// function's shear `Q L^3 / (E I)` ([`BasisValues::shear`]).
    pub fn shear_factor(&self, kappa: f64) -> f64 {
        self.c2 * kappa + self.b2
    }
}

/// Checks that the characteristic equation of a span has a real pair of roots `kappa` at every
/// frequency, and (paper model) never four hyperbolic ones, which the paper notes call unphysical.
///
/// In `B = b^2` the discriminant `p^2 + 4 a q` of the quadratic in `kappa` is itself a quadratic
/// `D(B) = d2 B^2 + d1 B + d0` with `d0 = c^4 >= 0`; it stays positive for `B > 0` unless `d1 < 0`
/// and its minimum `d0 - d1^2 / (4 d2)` is not positive. Four hyperbolic roots need `q < 0` (above
/// `b^2 r^2 s^2 = 1`) with `p < 0`, possible only in the paper model when `c^2 > 1/r^2 + 1/s^2`.
pub fn check_regimes(span: &Span, cable_tension: f64, theory: &Theory) -> Result<(), String> {
    let w = WaveParameters::new(span, 1.0, cable_tension, theory, 0.0);
    let (r2, s2, c2) = (w.r2, w.s2, w.c2);
    if r2 == 0.0 || s2 == 0.0 {
        return Ok(());
    }
    let cs = c2 * s2;
    // p = B p1 - c2 (over a), q = B - B^2 r2 s2; a kappa^2 + p kappa - q = 0.
    let (a, p1) = match theory.model {
        GirderModel::Paper => (1.0, r2 + s2),
        GirderModel::Exact => (1.0 + cs, s2 + r2 * (1.0 + cs)),
    };
    let d2 = p1 * p1 - 4.0 * a * r2 * s2;
    let d1 = -2.0 * p1 * c2 + 4.0 * a;
    let d0 = c2 * c2;
    if d1 < 0.0 && (d2 <= 0.0 || d0 - d1 * d1 / (4.0 * d2) <= 0.0) {
        return Err(format!(
            "the section has complex wave numbers at some frequency (H_w / (k A G) = {cs:.4}, r^2 = {r2:.3e}, s^2 = {s2:.3e}): outside the model"
        ));
    }
    if theory.model == GirderModel::Paper && c2 * r2 * s2 > r2 + s2 {
        return Err(format!(
            "Eq. (16) has four hyperbolic roots above the second spectrum for this section (c^2 = {c2:.4e} > 1/r^2 + 1/s^2 = {:.4e}): unphysical (use the exact model, or a stiffer section)",
            1.0 / r2 + 1.0 / s2
        ));
    }
    Ok(())
}

/// `C(kappa, t) = cosh(sqrt(kappa) t)` (cos for negative kappa), entire in kappa.
pub fn c_fn(kappa: f64, t: f64) -> f64 {
    if kappa >= 0.0 {
        (kappa.sqrt() * t).cosh()
    } else {
        ((-kappa).sqrt() * t).cos()
    }
}

/// `S(kappa, t) = sinh(sqrt(kappa) t) / sqrt(kappa)` (sin/sqrt(-kappa) for negative kappa; t at 0).
pub fn s_fn(kappa: f64, t: f64) -> f64 {
    let z = kappa.abs().sqrt() * t;
    if z < 1e-4 {
        // sinh(z)/z = 1 + z^2/6 + ...; sign of the z^2 term follows kappa.
        return t * (1.0 + kappa * t * t / 6.0);
    }
    if kappa >= 0.0 {
        z.sinh() / kappa.sqrt()
    } else {
        z.sin() / (-kappa).sqrt()
    }
}

/// `(C(kappa, t) - 1) / kappa`, computed without cancellation (`t^2 / 2` at 0).
pub fn c_minus_one_over_kappa(kappa: f64, t: f64) -> f64 {
    let z = kappa.abs().sqrt() * t;
    if z < 1e-4 {
        return t * t * 0.5 * (1.0 + kappa * t * t / 12.0);
    }
    let h = if kappa >= 0.0 {
        (0.5 * z).sinh()
    } else {
        (0.5 * z).sin()
    };
    2.0 * h * h / kappa.abs()
}

/// `(C(kappa, 1), S(kappa, 1))` with one transcendental call.
fn c_and_s(kappa: f64) -> (f64, f64) {
    let z = kappa.abs().sqrt();
    if z < 1e-4 {
        return (c_fn(kappa, 1.0), s_fn(kappa, 1.0));
    }
    if kappa >= 0.0 {
        let e = z.exp();
        let (c, sh) = (0.5 * (e + 1.0 / e), 0.5 * (e - 1.0 / e));
        (c, sh / z)
    } else {
        let (sn, cs) = z.sin_cos();
        (cs, sn / z)
    }
}

/// The kind of one pair of basis functions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PairKind {
    /// `C(kappa, xi)` and `kappa S(kappa, xi)`.
    Entire,
    /// `exp(-lambda xi)` and `exp(-lambda (1 - xi))`, `lambda = sqrt(kappa) > 1`.
    Exponential,
}

/// Value of a field of the span solution at one point, per unit coefficient of each of the four
/// basis functions (order: root 1 pair, root 2 pair).
#[derive(Debug, Clone, Copy, Default)]
pub struct BasisRow(pub [f64; 4]);

impl BasisRow {
    /// Dot product with coefficients.
    pub fn dot(&self, a: &[f64]) -> f64 {
        self.0.iter().zip(a).map(|(x, y)| x * y).sum()
    }
}

/// The four basis functions of one span at one frequency.
#[derive(Debug, Clone, Copy)]
pub struct SpanBasis {
    /// Wave parameters.
    pub wave: WaveParameters,
    /// Span length.
    pub length: f64,
    /// Kinds of the two pairs.
    pub kinds: [PairKind; 2],
    /// Slope factors `g(kappa_j)`.
    pub slope: [f64; 2],
}

/// Values of the basis at one point: deflection `V`, slope `Theta L`, and moment `E I Theta' L^2 / E I`.
#[derive(Debug, Clone, Copy, Default)]
pub struct BasisValues {
    /// `V`.
    pub v: BasisRow,
    /// `L Theta` (dimensionless slope).
    pub theta: BasisRow,
    /// `L^2 Theta'` (dimensionless bending moment `M L^2 / (E I)`).
    pub moment: BasisRow,
    /// `L V'`: the dimensionless slope of the deflection, the track's slope `eta'` (with shear
    /// deformation it differs from `Theta`).
    pub track_slope: BasisRow,
    /// `Q L^3 / (E I)`: the dimensionless shear force `Q = k A G (V' - Theta)` (Eq. 11). Each
    /// basis function's `L V' - L Theta = (kappa - g(kappa)) (...)`, and `kappa - g = -s^2 h` with
    /// `h = c^2 kappa + b^2`, so the row is `-h` times the function's `S`-like factor: no
    /// cancellation of nearly equal slopes, and the limit `s^2 -> 0` (no shear deformation) is the
    /// moment balance `Q = -E I Theta'' - rho I omega^2 Theta` (Eq. 11, the characteristic
    /// equation of the exact model).
    pub shear: BasisRow,
}

impl SpanBasis {
    /// The basis of span `span` at `omega`.
    pub fn new(span: &Span, gravity: f64, cable_tension: f64, theory: &Theory, omega: f64) -> Self {
        let wave = WaveParameters::new(span, gravity, cable_tension, theory, omega);
        let kind = |k: f64| {
            if k > KAPPA_EXPONENTIAL {
                PairKind::Exponential
            } else {
                PairKind::Entire
            }
        };
        SpanBasis {
            wave,
            length: span.length,
            kinds: [kind(wave.kappa[0]), kind(wave.kappa[1])],
            slope: [
                wave.slope_factor(wave.kappa[0]),
                wave.slope_factor(wave.kappa[1]),
            ],
        }
    }

    /// The basis of span `i` of a bridge.
    pub fn of_span(bridge: &Bridge, i: usize, theory: &Theory, omega: f64) -> Self {
        Self::new(
            &bridge.spans()[i],
            bridge.gravity(),
            bridge.span_cable_tension(i),
            theory,
            omega,
        )
    }

    /// Values at `xi` in [0, 1].
    pub fn values(&self, xi: f64) -> BasisValues {
        let mut out = BasisValues::default();
        for j in 0..2 {
            let k = self.wave.kappa[j];
            let g = self.slope[j];
            let (c0, c1) = (2 * j, 2 * j + 1);
            match self.kinds[j] {
                PairKind::Entire => {
                    let c = c_fn(k, xi);
                    let s = s_fn(k, xi);
                    out.v.0[c0] = c;
                    out.theta.0[c0] = g * s;
                    out.moment.0[c0] = g * c;
                    out.v.0[c1] = k * s;
                    out.theta.0[c1] = g * c;
                    out.moment.0[c1] = g * k * s;
                    out.track_slope.0[c0] = k * s;
                    out.track_slope.0[c1] = k * c;
                    let h = self.wave.shear_factor(k);
                    out.shear.0[c0] = -h * s;
                    out.shear.0[c1] = -h * c;
                }
                PairKind::Exponential => {
                    let lam = k.sqrt();
                    let e0 = (-lam * xi).exp();
                    let e1 = (-lam * (1.0 - xi)).exp();
                    out.v.0[c0] = e0;
                    out.theta.0[c0] = -g / lam * e0;
                    out.moment.0[c0] = g * e0;
                    out.v.0[c1] = e1;
                    out.theta.0[c1] = g / lam * e1;
                    out.moment.0[c1] = g * e1;
                    out.track_slope.0[c0] = -lam * e0;
                    out.track_slope.0[c1] = lam * e1;
                    let h = self.wave.shear_factor(k) / lam;
                    out.shear.0[c0] = h * e0;
                    out.shear.0[c1] = -h * e1;
                }
            }
        }
        out
    }

    /// Values at both ends, `(values(0), values(1))`, with one transcendental call per pair.
    pub fn end_values(&self) -> (BasisValues, BasisValues) {
        let (a, b, _) = self.end_values_and_integral();
        (a, b)
    }

    /// [`Self::end_values`] and [`Self::integral`] together.
    pub fn end_values_and_integral(&self) -> (BasisValues, BasisValues, BasisRow) {
        let (mut a, mut b) = (BasisValues::default(), BasisValues::default());
        let mut integral = BasisRow::default();
        for j in 0..2 {
            let k = self.wave.kappa[j];
            let g = self.slope[j];
            let (p, q) = (2 * j, 2 * j + 1);
            match self.kinds[j] {
                PairKind::Entire => {
                    let (c, s) = c_and_s(k);
                    integral.0[p] = s;
                    // C(1) - 1 cancels for small kappa: use the stable form there.
                    integral.0[q] = if k.abs() < 0.25 {
                        k * c_minus_one_over_kappa(k, 1.0)
                    } else {
                        c - 1.0
                    };
                    let h = self.wave.shear_factor(k);
                    a.v.0[p] = 1.0;
                    a.theta.0[q] = g;
                    a.moment.0[p] = g;
                    a.track_slope.0[q] = k;
                    a.shear.0[q] = -h;
                    b.v.0[p] = c;
                    b.theta.0[p] = g * s;
                    b.moment.0[p] = g * c;
                    b.v.0[q] = k * s;
                    b.theta.0[q] = g * c;
                    b.moment.0[q] = g * k * s;
                    b.track_slope.0[p] = k * s;
                    b.track_slope.0[q] = k * c;
                    b.shear.0[p] = -h * s;
                    b.shear.0[q] = -h * c;
                }
                PairKind::Exponential => {
                    let lam = k.sqrt();
                    let e = (-lam).exp();
                    let ie = (1.0 - e) / lam;
                    integral.0[p] = ie;
                    integral.0[q] = ie;
                    let h = self.wave.shear_factor(k) / lam;
                    for (vals, e0, e1) in [(&mut a, 1.0, e), (&mut b, e, 1.0)] {
                        vals.v.0[p] = e0;
                        vals.theta.0[p] = -g / lam * e0;
                        vals.moment.0[p] = g * e0;
                        vals.v.0[q] = e1;
                        vals.theta.0[q] = g / lam * e1;
                        vals.moment.0[q] = g * e1;
                        vals.track_slope.0[p] = -lam * e0;
                        vals.track_slope.0[q] = lam * e1;
                        vals.shear.0[p] = h * e0;
                        vals.shear.0[q] = -h * e1;
                    }
                }
            }
        }
        (a, b, integral)
    }

    /// Only the deflection row at `xi` (cheaper than [`Self::values`]).
    pub fn deflection_row(&self, xi: f64) -> BasisRow {
        let mut out = BasisRow::default();
        for j in 0..2 {
            let k = self.wave.kappa[j];
            match self.kinds[j] {
                PairKind::Entire => {
                    out.0[2 * j] = c_fn(k, xi);
                    out.0[2 * j + 1] = k * s_fn(k, xi);
                }
                PairKind::Exponential => {
                    let lam = k.sqrt();
                    out.0[2 * j] = (-lam * xi).exp();
                    out.0[2 * j + 1] = (-lam * (1.0 - xi)).exp();
                }
            }
        }
        out
    }

    /// `int_0^1 V dxi` per unit coefficient.
    pub fn integral(&self) -> BasisRow {
        let mut out = BasisRow::default();
        for j in 0..2 {
            let k = self.wave.kappa[j];
            match self.kinds[j] {
                PairKind::Entire => {
                    out.0[2 * j] = s_fn(k, 1.0);
                    out.0[2 * j + 1] = k * c_minus_one_over_kappa(k, 1.0);
                }
                PairKind::Exponential => {
                    let lam = k.sqrt();
                    let e = -(-lam).exp_m1() / lam;
                    out.0[2 * j] = e;
                    out.0[2 * j + 1] = e;
                }
            }
        }
        out
    }

    /// Terms of `V(xi)` for the closed-form Duhamel integrals: the deflection of this basis with
    /// coefficients `a` plus a constant, as a sum of simple functions.
    pub fn deflection_terms(&self, a: &[f64; 4], constant: f64) -> Vec<ShapeTerm> {
        let mut terms = vec![ShapeTerm::Constant(constant)];
        for j in 0..2 {
            let k = self.wave.kappa[j];
            let (p, q) = (a[2 * j], a[2 * j + 1]);
            match self.kinds[j] {
                PairKind::Entire => terms.push(ShapeTerm::Entire {
                    kappa: k,
                    c: p,
                    s: q * k,
                }),
                PairKind::Exponential => terms.push(ShapeTerm::Exponential {
                    lambda: k.sqrt(),
                    left: p,
                    right: q,
                }),
            }
        }
        terms
    }
}

/// `(S(kappa, 1) - 1) / kappa`, computed without cancellation (`1/6` at 0).
fn s_minus_one_over_kappa(kappa: f64) -> f64 {
    if kappa.abs() < 0.05 {
        // sinh(z)/z - 1 = z^2/6 + z^4/120 + z^6/5040 + z^8/362880
        let k = kappa;
        return 1.0 / 6.0 + k / 120.0 + k * k / 5040.0 + k * k * k / 362_880.0;
    }
    (s_fn(kappa, 1.0) - 1.0) / kappa
}

impl SpanBasis {
    /// Coefficients on the four primitive functions (per pair: `C, S` or `E_l, E_r`) of the
    /// deflection `V` and of the dimensionless slope `L Theta` of a combination `a` of the basis.
    pub fn primitive_coefficients(&self, a: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
        let (mut v, mut t) = ([0.0; 4], [0.0; 4]);
        for j in 0..2 {
            let (p, q) = (2 * j, 2 * j + 1);
            let (k, g) = (self.wave.kappa[j], self.slope[j]);
            match self.kinds[j] {
                PairKind::Entire => {
                    v[p] = a[p];
                    v[q] = k * a[q];
                    t[q] = g * a[p];
                    t[p] = g * a[q];
                }
                PairKind::Exponential => {
                    let lam = k.sqrt();
                    v[p] = a[p];
                    v[q] = a[q];
                    t[p] = -g / lam * a[p];
                    t[q] = g / lam * a[q];
                }
            }
        }
        (v, t)
    }

    /// Values and `xi`-derivatives of the primitives at `xi = 0` and `1`: `[(f(0), f'(0), f(1), f'(1))]`.
    fn primitive_ends(&self) -> [[f64; 4]; 4] {
        let mut out = [[0.0; 4]; 4];
        for j in 0..2 {
            let k = self.wave.kappa[j];
            match self.kinds[j] {
                PairKind::Entire => {
                    let (c1, s1) = (c_fn(k, 1.0), s_fn(k, 1.0));
                    out[2 * j] = [1.0, 0.0, c1, k * s1];
                    out[2 * j + 1] = [0.0, 1.0, s1, c1];
                }
                PairKind::Exponential => {
                    let lam = k.sqrt();
                    let e = (-lam).exp();
                    out[2 * j] = [1.0, -lam, e, -lam * e];
                    out[2 * j + 1] = [e, lam * e, 1.0, lam];
                }
            }
        }
        out
    }

    /// `int_0^1 p_i p_k dxi` of the primitives, in closed form: within a pair by the explicit
    /// integrals, across the pairs by the Wronskian identity
    /// `(kappa_f - kappa_g) int f g = [f' g - f g']_0^1`.
    pub fn primitive_gram(&self) -> [[f64; 4]; 4] {
        let mut g = [[0.0; 4]; 4];
        for j in 0..2 {
            let k = self.wave.kappa[j];
            let (p, q) = (2 * j, 2 * j + 1);
            match self.kinds[j] {
                PairKind::Entire => {
                    g[p][p] = 0.5 * (1.0 + s_fn(4.0 * k, 1.0));
                    g[p][q] = c_minus_one_over_kappa(4.0 * k, 1.0);
                    g[q][q] = 2.0 * s_minus_one_over_kappa(4.0 * k);
                }
                PairKind::Exponential => {
                    let lam = k.sqrt();
                    g[p][p] = -(-2.0 * lam).exp_m1() / (2.0 * lam);
                    g[q][q] = g[p][p];
                    g[p][q] = (-lam).exp();
                }
            }
            g[q][p] = g[p][q];
        }
        let ends = self.primitive_ends();
        let dk = self.wave.kappa[0] - self.wave.kappa[1];
        for f in 0..2 {
            for h in 2..4 {
                let (a, b) = (ends[f], ends[h]);
                let w = (a[3] * b[2] - a[2] * b[3]) - (a[1] * b[0] - a[0] * b[1]);
                g[f][h] = w / dk;
                g[h][f] = g[f][h];
            }
        }
        g
    }

    /// Primitive coefficients of `f(1 - xi)` given those of `f(xi)`: `C(1 - xi) = C(1) C(xi) -
    /// kappa S(1) S(xi)`, `S(1 - xi) = S(1) C(xi) - C(1) S(xi)`, and the exponentials swap.
    pub fn mirror_primitives(&self, f: [f64; 4]) -> [f64; 4] {
        let mut out = [0.0; 4];
        for j in 0..2 {
            let (p, q) = (2 * j, 2 * j + 1);
            let k = self.wave.kappa[j];
            match self.kinds[j] {
                PairKind::Entire => {
                    let (c1, s1) = (c_fn(k, 1.0), s_fn(k, 1.0));
                    out[p] = f[p] * c1 + f[q] * s1;
                    out[q] = -f[p] * k * s1 - f[q] * c1;
                }
                PairKind::Exponential => {
                    out[p] = f[q];
                    out[q] = f[p];
                }
            }
        }
        out
    }

    /// `int_0^1 p_i dxi` of the primitives.
    pub fn primitive_integrals(&self) -> [f64; 4] {
        let mut out = [0.0; 4];
        for j in 0..2 {
            let k = self.wave.kappa[j];
            match self.kinds[j] {
                PairKind::Entire => {
                    out[2 * j] = s_fn(k, 1.0);
                    out[2 * j + 1] = c_minus_one_over_kappa(k, 1.0);
                }
                PairKind::Exponential => {
                    let lam = k.sqrt();
                    let e = -(-lam).exp_m1() / lam;
                    out[2 * j] = e;
                    out[2 * j + 1] = e;
                }
            }
        }
        out
    }
}

/// One term of a mode's deflection on a span, `xi = x / L` in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShapeTerm {
    /// A constant (the particular solution `g H_p / (omega^2 H_w)`).
    Constant(f64),
    /// `c C(kappa, xi) + s S(kappa, xi)` (cosh/sinh, or cos/sin for negative kappa).
    Entire {
        /// `kappa = lambda^2`.
        kappa: f64,
        /// Coefficient of `C`.
        c: f64,
        /// Coefficient of `S`.
        s: f64,
    },
    /// `left exp(-lambda xi) + right exp(-lambda (1 - xi))`.
    Exponential {
        /// `lambda > 1`.
        lambda: f64,
        /// Coefficient of the term decaying from the left end.
        left: f64,
        /// Coefficient of the term decaying from the right end.
        right: f64,
    },
}

impl ShapeTerm {
    /// Value at `xi`.
    pub fn value(&self, xi: f64) -> f64 {
        match *self {
            ShapeTerm::Constant(c) => c,
            ShapeTerm::Entire { kappa, c, s } => c * c_fn(kappa, xi) + s * s_fn(kappa, xi),
            ShapeTerm::Exponential {
                lambda,
                left,
                right,
            } => left * (-lambda * xi).exp() + right * (-lambda * (1.0 - xi)).exp(),
        }
    }

    /// Second derivative with respect to `xi`.
    pub fn second_derivative(&self, xi: f64) -> f64 {
        match *self {
            ShapeTerm::Constant(_) => 0.0,
            ShapeTerm::Entire { kappa, c, s } => {
                kappa * (c * c_fn(kappa, xi) + s * s_fn(kappa, xi))
            }
            ShapeTerm::Exponential { lambda, .. } => lambda * lambda * self.value(xi),
        }
    }

    /// Scales the term.
    pub fn scaled(&self, f: f64) -> ShapeTerm {
        match *self {
            ShapeTerm::Constant(c) => ShapeTerm::Constant(c * f),
            ShapeTerm::Entire { kappa, c, s } => ShapeTerm::Entire {
                kappa,
                c: c * f,
                s: s * f,
            },
            ShapeTerm::Exponential {
                lambda,
                left,
                right,
            } => ShapeTerm::Exponential {
                lambda,
                left: left * f,
                right: right * f,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn span() -> Span {
        Span {
            length: 770.0,
            dead_load: 20.31,
            youngs_modulus: 2.1e7,
            shear_modulus: 8.1e6,
            moment_of_inertia: 4.904,
            area: 0.0827121,
            shear_coefficient: 0.518519,
        }
    }

    #[test]
    fn roots_satisfy_their_characteristic_equations() {
        for model in [GirderModel::Paper, GirderModel::Exact] {
            let th = Theory {
                shear_deformation: true,
                rotary_inertia: true,
                model,
            };
            for omega in [0.1, 1.0, 10.0, 52.0, 53.0, 54.0, 200.0] {
                let w = WaveParameters::new(&span(), 9.81, 19806.0, &th, omega);
                let cs = w.c2 * w.s2;
                for k in w.kappa {
                    let res = match model {
                        GirderModel::Paper => {
                            k * k + (w.b2 * (w.r2 + w.s2) - w.c2) * k
                                - w.b2 * (1.0 - w.b2 * w.r2 * w.s2)
                        }
                        GirderModel::Exact => {
                            (1.0 + cs) * k * k + (w.b2 * w.s2 - w.c2 + w.b2 * w.r2 * (1.0 + cs)) * k
                                - w.b2 * (1.0 - w.b2 * w.r2 * w.s2)
                        }
                    };
                    let scale = (k * k).max(w.b2).max(w.c2 * k.abs()).max(1.0);
                    assert!(res.abs() < 1e-12 * scale, "{model:?} {omega} {k} {res}");
                }
            }
        }
    }

    #[test]
    fn basis_satisfies_the_slope_relation() {
        // Theta' = (1 + c^2 s^2) V'' + (b^2 s^2 / L^2) V, checked by finite differences in xi.
        let th = Theory::default();
        for omega in [0.5, 5.0, 53.1, 80.0] {
            let b = SpanBasis::new(&span(), 9.81, 19806.0, &th, omega);
            let h = 1e-4;
            for xi in [0.2, 0.5, 0.8] {
                let v0 = b.values(xi);
                let vp = b.values(xi + h);
                let vm = b.values(xi - h);
                for k in 0..4 {
                    let vpp = (vp.v.0[k] - 2.0 * v0.v.0[k] + vm.v.0[k]) / (h * h);
                    let rhs =
                        (1.0 + b.wave.c2 * b.wave.s2) * vpp + b.wave.b2 * b.wave.s2 * v0.v.0[k];
                    let dtheta = (vp.theta.0[k] - vm.theta.0[k]) / (2.0 * h);
                    // The two terms of the relation nearly cancel in the third regime: scale by each.
                    let scale = vpp
                        .abs()
                        .max(b.wave.b2 * b.wave.s2 * v0.v.0[k].abs())
                        .max(1e-12);
                    assert!((dtheta - rhs).abs() < 1e-4 * scale, "{omega} {xi} {k}");
                    assert!((v0.moment.0[k] - dtheta).abs() < 1e-4 * scale);
                }
            }
        }
    }

    #[test]
    fn end_values_match_values() {
        for omega in [0.3, 5.0, 53.1, 80.0] {
            let b = SpanBasis::new(&span(), 9.81, 19806.0, &Theory::default(), omega);
            let (a, e) = b.end_values();
            let (_, _, integral) = b.end_values_and_integral();
            for k in 0..4 {
                let slow = b.integral().0[k];
                assert!(
                    (integral.0[k] - slow).abs() <= 1e-13 * slow.abs().max(1.0),
                    "{omega} integral {k}"
                );
            }
            for (fast, slow) in [(a, b.values(0.0)), (e, b.values(1.0))] {
                for k in 0..4 {
                    for (x, y) in [
                        (fast.v, slow.v),
                        (fast.theta, slow.theta),
                        (fast.moment, slow.moment),
                    ] {
                        assert!(
                            (x.0[k] - y.0[k]).abs() <= 1e-13 * y.0[k].abs().max(1.0),
                            "{omega} {k}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn entire_functions_are_continuous_through_zero() {
        for t in [0.3, 1.0] {
            let a = s_fn(1e-12, t);
            let b = s_fn(-1e-12, t);
            assert!((a - t).abs() < 1e-12 && (b - t).abs() < 1e-12);
            let k = 1e-7;
            assert!((s_fn(k, t) - (k.sqrt() * t).sinh() / k.sqrt()).abs() < 1e-14);
            assert!(
                (c_minus_one_over_kappa(0.5, t) - ((0.5f64.sqrt() * t).cosh() - 1.0) / 0.5).abs()
                    < 1e-14
            );
            assert!(
                (c_minus_one_over_kappa(-2.0, t) - ((2f64.sqrt() * t).cos() - 1.0) / -2.0).abs()
                    < 1e-14
            );
        }
    }
}
