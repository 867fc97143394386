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
    GirderQuantity, Piece, Redundancy, Redundants, StaticsError, check_section, loads_on_span,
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
        Ok(SectionLines {
            redundancy,
            lines: lines.to_vec(),
            constants,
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
        let (p, q) = self.lines[i];
        let own = if p.span == span {
            self.redundancy.statics[span].quantity(q, Piece::Point(x), p.x)
        } else {
            0.0
        };
        own + self.constants[i]
            .iter()
            .zip(u)
            .map(|(c, u)| c * u)
            .sum::<f64>()
    }

    /// Line `i`'s value with the load approaching `x` of span `span` from the left
    /// (`load_left`) or the right: the one-sided limits where the line jumps (the load at the
    /// line's section: the shear, and with shear deformation the slope and rotation);
    /// [`SectionLines::value`] is the limit from the right. The redundants are continuous in
    /// the load's position, so only the span's own closed form picks a side.
    pub fn limit(&self, i: usize, span: usize, x: f64, load_left: bool) -> f64 {
        let x = x.clamp(0.0, self.redundancy.statics[span].l);
        let mut u = self.redundants(span, x);
        let (p, q) = self.lines[i];
        let own = if p.span == span {
            self.redundancy.statics[span].point_limit(q, x, p.x, load_left)
        } else {
            0.0
        };
        own + self.constants[i]
            .iter()
            .zip(u.as_mut().iter())
            .map(|(c, u)| c * u)
            .sum::<f64>()
    }

    /// Every line's value per unit load at `x` of span `span`, into `out` (one per line).
    pub fn values(&self, span: usize, x: f64, out: &mut [f64]) {
        let x = x.clamp(0.0, self.redundancy.statics[span].l);
        let mut u = self.redundants(span, x);
        let u = u.as_mut();
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.value_with(i, span, x, u);
        }
    }
}
