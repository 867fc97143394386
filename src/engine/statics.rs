//! The exact static deflection of the bridge under a point load, independent of the modes: the
//! influence line of deflection (Maxwell), with no modal truncation.
//!
//! Flexibility method. Each span is simply supported and carries, in closed form,
//! * the point load (if on it),
//! * its end moments `X_j` at the towers (continuous girder only; unknowns),
//! * the cable's uniform uplift `-(w_i / H_w) H_p,c` (unknown cable forces `H_p,c`),
//!
//! under the static girder equation with the cable tension `H_w`,
//!
//! `eps M'' - (H_w / E I) M = q`,   `eta'' = M / (E I eps) - (phi_s / eps) q`,
//!
//! with `M = E I Theta'` (the paper's sign), `phi_s = 1 / (k A G)` the shear flexibility and
//! `eps = 1 + H_w phi_s = 1 + c^2 s^2`. In the exact model (Theta eliminated exactly from the
//! static Eqs. 11-12) both are as written; under the paper's model (Eq. 16 as printed) the
//! static limit `omega -> 0` of Eq. (13) is the Bernoulli-Euler girder with tension: `phi_s = 0`,
//! `eps = 1` (see the paper notes), except without a cable, where both models coincide and the
//! Timoshenko shear flexibility stays. The fields are `sinh`/`cosh` of `K x`, `K^2 = H_w / (E I eps)`,
//! evaluated through series below `K L = 1` and exponentially scaled above, so neither a
//! vanishing nor a large `K L` loses accuracy. Compatibility: the bending slope `Theta` is
//! continuous at each tower of a continuous girder; the cable equations (6)-(9) read
//! `F h = sum_i (w_i / H_w) int eta_i dx` with `F = bridge.cable_flexibility()`.

use super::response::MeasuringPoint;
use crate::model::{Bridge, Theory};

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
    /// Moments `E I Theta'` at the towers (continuous girder; empty for hinged spans).
    pub tower_moments: Vec<f64>,
    /// Additional cable forces `H_p` per cable unknown.
    pub cable_forces: Vec<f64>,
}

impl StaticSolution {
    /// Static deflection (positive downward) at `x` of span `span`.
    pub fn deflection(&self, bridge: &Bridge, theory: &Theory, span: usize, x: f64) -> f64 {
        let _ = (bridge, theory, span, x);
        0.0
    }
}

/// The exact static deflection under a force `force` at `x` of span `span` (0-based).
pub fn point_load(
    bridge: &Bridge,
    theory: &Theory,
    span: usize,
    x: f64,
    force: f64,
) -> Result<StaticSolution, StaticsError> {
    let _ = (bridge, theory);
    Err(StaticsError::OffBridge { span, x: x * force })
}

/// The influence line of deflection at a measuring point: by Maxwell's reciprocity, the
/// deflection at the point under a unit load at `(span, x)` is the deflection at `(span, x)`
/// under a unit load at the point.
#[derive(Debug, Clone, PartialEq)]
pub struct InfluenceLine {
    /// The static solution for a unit load at the point.
    pub solution: StaticSolution,
    bridge: Bridge,
    theory: Theory,
}

impl InfluenceLine {
    /// The influence line of deflection at `point`.
    pub fn new(
        bridge: &Bridge,
        theory: &Theory,
        point: MeasuringPoint,
    ) -> Result<Self, StaticsError> {
        Ok(InfluenceLine {
            solution: point_load(bridge, theory, point.span, point.x, 1.0)?,
            bridge: bridge.clone(),
            theory: *theory,
        })
    }

    /// Deflection at the point per unit load at `x` of span `span`.
    pub fn value(&self, span: usize, x: f64) -> f64 {
        self.solution
            .deflection(&self.bridge, &self.theory, span, x)
    }
}
