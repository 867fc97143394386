//! The frequency function in flexibility form, and the independent mode count.
//!
//! The boundary conditions (Eq. 19), the continuity at the towers and the cable equations
//! (Eqs. 6-9) are written with the tower moments `M_j` (continuous girder) and the additional
//! cable tensions `H_p` as unknowns `X`. Each span is solved as a simply supported span loaded by
//! its end moments and by the uniform load of `H_p` (the particular solution of Table 1), which
//! gives its end slopes and `(w_i / H_w) int eta dx`. The compatibility conditions then read
//! `Phi(omega) X = 0` with the dynamic flexibility matrix
//!
//! `Phi = F' + C A^-1 C^T`,
//!
//! where `F'` holds the cable flexibility of Eqs. (6)-(9). `det Phi = 0` is equivalent to the
//! paper's Eq. (24) away from the simply supported span frequencies, where `Phi` has its poles.
//! The matrix is small (`n - 1` moments plus 1 or `n` cable forces) and basis-independent, so it
//! neither overflows nor spans hundreds of decades.
//!
//! The count: for the self-adjoint (exact) model, Sylvester's law of inertia applied to the mixed
//! (Lagrangian) form of the energy gives the Wittrick-Williams-type identity
//!
//! `N(omega) = J(omega) - neg(Phi(omega))`,
//!
//! with `N` the number of natural frequencies below `omega`, `J` the number of frequencies of the
//! spans, each simply supported and without cable, below `omega` (closed form), and `neg` the number
//! of negative eigenvalues of `Phi` (Williams & Anderson 1983 for the force-type unknowns: a
//! moment that enforces slope continuity and a cable force with its flexibility each add one
//! negative eigenvalue to the mixed form, which the Schur complement removes again). For the paper's
//! model, whose `Phi` is slightly nonsymmetric, `neg` counts eigenvalues with negative real part;
//! its sign agrees with `det Phi` and so with every root, and the count is checked against an
//! independent collocation of the paper model's own equations in the tests.

use super::span::SpanBasis;
use crate::model::{Bridge, GirderModel, Theory};
use nalgebra::DMatrix;

/// The largest number of span frequencies (poles of `Phi`) a request may involve.
pub const MAX_POLES: usize = 200_000;

/// The symmetry family a frequency function or mode belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Symmetry {
    /// Mirror-symmetric deflection (bridge symmetric).
    Symmetric,
    /// Mirror-antisymmetric deflection (bridge symmetric).
    Antisymmetric,
    /// The bridge is not mirror-symmetric.
    None,
}

/// Responses of one span to unit actions: rows `Theta(0)`, `Theta(L)`, `(w/H_w) int V dx`,
/// and the vertical force at either end, `Q + H_w eta'` at 0 and at `L` (the girder's shear and
/// the dead-load cable tension's share through the hangers: the boundary terms of the energy
/// `int (E I Theta'^2 + k A G (eta' - Theta)^2 + H_w eta'^2) / 2`); columns left moment `M_l = -E I Theta'(0)`, right moment
/// `M_r = -E I Theta'(L)`, cable force `H`, left end deflection `d_l`, right end deflection `d_r`
/// (the span's ends move with elastic bearings).
pub type SpanFlexibility = [[f64; 5]; 5];

