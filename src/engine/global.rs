//! The whole boundary-value problem as one homogeneous linear system (the analogue of Eq. 23,
//! in the scaled basis of [`super::span`]), used to recover mode shapes at a known frequency:
//! its null space, of the dimension the count says, holds the modes.
//!
//! Unknowns: the four basis coefficients of every span, the cable forces `H_p`, then the
//! deflections of the elastic bearings. Rows: `V` = the support's deflection at both ends of every
//! span; zero moment at hinged and pinned ends, `Theta = 0` at clamped ones; slope and moment
//! continuity where the girder runs on over a support; the cable equations (6)-(9); the
//! bearings' equilibrium.

use super::quadrature;
use super::span::{ShapeTerm, SpanBasis};
use crate::model::{Bridge, Theory};
use nalgebra::DMatrix;

/// One span's part of a mode: the basis at the mode's frequency and its coefficients.
#[derive(Debug, Clone)]
pub struct SpanShape {
    /// The basis at the mode's frequency.
    pub basis: SpanBasis,
    /// Coefficients of the four basis functions.
    pub coefficients: [f64; 4],
    /// The particular solution `g H_p / (omega^2 H_w)`.
    pub particular: f64,
    /// `E I` of the span (for moments).
    pub bending_stiffness: f64,
}

impl SpanShape {
    /// Deflection `V` at `xi = x / L`.
    pub fn deflection(&self, xi: f64) -> f64 {
        self.basis.deflection_row(xi).dot(&self.coefficients) + self.particular
    }
    /// Bending slope `Theta` at `xi`.
    pub fn slope(&self, xi: f64) -> f64 {
        self.basis.values(xi).theta.dot(&self.coefficients) / self.basis.length
    }
    /// Bending moment `E I Theta'` at `xi` (the paper's sign: positive with `V'' > 0`).
    pub fn moment(&self, xi: f64) -> f64 {
        let l = self.basis.length;
        self.basis.values(xi).moment.dot(&self.coefficients) * self.bending_stiffness / (l * l)
    }
    /// The track's slope `eta' = V'` at `xi` (with shear deformation it differs from
    /// [`Self::slope`], the bending slope `Theta`).
    pub fn track_slope(&self, xi: f64) -> f64 {
        self.basis.values(xi).track_slope.dot(&self.coefficients) / self.basis.length
    }
    /// Shear force `Q = k A G (eta' - Theta)` at `xi` (Eq. 11; without shear deformation its
    /// limit, the moment balance `Q = -E I Theta'' - rho I omega^2 Theta`). With the sagging
    /// moment `M = -E I Theta'`, `dM/dx = Q` wherever rotary inertia is off.
    pub fn shear(&self, xi: f64) -> f64 {
        let l = self.basis.length;
        self.basis.values(xi).shear.dot(&self.coefficients) * self.bending_stiffness / (l * l * l)
    }
    /// All three at once.
    pub fn fields(&self, xi: f64) -> (f64, f64, f64) {
        let b = self.basis.values(xi);
        let l = self.basis.length;
        (
            b.v.dot(&self.coefficients) + self.particular,
            b.theta.dot(&self.coefficients) / l,
            b.moment.dot(&self.coefficients) * self.bending_stiffness / (l * l),
        )
    }
    /// The deflection as a sum of simple terms (for closed-form integrals).
    pub fn deflection_terms(&self) -> Vec<ShapeTerm> {
        self.basis
            .deflection_terms(&self.coefficients, self.particular)
    }
    /// Quadrature panels that resolve this shape (capped: the closed forms serve the engine; the
    /// quadrature checks them).
    pub fn panels(&self) -> usize {
        let k = self.basis.wave.kappa[0]
            .abs()
            .max(self.basis.wave.kappa[1].abs());
        (k.sqrt() / 2.0).ceil().min(20_000.0) as usize + 1
    }
    /// `int_0^L V dx`.
    pub fn integral(&self) -> f64 {
        self.basis.length * (self.basis.integral().dot(&self.coefficients) + self.particular)
    }

    /// Whether two shapes share the same basis (same span, same frequency).
    pub fn same_basis(&self, other: &SpanShape) -> bool {
        self.basis.length == other.basis.length
            && self.basis.wave.kappa == other.basis.wave.kappa
            && self.basis.slope == other.basis.slope
    }

