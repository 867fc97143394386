//! Where each redundant of the flexibility method sits in the unknowns `u` (issue 11):
//!
//! `u = [X (moments at the moment supports), H_p (cable unknowns), d (bearing deflections)]`.
//!
//! * `X_j` is the moment `E I Theta'` (the paper's sign, hogging positive) at a support `j`
//!   that holds one ([`Bridge::holds_moment`]: an interior support the girder is continuous
//!   over, or a clamped abutment). Its compatibility row is the jump of the bending slope
//!   there, `Theta` just left less `Theta` just right (a clamped end has one side only:
//!   `Theta = 0`, not `eta' = 0`).
//! * `H_p,c` is a cable unknown (Eqs. 4-9): its row is the cable equation `F h = sum_i (w_i /
//!   H_w) int eta_i dx` over the suspended spans whose hangers it loads; a free segment or a
//!   backstay enters through `F` only (no load integral).
//! * `d_j` is the downward deflection of an interior support on an elastic bearing of stiffness
//!   `k_j`: the spans either side move with it as rigid bodies (`d (1 - x / L)` from the left
//!   end, `d x / L` from the right), and its row is the bearing's law `R_j / k_j - d_j = 0`, with
//!   `R_j` the spans' vertical end forces at the support, `V = Q + H_w eta'` of Eq. (19b): the
//!   girder's shear and the dead-load cable tension through the hangers (the energy's boundary
//!   term; without tension the girder's shear alone). The modes engine's bearing rows take the
//!   same (`engine::global`), and with it the compatibility system is symmetric: the deflection
//!   lines are reciprocal on every bridge (`tests/it/statics_bridges.rs`). (`H_p y'`, the rest
//!   of Eq. (19b)'s force, would pair with a boundary term `y' d` in the cable equation; both
//!   are left out, as Eq. (6) is written for fixed span ends.)

use crate::model::Bridge;

/// The numbering of the redundants of one bridge (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Layout {
    /// Per support `0..=n`: the index of its moment unknown, if it holds one.
    pub(super) moment: Vec<Option<usize>>,
    /// Per support `0..=n`: the index of its deflection unknown and the bearing's flexibility
    /// `1 / k`, if it stands on an elastic bearing.
    pub(super) spring: Vec<Option<(usize, f64)>>,
    /// Number of moment unknowns (they come first).
    pub(super) nx: usize,
    /// Number of cable unknowns (after the moments).
    pub(super) nh: usize,
    /// Number of bearing deflections (last).
    pub(super) nd: usize,
}

impl Layout {
    /// The numbering of `bridge`'s redundants.
    pub(super) fn new(bridge: &Bridge) -> Self {
        let supports = bridge.spans().len() + 1;
        let mut moment = vec![None; supports];
        let moments = bridge.moment_supports();
        for (k, &j) in moments.iter().enumerate() {
            moment[j] = Some(k);
        }
        let (nx, nh) = (moments.len(), bridge.cable_unknowns());
        let mut spring = vec![None; supports];
        let springs = bridge.elastic_supports();
        for (k, &(j, stiffness)) in springs.iter().enumerate() {
            spring[j] = Some((nx + nh + k, 1.0 / stiffness));
        }
        Layout {
            moment,
            spring,
            nx,
            nh,
            nd: springs.len(),
        }
    }

    /// Every unknown: moments, cable forces, bearing deflections.
    pub(super) fn unknowns(&self) -> usize {
        self.nx + self.nh + self.nd
    }

    /// The moment unknowns of `u`.
    pub(super) fn moments<'a>(&self, u: &'a [f64]) -> &'a [f64] {
        &u[..self.nx]
    }

    /// The cable unknowns of `u`.
    pub(super) fn cables<'a>(&self, u: &'a [f64]) -> &'a [f64] {
        &u[self.nx..self.nx + self.nh]
    }

    /// The bearing deflections of `u`.
    pub(super) fn deflections<'a>(&self, u: &'a [f64]) -> &'a [f64] {
        &u[self.nx + self.nh..]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{BridgeInput, End, Ends, Girder, Span, SupportInput};

    fn span() -> Span {
        Span {
            length: 20.0,
            dead_load: 1.0,
            youngs_modulus: 2.0e8,
            shear_modulus: 8.0e7,
            moment_of_inertia: 0.01,
            area: 0.1,
            shear_coefficient: 0.8,
        }
    }

    /// Three spans, clamped left end, continuous over support 1 on a bearing, hinged at the
    /// rigid support 2: moments at supports 0 and 1, one deflection at support 1 after them.
    #[test]
    fn moments_then_cables_then_deflections() {
        let b = Bridge::new(BridgeInput {
            name: None,
            units: None,
            force_unit: None,
            gravity: 9.81,
            girder: Girder::Hinged,
            spans: vec![span(); 3],
            suspended: None,
            cable: None,
            towers: None,
            supports: Some(vec![
                SupportInput {
                    girder: Some(Girder::Continuous),
                    stiffness: Some(4.0e3),
                },
                SupportInput::default(),
            ]),
            ends: Ends {
                left: End::Clamped,
                right: End::Pinned,
            },
        })
        .unwrap();
        let l = Layout::new(&b);
        assert_eq!(l.moment, vec![Some(0), Some(1), None, None]);
        assert_eq!(l.spring, vec![None, Some((2, 1.0 / 4.0e3)), None, None]);
        assert_eq!((l.nx, l.nh, l.nd, l.unknowns()), (2, 0, 1, 3));
        let u = [1.0, 2.0, 3.0];
        assert_eq!(
            (l.moments(&u), l.cables(&u), l.deflections(&u)),
            (&u[..2], &u[2..2], &u[2..])
        );
    }
}
