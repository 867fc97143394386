//! Envelopes along the girder (`sections`, issue 10 item 1): the request's spacing, the
//! answer's one entry per section, and the conversion of the engine's sections.

use super::common::AtDto;
use crate::engine::response as resp;
use crate::http::dto::problem::FieldProblem;
use crate::model::Bridge;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// Largest number of sections of one request (all spans together).
pub const MAX_SECTIONS: usize = 2000;

/// Where the sections fall: exactly one of `per_span` and `step`. Every span gets both its
/// ends, so a support's section appears twice (at the end of one span, at the start of the
/// next). Sections are counted apart from `points` (at most 2000 in all).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Sections, example = json!({"per_span": 41}))]
pub struct SectionsDto {
    /// Sections per span [-], evenly spaced, both span ends included: >= 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 2, maximum = 2000, example = 41)]
    pub per_span: Option<usize>,
    /// Largest distance between sections [length]: each span is divided into the fewest equal
    /// parts no longer than this, both ends included; > 0 and at most the shortest span.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(exclusive_minimum = 0.0)]
    pub step: Option<f64>,
}

/// The engine's sections of a request's `sections` (none when left out), or the problems at
/// `/sections`.
pub fn sections_of(
    bridge: &Bridge,
    sections: &Option<SectionsDto>,
) -> Result<Vec<resp::MeasuringPoint>, Vec<FieldProblem>> {
    let Some(s) = sections else {
        return Ok(Vec::new());
    };
    let problem = |pointer: &str, detail: String| {
        vec![FieldProblem {
            pointer: pointer.into(),
            detail,
        }]
    };
    let spacing = match (s.per_span, s.step) {
        (Some(n), None) => resp::SectionSpacing::PerSpan(n),
        (None, Some(step)) => resp::SectionSpacing::Step(step),
        _ => {
            return Err(problem(
                "/sections",
                "give exactly one of `per_span` and `step`".into(),
            ));
        }
    };
    let at = match spacing {
        resp::SectionSpacing::PerSpan(_) => "/sections/per_span",
        resp::SectionSpacing::Step(_) => "/sections/step",
    };
    // The count first: a tiny step is refused before anything is laid out.
    if let resp::SectionSpacing::Step(step) = spacing
        && step.is_finite()
        && step > 0.0
    {
        let parts: f64 = bridge
            .spans()
            .iter()
            .map(|sp| (sp.length / step).ceil() + 1.0)
            .sum();
        if parts > MAX_SECTIONS as f64 {
            return Err(problem(
                "/sections",
                format!(
                    "{parts} sections is over the limit of {MAX_SECTIONS} sections (a longer \
                     step gives fewer)"
                ),
            ));
        }
    }
    if let resp::SectionSpacing::PerSpan(n) = spacing
        && n.saturating_mul(bridge.spans().len()) > MAX_SECTIONS
    {
        return Err(problem(
            "/sections",
            format!(
                "{} sections ({n} per span, {} spans) is over the limit of {MAX_SECTIONS} \
                 sections",
                n.saturating_mul(bridge.spans().len()),
                bridge.spans().len()
            ),
        ));
    }
    resp::section_points(bridge, spacing).map_err(|e| match e {
        resp::ResponseError::InvalidOptions(d) => problem(at, d),
        other => problem(at, other.to_string()),
    })
}

/// The number of sections a request's `sections` gives (0 when left out or refused), for the
/// output-size estimate.
pub fn section_count(bridge: &crate::http::dto::bridge::BridgeDto, s: &Option<SectionsDto>) -> u64 {
    let Some(s) = s else { return 0 };
    let spans = bridge.spans.len() as u64;
    match (s.per_span, s.step) {
        (Some(n), None) => (n as u64).saturating_mul(spans),
        (None, Some(step)) if step.is_finite() && step > 0.0 => bridge
            .spans
            .iter()
            .map(|sp| (sp.length / step).ceil().min(1e9) as u64 + 1)
            .sum(),
        _ => 0,
    }
}

