//! The support rotations of `/response` and of `/sweep` speed sweeps (issue 10 item 5): per
//! support, the track's slope `eta'` and the bending rotation `Theta` just left and just right
//! of it and their kink, and the conversion from the engine's.

use super::common::AtDto;
use crate::engine::response as resp;
use crate::engine::sweep::SweepCable;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// Histories of a support's slope or rotation, on the response's `time` [rad].
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SupportRotationHistory)]
pub struct SupportHistoryDto {
    /// Dynamic value.
    pub dynamic: Vec<f64>,
    /// Static value with the same modes (v -> 0).
    #[serde(rename = "static")]
    pub static_: Vec<f64>,
    /// Exact static value (the section's influence line, no modal truncation).
    pub static_exact: Vec<f64>,
}

/// The track's slope `eta'` or the bending rotation `Theta` on one side of a support (or their
/// kink) [rad]: positive where the deflection (positive downward) grows with `x`, so the girder
/// sagging in both spans has a negative slope just left of a support and a positive one just
/// right of it. Dynamic extremes over the forced phase and the free window.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SupportRotationValues)]
pub struct SupportValuesDto {
    /// Largest value [rad].
    pub max: f64,
    /// Where `max` occurs.
    pub max_at: AtDto,
    /// Smallest value [rad].
    pub min: f64,
    /// Where `min` occurs.
    pub min_at: AtDto,
    /// Largest static value with the same modes (v -> 0) [rad].
    pub static_max: f64,
    /// Smallest static value with the same modes (v -> 0) [rad].
    pub static_min: f64,
    /// Largest exact static value (the section's influence line by the flexibility method, no
    /// modal truncation) [rad]. Where the load crosses the support itself the exact line of
    /// `slope` jumps (with shear deformation the reaction's shear strain `Q / (k A G)` acts on
    /// the loaded side only): the extreme is then the one-sided limit.
    pub static_exact_max: f64,
    /// Smallest exact static value (as `static_exact_max`) [rad].
    pub static_exact_min: f64,
    /// Eq. (33) on the side of the larger static magnitude: `100 (max - static_max) /
    /// static_max`, or the same of the minima [percent]; omitted where that static extreme
    /// is 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplification: Option<f64>,
    /// Histories, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history: Option<SupportHistoryDto>,
}

/// One side of a support (or its kink): the track's slope and the bending rotation.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SupportRotationSide)]
pub struct SupportSideDto {
    /// The track's slope `eta' = d eta / dx` [rad] (EN 1990 A2.4.4.2.3 limits the track's
    /// rotation at the deck ends). With shear deformation it differs from `theta` by the shear
    /// strain `Q / (k A G)` (Eq. 11).
    pub slope: SupportValuesDto,
    /// The bending rotation `Theta` of the cross-section [rad] (`eta' - Q / (k A G)`).
    pub theta: SupportValuesDto,
}

/// One support: 0 the left abutment, `n` (the number of spans) the right abutment, support `j`
/// between spans `j` and `j + 1` (1-based spans).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SupportRotation)]
pub struct SupportRotationDto {
    /// The support: 0 the left abutment ... `n` the right abutment.
    #[schema(minimum = 0)]
    pub support: usize,
    /// The girder just left of the support (the right end of span `support`); omitted at the
    /// left abutment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left: Option<SupportSideDto>,
    /// The girder just right of the support (the left end of span `support + 1`); omitted at
    /// the right abutment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub right: Option<SupportSideDto>,
    /// `right - left` of each quantity at each instant (a missing side counts as 0: the track
    /// beyond an abutment is fixed): the angle through which the track turns over the support,
    /// positive where both sides sag. Between two decks (a hinged girder) it is the sum of the
    /// two deck-end rotations EN 1991-2 6.5.4.5.2 limits; its extremes are those of the sum
    /// over time, not the sum of the sides' extremes. A continuous girder's `theta` kink is 0.
    pub kink: SupportSideDto,
}

/// One quantity of a support along a speed sweep [rad] (see `SupportRotationValues`), on the
/// sweep's speeds.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SweepSupportRotationValues)]
pub struct SweepSupportValuesDto {
    /// Largest value per speed, over the forced phase and the free window (the static maximum
    /// at speed 0) [rad].
    pub max: Vec<f64>,
    /// Smallest value per speed (the static minimum at speed 0) [rad].
    pub min: Vec<f64>,
    /// Largest static value with the same modes (v -> 0) [rad].
    pub static_max: f64,
    /// Smallest static value with the same modes (v -> 0) [rad].
    pub static_min: f64,
    /// Largest exact static value (the section's influence line, no modal truncation) [rad].
    pub static_exact_max: f64,
    /// Smallest exact static value (the section's influence line, no modal truncation) [rad].
    pub static_exact_min: f64,
    /// Eq. (33) per speed on the side of the larger static magnitude [percent], 0 at speed 0;
    /// omitted where that static extreme is 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplification: Option<Vec<f64>>,
}

/// One side of a support (or its kink) along a speed sweep.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SweepSupportRotationSide)]
pub struct SweepSupportSideDto {
    /// The track's slope `eta'` [rad].
    pub slope: SweepSupportValuesDto,
    /// The bending rotation `Theta` [rad].
    pub theta: SweepSupportValuesDto,
}

