//! Field-level validation of a request body against the OpenAPI schema generated from the very
//! types the handlers deserialise into, so that every offending field is reported (serde stops at
//! the first) and the spec and the checks cannot drift apart.
//!
//! It understands the subset of JSON Schema that utoipa emits: `$ref`, `oneOf`/`anyOf`/`allOf`,
//! `not`, `type` (one or a list), `enum`, `properties`/`required`/`additionalProperties: false`,
//! `items`/`minItems`/`maxItems`/`uniqueItems`/`contains`,
//! `minimum`/`maximum`/`exclusiveMinimum`/`exclusiveMaximum`.
//!
//! Three kinds of union get errors per field rather than at the union: a nullable schema (the
//! one alternative that is not null), a union of object kinds told apart by the properties
//! each requires (checked as the kind the value gives, see `choose_kind`), and an "at least
//! one of" rule, an `anyOf` of requirements (`required` and property constraints only), which
//! a value meeting none breaks once, at the field to give, in the words of the rule's
//! `description` (see `at_least_one`). Any other union reports the alternative of the value's
//! own type.
//!
//! An `integer` is what JSON Schema 2020-12 says it is: a number with no fractional part, so
//! `2.0` and `2e0` are integers. serde's integer types take only an integer literal, so
//! [`Validator::check`] rewrites such a number, where the schema asks for an integer, as the integer it is
//! before the body is deserialised.

use super::dto::problem::FieldProblem;
use super::problem::bounded;
use serde_json::{Map, Value};

/// At most this many field errors are listed in one response.
pub const MAX_ERRORS: usize = 1000;

/// The component schemas of one OpenAPI document, against which bodies are checked.
#[derive(Debug, Clone, Default)]
pub struct Validator {
    schemas: Map<String, Value>,
}

impl Validator {
    /// A validator of the component schemas of `doc` (an OpenAPI document as JSON).
    pub fn new(doc: &Value) -> Self {
        Validator {
            schemas: doc
                .pointer("/components/schemas")
                .and_then(Value::as_object)
                .cloned()
                .unwrap_or_default(),
        }
    }

    /// Checks `value` against the component schema `name`; every problem found, with its
    /// pointer. A number with no fractional part where the schema asks for an integer (`2.0`)
    /// is rewritten in `value` as that integer (`2`), so that serde reads it as the schema does.
    pub fn check(&self, name: &str, value: &mut Value) -> Vec<FieldProblem> {
        let mut errs = Vec::new();
        let mut ints = Vec::new();
        let defs = &self.schemas;
        match defs.get(name) {
            Some(schema) => walk(defs, schema, value, "", &mut errs, &mut ints),
            None => errs.push(FieldProblem {
                pointer: String::new(),
                detail: format!("no schema {name}"),
            }),
        }
        for ptr in ints {
            if let Some(v) = value.pointer_mut(&ptr)
                && let Some(i) = integral(v)
            {
                *v = i;
            }
        }
        errs.truncate(MAX_ERRORS);
        errs
    }
}

/// The largest magnitude up to which every integer is a double: beyond it `2^53 + 1.0` is not
/// the integer it reads as, so such a number is not taken for one.
const EXACT_INTEGERS: f64 = 9_007_199_254_740_992.0;

/// A number with no fractional part given with one (`2.0`, `2e0`), as the integer it is.
fn integral(v: &Value) -> Option<Value> {
    let n = v.as_number()?;
    if n.is_u64() || n.is_i64() {
        return None;
    }
    let x = n.as_f64()?;
    if x.fract() != 0.0 || x.abs() > EXACT_INTEGERS {
        return None;
    }
    // Exact: |x| <= 2^53 and no fraction.
    #[allow(clippy::cast_possible_truncation)]
    let i = x as i64;
    Some(Value::from(i))
}

