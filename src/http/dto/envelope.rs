//! The envelope over trains and speeds of `/sweep` (EN 1991-2 6.4.6): its request and result
//! types.

use super::common::at_least_one;
use super::load::AxleDto;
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
