//! The exact static response of the bridge to a point load, independent of the modes, with no
//! modal truncation: the influence lines of deflection (Maxwell), of the cable forces and of
//! the girder's moment, shear, slope and rotation at any section ([`SectionInfluence`]).
//!
//! Flexibility method. Each span is simply supported and carries, in closed form,
//! * the point load (if on it),
//! * its end moments `X_j` at the supports that hold one (interior supports the girder is
//!   continuous over, clamped ends; unknowns),
//! * the cable's uniform uplift `-(w_i / H_w) H_p,c` (suspended spans only; unknown cable
//!   forces `H_p,c`),
//! * the rigid-body motion of its ends `d_j` where they stand on elastic bearings (unknowns),
//!
//! under the static girder equation with the cable tension `H_w` (0 in an unsuspended span: a
//! plain Timoshenko or Bernoulli-Euler beam),
//!
//! `eps M'' - (H_w / E I) M = q`,   `eta'' = M / (E I eps) - (phi_s / eps) q`,
//!
//! with `M = E I Theta'` (the paper's sign), `phi_s = 1 / (k A G)` the shear flexibility and
//! `eps = 1 + H_w phi_s = 1 + c^2 s^2`. In the exact model (Theta eliminated exactly from the
//! static Eqs. 11-12) both are as written; under the paper's model (Eq. 16 as printed) the
//! static limit `omega -> 0` of Eq. (13) is the Bernoulli-Euler girder with tension: `phi_s = 0`,
//! `eps = 1` (see the paper notes), except where the span feels no tension (no cable, or an
//! unsuspended span), where both models coincide and the Timoshenko shear flexibility stays.
//! The fields are `sinh`/`cosh` of `K x`, `K^2 = H_w / (E I eps)`, evaluated through series
//! below `K L = 1` and exponentially scaled above, so neither a vanishing nor a large `K L`
//! loses accuracy. Compatibility (see [`layout`]): the bending slope `Theta` is continuous at
//! each interior support the girder is continuous over and 0 at a clamped end; the cable
//! equations (6)-(9) read `F h = sum_i (w_i / H_w) int eta_i dx` with `F =
//! bridge.cable_flexibility()` (a free segment or a backstay: its flexibility only); an elastic
//! bearing deflects by its reaction over its stiffness.

use super::quadrature;
use super::response::MeasuringPoint;
use crate::model::{Bridge, GirderModel, Theory};
use layout::Layout;
use nalgebra::{DMatrix, DVector};

mod layout;
mod lines;
pub use lines::SectionLines;

/// Why a static solution failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticsError {
    /// The load or point is off the bridge.
    #[error("position off the bridge: span {span}, x = {x}")]
    OffBridge {
        /// Span index (0-based).
        span: usize,
        /// Position.
        x: f64,
    },
    /// The compatibility system is singular (a mechanism).
    #[error("the compatibility system is singular")]
    Singular,
}

/// The static deflection of the whole bridge under a point load.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticSolution {
    /// Load position: span index and x.
    pub load: MeasuringPoint,
    /// Load magnitude.
    pub force: f64,
    /// Moments `E I Theta'` (hogging positive) at the supports that hold one, in the order of
    /// [`Bridge::moment_supports`] (today's continuous girder: the towers `1..n`; empty for
    /// hinged spans on pinned ends).
    pub support_moments: Vec<f64>,
    /// Additional cable forces `H_p` per cable unknown.
    pub cable_forces: Vec<f64>,
    /// Downward deflections of the elastic bearings, in the order of
    /// [`Bridge::elastic_supports`].
    pub support_deflections: Vec<f64>,
}

impl StaticSolution {
    /// Every redundant in the order of [`Layout`].
    fn unknowns(&self) -> Vec<f64> {
        let mut u = self.support_moments.clone();
        u.extend_from_slice(&self.cable_forces);
        u.extend_from_slice(&self.support_deflections);
        u
    }

    /// Static deflection (positive downward) at `x` of span `span`.
    pub fn deflection(&self, bridge: &Bridge, theory: &Theory, span: usize, x: f64) -> f64 {
        self.quantity(bridge, theory, GirderQuantity::Deflection, span, x)
    }

    /// A girder quantity (deflection positive downward, sagging moment `-E I Theta'`, shear
    /// `k A G (eta' - Theta)`) at `x` of span `span`.
    pub fn quantity(
        &self,
        bridge: &Bridge,
        theory: &Theory,
        q: GirderQuantity,
        span: usize,
        x: f64,
    ) -> f64 {
        let st = SpanStatic::new(bridge, theory, span);
        let layout = Layout::new(bridge);
        loads_on_span(
            bridge,
            &layout,
            span,
            &self.load,
            self.force,
            &self.unknowns(),
        )
        .iter()
        .map(|(piece, c)| c * st.quantity(q, *piece, x))
        .sum()
    }
}

/// A static quantity of the girder at a section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GirderQuantity {
    /// Deflection `eta`, positive downward.
    Deflection,
    /// Bending moment `M = -E I Theta'`, sagging positive.
    Moment,
    /// Shear force `Q = k A G (eta' - Theta)` (Eq. 11), `dM/dx` in the static case.
    Shear,
    /// The track's slope `eta'` (EN 1990 A2.4.4.2.3 limits its rotation at the supports).
    Slope,
    /// The bending rotation `Theta` (`eta'` less the shear strain).
    Rotation,
}

/// The exact influence line of a girder quantity at a section (no modal truncation): the
/// compatibility system of [`point_load`] inverted once; a unit load at `a` of span `s` enters
/// it through the span's end slopes (moment supports), its cable equation's `int eta dx` (by
/// Maxwell, the span's deflection at `a` under a uniform unit load) and its end reactions
/// (elastic bearings), which give the redundants `X(a) = -A^-1 r(a)`; the quantity at the
/// section is then the sum of its pieces there (the load itself when on the section's span,
/// the end moments, the cable's uplift, the bearings' motion). The deflection's line is also
/// [`InfluenceLine`] (by Maxwell, another route).
#[derive(Debug, Clone)]
pub struct SectionInfluence {
    redundancy: Redundancy,
    section: MeasuringPoint,
    quantity: GirderQuantity,
}

