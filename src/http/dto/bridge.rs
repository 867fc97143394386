//! The bridge and the girder theory as every request gives them (serde + utoipa), and their
//! conversion to the model. An engine never sees one of these.
//!
//! Every request type denies unknown fields: a typo must not silently fall back to a default.
//! Units are the caller's (any consistent system); see `gravity`.

use super::common::null_as_default;
use crate::model;
use serde::{Deserialize, Deserializer, Serialize};
use utoipa::ToSchema;

// ---------------------------------------------------------------------------------------------
// The bridge
// ---------------------------------------------------------------------------------------------

/// How the stiffening girder is supported at the towers (paper, assumption (2), Fig. 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum GirderType {
    /// Hinged-span (two-hinged) girder: simply supported at every tower.
    Hinged,
    /// Continuous over the towers: deflection 0 there, slope and bending moment continuous.
    Continuous,
}

/// How the cable saddles sit on the towers (paper, assumption (3), Fig. 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ConnectionType {
    /// Saddles on rollers (Fig. 2a): one additional horizontal tension `H_p` in the whole cable.
    Roller,
    /// Saddles hinged to elastic towers (Figs. 2b, 2c): one `H_p,i` per span.
    Hinged,
}

/// One span of the stiffening girder (x from its left end). Every number finite and > 0.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"length": 770.0, "dead_load": 20.31, "youngs_modulus": 2.1e7,
    "shear_modulus": 8.1e6, "moment_of_inertia": 4.904, "area": 0.0827121,
    "shear_coefficient": 0.518519}))]
#[schema(as = Span)]
pub struct SpanDto {
    /// `L_i`, span length [length], > 0.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 770.0)]
    pub length: f64,
    /// `w_i`, dead load (girder + cable) per unit length [force/length], > 0. A weight: the mass
    /// per length is `dead_load / gravity`.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 20.31)]
    pub dead_load: f64,
    /// `E_i`, Young's modulus of the girder [force/length^2], > 0.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 2.1e7)]
    pub youngs_modulus: f64,
    /// `G_i`, shear modulus of the girder [force/length^2], > 0.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 8.1e6)]
    pub shear_modulus: f64,
    /// `I_i`, moment of inertia of the girder section [length^4], > 0.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 4.904)]
    pub moment_of_inertia: f64,
    /// `A_i`, girder area [length^2], > 0: rotary inertia `J_i = w_i I_i / (g A_i)`, shear
    /// stiffness `k_i A_i G_i`.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 0.0827121)]
    pub area: f64,
    /// `k_i`, shear coefficient [-], > 0.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 0.518519)]
    pub shear_coefficient: f64,
    /// Whether the span hangs from the cable [-]. Default (also for null) `true` when the
    /// bridge has a cable. An unsuspended span has no hangers: neither the hanger term
    /// `(w/H_w) H_p` nor the girder's `H_w` term; its cable segment is `null` (no cable above
    /// it) or a free segment. Ignored, with a warning, without a cable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(default = true, example = false)]
    pub suspended: Option<bool>,
}

/// Cable geometry in one span: `y(x) = chord_slope x - 4 sag x (L - x) / L^2` (y up, x from the
/// span's left end). It only changes the virtual length `L_c,i` of Eq. (5). Over an unsuspended
/// span it is a free cable (no hangers, no load), straight by default (sag 0): give its
/// `virtual_length`, or its `chord_slope` `s` for `L (1 + s^2)^(3/2)`.
#[derive(Debug, Clone, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = CableSegment)]
pub struct CableSegmentDto {
    /// Sag below the chord at mid-span [length], > 0 and at most the span length. Default
    /// `w_i L_i^2 / (8 H_w)` over a suspended span, 0 (straight) over an unsuspended one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e-30, maximum = 1e30, example = 76.0)]
    pub sag: Option<f64>,
    /// Rise of the chord per unit length, left to right [-], any sign, |chord_slope| <= 10.
    /// Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = -10.0, maximum = 10.0, example = 0.32398)]
    pub chord_slope: Option<f64>,
    /// Override of the virtual length `L_c,i` of Eq. (5) [length], > 0 and at most 100 span
    /// lengths; null or absent: integrate `(1 + y'^2)^(3/2)` over the span.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e-30, maximum = 1e30, example = 831.3886)]
    pub virtual_length: Option<f64>,
}

