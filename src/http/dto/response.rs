//! `POST /response`: its request (one moving load) and response types, and the conversion of the
//! engine's extremes.

use super::bridge::{BridgeDto, TheoryDto};
use super::common::AtDto;
use super::common::{PointDto, keyed_union, object_kind};
use super::cutoff::{MaxFrequencyDto, ModeCutoffDto};
use super::load::{
    AxleDto, DampingDto, DampingUnion, LoadDistributionDto, LoadDto, TrainName, absent,
};
use crate::engine::response as resp;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use utoipa::ToSchema;
use utoipa::openapi::RefOr;
use utoipa::openapi::schema::Schema;

/// A single force `P` moving at `speed` (the paper's load).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"force": 1.0, "speed": 20.0}))]
pub struct ForceLoad {
    /// The force `P`, positive downward [force], finite.
    #[schema(example = 1.0)]
    pub force: f64,
    /// Speed `v` [length/s], > 0.
    #[schema(exclusive_minimum = 0.0, example = 20.0)]
    pub speed: f64,
    /// Not with `force`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub axles: Option<()>,
    /// Not with `force`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub train: Option<()>,
}

/// A train of axles moving at `speed`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"axles": [{"offset": 0.0, "force": 1.0}, {"offset": 10.0, "force": 1.0}], "speed": 20.0}))]
pub struct AxlesLoad {
    /// The axles, each its offset behind the leading axle [length] and its force [force]; at
    /// least one, at most 1000.
    #[schema(min_items = 1, max_items = 1000)]
    pub axles: Vec<AxleDto>,
    /// Speed `v` [length/s], > 0.
    #[schema(exclusive_minimum = 0.0, example = 20.0)]
    pub speed: f64,
    /// Not with `axles`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub force: Option<()>,
    /// Not with `axles`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub train: Option<()>,
}

/// A built-in train moving at `speed`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"train": "HSLM-A1", "speed": 70.0}))]
pub struct TrainLoad {
    /// The built-in train.
    #[schema(value_type = TrainName)]
    pub train: String,
    /// Speed `v` [length/s], > 0.
    #[schema(exclusive_minimum = 0.0, example = 70.0)]
    pub speed: f64,
    /// Not with `train`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub force: Option<()>,
    /// Not with `train`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub axles: Option<()>,
}

/// `/response`'s moving load: a single force, axles or a built-in train, told apart by the
/// property each requires, with its speed. It enters span 1 at t = 0 with the bridge at rest
/// and moves left to right.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum ResponseLoad {
    /// A single force.
    Force(ForceLoad),
    /// Axles.
    Axles(AxlesLoad),
    /// A built-in train.
    Train(TrainLoad),
}

/// The free-vibration window after the last axle has left, as a body is read: exactly one of
/// the fields (`free_window` left out: 3 fundamental periods). The spec shows
/// [`FreeWindowUnion`] (`FreeWindow`) in its place, a union of the two; this type's own schema
/// is not in the spec, only the source of theirs.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = FreeWindowFields)]
pub struct FreeWindowDto {
    /// Number of fundamental periods `2 pi / omega_1` [-], > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, maximum = 1000.0, example = 3.0)]
    pub periods: Option<f64>,
    /// Duration [s], > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, maximum = 100000.0)]
    pub seconds: Option<f64>,
}

/// The forms of a free window: their component names, the property each gives and their
/// descriptions.
const FREE_WINDOW_FORMS: [(&str, &str, &str); 2] = [
    (
        "FreeWindowByPeriods",
        "periods",
        "The free window in fundamental periods.",
    ),
    (
        "FreeWindowBySeconds",
        "seconds",
        "The free window in seconds.",
    ),
];

/// `free_window` as the schema states it: exactly one of `periods` and `seconds`, a union of
/// the two told apart by the property given (a body is read as a [`FreeWindowDto`]).
#[derive(Debug, Clone, Copy)]
pub struct FreeWindowUnion;

