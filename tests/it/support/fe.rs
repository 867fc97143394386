//! An independent finite-element model of a bridge in the EXACT (self-adjoint) girder model.
//!
//! * Girder elements: two nodes, DOFs `eta` (deflection) and `theta` (bending slope) per node.
//!   - Shear on: the interdependent-interpolation Timoshenko element (Reddy 1997; the "exact
//!     static shape" element): `eta` cubic, `theta` quadratic, tied by the homogeneous static
//!     equations `E I theta'' + k A G (eta' - theta) = 0`, `(eta' - theta)' = 0`. Its stiffness is
//!     the exact Timoshenko stiffness, so it does not lock for any `phi = 12 E I / (k A G h^2)`.
//!   - Shear off: the Hermite-cubic Bernoulli-Euler element (`theta = eta'`, no shear energy); the
//!     same construction with `phi = 0` gives exactly the Hermite functions.
//!     Consistent mass: translational `w / g` and rotary `J = w I / (g A)` (rotary off: `J = 0`).
//!     Geometric stiffness of the cable tension: `(1/2) int H_w eta'^2 dx`, on suspended spans
//!     only (an unsuspended span has no hangers: neither this term nor the cable coupling).
//! * Supports: `eta = 0` at the abutments and every rigid interior support; an elastic bearing
//!   (issue 11) keeps the deflection DOF there, shared by both spans, with a spring `k`. Hinged
//!   girder at a support (the support's own `girder`, else the bridge's): separate slope DOFs
//!   either side; continuous: one shared slope DOF. A clamped end fixes the slope DOF
//!   (`Theta = 0`, not `eta' = 0`).
//! * Cable: energy `(1/2) h^T F h` with `F h = B q`, `(B q)_c = sum over the suspended spans of
//!   unknown c of (w_i / H_w) int eta_i dx` (consistent element load vectors), i.e.
//!   `K_cable = B^T F^-1 B`. `F` and the numbering of the unknowns are built here from the
//!   bridge's data (segments, backstays, saddle towers; Eqs. 6-9) independently of the engine;
//!   a free segment or backstay has its unknown (hinged saddles) with a zero row of `B`.
//!
//! Every element integral is done by 5-point Gauss-Legendre quadrature, exact for the degree-6
//! polynomials involved. Eigenvalues (`lambda = omega^2`) come either from a dense symmetric
//! eigen-solution (Cholesky of `M`, `L^-1 K L^-T`, nalgebra) or, for fine meshes, from Sylvester
//! inertia counts of `K - lambda M` (banded `L D L^T` plus the cable as a bordered block) and
//! bisection. Conforming Rayleigh-Ritz: every FE eigenvalue is an upper bound of the exact one.

use bridge_dynamics::model::{Bridge, Connection, End, Girder, Theory, Tower};
use nalgebra::{DMatrix, DVector};

/// Half bandwidth of the girder matrices with the node-by-node DOF numbering below.
const BW: usize = 3;

