//! The envelope over trains and speeds of `/sweep` (EN 1991-2 6.4.6): its request and result
//! types.

use super::common::{AtDto, at_least_one};
use super::load::AxleDto;
use super::sections::CrossingDto;
use crate::engine::response as resp;
use crate::model::{Bridge, Connection};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa::openapi::RefOr;
use utoipa::openapi::schema::Schema;

/// The schema of an envelope's `trains`: built-in train names, each at most once, at most ten,
/// or null.
fn train_names() -> RefOr<Schema> {
    serde_json::from_value(serde_json::json!({
        "type": ["array", "null"],
        "items": {"$ref": "#/components/schemas/TrainName"},
        "maxItems": 10,
        "uniqueItems": true,
        "description": "Built-in trains by name (`HSLM-A1` .. `HSLM-A10`, kN and m: the bridge must \
                        state its `force_unit`). Default: all ten, unless `custom_trains` are \
                        given. Each at most once."
    }))
    .unwrap_or_default()
}

/// A user train of an envelope.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = CustomTrain)]
pub struct CustomTrainDto {
    /// Its name in the results (unique, not a built-in name).
    #[schema(min_length = 1, max_length = 64, example = "my train")]
    pub name: String,
    /// Its axles, each its offset behind the leading axle [length] and its force [force]; at
    /// least one, at most 1000.
    #[schema(min_items = 1, max_items = 1000)]
    pub axles: Vec<AxleDto>,
}

/// The envelope over trains and speeds (the EN 1991-2 6.4.6 dynamic check): every train at
/// every speed of the grid, with the critical train and speed of each point refined between the
/// grid speeds.
#[derive(Debug, Clone, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"trains": ["HSLM-A1", "HSLM-A2"], "acceleration_limit": 3.5}))]
#[schema(as = Envelope)]
pub struct EnvelopeDto {
    /// Built-in trains by name (`HSLM-A1` .. `HSLM-A10`, kN and m: the bridge must state its
    /// `force_unit`). Default: all ten, unless `custom_trains` are given. Each at most once.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = train_names)]
    pub trains: Option<Vec<String>>,
    /// User trains, in the bridge's own units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(max_items = 20)]
    pub custom_trains: Option<Vec<CustomTrainDto>>,
    /// Also the acceleration envelope (default true: the governing criterion for railway
    /// bridges).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = true)]
    pub accelerations: Option<bool>,
    /// An acceleration limit to check against [length/s^2], > 0 (EN 1990 A2.4.4.2.1: 3.5 m/s^2
    /// on ballasted track, 5 m/s^2 on direct fastened track).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, example = 3.5)]
    pub acceleration_limit: Option<f64>,
}

/// An envelope's rule that the schema states beside [`EnvelopeDto`]'s own (see
/// [`at_least_one`]): at least one train, so that `trains` and `custom_trains` may not both
/// be empty, nor one empty and the other left out; both left out (or null) are all ten
/// built-in trains.
pub(crate) fn trains_rule() -> serde_json::Value {
    let listed = |k: &str| {
        serde_json::json!({
            "required": [k],
            "properties": {k: {"type": "array", "minItems": 1}}
        })
    };
    at_least_one(
        "Name at least one train, in `trains` or `custom_trains` (leave both out for all ten \
         built-in trains).",
        vec![
            listed("trains"),
            listed("custom_trains"),
            serde_json::json!({"properties": {
                "trains": {"type": "null"},
                "custom_trains": {"type": "null"}
            }}),
        ],
    )
}

/// A critical value of an envelope: on the grid, and refined between the grid speeds.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = Critical)]
pub struct CriticalDto {
    /// The critical train.
    pub train: String,
    /// The refined value (never below `grid_value`), in the unit of its criterion: [length]
    /// for a deflection, [percent] for an amplification, [length/s^2] for an acceleration.
    pub value: f64,
    /// The refined critical speed [length/s].
    pub speed: f64,
    /// The largest value on the grid, in the unit of `value`.
    pub grid_value: f64,
    /// The grid speed where it occurs [length/s].
    pub grid_speed: f64,
    /// The speeds searched by the refinement: the grid neighbours of `grid_speed` [length/s].
    pub bracket: [f64; 2],
    /// Single-speed evaluations spent refining [-].
    pub evaluations: usize,
}

/// The envelope at one point.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = EnvelopePoint)]
pub struct EnvelopePointDto {
    /// Span number, 1-based.
    #[schema(minimum = 1)]
    pub span: usize,
    /// Distance from the span's left end [length].
    pub x: f64,
    /// Largest dynamic deflection (forced phase and free window) [length].
    pub deflection: CriticalDto,
    /// Largest amplification, Eq. (33) [percent].
    pub amplification: CriticalDto,
    /// Largest acceleration magnitude [length/s^2] (when asked for).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<CriticalDto>,
    /// Whether the refined acceleration exceeds `acceleration_limit` (when both are given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration_exceeds_limit: Option<bool>,
    /// `deflection_table[t][k]`: dynamic maximum of train `t` at speed `k` [length].
    pub deflection_table: Vec<Vec<f64>>,
    /// `acceleration_table[t][k]`: acceleration peak [length/s^2] (when asked for).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration_table: Option<Vec<Vec<f64>>>,
}