impl utoipa::PartialSchema for FreeWindowUnion {
    fn schema() -> RefOr<Schema> {
        keyed_union(
            "The free-vibration window after the last axle has left: exactly one of `periods` \
             and `seconds`, told apart by the property given (`free_window` left out: 3 \
             fundamental periods).",
            &FREE_WINDOW_FORMS.map(|(name, _, _)| name),
        )
    }
}

impl ToSchema for FreeWindowUnion {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("FreeWindow")
    }

    fn schemas(out: &mut Vec<(String, RefOr<Schema>)>) {
        <FreeWindowDto as ToSchema>::schemas(out);
        let fields = serde_json::to_value(<FreeWindowDto as utoipa::PartialSchema>::schema())
            .unwrap_or_default();
        for (name, own, description) in FREE_WINDOW_FORMS {
            let why = format!("Not with `{own}` (exactly one of `periods` and `seconds`)");
            out.push((
                name.to_string(),
                object_kind(&fields, description, Some(own), &why),
            ));
        }
    }
}

/// The response to one moving load at the given points (Eqs. 29-33).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ResponseRequest {
    /// The bridge.
    pub bridge: BridgeDto,
    /// The girder theory (defaults as in `/modes`; null is the default).
    #[serde(default, deserialize_with = "super::common::null_as_default")]
    #[schema(nullable)]
    pub theory: TheoryDto,
    /// Modes in the superposition (default 12 when neither limit is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, example = 12)]
    pub max_modes: Option<usize>,
    /// Only modes up to this frequency: a number [Hz], > 0, or `"en1990"` (every mode up to
    /// max(30 Hz, 1.5 f1, f3), EN 1990 A2.4.4.2.1(4)P).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_frequency: Option<MaxFrequencyDto>,
    /// The moving load (with its speed): a force, axles or a built-in train.
    #[schema(value_type = ResponseLoad)]
    pub load: LoadDto,
    /// The track's distribution of the load's axle forces along the girder (default: point
    /// forces, as in the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load_distribution: Option<LoadDistributionDto>,
    /// Measuring points, at least one.
    #[schema(min_items = 1, max_items = 100)]
    pub points: Vec<PointDto>,
    /// Damping (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<DampingUnion>)]
    pub damping: Option<DampingDto>,
    /// History samples over the forced phase, both ends included (default 401, 2..=20001).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 2, maximum = 20001, default = 401)]
    pub samples: Option<usize>,
    /// History samples over the free window (default 101, 2..=20001).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 2, maximum = 20001, default = 101)]
    pub free_samples: Option<usize>,
    /// The free-vibration window (default 3 fundamental periods).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<FreeWindowUnion>)]
    pub free_window: Option<FreeWindowDto>,
    /// Return the histories (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = true)]
    pub histories: Option<bool>,
    /// Bending moments `M = -E I Theta'` at the points, sagging positive (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = false)]
    pub moments: Option<bool>,
    /// Vertical accelerations at the points (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = false)]
    pub accelerations: Option<bool>,
    /// The additional horizontal cable force `H_p(t)` (Eqs. 4-9) in the answer's
    /// `cable_force` (default false). Refused (422 at `/cable_force`) for a bridge without a
    /// cable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = false)]
    pub cable_force: Option<bool>,
    /// The tower tops in the answer's `tower_tops` (default false): per tower, the horizontal
    /// force on its top (`H_p,i+1 - H_p,i`), its displacement and the tower-base moment
    /// (Eqs. 7-9). Hinged saddles only: refused (422 at `/tower_tops`) for roller saddles or
    /// without a cable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = false)]
    pub tower_tops: Option<bool>,
    /// Envelopes along the girder in the answer's `sections`: sections evenly spaced along
    /// every span (`per_span` or `step`), each with its deflection, moment, shear and
    /// acceleration extremes, exact static extremes and Eq. (33). Counted apart from
    /// `points`. With `format=csv` the CSV is then one row per section, with `format=svg` the
    /// figure the envelopes along the bridge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sections: Option<super::sections::SectionsDto>,
    /// The support rotations in the answer's `support_rotations` (default false): per support
    /// (0 the left abutment ... n the right one), the track's slope `eta'` and the bending
    /// rotation `Theta` just left and just right of it and their kink (right - left), each with
    /// its dynamic extremes, its modal and exact statics and Eq. (33).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = false)]
    pub support_rotations: Option<bool>,
}