/// RFC 6901 escaping of one reference token.
pub fn escape(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

/// The client's value in a few words, for an error text: its kind and, for a scalar, the
/// value itself (bounded), e.g. `null`, `the number 2.5`, `the string "abc"`, `an array of 2
/// items`.
fn short(v: &Value) -> String {
    let bounded = |s: String| {
        let mut s = s;
        if s.len() > 60 {
            s.truncate((0..=57).rev().find(|&i| s.is_char_boundary(i)).unwrap_or(0));
            s.push_str("...");
        }
        s
    };
    match v {
        Value::Null => "null".to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => format!("the number {}", bounded(n.to_string())),
        Value::String(_) => format!("the string {}", bounded(v.to_string())),
        Value::Array(a) => format!("an array of {}", items(a.len())),
        Value::Object(_) => "an object".to_string(),
    }
}

/// A bound as an error text quotes it: `1e-30`, not thirty decimals.
fn bound_text(m: f64) -> String {
    if m != 0.0 && !(1e-4..1e15).contains(&m.abs()) {
        format!("{m:e}")
    } else {
        m.to_string()
    }
}

/// A count of array items in words: `1 item`, `2 items`.
fn items(n: usize) -> String {
    if n == 1 {
        "1 item".to_string()
    } else {
        format!("{n} items")
    }
}

/// A schema type as an error text names it.
fn article(t: &str) -> &str {
    match t {
        "null" => "null",
        "boolean" => "a boolean",
        "integer" => "an integer",
        "number" => "a number",
        "string" => "a string",
        "array" => "an array",
        "object" => "an object",
        other => other,
    }
}

/// The properties an object of `schema` surely has: an object's `required`, or for a union of
/// such (a sweep's speed sweep, over `speeds` or `alpha`) those every alternative requires. None
/// when `schema` is neither.
fn required_of(defs: &Map<String, Value>, schema: &Value) -> Option<Vec<String>> {
    let s = resolve(defs, schema);
    if s.get("type").and_then(Value::as_str) == Some("object") {
        return Some(
            s.get("required")
                .and_then(Value::as_array)
                .map(|r| {
                    r.iter()
                        .filter_map(Value::as_str)
                        .map(str::to_string)
                        .collect()
                })
                .unwrap_or_default(),
        );
    }
    let alts = s.get("oneOf").and_then(Value::as_array)?;
    let mut all: Option<Vec<String>> = None;
    for a in alts {
        let r = required_of(defs, a)?;
        all = Some(match all {
            None => r,
            Some(prev) => prev.into_iter().filter(|p| r.contains(p)).collect(),
        });
    }
    all
}

/// For a union of object kinds told apart by the properties each requires (no tag): each
/// kind's own required properties, those no other kind requires (a load's `force`, `axles` or
/// `train`, its `speed` being required by all; a sweep's `load`, `envelope` or `study`, its
/// `points` being required by two). One kind may require nothing of its own (no damping): the
/// union is then "at most one". None when the alternatives are not such kinds.
fn keyed_kinds(defs: &Map<String, Value>, alts: &[&Value]) -> Option<Vec<Vec<String>>> {
    let required: Vec<Vec<String>> = alts
        .iter()
        .map(|a| required_of(defs, a))
        .collect::<Option<_>>()?;
    let own: Vec<Vec<String>> = required
        .iter()
        .enumerate()
        .map(|(i, r)| {
            r.iter()
                .filter(|p| {
                    required
                        .iter()
                        .enumerate()
                        .all(|(j, other)| j == i || !other.contains(p))
                })
                .cloned()
                .collect::<Vec<_>>()
        })
        .collect();
    let open = own.iter().filter(|o| o.is_empty()).count();
    (open <= 1 && own.len() > open).then_some(own)
}

/// Checks an object against the kind of a keyed union whose own properties it gives (null is
/// absent), so that its problems point at its fields (`/load/force`), not at the union; a value
/// that gives no kind's properties, or more than one kind's, is one problem at the union, or,
/// when the union is the whole body (whose pointer names no field), at the kinds' properties:
/// at the first kind's when none is given, at each given kind's when several are. A value that
/// gives none is of the kind that requires nothing of its own, if the union has one.
fn choose_kind(
    defs: &Map<String, Value>,
    alts: &[&Value],
    kinds: &[Vec<String>],
    v: &Value,
    ptr: &str,
    errs: &mut Vec<FieldProblem>,
    ints: &mut Vec<String>,
) {
    let given = |k: &String| v.get(k).is_some_and(|x| !x.is_null());
    // The kind that requires nothing of its own, if any ("at most one").
    let open = kinds.iter().position(Vec::is_empty);
    let chosen: Vec<usize> = (0..kinds.len())
        .filter(|&i| Some(i) != open && kinds[i].iter().all(given))
        .collect();
    let named = |ks: &[usize]| {
        let names: Vec<String> = ks
            .iter()
            .map(|&i| {
                kinds[i]
                    .iter()
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(" with ")
            })
            .collect();
        match names.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
            Some((last, _)) => last.clone(),
            None => String::new(),
        }
    };
    let all: Vec<usize> = (0..kinds.len()).filter(|&i| Some(i) != open).collect();
    let rule = if open.is_some() {
        "at most one"
    } else {
        "exactly one"
    };
    let at = |ks: &[usize]| -> Vec<String> {
        if ptr.is_empty() {
            ks.iter()
                .map(|&i| format!("/{}", escape(&kinds[i][0])))
                .collect()
        } else {
            vec![ptr.to_string()]
        }
    };
    let (pointers, detail) = match chosen.as_slice() {
        [one] => return walk(defs, alts[*one], v, ptr, errs, ints),
        [] => match open {
            Some(o) => return walk(defs, alts[o], v, ptr, errs, ints),
            None => (
                at(&all[..1]),
                format!("must give exactly one of {}, not none of them", named(&all)),
            ),
        },
        many => (
            at(many),
            format!("must give {rule} of {}, not {}", named(&all), named(many)),
        ),
    };
    for p in pointers {
        push(errs, &p, detail.clone());
    }
}

