//! Many influence lines at once: the girder quantities at a list of sections
//! ([`SectionLines`]), sharing one compatibility inverse and, per section, the constant
//! contributions of the redundants.
//!
//! A unit load at `a` of span `j` gives the redundants `X(a) = -A^-1 r(a)` (support moments,
//! cable forces and bearing deflections, as in [`super::SectionInfluence`]). The quantity at section `i` (span `s`,
//! position `x`) is then `[j = s] G_q(x; a) + sum_k X_k(a) C_ik`, with `G_q` the simply
//! supported span's line of the load itself and `C_ik` the quantity at the section under a
//! unit redundant `k` alone (an end moment, the cable's uplift or a bearing's motion on span `s`),
//! computed once.
//! Each line is the same value as [`super::SectionInfluence::value`] (a test); evaluating one
//! costs the redundants of the load position (two end rotations and a deflection of span `j`,
//! a small matrix-vector product) and one closed form.

use super::{
    GirderQuantity, Piece, Redundancy, Redundants, SpanStatic, StaticsError, check_section,
    loads_on_span,
};
use crate::engine::response::MeasuringPoint;
use crate::model::{Bridge, Theory};

/// The influence lines of girder quantities at sections (see the module documentation).
#[derive(Debug, Clone)]
pub struct SectionLines {
    redundancy: Redundancy,
    /// Per line: the section and the quantity.
    lines: Vec<(MeasuringPoint, GirderQuantity)>,
    /// Per line: the quantity at its section under each unit redundant (every one of `Layout`).
    constants: Vec<Vec<f64>>,
    /// Per line: `sinh`, `cosh` of `K x` and `K (L - x)` at its section, where its span's own
    /// closed form is a product of them and of the load's ([`SectionLines::values`]).
    hyperbolic: Vec<Option<Hyperbolic>>,
}

/// `sinh(K x)`, `sinh(K (L - x))`, `cosh(K x)`, `cosh(K (L - x))` at a section.
#[derive(Debug, Clone, Copy)]
struct Hyperbolic {
    sx: f64,
    slx: f64,
    cx: f64,
    clx: f64,
}

/// Whether a span's closed forms of a point load are plain `sinh` and `cosh` of `K x` (`1 <
/// K L < 30`: neither the series below nor the exponentially scaled forms above).
fn plain(st: &SpanStatic) -> bool {
    !st.small() && st.k * st.l < 30.0
}

impl SectionLines {
    /// The lines of `lines` (each a section, 0-based span and `0 <= x <= L`, and a quantity).
    pub fn new(
        bridge: &Bridge,
        theory: &Theory,
        lines: &[(MeasuringPoint, GirderQuantity)],
    ) -> Result<Self, StaticsError> {
        for &(p, _) in lines {
            check_section(bridge, p)?;
        }
        let redundancy = Redundancy::new(bridge, theory)?;
        let (layout, nu, statics) = (
            &redundancy.layout,
            redundancy.unknowns(),
            &redundancy.statics,
        );
        // No load on the bridge: only the redundants' pieces (a load of 0 force adds none).
        let nowhere = MeasuringPoint {
            span: usize::MAX,
            x: 0.0,
        };
        let constants = lines
            .iter()
            .map(|&(p, q)| {
                (0..nu)
                    .map(|k| {
                        let mut e = vec![0.0; nu];
                        e[k] = 1.0;
                        loads_on_span(bridge, layout, p.span, &nowhere, 0.0, &e)
                            .iter()
                            .map(|(piece, c)| c * statics[p.span].quantity(q, *piece, p.x))
                            .sum()
                    })
                    .collect()
            })
            .collect();
        let hyperbolic = lines
            .iter()
            .map(|&(p, q)| {
                let st = &redundancy.statics[p.span];
                let own = matches!(
                    q,
                    GirderQuantity::Deflection | GirderQuantity::Moment | GirderQuantity::Shear
                );
                (own && plain(st)).then(|| {
                    let (k, l, x) = (st.k, st.l, p.x.clamp(0.0, st.l));
                    Hyperbolic {
                        sx: (k * x).sinh(),
                        slx: (k * (l - x)).sinh(),
                        cx: (k * x).cosh(),
                        clx: (k * (l - x)).cosh(),
                    }
                })
            })
            .collect();
        Ok(SectionLines {
            redundancy,
            lines: lines.to_vec(),
            constants,
            hyperbolic,
        })
    }

