//! `POST /modes`: its request and response types.

use super::bridge::{BridgeDto, TheoryDto, TheoryUsed};
use super::common::{PointDto, SymmetryDto, at_least_one, given, null_as_default};
use super::cutoff::{MaxFrequencyDto, ModeCutoffDto};
use crate::engine;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// How the returned mode shapes are scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Normalization {
    /// Modal mass 1: `M_m = sum_i (w_i/g) int (V^2 + (I_i/A_i) Theta^2) dx = 1` (the rotary term
    /// only with rotary inertia on). Default.
    #[default]
    Mass,
    /// Largest |V| over the bridge (sampled densely) equal to 1, positive (downward) there;
    /// `modal_mass` is then the M_m of that shape.
    MaxDeflection,
}

/// Natural modes of a bridge. Give `max_modes` and/or `max_frequency`; with both, the stricter
/// wins. A limit never splits a group of equal frequencies (relative 1e-8).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!(crate::http::examples::default_request()))]
pub struct ModesRequest {
    /// The bridge.
    pub bridge: BridgeDto,
    /// The girder theory; default (also for null) `{shear_deformation: true, rotary_inertia:
    /// true, model: paper}`.
    #[serde(default, deserialize_with = "null_as_default")]
    #[schema(nullable)]
    pub theory: TheoryDto,
    /// At most this many modes, counted with multiplicity (1..=server limit, default limit 2000).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, example = 24)]
    pub max_modes: Option<usize>,
    /// Only modes with frequency up to this: a number [Hz], > 0, or `"en1990"` (every mode up
    /// to max(30 Hz, 1.5 f1, f3), EN 1990 A2.4.4.2.1(4)P). The implied mode count must stay
    /// within the server's mode limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_frequency: Option<MaxFrequencyDto>,
    /// Scaling of the returned shapes; default `mass` (also for null).
    #[serde(default, deserialize_with = "null_as_default")]
    #[schema(nullable)]
    pub normalization: Normalization,
    /// Shape samples per span, evenly spaced including both ends (0 = no shapes; default 11;
    /// at most 1001). Ignored when `points` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0, maximum = 1001, default = 11)]
    pub points_per_span: Option<usize>,
    /// Explicit sample points for the shapes, in this order (overrides `points_per_span`; at
    /// most 1000).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(max_items = 1000)]
    pub points: Option<Vec<PointDto>>,
}

/// Where the shapes are sampled: parallel arrays, one entry per sample.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct Samples {
    /// Span number of each sample, 1-based.
    pub span: Vec<usize>,
    /// Distance of each sample from its span's left end [length].
    pub x: Vec<f64>,
}

/// One mode's shape at the samples.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = Shape)]
pub struct ShapeDto {
    /// Deflection `V`, positive downward, scaled as `normalization` says.
    pub v: Vec<f64>,
    /// Bending slope `Theta` [1/length times the unit of V]: with shear deformation it differs
    /// from `dV/dx` by the shear angle.
    pub theta: Vec<f64>,
    /// Bending moment `M = -E I Theta'` of this shape, sagging positive (deflection positive
    /// downward) [force length, per unit of the shape's scale].
    pub moment: Vec<f64>,
}

/// One natural mode.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = Mode)]
pub struct ModeDto {
    /// 1-based order over all modes, ascending frequency.
    #[schema(example = 1)]
    pub order: usize,
    /// Circular frequency [rad/s].
    #[schema(example = 0.91537)]
    pub omega: f64,
    /// Frequency [Hz].
    #[schema(example = 0.14569)]
    pub frequency: f64,
    /// Period [s].
    #[schema(example = 6.864)]
    pub period: f64,
    /// `symmetric`, `antisymmetric`, or `none` (bridge not mirror-symmetric).
    pub symmetry: SymmetryDto,
    /// 1-based order within its symmetry family.
    #[schema(example = 1)]
    pub family_order: usize,
    /// Modes of equal frequency (relative 1e-8) share a group id (1-based); null when single.
    /// Always written (the one response field that is ever null).
    #[schema(required = true, minimum = 1, example = json!(null))]
    pub group: Option<usize>,
    /// Additional horizontal cable tension `H_p` per cable unknown for the returned shape
    /// [force], in the order of the response's `cable_unknowns`: none without a cable, 1 for a
    /// roller connection (the whole cable), and for hinged saddles one per backstay and cable
    /// segment: the left backstay, then the segments left to right (spans with a cable, free
    /// segments over unsuspended spans included), then the right backstay (n entries for the
    /// paper's bridges).
    pub cable_force: Vec<f64>,
    /// `M_m = sum_i (w_i/g) int (V^2 + (I_i/A_i) Theta^2) dx` of the returned shape (rotary term
    /// only with rotary inertia on) [mass times shape unit squared]. 1 with `mass` normalisation.
    #[schema(example = 1.0)]
    pub modal_mass: f64,
    /// Relative smallest singular value of the boundary system at this frequency (diagnostic).
    pub residual: f64,
    /// The shape at `samples` (absent when no samples were asked for).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<ShapeDto>,
}

/// `/modes`' rule that the schema states beside [`ModesRequest`]'s own (see
/// [`at_least_one`]): a mode limit, `max_modes` or `max_frequency`, or both.
pub(crate) fn limits_rule() -> serde_json::Value {
    at_least_one(
        "Give `max_modes` or `max_frequency` (or both).",
        vec![given("max_modes"), given("max_frequency")],
    )
}

