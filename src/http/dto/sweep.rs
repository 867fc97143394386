//! Request and response types of `POST /response` and `POST /sweep` (moving loads), and their
//! conversion to the engine's types.

use crate::http::dto::bridge::{BridgeDto, PointDto, TheoryDto};
use crate::engine::response as resp;
use crate::engine::trains;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use utoipa::ToSchema;
use utoipa::openapi::RefOr;
use utoipa::openapi::schema::{ObjectBuilder, Schema, SchemaType, Type};

/// One axle of a train: its distance behind the leading axle and its force.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Axle)]
pub struct AxleDto {
    /// Distance behind the leading axle [length], >= 0 (the leading axle has 0).
    #[schema(minimum = 0.0, example = 0.0)]
    pub offset: f64,
    /// Force, positive downward [force], finite.
    #[schema(example = 1.0)]
    pub force: f64,
}

/// The moving load as a body is read: at most one each of `force`, `axles`, `train` and
/// `speed`. The schema states the rules in full (exactly one kind; `speed` required by
/// `/response`, absent in `/sweep`): see [`ResponseLoad`] and [`SweepLoad`], which the spec
/// shows in this type's place. Not itself in the spec.
#[derive(Debug, Clone, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Load)]
pub struct LoadDto {
    /// A single force `P`, positive downward [force].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 1.0)]
    pub force: Option<f64>,
    /// Axles of a train, each its offset [length] and force [force].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(max_items = 1000)]
    pub axles: Option<Vec<AxleDto>>,
    /// A built-in train, `HSLM-A1` .. `HSLM-A10` (EN 1991-2 Annex E, kN and m): the bridge must
    /// state its `force_unit` with lengths in m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = "HSLM-A1")]
    pub train: Option<String>,
    /// Speed `v` [length/s], > 0. Required by `/response`; not allowed in `/sweep` (use
    /// `speeds` or `alpha` there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, example = 20.0)]
    pub speed: Option<f64>,
}

// ---------------------------------------------------------------------------------------------
// The load as the schema states it
// ---------------------------------------------------------------------------------------------
//
// A body is read into the flat `LoadDto`; the types below exist for the spec only. They state
// the rules JSON Schema can express, so that a generated client and a schema fuzzer know them:
// exactly one of `force`, `axles` and `train`, told apart by the property each requires (as
// every body did before: no tag), `speed` required by `/response` and absent from `/sweep`'s
// load. The schema check (`validate`) enforces them before serde reads the body, and keeps the
// error pointers per field (`/load/force`) by checking a load against the kind whose property
// it gives. The other kinds' properties may be given as null, which means absent (one rule for
// null).

/// A built-in train: `HSLM-A1` .. `HSLM-A10` (EN 1991-2 Annex E, Table E.1; kN and m, so the
/// bridge must state its `force_unit` with lengths in m).
#[derive(Debug, Clone, Copy)]
pub struct TrainName;

impl utoipa::PartialSchema for TrainName {
    fn schema() -> RefOr<Schema> {
        ObjectBuilder::new()
            .schema_type(SchemaType::Type(Type::String))
            .enum_values(Some(trains::builtin_names()))
            .description(Some(
                "A built-in train, `HSLM-A1` .. `HSLM-A10` (EN 1991-2 Annex E, Table E.1, in kN \
                 and m): the bridge must state its `force_unit`, with lengths in m.",
            ))
            .examples([serde_json::json!("HSLM-A1")])
            .into()
    }
}

impl ToSchema for TrainName {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("TrainName")
    }
}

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

/// A ratio of critical damping [-], `0 <= ratio < 1`.
#[derive(Debug, Clone, Copy)]
pub struct DampingRatio;

impl utoipa::PartialSchema for DampingRatio {
    fn schema() -> RefOr<Schema> {
        ObjectBuilder::new()
            .schema_type(SchemaType::Type(Type::Number))
            .format(Some(utoipa::openapi::SchemaFormat::KnownFormat(
                utoipa::openapi::KnownFormat::Double,
            )))
            .minimum(Some(0.0))
            .exclusive_maximum(Some(1.0))
            .description(Some("A ratio of critical damping [-], `0 <= ratio < 1`."))
            .examples([serde_json::json!(0.01)])
            .into()
    }
}

impl ToSchema for DampingRatio {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("DampingRatio")
    }
}

/// The section study's `r = sqrt(I_ref / (A L_ref^2))` [-], > 0.
#[derive(Debug, Clone, Copy)]
pub struct SlendernessRatio;