impl SectionInfluence {
    /// The line of `quantity` at `section` (0-based span, `0 <= x <= L`).
    pub fn new(
        bridge: &Bridge,
        theory: &Theory,
        section: MeasuringPoint,
        quantity: GirderQuantity,
    ) -> Result<Self, StaticsError> {
        check_section(bridge, section)?;
        Ok(SectionInfluence {
            redundancy: Redundancy::new(bridge, theory)?,
            section,
            quantity,
        })
    }

    /// The quantity at the section per unit load (downward) at `x` of span `span`.
    pub fn value(&self, span: usize, x: f64) -> f64 {
        // A point load's own piece is the same closed form as its limit from the right.
        self.limit(span, x, false)
    }

    /// [`SectionInfluence::value`] with the load approaching `x` of span `span` from the left
    /// (`load_left`) or the right: the one-sided limits where the line jumps (the load at the
    /// section itself: the shear, and with shear deformation the slope and rotation); `value`
    /// is the limit from the right.
    pub fn limit(&self, span: usize, x: f64, load_left: bool) -> f64 {
        let r = &self.redundancy;
        let x = x.clamp(0.0, r.statics[span].l);
        let mut u = Redundants::zeros(r.unknowns());
        r.unit_load(span, x, u.as_mut());
        let load = MeasuringPoint { span, x };
        let s = self.section.span;
        let here = &r.statics[s];
        loads_on_span(&r.bridge, &r.layout, s, &load, 1.0, u.as_mut())
            .iter()
            .map(|(p, c)| {
                c * match *p {
                    Piece::Point(a) => {
                        here.point_limit(self.quantity, a, self.section.x, load_left)
                    }
                    p => here.quantity(self.quantity, p, self.section.x),
                }
            })
            .sum()
    }
}

/// A section on the bridge: a span that exists and `0 <= x <= L`.
fn check_section(bridge: &Bridge, p: MeasuringPoint) -> Result<(), StaticsError> {
    let ok = p.span < bridge.spans().len()
        && p.x.is_finite()
        && p.x >= 0.0
        && p.x <= bridge.spans()[p.span].length;
    if ok {
        Ok(())
    } else {
        Err(StaticsError::OffBridge {
            span: p.span,
            x: p.x,
        })
    }
}

/// The compatibility system of a bridge inverted once, shared by the influence lines at
/// sections ([`SectionInfluence`], [`SectionLines`]) and of the cable forces
/// ([`CableInfluence`]): the simply supported pieces of every span and `A^-1`, which give the
/// redundants (support moments, cable forces, bearing deflections: [`Layout`]) of a unit load
/// anywhere.
#[derive(Debug, Clone)]
struct Redundancy {
    bridge: Bridge,
    statics: Vec<SpanStatic>,
    layout: Layout,
    /// The inverse compatibility matrix (`A^-1`, `nu^2`).
    inv: DMatrix<f64>,
}

impl Redundancy {
    fn new(bridge: &Bridge, theory: &Theory) -> Result<Self, StaticsError> {
        let n = bridge.spans().len();
        let layout = Layout::new(bridge);
        let statics: Vec<SpanStatic> = (0..n).map(|i| SpanStatic::new(bridge, theory, i)).collect();
        let inv = compatibility_inverse(bridge, &layout, &statics)?;
        Ok(Redundancy {
            bridge: bridge.clone(),
            statics,
            layout,
            inv,
        })
    }

    /// Every redundant: support moments, cable forces, bearing deflections.
    fn unknowns(&self) -> usize {
        self.inv.nrows()
    }

    /// The redundant `i` of a unit load at `x` (within the span) of span `span`:
    /// `X_i(a) = -sum_j A^-1_ij r_j(a)` over the few residuals `r` of the load alone
    /// ([`load_residuals`]).
    fn unit_load_of(&self, i: usize, span: usize, x: f64) -> f64 {
        let r = load_residuals(&self.bridge, &self.layout, &self.statics[span], span, x);
        -r.iter()
            .flatten()
            .map(|&(j, v)| self.inv[(i, j)] * v)
            .sum::<f64>()
    }

    /// The redundants `X(a) = -A^-1 r(a)` of a unit load at `x` (within the span) of span
    /// `span` into `u` (one per unknown).
    fn unit_load(&self, span: usize, x: f64, u: &mut [f64]) {
        let r = load_residuals(&self.bridge, &self.layout, &self.statics[span], span, x);
        for (i, ui) in u.iter_mut().enumerate() {
            *ui = -r
                .iter()
                .flatten()
                .map(|&(j, v)| self.inv[(i, j)] * v)
                .sum::<f64>();
        }
    }
}

/// The residuals of a unit point load alone at `x` of span `span`, `(row, value)` in ascending
/// rows (at most five: the moment rows of the span's two ends, its cable equation, the bearing
/// rows of its two ends): `-Theta(0)` and `Theta(L)` of the load, `-(w / H_w) int eta dx`,
/// which by Maxwell is the span's deflection at `x` under a uniform unit load, and the end
/// reactions over the bearings' stiffness.
fn load_residuals(
    bridge: &Bridge,
    layout: &Layout,
    st: &SpanStatic,
    span: usize,
    x: f64,
) -> [Option<(usize, f64)>; 5] {
    let piece = Piece::Point(x);
    let (t0, t1) = if layout.moment[span].is_some() || layout.moment[span + 1].is_some() {
        st.theta_ends(piece)
    } else {
        (0.0, 0.0)
    };
    let (r0, r1) = if layout.spring[span].is_some() || layout.spring[span + 1].is_some() {
        st.reactions(piece)
    } else {
        (0.0, 0.0)
    };
    let cable = bridge.cable_unknown_of_span(span).map(|c| {
        let w = bridge.spans()[span].dead_load / bridge.span_cable_tension(span);
        (layout.nx + c, -(w * st.deflection(Piece::Uniform, x)))
    });
    [
        layout.moment[span].map(|m| (m, -t0)),
        layout.moment[span + 1].map(|m| (m, t1)),
        cable,
        layout.spring[span].map(|(d, f)| (d, f * r0)),
        layout.spring[span + 1].map(|(d, f)| (d, f * r1)),
    ]
}

/// Redundants of one load position: on the stack for the usual few (a 100-span bridge has
/// up to 199).
pub(super) enum Redundants {
    Few([f64; 16], usize),
    Many(Vec<f64>),
}

impl Redundants {
    pub(super) fn zeros(n: usize) -> Self {
        if n <= 16 {
            Redundants::Few([0.0; 16], n)
        } else {
            Redundants::Many(vec![0.0; n])
        }
    }