    /// `(int_0^L V_a V_b dx, int_0^L Theta_a Theta_b dx)` in closed form; both shapes must share
    /// their basis.
    pub fn products(&self, other: &SpanShape) -> (f64, f64) {
        let (vb, tb) = other.basis.primitive_coefficients(&other.coefficients);
        self.products_with(vb, tb, other.particular)
    }

    /// As [`Self::products`] with `other` read backwards (`xi -> 1 - xi`, slope negated): the
    /// mirror image of a shape on the mirror span, which shares this span's basis.
    pub fn mirror_products(&self, other: &SpanShape) -> (f64, f64) {
        let (v, t) = other.basis.primitive_coefficients(&other.coefficients);
        let (vm, tm) = (
            self.basis.mirror_primitives(v),
            self.basis.mirror_primitives(t),
        );
        self.products_with(vm, tm.map(|x| -x), other.particular)
    }

    fn products_with(&self, vb: [f64; 4], tb: [f64; 4], cb: f64) -> (f64, f64) {
        let gram = self.basis.primitive_gram();
        let ints = self.basis.primitive_integrals();
        let (va, ta) = self.basis.primitive_coefficients(&self.coefficients);
        let (mut vv, mut tt) = (0.0, 0.0);
        for i in 0..4 {
            for k in 0..4 {
                vv += va[i] * gram[i][k] * vb[k];
                tt += ta[i] * gram[i][k] * tb[k];
            }
            vv += self.particular * ints[i] * vb[i] + cb * ints[i] * va[i];
        }
        vv += self.particular * cb;
        let l = self.basis.length;
        (vv * l, tt / l)
    }

    /// Multiplies the shape by `f`.
    pub fn scale(&mut self, f: f64) {
        for c in &mut self.coefficients {
            *c *= f;
        }
        self.particular *= f;
    }
}

/// A mode as the null space yields it: its span shapes and its cable forces `H_p`.
pub type ModeVector = (Vec<SpanShape>, Vec<f64>);

/// The global system at one frequency.
pub struct GlobalSystem {
    bases: Vec<SpanBasis>,
    gammas: Vec<f64>,
    matrix: DMatrix<f64>,
    nh: usize,
}

