//! `max_frequency` as a number (Hz) or as the rule `"en1990"`, and the `mode_cutoff` object in
//! which every response states the cut-off it used.

use super::routes::modes::modes_error;
use super::problem::Problem;
use crate::engine::cutoff::{en1990_cutoff, en1990_seconds};
use crate::engine::{self, modes::Solver};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use utoipa::ToSchema;
use utoipa::openapi::schema::{ObjectBuilder, OneOfBuilder, Schema, Type};
use utoipa::openapi::{RefOr, schema::SchemaType};

/// Description of `max_frequency` in the spec (shared by every request that takes it).
const MAX_FREQUENCY_DOC: &str = "Only modes up to this frequency: a number [Hz], > 0, or \
`\"en1990\"`: every mode up to max(30 Hz, 1.5 f1, f3) (EN 1990 A2.4.4.2.1(4)P), f1 and f3 the \
first and third natural frequencies of the bridge as computed (members of a group of equal \
frequencies counted one by one). A group of equal frequencies is never split.";

/// `max_frequency`: a frequency in Hz or a named rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum MaxFrequencyDto {
    /// A frequency [Hz], > 0.
    Hz(f64),
    /// A rule.
    Rule(FrequencyRuleDto),
}

/// The named rules of `max_frequency`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrequencyRuleDto {
    /// max(30 Hz, 1.5 f1, f3), EN 1990 A2.4.4.2.1(4)P.
    En1990,
}

impl utoipa::PartialSchema for MaxFrequencyDto {
    fn schema() -> RefOr<Schema> {
        let number = ObjectBuilder::new()
            .schema_type(SchemaType::Type(Type::Number))
            .exclusive_minimum(Some(0.0))
            .description(Some("A frequency [Hz], > 0."))
            .examples([serde_json::json!(30.0)]);
        let rule = ObjectBuilder::new()
            .schema_type(SchemaType::Type(Type::String))
            .enum_values(Some(["en1990"]))
            .description(Some(
                "`en1990`: max(30 Hz, 1.5 f1, f3) of EN 1990 A2.4.4.2.1(4)P [Hz].",
            ));
        OneOfBuilder::new()
            .item(number)
            .item(rule)
            .description(Some(MAX_FREQUENCY_DOC))
            .into()
    }
}

impl ToSchema for MaxFrequencyDto {
    fn name() -> Cow<'static, str> {
        Cow::Borrowed("MaxFrequency")
    }
}

/// The rule that bounded the modes used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
#[schema(as = CutoffRule)]
pub enum CutoffRuleDto {
    /// `max_frequency: "en1990"`: every mode up to max(30 Hz, 1.5 f1, f3).
    En1990,
    /// `max_frequency` given as a number: every mode up to it.
    MaxFrequency,
    /// `max_modes` (or the default mode count): the first modes, groups kept whole.
    MaxModes,
}

/// The mode cut-off a response used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = ModeCutoff)]
pub struct ModeCutoffDto {
    /// What bounded the modes: `en1990` (`max_frequency: "en1990"`), `max_frequency` (a number)
    /// or `max_modes` (the count, given or the default, was reached first).
    pub rule: CutoffRuleDto,
    /// The cut-off frequency [Hz]: for `en1990` and `max_frequency` the limit (every mode up to
    /// it is used, groups of equal frequencies whole); for `max_modes` the frequency of the
    /// highest mode used.
    #[schema(example = 30.0)]
    pub frequency: f64,
    /// The number of modes used, counted with multiplicity [-].
    #[schema(example = 267)]
    pub modes: usize,
    /// The first natural frequency f1 [Hz] (rule `en1990` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f1: Option<f64>,
    /// The third natural frequency f3 [Hz], members of a group of equal frequencies counted one
    /// by one (rule `en1990` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f3: Option<f64>,
}

/// A frequency limit, resolved to Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencyLimit {
    /// The limit [Hz].
    pub hz: f64,
    /// `en1990` or `max_frequency`.
    pub rule: CutoffRuleDto,
    /// f1 and f3 [Hz] of the `en1990` rule.
    pub f1_f3: Option<(f64, f64)>,
}

/// Resolves `max_frequency` to Hz: a number as given, `"en1990"` from the bridge's first three
/// natural frequencies (computed by `solver`, frequencies only).
pub fn resolve(
    solver: &Solver<'_>,
    max_frequency: Option<MaxFrequencyDto>,
    serial_limit: f64,
) -> Result<Option<FrequencyLimit>, Problem> {
    if let Some(MaxFrequencyDto::Rule(FrequencyRuleDto::En1990)) = max_frequency {
        // The rule's own solve (the first three frequencies) is estimated like every other.
        let estimate = en1990_seconds(solver).map_err(modes_error)?;
        engine::modes::cost::check(estimate, serial_limit).map_err(modes_error)?;
    }
    match max_frequency {
        None => Ok(None),
        Some(MaxFrequencyDto::Hz(hz)) => Ok(Some(FrequencyLimit {
            hz,
            rule: CutoffRuleDto::MaxFrequency,
            f1_f3: None,
        })),
        Some(MaxFrequencyDto::Rule(FrequencyRuleDto::En1990)) => {
            let c = en1990_cutoff(solver).map_err(modes_error)?;
            Ok(Some(FrequencyLimit {
                hz: c.frequency,
                rule: CutoffRuleDto::En1990,
                f1_f3: Some((c.f1, c.f3)),
            }))
        }
    }
}

/// The cut-off to report for the modes a limit gave: the count's when `max_modes` was given and
/// reached, the frequency limit's otherwise.
pub fn report(
    limit: Option<FrequencyLimit>,
    max_modes: Option<usize>,
    modes: &[engine::Mode],
) -> ModeCutoffDto {
    let top = modes.iter().map(|m| m.frequency()).fold(0.0, f64::max);
    let count_reached = max_modes.is_some_and(|k| modes.len() >= k);
    match limit {
        Some(l) if !count_reached => ModeCutoffDto {
            rule: l.rule,
            frequency: l.hz,
            modes: modes.len(),
            f1: l.f1_f3.map(|f| f.0),
            f3: l.f1_f3.map(|f| f.1),
        },
        _ => ModeCutoffDto {
            rule: CutoffRuleDto::MaxModes,
            frequency: top,
            modes: modes.len(),
            f1: None,
            f3: None,
        },
    }
}