/// The cable. Without it the bridge is a plain (multi-span) girder.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Cable)]
pub struct CableDto {
    /// `H_w`, horizontal cable tension under dead load [force], > 0. Frequencies in a regime the
    /// method cannot represent are refused by the engine (422).
    #[schema(minimum = 1e-30, maximum = 1e30, example = 19806.0)]
    pub horizontal_tension: f64,
    /// `E_c`, Young's modulus of the cable [force/length^2], > 0.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 2.0e7)]
    pub youngs_modulus: f64,
    /// `A_c`, cable area [length^2], > 0.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 0.4562)]
    pub area: f64,
    /// Saddle connection: `roller` (Fig. 2a) or `hinged` to the towers (Figs. 2b, 2c).
    pub connection: ConnectionType,
    /// Optional: exactly one entry per span, left to right. `null` entry: no cable above that
    /// span (allowed over an unsuspended span only); the spans with a cable are contiguous
    /// (the cable is one piece) and at least one of them is suspended. Left out: a segment of
    /// default geometry over every suspended span, none over the unsuspended ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segments: Option<Vec<Option<CableSegmentDto>>>,
    /// Optional: free cable beyond the girder's ends, down to the anchorages (carries `H_p`, no
    /// load). Without backstays the cable is anchored at the ends of its outermost segments.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backstays: Option<BackstaysDto>,
}

/// The backstays, free cable beyond the girder's left and right ends. Each side is optional
/// (absent or null: no backstay on that side); a backstay needs the cable to reach that end of
/// the girder (its end span's segment is not null).
#[derive(Debug, Clone, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Backstays)]
pub struct BackstaysDto {
    /// The backstay beyond the left end of span 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left: Option<BackstayDto>,
    /// The backstay beyond the right end of span n.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub right: Option<BackstayDto>,
}

/// One backstay: free cable from the saddle at a girder end down to its anchorage.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Backstay)]
pub struct BackstayDto {
    /// `L_c` of the backstay, Eq. (5) [length], >= 0: for a straight backstay of horizontal
    /// length `L` and slope `s`, `L (1 + s^2)^(3/2)`. 0 is an inextensible backstay: the
    /// anchorage holds the saddle (with hinged saddles the tower top) in place, the limit of
    /// the cable anchored at the girder end.
    #[schema(minimum = 0, maximum = 1e30, example = 292.93)]
    pub virtual_length: f64,
    /// The tower at that girder end whose top the saddle is hinged to (the same object as in
    /// `towers`): required with `hinged` saddles, refused with `roller` ones (a roller saddle
    /// passes no horizontal force to its tower).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tower: Option<TowerDto>,
}

/// How the girder is held at an abutment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
#[schema(as = End)]
pub enum EndType {
    /// Deflection 0 and bending moment 0 (the paper's ends). Default.
    #[default]
    Pinned,
    /// Deflection 0 and the bending slope held: `Theta = 0` of the Timoshenko girder (not
    /// `dV/dx = 0`: the shear angle remains).
    Clamped,
}

/// The girder's end conditions at the two abutments.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Ends)]
pub struct EndsDto {
    /// The left abutment (support 0): `pinned` (default, also for null) or `clamped`.
    #[serde(default, deserialize_with = "null_as_default")]
    #[schema(nullable, default = "pinned")]
    pub left: EndType,
    /// The right abutment (support n): `pinned` (default, also for null) or `clamped`.
    #[serde(default, deserialize_with = "null_as_default")]
    #[schema(nullable, default = "pinned")]
    pub right: EndType,
}

/// An interior support (between spans `j` and `j+1`, 1-based): a tower or a pier. Every key
/// optional; `{}` is the bridge's defaults (its `girder`, a rigid bearing).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Support)]
pub struct SupportDto {
    /// The girder at this support, overriding the bridge-level `girder`: `hinged` (the spans
    /// either side bend independently) or `continuous` (slope and bending moment continuous).
    /// Default (also for null) the bridge's `girder`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub girder: Option<GirderType>,
    /// An elastic vertical bearing [force/length], > 0: the support reaction is `stiffness`
    /// times the girder's deflection there. Absent or null: rigid (deflection 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e-30, maximum = 1e30, example = 1.0e5)]
    pub stiffness: Option<f64>,
}