/// Gauss-Legendre points and weights on [0, 1], 5 points (exact to degree 9).
fn gauss5() -> [(f64, f64); 5] {
    let a = (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
    let b = (5.0 + 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
    let wa = (322.0 + 13.0 * 70.0f64.sqrt()) / 900.0;
    let wb = (322.0 - 13.0 * 70.0f64.sqrt()) / 900.0;
    let w0 = 128.0 / 225.0;
    let to01 = |t: f64, w: f64| (0.5 * (t + 1.0), 0.5 * w);
    [
        to01(-b, wb),
        to01(-a, wa),
        to01(0.0, w0),
        to01(a, wa),
        to01(b, wb),
    ]
}

/// Shape functions of one element of length `h`, DOF order `[eta_0, theta_0, eta_1, theta_1]`.
#[derive(Debug, Clone)]
pub struct ElementShape {
    /// Coefficients of `eta = sum_k a_k x^k` per unit DOF (columns = DOFs).
    t_inv: nalgebra::Matrix4<f64>,
    /// `6 E I / (k A G)` (0 for shear off): `theta = eta' + c6 * eta'''`.
    c6: f64,
}

/// Values of the shape functions at one point: `eta`, `eta'`, `theta`, `theta'`.
pub struct ShapeValues {
    pub eta: [f64; 4],
    pub deta: [f64; 4],
    pub theta: [f64; 4],
    pub dtheta: [f64; 4],
}

impl ElementShape {
    /// `shear_flex = E I / (k A G)` or 0 for Bernoulli-Euler.
    pub fn new(h: f64, shear_flex: f64) -> Self {
        // eta = a0 + a1 x + a2 x^2 + a3 x^3; shear strain gamma = eta' - theta = -6 (EI/kAG) a3,
        // theta = a1 + 6 (EI/kAG) a3 + 2 a2 x + 3 a3 x^2.
        let c6 = 6.0 * shear_flex;
        let t = nalgebra::Matrix4::new(
            1.0,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            0.0,
            c6,
            1.0,
            h,
            h * h,
            h * h * h,
            0.0,
            1.0,
            2.0 * h,
            3.0 * h * h + c6,
        );
        let t_inv = t
            .try_inverse()
            .expect("element interpolation is invertible");
        ElementShape { t_inv, c6 }
    }

    /// Values at `x` in `[0, h]`.
    pub fn values(&self, x: f64) -> ShapeValues {
        let p = [1.0, x, x * x, x * x * x];
        let dp = [0.0, 1.0, 2.0 * x, 3.0 * x * x];
        let ddp = [0.0, 0.0, 2.0, 6.0 * x];
        let mut out = ShapeValues {
            eta: [0.0; 4],
            deta: [0.0; 4],
            theta: [0.0; 4],
            dtheta: [0.0; 4],
        };
        for d in 0..4 {
            let a: [f64; 4] = std::array::from_fn(|k| self.t_inv[(k, d)]);
            out.eta[d] = (0..4).map(|k| a[k] * p[k]).sum();
            out.deta[d] = (0..4).map(|k| a[k] * dp[k]).sum();
            out.theta[d] = out.deta[d] + self.c6 * a[3];
            out.dtheta[d] = (0..4).map(|k| a[k] * ddp[k]).sum();
        }
        out
    }
}

/// Element matrices of one span's (identical) elements.
#[derive(Debug, Clone)]
pub struct ElementMatrices {
    pub k: [[f64; 4]; 4],
    pub m: [[f64; 4]; 4],
    /// `int eta dx` per unit DOF.
    pub load: [f64; 4],
}

/// Physical properties of a span as the FE model uses them.
#[derive(Debug, Clone, Copy)]
pub struct Section {
    pub ei: f64,
    /// `k A G`, or `None` with shear deformation off.
    pub kag: Option<f64>,
    pub rho: f64,
    /// Rotary inertia per length (0 with rotary inertia off).
    pub j: f64,
    /// Tension `H_w` (0 without a cable and over an unsuspended span).
    pub tension: f64,
}

impl Section {
    pub fn of(bridge: &Bridge, i: usize, theory: &Theory) -> Self {
        let s = &bridge.spans()[i];
        let g = bridge.gravity();
        Section {
            ei: s.bending_stiffness(),
            kag: theory.shear_deformation.then(|| s.shear_stiffness()),
            rho: s.dead_load / g,
            j: if theory.rotary_inertia {
                s.dead_load * s.moment_of_inertia / (g * s.area)
            } else {
                0.0
            },
            tension: bridge.span_cable_tension(i),
        }
    }
}

/// Stiffness, mass and load vector of an element of length `h`.
pub fn element_matrices(sec: &Section, h: f64) -> ElementMatrices {
    let shape = ElementShape::new(h, sec.kag.map_or(0.0, |kag| sec.ei / kag));
    let mut k = [[0.0; 4]; 4];
    let mut m = [[0.0; 4]; 4];
    let mut load = [0.0; 4];
    for (t, wt) in gauss5() {
        let v = shape.values(t * h);
        let w = wt * h;
        for a in 0..4 {
            load[a] += w * v.eta[a];
            for b in 0..4 {
                let mut kk =
                    sec.ei * v.dtheta[a] * v.dtheta[b] + sec.tension * v.deta[a] * v.deta[b];
                if let Some(kag) = sec.kag {
                    kk += kag * (v.deta[a] - v.theta[a]) * (v.deta[b] - v.theta[b]);
                }
                k[a][b] += w * kk;
                m[a][b] += w * (sec.rho * v.eta[a] * v.eta[b] + sec.j * v.theta[a] * v.theta[b]);
            }
        }
    }
    ElementMatrices { k, m, load }
}

/// Where the DOFs of one span's nodes are.
#[derive(Debug, Clone)]
pub struct SpanMesh {
    pub length: f64,
    /// Translational mass per length `w / g`.
    pub rho: f64,
    pub elements: usize,
    /// `eta` DOF per node (`None` at the rigid supports; an elastic bearing's deflection DOF is
    /// shared by the two spans' end nodes).
    pub eta: Vec<Option<usize>>,
    /// `theta` DOF per node (`None` at a clamped end, where `Theta = 0`).
    pub theta: Vec<Option<usize>>,
}

/// The assembled FE model.
#[derive(Debug, Clone)]
pub struct FeModel {
    pub ndof: usize,
    /// Lower band of `K` (girder + geometric + bearings): `k[i][d] = K[i][i - d]`, `d = 0..=BW`.
    k: Vec<[f64; BW + 1]>,
    m: Vec<[f64; BW + 1]>,
    /// Cable: `B` (`nH x ndof`) and `F` (`nH x nH`).
    pub b: DMatrix<f64>,
    pub f: DMatrix<f64>,
    pub spans: Vec<SpanMesh>,
    /// The deflection DOF of each elastic bearing, `(support, dof)`.
    pub bearings: Vec<(usize, usize)>,
}

/// The cable unknowns as this model numbers them, from the bridge's data alone (the order of
/// issue 11: the left backstay, the segments left to right, the right backstay; rollers: one).
#[derive(Debug, Clone, PartialEq)]
pub struct CableNumbering {
    pub count: usize,
    /// The unknown of the cable above each span (free segments too).
    pub over: Vec<Option<usize>>,
    /// The unknown loading each span through its hangers (suspended spans only).
    pub loading: Vec<Option<usize>>,
    /// The backstays' unknowns, left and right.
    pub backstays: [Option<usize>; 2],
}

/// Numbers the cable unknowns from the bridge's segments, backstays and suspended flags.
pub fn cable_numbering(bridge: &Bridge) -> CableNumbering {
    let n = bridge.spans().len();
    let Some(cable) = bridge.cable() else {
        return CableNumbering {
            count: 0,
            over: vec![None; n],
            loading: vec![None; n],
            backstays: [None, None],
        };
    };
    let hinged = cable.connection == Connection::Hinged;
    let mut count = 0usize;
    let mut take = |present: bool| -> Option<usize> {
        if !present {
            return None;
        }
        if hinged {
            count += 1;
            Some(count - 1)
        } else {
            count = 1;
            Some(0)
        }
    };
    let left = take(cable.backstays[0].is_some());
    let over: Vec<Option<usize>> = cable.segments.iter().map(|s| take(s.is_some())).collect();
    let right = take(cable.backstays[1].is_some());
    let loading = (0..n)
        .map(|i| {
            if bridge.is_suspended(i) {
                over[i]
            } else {
                None
            }
        })
        .collect();
    CableNumbering {
        count,
        over,
        loading,
        backstays: [left, right],
    }
}

/// The cable unknowns either side of the saddle at support `j` (0 = left abutment .. n):
/// a backstay beyond a girder end, the segments either side of an interior support.
pub fn saddle_sides(num: &CableNumbering, j: usize) -> (Option<usize>, Option<usize>) {
    let n = num.over.len();
    let left = if j == 0 {
        num.backstays[0]
    } else {
        num.over[j - 1]
    };
    let right = if j == n {
        num.backstays[1]
    } else {
        num.over[j]
    };
    (left, right)
}

/// Horizontal flexibility of a tower top, Eq. (8) for `N = 0`, Eq. (9) with
/// `K = sqrt(N / (E_t I_t))` otherwise.
pub fn tower_flexibility(t: &Tower) -> f64 {
    let ei = t.youngs_modulus * t.moment_of_inertia;
    let l = t.height;
    if t.axial_force == 0.0 {
        l.powi(3) / (3.0 * ei)
    } else {
        let kl = (t.axial_force / ei).sqrt() * l;
        if kl < 1e-2 {
            // Series of (L/N)(tan(u)/u - 1), u = KL: L^3/(3EI) (1 + 2u^2/5 + 17u^4/105).
            l.powi(3) / (3.0 * ei) * (1.0 + 0.4 * kl * kl + 17.0 / 105.0 * kl.powi(4))
        } else {
            l / t.axial_force * (kl.tan() / kl - 1.0)
        }
    }
}

/// The cable flexibility matrix of Eqs. (6)-(9), built from the bridge's data (not from the
/// engine's `cable_flexibility`): every segment (suspended or free) and backstay stretches its
/// unknown by `L_c / (E_c A_c)`; with hinged saddles each saddle tower's top sways by
/// `f_t (H_right - H_left)`, the energy `f_t (H_right - H_left)^2 / 2` (a side without cable
/// pulls with nothing).
pub fn cable_flexibility(bridge: &Bridge) -> DMatrix<f64> {
    let Some(cable) = bridge.cable() else {
        return DMatrix::zeros(0, 0);
    };
    let num = cable_numbering(bridge);
    let eca = cable.youngs_modulus * cable.area;
    let nh = num.count;
    let mut f = DMatrix::zeros(nh, nh);
    for (seg, u) in cable.segments.iter().zip(&num.over) {
        if let (Some(seg), Some(u)) = (seg, u) {
            f[(*u, *u)] += seg.virtual_length / eca;
        }
    }
    for (bs, u) in cable.backstays.iter().zip(num.backstays) {
        if let (Some(bs), Some(u)) = (bs, u) {
            f[(u, u)] += bs.virtual_length / eca;
        }
    }
    if cable.connection == Connection::Hinged {
        for t in bridge.towers() {
            let ft = tower_flexibility(&t.tower);
            let (l, r) = saddle_sides(&num, t.support);
            let sides = [(l, -1.0), (r, 1.0)];
            for (a, sa) in sides {
                for (b, sb) in sides {
                    if let (Some(a), Some(b)) = (a, b) {
                        f[(a, b)] += sa * sb * ft;
                    }
                }
            }
        }
    }
    f
}

impl FeModel {
    /// Assembles the model with `elements[i]` elements in span `i` (theory: shear and rotary
    /// switches are used; the girder model is always the exact, self-adjoint one).
    ///
    /// Supports: `eta = 0` at the abutments and the rigid interior supports; an elastic bearing
    /// of stiffness `k` keeps a deflection DOF there (shared by both spans) with the energy
    /// `k eta^2 / 2`. The slope DOF is shared over a support where the girder is continuous and
    /// separate either side where it is hinged (`supports[j].girder`, else the bridge's); at a
    /// clamped end it is fixed (`Theta = 0`).
    pub fn new(bridge: &Bridge, theory: &Theory, elements: &[usize]) -> Self {
        let n = bridge.spans().len();
        assert_eq!(elements.len(), n);
        let ends = bridge.ends();
        let clamped = [ends.left == End::Clamped, ends.right == End::Clamped];
        // Per interior support j (index j): continuity and bearing, from the bridge's data.
        let continuous_at = |j: usize| -> bool {
            bridge
                .supports()
                .get(j - 1)
                .map_or(bridge.girder() == Girder::Continuous, |s| {
                    s.girder == Girder::Continuous
                })
        };
        let bearing_at = |j: usize| bridge.supports().get(j - 1).and_then(|s| s.stiffness);
        // DOF numbering node by node, left to right; at a hinged elastic support the left
        // span's end slope comes before the shared deflection so that the band stays 3.
        let mut next = 0usize;
        let mut new_dof = || {
            next += 1;
            next - 1
        };
        let mut spans = Vec::with_capacity(n);
        let mut bearings = Vec::new();
        let mut carry_eta: Option<usize> = None;
        let mut carry_theta: Option<usize> = None;
        for (i, &ne) in elements.iter().enumerate() {
            assert!(ne >= 2, "two elements per span at least (the band)");
            let mut eta = Vec::with_capacity(ne + 1);
            let mut theta = Vec::with_capacity(ne + 1);
            for node in 0..=ne {
                if node == 0 {
                    eta.push(if i == 0 { None } else { carry_eta });
                    theta.push(if i == 0 {
                        (!clamped[0]).then(&mut new_dof)
                    } else if continuous_at(i) {
                        carry_theta
                    } else {
                        Some(new_dof())
                    });
                } else if node == ne {
                    let j = i + 1;
                    if j == n {
                        eta.push(None);
                        theta.push((!clamped[1]).then(&mut new_dof));
                    } else {
                        let elastic = bearing_at(j);
                        let (e, t) = if continuous_at(j) {
                            let e = elastic.map(|_| new_dof());
                            (e, Some(new_dof()))
                        } else {
                            let t = Some(new_dof());
                            (elastic.map(|_| new_dof()), t)
                        };
                        if let Some(d) = e {
                            bearings.push((j, d));
                        }
                        eta.push(e);
                        theta.push(t);
                        carry_eta = e;
                        carry_theta = t;
                    }
                } else {
                    eta.push(Some(new_dof()));
                    theta.push(Some(new_dof()));
                }
            }
            spans.push(SpanMesh {
                length: bridge.spans()[i].length,
                rho: bridge.mass_per_length(i),
                elements: ne,
                eta,
                theta,
            });
        }
        let ndof = next;
        let mut k = vec![[0.0; BW + 1]; ndof];
        let mut m = vec![[0.0; BW + 1]; ndof];
        let num = cable_numbering(bridge);
        let mut b = DMatrix::zeros(num.count, ndof);
        let hw = bridge.cable().map_or(0.0, |c| c.horizontal_tension);
        for (i, mesh) in spans.iter().enumerate() {
            let sec = Section::of(bridge, i, theory);
            let h = mesh.length / mesh.elements as f64;
            let em = element_matrices(&sec, h);
            let cable = num.loading[i];
            let w_over_hw = if hw > 0.0 {
                bridge.spans()[i].dead_load / hw
            } else {
                0.0
            };
            for e in 0..mesh.elements {
                let dofs = [
                    mesh.eta[e],
                    mesh.theta[e],
                    mesh.eta[e + 1],
                    mesh.theta[e + 1],
                ];
                for a in 0..4 {
                    let Some(ga) = dofs[a] else { continue };
                    if let Some(c) = cable {
                        b[(c, ga)] += w_over_hw * em.load[a];
                    }
                    for (bb, gdof) in dofs.iter().enumerate() {
                        let Some(gb) = *gdof else { continue };
                        if gb <= ga {
                            let d = ga - gb;
                            assert!(d <= BW, "bandwidth");
                            k[ga][d] += em.k[a][bb];
                            m[ga][d] += em.m[a][bb];
                        }
                    }
                }
            }
        }
        for &(j, d) in &bearings {
            k[d][0] += bearing_at(j).expect("a bearing");
        }
        FeModel {
            ndof,
            k,
            m,
            b,
            f: cable_flexibility(bridge),
            spans,
            bearings,
        }
    }

    /// Round-off floor of the eigenvalue `lambda`, relative: the first-order perturbation
    /// `eps |phi|^T |K| |phi| / lambda` of an `M`-normalised smooth mode is dominated by the
    /// deflection DOFs, whose amplitude the translational mass sets (`phi_i^2 ~ 1 / (rho h)`),
    /// so it is bounded by `eps max_i (K_ii / (rho h)_i) / lambda` over them.
    pub fn roundoff_floor(&self, lambda: f64) -> f64 {
        let ratio = self
            .spans
            .iter()
            .flat_map(|s| {
                s.eta
                    .iter()
                    .flatten()
                    .map(move |&i| (i, s.rho * s.length / s.elements as f64))
            })
            .map(|(i, rho_h)| self.k[i][0] / rho_h)
            .fold(0.0, f64::max);
        f64::EPSILON * ratio / lambda
    }

    /// Number of cable unknowns.
    pub fn nh(&self) -> usize {
        self.f.nrows()
    }

    /// Dense `K` (girder + geometric + cable) and `M`.
    pub fn dense(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.ndof;
        let mut kd = DMatrix::zeros(n, n);
        let mut md = DMatrix::zeros(n, n);
        for i in 0..n {
            for d in 0..=BW.min(i) {
                kd[(i, i - d)] = self.k[i][d];
                kd[(i - d, i)] = self.k[i][d];
                md[(i, i - d)] = self.m[i][d];
                md[(i - d, i)] = self.m[i][d];
            }
        }
        if self.nh() > 0 {
            let finv = self
                .f
                .clone()
                .try_inverse()
                .expect("F is positive definite");
            kd += self.b.transpose() * finv * &self.b;
        }
        (kd, md)
    }

    /// All eigenvalues `omega^2` (ascending) and `M`-orthonormal eigenvectors (columns), dense.
    pub fn dense_eigen(&self) -> (Vec<f64>, DMatrix<f64>) {
        let (kd, md) = self.dense();
        let chol = md.cholesky().expect("M is positive definite");
        let l = chol.l();
        // C = L^-1 K L^-T
        let x = l.solve_lower_triangular(&kd).expect("L invertible");
        let c = l
            .solve_lower_triangular(&x.transpose())
            .expect("L invertible");
        let c = (&c + c.transpose()) * 0.5;
        let eig = c.symmetric_eigen();
        let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let lt = l.transpose();
        let mut vecs = DMatrix::zeros(self.ndof, self.ndof);
        for (col, &idx) in order.iter().enumerate() {
            let y = eig.eigenvectors.column(idx).into_owned();
            let phi = lt.solve_upper_triangular(&y).expect("L^T invertible");
            vecs.set_column(col, &phi);
        }
        (order.iter().map(|&i| eig.eigenvalues[i]).collect(), vecs)
    }

    /// Number of FE eigenvalues `omega^2 < lambda` (Sylvester's law of inertia).
    ///
    /// `K_tot - lambda M = A + B^T F^-1 B` with `A` banded; the bordered matrix
    /// `[[A, B^T], [B, -F]]` has inertia `In(-F) + In(A + B^T F^-1 B)`, and eliminating `A` first
    /// gives `In(A) + In(-F - B A^-1 B^T)`. Hence `neg = neg(D_A) + neg(S) - nH`.
    pub fn count_below(&self, lambda: f64) -> usize {
        let n = self.ndof;
        // Band LDL^T of A = K - lambda M (lower band, l[i][d] = L[i][i-d]).
        let mut l = vec![[0.0; BW + 1]; n];
        let mut dvec = vec![0.0; n];
        let mut neg = 0usize;
        for i in 0..n {
            for d in (1..=BW.min(i)).rev() {
                let j = i - d;
                // L[i][j] = (A[i][j] - sum_{k<j, k>=i-BW} L[i][k] L[j][k] D[k]) / D[j]
                let mut s = self.k[i][d] - lambda * self.m[i][d];
                for kk in i.saturating_sub(BW)..j {
                    if j - kk <= BW {
                        s -= l[i][i - kk] * l[j][j - kk] * dvec[kk];
                    }
                }
                l[i][d] = s / dvec[j];
            }
            let mut s = self.k[i][0] - lambda * self.m[i][0];
            for kk in i.saturating_sub(BW)..i {
                s -= l[i][i - kk] * l[i][i - kk] * dvec[kk];
            }
            dvec[i] = s;
            if s < 0.0 {
                neg += 1;
            }
        }
        let nh = self.nh();
        if nh == 0 {
            return neg;
        }
        // S = -F - B A^-1 B^T, A^-1 = L^-T D^-1 L^-1.
        let mut s = -self.f.clone();
        let mut ys: Vec<DVector<f64>> = Vec::with_capacity(nh);
        for c in 0..nh {
            // y = L^-1 b_c
            let mut y = DVector::from_iterator(n, self.b.row(c).iter().copied());
            for i in 0..n {
                let mut v = y[i];
                for d in 1..=BW.min(i) {
                    v -= l[i][d] * y[i - d];
                }
                y[i] = v;
            }
            ys.push(y);
        }
        for a in 0..nh {
            for bb in 0..=a {
                let v: f64 = (0..n).map(|i| ys[a][i] * ys[bb][i] / dvec[i]).sum();
                s[(a, bb)] -= v;
                if a != bb {
                    s[(bb, a)] -= v;
                }
            }
        }
        let neg_s = s
            .symmetric_eigenvalues()
            .iter()
            .filter(|&&e| e < 0.0)
            .count();
        // In exact arithmetic neg + neg_s >= nH; rounding next to an eigenvalue of A can break it.
        (neg + neg_s).saturating_sub(nh)
    }

    /// The `k`-th eigenvalue `omega^2` (1-based) by bisection on the inertia count.
    pub fn eigenvalue(&self, k: usize) -> f64 {
        let mut hi = 1.0;
        while self.count_below(hi) < k {
            hi *= 2.0;
            assert!(hi < 1e300, "no upper bound");
        }
        let mut lo = 0.0;
        while hi - lo > 1e-15 * hi {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.count_below(mid) >= k {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The first `count` circular frequencies by bisection.
    pub fn omegas(&self, count: usize) -> Vec<f64> {
        (1..=count).map(|k| self.eigenvalue(k).sqrt()).collect()
    }

    /// Number of FE circular frequencies below `omega`.
    pub fn count_below_omega(&self, omega: f64) -> usize {
        self.count_below(omega * omega)
    }

    /// Interpolates a field given by `(eta(span, xi), theta(span, xi))` at the nodes.
    pub fn nodal_vector(&self, mut field: impl FnMut(usize, f64) -> (f64, f64)) -> DVector<f64> {
        let mut v = DVector::zeros(self.ndof);
        for (i, mesh) in self.spans.iter().enumerate() {
            for node in 0..=mesh.elements {
                let xi = node as f64 / mesh.elements as f64;
                let (eta, theta) = field(i, xi);
                if let Some(d) = mesh.eta[node] {
                    v[d] = eta;
                }
                if let Some(d) = mesh.theta[node] {
                    v[d] = theta;
                }
            }
        }
        v
    }

    /// `M` times a vector.
    pub fn mass_times(&self, x: &DVector<f64>) -> DVector<f64> {
        let n = self.ndof;
        let mut y = DVector::zeros(n);
        for i in 0..n {
            for d in 0..=BW.min(i) {
                let j = i - d;
                y[i] += self.m[i][d] * x[j];
                if d > 0 {
                    y[j] += self.m[i][d] * x[i];
                }
            }
        }
        y
    }
}

/// Elements per span so that the highest wavenumber at `omega_max` is resolved with at least
/// `per_half_wave` elements per half wave (and at least `min` elements).
pub fn mesh_for(
    bridge: &Bridge,
    theory: &Theory,
    omega_max: f64,
    per_half_wave: f64,
    min: usize,
) -> Vec<usize> {
    (0..bridge.spans().len())
        .map(|i| {
            let sec = Section::of(bridge, i, theory);
            let k = super::model::max_wavenumber(&sec, omega_max);
            let half_waves = k * bridge.spans()[i].length / std::f64::consts::PI;
            ((half_waves * per_half_wave).ceil() as usize).max(min)
        })
        .collect()
}