/// The independent count behind the completeness of one family.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = FamilyCount)]
pub struct FamilyCountDto {
    /// The family.
    pub symmetry: SymmetryDto,
    /// Circular frequency up to which it was counted [rad/s].
    pub omega: f64,
    /// Modes below `omega` by the independent count.
    pub count: usize,
}

/// How the shapes are scaled, stated.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = NormalizationUsed)]
pub struct NormalizationDto {
    /// The kind requested.
    pub kind: Normalization,
    /// The definition, in words.
    pub description: String,
}

/// The natural modes, ascending in frequency, complete in the range (proved by `counts`).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct ModesResponse {
    /// The bridge's label, if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The theory used (defaults filled in).
    pub theory: TheoryUsed,
    /// Whether the bridge is mirror-symmetric (relative 1e-9); if not, every symmetry is `none`.
    pub symmetric: bool,
    /// How the shapes are scaled.
    pub normalization: NormalizationDto,
    /// Where the shapes are sampled.
    pub samples: Samples,
    /// The mode cut-off used: its rule, frequency [Hz] and mode count.
    pub mode_cutoff: ModeCutoffDto,
    /// The modes.
    pub modes: Vec<ModeDto>,
    /// Per family, the independent count at the top of the searched range.
    pub counts: Vec<FamilyCountDto>,
    /// The counting method, for the record.
    pub count_method: String,
    /// Things accepted but ignored (towers with a roller connection, ...).
    pub warnings: Vec<String>,
    /// What each entry of every mode's `cable_force` is, in that order: the cable unknowns.
    pub cable_unknowns: Vec<CableUnknownDto>,
}

/// What a cable unknown `H_p` is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
#[schema(as = CableUnknownKind)]
pub enum CableUnknownKind {
    /// Roller saddles: one `H_p` in the whole cable (Eq. 6).
    Cable,
    /// Hinged saddles: the cable segment above one span (`span`).
    Segment,
    /// Hinged saddles: the backstay beyond one girder end (`side`).
    Backstay,
}

/// A girder end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
#[schema(as = Side)]
pub enum SideDto {
    /// The left end (support 0).
    Left,
    /// The right end (support n).
    Right,
}

/// One cable unknown `H_p`: an entry of each mode's `cable_force`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[schema(as = CableUnknown)]
pub struct CableUnknownDto {
    /// `cable` (roller saddles), `segment` or `backstay`.
    pub kind: CableUnknownKind,
    /// The span under the segment, 1-based (`segment` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1)]
    pub span: Option<usize>,
    /// The girder end beyond which the backstay runs (`backstay` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side: Option<SideDto>,
}

impl CableUnknownDto {
    /// A short name: `cable`, `segment2` (above span 2), `backstay_left`, `backstay_right`.
    pub fn name(&self) -> String {
        match (self.kind, self.span, self.side) {
            (CableUnknownKind::Segment, Some(s), _) => format!("segment{s}"),
            (CableUnknownKind::Backstay, _, Some(SideDto::Left)) => "backstay_left".into(),
            (CableUnknownKind::Backstay, _, Some(SideDto::Right)) => "backstay_right".into(),
            _ => "cable".into(),
        }
    }
}

/// The cable unknowns of a bridge in the engine's order (see [`ModeDto::cable_force`]).
pub(crate) fn cable_unknowns_of(bridge: &crate::model::Bridge) -> Vec<CableUnknownDto> {
    let nh = bridge.cable_unknowns();
    let mut out: Vec<Option<CableUnknownDto>> = vec![None; nh];
    let n = bridge.spans().len();
    let mut put = |k: Option<usize>, d: CableUnknownDto| {
        if let Some(slot) = k.and_then(|k| out.get_mut(k))
            && slot.is_none()
        {
            *slot = Some(d);
        }
    };
    let [left, right] = bridge.backstay_unknowns();
    let roller = bridge
        .cable()
        .is_some_and(|c| c.connection == crate::model::Connection::Roller);
    if roller {
        put(
            Some(0),
            CableUnknownDto {
                kind: CableUnknownKind::Cable,
                span: None,
                side: None,
            },
        );
    }
    let backstay = |side| CableUnknownDto {
        kind: CableUnknownKind::Backstay,
        span: None,
        side: Some(side),
    };
    put(left, backstay(SideDto::Left));
    for i in 0..n {
        put(
            bridge.cable_unknown_over_span(i),
            CableUnknownDto {
                kind: CableUnknownKind::Segment,
                span: Some(i + 1),
                side: None,
            },
        );
    }
    put(right, backstay(SideDto::Right));
    out.into_iter()
        .map(|d| {
            d.unwrap_or(CableUnknownDto {
                kind: CableUnknownKind::Cable,
                span: None,
                side: None,
            })
        })
        .collect()
}

/// The family counts of a spectrum.
pub(crate) fn counts_of(spectrum: &engine::Spectrum) -> Vec<FamilyCountDto> {
    spectrum
        .counts
        .iter()
        .map(|c| FamilyCountDto {
            symmetry: c.symmetry.into(),
            omega: c.omega,
            count: c.count,
        })
        .collect()
}
