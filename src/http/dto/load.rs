//! The moving load as `/response` and `/sweep` read it, and what both take with it (damping, the
//! track's distribution of the axle forces), with their conversion to the engine's types.

use super::common::{keyed_union, object_kind};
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
/// `/response`, absent in `/sweep`): see [`ResponseLoad`](super::response::ResponseLoad) and
/// [`SweepLoad`](super::sweep::SweepLoad), which the spec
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
// A body is read into the flat `LoadDto`; the kinds of load (`ResponseLoad` in `response`,
// `SweepLoad` in `sweep`, with the pieces below) exist for the spec only. They state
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

/// The schema of a property that belongs to another kind of load: only `null` (= absent).
pub(super) fn absent() -> ObjectBuilder {
    ObjectBuilder::new()
        .schema_type(SchemaType::Type(Type::Null))
        .description(Some(
            "Belongs to another kind of load: leave it out (null is accepted as absent).",
        ))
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

/// Viscous modal damping as a body is read: at most one of the fields (none: undamped, as in
/// the paper). The spec shows [`DampingUnion`] (`Damping`) in its place, a union of its forms;
/// this type's own schema is not in the spec, only the source of theirs.
#[derive(Debug, Clone, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = DampingFields)]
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

/// The forms of damping: their component names, the property each gives (none: undamped) and
/// their descriptions.
const DAMPING_FORMS: [(&str, Option<&str>, &str); 4] = [
    (
        "DampingByRatio",
        Some("ratio"),
        "One ratio of critical damping for every mode.",
    ),
    (
        "DampingPerMode",
        Some("per_mode"),
        "One ratio of critical damping per mode, in mode order.",
    ),
    (
        "DampingByEn1991",
        Some("en1991"),
        "The EN 1991-2 Table 6.6 lower bound by span length.",
    ),
    (
        "NoDamping",
        None,
        "No damping given (an empty object, as `damping` left out): undamped, as in the paper.",
    ),
];

/// `damping` as the schema states it: at most one of `ratio`, `per_mode` and `en1991`, a union
/// of the forms, told apart by the property each gives (a body is read as a [`DampingDto`]).
#[derive(Debug, Clone, Copy)]
pub struct DampingUnion;

impl utoipa::PartialSchema for DampingUnion {
    fn schema() -> RefOr<Schema> {
        keyed_union(
            "Viscous modal damping: at most one of `ratio`, `per_mode` and `en1991`, told apart \
             by the property given (none: undamped, as in the paper).",
            &DAMPING_FORMS.map(|(name, _, _)| name),
        )
    }
}

impl ToSchema for DampingUnion {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("Damping")
    }

    fn schemas(out: &mut Vec<(String, RefOr<Schema>)>) {
        <DampingDto as ToSchema>::schemas(out);
        let fields = serde_json::to_value(<DampingDto as utoipa::PartialSchema>::schema())
            .unwrap_or_default();
        for (name, own, description) in DAMPING_FORMS {
            let why = match own {
                Some(k) => {
                    format!("Not with `{k}` (at most one of `ratio`, `per_mode` and `en1991`)")
                }
                None => "Undamped, no form given".to_string(),
            };
            out.push((
                name.to_string(),
                object_kind(&fields, description, own, &why),
            ));
        }
    }
}

/// The engine's damping of a request's `damping` (none: undamped, as in the paper).
pub fn damping_of(d: &Option<DampingDto>) -> resp::Damping {
    match d {
        None => resp::Damping::None,
        Some(d) => {
            if let Some(z) = d.ratio {
                resp::Damping::Ratio(z)
            } else if let Some(v) = &d.per_mode {
                resp::Damping::PerMode(v.clone())
            } else if let Some(e) = d.en1991 {
                resp::Damping::En1991 {
                    bridge_type: match e.bridge_type {
                        BridgeTypeDto::SteelComposite => resp::BridgeType::SteelComposite,
                        BridgeTypeDto::PrestressedConcrete => resp::BridgeType::PrestressedConcrete,
                        BridgeTypeDto::FillerBeamReinforcedConcrete => {
                            resp::BridgeType::FillerBeamReinforcedConcrete
                        }
                    },
                    span_length: e.span_length,
                }
            } else {
                resp::Damping::None
            }
        }
    }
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

/// The track's distribution of the axle forces (EN 1991-2 6.3.6; none: point forces).
pub fn distribution_of(d: &Option<LoadDistributionDto>) -> trains::Distribution {
    d.map_or_else(trains::Distribution::default, |d| trains::Distribution {
        rail_support_spacing: d.rail_support_spacing,
        patch_length: d.patch_length,
    })
}