/// A quantity's extremes at a section along the crossing(s), dynamic.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[schema(as = SectionExtremes)]
pub struct SectionExtremesDto {
    /// Largest value over the forced phase and the free window, in the quantity's unit
    /// (deflection [length], moment [force length], shear [force], acceleration
    /// [length/s^2]).
    pub max: f64,
    /// Smallest value, in the same unit.
    pub min: f64,
    /// Where the largest value occurs.
    pub max_at: AtDto,
    /// Where the smallest value occurs.
    pub min_at: AtDto,
}

/// A quantity's exact static extremes at a section (the influence line under the load, no
/// modal truncation).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[schema(as = SectionStatic)]
pub struct SectionStaticDto {
    /// Largest static value, in the quantity's unit.
    pub max: f64,
    /// Smallest static value, in the same unit.
    pub min: f64,
}

/// A crossing of an envelope: its speed and train.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SectionCrossing)]
pub struct CrossingDto {
    /// Speed [length/s] (0: the static case of a sweep's alpha = 0).
    pub speed: f64,
    /// The train (an envelope's; left out in a speed sweep, which runs one load).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train: Option<String>,
}

/// The crossings of one quantity's extremes.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SectionExtremeCrossings)]
pub struct CriticalPairDto {
    /// Of the largest value.
    pub max: CrossingDto,
    /// Of the smallest value.
    pub min: CrossingDto,
}

/// Where each of a section's extremes occurs, over the speeds (and trains) of a sweep or an
/// envelope (the grid speeds: not refined between them).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = SectionCritical)]
pub struct SectionCriticalDto {
    /// Deflection.
    pub deflection: CriticalPairDto,
    /// Moment.
    pub moment: CriticalPairDto,
    /// Shear.
    pub shear: CriticalPairDto,
    /// Acceleration.
    pub acceleration: CriticalPairDto,
    /// Of the largest `deflection_amplification` (left out with it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deflection_amplification: Option<CrossingDto>,
    /// Of the largest `moment_amplification` (left out with it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment_amplification: Option<CrossingDto>,
}

/// The envelope at one section of the girder.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = Section)]
pub struct SectionDto {
    /// Span number, 1-based.
    #[schema(minimum = 1)]
    pub span: usize,
    /// Distance from the span's left end [length].
    pub x: f64,
    /// Deflection, positive downward [length].
    pub deflection: SectionExtremesDto,
    /// Bending moment `M = -E I Theta'`, sagging positive [force length].
    pub moment: SectionExtremesDto,
    /// Shear force `Q = k A G (eta' - Theta)` (Eq. 11), `dM/dx` in the static case [force].
    pub shear: SectionExtremesDto,
    /// Vertical acceleration, positive downward [length/s^2].
    pub acceleration: SectionExtremesDto,
    /// Exact static deflection's extremes [length].
    pub static_deflection: SectionStaticDto,
    /// Exact static moment's extremes [force length].
    pub static_moment: SectionStaticDto,
    /// Exact static shear's extremes [force].
    pub static_shear: SectionStaticDto,
    /// Eq. (33) of the deflection [%], `100 (max - static max) / static max` on the side
    /// (max or min) of the larger static magnitude, with the modal static (same modes) as for
    /// the points; left out where that static extreme is 0 (a support).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deflection_amplification: Option<f64>,
    /// Eq. (33) of the moment [%], the same way; left out where the static extreme is 0 (a
    /// hinged or free end).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment_amplification: Option<f64>,
    /// Sweeps and envelopes only: where each extreme occurs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub critical: Option<SectionCriticalDto>,
}

fn extremes(max: resp::Extremum, min: resp::Extremum) -> SectionExtremesDto {
    SectionExtremesDto {
        max: max.value,
        min: min.value,
        max_at: max.into(),
        min_at: min.into(),
    }
}

fn statics(q: &resp::SectionQuantity) -> SectionStaticDto {
    SectionStaticDto {
        max: q.static_exact_max.value,
        min: q.static_exact_min.value,
    }
}