/// Whether `alt` is a requirement on an object, as an "at least one of" rule's alternatives are
/// (see `dto::common::at_least_one`): `required` properties and constraints on properties, no
/// type or reference of its own.
fn is_requirement(alt: &Value) -> bool {
    alt.as_object().is_some_and(|o| {
        !o.is_empty()
            && o.keys()
                .all(|k| matches!(k.as_str(), "required" | "properties" | "description"))
    })
}

/// Checks an object against an "at least one of" rule (`anyOf` of requirements): when it meets
/// none, one problem, in the words of the rule's `description` (a generated text without one),
/// at the first property of the alternatives that the object gives (present and not null: a
/// given one that fails its constraint, an empty `trains`), else at the first alternative's
/// first required property (the one to give).
fn at_least_one(
    defs: &Map<String, Value>,
    rule: &Value,
    alts: &[Value],
    v: &Value,
    ptr: &str,
    errs: &mut Vec<FieldProblem>,
) {
    let meets = |a: &Value| {
        let mut e = Vec::new();
        walk(defs, a, v, ptr, &mut e, &mut Vec::new());
        e.is_empty()
    };
    if alts.iter().any(meets) {
        return;
    }
    let named: Vec<&str> = alts
        .iter()
        .flat_map(|a| {
            a.get("required")
                .and_then(Value::as_array)
                .into_iter()
                .flatten()
        })
        .filter_map(Value::as_str)
        .collect();
    let Some(first) = named.first() else {
        return;
    };
    let at = named
        .iter()
        .find(|k| v.get(**k).is_some_and(|x| !x.is_null()))
        .unwrap_or(first);
    let detail = match rule.get("description").and_then(Value::as_str) {
        Some(d) => {
            let d = d.trim().trim_end_matches('.');
            let mut c = d.chars();
            c.next().map_or_else(String::new, |f| {
                f.to_lowercase().chain(c).collect::<String>()
            })
        }
        None => {
            let names: Vec<String> = named.iter().map(|k| format!("`{k}`")).collect();
            let list = match names.split_last() {
                Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
                _ => names.concat(),
            };
            format!("must give at least one of {list}")
        }
    };
    push(errs, &format!("{ptr}/{}", escape(at)), detail);
}

fn matches_type(t: &str, v: &Value) -> bool {
    match t {
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        // JSON Schema's integer: no fractional part (24 and 24.0 alike; see `integral`).
        "integer" => v.is_u64() || v.is_i64() || integral(v).is_some(),
        "number" => v.is_number(),
        "string" => v.is_string(),
        "array" => v.is_array(),
        "object" => v.is_object(),
        _ => true,
    }
}

fn push(errs: &mut Vec<FieldProblem>, ptr: &str, detail: String) {
    if errs.len() < MAX_ERRORS + 1 {
        errs.push(FieldProblem {
            pointer: ptr.to_string(),
            detail,
        });
    }
}