    pub(super) fn as_mut(&mut self) -> &mut [f64] {
        match self {
            Redundants::Few(a, n) => &mut a[..*n],
            Redundants::Many(v) => v,
        }
    }
}

/// The compatibility matrix `A` (column `k`: the residuals of unknown `k` alone), each row
/// scaled to a largest entry of 1, and the scales.
fn compatibility_matrix(
    bridge: &Bridge,
    layout: &Layout,
    statics: &[SpanStatic],
) -> (DMatrix<f64>, Vec<f64>) {
    let nu = layout.unknowns();
    let here = MeasuringPoint { span: 0, x: 0.0 };
    let mut a = DMatrix::<f64>::zeros(nu, nu);
    for k in 0..nu {
        let mut e = vec![0.0; nu];
        e[k] = 1.0;
        for (r, v) in residual(bridge, layout, statics, &here, 0.0, &e)
            .iter()
            .enumerate()
        {
            a[(r, k)] = *v;
        }
    }
    let scale: Vec<f64> = (0..nu)
        .map(|r| {
            let s = a.row(r).amax();
            if s > 0.0 { 1.0 / s } else { 1.0 }
        })
        .collect();
    for (r, s) in scale.iter().enumerate() {
        a.row_mut(r).scale_mut(*s);
    }
    (a, scale)
}

/// `A^-1` of the compatibility system (rows scaled to a largest entry of 1 before inverting,
/// as in [`point_load`]: `A^-1 = (D A)^-1 D`); empty without unknowns.
fn compatibility_inverse(
    bridge: &Bridge,
    layout: &Layout,
    statics: &[SpanStatic],
) -> Result<DMatrix<f64>, StaticsError> {
    let (a, scale) = compatibility_matrix(bridge, layout, statics);
    let mut inv = if a.nrows() == 0 {
        a
    } else {
        a.try_inverse().ok_or(StaticsError::Singular)?
    };
    for (c, s) in scale.iter().enumerate() {
        inv.column_mut(c).scale_mut(*s);
    }
    if !inv.iter().all(|v| v.is_finite()) {
        return Err(StaticsError::Singular);
    }
    Ok(inv)
}

/// The static parameters of one span (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
struct SpanStatic {
    l: f64,
    ei: f64,
    eps: f64,
    phi: f64,
    k: f64,
}

/// A unit loading of a simply supported span.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Piece {
    /// Unit point load at `a`.
    Point(f64),
    /// Unit end moment at the left end.
    Left,
    /// Unit end moment at the right end.
    Right,
    /// Unit uniform load (downward).
    Uniform,
    /// Unit downward displacement of the left end (an elastic bearing): the rigid-body
    /// `1 - x / L`, no moment, no shear.
    SettleLeft,
    /// Unit downward displacement of the right end: `x / L`.
    SettleRight,
}

/// `sum_j K^(2j) u^(p+2j) / (p+2j)!`: the entire functions behind `sinh`, `cosh` at small `K u`.
fn series(k: f64, u: f64, p: usize) -> f64 {
    let k2u2 = k * k * u * u;
    let mut fact = 1.0;
    for i in 1..=p {
        fact *= i as f64;
    }
    let mut term = u.powi(p as i32) / fact;
    let mut sum = term;
    let mut n = p;
    for _ in 0..40 {
        term *= k2u2 / (((n + 1) * (n + 2)) as f64);
        n += 2;
        sum += term;
        if term.abs() <= 1e-18 * sum.abs() {
            break;
        }
    }
    sum
}

/// `sinh(K a) / sinh(K b)` for `0 <= a <= b`, without overflow, and through the series below
/// `K b = 1` (`a / b` at `K = 0`, where the quotient of `sinh` would be `0 / 0`).
fn sinh_ratio(k: f64, a: f64, b: f64) -> f64 {
    if k * b <= 1.0 {
        series(k, a, 1) / series(k, b, 1)
    } else if k * b < 30.0 {
        (k * a).sinh() / (k * b).sinh()
    } else {
        (k * (a - b)).exp() * (-(-2.0 * k * a).exp_m1()) / (-(-2.0 * k * b).exp_m1())
    }
}

impl SpanStatic {
    fn new(bridge: &Bridge, theory: &Theory, i: usize) -> Self {
        let s = &bridge.spans()[i];
        // An unsuspended span feels no tension (neither the hangers' nor the H_w term).
        let hw = bridge.span_cable_tension(i);
        let ei = s.bending_stiffness();
        let shear = if theory.shear_deformation {
            1.0 / s.shear_stiffness()
        } else {
            0.0
        };
        // Paper model under tension: Eq. (13) at omega = 0, Bernoulli-Euler with tension.
        let phi = match theory.model {
            GirderModel::Exact => shear,
            GirderModel::Paper => {
                if hw > 0.0 {
                    0.0
                } else {
                    shear
                }
            }
        };
        let eps = 1.0 + hw * phi;
        SpanStatic {
            l: s.length,
            ei,
            eps,
            phi,
            k: (hw / (ei * eps)).sqrt(),
        }
    }

    fn small(&self) -> bool {
        self.k * self.l <= 1.0
    }
    fn sh(&self, u: f64) -> f64 {
        series(self.k, u, 1)
    }
    fn shm(&self, u: f64) -> f64 {
        series(self.k, u, 3)
    }
    fn chm(&self, u: f64) -> f64 {
        series(self.k, u, 2)
    }
    fn chmm(&self, u: f64) -> f64 {
        series(self.k, u, 4)
    }

    /// `K / sinh(K L)` and `K / tanh(K L)` (both `1 / L` at `K = 0`).
    fn end_factors(&self) -> (f64, f64) {
        let (k, l) = (self.k, self.l);
        if self.small() {
            let s = self.sh(l);
            (1.0 / s, (1.0 + k * k * self.chm(l)) / s)
        } else {
            (k / (k * l).sinh(), k / (k * l).tanh())
        }
    }

