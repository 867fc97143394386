//! Types that every compute route shares: a point on the bridge, a mode's symmetry, the `format`
//! query parameter, and the one rule for null in requests.

use crate::engine::Symmetry;
use crate::engine::response::MeasuringPoint;
use serde::{Deserialize, Deserializer, Serialize};
use serde_json::{Value, json};
use utoipa::ToSchema;
use utoipa::openapi::RefOr;
use utoipa::openapi::schema::Schema;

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
    /// Span number, 1-based (1..=n; a bridge has at most 100 spans).
    #[schema(minimum = 1, maximum = 100, example = 2)]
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

// ---------------------------------------------------------------------------------------------
// Unions of object kinds, as the schema states them
// ---------------------------------------------------------------------------------------------
//
// A body is read into a flat type whose fields are each optional. Where the fields exclude each
// other (a load's `force`, `axles`, `train`; a sweep's jobs; damping's forms; a free window's
// `periods` or `seconds`), the spec shows a union of kinds in the flat type's place, told apart
// by the property each requires, as every body was before (no tag): each kind has the other
// kinds' properties as null only (null is absent). A kind that requires nothing of its own (no
// damping) makes the union "at most one". The schema check (`validate`) keeps the error
// pointers per field by checking a value against the kind whose property it gives.

/// A property's schema without its `null`: a nullable `$ref` as the `$ref` (keeping the
/// description), a type list without `"null"`.
pub(crate) fn not_null(p: &Value) -> Value {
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

/// A union of object kinds, told apart by the property each requires (`kinds`: their
/// component names).
pub(crate) fn keyed_union(description: &str, kinds: &[&str]) -> RefOr<Schema> {
    let refs: Vec<serde_json::Value> = kinds
        .iter()
        .map(|k| serde_json::json!({"$ref": format!("#/components/schemas/{k}")}))
        .collect();
    serde_json::from_value(serde_json::json!({"description": description, "oneOf": refs}))
        .unwrap_or_default()
}

/// One kind of a union of object kinds: the flat type's schema `fields` (as JSON), described
/// by `description`, with `own` (if any) required and not null and every other property null
/// only, `why` saying why ("Not with `ratio`"), so that no body is of two kinds.
pub(crate) fn object_kind(
    fields: &Value,
    description: &str,
    own: Option<&str>,
    why: &str,
) -> RefOr<Schema> {
    let mut s = fields.clone();
    s["description"] = json!(description);
    if let Some(props) = s.get_mut("properties").and_then(Value::as_object_mut) {
        for (k, p) in props.iter_mut() {
            *p = if Some(k.as_str()) == own {
                not_null(p)
            } else {
                json!({
                    "type": "null",
                    "description": format!("{why}: leave it out (null is accepted as absent).")
                })
            };
        }
    }
    if let Some(o) = s.as_object_mut() {
        match own {
            Some(k) => {
                o.insert("required".to_string(), json!([k]));
            }
            None => {
                o.remove("required");
            }
        }
    }
    serde_json::from_value(s).unwrap_or_default()
}

// ---------------------------------------------------------------------------------------------
// "At least one of" rules, as the schema states them
// ---------------------------------------------------------------------------------------------
//
// Some objects need one of a few optional properties (a mode limit: `max_modes` or
// `max_frequency`, or both). The spec states such a rule as an `anyOf` of requirement
// alternatives (`required` with the property not null, since null is absent), beside the
// object's own schema in an `allOf`: an `anyOf` on the object itself would make a client
// generator (openapi-python-client) read the object as a union and lose its model. The schema
// check (`validate`) reports a body that meets no alternative once, at the field, in the
// words of the rule's description.

/// The requirement "`property` is given": present and not null.
pub(crate) fn given(property: &str) -> Value {
    json!({
        "required": [property],
        "properties": {property: {"not": {"type": "null"}}}
    })
}

/// A rule that an object meets by meeting at least one of `alternatives` (see [`given`]),
/// stated by `description`: one sentence, which the schema check also gives as the problem of
/// a body that meets none.
pub(crate) fn at_least_one(description: &str, alternatives: Vec<Value>) -> Value {
    json!({"description": description, "anyOf": alternatives})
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

impl From<crate::engine::response::Extremum> for AtDto {
    fn from(e: crate::engine::response::Extremum) -> Self {
        AtDto {
            time: e.time,
            position: e.position,
        }
    }
}