impl GlobalSystem {
    /// Assembles the system at `omega`.
    pub fn new(bridge: &Bridge, theory: &Theory, omega: f64) -> Self {
        let n = bridge.spans().len();
        let nh = bridge.cable_unknowns();
        let bearings = bridge.elastic_supports();
        let size = 4 * n + nh + bearings.len();
        // Column of the deflection of the bearing at support `j`, if it has one.
        let bearing_col = |j: usize| {
            bearings
                .iter()
                .position(|b| b.0 == j)
                .map(|k| 4 * n + nh + k)
        };
        let bases: Vec<SpanBasis> = (0..n)
            .map(|i| SpanBasis::of_span(bridge, i, theory, omega))
            .collect();
        // The particular solution `g H_p / (omega^2 H_w)` of a suspended span.
        let gammas: Vec<f64> = (0..n)
            .map(|i| {
                let hw = bridge.span_cable_tension(i);
                if hw > 0.0 && bridge.cable_unknown_of_span(i).is_some() {
                    bridge.gravity() / (omega * omega * hw)
                } else {
                    0.0
                }
            })
            .collect();
        let mut m = DMatrix::<f64>::zeros(size, size);
        let mut row = 0;
        let ends: Vec<_> = bases
            .iter()
            .map(|b| (b.values(0.0), b.values(1.0)))
            .collect();
        // V = the support's deflection (0, or the bearing's) at both ends of every span.
        for i in 0..n {
            for (support, vals) in [(i, &ends[i].0), (i + 1, &ends[i].1)] {
                for k in 0..4 {
                    m[(row, 4 * i + k)] = vals.v.0[k];
                }
                if let Some(c) = bridge.cable_unknown_of_span(i) {
                    m[(row, 4 * n + c)] = gammas[i];
                }
                if let Some(d) = bearing_col(support) {
                    m[(row, d)] = -1.0;
                }
                row += 1;
            }
        }
        let spans = bridge.spans();
        // The moment conditions at every support: continuity of slope and moment where the
        // girder runs on, Theta = 0 at a clamped end, M = 0 at every other span end.
        for j in 0..=n {
            let left = j.checked_sub(1);
            let right = (j < n).then_some(j);
            if bridge.holds_moment(j) {
                match (left, right) {
                    (Some(l), Some(r)) => {
                        let (sl, sr) = (&spans[l], &spans[r]);
                        for k in 0..4 {
                            m[(row, 4 * l + k)] = ends[l].1.theta.0[k] / sl.length;
                            m[(row, 4 * r + k)] = -ends[r].0.theta.0[k] / sr.length;
                            m[(row + 1, 4 * l + k)] = ends[l].1.moment.0[k]
                                * sl.bending_stiffness()
                                / (sl.length * sl.length);
                            m[(row + 1, 4 * r + k)] = -ends[r].0.moment.0[k]
                                * sr.bending_stiffness()
                                / (sr.length * sr.length);
                        }
                        row += 2;
                    }
                    (Some(l), None) => {
                        for k in 0..4 {
                            m[(row, 4 * l + k)] = ends[l].1.theta.0[k];
                        }
                        row += 1;
                    }
                    (None, Some(r)) => {
                        for k in 0..4 {
                            m[(row, 4 * r + k)] = ends[r].0.theta.0[k];
                        }
                        row += 1;
                    }
                    (None, None) => {}
                }
            } else {
                let span_ends = left
                    .map(|l| (l, &ends[l].1))
                    .into_iter()
                    .chain(right.map(|r| (r, &ends[r].0)));
                for (i, vals) in span_ends {
                    for k in 0..4 {
                        m[(row, 4 * i + k)] = vals.moment.0[k];
                    }
                    row += 1;
                }
            }
        }
        // Cable equations: F h - sum (w_i / H_w) int V_i dx = 0 over the suspended spans.
        if nh > 0 {
            let f = bridge.cable_flexibility_matrix();
            for c in 0..nh {
                for d in 0..nh {
                    m[(row + c, 4 * n + d)] += f[c * nh + d];
                }
            }
            let hw = bridge.cable_tension();
            for (i, basis) in bases.iter().enumerate() {
                let Some(c) = bridge.cable_unknown_of_span(i) else {
                    continue;
                };
                let s = &spans[i];
                let factor = s.dead_load / hw * s.length;
                let integral = basis.integral();
                for k in 0..4 {
                    m[(row + c, 4 * i + k)] -= factor * integral.0[k];
                }
                m[(row + c, 4 * n + c)] -= factor * gammas[i];
            }
            row += nh;
        }
        // Bearings: the vertical force `V = Q + H_w eta'` (the girder's shear and the cable's
        // dead-load tension through the hangers) jumps by the reaction, V_right(0) - V_left(L) = k d.
        for (k, &(j, stiffness)) in bearings.iter().enumerate() {
            let (l, r) = (j - 1, j);
            let vertical = |i: usize, vals: &super::span::BasisValues| {
                let (s, hw) = (&spans[i], bridge.span_cable_tension(i));
                let q = s.bending_stiffness() / s.length.powi(3);
                std::array::from_fn::<f64, 4, _>(|c| {
                    vals.shear.0[c] * q + hw * vals.track_slope.0[c] / s.length
                })
            };
            let (vl, vr) = (vertical(l, &ends[l].1), vertical(r, &ends[r].0));
            for c in 0..4 {
                m[(row, 4 * l + c)] = -vl[c];
                m[(row, 4 * r + c)] = vr[c];
            }
            m[(row, 4 * n + nh + k)] = -stiffness;
            row += 1;
        }
        debug_assert_eq!(row, size);
        // Row equilibration.
        for r in 0..size {
            let s = m.row(r).amax();
            if s > 0.0 {
                m.row_mut(r).scale_mut(1.0 / s);
            }
        }
        GlobalSystem {
            bases,
            gammas,
            matrix: m,
            nh,
        }
    }

    /// Number of singular values below `tol` times the largest.
    pub fn nullity(&self, tol: f64) -> usize {
        let sv = self.singular_values();
        let top = sv.max();
        sv.iter().filter(|&&x| x <= tol * top).count()
    }

    /// Singular values, with an iteration cap (nalgebra's plain call iterates without bound);
    /// on the rare stall, a tiny relative perturbation of the matrix is tried instead.
    fn svd(&self, vectors: bool) -> nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn> {
        let cap = 10_000;
        if let Some(s) = self
            .matrix
            .clone()
            .try_svd(false, vectors, f64::EPSILON, cap)
        {
            return s;
        }
        let nudged = self.matrix.map(|x| x * (1.0 + 4.0 * f64::EPSILON));
        nudged
            .clone()
            .try_svd(false, vectors, 1e3 * f64::EPSILON, cap)
            .unwrap_or_else(|| nudged.svd(false, vectors))
    }