    /// `D(x, a) = (g0 - gK) / K^2`: the bending deflection (times `eps^2 E I`) of a unit point load.
    fn d_point(&self, x: f64, a: f64) -> f64 {
        let (k, l) = (self.k, self.l);
        let (xl, beta) = if x <= a { (x, l - a) } else { (a, l - x) };
        if self.small() {
            (xl * beta * self.shm(l)
                - l * xl * self.shm(beta)
                - l * beta * self.shm(xl)
                - l * k * k * self.shm(xl) * self.shm(beta))
                / (l * self.sh(l))
        } else {
            let g0 = xl * beta / l;
            let gk = if k * l < 30.0 {
                (k * xl).sinh() * (k * beta).sinh() / (k * (k * l).sinh())
            } else {
                (k * (xl + beta - l)).exp()
                    * (-(-2.0 * k * xl).exp_m1())
                    * (-(-2.0 * k * beta).exp_m1())
                    / (2.0 * k * (-(-2.0 * k * l).exp_m1()))
            };
            (g0 - gk) / (k * k)
        }
    }

    /// `D'(0, a)`.
    fn d_point_slope0(&self, a: f64) -> f64 {
        let (k, l) = (self.k, self.l);
        if self.small() {
            ((l - a) * self.shm(l) - l * self.shm(l - a)) / (l * self.sh(l))
        } else {
            ((l - a) / l - sinh_ratio(k, l - a, l)) / (k * k)
        }
    }

    /// `E(x)`: bending deflection (times `eps E I`) of a unit right end moment.
    fn e_moment(&self, x: f64) -> f64 {
        let (k, l) = (self.k, self.l);
        if self.small() {
            (l * self.shm(x) - x * self.shm(l)) / (l * self.sh(l))
        } else {
            (sinh_ratio(k, x, l) - x / l) / (k * k)
        }
    }

    /// `E'(0)`, `E'(L)`.
    fn e_slopes(&self) -> (f64, f64) {
        let (k, l) = (self.k, self.l);
        if self.small() {
            let s = self.sh(l);
            (
                -self.shm(l) / (l * s),
                (l * self.chm(l) - self.shm(l)) / (l * s),
            )
        } else {
            let (f1, f2) = self.end_factors();
            ((f1 - 1.0 / l) / (k * k), (f2 - 1.0 / l) / (k * k))
        }
    }

    /// `W(x)`: bending deflection (times `eps^2 E I`) of a unit uniform load.
    fn w_uniform(&self, x: f64) -> f64 {
        let k = self.k;
        let h = 0.5 * self.l;
        let y = x - h;
        if self.small() {
            (self.chmm(y) - self.chmm(h) + (h * h - y * y) * self.chm(h) / 2.0)
                / (1.0 + k * k * self.chm(h))
        } else {
            let ya = y.abs();
            let cr =
                (k * (ya - h)).exp() * (1.0 + (-2.0 * k * ya).exp()) / (1.0 + (-2.0 * k * h).exp());
            let k2 = k * k;
            (cr - 1.0 + k2 * (h * h - y * y) / 2.0) / (k2 * k2)
        }
    }

    /// `W'(0)`.
    fn w_slope0(&self) -> f64 {
        let k = self.k;
        let h = 0.5 * self.l;
        if self.small() {
            (h * self.chm(h) - self.shm(h)) / (1.0 + k * k * self.chm(h))
        } else {
            (h - (k * h).tanh() / k) / (k * k)
        }
    }

    fn deflection(&self, piece: Piece, x: f64) -> f64 {
        let (l, ei, eps, phi) = (self.l, self.ei, self.eps, self.phi);
        let x = x.clamp(0.0, l);
        match piece {
            Piece::Point(a) => {
                let g0 = if x <= a {
                    x * (l - a) / l
                } else {
                    a * (l - x) / l
                };
                self.d_point(x, a) / (eps * eps * ei) + phi * g0 / eps
            }
            Piece::Right => self.e_moment(x) / (ei * eps),
            Piece::Left => self.e_moment(l - x) / (ei * eps),
            Piece::Uniform => {
                self.w_uniform(x) / (ei * eps * eps) + phi * x * (l - x) / (2.0 * eps)
            }
            Piece::SettleLeft => 1.0 - x / l,
            Piece::SettleRight => x / l,
        }
    }

    /// Bending slopes `Theta = eta' + phi M'` at both ends.
    fn theta_ends(&self, piece: Piece) -> (f64, f64) {
        let (l, ei, eps, phi) = (self.l, self.ei, self.eps, self.phi);
        match piece {
            // For a point load and a uniform load the shear part of eta' and phi M' combine:
            // (L - a)/L - sinh(K (L - a))/sinh(K L) = K^2 D'(0), so Theta = D' / (eps E I).
            Piece::Point(a) => (
                self.d_point_slope0(a) / (eps * ei),
                -self.d_point_slope0(l - a) / (eps * ei),
            ),
            Piece::Right => {
                let (e0, el) = self.e_slopes();
                let (f1, f2) = self.end_factors();
                (e0 / (ei * eps) + phi * f1, el / (ei * eps) + phi * f2)
            }
            Piece::Left => {
                let (e0, el) = self.e_slopes();
                let (f1, f2) = self.end_factors();
                (-el / (ei * eps) - phi * f2, -e0 / (ei * eps) - phi * f1)
            }
            Piece::Uniform => {
                let t = self.w_slope0() / (eps * ei);
                (t, -t)
            }
            // A rigid-body rotation: no shear strain, Theta = eta'.
            Piece::SettleLeft => (-1.0 / l, -1.0 / l),
            Piece::SettleRight => (1.0 / l, 1.0 / l),
        }
    }

    /// `H_w` of the span (from `K^2 = H_w / (E I eps)`; 0 in an unsuspended span).
    fn tension(&self) -> f64 {
        self.k * self.k * self.ei * self.eps
    }

    /// The upward reactions at both ends: the vertical force `V = Q + H_w eta'` of Eq. (19b)
    /// (the girder's shear and the dead-load cable tension through the hangers, the energy's
    /// boundary term; the modes engine's bearing rows take the same) at `x = 0` and minus it at
    /// `x = L`. Since `V' = -q` (Eq. 12, static) `V` is the derivative of `M + H_w eta`, which
    /// vanishes at both ends of every piece but the rigid-body ones, so the reactions are the
    /// simple beam's: `(L - a) / L`, `a / L` of a point load at `a`, `L / 2` of the uniform load,
    /// `+-1 / L` of an end moment; a unit end deflection turns the tensioned span rigidly,
    /// `V = H_w eta' = -+H_w / L`.
    fn reactions(&self, piece: Piece) -> (f64, f64) {
        let l = self.l;
        match piece {
            Piece::Point(a) => {
                let a = a.clamp(0.0, l);
                ((l - a) / l, a / l)
            }
            Piece::Uniform => (0.5 * l, 0.5 * l),
            Piece::Left => (1.0 / l, -1.0 / l),
            Piece::Right => (-1.0 / l, 1.0 / l),
            Piece::SettleLeft => (-self.tension() / l, self.tension() / l),
            Piece::SettleRight => (self.tension() / l, -self.tension() / l),
        }
    }