fn resolve<'a>(defs: &'a Map<String, Value>, schema: &'a Value) -> &'a Value {
    let mut s = schema;
    for _ in 0..16 {
        match s.get("$ref").and_then(Value::as_str) {
            Some(r) => match r
                .strip_prefix("#/components/schemas/")
                .and_then(|n| defs.get(n))
            {
                Some(t) => s = t,
                None => return s,
            },
            None => return s,
        }
    }
    s
}

/// Checks `v` at `ptr` against `schema`: problems go to `errs`, the pointers of integers written
/// with a fraction (`2.0`) to `ints`.
fn walk(
    defs: &Map<String, Value>,
    schema: &Value,
    v: &Value,
    ptr: &str,
    errs: &mut Vec<FieldProblem>,
    ints: &mut Vec<String>,
) {
    if errs.len() > MAX_ERRORS {
        return;
    }
    let schema = resolve(defs, schema);
    if let Some(all) = schema.get("allOf").and_then(Value::as_array) {
        for s in all {
            walk(defs, s, v, ptr, errs, ints);
        }
    }
    if let Some(n) = schema.get("not") {
        let mut e = Vec::new();
        walk(defs, n, v, ptr, &mut e, &mut Vec::new());
        if e.is_empty() {
            let what = match resolve(defs, n).get("type").and_then(Value::as_str) {
                Some(t) => article(t).to_string(),
                None => "of the excluded form".to_string(),
            };
            push(errs, ptr, format!("must not be {what}"));
        }
    }
    if let Some(alts) = schema.get("anyOf").and_then(Value::as_array)
        && alts.iter().all(is_requirement)
    {
        if v.is_object() {
            at_least_one(defs, schema, alts, v, ptr, errs);
        }
        return;
    }
    if let Some(alts) = schema
        .get("oneOf")
        .or_else(|| schema.get("anyOf"))
        .and_then(Value::as_array)
    {
        let non_null: Vec<&Value> = alts
            .iter()
            .filter(|a| a.get("type").and_then(Value::as_str) != Some("null"))
            .collect();
        if v.is_null() && non_null.len() < alts.len() {
            return;
        }
        if non_null.len() == 1 {
            walk(defs, non_null[0], v, ptr, errs, ints);
            return;
        }
        if let Some(kinds) = keyed_kinds(defs, &non_null)
            && v.is_object()
        {
            choose_kind(defs, &non_null, &kinds, v, ptr, errs, ints);
            return;
        }
        // None fits: report the alternative of the value's own type (a string against the
        // string alternative's enum, a number against the number's bounds), else the first.
        let mut first = None;
        let mut same_type = None;
        for a in &non_null {
            let mut e = Vec::new();
            // The integers of the alternative that fits, only.
            let mut i = Vec::new();
            walk(defs, a, v, ptr, &mut e, &mut i);
            if e.is_empty() {
                ints.extend(i);
                return;
            }
            let declared = resolve(defs, a).get("type").and_then(Value::as_str);
            if same_type.is_none() && declared.is_some_and(|t| matches_type(t, v)) {
                same_type = Some(e.clone());
            }
            first.get_or_insert(e);
        }
        errs.extend(same_type.or(first).unwrap_or_default());
        return;
    }
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        if types == ["null"] && !v.is_null() {
            // A property of another kind of a union (a sweep load's `speed`).
            push(
                errs,
                ptr,
                format!("must be left out here (or null), not {}", short(v)),
            );
            return;
        }
        if !types.is_empty() && !types.iter().any(|t| matches_type(t, v)) {
            let want = types
                .iter()
                .map(|t| article(t))
                .collect::<Vec<_>>()
                .join(" or ");
            push(errs, ptr, format!("must be {want}, not {}", short(v)));
            return;
        }
        if types.contains(&"integer") && integral(v).is_some() {
            ints.push(ptr.to_string());
        }
    }
    if let Some(options) = schema.get("enum").and_then(Value::as_array)
        && !options.contains(v)
    {
        let names: Vec<String> = options.iter().map(Value::to_string).collect();
        push(
            errs,
            ptr,
            format!("must be one of {}, not {}", names.join(", "), short(v)),
        );
        return;
    }
    match v {
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            if !x.is_finite() {
                push(errs, ptr, format!("must be a finite number, not {n}"));
                return;
            }
            let bound = |k: &str| schema.get(k).and_then(Value::as_f64);
            if let Some(m) = bound("exclusiveMinimum")
                && x <= m
            {
                push(errs, ptr, format!("must be > {}, not {n}", bound_text(m)));
            } else if let Some(m) = bound("minimum")
                && x < m
            {
                push(errs, ptr, format!("must be >= {}, not {n}", bound_text(m)));
            }
            if let Some(m) = bound("exclusiveMaximum")
                && x >= m
            {
                push(errs, ptr, format!("must be < {}, not {n}", bound_text(m)));
            } else if let Some(m) = bound("maximum")
                && x > m
            {
                push(
                    errs,
                    ptr,
                    format!("must be <= {} (a server limit), not {n}", bound_text(m)),
                );
            }
        }
        Value::String(s) => {
            if let Some(m) = schema.get("maxLength").and_then(Value::as_u64)
                && s.chars().count() as u64 > m
            {
                push(errs, ptr, format!("must be at most {m} characters long"));
            }
        }
        Value::Array(a) => {
            if let Some(m) = schema.get("minItems").and_then(Value::as_u64)
                && (a.len() as u64) < m
            {
                push(
                    errs,
                    ptr,
                    format!("must hold at least {m}, not {}", items(a.len())),
                );
            }
            if let Some(m) = schema.get("maxItems").and_then(Value::as_u64)
                && a.len() as u64 > m
            {
                push(
                    errs,
                    ptr,
                    format!(
                        "must hold at most {m} (a server limit), not {}",
                        items(a.len())
                    ),
                );
                return;
            }
            if let Some(items) = schema.get("items") {
                for (i, item) in a.iter().enumerate() {
                    walk(defs, items, item, &format!("{ptr}/{i}"), errs, ints);
                }
            }
            if let Some(c) = schema.get("contains")
                && !a.iter().any(|item| {
                    let mut e = Vec::new();
                    walk(defs, c, item, ptr, &mut e, &mut Vec::new());
                    e.is_empty()
                })
            {
                push(
                    errs,
                    ptr,
                    "must hold at least one item of the form `contains` states".to_string(),
                );
            }
            if schema.get("uniqueItems") == Some(&Value::Bool(true)) {
                for (i, item) in a.iter().enumerate() {
                    if let Some(j) = a[..i].iter().position(|x| x == item) {
                        push(
                            errs,
                            &format!("{ptr}/{i}"),
                            format!("must not repeat item {j}, {}", short(item)),
                        );
                    }
                }
            }
        }
        Value::Object(o) => {
            let props = schema.get("properties").and_then(Value::as_object);
            if let Some(req) = schema.get("required").and_then(Value::as_array) {
                for r in req.iter().filter_map(Value::as_str) {
                    if !o.contains_key(r) {
                        push(
                            errs,
                            &format!("{ptr}/{}", escape(r)),
                            "is required".to_string(),
                        );
                    }
                }
            }
            let closed = schema.get("additionalProperties") == Some(&Value::Bool(false));
            for (k, val) in o {
                let p = format!("{ptr}/{}", escape(k));
                match props.and_then(|p| p.get(k)) {
                    Some(s) => walk(defs, s, val, &p, errs, ints),
                    None if closed => {
                        // A client's key is quoted (and pointed at) by a bounded prefix.
                        let p = format!("{ptr}/{}", escape(&bounded(k)));
                        let known: Vec<&str> = props
                            .map(|p| p.keys().map(String::as_str).collect())
                            .unwrap_or_default();
                        push(
                            errs,
                            &p,
                            format!(
                                "unknown field `{}`; expected one of: {}",
                                bounded(k),
                                known.join(", ")
                            ),
                        );
                    }
                    None => {}
                }
            }
        }
        _ => {}
    }
}