    /// Number of lines.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Line `i`'s quantity.
    pub fn quantity(&self, i: usize) -> GirderQuantity {
        self.lines[i].1
    }

    /// The redundants `X(a)` of a unit load at `x` of span `span` (support moments, cable
    /// forces, bearing deflections).
    fn redundants(&self, span: usize, x: f64) -> Redundants {
        let mut u = Redundants::zeros(self.redundancy.unknowns());
        self.redundancy.unit_load(span, x, u.as_mut());
        u
    }

    /// Line `i`'s value per unit load (downward) at `x` of span `span`.
    pub fn value(&self, i: usize, span: usize, x: f64) -> f64 {
        let x = x.clamp(0.0, self.redundancy.statics[span].l);
        let mut u = self.redundants(span, x);
        self.value_with(i, span, x, u.as_mut())
    }

    fn value_with(&self, i: usize, span: usize, x: f64, u: &[f64]) -> f64 {
        self.own(i, span, x) + self.of_redundants(i, u)
    }

    /// Line `i`'s value with the load approaching `x` of span `span` from the left
    /// (`load_left`) or the right: the one-sided limits where the line jumps (the load at the
    /// line's section: the shear, and with shear deformation the slope and rotation);
    /// [`SectionLines::value`] is the limit from the right. The redundants are continuous in
    /// the load's position, so only the span's own closed form picks a side.
    pub fn limit(&self, i: usize, span: usize, x: f64, load_left: bool) -> f64 {
        let x = x.clamp(0.0, self.redundancy.statics[span].l);
        let mut u = self.redundants(span, x);
        self.own_limit(i, span, x, load_left) + self.of_redundants(i, u.as_mut())
    }

    /// Every line's value per unit load at `x` of span `span`, into `out` (one per line). Where
    /// the span's closed forms are plain ([`plain`]), a section's own term on the loaded span
    /// is the product of its section's hyperbolic values ([`Hyperbolic`], computed once) and
    /// the load's (computed once per call), in the order [`SpanStatic::quantity`] takes them,
    /// so the same value to the last bit as [`SectionLines::value`] (a test): two `sinh` per
    /// position instead of two per section.
    pub fn values(&self, span: usize, x: f64, out: &mut [f64]) {
        let st = &self.redundancy.statics[span];
        let x = x.clamp(0.0, st.l);
        let mut u = self.redundants(span, x);
        let u = u.as_mut();
        // The load's factors: `sinh(K a)`, `sinh(K (L - a))`, `K sinh(K L)`, `sinh(K L)`.
        let load = plain(st).then(|| {
            let (k, l) = (st.k, st.l);
            let skl = (k * l).sinh();
            ((k * x).sinh(), (k * (l - x)).sinh(), k * skl, skl)
        });
        for (i, o) in out.iter_mut().enumerate() {
            let (p, q) = self.lines[i];
            *o = match (load, self.hyperbolic[i]) {
                (Some(f), Some(h)) if p.span == span => {
                    own_plain(st, q, h, f, x, p.x.clamp(0.0, st.l)) + self.of_redundants(i, u)
                }
                _ => self.value_with(i, span, x, u),
            };
        }
    }

    /// The redundants' count of a unit load (the length of [`SectionLines::add_redundants`]'
    /// sums).
    pub fn redundants_len(&self) -> usize {
        self.redundancy.unknowns()
    }

    /// Adds `force` times the redundants of a unit load at `x` of span `span` to `u`, as
    /// [`SectionLines::value`] and [`SectionLines::limit`] take them (continuous in `x`).
    pub fn add_redundants(&self, span: usize, x: f64, force: f64, u: &mut [f64]) {
        let x = x.clamp(0.0, self.redundancy.statics[span].l);
        let mut r = self.redundants(span, x);
        for (s, v) in u.iter_mut().zip(r.as_mut().iter()) {
            *s += force * v;
        }
    }

    /// Line `i`'s own term of a unit load at `x` of span `span` (the loaded span's closed
    /// form; none on another span), from the left (`load_left`) or the right where it jumps:
    /// [`SectionLines::limit`] less its redundants' terms.
    pub fn own_limit(&self, i: usize, span: usize, x: f64, load_left: bool) -> f64 {
        let x = x.clamp(0.0, self.redundancy.statics[span].l);
        let (p, q) = self.lines[i];
        if p.span == span {
            self.redundancy.statics[span].point_limit(q, x, p.x, load_left)
        } else {
            0.0
        }
    }

