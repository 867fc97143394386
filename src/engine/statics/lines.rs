//! Many influence lines at once: the girder quantities at a list of sections
//! ([`SectionLines`]), sharing one compatibility inverse and, per section, the constant
//! contributions of the redundants.
//!
//! A unit load at `a` of span `j` gives the redundants `X(a) = -A^-1 r(a)` (tower moments and
//! cable forces, as in [`super::SectionInfluence`]). The quantity at section `i` (span `s`,
//! position `x`) is then `[j = s] G_q(x; a) + sum_k X_k(a) C_ik`, with `G_q` the simply
//! supported span's line of the load itself and `C_ik` the quantity at the section under a
//! unit redundant `k` alone (an end moment or the cable's uplift on span `s`), computed once.
//! Each line is the same value as [`super::SectionInfluence::value`] (a test); evaluating one
//! costs the redundants of the load position (two end rotations and a deflection of span `j`,
//! a small matrix-vector product) and one closed form.

use super::{
    GirderQuantity, Piece, SpanStatic, StaticsError, compatibility_inverse, loads_on_span,
};
use crate::engine::response::MeasuringPoint;
use crate::model::{Bridge, Girder, Theory};
use nalgebra::DMatrix;

/// The influence lines of girder quantities at sections (see the module documentation).
#[derive(Debug, Clone)]
pub struct SectionLines {
    bridge: Bridge,
    statics: Vec<SpanStatic>,
    nx: usize,
    inv: DMatrix<f64>,
    /// Per line: the section and the quantity.
    lines: Vec<(MeasuringPoint, GirderQuantity)>,
    /// Per line: the quantity at its section under each unit redundant (`nx + nh`).
    constants: Vec<Vec<f64>>,
}

impl SectionLines {
    /// The lines of `lines` (each a section, 0-based span and `0 <= x <= L`, and a quantity).
    pub fn new(
        bridge: &Bridge,
        theory: &Theory,
        lines: &[(MeasuringPoint, GirderQuantity)],
    ) -> Result<Self, StaticsError> {
        let n = bridge.spans().len();
        for (p, _) in lines {
            if p.span >= n
                || !(p.x.is_finite() && p.x >= 0.0 && p.x <= bridge.spans()[p.span].length)
            {
                return Err(StaticsError::OffBridge {
                    span: p.span,
                    x: p.x,
                });
            }
        }
        let nx = if bridge.girder() == Girder::Continuous {
            n - 1
        } else {
            0
        };
        let nh = bridge.cable_unknowns();
        let statics: Vec<SpanStatic> = (0..n).map(|i| SpanStatic::new(bridge, theory, i)).collect();
        let inv = compatibility_inverse(bridge, &statics, nx, nh)?;
        let nu = nx + nh;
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
                        loads_on_span(bridge, p.span, &nowhere, 0.0, &e[..nx], &e[nx..])
                            .iter()
                            .map(|(piece, c)| c * statics[p.span].quantity(q, *piece, p.x))
                            .sum()
                    })
                    .collect()
            })
            .collect();
        Ok(SectionLines {
            bridge: bridge.clone(),
            statics,
            nx,
            inv,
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

    /// The redundants `X(a)` of a unit load at `x` of span `span` (tower moments, then cable
    /// forces).
    fn redundants(&self, span: usize, x: f64) -> Redundants {
        let st = &self.statics[span];
        let nu = self.inv.nrows();
        let mut r = Redundants::zeros(nu);
        let rr = r.as_mut();
        if self.nx > 0 {
            let (t0, t1) = st.theta_ends(Piece::Point(x));
            if span < self.nx {
                rr[span] += t1;
            }
            if span > 0 {
                rr[span - 1] -= t0;
            }
        }
        if let Some(c) = self.bridge.cable_unknown_of_span(span) {
            let w = self.bridge.spans()[span].dead_load / self.bridge.cable_tension();
            rr[self.nx + c] -= w * st.deflection(Piece::Uniform, x);
        }
        let mut u = Redundants::zeros(nu);
        let uu = u.as_mut();
        for (i, ui) in uu.iter_mut().enumerate() {
            *ui = -(0..nu).map(|j| self.inv[(i, j)] * rr[j]).sum::<f64>();
        }
        u
    }

    /// Line `i`'s value per unit load (downward) at `x` of span `span`.
    pub fn value(&self, i: usize, span: usize, x: f64) -> f64 {
        let x = x.clamp(0.0, self.statics[span].l);
        let mut u = self.redundants(span, x);
        self.value_with(i, span, x, u.as_mut())
    }

    fn value_with(&self, i: usize, span: usize, x: f64, u: &[f64]) -> f64 {
        let (p, q) = self.lines[i];
        let own = if p.span == span {
            self.statics[span].quantity(q, Piece::Point(x), p.x)
        } else {
            0.0
        };
        own + self.constants[i]
            .iter()
            .zip(u)
            .map(|(c, u)| c * u)
            .sum::<f64>()
    }

    /// Every line's value per unit load at `x` of span `span`, into `out` (one per line).
    pub fn values(&self, span: usize, x: f64, out: &mut [f64]) {
        let x = x.clamp(0.0, self.statics[span].l);
        let mut u = self.redundants(span, x);
        let u = u.as_mut();
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.value_with(i, span, x, u);
        }
    }
}

/// Redundants of one load position: on the stack for the usual few (a 100-span bridge has
/// up to 199).
enum Redundants {
    Few([f64; 16], usize),
    Many(Vec<f64>),
}

impl Redundants {
    fn zeros(n: usize) -> Self {
        if n <= 16 {
            Redundants::Few([0.0; 16], n)
        } else {
            Redundants::Many(vec![0.0; n])
        }
    }

    fn as_mut(&mut self) -> &mut [f64] {
        match self {
            Redundants::Few(a, n) => &mut a[..*n],
            Redundants::Many(v) => v,
        }
    }
}
