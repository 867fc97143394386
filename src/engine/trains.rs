//! Trains of axle loads: the ten HSLM-A trains of EN 1991-2 Annex E (Table E.1) built in, units,
//! and the envelope over trains and speeds with the critical train and speed.
//!
//! The HSLM data (`data/hslm-a.csv`, a copy of the project's reference file) are in kN and m;
//! they may only be combined with a bridge that states its force unit (the API contract:
//! units are never mixed silently). Lengths of such a bridge are taken in metres.

use super::modes::Mode;
use super::response::{Axle, MeasuringPoint, ResponseError, ResponseOptions};
use crate::model::{Bridge, Theory};

/// A force unit a bridge can state (`force_unit`), for combining it with built-in data in kN.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ForceUnit {
    /// Newton.
    Newton,
    /// Kilonewton.
    KiloNewton,
    /// Meganewton.
    MegaNewton,
    /// Tonne-force (9.80665 kN), the paper's unit.
    TonneForce,
}

impl ForceUnit {
    /// Parses `"N"`, `"kN"`, `"MN"`, `"tf"` (case-insensitive; also "t").
    pub fn parse(s: &str) -> Option<ForceUnit> {
        match s.trim().to_ascii_lowercase().as_str() {
            "n" | "newton" => Some(ForceUnit::Newton),
            "kn" | "kilonewton" => Some(ForceUnit::KiloNewton),
            "mn" | "meganewton" => Some(ForceUnit::MegaNewton),
            "tf" | "t" | "tonne-force" | "tonf" => Some(ForceUnit::TonneForce),
            _ => None,
        }
    }

    /// The unit in newtons.
    pub fn newtons(self) -> f64 {
        match self {
            ForceUnit::Newton => 1.0,
            ForceUnit::KiloNewton => 1e3,
            ForceUnit::MegaNewton => 1e6,
            ForceUnit::TonneForce => 9806.65,
        }
    }

    /// Factor converting a force in `self` to `to`.
    pub fn to(self, to: ForceUnit) -> f64 {
        self.newtons() / to.newtons()
    }

    /// The force unit the bridge states, or an error explaining that built-in data need it.
    pub fn of_bridge(bridge: &Bridge) -> Result<ForceUnit, ResponseError> {
        match bridge.force_unit() {
            None => Err(ResponseError::Units(
                "built-in data (HSLM trains in kN and m, EN 1991-2 damping by span length in m) need a bridge \
                 that states its force unit (N, kN, MN or tf) with lengths in m"
                    .into(),
            )),
            Some(s) => ForceUnit::parse(s).ok_or_else(|| {
                ResponseError::Units(format!("unknown force unit {s:?}: use N, kN, MN or tf (lengths in m)"))
            }),
        }
    }
}

/// A train: named axles (offsets from the first axle, forces in the unit of the bridge it is
/// used with).
#[derive(Debug, Clone, PartialEq)]
pub struct Train {
    /// Name, e.g. "HSLM-A1".
    pub name: String,
    /// Axles, first at offset 0.
    pub axles: Vec<Axle>,
}

/// The names of the built-in trains: "HSLM-A1" .. "HSLM-A10".
pub fn builtin_names() -> Vec<String> {
    (1..=10).map(|k| format!("HSLM-A{k}")).collect()
}

/// A built-in train by name, in kN and m (as in EN 1991-2 Table E.1).
pub fn builtin_kn(name: &str) -> Option<Train> {
    let _ = name;
    None
}

/// A built-in train by name, its forces converted to the bridge's stated force unit; refused
/// when the bridge does not state one.
pub fn builtin_for(bridge: &Bridge, name: &str) -> Result<Train, ResponseError> {
    let unit = ForceUnit::of_bridge(bridge)?;
    let mut t = builtin_kn(name).ok_or_else(|| {
        ResponseError::InvalidLoad(format!(
            "unknown train {name:?}; built in: HSLM-A1 .. HSLM-A10"
        ))
    })?;
    let f = ForceUnit::KiloNewton.to(unit);
    for a in &mut t.axles {
        a.force *= f;
    }
    Ok(t)
}

/// The envelope at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopePoint {
    /// The point.
    pub point: MeasuringPoint,
    /// Largest dynamic deflection (forced phase and free window) over all trains and speeds.
    pub max_deflection: f64,
    /// The train and speed where it occurs.
    pub deflection_train: String,
    /// Speed of the largest deflection.
    pub deflection_speed: f64,
    /// Largest amplification (Eq. 33, percent) and where.
    pub max_amplification: f64,
    /// Train of the largest amplification.
    pub amplification_train: String,
    /// Speed of the largest amplification.
    pub amplification_speed: f64,
    /// Largest acceleration magnitude (when accelerations are asked for; else 0).
    pub max_acceleration: f64,
    /// Train of the largest acceleration.
    pub acceleration_train: String,
    /// Speed of the largest acceleration.
    pub acceleration_speed: f64,
}

/// The envelope over trains and speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// The speeds.
    pub speeds: Vec<f64>,
    /// Train names, in order.
    pub trains: Vec<String>,
    /// `deflection[t][k][p]`: dynamic maximum of train `t` at speed `k` at point `p`.
    pub deflection: Vec<Vec<Vec<f64>>>,
    /// `acceleration[t][k][p]`: acceleration peak (0 when not asked for).
    pub acceleration: Vec<Vec<Vec<f64>>>,
    /// One entry per point.
    pub points: Vec<EnvelopePoint>,
}

/// The envelope of the response over trains and speeds (parallel over trains x speeds).
pub fn envelope(
    bridge: &Bridge,
    theory: &Theory,
    modes: &[Mode],
    trains: &[Train],
    speeds: &[f64],
    points: &[MeasuringPoint],
    options: &ResponseOptions,
) -> Result<Envelope, ResponseError> {
    let _ = (bridge, theory, modes, trains, speeds, points, options);
    Err(ResponseError::InvalidOptions("not implemented yet".into()))
}