/// Solves span `i` as a simply supported span under its five unit actions.
///
/// Returns `None` exactly at a frequency of the simply supported span (a pole).
pub fn span_flexibility(
    bridge: &Bridge,
    i: usize,
    theory: &Theory,
    omega: f64,
) -> Option<SpanFlexibility> {
    let span = &bridge.spans()[i];
    let basis = SpanBasis::of_span(bridge, i, theory, omega);
    let (v0, v1, integral) = basis.end_values_and_integral();
    let mut b = [v0.v.0, v1.v.0, v0.moment.0, v1.moment.0];
    let ei = span.bending_stiffness();
    let l = span.length;
    // Hangers load only a suspended span: elsewhere `H` does not act (gamma = 0).
    let hw = bridge.span_cable_tension(i);
    let gamma = if hw > 0.0 {
        bridge.gravity() / (omega * omega * hw)
    } else {
        0.0
    };
    // Right-hand sides: moment rows carry L^2 Theta' = -M L^2 / (E I); V rows carry the end
    // deflection minus the particular solution, d - gamma H.
    let mut rhs = [
        [0.0, 0.0, -gamma, 1.0, 0.0],
        [0.0, 0.0, -gamma, 0.0, 1.0],
        [-l * l / ei, 0.0, 0.0, 0.0, 0.0],
        [0.0, -l * l / ei, 0.0, 0.0, 0.0],
    ];
    // Row equilibration keeps the elimination meaningful when moment rows are much larger.
    for r in 0..4 {
        let s = b[r].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if s > 0.0 {
            b[r].iter_mut().for_each(|x| *x /= s);
            rhs[r].iter_mut().for_each(|x| *x /= s);
        }
    }
    // Without a bearing at either end the end deflections do not act: three columns suffice.
    let bearing =
        bridge.support_stiffness(i).is_some() || bridge.support_stiffness(i + 1).is_some();
    let a = if bearing {
        solve4(b, rhs)?
    } else {
        let three = solve4(b, rhs.map(|r| [r[0], r[1], r[2]]))?;
        three.map(|r| [r[0], r[1], r[2], 0.0, 0.0])
    };
    let columns = if bearing { 5 } else { 3 };
    let w_over_hw = if hw > 0.0 { span.dead_load / hw } else { 0.0 };
    let shear_scale = ei / (l * l * l);
    let mut out = [[0.0; 5]; 5];
    for c in 0..columns {
        let col = [a[0][c], a[1][c], a[2][c], a[3][c]];
        out[0][c] = v0.theta.dot(&col) / l;
        out[1][c] = v1.theta.dot(&col) / l;
        let particular = if c == 2 { gamma } else { 0.0 };
        out[2][c] = w_over_hw * l * (integral.dot(&col) + particular);
        if bearing {
            out[3][c] = v0.shear.dot(&col) * shear_scale + hw * v0.track_slope.dot(&col) / l;
            out[4][c] = v1.shear.dot(&col) * shear_scale + hw * v1.track_slope.dot(&col) / l;
        }
    }
    Some(out)
}