    /// `int_0^L eta dx` of a piece (Gauss-Legendre, split at a point load's kink).
    fn integral(&self, piece: Piece) -> f64 {
        let l = self.l;
        let panels = (self.k * l / 4.0).ceil().min(2048.0) as usize + 1;
        match piece {
            Piece::Point(a) => {
                let left = if a > 0.0 {
                    a * quadrature::integrate(panels, |t| self.deflection(piece, a * t))
                } else {
                    0.0
                };
                let right = if a < l {
                    (l - a)
                        * quadrature::integrate(panels, |t| self.deflection(piece, a + (l - a) * t))
                } else {
                    0.0
                };
                left + right
            }
            Piece::SettleLeft | Piece::SettleRight => l / 2.0,
            _ => l * quadrature::integrate(panels, |t| self.deflection(piece, l * t)),
        }
    }
}

impl SpanStatic {
    /// `sinh(K u) sinh(K w) / (K sinh(K L))` for `u, w >= 0`, `u + w <= L`: the moment-like
    /// Green's function of `d^2/dx^2 - K^2` (the simple beam's `u w / L` at `K = 0`).
    fn g_k(&self, u: f64, w: f64) -> f64 {
        let (k, l) = (self.k, self.l);
        if self.small() {
            self.sh(u) * self.sh(w) / self.sh(l)
        } else if k * l < 30.0 {
            (k * u).sinh() * (k * w).sinh() / (k * (k * l).sinh())
        } else {
            (k * (u + w - l)).exp() * (-(-2.0 * k * u).exp_m1()) * (-(-2.0 * k * w).exp_m1())
                / (2.0 * k * (-(-2.0 * k * l).exp_m1()))
        }
    }

    /// `cosh(K u) sinh(K w) / sinh(K L)` for `u, w >= 0`, `u + w <= L`: `d g_k / du` (the
    /// simple beam's `w / L` at `K = 0`).
    fn dg_k(&self, u: f64, w: f64) -> f64 {
        let (k, l) = (self.k, self.l);
        if self.small() {
            (k * u).cosh() * self.sh(w) / self.sh(l)
        } else if k * l < 30.0 {
            (k * u).cosh() * (k * w).sinh() / (k * l).sinh()
        } else {
            (k * (u + w - l)).exp() * (1.0 + (-2.0 * k * u).exp()) * (-(-2.0 * k * w).exp_m1())
                / (2.0 * (-(-2.0 * k * l).exp_m1()))
        }
    }

    /// `K cosh(K u) / sinh(K L)` for `0 <= u <= L` (`1 / L` at `K = 0`).
    fn end_shear(&self, u: f64) -> f64 {
        let (k, l) = (self.k, self.l);
        if self.small() {
            (k * u).cosh() / self.sh(l)
        } else if k * l < 30.0 {
            k * (k * u).cosh() / (k * l).sinh()
        } else {
            k * (k * (u - l)).exp() * (1.0 + (-2.0 * k * u).exp()) / (-(-2.0 * k * l).exp_m1())
        }
    }

    /// The sagging bending moment `M = -E I Theta'` of a piece at `x`. Away from a point load
    /// the static girder equation gives `E I Theta' = E I eps eta''` (and under the uniform
    /// load `eps E I eta'' + E I phi q`), so from the deflections above: a point load at `a`
    /// `g_K(x, a) / eps` (the simple beam's `x (L - a) / L` at `K = 0`), an end moment
    /// `-sinh(K x) / sinh(K L)` from the right end, the uniform load
    /// `(1 - cosh(K y) / cosh(K L / 2)) / (K^2 eps)` with `y = x - L / 2` (`L^2 / 8` at
    /// mid-span when `K = 0`).
    fn moment(&self, piece: Piece, x: f64) -> f64 {
        let (l, eps) = (self.l, self.eps);
        let x = x.clamp(0.0, l);
        match piece {
            Piece::Point(a) => {
                let (u, w) = if x <= a { (x, l - a) } else { (a, l - x) };
                self.g_k(u, w) / eps
            }
            Piece::Right => -sinh_ratio(self.k, x, l),
            Piece::Left => -sinh_ratio(self.k, l - x, l),
            Piece::Uniform => {
                let (h, y) = (0.5 * l, x - 0.5 * l);
                // (cosh(K h) - cosh(K y)) / (K^2 cosh(K h)), through the series below K L = 1.
                let v = if self.small() {
                    (self.chm(h) - self.chm(y)) / (1.0 + self.k * self.k * self.chm(h))
                } else {
                    let k = self.k;
                    let ya = y.abs();
                    let cr = (k * (ya - h)).exp() * (1.0 + (-2.0 * k * ya).exp())
                        / (1.0 + (-2.0 * k * h).exp());
                    (1.0 - cr) / (k * k)
                };
                v / eps
            }
            Piece::SettleLeft | Piece::SettleRight => 0.0,
        }
    }

    /// The shear force `Q = k A G (eta' - Theta) = dM/dx` (Eq. 11, static: `E I Theta'' + Q =
    /// 0`) of a piece at `x`, with `M` the sagging moment of [`SpanStatic::moment`]. Under a
    /// point load at `a` it jumps by -1 there: `x = a` takes the value just left of it.
    fn shear(&self, piece: Piece, x: f64) -> f64 {
        let (l, eps) = (self.l, self.eps);
        let x = x.clamp(0.0, l);
        match piece {
            Piece::Point(a) => self.shear_point(a, x, x <= a),
            Piece::Right => -self.end_shear(x),
            Piece::Left => self.end_shear(l - x),
            Piece::Uniform => {
                let (h, y) = (0.5 * l, x - 0.5 * l);
                let k = self.k;
                // -sinh(K y) / (K cosh(K h)).
                let v = if self.small() {
                    -self.sh(y) / (k * h).cosh()
                } else if k * l < 30.0 {
                    -(k * y).sinh() / (k * (k * h).cosh())
                } else {
                    let ya = y.abs();
                    -y.signum() * (k * (ya - h)).exp() * (-(-2.0 * k * ya).exp_m1())
                        / (k * (1.0 + (-2.0 * k * h).exp()))
                };
                v / eps
            }
            Piece::SettleLeft | Piece::SettleRight => 0.0,
        }
    }