    fn singular_values(&self) -> nalgebra::DVector<f64> {
        self.svd(false).singular_values
    }

    /// Determinant of the (row-equilibrated) system: no poles, a sign change at every simple root.
    pub fn determinant(&self) -> f64 {
        self.matrix.clone().determinant()
    }

    /// Smallest singular value relative to the largest (how far from singular the system is).
    pub fn singularity(&self) -> f64 {
        let sv = self.singular_values();
        sv.min() / sv.max()
    }

    /// Null vector of a simple root by inverse iteration on the LU factors (the matrix is singular
    /// to rounding, so two solves converge); falls back to the SVD if the factors break down.
    fn inverse_iteration(&self) -> (Vec<Vec<f64>>, f64) {
        let size = self.matrix.nrows();
        let lu = self.matrix.clone().lu();
        let mut x = nalgebra::DVector::from_fn(size, |i, _| 1.0 + 0.1 * (i as f64).sin());
        for _ in 0..3 {
            match lu.solve(&x) {
                Some(y) if y.iter().all(|v| v.is_finite()) && y.norm() > 0.0 => x = &y / y.norm(),
                _ => return self.smallest_singular_vectors(1),
            }
        }
        let residual = (&self.matrix * &x).amax();
        // A nearby second singular value slows the iteration: then take the SVD's vector.
        if residual > 1e-11 {
            return self.smallest_singular_vectors(1);
        }
        (vec![x.iter().copied().collect()], residual)
    }

    /// The `dim` right singular vectors of the smallest singular values, and the ratio of the
    /// largest of those singular values to the largest overall.
    fn smallest_singular_vectors(&self, dim: usize) -> (Vec<Vec<f64>>, f64) {
        let svd = self.svd(true);
        let v_t = svd.v_t.expect("requested");
        let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
        order.sort_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]));
        let smax = svd.singular_values.max();
        let residual = if dim > 0 {
            svd.singular_values[order[dim - 1]] / smax
        } else {
            0.0
        };
        let vectors = order
            .iter()
            .take(dim)
            .map(|&i| v_t.row(i).iter().copied().collect())
            .collect();
        (vectors, residual)
    }

    /// The `dim` right singular vectors of the smallest singular values, as shapes and cable
    /// forces, with the ratio of the largest of those singular values to the largest overall.
    pub fn null_space(&self, bridge: &Bridge, dim: usize) -> (Vec<ModeVector>, f64) {
        let n = self.bases.len();
        let (vectors, residual) = if dim == 1 {
            self.inverse_iteration()
        } else {
            self.smallest_singular_vectors(dim)
        };
        let mut out = Vec::with_capacity(dim);
        for x in vectors {
            let h: Vec<f64> = (0..self.nh).map(|c| x[4 * n + c]).collect();
            let shapes = (0..n)
                .map(|i| SpanShape {
                    basis: self.bases[i],
                    coefficients: [x[4 * i], x[4 * i + 1], x[4 * i + 2], x[4 * i + 3]],
                    particular: bridge
                        .cable_unknown_of_span(i)
                        .map_or(0.0, |c| self.gammas[i] * h[c]),
                    bending_stiffness: bridge.spans()[i].bending_stiffness(),
                })
                .collect();
            out.push((shapes, h));
        }
        (out, residual)
    }
}

/// The mass inner product of Eq. (18) weighted as the paper notes say:
/// `sum_i (w_i / g) int (V_a V_b + (I_i / A_i) Theta_a Theta_b) dx` (rotary term only when on).
pub fn mass_product(bridge: &Bridge, theory: &Theory, a: &[SpanShape], b: &[SpanShape]) -> f64 {
    weighted_product(bridge, theory, a, b, false)
}

/// The mass inner product by quadrature (an independent check of the closed form).
pub fn mass_product_quadrature(
    bridge: &Bridge,
    theory: &Theory,
    a: &[SpanShape],
    b: &[SpanShape],
) -> f64 {
    weighted_product_quadrature(bridge, theory, a, b, false)
}