/// A signed extreme value and where it occurs.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[schema(as = Extremum)]
pub struct ExtremumDto {
    /// The value, in the unit of its quantity: [force length] for a moment, [length/s^2] for an
    /// acceleration.
    pub value: f64,
    /// Time [s].
    pub time: f64,
    /// Leading-axle position [length].
    pub position: f64,
}

impl From<resp::Extremum> for ExtremumDto {
    fn from(e: resp::Extremum) -> Self {
        ExtremumDto {
            value: e.value,
            time: e.time,
            position: e.position,
        }
    }
}

/// Bending-moment extrema at a point.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[schema(as = MomentExtrema)]
pub struct MomentDto {
    /// Largest moment [force length].
    pub max: ExtremumDto,
    /// Smallest moment [force length].
    pub min: ExtremumDto,
    /// Largest magnitude of the static modal moment (same modes, `v -> 0`), signed, refined on
    /// the closed form over the load's travel [force length].
    pub static_extreme: f64,
}

/// Acceleration extrema at a point.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[schema(as = AccelerationExtrema)]
pub struct AccelerationDto {
    /// Largest downward acceleration [length/s^2].
    pub max: ExtremumDto,
    /// Largest upward acceleration (most negative) [length/s^2].
    pub min: ExtremumDto,
    /// Largest magnitude [length/s^2].
    pub peak: f64,
}

/// Histories at one point, on the response's `time`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = History)]
pub struct HistoryDto {
    /// Dynamic deflection, positive downward [length] (Eq. 29).
    pub dynamic: Vec<f64>,
    /// Static deflection with the same modes (v -> 0), the paper's broken line [length].
    #[serde(rename = "static")]
    pub static_: Vec<f64>,
    /// Exact static deflection (influence line, no modal truncation) [length].
    pub static_exact: Vec<f64>,
    /// Bending moment `M = -E I Theta'`, sagging positive, when asked for [force length].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment: Option<Vec<f64>>,
    /// Acceleration, when asked for [length/s^2].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<Vec<f64>>,
}

/// The response at one point.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = PointResponse)]
pub struct PointResponseDto {
    /// Span number, 1-based.
    #[schema(minimum = 1)]
    pub span: usize,
    /// Distance from the span's left end [length].
    pub x: f64,
    /// Maximum deflection while the load is on the bridge (forced phase), signed, positive in
    /// the load's direction [length].
    pub dynamic_max: f64,
    /// Where `dynamic_max` occurs.
    pub dynamic_max_at: AtDto,
    /// Maximum of the static (v -> 0) response with the same modes [length].
    pub static_max: f64,
    /// Where `static_max` occurs.
    pub static_max_at: AtDto,
    /// Exact static maximum (influence line, no modal truncation) [length].
    pub static_exact_max: f64,
    /// Where `static_exact_max` occurs.
    pub static_exact_max_at: AtDto,
    /// Eq. (33): `100 (dynamic_max - static_max) / static_max` [percent] (0 when static_max is 0).
    pub amplification: f64,
    /// Maximum after the load has left, over the free window `free_window` [length].
    pub free_max: f64,
    /// Where `free_max` occurs.
    pub free_max_at: AtDto,
    /// Bending-moment extrema, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment: Option<MomentDto>,
    /// Acceleration extrema, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<AccelerationDto>,
    /// Histories, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history: Option<HistoryDto>,
}

/// Histories of a cable force, on the response's `time`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = CableForceHistory)]
pub struct CableHistoryDto {
    /// Dynamic additional horizontal cable force `H_p`, positive in tension [force].
    pub dynamic: Vec<f64>,
    /// Static `H_p` with the same modes (v -> 0) [force].
    #[serde(rename = "static")]
    pub static_: Vec<f64>,
    /// Exact static `H_p` (influence line, no modal truncation) [force].
    pub static_exact: Vec<f64>,
}