    /// Line `i`'s own term as [`SectionLines::value`] takes it (the limit from the right).
    pub fn own(&self, i: usize, span: usize, x: f64) -> f64 {
        let x = x.clamp(0.0, self.redundancy.statics[span].l);
        let (p, q) = self.lines[i];
        if p.span == span {
            self.redundancy.statics[span].quantity(q, Piece::Point(x), p.x)
        } else {
            0.0
        }
    }

    /// Line `i`'s redundants' terms for the redundants `u` (summed over loads, see
    /// [`SectionLines::add_redundants`]).
    pub fn of_redundants(&self, i: usize, u: &[f64]) -> f64 {
        self.constants[i]
            .iter()
            .zip(u)
            .map(|(c, u)| c * u)
            .sum::<f64>()
    }
}

/// [`SpanStatic::quantity`] of a unit point load at `a` at the section `x` (deflection, moment
/// or shear) from the section's hyperbolic values `h` and the load's `(sinh(K a), sinh(K (L -
/// a)), K sinh(K L), sinh(K L))`, each operation as the closed form's own (`d_point`, `g_k`,
/// `dg_k`).
fn own_plain(
    st: &SpanStatic,
    q: GirderQuantity,
    h: Hyperbolic,
    (sa, sla, ksl, skl): (f64, f64, f64, f64),
    a: f64,
    x: f64,
) -> f64 {
    let (k, l, ei, eps, phi) = (st.k, st.l, st.ei, st.eps, st.phi);
    let left = x <= a;
    match q {
        GirderQuantity::Deflection => {
            let (g0, gk) = if left {
                (x * (l - a) / l, h.sx * sla / ksl)
            } else {
                (a * (l - x) / l, sa * h.slx / ksl)
            };
            (g0 - gk) / (k * k) / (eps * eps * ei) + phi * g0 / eps
        }
        GirderQuantity::Moment => {
            let g = if left {
                h.sx * sla / ksl
            } else {
                sa * h.slx / ksl
            };
            g / eps
        }
        _ => {
            if left {
                h.cx * sla / skl / eps
            } else {
                -(h.clx * sa / skl) / eps
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Connection, Girder, Theory};

    /// [`SectionLines::values`] (the own closed forms from the sections' hyperbolic values) is
    /// [`SectionLines::value`] to the last bit, on the paper's bridge (`K L` 3.4 and 10.7: the
    /// plain forms), continuous or hinged, with and without shear deformation, every quantity
    /// (the slope and rotation through the closed forms themselves), the load on the section
    /// too (the shear's branch).
    #[test]
    fn values_are_value_to_the_last_bit() {
        for girder in [Girder::Hinged, Girder::Continuous] {
            let b = crate::examples::innoshima(girder, Connection::Hinged, 0.0);
            for th in [Theory::default(), Theory::bernoulli_euler()] {
                let mut lines = Vec::new();
                for (span, l) in [(0, 250.0), (1, 770.0), (2, 250.0)] {
                    for x in [0.0, 0.3 * l, 0.5 * l, l] {
                        for q in [
                            GirderQuantity::Deflection,
                            GirderQuantity::Moment,
                            GirderQuantity::Shear,
                            GirderQuantity::Slope,
                            GirderQuantity::Rotation,
                        ] {
                            lines.push((MeasuringPoint { span, x }, q));
                        }
                    }
                }
                let sl = SectionLines::new(&b, &th, &lines).unwrap();
                assert!(sl.hyperbolic.iter().any(|h| h.is_some()));
                let mut out = vec![0.0; sl.len()];
                for (span, l) in [(0, 250.0), (1, 770.0), (2, 250.0)] {
                    for a in [0.0, 0.1 * l, 0.3 * l, 0.5 * l, 0.77 * l, l] {
                        sl.values(span, a, &mut out);
                        for (i, &v) in out.iter().enumerate() {
                            assert_eq!(v.to_bits(), sl.value(i, span, a).to_bits(), "{i} {a}");
                        }
                    }
                }
            }
        }
    }
}