/// `<a, mirror(b)>` in the mass inner product: span `i` against span `n-1-i` read backwards,
/// with the slope changing sign under the mirror.
pub fn mirror_product(bridge: &Bridge, theory: &Theory, a: &[SpanShape], b: &[SpanShape]) -> f64 {
    weighted_product(bridge, theory, a, b, true)
}

/// `I / A` of a span when rotary inertia is on, else 0: the slope's weight in the mass product.
fn rotary_weight(span: &crate::model::Span, theory: &Theory) -> f64 {
    if theory.rotary_inertia {
        span.moment_of_inertia / span.area
    } else {
        0.0
    }
}

fn weighted_product_closed(
    bridge: &Bridge,
    theory: &Theory,
    a: &[SpanShape],
    b: &[SpanShape],
    mirrored: bool,
) -> f64 {
    let n = a.len();
    a.iter()
        .enumerate()
        .map(|(i, sa)| {
            let s = &bridge.spans()[i];
            let (vv, tt) = if mirrored {
                sa.mirror_products(&b[n - 1 - i])
            } else {
                sa.products(&b[i])
            };
            bridge.mass_per_length(i) * (vv + rotary_weight(s, theory) * tt)
        })
        .sum()
}

fn weighted_product(
    bridge: &Bridge,
    theory: &Theory,
    a: &[SpanShape],
    b: &[SpanShape],
    mirrored: bool,
) -> f64 {
    let n = a.len();
    // Mirror spans of a symmetric bridge agree to 1e-9, so the closed form with this span's basis
    // serves for the mirror product even where the two bases differ in the last digits.
    if mirrored || (0..n).all(|i| a[i].same_basis(&b[i])) {
        return weighted_product_closed(bridge, theory, a, b, mirrored);
    }
    weighted_product_quadrature(bridge, theory, a, b, mirrored)
}

/// `<a, mirror(b)>` by quadrature (an independent check of the closed form).
pub fn mirror_product_quadrature(
    bridge: &Bridge,
    theory: &Theory,
    a: &[SpanShape],
    b: &[SpanShape],
) -> f64 {
    weighted_product_quadrature(bridge, theory, a, b, true)
}