/// The answer's sections; `critical` with the crossings of a sweep or an envelope (and the
/// trains' names of an envelope; `None` for a speed sweep).
pub fn sections_dto(
    sections: &[resp::SectionResponse],
    critical: Option<(&[resp::SectionCritical], Option<&[String]>)>,
) -> Vec<SectionDto> {
    sections
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let crit = critical.and_then(|(c, names)| {
                let c = c.get(i)?;
                let at = |x: resp::Crossing| CrossingDto {
                    speed: x.speed,
                    train: names.and_then(|n| n.get(x.train).cloned()),
                };
                let pair = |q: &resp::QuantityCritical| CriticalPairDto {
                    max: at(q.max),
                    min: at(q.min),
                };
                Some(SectionCriticalDto {
                    deflection: pair(&c.deflection),
                    moment: pair(&c.moment),
                    shear: pair(&c.shear),
                    acceleration: pair(&c.acceleration),
                    deflection_amplification: s
                        .deflection
                        .amplification
                        .map(|_| at(c.deflection.amplification)),
                    moment_amplification: s
                        .moment
                        .amplification
                        .map(|_| at(c.moment.amplification)),
                })
            });
            SectionDto {
                span: s.section.span + 1,
                x: s.section.x,
                deflection: extremes(s.deflection.max, s.deflection.min),
                moment: extremes(s.moment.max, s.moment.min),
                shear: extremes(s.shear.max, s.shear.min),
                acceleration: extremes(s.acceleration.max, s.acceleration.min),
                static_deflection: statics(&s.deflection),
                static_moment: statics(&s.moment),
                static_shear: statics(&s.shear),
                deflection_amplification: s.deflection.amplification,
                moment_amplification: s.moment.amplification,
                critical: crit,
            }
        })
        .collect()
}

/// The columns of the sections' CSV (one row per section), as the spec describes them.
pub const SECTIONS_CSV: &str = "With `sections`: the envelope along the girder instead, a \
header row, then one row per section in span and x order. Columns: `span` (1-based), `x` \
(from the span's left end [length]), `position` (from the bridge's left end [length]), \
`deflection_max`, `deflection_min` (dynamic deflection, positive downward [length]), \
`moment_max`, `moment_min` (bending moment, sagging positive [force length]), `shear_max`, \
`shear_min` (shear force Q = k A G (eta' - Theta) [force]), `acceleration_max`, \
`acceleration_min` ([length/s^2]), `static_deflection_max`, `static_deflection_min` (exact \
static [length]), `static_moment_max`, `static_moment_min` (exact static [force length]), \
`static_shear_max`, `static_shear_min` (exact static [force]), `deflection_amplification`, \
`moment_amplification` (Eq. 33 [%], empty where the static extreme is 0).";

/// The sections as CSV (see [`SECTIONS_CSV`]); `starts` the spans' start positions along the
/// bridge.
pub fn sections_csv(
    sections: &[SectionDto],
    starts: &[f64],
    w: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    writeln!(
        w,
        "span,x,position,deflection_max,deflection_min,moment_max,moment_min,shear_max,\
         shear_min,acceleration_max,acceleration_min,static_deflection_max,\
         static_deflection_min,static_moment_max,static_moment_min,static_shear_max,\
         static_shear_min,deflection_amplification,moment_amplification"
    )?;
    let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for s in sections {
        let position = starts.get(s.span - 1).copied().unwrap_or(0.0) + s.x;
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.span,
            s.x,
            position,
            s.deflection.max,
            s.deflection.min,
            s.moment.max,
            s.moment.min,
            s.shear.max,
            s.shear.min,
            s.acceleration.max,
            s.acceleration.min,
            s.static_deflection.max,
            s.static_deflection.min,
            s.static_moment.max,
            s.static_moment.min,
            s.static_shear.max,
            s.static_shear.min,
            opt(s.deflection_amplification),
            opt(s.moment_amplification),
        )?;
    }
    Ok(())
}

/// The engine's error of a request with `sections` as a problem: an estimate over the work
/// limit names `/sections` too (they are what a client can cut), any other as
/// [`crate::http::routes::moving::response_error`] gives it.
pub fn sections_error(e: resp::ResponseError, sections: bool) -> crate::http::problem::Problem {
    let cost = matches!(e, resp::ResponseError::TooExpensive { .. });
    let mut p = crate::http::routes::moving::response_error(e);
    if cost && sections && p.errors.is_none() {
        p.errors = Some(vec![FieldProblem {
            pointer: "/sections".into(),
            detail: format!("{} (the sections count in it)", p.detail),
        }]);
    }
    p
}