    /// The track's slope `eta'` of a piece at `x`: the derivatives of the deflections above
    /// (through the series below `K L = 1`, where the closed forms would cancel). Under a point
    /// load at `a` it is continuous (a kink of `eta`).
    fn slope(&self, piece: Piece, x: f64) -> f64 {
        let (k, l, ei, eps, phi) = (self.k, self.l, self.ei, self.eps, self.phi);
        let x = x.clamp(0.0, l);
        match piece {
            Piece::Point(a) => self.slope_point(a, x, x <= a),
            Piece::Right => self.e_slope(x) / (ei * eps),
            Piece::Left => -self.e_slope(l - x) / (ei * eps),
            Piece::Uniform => {
                let (h, y) = (0.5 * l, x - 0.5 * l);
                let w = if self.small() {
                    (self.shm(y) - y * self.chm(h)) / (1.0 + k * k * self.chm(h))
                } else {
                    let ya = y.abs();
                    // sinh(K y) / (K cosh(K h)), exponentially scaled.
                    let sr = y.signum() * (k * (ya - h)).exp() * (-(-2.0 * k * ya).exp_m1())
                        / (k * (1.0 + (-2.0 * k * h).exp()));
                    (sr - y) / (k * k)
                };
                w / (ei * eps * eps) + phi * (l - 2.0 * x) / (2.0 * eps)
            }
            Piece::SettleLeft => -1.0 / l,
            Piece::SettleRight => 1.0 / l,
        }
    }

    /// The shear at `x` under a unit point load at `a` (see [`SpanStatic::shear`]), on the
    /// side of the load `at_or_left` says: the section at or left of the load (`x <= a`), or
    /// right of it. At `x = a` the two are the one-sided limits of the jump.
    fn shear_point(&self, a: f64, x: f64, at_or_left: bool) -> f64 {
        let (l, eps) = (self.l, self.eps);
        if at_or_left {
            self.dg_k(x, l - a) / eps
        } else {
            -self.dg_k(l - x, a) / eps
        }
    }

    /// The track's slope at `x` under a unit point load at `a` (see [`SpanStatic::slope`]),
    /// on the side of the load `at_or_left` says (as [`SpanStatic::shear_point`]; with shear
    /// deformation the slope jumps at the load by the shear strain).
    fn slope_point(&self, a: f64, x: f64, at_or_left: bool) -> f64 {
        let (k, l, ei, eps, phi) = (self.k, self.l, self.ei, self.eps, self.phi);
        // D' and g0' (the simple beam's slope) on either side of the load.
        let (dd, g0) = if self.small() {
            let den = l * self.sh(l);
            if at_or_left {
                let b = l - a;
                (
                    (b * self.shm(l)
                        - l * self.shm(b)
                        - l * b * self.chm(x)
                        - l * k * k * self.chm(x) * self.shm(b))
                        / den,
                    b / l,
                )
            } else {
                let b = l - x;
                (
                    -(a * self.shm(l)
                        - l * a * self.chm(b)
                        - l * self.shm(a)
                        - l * k * k * self.shm(a) * self.chm(b))
                        / den,
                    -a / l,
                )
            }
        } else if at_or_left {
            let g0 = (l - a) / l;
            ((g0 - self.dg_k(x, l - a)) / (k * k), g0)
        } else {
            let g0 = -a / l;
            ((g0 + self.dg_k(l - x, a)) / (k * k), g0)
        };
        dd / (eps * eps * ei) + phi * g0 / eps
    }

    /// A girder quantity at `x` under a unit point load at `a`, the load approaching `a` from
    /// the left (`load_left`) or the right: [`SpanStatic::quantity`] of [`Piece::Point`] (which
    /// takes the limit from the right), but where the load stands at the section itself and
    /// the quantity jumps there (the shear; with shear deformation the slope and rotation),
    /// approached from the left it is the section's value with the load on its left.
    fn point_limit(&self, q: GirderQuantity, a: f64, x: f64, load_left: bool) -> f64 {
        let x = x.clamp(0.0, self.l);
        let at_or_left = if a == x { !load_left } else { x <= a };
        match q {
            GirderQuantity::Deflection | GirderQuantity::Moment => {
                self.quantity(q, Piece::Point(a), x)
            }
            GirderQuantity::Shear => self.shear_point(a, x, at_or_left),
            GirderQuantity::Slope => self.slope_point(a, x, at_or_left),
            GirderQuantity::Rotation => {
                self.slope_point(a, x, at_or_left) - self.phi * self.shear_point(a, x, at_or_left)
            }
        }
    }

    /// `E'(x)` (see [`SpanStatic::e_moment`]).
    fn e_slope(&self, x: f64) -> f64 {
        let (k, l) = (self.k, self.l);
        if self.small() {
            (l * self.chm(x) - self.shm(l)) / (l * self.sh(l))
        } else {
            (self.end_shear(x) - 1.0 / l) / (k * k)
        }
    }

    /// A girder quantity of a piece at `x`.
    fn quantity(&self, q: GirderQuantity, piece: Piece, x: f64) -> f64 {
        match q {
            GirderQuantity::Deflection => self.deflection(piece, x),
            GirderQuantity::Moment => self.moment(piece, x),
            GirderQuantity::Shear => self.shear(piece, x),
            GirderQuantity::Slope => self.slope(piece, x),
            // Theta = eta' - Q / (k A G) (Eq. 11).
            GirderQuantity::Rotation => self.slope(piece, x) - self.phi * self.shear(piece, x),
        }
    }
}