/// The envelope's result.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = EnvelopeResult)]
pub struct EnvelopeResultDto {
    /// The grid speeds [length/s].
    pub speeds: Vec<f64>,
    /// The trains, in table order.
    pub trains: Vec<String>,
    /// The acceleration limit checked, if any [length/s^2].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration_limit: Option<f64>,
    /// Relative tolerance of the refined critical speeds (of the bracket's width).
    pub speed_tolerance: f64,
    /// What the refinement of the critical speeds spent.
    pub refinement: RefinementDto,
    /// One entry per point.
    pub points: Vec<EnvelopePointDto>,
    /// The additional horizontal cable force `H_p` (Eqs. 4-9) over the trains and grid
    /// speeds, when `cable_force` was asked for: as `/response`'s `cable_force` (one set of
    /// values for roller saddles, `spans` for hinged ones), each value the extreme over every
    /// train and grid speed [force], with `critical` naming the train and speed of each.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cable_force: Option<EnvelopeCableForceDto>,
    /// The tower tops over the trains and grid speeds, one per tower in order, when
    /// `tower_tops` was asked for (hinged saddles): as `/response`'s `tower_tops`, each value
    /// the extreme over every train and grid speed, with `critical`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tower_tops: Option<Vec<EnvelopeTowerTopDto>>,
    /// The support rotations over the trains and grid speeds, one per support in order (0 the
    /// left abutment), when `support_rotations` was asked for: as `/response`'s
    /// `support_rotations` [rad], each value the extreme over every train and grid speed, with
    /// `critical`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support_rotations: Option<Vec<EnvelopeSupportRotationDto>>,
}

/// Where the extremes of one quantity of an envelope's `cable_force`, `tower_tops` or
/// `support_rotations` occur: the train and grid speed of each (not refined between the grid
/// speeds).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = EnvelopeCritical)]
pub struct EnvelopeCriticalDto {
    /// The crossing of the largest value (`max`).
    pub max: CrossingDto,
    /// The crossing of the smallest value (`min`).
    pub min: CrossingDto,
    /// The crossing of the largest `amplification` (left out with it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplification: Option<CrossingDto>,
}

/// One quantity of an envelope's `cable_force`, `tower_tops` or `support_rotations`, in the
/// unit of its quantity (a cable force [force]; a tower top's displacement [length], force
/// [force] or base moment [force length]; a support's slope or rotation [rad]), with the signs
/// of `/response`'s: every value the extreme over every train and grid speed of the envelope.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = EnvelopeValues)]
pub struct EnvelopeValuesDto {
    /// Largest dynamic value over the trains and speeds (forced phase and free window).
    pub max: f64,
    /// Where `max` occurs along its crossing (`critical.max`).
    pub max_at: AtDto,
    /// Smallest dynamic value over the trains and speeds.
    pub min: f64,
    /// Where `min` occurs along its crossing (`critical.min`).
    pub min_at: AtDto,
    /// Largest static value with the same modes (v -> 0) over the trains.
    pub static_max: f64,
    /// Smallest static value with the same modes (v -> 0) over the trains.
    pub static_min: f64,
    /// Largest exact static value (influence lines, no modal truncation) over the trains.
    pub static_exact_max: f64,
    /// Smallest exact static value (influence lines, no modal truncation) over the trains.
    pub static_exact_min: f64,
    /// The largest Eq. (33) over the trains and speeds [percent], each crossing's on the side
    /// of its train's larger static magnitude against that train's modal static extreme;
    /// omitted where every train's static extreme is 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplification: Option<f64>,
    /// The train and speed of `max`, `min` and `amplification`.
    pub critical: EnvelopeCriticalDto,
}

/// An envelope's cable force: one set of values for roller saddles, or `spans`, one per cable
/// unknown (see `CableForce`), for hinged saddles.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
#[schema(as = EnvelopeCableForce)]
pub enum EnvelopeCableForceDto {
    /// Hinged saddles: one `H_p,i` per cable unknown.
    Hinged {
        /// One entry per cable unknown, left to right (the order of `/modes`'
        /// `cable_unknowns`).
        spans: Vec<EnvelopeValuesDto>,
    },
    /// Roller saddles: one `H_p` for the whole cable.
    Roller(EnvelopeValuesDto),
}

/// The top of one tower over an envelope's trains and speeds (see `TowerTop` for the
/// definitions and signs).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = EnvelopeTowerTop)]
pub struct EnvelopeTowerTopDto {
    /// The tower, 1-based, left to right over the towers with saddles (see `TowerTop`).
    #[schema(minimum = 1)]
    pub tower: usize,
    /// The support it stands on: 0 = the left abutment, `i` between spans `i` and `i + 1`,
    /// n = the right abutment.
    pub support: usize,
    /// The top's horizontal flexibility [length/force] (see `TowerTop`).
    pub flexibility: f64,
    /// The base moment per unit top force [length] (see `TowerTop`).
    pub moment_arm: f64,
    /// Horizontal displacement of the top [length], positive to the right.
    pub displacement: EnvelopeValuesDto,
    /// Horizontal force on the top, `H_p,right - H_p,left` [force], positive to the right.
    pub force: EnvelopeValuesDto,
    /// Tower-base bending moment [force length], signed as the force.
    pub base_moment: EnvelopeValuesDto,
}

