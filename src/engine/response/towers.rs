//! The tower tops (hinged saddles, Eqs. 7-9): the horizontal force on each tower's top, its
//! displacement and the base moment it implies.
//!
//! The towers are numbered in [`Bridge::towers`]' order, left to right: one per saddle, the
//! backstays' towers at the girder ends included (issue 11: a pier without a saddle has none).
//! A tower stands on a support; the cables on its two sides pull its top with `H_p,left`
//! towards the left and `H_p,right` towards the right ([`crate::model::SaddleTower`]'s cable
//! unknowns; a side without cable pulls with nothing), so the horizontal force on it, positive
//! to the right, is
//!
//! `F_j = H_p,right - H_p,left`
//!
//! (today's bridges: tower `j` between spans `j` and `j + 1`, `F_j = H_p,j+1 - H_p,j`),
//! and its top moves `delta_j = f_j F_j` (positive to the right) with the flexibility `f_j` the
//! cable equations use ([`crate::model::Tower::flexibility`]: Eq. 8, `L^3 / (3 E_t I_t)`;
//! Eq. 9 with an axial force `N`). This is Eq. (8)'s `delta_j+1^l = delta_j^r = -f_j (H_p,j -
//! H_p,j+1)`. The base moment of the cantilever, signed as the force, is `M_j = F_j L + N
//! delta_j = a_j F_j` with the arm `a_j = L + N f_j = L tan(K L) / (K L)`
//! ([`crate::model::Tower::moment_arm`]).
//!
//! All three are linear in the `H_p`: the engine carries one row per tower in the dense product
//! of the cable forces (modal values `H_p,j+1,m - H_p,j,m`, the exact line the same difference
//! of the [`crate::engine::statics::CableInfluence`] lines, see
//! [`super::Prepared::with_tower_tops`]); the displacement and the base moment are that row
//! times `f_j` and `a_j`, both `> 0`, so their extremes are the force's, at the same times.

use super::{CableForceResponse, Extremum, PointHistory};
use crate::model::Bridge;

/// One quantity of a tower top along a crossing (the shape of [`CableForceResponse`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TowerQuantity {
    /// Largest value over the forced phase and the free window.
    pub max: Extremum,
    /// Smallest value over the forced phase and the free window.
    pub min: Extremum,
    /// Largest static value with the same modes (`v -> 0`).
    pub static_max: Extremum,
    /// Smallest static value with the same modes.
    pub static_min: Extremum,
    /// Largest exact static value (the `H_p` influence lines, no modal truncation).
    pub static_exact_max: Extremum,
    /// Smallest exact static value.
    pub static_exact_min: Extremum,
    /// Eq. (33) on the side of the larger static magnitude, in percent (the same for the three
    /// quantities of a tower); `None` where that static extreme is 0.
    pub amplification: Option<f64>,
    /// Histories (`dynamic`, `static_modal`, `static_exact`), when asked for.
    pub history: Option<PointHistory>,
}

/// The top of one tower along a crossing.
pub type TowerTopResponse = TowerTop<TowerQuantity>;

/// The top of one tower, each quantity a `Q`: along a crossing a [`TowerQuantity`], over the
/// crossings of an envelope an [`Enveloped`](super::Enveloped) one.
#[derive(Debug, Clone, PartialEq)]
pub struct TowerTop<Q = TowerQuantity> {
    /// The tower (0-based), in [`Bridge::towers`]' order.
    pub tower: usize,
    /// The support it stands on: 0 = left abutment, ..., n = right abutment.
    pub support: usize,
    /// `f_j`, the top's horizontal flexibility (displacement per unit force).
    pub flexibility: f64,
    /// `a_j`, the base moment per unit top force (`L`, or `L tan(K L) / (K L)` with `N`).
    pub moment_arm: f64,
    /// Horizontal displacement of the top, positive to the right: `f_j F_j`.
    pub displacement: Q,
    /// Horizontal force on the top, positive to the right: `H_p,right - H_p,left`.
    pub force: Q,
    /// Base moment, signed as the force: `a_j F_j`.
    pub base_moment: Q,
}

fn scale_extremum(e: Extremum, s: f64) -> Extremum {
    Extremum {
        value: e.value * s,
        ..e
    }
}

impl From<CableForceResponse> for TowerQuantity {
    /// A cable-like row's result (its unknown aside).
    fn from(c: CableForceResponse) -> Self {
        TowerQuantity {
            max: c.max,
            min: c.min,
            static_max: c.static_max,
            static_min: c.static_min,
            static_exact_max: c.static_exact_max,
            static_exact_min: c.static_exact_min,
            amplification: c.amplification,
            history: c.history,
        }
    }
}

impl TowerQuantity {
    /// The quantity `s` times this one (`s > 0`: the extremes stay on their sides).
    fn scaled(&self, s: f64) -> TowerQuantity {
        let e = |x: Extremum| scale_extremum(x, s);
        let times = |v: &[f64]| v.iter().map(|y| y * s).collect();
        TowerQuantity {
            max: e(self.max),
            min: e(self.min),
            static_max: e(self.static_max),
            static_min: e(self.static_min),
            static_exact_max: e(self.static_exact_max),
            static_exact_min: e(self.static_exact_min),
            amplification: self.amplification,
            history: self.history.as_ref().map(|h| PointHistory {
                dynamic: times(&h.dynamic),
                static_modal: times(&h.static_modal),
                static_exact: times(&h.static_exact),
                moment: None,
                acceleration: None,
            }),
        }
    }
}

/// The tower tops from their force rows (tower `j` the `j`-th of [`Bridge::towers`]).
pub(super) fn tower_tops(bridge: &Bridge, rows: Vec<CableForceResponse>) -> Vec<TowerTopResponse> {
    rows.into_iter()
        .enumerate()
        .map(|(j, c)| {
            let t = &bridge.towers()[j];
            let (f, a) = (t.tower.flexibility(), t.tower.moment_arm());
            let force = TowerQuantity::from(c);
            TowerTopResponse {
                tower: j,
                support: t.support,
                flexibility: f,
                moment_arm: a,
                displacement: force.scaled(f),
                base_moment: force.scaled(a),
                force,
            }
        })
        .collect()
}