/// The pieces and their factors on span `i`, for a load and given unknowns `u` (in the order
/// of [`Layout`]).
fn loads_on_span(
    bridge: &Bridge,
    layout: &Layout,
    i: usize,
    load: &MeasuringPoint,
    force: f64,
    u: &[f64],
) -> Vec<(Piece, f64)> {
    let mut out = Vec::with_capacity(6);
    if load.span == i && force != 0.0 {
        out.push((Piece::Point(load.x), force));
    }
    if let Some(m) = layout.moment[i] {
        out.push((Piece::Left, u[m]));
    }
    if let Some(m) = layout.moment[i + 1] {
        out.push((Piece::Right, u[m]));
    }
    if let Some(c) = bridge.cable_unknown_of_span(i) {
        let q = -bridge.spans()[i].dead_load / bridge.span_cable_tension(i) * layout.cables(u)[c];
        out.push((Piece::Uniform, q));
    }
    if let Some((d, _)) = layout.spring[i] {
        out.push((Piece::SettleLeft, u[d]));
    }
    if let Some((d, _)) = layout.spring[i + 1] {
        out.push((Piece::SettleRight, u[d]));
    }
    out
}

/// `sum c f(piece)` over the pieces of one span.
fn sum_pieces(pieces: &[(Piece, f64)], f: impl Fn(Piece) -> f64) -> f64 {
    pieces.iter().map(|(p, c)| c * f(*p)).sum()
}

/// Residuals of the compatibility equations (see [`layout`]: the bending slope's jump at each
/// moment support, the cable equations, the bearings' law) for the load `lf` at `load` and the
/// unknowns `u`.
fn residual(
    bridge: &Bridge,
    layout: &Layout,
    statics: &[SpanStatic],
    load: &MeasuringPoint,
    lf: f64,
    u: &[f64],
) -> Vec<f64> {
    let n = bridge.spans().len();
    let nh = layout.nh;
    let f = bridge.cable_flexibility_matrix();
    let hc = layout.cables(u);
    let pieces: Vec<Vec<(Piece, f64)>> = (0..n)
        .map(|i| loads_on_span(bridge, layout, i, load, lf, u))
        .collect();
    let mut r = vec![0.0; layout.unknowns()];
    for j in 0..=n {
        // Theta just left of support j (span j - 1's right end) and just right of it.
        let left = |end: fn((f64, f64)) -> f64| {
            (j > 0).then(|| sum_pieces(&pieces[j - 1], |p| end(statics[j - 1].theta_ends(p))))
        };
        if let Some(m) = layout.moment[j] {
            let tl = left(|t| t.1).unwrap_or(0.0);
            let tr = if j < n {
                sum_pieces(&pieces[j], |p| statics[j].theta_ends(p).0)
            } else {
                0.0
            };
            r[m] = tl - tr;
        }
        if let Some((d, flex)) = layout.spring[j] {
            // The girder's end shears at the support: its reaction, carried by the bearing.
            let rl = sum_pieces(&pieces[j - 1], |p| statics[j - 1].reactions(p).1);
            let rr = sum_pieces(&pieces[j], |p| statics[j].reactions(p).0);
            r[d] = flex * (rl + rr) - u[d];
        }
    }
    for c in 0..nh {
        let mut v: f64 = (0..nh).map(|d| f[c * nh + d] * hc[d]).sum();
        for i in 0..n {
            if bridge.cable_unknown_of_span(i) == Some(c) {
                let w = bridge.spans()[i].dead_load / bridge.span_cable_tension(i);
                v -= w * sum_pieces(&pieces[i], |p| statics[i].integral(p));
            }
        }
        r[layout.nx + c] = v;
    }
    r
}

/// The exact static deflection under a force `force` at `x` of span `span` (0-based): solves
/// the compatibility equations (bending slope continuity at the supports the girder is
/// continuous over, `Theta = 0` at clamped ends, cable equations 6-9, the elastic bearings'
/// law) for the support moments, cable forces and bearing deflections.
pub fn point_load(
    bridge: &Bridge,
    theory: &Theory,
    span: usize,
    x: f64,
    force: f64,
) -> Result<StaticSolution, StaticsError> {
    let n = bridge.spans().len();
    if span >= n || !(x.is_finite() && x >= 0.0 && x <= bridge.spans()[span].length) {
        return Err(StaticsError::OffBridge { span, x });
    }
    let load = MeasuringPoint { span, x };
    let layout = Layout::new(bridge);
    let nu = layout.unknowns();
    let solution = |u: &[f64]| StaticSolution {
        load,
        force,
        support_moments: layout.moments(u).to_vec(),
        cable_forces: layout.cables(u).to_vec(),
        support_deflections: layout.deflections(u).to_vec(),
    };
    if nu == 0 {
        return Ok(solution(&[]));
    }
    let statics: Vec<SpanStatic> = (0..n).map(|i| SpanStatic::new(bridge, theory, i)).collect();
    let zero = vec![0.0; nu];
    let b = residual(bridge, &layout, &statics, &load, force, &zero);
    let (a, scale) = compatibility_matrix(bridge, &layout, &statics);
    let rhs = DVector::from_iterator(nu, b.iter().zip(&scale).map(|(v, s)| -v * s));
    let u = a.lu().solve(&rhs).ok_or(StaticsError::Singular)?;
    if !u.iter().all(|v| v.is_finite()) {
        return Err(StaticsError::Singular);
    }
    Ok(solution(u.as_slice()))
}

/// The influence lines of the additional horizontal cable forces `H_p` (Eqs. 4-9), one per
/// cable unknown (the whole cable for roller saddles; for hinged ones each segment, free ones
/// and backstays included), exact: no modal truncation. The compatibility system of
/// [`point_load`] is inverted once; a unit load at `a` of span `s` enters it through the span's
/// end slopes `Theta(0)`, `Theta(L)` (moment supports), its end reactions (elastic bearings)
/// and, if it is suspended, its cable equation's `int eta dx`, which by Maxwell's reciprocity
/// is the span's deflection at `a` under a uniform unit load (closed form). So a value costs a
/// few closed forms, and [`point_load`] (the same system solved with the integral by
/// quadrature) is an independent check of it.
#[derive(Debug, Clone)]
pub struct CableInfluence {
    redundancy: Redundancy,
}

impl CableInfluence {
    /// The influence lines of `bridge`'s cable forces; `None` without a cable.
    pub fn new(bridge: &Bridge, theory: &Theory) -> Result<Option<Self>, StaticsError> {
        if bridge.cable_unknowns() == 0 {
            return Ok(None);
        }
        Ok(Some(CableInfluence {
            redundancy: Redundancy::new(bridge, theory)?,
        }))
    }

    /// Number of cable unknowns (lines).
    pub fn unknowns(&self) -> usize {
        self.redundancy.layout.nh
    }