/// Merges field problems, keeping the first one per pointer, in order.
pub fn merge(mut a: Vec<FieldProblem>, b: Vec<FieldProblem>) -> Vec<FieldProblem> {
    for e in b {
        if !a.iter().any(|x| x.pointer == e.pointer) {
            a.push(e);
        }
    }
    a.truncate(MAX_ERRORS);
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// A validator of one component `T`: an object with two optional limits, `a` (an integer)
    /// and `b`, and the rule `rule` beside it.
    fn validator(rule: Value) -> Validator {
        Validator::new(&json!({"components": {"schemas": {"T": {
            "type": "object",
            "additionalProperties": false,
            "properties": {
                "a": {"type": ["integer", "null"], "minimum": 1},
                "b": {"type": ["array", "null"], "items": {"type": "number"}}
            },
            "allOf": [rule]
        }}}}))
    }

    fn problems(v: &Validator, body: Value) -> Vec<(String, String)> {
        let mut body = body;
        v.check("T", &mut body)
            .into_iter()
            .map(|p| (p.pointer, p.detail))
            .collect()
    }

    fn given(k: &str) -> Value {
        json!({"required": [k], "properties": {k: {"not": {"type": "null"}}}})
    }

    #[test]
    fn an_at_least_one_rule_is_one_problem_at_the_field_in_its_own_words() {
        let v = validator(json!({
            "description": "Give `a` or `b` (or both).",
            "anyOf": [given("a"), given("b")]
        }));
        for ok in [
            json!({"a": 2}),
            json!({"b": []}),
            json!({"a": null, "b": [1]}),
        ] {
            assert!(problems(&v, ok.clone()).is_empty(), "{ok}");
        }
        let want = vec![("/a".to_string(), "give `a` or `b` (or both)".to_string())];
        for bad in [json!({}), json!({"a": null}), json!({"a": null, "b": null})] {
            assert_eq!(problems(&v, bad.clone()), want, "{bad}");
        }
        // The object's own checks still run, and a given field that fails them is not also
        // missing: `a: 0` is one problem, its bound.
        assert_eq!(
            problems(&v, json!({"a": 0})),
            vec![("/a".to_string(), "must be >= 1, not 0".to_string())]
        );
        assert_eq!(
            problems(&v, json!({"c": 1}))
                .into_iter()
                .map(|p| p.0)
                .collect::<Vec<_>>(),
            vec!["/a", "/c"]
        );
    }

    #[test]
    fn an_at_least_one_rule_points_at_the_given_field_that_fails_it() {
        // At least one item in `b`, or `b` left out with `a` given.
        let v = validator(json!({
            "anyOf": [
                {"required": ["b"], "properties": {"b": {"type": "array", "minItems": 1}}},
                {"required": ["a"], "properties": {"a": {"not": {"type": "null"}}, "b": {"type": "null"}}}
            ]
        }));
        assert!(problems(&v, json!({"b": [1]})).is_empty());
        assert!(problems(&v, json!({"a": 1})).is_empty());
        // Without a description the text is generated; an empty `b` is the given field.
        assert_eq!(
            problems(&v, json!({"a": 1, "b": []})),
            vec![(
                "/b".to_string(),
                "must give at least one of `b` and `a`".to_string()
            )]
        );
        assert_eq!(problems(&v, json!({}))[0].0, "/b");
    }

    #[test]
    fn contains_asks_for_one_matching_item() {
        let v = Validator::new(&json!({"components": {"schemas": {"T": {
            "type": "array",
            "contains": {"type": "null"}
        }}}}));
        for ok in [json!([1, null]), json!([null])] {
            let mut ok = ok;
            assert!(v.check("T", &mut ok).is_empty(), "{ok}");
        }
        for bad in [json!([]), json!([1, 2])] {
            let mut bad = bad;
            let e = v.check("T", &mut bad);
            assert_eq!(e.len(), 1, "{bad}");
            assert_eq!(e[0].pointer, "");
        }
    }

    #[test]
    fn not_refuses_what_its_schema_accepts() {
        let v = Validator::new(&json!({"components": {"schemas": {"T": {
            "not": {"type": "null"}
        }}}}));
        let mut ok = json!(1);
        assert!(v.check("T", &mut ok).is_empty());
        let mut null = Value::Null;
        let e = v.check("T", &mut null);
        assert_eq!(e.len(), 1);
        assert_eq!(
            (e[0].pointer.as_str(), e[0].detail.as_str()),
            ("", "must not be null")
        );
    }
}