/// A tower; tower `i` (0-based in JSON) stands between spans `i+1` and `i+2` (1-based).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Tower)]
pub struct TowerDto {
    /// `L_t,i`, effective height [length], > 0.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 135.9491)]
    pub height: f64,
    /// `E_t`, Young's modulus [force/length^2], > 0.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 2.1e7)]
    pub youngs_modulus: f64,
    /// `I_t,i`, moment of inertia [length^4], > 0.
    #[schema(minimum = 1e-30, maximum = 1e30, example = 6.64)]
    pub moment_of_inertia: f64,
    /// `N_i`, axial compression at the tower top [force], >= 0 (0 is Fig. 2b, > 0 Fig. 2c). Must
    /// stay below buckling: `sqrt(N / (E_t I_t)) L_t < pi/2`.
    #[schema(minimum = 0.0, maximum = 1e30, example = 10455.6)]
    pub axial_force: f64,
}

/// The force units a bridge can state (`force_unit`), spelled as the schema lists them; the
/// engine converts built-in data in kN to them.
pub const FORCE_UNITS: [&str; 4] = ["N", "kN", "MN", "tf"];

/// A force unit a bridge can state: `N`, `kN`, `MN` or `tf` (tonne-force, 9.80665 kN). A schema
/// of its own (the field is read as a string and checked against this list first).
#[derive(Debug, Clone, Copy)]
pub struct ForceUnitName;

impl utoipa::PartialSchema for ForceUnitName {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{ObjectBuilder, SchemaType, Type};
        ObjectBuilder::new()
            .schema_type(SchemaType::Type(Type::String))
            .enum_values(Some(FORCE_UNITS))
            .description(Some(
                "A force unit, with lengths in m: `N`, `kN`, `MN` or `tf` (tonne-force, \
                 9.80665 kN).",
            ))
            .into()
    }
}

impl ToSchema for ForceUnitName {
    fn name() -> std::borrow::Cow<'static, str> {
        std::borrow::Cow::Borrowed("ForceUnit")
    }
}

/// A multi-span suspension bridge (or, without `cable`, a multi-span girder). Spans are numbered
/// 1..n from the left in the API's own fields; JSON Pointers in errors use 0-based indices.
/// Every positive number lies in [1e-30, 1e30] (double precision keeps the method's products
/// meaningful there), and so do the stiffnesses `E I`, `k A G`, `E A`, `E_c A_c`, `E_t I_t`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Bridge)]
pub struct BridgeDto {
    /// Optional label, echoed back.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = "Innoshima bridge")]
    pub name: Option<String>,
    /// Optional statement of the unit system, e.g. "tonne-force, metre, second".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = "tonne-force, metre, second")]
    pub units: Option<String>,
    /// Optional force unit of the model, with lengths in m: `N`, `kN`, `MN` or `tf`
    /// (tonne-force). Required only to combine the bridge with built-in data that carry units
    /// (HSLM trains, EN 1991-2 tables).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<ForceUnitName>, example = "tf")]
    pub force_unit: Option<String>,
    /// `g` in the model's length unit per s^2, > 0. Default 9.81 (also for null).
    #[serde(default = "default_gravity", deserialize_with = "gravity_or_default")]
    #[schema(
        nullable,
        minimum = 1e-30,
        maximum = 1e30,
        default = 9.81,
        example = 9.81
    )]
    pub gravity: f64,
    /// `hinged` (hinged-span girder) or `continuous` (continuous over the towers).
    pub girder: GirderType,
    /// The spans, left to right, at least one and at most 100 (server limit).
    #[schema(min_items = 1, max_items = 100)]
    pub spans: Vec<SpanDto>,
    /// The cable, optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cable: Option<CableDto>,
    /// Exactly n - 1 entries, entry `i` for the support between spans `i+1` and `i+2`
    /// (1-based); required with a hinged cable connection where cable segments meet over a
    /// support; accepted and ignored (with a warning) for a roller connection or without a
    /// cable. A `null` entry is a pier without a cable saddle: refused where two cable segments
    /// meet (their hinged saddle needs a tower); a tower where no cable runs is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub towers: Option<Vec<Option<TowerDto>>>,
    /// Optional: exactly n - 1 interior supports, left to right, each with its own girder
    /// continuity and bearing (`{}`: the bridge's defaults). Left out: every interior support
    /// rigid, with the bridge-level `girder`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(max_items = 99)]
    pub supports: Option<Vec<SupportDto>>,
    /// Optional: the end conditions at the abutments; default (also for null) both `pinned`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ends: Option<EndsDto>,
}