impl utoipa::PartialSchema for SlendernessRatio {
    fn schema() -> RefOr<Schema> {
        ObjectBuilder::new()
            .schema_type(SchemaType::Type(Type::Number))
            .format(Some(utoipa::openapi::SchemaFormat::KnownFormat(
                utoipa::openapi::KnownFormat::Double,
            )))
            .exclusive_minimum(Some(0.0))
            .description(Some(
                "The section study's slenderness `r = sqrt(I_ref / (A L_ref^2))` [-], > 0 (the \
                 paper: 0.002 to 0.05).",
            ))
            .examples([serde_json::json!(0.01)])
            .into()
    }
}

impl ToSchema for SlendernessRatio {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("SlendernessRatio")
    }
}

/// The schema of a property that belongs to another kind of load: only `null` (= absent).
fn absent() -> ObjectBuilder {
    ObjectBuilder::new()
        .schema_type(SchemaType::Type(Type::Null))
        .description(Some(
            "Belongs to another kind of load: leave it out (null is accepted as absent).",
        ))
}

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

/// A single force `P` (the paper's load), at the sweep's speeds.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"force": 1.0}))]
pub struct SweepForceLoad {
    /// The force `P`, positive downward [force], finite.
    #[schema(example = 1.0)]
    pub force: f64,
    /// Not with `force`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub axles: Option<()>,
    /// Not with `force`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub train: Option<()>,
    /// A sweep takes its speeds from `speeds` or `alpha` at the top level: leave it out (null
    /// is accepted as absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = no_speed)]
    pub speed: Option<()>,
}

/// Axles, at the sweep's speeds.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepAxlesLoad {
    /// The axles, each its offset behind the leading axle [length] and its force [force]; at
    /// least one, at most 1000.
    #[schema(min_items = 1, max_items = 1000)]
    pub axles: Vec<AxleDto>,
    /// Not with `axles`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub force: Option<()>,
    /// Not with `axles`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub train: Option<()>,
    /// A sweep takes its speeds from `speeds` or `alpha` at the top level: leave it out (null
    /// is accepted as absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = no_speed)]
    pub speed: Option<()>,
}

/// A built-in train, at the sweep's speeds.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepTrainLoad {
    /// The built-in train.
    #[schema(value_type = TrainName)]
    pub train: String,
    /// Not with `train`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub force: Option<()>,
    /// Not with `train`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = absent)]
    pub axles: Option<()>,
    /// A sweep takes its speeds from `speeds` or `alpha` at the top level: leave it out (null
    /// is accepted as absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = no_speed)]
    pub speed: Option<()>,
}

/// The schema of a load's `speed` in a sweep: only `null` (= absent).
fn no_speed() -> ObjectBuilder {
    ObjectBuilder::new()
        .schema_type(SchemaType::Type(Type::Null))
        .description(Some(
            "Not in a sweep: its speeds are `speeds` or `alpha` at the top level (null is \
             accepted as absent).",
        ))
}

/// `/sweep`'s moving load, without a speed (the sweep's `speeds` or `alpha` give them): a
/// single force, axles or a built-in train, told apart by the property each requires.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum SweepLoad {
    /// A single force.
    Force(SweepForceLoad),
    /// Axles.
    Axles(SweepAxlesLoad),
    /// A built-in train.
    Train(SweepTrainLoad),
}

// ---------------------------------------------------------------------------------------------
// The sweep's result as the schema states it
// ---------------------------------------------------------------------------------------------
//
// One schema per job, each with the fields that job always writes, required, told apart by
// `kind` (a discriminator). The body is written from the flat `SweepResponse`; a test checks
// that every served result fits its kind's schema.

/// The schema of a `kind` tag that has the one value `value`.
fn kind_tag(value: &'static str) -> ObjectBuilder {
    ObjectBuilder::new()
        .schema_type(SchemaType::Type(Type::String))
        .enum_values(Some([value]))
        .description(Some("Which job this is the result of."))
}

fn speed_sweep_tag() -> ObjectBuilder {
    kind_tag("speed_sweep")
}
fn envelope_tag() -> ObjectBuilder {
    kind_tag("envelope")
}
fn study_tag() -> ObjectBuilder {
    kind_tag("study")
}

/// The result of a speed sweep: Eq. (33) against speed or alpha, per point.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct SpeedSweepResult {
    /// `speed_sweep`.
    #[schema(schema_with = speed_sweep_tag)]
    pub kind: String,
    /// Modes used in the superposition.
    pub modes_used: usize,
    /// The mode cut-off used: its rule, frequency [Hz] and mode count.
    pub mode_cutoff: crate::http::cutoff::ModeCutoffDto,
    /// Lowest circular frequency of the modes used [rad/s].
    pub omega_1: f64,
    /// Span in which alpha is defined, 1-based.
    #[schema(minimum = 1)]
    pub alpha_span: usize,
    /// alpha per unit speed, `mu_r(omega_1) / (L_r omega_1)` [s/length].
    pub alpha_per_speed: f64,
    /// The definition of alpha, stated.
    pub alpha_definition: String,
    /// Per point.
    pub points: Vec<SweepPointDto>,
    /// The additional horizontal cable force, when `cable_force` was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cable_force: Option<SweepCableForceDto>,
    /// Things accepted but ignored.
    pub warnings: Vec<String>,
}

