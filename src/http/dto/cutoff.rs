//! `max_frequency` as a request gives it (a number in Hz, or the rule `"en1990"`), and the
//! `mode_cutoff` object in which every response states the cut-off it used.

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
