//! `POST /sweep`: its request, one of three jobs (a speed sweep, the envelope over trains, the
//! section study), and its result, one of three kinds told apart by `kind`.

use super::bridge::{BridgeDto, TheoryDto};
use super::common::PointDto;
use super::common::{keyed_union, not_null};
use super::cutoff::{MaxFrequencyDto, ModeCutoffDto};
use super::envelope::{EnvelopeDto, EnvelopeResultDto};
use super::load::{
    AxleDto, DampingDto, DampingUnion, LoadDistributionDto, LoadDto, TrainName, absent,
};
use super::study::{StudyDto, StudyResultDto};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use utoipa::ToSchema;
use utoipa::openapi::RefOr;
use utoipa::openapi::schema::{ObjectBuilder, Schema, SchemaType, Type};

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
    pub mode_cutoff: ModeCutoffDto,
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
    /// The tower tops, one per tower in order, when `tower_tops` was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tower_tops: Option<Vec<SweepTowerTopDto>>,
    /// The envelopes along the girder over the speeds, one per section in span and x order,
    /// when `sections` was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sections: Option<Vec<super::sections::SectionDto>>,
    /// The supports, one per support in order (0 the left abutment), when
    /// `support_rotations` was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support_rotations: Option<Vec<super::supports::SweepSupportRotationDto>>,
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
    pub mode_cutoff: ModeCutoffDto,
    /// Lowest circular frequency of the modes used [rad/s].
    pub omega_1: f64,
    /// Always empty: the envelope's points are in `envelope.points`.
    #[schema(max_items = 0)]
    pub points: Vec<SweepPointDto>,
    /// The envelope.
    pub envelope: EnvelopeResultDto,
    /// The envelopes along the girder over the trains and speeds, one per section in span
    /// and x order, when `sections` was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sections: Option<Vec<super::sections::SectionDto>>,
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
    /// Span in which alpha is defined, 1-based (default the first point's span; a bridge has
    /// at most 100 spans).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 100)]
    pub alpha_span: Option<usize>,
    /// Damping (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<DampingUnion>)]
    pub damping: Option<DampingDto>,
    /// The additional horizontal cable force `H_p` (Eqs. 4-9) (default false): a speed sweep
    /// gives it per speed in the answer's `cable_force`, an envelope its extremes over the
    /// trains and speeds, with the train and speed of each, in `envelope.cable_force`. Refused
    /// (422 at `/cable_force`) for a bridge without a cable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = false)]
    pub cable_force: Option<bool>,
    /// The tower tops (default false): per tower, the horizontal force on its top, its
    /// displacement and the tower-base moment (Eqs. 7-9); a speed sweep gives them per speed
    /// in the answer's `tower_tops`, an envelope their extremes over the trains and speeds in
    /// `envelope.tower_tops`. Hinged saddles only: refused (422 at `/tower_tops`) for roller
    /// saddles or without a cable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = false)]
    pub tower_tops: Option<bool>,
    /// The support rotations (default false): per support, the track's slope `eta'` and the
    /// bending rotation `Theta` just left and just right of it and their kink (right - left);
    /// a speed sweep gives them per speed in the answer's `support_rotations`, an envelope
    /// their extremes over the trains and speeds in `envelope.support_rotations`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = false)]
    pub support_rotations: Option<bool>,
    /// The section study instead of a speed sweep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study: Option<StudyDto>,
    /// Envelopes along the girder in the answer's `sections` (speed sweeps and envelopes):
    /// sections evenly spaced along every span (`per_span` or `step`), each with the extremes
    /// of its deflection, moment, shear and acceleration over every speed (and train), where
    /// each occurs (`critical`), the exact static extremes and Eq. (33). Counted apart from
    /// `points`. With `format=csv` the CSV is then one row per section, with `format=svg` the
    /// figure the envelopes along the bridge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sections: Option<super::sections::SectionsDto>,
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
    keyed_union(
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
    keyed_union(
        "A speed sweep: Eq. (33) at the given points for one load against speed (give \
         `speeds`) or against alpha (give `alpha`), exactly one of the two.",
        &["SpeedSweepBySpeeds", "SpeedSweepByAlpha"],
    )
);