/// The result of an envelope over trains and speeds.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct EnvelopeSweepResult {
    /// `envelope`.
    #[schema(schema_with = envelope_tag)]
    pub kind: String,
    /// Modes used in the superposition.
    pub modes_used: usize,
    /// The mode cut-off used: its rule, frequency [Hz] and mode count.
    pub mode_cutoff: crate::http::cutoff::ModeCutoffDto,
    /// Lowest circular frequency of the modes used [rad/s].
    pub omega_1: f64,
    /// Always empty: the envelope's points are in `envelope.points`.
    #[schema(max_items = 0)]
    pub points: Vec<SweepPointDto>,
    /// The envelope.
    pub envelope: EnvelopeResultDto,
    /// Things accepted but ignored.
    pub warnings: Vec<String>,
}

/// The result of the section study of Figs. 5-7.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct StudySweepResult {
    /// `study`.
    #[schema(schema_with = study_tag)]
    pub kind: String,
    /// Always empty: the study's curves are in `study.curves`.
    #[schema(max_items = 0)]
    pub points: Vec<SweepPointDto>,
    /// The section study.
    pub study: StudyResultDto,
    /// Things accepted but ignored.
    pub warnings: Vec<String>,
}

/// `/sweep`'s result: one of the three kinds, told apart by `kind` (`speed_sweep`, `envelope`,
/// `study`).
#[derive(Debug, Clone, Copy)]
pub struct SweepResultUnion;

impl utoipa::PartialSchema for SweepResultUnion {
    fn schema() -> RefOr<Schema> {
        use utoipa::openapi::Ref;
        use utoipa::openapi::schema::{Discriminator, OneOfBuilder};
        let kinds = [
            ("speed_sweep", "SpeedSweepResult"),
            ("envelope", "EnvelopeSweepResult"),
            ("study", "StudySweepResult"),
        ];
        let mut one = OneOfBuilder::new().description(Some(
            "A sweep's result: a speed sweep, an envelope or the section study, told apart by \
             `kind`.",
        ));
        for (_, name) in kinds {
            one = one.item(Ref::from_schema_name(name));
        }
        one.discriminator(Some(Discriminator::with_mapping(
            "kind",
            kinds.map(|(k, name)| (k, format!("#/components/schemas/{name}"))),
        )))
        .into()
    }
}

impl ToSchema for SweepResultUnion {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("SweepResult")
    }
}

/// EN 1991-2 Table 6.6 bridge types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
#[schema(as = BridgeType)]
pub enum BridgeTypeDto {
    /// Steel and composite.
    SteelComposite,
    /// Prestressed concrete.
    PrestressedConcrete,
    /// Filler beam and reinforced concrete.
    FillerBeamReinforcedConcrete,
}

/// EN 1991-2 damping by span length (needs a bridge with lengths in m and a stated force unit).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = En1991)]
pub struct En1991Dto {
    /// The bridge type of Table 6.6.
    pub bridge_type: BridgeTypeDto,
    /// Span length `L` [m]; default the longest span.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0)]
    pub span_length: Option<f64>,
}

/// Viscous modal damping: at most one of the fields (none: undamped, as in the paper).
#[derive(Debug, Clone, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Damping)]
pub struct DampingDto {
    /// One ratio of critical damping for every mode [-], `0 <= ratio < 1`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, exclusive_maximum = 1.0, example = 0.01)]
    pub ratio: Option<f64>,
    /// One ratio per mode, in mode order (as many as modes used) [-], each `0 <= ratio < 1`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Vec<DampingRatio>>)]
    pub per_mode: Option<Vec<f64>>,
    /// EN 1991-2 Table 6.6 lower bound.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub en1991: Option<En1991Dto>,
}

/// The free-vibration window after the last axle has left: at most one field (default 3
/// fundamental periods).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = FreeWindow)]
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

/// The longitudinal distribution of axle loads by the track (EN 1991-2 6.3.6), applied to every
/// axle of the load (or of every train of an envelope). Either part may be given; with both,
/// each axle's force goes to three rail supports and each of those is spread over its patch.
/// The response stays the closed form: three point forces per axle, and a uniform patch as the
/// difference of its edges under the running integral of each mode. With a distribution, time
/// counts from the front of the distributed load reaching the bridge (`rail_support_spacing`
/// plus half a `patch_length` ahead of the leading axle), and positions are that front's.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = LoadDistribution)]
pub struct LoadDistributionDto {
    /// By the rail (EN 1991-2 6.3.6.1, Fig. 6.4): each axle's force `P` over three rail
    /// supports (sleepers) this far apart [length], > 0, as `P/4, P/2, P/4`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, maximum = 1000.0, example = 0.6)]
    pub rail_support_spacing: Option<f64>,
    /// By sleepers and ballast (EN 1991-2 6.3.6.2, Fig. 6.5): each force (each rail support's,
    /// with `rail_support_spacing`) spread uniformly over this length [length], > 0, centred
    /// on it; for example a sleeper's width plus half the ballast's depth below it (4:1 on
    /// either side).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0, maximum = 1000.0, example = 0.6)]
    pub patch_length: Option<f64>,
}