    /// `H_p` of cable unknown `c` per unit load (downward) at `x` of span `span`.
    pub fn value(&self, c: usize, span: usize, x: f64) -> f64 {
        let r = &self.redundancy;
        let x = x.clamp(0.0, r.statics[span].l);
        r.unit_load_of(r.layout.nx + c, span, x)
    }
}

/// The influence line of deflection at a measuring point: by Maxwell's reciprocity, the
/// deflection at the point under a unit load at `(span, x)` is the deflection at `(span, x)`
/// under a unit load at the point.
#[derive(Debug, Clone, PartialEq)]
pub struct InfluenceLine {
    /// The static solution for a unit load at the point.
    pub solution: StaticSolution,
    /// Per span: its static parameters and the unit loadings of the solution on it (evaluated
    /// once: a curve under a train reads the line many times).
    spans: Vec<(SpanStatic, Vec<(Piece, f64)>)>,
}

impl InfluenceLine {
    /// The influence line of deflection at `point`.
    pub fn new(
        bridge: &Bridge,
        theory: &Theory,
        point: MeasuringPoint,
    ) -> Result<Self, StaticsError> {
        let solution = point_load(bridge, theory, point.span, point.x, 1.0)?;
        let layout = Layout::new(bridge);
        let u = solution.unknowns();
        let spans = (0..bridge.spans().len())
            .map(|i| {
                (
                    SpanStatic::new(bridge, theory, i),
                    loads_on_span(bridge, &layout, i, &solution.load, solution.force, &u),
                )
            })
            .collect();
        Ok(InfluenceLine { solution, spans })
    }

    /// Deflection at the point per unit load at `x` of span `span` (Maxwell: the deflection at
    /// `x` under a unit load at the point).
    pub fn value(&self, span: usize, x: f64) -> f64 {
        let (st, pieces) = &self.spans[span];
        sum_pieces(pieces, |p| st.deflection(p, x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spans in the three regimes of the closed forms: `K L` below 1 (series), between 1 and
    /// 30, and above (exponentially scaled), with and without shear flexibility.
    fn spans() -> Vec<SpanStatic> {
        let mut out = Vec::new();
        for kl in [1e-3, 0.7, 4.0, 45.0] {
            for phi in [0.0, 2e-3] {
                let (l, ei) = (100.0, 3.0);
                let k = kl / l;
                let hw = k * k * ei;
                let eps = 1.0 + hw * phi;
                out.push(SpanStatic {
                    l,
                    ei,
                    eps,
                    phi,
                    k: (hw / (ei * eps)).sqrt(),
                });
            }
        }
        out
    }

    fn pieces(l: f64) -> [Piece; 7] {
        [
            Piece::Point(0.3 * l),
            Piece::Point(0.85 * l),
            Piece::Left,
            Piece::Right,
            Piece::Uniform,
            Piece::SettleLeft,
            Piece::SettleRight,
        ]
    }

    /// The end reactions are the end values of `V = Q + H_w eta'` of every piece (`V(0)`,
    /// `-V(L)`, from the shear and slope closed forms), in every regime; a point load's add up to
    /// it wherever it stands, the uniform load's to `L`.
    #[test]
    fn reactions_are_the_end_vertical_forces() {
        for st in spans() {
            let l = st.l;
            let hw = st.tension();
            let v = |p: Piece, x: f64| st.shear(p, x) + hw * st.slope(p, x);
            for p in pieces(l) {
                let (r0, r1) = st.reactions(p);
                let (v0, v1) = (v(p, 0.0), -v(p, l));
                let scale = v0.abs().max(v1.abs()).max(1.0 / l);
                assert!(
                    (r0 - v0).abs() <= 1e-9 * scale && (r1 - v1).abs() <= 1e-9 * scale,
                    "{st:?} {p:?}: {r0} {v0} / {r1} {v1}"
                );
            }
            for a in [0.0, 0.4 * l, l] {
                let (r0, r1) = st.reactions(Piece::Point(a));
                assert!((r0 + r1 - 1.0).abs() <= 1e-15, "{st:?}");
            }
            let (u0, u1) = st.reactions(Piece::Uniform);
            assert_eq!(u0 + u1, l);
        }
    }

    /// The slope and rotation closed forms against the others: `Theta` at both ends equals
    /// `theta_ends` (the compatibility equations' own forms), `eta'` the deflection's sixth-order
    /// central difference and `Q` the moment's, along the span, in every regime.
    #[test]
    fn slopes_agree_with_the_deflections_and_the_end_rotations() {
        for st in spans() {
            let l = st.l;
            for p in pieces(l) {
                let (t0, t1) = st.theta_ends(p);
                let r0 = st.quantity(GirderQuantity::Rotation, p, 0.0);
                let r1 = st.quantity(GirderQuantity::Rotation, p, l);
                let scale = t0.abs().max(t1.abs());
                assert!(
                    (r0 - t0).abs() <= 1e-9 * scale && (r1 - t1).abs() <= 1e-9 * scale,
                    "{st:?} {p:?}: {r0} {t0} / {r1} {t1}"
                );
                let h = 1e-3 * l;
                let diff = |f: &dyn Fn(f64) -> f64, x: f64| {
                    (-f(x - 3.0 * h) + 9.0 * f(x - 2.0 * h) - 45.0 * f(x - h) + 45.0 * f(x + h)
                        - 9.0 * f(x + 2.0 * h)
                        + f(x + 3.0 * h))
                        / (60.0 * h)
                };
                let (mut ws, mut ps, mut wq, mut pq) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
                for j in 1..20 {
                    let x = l * (j as f64 + 0.37) / 21.0;
                    if let Piece::Point(a) = p
                        && (x - a).abs() < 4.0 * h
                    {
                        continue;
                    }
                    let s = st.slope(p, x);
                    let ds = diff(&|x| st.deflection(p, x), x);
                    ws = ws.max((s - ds).abs());
                    ps = ps.max(s.abs());
                    let q = st.shear(p, x);
                    let dq = diff(&|x| st.moment(p, x), x);
                    wq = wq.max((q - dq).abs());
                    pq = pq.max(q.abs());
                }
                assert!(ws <= 1e-7 * ps, "{st:?} {p:?}: slope {ws:e} of {ps:e}");
                assert!(wq <= 1e-7 * pq, "{st:?} {p:?}: shear {wq:e} of {pq:e}");
            }
        }
    }
}