spec_only!(
    /// An envelope over trains: over `speeds` or over `alpha`.
    EnvelopeSweepRequest = "EnvelopeSweepRequest",
    keyed_union(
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
            ("cable_force", NOT_IN_A_STUDY),
            ("tower_tops", NOT_IN_A_STUDY),
            ("support_rotations", NOT_IN_A_STUDY),
            ("envelope", NOT_AN_ENVELOPE),
            ("points", NOT_IN_A_STUDY),
            ("speeds", NOT_IN_A_STUDY),
            ("alpha", NOT_IN_A_STUDY),
            ("alpha_span", NOT_IN_A_STUDY),
            ("load_distribution", NOT_IN_A_STUDY),
            ("sections", NOT_IN_A_STUDY),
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
/// cable unknown (see `CableForce`), for hinged saddles.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
#[schema(as = SweepCableForce)]
pub enum SweepCableForceDto {
    /// Hinged saddles: one `H_p,i` per cable unknown (see `CableForce`).
    Hinged {
        /// One entry per cable unknown, left to right (on the paper's bridges one per span,
        /// span 1 first).
        spans: Vec<SweepCableValuesDto>,
    },
    /// Roller saddles: one `H_p` for the whole cable.
    Roller(SweepCableValuesDto),
}

/// One quantity of a tower top along a speed sweep (displacement [length], force [force] or
/// base moment [force length], see `SweepTowerTop`), positive towards span `tower + 1`; on the
/// sweep's speeds.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SweepTowerTopValues)]
pub struct SweepTowerValuesDto {
    /// Largest value per speed, over the forced phase and the free window (the static maximum
    /// at speed 0).
    pub max: Vec<f64>,
    /// Smallest value per speed (the static minimum at speed 0).
    pub min: Vec<f64>,
    /// Largest static value with the same modes (v -> 0).
    pub static_max: f64,
    /// Smallest static value with the same modes (v -> 0).
    pub static_min: f64,
    /// Largest exact static value (the `H_p` influence lines, no modal truncation).
    pub static_exact_max: f64,
    /// Smallest exact static value (the `H_p` influence lines, no modal truncation).
    pub static_exact_min: f64,
    /// Eq. (33) per speed on the side of the larger static magnitude [percent], 0 at speed 0;
    /// omitted where that static extreme is 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplification: Option<Vec<f64>>,
}

/// The top of one tower along a speed sweep (hinged saddles, Eqs. 7-9; see `TowerTop` for
/// the definitions and signs).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SweepTowerTop)]
pub struct SweepTowerTopDto {
    /// The tower, 1-based, left to right over the towers with saddles (see `TowerTop`).
    #[schema(minimum = 1)]
    pub tower: usize,
    /// The support it stands on: 0 = the left abutment, `i` between spans `i` and `i + 1`,
    /// n = the right abutment.
    pub support: usize,
    /// Horizontal displacement of the top [length], positive to the right.
    pub displacement: SweepTowerValuesDto,
    /// Horizontal force on the top, `H_p,right - H_p,left` [force], positive to the right.
    pub force: SweepTowerValuesDto,
    /// Tower-base bending moment [force length], signed as the force.
    pub base_moment: SweepTowerValuesDto,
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
    pub mode_cutoff: Option<ModeCutoffDto>,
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
    /// The additional horizontal cable force, when `cable_force` was asked for (speed sweeps;
    /// an envelope's is `envelope.cable_force`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cable_force: Option<SweepCableForceDto>,
    /// The tower tops, when `tower_tops` was asked for (speed sweeps; an envelope's are
    /// `envelope.tower_tops`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tower_tops: Option<Vec<SweepTowerTopDto>>,
    /// The envelopes along the girder, when `sections` was asked for (speed sweeps and
    /// envelopes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sections: Option<Vec<super::sections::SectionDto>>,
    /// The supports, when `support_rotations` was asked for (speed sweeps; an envelope's are
    /// `envelope.support_rotations`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support_rotations: Option<Vec<super::supports::SweepSupportRotationDto>>,
    /// The section study, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study: Option<StudyResultDto>,
    /// The envelope over trains, when asked for (`points` is then empty).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<EnvelopeResultDto>,
    /// Things accepted but ignored.
    pub warnings: Vec<String>,
}