/// One side of a support (or its kink) over an envelope's trains and speeds [rad].
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = EnvelopeSupportRotationSide)]
pub struct EnvelopeSupportSideDto {
    /// The track's slope `eta'` [rad] (see `SupportRotationSide`).
    pub slope: EnvelopeValuesDto,
    /// The bending rotation `Theta` [rad].
    pub theta: EnvelopeValuesDto,
}

/// One support over an envelope's trains and speeds (see `SupportRotation` for the
/// definitions and signs).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = EnvelopeSupportRotation)]
pub struct EnvelopeSupportRotationDto {
    /// The support: 0 the left abutment ... `n` the right abutment.
    #[schema(minimum = 0)]
    pub support: usize,
    /// The girder just left of the support; omitted at the left abutment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left: Option<EnvelopeSupportSideDto>,
    /// The girder just right of the support; omitted at the right abutment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub right: Option<EnvelopeSupportSideDto>,
    /// `right - left` of each quantity at each instant (a missing side 0): the angle the track
    /// turns over the support; its extremes over the trains and speeds.
    pub kink: EnvelopeSupportSideDto,
}

/// One enveloped quantity of the engine as the answer gives it, `trains` the envelope's names.
fn values<Q: resp::Extremes>(q: &resp::Enveloped<Q>, trains: &[String]) -> EnvelopeValuesDto {
    let e = q.value.extremes();
    let at = |x: resp::Crossing| CrossingDto {
        speed: x.speed,
        train: trains.get(x.train).cloned(),
    };
    EnvelopeValuesDto {
        max: e.max.value,
        max_at: e.max.into(),
        min: e.min.value,
        min_at: e.min.into(),
        static_max: e.static_max.value,
        static_min: e.static_min.value,
        static_exact_max: e.static_exact_max.value,
        static_exact_min: e.static_exact_min.value,
        amplification: e.amplification,
        critical: EnvelopeCriticalDto {
            max: at(q.critical.max),
            min: at(q.critical.min),
            amplification: e.amplification.map(|_| at(q.critical.amplification)),
        },
    }
}

/// An envelope's `cable_force`: none when not computed (or without a cable), one set of values
/// for roller saddles, `spans` for hinged ones.
pub fn envelope_cable_force_dto(
    bridge: &Bridge,
    cables: &[resp::Enveloped<resp::CableForceResponse>],
    trains: &[String],
) -> Option<EnvelopeCableForceDto> {
    let connection = bridge.cable()?.connection;
    let first = cables.first()?;
    Some(match connection {
        Connection::Roller => EnvelopeCableForceDto::Roller(values(first, trains)),
        Connection::Hinged => EnvelopeCableForceDto::Hinged {
            spans: cables.iter().map(|c| values(c, trains)).collect(),
        },
    })
}

/// An envelope's `tower_tops`: none when not computed.
pub fn envelope_tower_tops_dto(
    towers: &[resp::TowerTop<resp::Enveloped<resp::TowerQuantity>>],
    trains: &[String],
) -> Option<Vec<EnvelopeTowerTopDto>> {
    (!towers.is_empty()).then(|| {
        towers
            .iter()
            .map(|t| EnvelopeTowerTopDto {
                tower: t.tower + 1,
                support: t.support,
                flexibility: t.flexibility,
                moment_arm: t.moment_arm,
                displacement: values(&t.displacement, trains),
                force: values(&t.force, trains),
                base_moment: values(&t.base_moment, trains),
            })
            .collect()
    })
}

/// An envelope's `support_rotations`: none when not computed.
pub fn envelope_support_rotations_dto(
    supports: &[resp::Support<resp::Enveloped<resp::TowerQuantity>>],
    trains: &[String],
) -> Option<Vec<EnvelopeSupportRotationDto>> {
    let side =
        |s: &resp::SupportSide<resp::Enveloped<resp::TowerQuantity>>| EnvelopeSupportSideDto {
            slope: values(&s.slope, trains),
            theta: values(&s.theta, trains),
        };
    (!supports.is_empty()).then(|| {
        supports
            .iter()
            .map(|s| EnvelopeSupportRotationDto {
                support: s.support,
                left: s.left.as_ref().map(side),
                right: s.right.as_ref().map(side),
                kink: side(&s.kink),
            })
            .collect()
    })
}

/// The refinement of an envelope's critical speeds: per point and criterion the best grid
/// candidates (the best local maximum of each train over the speeds, the best 3 of them) are
/// refined between their neighbouring grid speeds, with single-speed crossings shared by all
/// points and criteria.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Refinement)]
pub struct RefinementDto {
    /// Grid candidates (train and grid speed) whose brackets were refined.
    pub candidates: usize,
    /// Single-speed crossings computed for the refinement, besides the grid's.
    pub crossings: usize,
}
