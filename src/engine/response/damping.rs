//! Viscous modal damping: one ratio, one per mode, or the lower bounds of EN 1991-2 Table 6.6.

use super::ResponseError;
use crate::model::Bridge;

/// Bridge types of EN 1991-2 Table 6.6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BridgeType {
    /// Steel and composite: `zeta = 0.5 + 0.125 (20 - L)` % below 20 m, 0.5 % above.
    SteelComposite,
    /// Prestressed concrete: `1.0 + 0.07 (20 - L)` % below 20 m, 1.0 % above.
    PrestressedConcrete,
    /// Filler beam and reinforced concrete: `1.5 + 0.07 (20 - L)` % below 20 m, 1.5 % above.
    FillerBeamReinforcedConcrete,
}

/// Viscous modal damping (the paper has none: assumption 4).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Damping {
    /// Undamped, as in the paper.
    #[default]
    None,
    /// One ratio `zeta` (fraction of critical, `0 <= zeta < 1`) for every mode.
    Ratio(f64),
    /// One ratio per mode, in the order of the modes given (as many as modes).
    PerMode(Vec<f64>),
    /// EN 1991-2 Table 6.6 lower bound by span length in metres (requires a bridge that states
    /// its units, see [`super::trains::ForceUnit`]); `span_length` defaults to the longest span.
    En1991 {
        /// The bridge type of Table 6.6.
        bridge_type: BridgeType,
        /// Span length `L` in m; `None`: the bridge's longest span.
        span_length: Option<f64>,
    },
}

/// EN 1991-2 Table 6.6 lower-bound damping ratio (fraction of critical) for span length `l` (m).
pub fn en1991_damping_ratio(bridge_type: BridgeType, l: f64) -> f64 {
    let short = (20.0 - l).max(0.0);
    let percent = match bridge_type {
        BridgeType::SteelComposite => 0.5 + 0.125 * short,
        BridgeType::PrestressedConcrete => 1.0 + 0.07 * short,
        BridgeType::FillerBeamReinforcedConcrete => 1.5 + 0.07 * short,
    };
    percent / 100.0
}

impl Damping {
    /// The damping ratio of each of `n` modes; EN 1991-2 needs a bridge that states its units.
    pub fn ratios(&self, bridge: &Bridge, n: usize) -> Result<Vec<f64>, ResponseError> {
        let check = |z: f64| {
            if z.is_finite() && (0.0..1.0).contains(&z) {
                Ok(z)
            } else {
                Err(ResponseError::InvalidDamping(format!(
                    "ratio must be in [0, 1), got {z}"
                )))
            }
        };
        match self {
            Damping::None => Ok(vec![0.0; n]),
            Damping::Ratio(z) => Ok(vec![check(*z)?; n]),
            Damping::PerMode(v) => {
                if v.len() != n {
                    return Err(ResponseError::InvalidDamping(format!(
                        "{} ratios given for {n} modes",
                        v.len()
                    )));
                }
                v.iter().map(|z| check(*z)).collect()
            }
            Damping::En1991 {
                bridge_type,
                span_length,
            } => {
                crate::engine::trains::ForceUnit::of_bridge(bridge)?;
                let l = match span_length {
                    Some(l) if l.is_finite() && *l > 0.0 => *l,
                    Some(l) => {
                        return Err(ResponseError::InvalidDamping(format!(
                            "span length must be > 0, got {l}"
                        )));
                    }
                    None => bridge.spans().iter().map(|s| s.length).fold(0.0, f64::max),
                };
                Ok(vec![en1991_damping_ratio(*bridge_type, l); n])
            }
        }
    }
}
