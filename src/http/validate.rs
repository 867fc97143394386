//! Field-level validation of a request body against the OpenAPI schema generated from the very
//! types the handlers deserialise into, so that every offending field is reported (serde stops at
//! the first) and the spec and the checks cannot drift apart.
//!
//! It understands the subset of JSON Schema that utoipa emits: `$ref`, `oneOf`/`anyOf`/`allOf`,
//! `type` (one or a list), `enum`, `properties`/`required`/`additionalProperties: false`,
//! `items`/`minItems`/`maxItems`, `minimum`/`maximum`/`exclusiveMinimum`/`exclusiveMaximum`.

use super::api::FieldProblem;
use super::problem::bounded;
use serde_json::{Map, Value};
use std::sync::OnceLock;

/// At most this many field errors are listed in one response.
pub const MAX_ERRORS: usize = 1000;

fn schemas() -> &'static Map<String, Value> {
    static S: OnceLock<Map<String, Value>> = OnceLock::new();
    S.get_or_init(|| {
        let doc = super::openapi::spec_value();
        doc.pointer("/components/schemas")
            .and_then(Value::as_object)
            .cloned()
            .unwrap_or_default()
    })
}

/// Checks `value` against the component schema `name`; every problem found, with its pointer.
pub fn check(name: &str, value: &Value) -> Vec<FieldProblem> {
    let mut errs = Vec::new();
    match schemas().get(name) {
        Some(schema) => walk(schema, value, "", &mut errs),
        None => errs.push(FieldProblem {
            pointer: String::new(),
            detail: format!("no schema {name}"),
        }),
    }
    errs.truncate(MAX_ERRORS);
    errs
}

/// RFC 6901 escaping of one reference token.
pub fn escape(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Number(n) if n.is_u64() || n.is_i64() => "integer",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    }
}

fn short(v: &Value) -> String {
    match v {
        Value::Array(a) => format!("an array of {}", a.len()),
        Value::Object(_) => "an object".to_string(),
        other => {
            let mut s = other.to_string();
            if s.len() > 60 {
                s.truncate((0..=57).rev().find(|&i| s.is_char_boundary(i)).unwrap_or(0));
                s.push_str("...");
            }
            s
        }
    }
}

fn matches_type(t: &str, v: &Value) -> bool {
    match t {
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        // serde's integers need an integer literal (24, not 24.0).
        "integer" => v.is_u64() || v.is_i64(),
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

fn resolve(schema: &Value) -> &Value {
    let mut s = schema;
    for _ in 0..16 {
        match s.get("$ref").and_then(Value::as_str) {
            Some(r) => match r
                .strip_prefix("#/components/schemas/")
                .and_then(|n| schemas().get(n))
            {
                Some(t) => s = t,
                None => return s,
            },
            None => return s,
        }
    }
    s
}

fn walk(schema: &Value, v: &Value, ptr: &str, errs: &mut Vec<FieldProblem>) {
    if errs.len() > MAX_ERRORS {
        return;
    }
    let schema = resolve(schema);
    if let Some(all) = schema.get("allOf").and_then(Value::as_array) {
        for s in all {
            walk(s, v, ptr, errs);
        }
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
            walk(non_null[0], v, ptr, errs);
            return;
        }
        // None fits: report the alternative of the value's own type (a string against the
        // string alternative's enum, a number against the number's bounds), else the first.
        let mut first = None;
        let mut same_type = None;
        for a in &non_null {
            let mut e = Vec::new();
            walk(a, v, ptr, &mut e);
            if e.is_empty() {
                return;
            }
            let declared = resolve(a).get("type").and_then(Value::as_str);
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
        if !types.is_empty() && !types.iter().any(|t| matches_type(t, v)) {
            let want = types
                .iter()
                .map(|t| {
                    if *t == "integer" {
                        "integer (no fraction, no exponent)"
                    } else {
                        t
                    }
                })
                .collect::<Vec<_>>()
                .join(" or ");
            push(
                errs,
                ptr,
                format!("must be {want}, got {} {}", kind(v), short(v)),
            );
            return;
        }
    }
    if let Some(options) = schema.get("enum").and_then(Value::as_array)
        && !options.contains(v)
    {
        let names: Vec<String> = options.iter().map(Value::to_string).collect();
        push(
            errs,
            ptr,
            format!("must be one of {}, got {}", names.join(", "), short(v)),
        );
        return;
    }
    match v {
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            if !x.is_finite() {
                push(errs, ptr, format!("must be a finite number, got {n}"));
                return;
            }
            let bound = |k: &str| schema.get(k).and_then(Value::as_f64);
            if let Some(m) = bound("exclusiveMinimum")
                && x <= m
            {
                push(errs, ptr, format!("must be > {m}, got {n}"));
            } else if let Some(m) = bound("minimum")
                && x < m
            {
                push(errs, ptr, format!("must be >= {m}, got {n}"));
            }
            if let Some(m) = bound("exclusiveMaximum")
                && x >= m
            {
                push(errs, ptr, format!("must be < {m}, got {n}"));
            } else if let Some(m) = bound("maximum")
                && x > m
            {
                push(errs, ptr, format!("must be <= {m} (server limit), got {n}"));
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
                    format!("must hold at least {m} items, got {}", a.len()),
                );
            }
            if let Some(m) = schema.get("maxItems").and_then(Value::as_u64)
                && a.len() as u64 > m
            {
                push(
                    errs,
                    ptr,
                    format!(
                        "must hold at most {m} items (server limit), got {}",
                        a.len()
                    ),
                );
                return;
            }
            if let Some(items) = schema.get("items") {
                for (i, item) in a.iter().enumerate() {
                    walk(items, item, &format!("{ptr}/{i}"), errs);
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
                    Some(s) => walk(s, val, &p, errs),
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