/// The bridge's rule that a hinged cable connection over two or more spans needs `towers` (an
/// array, not null), as an "at least one of" rule ([`super::common::at_least_one`]): the cable
/// is not a hinged one (absent, null or a roller), or there is one span, or `towers` is given,
/// or the cable may not run on from span to span (a `null` cable segment, or an unsuspended
/// span: whether segments then meet over a support is the model's check, as is the count
/// `n - 1`; JSON Schema cannot count one array against another).
pub fn towers_rule() -> serde_json::Value {
    super::common::at_least_one(
        "Is required with a hinged cable connection over two or more spans: one entry per interior support, a tower where cable segments meet.",
        vec![
            serde_json::json!({"properties": {"cable": {"not": {
                "type": "object",
                "required": ["connection"],
                "properties": {"connection": {"enum": ["hinged"]}}
            }}}}),
            serde_json::json!({"properties": {"spans": {"maxItems": 1}}}),
            serde_json::json!({"required": ["towers"], "properties": {"towers": {"type": "array"}}}),
            serde_json::json!({"properties": {"cable": {
                "type": "object",
                "required": ["segments"],
                "properties": {"segments": {"type": "array", "contains": {"type": "null"}}}
            }}}),
            serde_json::json!({"properties": {"spans": {"contains": {
                "required": ["suspended"],
                "properties": {"suspended": {"enum": [false]}}
            }}}}),
        ],
    )
}

fn default_gravity() -> f64 {
    9.81
}
fn default_true() -> bool {
    true
}

/// `gravity`: null or absent is 9.81.
fn gravity_or_default<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or_else(default_gravity))
}

/// A switch that is on unless it is `false`: null or absent is `true`.
fn true_unless_false<'de, D: Deserializer<'de>>(d: D) -> Result<bool, D::Error> {
    Ok(Option::<bool>::deserialize(d)?.unwrap_or_else(default_true))
}

/// Which girder equations the engine uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// The paper's characteristic equation (16) as printed: reproduces Table 3 (default).
    #[default]
    Paper,
    /// Theta eliminated exactly from Eqs. (11)-(12): self-adjoint, mass-orthogonal modes.
    Exact,
}

/// The girder theory. Both effects off is the Bernoulli-Euler girder.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Theory)]
pub struct TheoryDto {
    /// Shear deformation of the girder. Default true (also for null).
    #[serde(default = "default_true", deserialize_with = "true_unless_false")]
    #[schema(nullable, default = true)]
    pub shear_deformation: bool,
    /// Rotary inertia of the girder. Default true (also for null).
    #[serde(default = "default_true", deserialize_with = "true_unless_false")]
    #[schema(nullable, default = true)]
    pub rotary_inertia: bool,
    /// `paper` (Eq. 16 as printed, default; also for null) or `exact`.
    #[serde(default, deserialize_with = "null_as_default")]
    #[schema(nullable, default = "paper")]
    pub model: ModelKind,
}

impl Default for TheoryDto {
    fn default() -> Self {
        TheoryDto {
            shear_deformation: true,
            rotary_inertia: true,
            model: ModelKind::Paper,
        }
    }
}

/// The girder theory a response used, every default filled in. A schema of its own, apart from
/// the request's [`TheoryDto`]: in a response every field is always present (and never null).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
pub struct TheoryUsed {
    /// Shear deformation of the girder.
    pub shear_deformation: bool,
    /// Rotary inertia of the girder.
    pub rotary_inertia: bool,
    /// `paper` (Eq. 16 as printed) or `exact`.
    pub model: ModelKind,
}