/// Gaussian elimination with partial pivoting for a 4 x 4 system with `R` right-hand sides;
/// `None` when singular.
fn solve4<const R: usize>(mut a: [[f64; 4]; 4], mut b: [[f64; R]; 4]) -> Option<[[f64; R]; 4]> {
    for col in 0..4 {
        let piv = (col..4).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[piv][col] == 0.0 || !a[piv][col].is_finite() {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        let (pivot_row, pivot_rhs) = (a[col], b[col]);
        for r in col + 1..4 {
            let f = a[r][col] / pivot_row[col];
            if f != 0.0 {
                for (x, p) in a[r].iter_mut().zip(pivot_row).skip(col) {
                    *x -= f * p;
                }
                for (x, p) in b[r].iter_mut().zip(pivot_rhs) {
                    *x -= f * p;
                }
            }
        }
    }
    let mut x = [[0.0; R]; 4];
    for r in (0..4).rev() {
        for k in 0..R {
            let mut v = b[r][k];
            for c in r + 1..4 {
                v -= a[r][c] * x[c][k];
            }
            x[r][k] = v / a[r][r];
        }
    }
    x.iter().flatten().all(|v| v.is_finite()).then_some(x)
}

/// The unknowns of the flexibility formulation: force-type (bending moments at supports,
/// cable forces) and, at elastic bearings, displacement-type (the support's deflection).
#[derive(Debug, Clone)]
pub struct Unknowns {
    /// Supports `0..=n` whose bending moment is an unknown (continuity over an interior
    /// support, or a clamped end), left to right.
    pub moment_supports: Vec<usize>,
    /// Number of cable forces (see [`Bridge::cable_unknowns`]).
    pub cables: usize,
    /// Elastic bearings `(support, stiffness)`, left to right: their deflections.
    pub bearings: Vec<(usize, f64)>,
}

impl Unknowns {
    /// The unknowns of a bridge.
    pub fn of(bridge: &Bridge) -> Self {
        Unknowns {
            moment_supports: bridge.moment_supports(),
            cables: bridge.cable_unknowns(),
            bearings: bridge.elastic_supports(),
        }
    }
    /// Number of moment unknowns.
    pub fn moments(&self) -> usize {
        self.moment_supports.len()
    }
    /// Total count.
    pub fn len(&self) -> usize {
        self.moments() + self.cables + self.bearings.len()
    }
    /// Whether there is none (hinged girder, pinned ends, rigid supports, no cable).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Index of the moment unknown at support `j`, if any.
    pub fn moment_at(&self, j: usize) -> Option<usize> {
        self.moment_supports.iter().position(|&s| s == j)
    }
    /// Index of the deflection unknown of the bearing at support `j`, if any.
    pub fn bearing_at(&self, j: usize) -> Option<usize> {
        self.bearings
            .iter()
            .position(|b| b.0 == j)
            .map(|k| self.moments() + self.cables + k)
    }
    /// The mirror image of unknown `k` on a mirror-symmetric bridge: each kind's list reversed
    /// (supports `j <-> n - j`, cable unknowns left to right).
    pub fn mirror(&self, k: usize) -> usize {
        let (m, c) = (self.moments(), self.cables);
        if k < m {
            m - 1 - k
        } else if k < m + c {
            m + (c - 1 - (k - m))
        } else {
            let d = self.bearings.len();
            m + c + (d - 1 - (k - m - c))
        }
    }
}

/// The dynamic flexibility matrix `Phi(omega)` of the whole bridge: `X` = the moments, the
/// cable forces, then the bearings' deflections.
///
/// For the force-type unknowns the rows are the compatibility conditions: the slope's
/// continuity (`Theta` of the span on the right at 0 minus that of the span on the left at `L`,
/// or `Theta = 0` at a clamped end) and the cable equations (6)-(9). A bearing's row is its
/// equilibrium, `V_right(0) - V_left(L) - k d = 0` with `V = Q + H_w eta'` (the vertical force
/// jumps by the bearing's reaction), which is `-K d + ... = 0` with `K` the dynamic stiffness at the bearing: the mixed
/// matrix keeps the sign structure the count needs (see [`Solver`](super::modes::Solver)).
///
/// Returns `None` exactly at a pole.
pub fn flexibility_matrix(bridge: &Bridge, theory: &Theory, omega: f64) -> Option<DMatrix<f64>> {
    flexibility_matrix_of(bridge, &Unknowns::of(bridge), theory, omega)
}

/// [`flexibility_matrix`] with the bridge's [`Unknowns`] given (a solver evaluates it at every
/// step of its count and root search, and keeps them).
pub fn flexibility_matrix_of(
    bridge: &Bridge,
    unknowns: &Unknowns,
    theory: &Theory,
    omega: f64,
) -> Option<DMatrix<f64>> {
    let nx = unknowns.len();
    let n = bridge.spans().len();
    let mut phi = DMatrix::<f64>::zeros(nx, nx);
    if nx == 0 {
        return Some(phi);
    }
    let f = bridge.cable_flexibility_matrix();
    let (nm, nh) = (unknowns.moments(), unknowns.cables);
    for r in 0..nh {
        for c in 0..nh {
            phi[(nm + r, nm + c)] = f[r * nh + c];
        }
    }
    for &(j, k) in &unknowns.bearings {
        let d = unknowns.bearing_at(j).expect("listed");
        phi[(d, d)] -= k;
    }
    for i in 0..n {
        // Global indices of the span's five actions (None: absent).
        let left = unknowns.moment_at(i);
        let right = unknowns.moment_at(i + 1);
        let cable = bridge.cable_unknown_of_span(i).map(|k| nm + k);
        let (d_left, d_right) = (unknowns.bearing_at(i), unknowns.bearing_at(i + 1));
        let actions = [left, right, cable, d_left, d_right];
        if actions.iter().all(Option::is_none) {
            continue;
        }
        let r = span_flexibility(bridge, i, theory, omega)?;
        for (c, col) in actions.iter().enumerate() {
            let Some(col) = *col else { continue };
            // The moment left of span i reads +Theta_i(0), the one right of it -Theta_i(L);
            // its cable -(w/H_w) int V; the bearing left of it +Q_i(0), right of it -Q_i(L).
            if let Some(row) = left {
                phi[(row, col)] += r[0][c];
            }
            if let Some(row) = right {
                phi[(row, col)] -= r[1][c];
            }
            if let Some(row) = cable {
                phi[(row, col)] -= r[2][c];
            }
            if let Some(row) = d_left {
                phi[(row, col)] += r[3][c];
            }
            if let Some(row) = d_right {
                phi[(row, col)] -= r[4][c];
            }
        }
    }
    Some(phi)
}

/// Frequencies of span `i` simply supported at both ends and without cable coupling (`H_p = 0`),
/// under tension `H_w`, in the given model, below `omega_max`: `(omega, half-wave number n)`,
/// `n = 0` being the uniform-rotation mode of the second spectrum.
///
/// With `lambda^2 = -(n pi)^2` the characteristic equation becomes a quadratic in `B = b^2`:
/// `r^2 s^2 B^2 - ((n pi)^2 (s^2 + r^2 a) + 1) B + a (n pi)^4 + c^2 (n pi)^2 = 0`, with `a = 1`
/// (paper, Eq. 16) or `a = 1 + c^2 s^2` (exact).
pub fn simply_supported_frequencies(
    bridge: &Bridge,
    i: usize,
    theory: &Theory,
    omega_max: f64,
) -> Vec<(f64, usize)> {
    let span = &bridge.spans()[i];
    let ei = span.bending_stiffness();
    let l2 = span.length * span.length;
    // omega^2 = B g E I / (w L^4)
    let to_omega2 = bridge.gravity() * ei / (span.dead_load * l2 * l2);
    let w = super::span::WaveParameters::new(
        span,
        bridge.gravity(),
        bridge.span_cable_tension(i),
        theory,
        0.0,
    );
    let (r2, s2, c2) = (w.r2, w.s2, w.c2);
    let a = match theory.model {
        GirderModel::Paper => 1.0,
        GirderModel::Exact => 1.0 + c2 * s2,
    };
    let mut out = Vec::new();
    // n = 0, upper branch: V = 0 with a uniform bending slope, the shear-rotation mode at
    // b^2 r^2 s^2 = 1 (omega^2 = k A G / J), present when both effects are on.
    if r2 * s2 > 0.0 {
        let w0 = (to_omega2 / (r2 * s2)).sqrt();
        if w0 < omega_max {
            out.push((w0, 0));
        }
    }
    let mut n = 1usize;
    loop {
        let k2 = (n as f64 * std::f64::consts::PI).powi(2);
        let beta = k2 * (s2 + r2 * a) + 1.0;
        let gam = a * k2 * k2 + c2 * k2;
        let rs = r2 * s2;
        let (low, high) = if rs == 0.0 {
            (gam / beta, f64::INFINITY)
        } else {
            let d = (beta * beta - 4.0 * rs * gam).max(0.0).sqrt();
            (2.0 * gam / (beta + d), (beta + d) / (2.0 * rs))
        };
        let (wl, wh) = ((low * to_omega2).sqrt(), (high * to_omega2).sqrt());
        // Both branches rise with n, and the upper one lies above the lower one.
        if wl >= omega_max {
            break;
        }
        out.push((wl, n));
        if wh < omega_max {
            out.push((wh, n));
        }
        n += 1;
        // Callers refuse more than this many poles anyway: stop before the list grows unbounded.
        if out.len() > MAX_POLES {
            break;
        }
    }
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::innoshima;
    use crate::model::*;

    #[test]
    fn exact_flexibility_is_symmetric_and_static_positive() {
        let th = Theory {
            model: GirderModel::Exact,
            ..Theory::default()
        };
        for (g, c) in [
            (Girder::Continuous, Connection::Hinged),
            (Girder::Hinged, Connection::Roller),
            (Girder::Continuous, Connection::Roller),
        ] {
            let b = innoshima(g, c, 10455.6);
            for omega in [0.05, 1.3, 7.7, 31.0] {
                let phi = flexibility_matrix(&b, &th, omega).unwrap();
                let scale = phi.amax();
                let asym = (&phi - phi.transpose()).amax();
                assert!(
                    asym < 1e-9 * scale,
                    "{g:?} {c:?} {omega}: {asym} vs {scale}"
                );
            }
            let phi = flexibility_matrix(&b, &th, 0.05).unwrap();
            let eig = phi.symmetric_eigenvalues();
            assert!(eig.iter().all(|&e| e > 0.0), "{eig:?}");
        }
    }

    /// The mixed matrix of a bridge with bearings, clamped ends, mixed continuity and an
    /// unsuspended span with a free segment is symmetric in the exact model (each unknown's row
    /// is the work-conjugate of its column: a bearing's vertical force includes `H_w eta'`), and
    /// at a low frequency it has exactly one negative eigenvalue per bearing: the count
    /// `J + n_d - neg(Phi)` is then 0, as it must be below every mode.
    #[test]
    fn mixed_matrix_is_symmetric_with_one_negative_eigenvalue_per_bearing() {
        let th = Theory {
            model: GirderModel::Exact,
            ..Theory::default()
        };
        let mut input =
            crate::examples::innoshima_input(Girder::Continuous, Connection::Hinged, 10455.6);
        input.supports = Some(vec![
            SupportInput {
                girder: None,
                stiffness: Some(5e4),
            },
            SupportInput {
                girder: Some(Girder::Hinged),
                stiffness: Some(2e3),
            },
        ]);
        input.ends = Ends {
            left: End::Clamped,
            right: End::Pinned,
        };
        input.suspended = Some(vec![true, true, false]);
        let cable = input.cable.as_mut().unwrap();
        cable.segments.as_mut().unwrap()[2] = Some(CableSegmentInput {
            chord_slope: Some(-0.32398),
            ..CableSegmentInput::default()
        });
        let b = Bridge::new(input).unwrap();
        let unknowns = Unknowns::of(&b);
        assert_eq!(
            (unknowns.moments(), unknowns.cables, unknowns.bearings.len()),
            (2, 3, 2)
        );
        for omega in [0.01, 1.3, 7.7] {
            let phi = flexibility_matrix(&b, &th, omega).unwrap();
            let asym = (&phi - phi.transpose()).amax();
            assert!(asym < 1e-9 * phi.amax(), "{omega}: {asym} in {phi:.3e}");
        }
        let phi = flexibility_matrix(&b, &th, 0.01).unwrap();
        let negative = phi
            .symmetric_eigenvalues()
            .iter()
            .filter(|&&e| e < 0.0)
            .count();
        assert_eq!(negative, 2);
    }

    #[test]
    fn simply_supported_frequencies_match_the_physical_two_by_two_problem() {
        // Exact model: V = sin(k x), Theta = theta cos(k x): K = [[(kAG + H) k^2, -kAG k],
        // [-kAG k, EI k^2 + kAG]], M = diag(rho, J).
        let b = innoshima(Girder::Hinged, Connection::Roller, 0.0);
        let th = Theory {
            model: GirderModel::Exact,
            ..Theory::default()
        };
        let s = &b.spans()[1];
        let rho = s.dead_load / 9.81;
        let j = s.dead_load * s.moment_of_inertia / (9.81 * s.area);
        let (kag, ei, h) = (s.shear_stiffness(), s.bending_stiffness(), 19806.0);
        let freqs = simply_supported_frequencies(&b, 1, &th, 400.0);
        for (omega, n) in freqs {
            let k = n as f64 * std::f64::consts::PI / s.length;
            let w2 = omega * omega;
            let det =
                ((kag + h) * k * k - w2 * rho) * (ei * k * k + kag - w2 * j) - (kag * k).powi(2);
            let scale = ((kag + h) * k * k + w2 * rho) * (ei * k * k + kag + w2 * j);
            assert!(det.abs() < 1e-9 * scale, "n={n} omega={omega} det={det}");
        }
    }
}