/// The additional horizontal cable force `H_p(t)` (Eqs. 4-9) of a cable (roller saddles,
/// Eq. 6) or of one span's cable segment (hinged saddles, Eq. 7), positive in tension
/// [force]: `sum_m H_p,m q_m(t)` with the modes' `cable_force` per mode. Dynamic extremes over
/// the forced phase and the free window.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = CableForceValues)]
pub struct CableForceValuesDto {
    /// Largest `H_p` [force].
    pub max: f64,
    /// Where `max` occurs.
    pub max_at: AtDto,
    /// Smallest `H_p` [force].
    pub min: f64,
    /// Where `min` occurs.
    pub min_at: AtDto,
    /// Largest static `H_p` with the same modes (v -> 0) [force].
    pub static_max: f64,
    /// Smallest static `H_p` with the same modes (v -> 0) [force].
    pub static_min: f64,
    /// Largest exact static `H_p` (influence line, no modal truncation) [force].
    pub static_exact_max: f64,
    /// Smallest exact static `H_p` (influence line, no modal truncation) [force].
    pub static_exact_min: f64,
    /// Eq. (33) on the side of the larger static magnitude: `100 (max - static_max) /
    /// static_max`, or the same of the minima [percent]; omitted where that static extreme
    /// is 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplification: Option<f64>,
    /// Histories, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history: Option<CableHistoryDto>,
}

/// The cable's additional horizontal force: one set of values for roller saddles (one `H_p`
/// in the whole cable), or `spans`, one per cable unknown, for hinged saddles: one per span's
/// cable segment on the paper's bridges; with bridges as built the left backstay, the cable
/// segments left to right (free ones included) and the right backstay, the order of `/modes`'
/// `cable_unknowns`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
#[schema(as = CableForce)]
pub enum CableForceDto {
    /// Hinged saddles: one `H_p,i` per cable unknown.
    Hinged {
        /// One entry per cable unknown, left to right (on the paper's bridges one per span, span
        /// 1 first).
        spans: Vec<CableForceValuesDto>,
    },
    /// Roller saddles: one `H_p` for the whole cable.
    Roller(CableForceValuesDto),
}

/// Histories of a tower-top quantity, on the response's `time`, in the quantity's unit.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = TowerTopHistory)]
pub struct TowerHistoryDto {
    /// Dynamic value.
    pub dynamic: Vec<f64>,
    /// Static value with the same modes (v -> 0).
    #[serde(rename = "static")]
    pub static_: Vec<f64>,
    /// Exact static value (the `H_p` influence lines, no modal truncation).
    pub static_exact: Vec<f64>,
}

/// One quantity of a tower top (displacement [length], force [force] or base moment [force
/// length], see `TowerTop`), signed positive towards the tower's right-hand span (span
/// `tower + 1`). The three quantities of a tower are the force times positive constants, so their
/// extremes occur at the same times and their amplifications are equal. Dynamic extremes over
/// the forced phase and the free window.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = TowerTopValues)]
pub struct TowerValuesDto {
    /// Largest value [the quantity's unit].
    pub max: f64,
    /// Where `max` occurs.
    pub max_at: AtDto,
    /// Smallest value [the quantity's unit].
    pub min: f64,
    /// Where `min` occurs.
    pub min_at: AtDto,
    /// Largest static value with the same modes (v -> 0).
    pub static_max: f64,
    /// Smallest static value with the same modes (v -> 0).
    pub static_min: f64,
    /// Largest exact static value (the `H_p` influence lines, no modal truncation).
    pub static_exact_max: f64,
    /// Smallest exact static value (the `H_p` influence lines, no modal truncation).
    pub static_exact_min: f64,
    /// Eq. (33) on the side of the larger static magnitude: `100 (max - static_max) /
    /// static_max`, or the same of the minima [percent]; omitted where that static extreme
    /// is 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplification: Option<f64>,
    /// Histories, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history: Option<TowerHistoryDto>,
}

