//! Types that every compute route shares: a point on the bridge, a mode's symmetry, the `format`
//! query parameter, and the one rule for null in requests.

use crate::engine::Symmetry;
use crate::engine::response::MeasuringPoint;
use serde::{Deserialize, Deserializer, Serialize};
use utoipa::ToSchema;

// One rule for null in every request: an optional field given as `null` means the same as the
// field left out. `Option` fields get that from serde; a field with a default other than
// `None` gets it from `null_as_default`, or from its own function beside it (`bridge`'s
// `gravity_or_default`, `true_unless_false`): serde's `default` alone applies only to a missing
// field.

/// A field whose default is its type's `Default`: null or absent is that default.
pub(crate) fn null_as_default<'de, D, T>(d: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de> + Default,
{
    Ok(Option::<T>::deserialize(d)?.unwrap_or_default())
}

/// A point on the bridge.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Point)]
pub struct PointDto {
    /// Span number, 1-based (1..=n).
    #[schema(minimum = 1, example = 2)]
    pub span: usize,
    /// Distance from the span's left end [length], `0 <= x <= L`.
    #[schema(minimum = 0.0, example = 385.0)]
    pub x: f64,
}

/// The engine's measuring points of requested points (spans 0-based there).
pub fn points_of(points: &[PointDto]) -> Vec<MeasuringPoint> {
    points
        .iter()
        .map(|p| MeasuringPoint {
            span: p.span - 1,
            x: p.x,
        })
        .collect()
}

/// Symmetry family of a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
#[schema(as = Symmetry)]
pub enum SymmetryDto {
    /// Mirror-symmetric deflection.
    Symmetric,
    /// Mirror-antisymmetric deflection (Table 3's "asymmetric").
    Antisymmetric,
    /// The bridge is not mirror-symmetric.
    None,
}

impl From<Symmetry> for SymmetryDto {
    fn from(s: Symmetry) -> Self {
        match s {
            Symmetry::Symmetric => SymmetryDto::Symmetric,
            Symmetry::Antisymmetric => SymmetryDto::Antisymmetric,
            Symmetry::None => SymmetryDto::None,
        }
    }
}

/// The `format` query parameter: the representation of a result (overrides `Accept`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum FormatParam {
    /// `application/json` (default).
    Json,
    /// `image/svg+xml`: a plot.
    Svg,
    /// `text/csv`: a table.
    Csv,
}
