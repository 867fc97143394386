//! The section study of Figs. 5-7 on `/sweep`: its request and result types.

use super::common::SymmetryDto;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use utoipa::ToSchema;
use utoipa::openapi::RefOr;
use utoipa::openapi::schema::{ObjectBuilder, Schema, SchemaType, Type};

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
    /// Span on which `r` is defined, 1-based (default: the longest span; a bridge has at most
    /// 100 spans).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 100)]
    pub reference_span: Option<usize>,
    /// Modes per symmetry family (default 5, at most 50).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 50, default = 5)]
    pub modes_per_family: Option<usize>,
}

/// One curve of the section study.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = StudyCurve)]
pub struct StudyCurveDto {
    /// The family.
    pub symmetry: SymmetryDto,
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