/// One support along a speed sweep (see `SupportRotation` for the definitions and signs).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SweepSupportRotation)]
pub struct SweepSupportRotationDto {
    /// The support: 0 the left abutment ... `n` the right abutment.
    #[schema(minimum = 0)]
    pub support: usize,
    /// The girder just left of the support; omitted at the left abutment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left: Option<SweepSupportSideDto>,
    /// The girder just right of the support; omitted at the right abutment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub right: Option<SweepSupportSideDto>,
    /// `right - left` (a missing side 0): the angle the track turns over the support.
    pub kink: SweepSupportSideDto,
}

fn values(q: &resp::TowerQuantity) -> SupportValuesDto {
    SupportValuesDto {
        max: q.max.value,
        max_at: q.max.into(),
        min: q.min.value,
        min_at: q.min.into(),
        static_max: q.static_max.value,
        static_min: q.static_min.value,
        static_exact_max: q.static_exact_max.value,
        static_exact_min: q.static_exact_min.value,
        amplification: q.amplification,
        history: q.history.as_ref().map(|h| SupportHistoryDto {
            dynamic: h.dynamic.clone(),
            static_: h.static_modal.clone(),
            static_exact: h.static_exact.clone(),
        }),
    }
}

fn side(s: &resp::SupportSide) -> SupportSideDto {
    SupportSideDto {
        slope: values(&s.slope),
        theta: values(&s.theta),
    }
}

/// The answer's `support_rotations`: none when not computed.
pub fn support_rotations_dto(
    supports: &[resp::SupportRotationResponse],
) -> Option<Vec<SupportRotationDto>> {
    (!supports.is_empty()).then(|| {
        supports
            .iter()
            .map(|s| SupportRotationDto {
                support: s.support,
                left: s.left.as_ref().map(side),
                right: s.right.as_ref().map(side),
                kink: side(&s.kink),
            })
            .collect()
    })
}

fn sweep_values(c: &SweepCable) -> SweepSupportValuesDto {
    SweepSupportValuesDto {
        max: c.max.clone(),
        min: c.min.clone(),
        static_max: c.static_max,
        static_min: c.static_min,
        static_exact_max: c.static_exact_max,
        static_exact_min: c.static_exact_min,
        amplification: c.amplification.clone(),
    }
}

fn sweep_side(s: &resp::SupportSide<SweepCable>) -> SweepSupportSideDto {
    SweepSupportSideDto {
        slope: sweep_values(&s.slope),
        theta: sweep_values(&s.theta),
    }
}

/// A speed sweep's `support_rotations`: none when not computed.
pub fn sweep_support_rotations_dto(
    supports: &[resp::Support<SweepCable>],
) -> Option<Vec<SweepSupportRotationDto>> {
    (!supports.is_empty()).then(|| {
        supports
            .iter()
            .map(|s| SweepSupportRotationDto {
                support: s.support,
                left: s.left.as_ref().map(sweep_side),
                right: s.right.as_ref().map(sweep_side),
                kink: sweep_side(&s.kink),
            })
            .collect()
    })
}

/// The support rotations' CSV series: `(column, values)`, in the order the spec's CSV description names them (`RESPONSE_CSV`).
pub fn csv_series(supports: &[SupportRotationDto]) -> Vec<(String, &[f64])> {
    let mut out = Vec::new();
    for s in supports {
        let sides = [("left", s.left.as_ref()), ("right", s.right.as_ref())]
            .into_iter()
            .chain([("kink", Some(&s.kink))]);
        for (name, side) in sides {
            let Some(side) = side else { continue };
            for (q, v) in [("slope", &side.slope), ("theta", &side.theta)] {
                if let Some(h) = &v.history {
                    let tag = format!("support{}_{name}_{q}", s.support);
                    out.push((format!("{tag}_dynamic"), &h.dynamic[..]));
                    out.push((format!("{tag}_static"), &h.static_[..]));
                    out.push((format!("{tag}_static_exact"), &h.static_exact[..]));
                }
            }
        }
    }
    out
}

/// The support rotations' SVG panels: `(title, dynamic, static, y label)` of each side's track
/// slope and of the kink at the inner supports (the kink at an abutment is its one side).
pub fn svg_series(supports: &[SupportRotationDto]) -> Vec<(String, &[f64], &[f64], &'static str)> {
    let mut out = Vec::new();
    for s in supports {
        let inner = s.left.is_some() && s.right.is_some();
        let sides = [("left of", s.left.as_ref()), ("right of", s.right.as_ref())]
            .into_iter()
            .chain([("kink (right - left) at", inner.then_some(&s.kink))]);
        for (name, side) in sides {
            let Some(side) = side else { continue };
            let v = &side.slope;
            if let Some(h) = &v.history {
                out.push((
                    format!(
                        "Track slope {name} support {}: max {:.4e}, min {:.4e}",
                        s.support, v.max, v.min
                    ),
                    &h.dynamic[..],
                    &h.static_[..],
                    "slope eta' [rad] (+ deflection growing with x)",
                ));
            }
        }
    }
    out
}