/// The response to one moving load at the given points (Eqs. 29-33).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ResponseRequest {
    /// The bridge.
    pub bridge: BridgeDto,
    /// The girder theory (defaults as in `/modes`; null is the default).
    #[serde(default, deserialize_with = "crate::http::dto::bridge::null_as_default")]
    #[schema(nullable)]
    pub theory: TheoryDto,
    /// Modes in the superposition (default 12 when neither limit is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, example = 12)]
    pub max_modes: Option<usize>,
    /// Only modes up to this frequency: a number [Hz], > 0, or `"en1990"` (every mode up to
    /// max(30 Hz, 1.5 f1, f3), EN 1990 A2.4.4.2.1(4)P).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_frequency: Option<crate::http::cutoff::MaxFrequencyDto>,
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
    pub free_window: Option<FreeWindowDto>,
    /// Return the histories (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = true)]
    pub histories: Option<bool>,
    /// Bending moments `E I Theta'` at the points (default false).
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
}

/// Where an extreme value occurs.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[schema(as = Occurrence)]
pub struct AtDto {
    /// Time since the first axle entered span 1 [s].
    pub time: f64,
    /// Position of the leading axle from the bridge's left end [length], `v t`.
    pub position: f64,
}

impl From<resp::Extremum> for AtDto {
    fn from(e: resp::Extremum) -> Self {
        AtDto {
            time: e.time,
            position: e.position,
        }
    }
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
    /// Largest magnitude of the static modal moment, signed [force length].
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
    /// Bending moment, when asked for [force length].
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
/// in the whole cable), or `spans`, one per span's cable segment, for hinged saddles.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
#[schema(as = CableForce)]
pub enum CableForceDto {
    /// Hinged saddles: one `H_p,i` per span.
    Hinged {
        /// One entry per span, in span order (span 1 first).
        spans: Vec<CableForceValuesDto>,
    },
    /// Roller saddles: one `H_p` for the whole cable.
    Roller(CableForceValuesDto),
}

/// The response of the bridge to one moving load.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = ResponseResult)]
pub struct ResponseResponse {
    /// Modes used in the superposition.
    pub modes_used: usize,
    /// The mode cut-off used: its rule, frequency [Hz] and mode count.
    pub mode_cutoff: crate::http::cutoff::ModeCutoffDto,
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
    /// Things accepted but ignored.
    pub warnings: Vec<String>,
}

/// A closed range `from, from + step, ..., to` (both included).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Range)]
pub struct RangeDto {
    /// First value, >= 0 [-] (alpha = 0 is the static case: delta = 0 there).
    #[schema(minimum = 0.0, example = 0.0)]
    pub from: f64,
    /// Last value, >= from [-].
    #[schema(minimum = 0.0, example = 0.4)]
    pub to: f64,
    /// Step, > 0 [-].
    #[schema(exclusive_minimum = 0.0, example = 0.0025)]
    pub step: f64,
}

/// A closed range of positive values `from, from + step, ..., to` (both included): a sweep's
/// `speeds`, an envelope's `alpha`. The schema of such a range only: a body's range is read as
/// a [`RangeDto`].
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PositiveRange {
    /// First value, > 0 [length/s for `speeds`, - for `alpha`].
    #[schema(exclusive_minimum = 0.0, example = 40.0)]
    pub from: f64,
    /// Last value, >= from [length/s for `speeds`, - for `alpha`].
    #[schema(exclusive_minimum = 0.0, example = 100.0)]
    pub to: f64,
    /// Step, > 0 [length/s for `speeds`, - for `alpha`].
    #[schema(exclusive_minimum = 0.0, example = 2.0)]
    pub step: f64,
}

/// The section study of Figs. 5-7: `omega* / omega` (Timoshenko over Bernoulli-Euler) against
/// `r` for a given `pi`, with the girder area and shear coefficient of every span derived from
/// `r = sqrt(I_ref / (A L_ref^2))` and `pi = k G / E` on the reference span.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Study)]
pub struct StudyDto {
    /// Values of `r` [-], each > 0 (the paper: 0.002 to 0.05); at most 100.
    #[schema(value_type = Vec<SlendernessRatio>, min_items = 1, max_items = 100)]
    pub r_values: Vec<f64>,
    /// `pi = k G / E` [-], > 0 (the paper: 0.1, 0.2, 0.4).
    #[schema(exclusive_minimum = 0.0, example = 0.2)]
    pub pi: f64,
    /// Span on which `r` is defined, 1-based (default: the longest span).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1)]
    pub reference_span: Option<usize>,
    /// Modes per symmetry family (default 5, at most 50).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 50, default = 5)]
    pub modes_per_family: Option<usize>,
}

/// A user train of an envelope.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = CustomTrain)]
pub struct CustomTrainDto {
    /// Its name in the results (unique, not a built-in name).
    #[schema(min_length = 1, max_length = 64, example = "my train")]
    pub name: String,
    /// Its axles [length, force].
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

/// A sweep as a body is read: every field of the three jobs, each optional. The schema states
/// the jobs apart (see [`SweepRequestUnion`], shown in the spec as `SweepRequest`); this type's
/// own schema is not in the spec, only the source of its jobs' properties.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = SweepRequestFields)]
pub struct SweepRequest {
    /// The bridge.
    pub bridge: BridgeDto,
    /// The girder theory (defaults as in `/modes`; null is the default; the study uses its
    /// `model` only).
    #[serde(default, deserialize_with = "crate::http::dto::bridge::null_as_default")]
    #[schema(nullable)]
    pub theory: TheoryDto,
    /// Modes in the superposition (default 12 when neither limit is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, example = 12)]
    pub max_modes: Option<usize>,
    /// Only modes up to this frequency: a number [Hz], > 0, or `"en1990"` (every mode up to
    /// max(30 Hz, 1.5 f1, f3), EN 1990 A2.4.4.2.1(4)P).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_frequency: Option<crate::http::cutoff::MaxFrequencyDto>,
    /// The moving load, without `speed`: a force, axles or a built-in train.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<SweepLoad>)]
    pub load: Option<LoadDto>,
    /// The track's distribution of the axle forces of the load, or of every train of the
    /// envelope, along the girder (default: point forces, as in the paper). Not with `study`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load_distribution: Option<LoadDistributionDto>,
    /// The envelope over trains, instead of `load`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<EnvelopeDto>,
    /// Measuring points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(min_items = 1, max_items = 100)]
    pub points: Option<Vec<PointDto>>,
    /// Speeds [length/s], every speed > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<PositiveRange>)]
    pub speeds: Option<RangeDto>,
    /// Speed parameters alpha of Eq. (34) [-] (from may be 0: delta = 0 there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<RangeDto>,
    /// Span in which alpha is defined, 1-based (default the first point's span).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1)]
    pub alpha_span: Option<usize>,
    /// Damping (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<DampingDto>,
    /// The additional horizontal cable force `H_p` (Eqs. 4-9) along the sweep in the answer's
    /// `cable_force` (default false; speed sweeps only). Refused (422 at `/cable_force`) for a
    /// bridge without a cable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = false)]
    pub cable_force: Option<bool>,
    /// The section study instead of a speed sweep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study: Option<StudyDto>,
}

// ---------------------------------------------------------------------------------------------
// The sweep's request as the schema states it
// ---------------------------------------------------------------------------------------------
//
// A body is read into the flat `SweepRequest`; the types below exist for the spec only. A sweep
// is one of three jobs, told apart by the property each requires, as every body was before (no
// tag): a speed sweep gives `load`, an envelope `envelope`, the section study `study`. A speed
// sweep and an envelope run over exactly one of `speeds` and `alpha`, again told apart by the
// property given, so each is itself a union of two. Each kind lists the other kinds' own
// properties as null only (null is absent). Every kind's properties are the flat type's, with
// the same schemas, so that the kinds and the body that is read cannot drift apart. The schema
// check (`validate`) enforces the kinds before serde reads the body and keeps the error
// pointers per field by checking a body against the kind whose property it gives.

/// The flat request's schema as JSON, the source of every kind's properties.
fn sweep_fields() -> serde_json::Value {
    serde_json::to_value(<SweepRequest as utoipa::PartialSchema>::schema()).unwrap_or_default()
}

/// A property's schema without its `null`: a nullable `$ref` as the `$ref` (keeping the
/// description), a type list without `"null"`.
fn not_null(p: &serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    let mut p = p.clone();
    if let Some(alts) = p.get("oneOf").and_then(Value::as_array) {
        let rest: Vec<&Value> = alts.iter().filter(|a| a["type"] != "null").collect();
        if let [one] = rest.as_slice() {
            let mut one = (*one).clone();
            if let Some(d) = p.get("description") {
                one["description"] = d.clone();
            }
            return one;
        }
    }
    if let Some(Value::Array(types)) = p.get("type") {
        let rest: Vec<Value> = types.iter().filter(|t| *t != "null").cloned().collect();
        p["type"] = match rest.as_slice() {
            [one] => one.clone(),
            _ => Value::Array(rest),
        };
    }
    p
}

/// One kind of sweep request: the flat request's properties, `own` required (and not null),
/// `absent` (the other kinds' properties) null only, saying why; `notes` appended to the
/// descriptions of properties this kind accepts but does not use.
fn sweep_kind(
    description: &str,
    own: &[&str],
    absent: &[(&str, &str)],
    notes: &[(&str, &str)],
) -> RefOr<Schema> {
    sweep_kind_with(description, own, absent, notes, &[])
}

/// [`sweep_kind`] with some properties' schemas replaced (`replaced`: name and schema).
fn sweep_kind_with(
    description: &str,
    own: &[&str],
    absent: &[(&str, &str)],
    notes: &[(&str, &str)],
    replaced: &[(&str, serde_json::Value)],
) -> RefOr<Schema> {
    use serde_json::{Value, json};
    let mut s = sweep_fields();
    s["description"] = json!(description);
    if let Some(props) = s.get_mut("properties").and_then(Value::as_object_mut) {
        for (k, schema) in replaced {
            props.insert(k.to_string(), schema.clone());
        }
        for k in own {
            if let Some(p) = props.get_mut(*k) {
                *p = not_null(p);
            }
        }
        for (k, why) in absent {
            props.insert(
                k.to_string(),
                json!({"type": "null", "description": format!("{why}: leave it out (null is accepted as absent).")}),
            );
        }
        for (k, note) in notes {
            let Some(p) = props.get_mut(*k) else { continue };
            // A nullable object's description is still inside its alternative here (the
            // document moves it up later: `openapi::hoist_descriptions`).
            let inner = p
                .get_mut("oneOf")
                .and_then(Value::as_array_mut)
                .and_then(|alts| {
                    alts.iter_mut()
                        .find_map(|a| a.as_object_mut().and_then(|a| a.remove("description")))
                });
            let d = inner.or_else(|| p.get("description").cloned());
            p["description"] = json!(format!(
                "{} {note}",
                d.as_ref().and_then(Value::as_str).unwrap_or_default()
            ));
        }
    }
    let mut required = vec!["bridge"];
    required.extend_from_slice(own);
    s["required"] = json!(required);
    serde_json::from_value(s).unwrap_or_default()
}

/// A union of request kinds, told apart by the property each requires.
fn sweep_union(description: &str, kinds: &[&str]) -> RefOr<Schema> {
    let refs: Vec<serde_json::Value> = kinds
        .iter()
        .map(|k| serde_json::json!({"$ref": format!("#/components/schemas/{k}")}))
        .collect();
    serde_json::from_value(serde_json::json!({"description": description, "oneOf": refs}))
        .unwrap_or_default()
}

/// A type of the spec only, its schema given by an expression; its components are the flat
/// request's (`Bridge`, `SweepLoad`, `Range`, ...).
macro_rules! spec_only {
    ($(#[$doc:meta])* $ty:ident = $name:literal, $schema:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy)]
        pub struct $ty;

        impl utoipa::PartialSchema for $ty {
            fn schema() -> RefOr<Schema> {
                $schema
            }
        }

        impl ToSchema for $ty {
            fn name() -> Cow<'static, str> {
                Cow::Borrowed($name)
            }

            fn schemas(out: &mut Vec<(String, RefOr<Schema>)>) {
                <SweepRequest as ToSchema>::schemas(out);
            }
        }
    };
}

const NOT_A_SPEED_SWEEP: &str = "Belongs to a speed sweep (`load`), not to this job";
const NOT_AN_ENVELOPE: &str = "Belongs to an envelope (`envelope`), not to this job";
const NOT_A_STUDY: &str = "Belongs to the section study (`study`), not to this job";
const NOT_WITH_SPEEDS: &str = "Not with `speeds`: a sweep runs over `speeds` or over `alpha`";
const NOT_WITH_ALPHA: &str = "Not with `alpha`: a sweep runs over `speeds` or over `alpha`";
const NOT_IN_A_STUDY: &str = "Not in the section study, which runs no load";

spec_only!(
    /// `/sweep`'s request: one of three jobs, told apart by the property each requires.
    SweepRequestUnion = "SweepRequest",
    sweep_union(
        "A sweep: one of three jobs, told apart by the property each requires (no tag): a speed \
         sweep (Eq. 33 against speed or alpha) gives `load`, the envelope over trains gives \
         `envelope`, the section study of Figs. 5-7 gives `study`. What the schema cannot state \
         (a point beyond its span's end, `from <= to`, a buckling tower, work over the server's \
         limit) is a 422 naming the field.",
        &["SpeedSweepRequest", "EnvelopeSweepRequest", "StudySweepRequest"],
    )
);

spec_only!(
    /// A speed sweep: over `speeds` or over `alpha`.
    SpeedSweepRequest = "SpeedSweepRequest",
    sweep_union(
        "A speed sweep: Eq. (33) at the given points for one load against speed (give \
         `speeds`) or against alpha (give `alpha`), exactly one of the two.",
        &["SpeedSweepBySpeeds", "SpeedSweepByAlpha"],
    )
);

spec_only!(
    /// An envelope over trains: over `speeds` or over `alpha`.
    EnvelopeSweepRequest = "EnvelopeSweepRequest",
    sweep_union(
        "The envelope over trains and speeds (EN 1991-2 6.4.6) at the given points, over \
         `speeds` or over `alpha` (alpha > 0), exactly one of the two.",
        &["EnvelopeSweepBySpeeds", "EnvelopeSweepByAlpha"],
    )
);

spec_only!(
    /// A speed sweep over `speeds`.
    SpeedSweepBySpeeds = "SpeedSweepBySpeeds",
    sweep_kind(
        "A speed sweep over `speeds`: Eq. (33) at `points` for `load` at every speed of the grid.",
        &["load", "points", "speeds"],
        &[
            ("alpha", NOT_WITH_SPEEDS),
            ("envelope", NOT_AN_ENVELOPE),
            ("study", NOT_A_STUDY),
        ],
        &[],
    )
);

spec_only!(
    /// A speed sweep over `alpha`.
    SpeedSweepByAlpha = "SpeedSweepByAlpha",
    sweep_kind(
        "A speed sweep over `alpha`: Eq. (33) at `points` for `load` at every speed parameter \
         of the grid (Eq. 34, in `alpha_span`).",
        &["load", "points", "alpha"],
        &[
            ("speeds", NOT_WITH_ALPHA),
            ("envelope", NOT_AN_ENVELOPE),
            ("study", NOT_A_STUDY),
        ],
        &[],
    )
);

spec_only!(
    /// An envelope over `speeds`.
    EnvelopeSweepBySpeeds = "EnvelopeSweepBySpeeds",
    sweep_kind(
        "The envelope over trains at `points`, over the speeds of `speeds`.",
        &["envelope", "points", "speeds"],
        &[
            ("alpha", NOT_WITH_SPEEDS),
            ("load", NOT_A_SPEED_SWEEP),
            ("cable_force", NOT_A_SPEED_SWEEP),
            ("study", NOT_A_STUDY),
        ],
        &[],
    )
);

spec_only!(
    /// An envelope over `alpha`.
    EnvelopeSweepByAlpha = "EnvelopeSweepByAlpha",
    sweep_kind_with(
        "The envelope over trains at `points`, over the speed parameters of `alpha` (Eq. 34, \
         in `alpha_span`).",
        &["envelope", "points", "alpha"],
        &[
            ("speeds", NOT_WITH_ALPHA),
            ("load", NOT_A_SPEED_SWEEP),
            ("cable_force", NOT_A_SPEED_SWEEP),
            ("study", NOT_A_STUDY),
        ],
        &[],
        &[(
            "alpha",
            serde_json::json!({
                "$ref": "#/components/schemas/PositiveRange",
                "description": "Speed parameters alpha of Eq. (34) [-], every one > 0 (alpha = 0 \
                                is the static case, where no train runs)."
            }),
        )],
    )
);

spec_only!(
    /// The section study.
    StudySweepRequest = "StudySweepRequest",
    sweep_kind(
        "The section study of Figs. 5-7: omega*/omega against r for a given pi, no load.",
        &["study"],
        &[
            ("load", NOT_A_SPEED_SWEEP),
            ("cable_force", NOT_A_SPEED_SWEEP),
            ("envelope", NOT_AN_ENVELOPE),
            ("points", NOT_IN_A_STUDY),
            ("speeds", NOT_IN_A_STUDY),
            ("alpha", NOT_IN_A_STUDY),
            ("alpha_span", NOT_IN_A_STUDY),
            ("load_distribution", NOT_IN_A_STUDY),
        ],
        &[
            ("max_modes", "Accepted and checked, not used by the study (see `study.modes_per_family`)."),
            ("max_frequency", "Accepted and checked, not used by the study."),
            ("damping", "Accepted and checked, not used by the study."),
        ],
    )
);

/// One point along a speed sweep.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SweepPoint)]
pub struct SweepPointDto {
    /// Span number, 1-based.
    #[schema(minimum = 1)]
    pub span: usize,
    /// Distance from the span's left end [length].
    pub x: f64,
    /// The speeds [length/s].
    pub speed: Vec<f64>,
    /// The alphas of Eq. (34) [-].
    pub alpha: Vec<f64>,
    /// Eq. (33) per speed [percent].
    pub amplification: Vec<f64>,
    /// Forced-phase maximum deflection per speed [length].
    pub dynamic_max: Vec<f64>,
    /// Free-window maximum per speed [length].
    pub free_max: Vec<f64>,
    /// Static maximum with the same modes [length].
    pub static_max: f64,
    /// Exact static maximum (influence line) [length].
    pub static_exact_max: f64,
}

/// The additional horizontal cable force `H_p` (Eqs. 4-9) of a cable (roller saddles) or of one
/// span's cable segment (hinged saddles) along a speed sweep, positive in tension [force]; on
/// the sweep's speeds (those of its points).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SweepCableForceValues)]
pub struct SweepCableValuesDto {
    /// Largest `H_p` per speed, over the forced phase and the free window (the static maximum
    /// at speed 0) [force].
    pub max: Vec<f64>,
    /// Smallest `H_p` per speed (the static minimum at speed 0) [force].
    pub min: Vec<f64>,
    /// Largest static `H_p` with the same modes (v -> 0) [force].
    pub static_max: f64,
    /// Smallest static `H_p` with the same modes (v -> 0) [force].
    pub static_min: f64,
    /// Largest exact static `H_p` (influence line, no modal truncation) [force].
    pub static_exact_max: f64,
    /// Smallest exact static `H_p` (influence line, no modal truncation) [force].
    pub static_exact_min: f64,
    /// Eq. (33) per speed on the side of the larger static magnitude (`max` against
    /// `static_max`, or `min` against `static_min`) [percent], 0 at speed 0; omitted where that
    /// static extreme is 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplification: Option<Vec<f64>>,
}

/// A speed sweep's cable force: one set of values for roller saddles, or `spans`, one per
/// span's cable segment, for hinged saddles.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
#[schema(as = SweepCableForce)]
pub enum SweepCableForceDto {
    /// Hinged saddles: one `H_p,i` per span.
    Hinged {
        /// One entry per span, in span order (span 1 first).
        spans: Vec<SweepCableValuesDto>,
    },
    /// Roller saddles: one `H_p` for the whole cable.
    Roller(SweepCableValuesDto),
}

/// One curve of the section study.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = StudyCurve)]
pub struct StudyCurveDto {
    /// The family.
    pub symmetry: crate::http::dto::bridge::SymmetryDto,
    /// 1-based order within the family.
    pub family_order: usize,
    /// Bernoulli-Euler circular frequency omega [rad/s] (independent of r).
    pub omega_bernoulli_euler: f64,
    /// Timoshenko circular frequency omega* per r [rad/s].
    pub omega_timoshenko: Vec<f64>,
    /// omega* / omega per r [-].
    pub ratio: Vec<f64>,
}

/// The section study's result.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = StudyResult)]
pub struct StudyResultDto {
    /// The r values [-].
    pub r_values: Vec<f64>,
    /// pi [-].
    pub pi: f64,
    /// Reference span, 1-based.
    #[schema(minimum = 1)]
    pub reference_span: usize,
    /// One curve per mode and family.
    pub curves: Vec<StudyCurveDto>,
}

/// Which of the three jobs of `/sweep` a result is (its `kind` tag).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SweepKind {
    /// Eq. (33) against speed or alpha.
    SpeedSweep,
    /// The envelope over trains and speeds.
    Envelope,
    /// The section study of Figs. 5-7.
    Study,
}

/// A sweep's result as a body is written: `points` for a speed sweep, `envelope` or `study`
/// for the other two jobs, `kind` saying which. The spec shows it as [`SweepResultUnion`], one
/// schema per kind with the fields that kind always has.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct SweepResponse {
    /// Which job this is the result of.
    pub kind: SweepKind,
    /// Modes used (speed sweeps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modes_used: Option<usize>,
    /// The mode cut-off used: its rule, frequency [Hz] and mode count (speed sweeps and
    /// envelopes; the section study has none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode_cutoff: Option<crate::http::cutoff::ModeCutoffDto>,
    /// Lowest circular frequency of the modes used [rad/s] (speed sweeps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega_1: Option<f64>,
    /// Span in which alpha is defined, 1-based (speed sweeps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_span: Option<usize>,
    /// alpha per unit speed, `mu_r(omega_1) / (L_r omega_1)` [s/length] (speed sweeps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_per_speed: Option<f64>,
    /// The definition of alpha, stated (speed sweeps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_definition: Option<String>,
    /// Per point (speed sweeps).
    pub points: Vec<SweepPointDto>,
    /// The additional horizontal cable force, when `cable_force` was asked for (speed sweeps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cable_force: Option<SweepCableForceDto>,
    /// The section study, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study: Option<StudyResultDto>,
    /// The envelope over trains, when asked for (`points` is then empty).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<EnvelopeResultDto>,
    /// Things accepted but ignored.
    pub warnings: Vec<String>,
}