/// The top of one tower carrying a hinged saddle (Eqs. 7-9), on support `support`. The cable on
/// its right pulls its top with `H_p,right` to the right, the cable on its left with `H_p,left`
/// to the left (a side without cable, where the cable ends at the tower, with nothing). Every
/// quantity is positive to the right.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = TowerTop)]
pub struct TowerTopDto {
    /// The tower, 1-based, left to right over the towers with saddles: on the paper's bridges
    /// tower `i` stands between spans `i` and `i + 1`; a backstay's tower at a girder end and a
    /// pier without a saddle (`null` in `towers`) shift the numbering, which `support` states.
    #[schema(minimum = 1)]
    pub tower: usize,
    /// The support it stands on: 0 = the left abutment (a left backstay's tower), `i` between
    /// spans `i` and `i + 1`, n = the right abutment.
    pub support: usize,
    /// `f_i`, the top's horizontal flexibility [length/force]: `L_t^3 / (3 E_t I_t)` (Eq. 8),
    /// or `(L_t / N) (tan(K L_t) / (K L_t) - 1)` with `K = sqrt(N / (E_t I_t))` and an axial
    /// force `N` (Eq. 9); the flexibility of the cable equations (7) behind the modes.
    pub flexibility: f64,
    /// The base moment per unit top force [length]: `L_t`, or `L_t tan(K L_t) / (K L_t)`
    /// with `N` (`L_t + N f_i`, the second-order cantilever).
    pub moment_arm: f64,
    /// Horizontal displacement of the top [length], `delta_i = f_i F_i` (Eqs. 8-9), positive
    /// to the right.
    pub displacement: TowerValuesDto,
    /// Horizontal force on the top [force], `F_i = H_p,right - H_p,left` (the cable's on its
    /// right minus the cable's on its left; on the paper's bridges `H_p,i+1 - H_p,i`), positive
    /// to the right.
    pub force: TowerValuesDto,
    /// Tower-base bending moment [force length], `F_i L_t + N delta_i` (Eq. 8; with `N` the
    /// second-order cantilever of Eq. 9), signed as the force.
    pub base_moment: TowerValuesDto,
}

/// The response of the bridge to one moving load.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = ResponseResult)]
pub struct ResponseResponse {
    /// Modes used in the superposition.
    pub modes_used: usize,
    /// The mode cut-off used: its rule, frequency [Hz] and mode count.
    pub mode_cutoff: ModeCutoffDto,
    /// Lowest circular frequency of the modes used [rad/s].
    pub omega_1: f64,
    /// The speed [length/s].
    pub speed: f64,
    /// Duration of the forced phase, (bridge length + train length) / v [s].
    pub forced_duration: f64,
    /// Duration of the free window after it [s].
    pub free_window: f64,
    /// Samples of `time` that belong to the forced phase.
    pub forced_samples: usize,
    /// Damping ratio used per mode [-].
    pub damping_ratios: Vec<f64>,
    /// Relative time tolerance of the refined maxima.
    pub maximum_time_tolerance: f64,
    /// Sample times [s] (empty without histories).
    pub time: Vec<f64>,
    /// Leading-axle position at each sample time [length].
    pub position: Vec<f64>,
    /// One entry per requested point, in order.
    pub points: Vec<PointResponseDto>,
    /// The additional horizontal cable force, when `cable_force` was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cable_force: Option<CableForceDto>,
    /// The tower tops, one per tower in order, when `tower_tops` was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tower_tops: Option<Vec<TowerTopDto>>,
    /// The envelopes along the girder, one per section in span and x order, when `sections`
    /// was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sections: Option<Vec<super::sections::SectionDto>>,
    /// The supports, one per support in order (0 the left abutment), when `support_rotations`
    /// was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support_rotations: Option<Vec<super::supports::SupportRotationDto>>,
    /// Things accepted but ignored.
    pub warnings: Vec<String>,
}