impl From<TheoryDto> for TheoryUsed {
    fn from(t: TheoryDto) -> Self {
        TheoryUsed {
            shear_deformation: t.shear_deformation,
            rotary_inertia: t.rotary_inertia,
            model: t.model,
        }
    }
}

impl From<TheoryDto> for model::Theory {
    fn from(t: TheoryDto) -> Self {
        model::Theory {
            shear_deformation: t.shear_deformation,
            rotary_inertia: t.rotary_inertia,
            model: match t.model {
                ModelKind::Paper => model::GirderModel::Paper,
                ModelKind::Exact => model::GirderModel::Exact,
            },
        }
    }
}

impl From<&TowerDto> for model::Tower {
    fn from(t: &TowerDto) -> Self {
        model::Tower {
            height: t.height,
            youngs_modulus: t.youngs_modulus,
            moment_of_inertia: t.moment_of_inertia,
            axial_force: t.axial_force,
        }
    }
}

impl From<GirderType> for model::Girder {
    fn from(g: GirderType) -> Self {
        match g {
            GirderType::Hinged => model::Girder::Hinged,
            GirderType::Continuous => model::Girder::Continuous,
        }
    }
}

impl From<EndType> for model::End {
    fn from(e: EndType) -> Self {
        match e {
            EndType::Pinned => model::End::Pinned,
            EndType::Clamped => model::End::Clamped,
        }
    }
}

impl From<&CableSegmentDto> for model::CableSegmentInput {
    fn from(s: &CableSegmentDto) -> Self {
        model::CableSegmentInput {
            sag: s.sag,
            chord_slope: s.chord_slope,
            virtual_length: s.virtual_length,
        }
    }
}

impl From<&BackstayDto> for model::Backstay {
    fn from(b: &BackstayDto) -> Self {
        model::Backstay {
            virtual_length: b.virtual_length,
            tower: b.tower.as_ref().map(Into::into),
        }
    }
}

impl From<&BridgeDto> for model::BridgeInput {
    fn from(b: &BridgeDto) -> Self {
        // The flags only when some span states one: otherwise the model's default (every span
        // suspended with a cable) and no warning without one.
        let suspended = b.spans.iter().any(|s| s.suspended.is_some()).then(|| {
            b.spans
                .iter()
                .map(|s| s.suspended.unwrap_or(true))
                .collect()
        });
        let ends = b.ends.unwrap_or_default();
        model::BridgeInput {
            name: b.name.clone(),
            units: b.units.clone(),
            force_unit: b.force_unit.clone(),
            gravity: b.gravity,
            girder: b.girder.into(),
            spans: b
                .spans
                .iter()
                .map(|s| model::Span {
                    length: s.length,
                    dead_load: s.dead_load,
                    youngs_modulus: s.youngs_modulus,
                    shear_modulus: s.shear_modulus,
                    moment_of_inertia: s.moment_of_inertia,
                    area: s.area,
                    shear_coefficient: s.shear_coefficient,
                })
                .collect(),
            cable: b.cable.as_ref().map(|c| {
                let backstays = c.backstays.clone().unwrap_or_default();
                model::CableInput {
                    horizontal_tension: c.horizontal_tension,
                    youngs_modulus: c.youngs_modulus,
                    area: c.area,
                    connection: match c.connection {
                        ConnectionType::Roller => model::Connection::Roller,
                        ConnectionType::Hinged => model::Connection::Hinged,
                    },
                    segments: c
                        .segments
                        .as_ref()
                        .map(|segs| segs.iter().map(|s| s.as_ref().map(Into::into)).collect()),
                    backstays: [
                        backstays.left.as_ref().map(Into::into),
                        backstays.right.as_ref().map(Into::into),
                    ],
                }
            }),
            towers: b
                .towers
                .as_ref()
                .map(|ts| ts.iter().map(|t| t.as_ref().map(Into::into)).collect()),
            suspended,
            supports: b.supports.as_ref().map(|ss| {
                ss.iter()
                    .map(|s| model::SupportInput {
                        girder: s.girder.map(Into::into),
                        stiffness: s.stiffness,
                    })
                    .collect()
            }),
            ends: model::Ends {
                left: ends.left.into(),
                right: ends.right.into(),
            },
        }
    }
}