fn weighted_product_quadrature(
    bridge: &Bridge,
    theory: &Theory,
    a: &[SpanShape],
    b: &[SpanShape],
    mirrored: bool,
) -> f64 {
    let n = a.len();
    let mut total = 0.0;
    for (i, (s, shape)) in bridge.spans().iter().zip(a).enumerate() {
        let j = if mirrored { n - 1 - i } else { i };
        let rot = rotary_weight(s, theory);
        let panels = shape.panels().max(b[j].panels());
        let integral = quadrature::integrate(panels, |xi| {
            let (va, ta, _) = shape.fields(xi);
            let (vb, tb) = if mirrored {
                let (v, t, _) = b[j].fields(1.0 - xi);
                (v, -t)
            } else {
                let (v, t, _) = b[j].fields(xi);
                (v, t)
            };
            va * vb + rot * ta * tb
        });
        total += bridge.mass_per_length(i) * s.length * integral;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{ModeLimit, natural_modes};
    use crate::examples::innoshima;
    use crate::model::{Connection, Girder, GirderModel};

    #[test]
    fn closed_form_products_match_quadrature() {
        for (girder, model) in [
            (Girder::Hinged, GirderModel::Paper),
            (Girder::Continuous, GirderModel::Exact),
        ] {
            let b = innoshima(girder, Connection::Hinged, 0.0);
            let th = Theory {
                model,
                ..Theory::default()
            };
            let s = natural_modes(
                &b,
                th,
                ModeLimit {
                    max_modes: Some(120),
                    max_omega: None,
                },
            )
            .unwrap();
            for m in &s.modes {
                let closed = mass_product(&b, &th, &m.spans, &m.spans);
                let quad = mass_product_quadrature(&b, &th, &m.spans, &m.spans);
                assert!(
                    (closed - 1.0).abs() < 1e-10,
                    "mode {} norm {closed}",
                    m.order
                );
                assert!(
                    (quad - closed).abs() < 1e-10,
                    "mode {}: {closed} vs {quad}",
                    m.order
                );
                let mc = mirror_product(&b, &th, &m.spans, &m.spans);
                let mq = mirror_product_quadrature(&b, &th, &m.spans, &m.spans);
                assert!(
                    (mc - mq).abs() < 1e-10,
                    "mode {} mirror: {mc} vs {mq}",
                    m.order
                );
                // A mode of a symmetric bridge is its own mirror image, up to sign.
                assert!(
                    (mc.abs() - 1.0).abs() < 1e-8,
                    "mode {} mirror {mc}",
                    m.order
                );
            }
        }
    }

    /// `df/dxi` by the fourth-order central difference inside, a second-order one-sided one at
    /// the ends.
    fn derivative(f: &dyn Fn(f64) -> f64, xi: f64, h: f64) -> f64 {
        if xi < 2.0 * h {
            (-3.0 * f(xi) + 4.0 * f(xi + h) - f(xi + 2.0 * h)) / (2.0 * h)
        } else if xi > 1.0 - 2.0 * h {
            (3.0 * f(xi) - 4.0 * f(xi - h) + f(xi - 2.0 * h)) / (2.0 * h)
        } else {
            (f(xi - 2.0 * h) - 8.0 * f(xi - h) + 8.0 * f(xi + h) - f(xi + 2.0 * h)) / (12.0 * h)
        }
    }

    /// The track slope `eta'` is the derivative of the deflection, and the shear force is
    /// `k A G (eta' - Theta)` and, in the exact model, the moment balance of Eq. (11),
    /// `Q = -E I Theta'' - rho I omega^2 Theta`: each by central differences of the shape's own
    /// deflection and moment, for the modes of the paper's bridge up to the second spectrum and
    /// beyond, in every combination of shear deformation and rotary inertia.
    #[test]
    fn track_slope_and_shear_are_the_shapes_derivatives() {
        let b = innoshima(Girder::Hinged, Connection::Hinged, 0.0);
        for model in [GirderModel::Paper, GirderModel::Exact] {
            for (shear_deformation, rotary_inertia) in
                [(true, true), (true, false), (false, true), (false, false)]
            {
                let th = Theory {
                    shear_deformation,
                    rotary_inertia,
                    model,
                };
                let s = natural_modes(
                    &b,
                    th,
                    ModeLimit {
                        max_modes: Some(60),
                        max_omega: None,
                    },
                )
                .unwrap();
                for m in s.modes.iter().step_by(3) {
                    // Scales over the whole mode (a span may be nearly still in it).
                    let scale = |f: &dyn Fn(&SpanShape, f64) -> f64| {
                        m.spans
                            .iter()
                            .flat_map(|sh| (0..=200).map(move |k| f(sh, k as f64 / 200.0).abs()))
                            .fold(0.0, f64::max)
                    };
                    let slope_scale = scale(&|sh, xi| sh.track_slope(xi));
                    let shear_scale = scale(&|sh, xi| sh.shear(xi));
                    for (i, shape) in m.spans.iter().enumerate() {
                        let span = &b.spans()[i];
                        let l = span.length;
                        let h: f64 = 1e-4;
                        for xi in [0.0f64, 0.13, 0.5, 0.77, 1.0] {
                            let dv = derivative(&|x| shape.deflection(x), xi, h) / l;
                            let eta = shape.track_slope(xi);
                            let tol = if xi == 0.0 || xi == 1.0 { 1e-4 } else { 1e-8 };
                            assert!(
                                (eta - dv).abs() <= tol * slope_scale,
                                "{th:?} mode {} span {i} xi {xi}: eta' {eta} vs {dv}",
                                m.order
                            );
                            let q = shape.shear(xi);
                            if shear_deformation {
                                let direct = span.shear_stiffness() * (eta - shape.slope(xi));
                                assert!(
                                    (q - direct).abs() <= 1e-6 * shear_scale,
                                    "{th:?} mode {} span {i} xi {xi}: Q {q} vs kAG(eta' - Theta) {direct}",
                                    m.order
                                );
                            }
                            if model == GirderModel::Exact || !shear_deformation {
                                let dm = derivative(&|x| shape.moment(x), xi, h) / l;
                                let rho_i = if rotary_inertia {
                                    b.mass_per_length(i) * span.moment_of_inertia / span.area
                                } else {
                                    0.0
                                };
                                let balance = -dm - rho_i * m.omega * m.omega * shape.slope(xi);
                                assert!(
                                    (q - balance).abs() <= tol * shear_scale,
                                    "{th:?} mode {} span {i} xi {xi}: Q {q} vs the moment balance {balance}",
                                    m.order
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}
