//! The OpenAPI 3.1 document, generated from the types and handlers the service uses, and the
//! committed copy (`openapi/openapi.json`) that `GET /openapi.json` serves byte for byte.
//! `tests/it/spec_drift.rs` fails when they differ (regenerate with
//! `UPDATE_OPENAPI=1 cargo test --test it spec_drift`).

use super::dto::common::FormatParam;
use super::dto::modes::{ModesRequest, ModesResponse};
use super::dto::problem::{FieldProblem, ProblemDto};
use super::dto::response::{ResponseRequest, ResponseResponse};
use super::dto::sweep::{
    EnvelopeSweepByAlpha, EnvelopeSweepBySpeeds, EnvelopeSweepRequest, EnvelopeSweepResult,
    SpeedSweepByAlpha, SpeedSweepBySpeeds, SpeedSweepRequest, SpeedSweepResult, StudySweepRequest,
    StudySweepResult, SweepRequestUnion, SweepResultUnion,
};
use super::routes::{examples, modes, ops, response, sweep};
use super::validate::Validator;
use serde_json::{Value, json};
use std::sync::OnceLock;
use utoipa::OpenApi;

/// The committed document, served as is (by [`ops::openapi_json`]).
pub use super::routes::ops::COMMITTED;

/// The API document.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "bridge-dynamics",
        description = "Free vibration and moving-load response of multi-span suspension bridges with a \
Timoshenko stiffening girder, after Hayashikawa (1983). Units: any consistent system; loads are weights \
(force per length), mass per length is dead_load / gravity; time in s, omega in rad/s, frequency in Hz. \
Deflections and loads are positive downward. Every error is application/problem+json (RFC 9457).",
        license(name = "MIT", identifier = "MIT"),
        contact(name = "bridge-dynamics maintainers", url = "https://bridge-dynamics.example")
    ),
    servers((url = "/", description = "The service itself, wherever it is served from")),
    paths(
        modes::modes,
        response::response,
        sweep::sweep,
        examples::examples_list,
        examples::example_get,
        ops::problem_type_get,
        ops::openapi_json,
        ops::healthz,
        ops::readyz,
        ops::metrics,
    ),
    components(schemas(
        ModesRequest, ModesResponse, ResponseRequest, ResponseResponse, SweepRequestUnion,
        SpeedSweepRequest, EnvelopeSweepRequest, SpeedSweepBySpeeds, SpeedSweepByAlpha,
        EnvelopeSweepBySpeeds, EnvelopeSweepByAlpha, StudySweepRequest,
        SweepResultUnion, SpeedSweepResult, EnvelopeSweepResult, StudySweepResult,
        ProblemDto, FieldProblem, FormatParam
    )),
    tags(
        (name = "analysis", description = "Free vibration and moving loads"),
        (name = "examples", description = "The paper's example bridge as ready requests"),
        (name = "documentation", description = "This document"),
        (name = "operations", description = "Probes and metrics"),
    )
)]
pub struct ApiDoc;

/// The generated document as JSON, with what every operation shares (see [`complete`]).
pub fn spec_value() -> serde_json::Value {
    let mut doc = serde_json::to_value(ApiDoc::openapi()).unwrap_or_default();
    complete(&mut doc);
    doc
}

/// The checks of request bodies against this document's schemas, made once.
pub fn validator() -> &'static Validator {
    static V: OnceLock<Validator> = OnceLock::new();
    V.get_or_init(|| Validator::new(&spec_value()))
}

/// Served examples left out of the spec's named `examples`: `innoshima-hslm-envelope` takes
/// about 23 s on 2 cores (the service's heaviest documented request), and a spec example is
/// what every schema-driven tester posts first. It stays at `GET /examples/{name}`.
pub const NOT_IN_SPEC: &[&str] = &["innoshima-hslm-envelope"];

/// The "at least one of" rules the schema states beside an object's own schema (see
/// [`super::dto::common::at_least_one`]), by component: each goes into the component's `allOf`.
fn at_least_one_rules() -> [(&'static str, Value); 3] {
    [
        ("ModesRequest", super::dto::modes::limits_rule()),
        ("Envelope", super::dto::envelope::trains_rule()),
        ("Bridge", super::dto::bridge::towers_rule()),
    ]
}

/// What every operation shares, stated once here rather than in each handler's attribute:
/// - `security: []`: the service authenticates nobody itself (it sits behind a gateway that
///   does), stated so that a linter or a client generator need not guess;
/// - a `405` with its `Allow` header (every route answers a wrong method so);
/// - a `default` problem response (any other status is a problem too);
/// - `Retry-After` on every `503` and `504` that an operation declares;
/// - on each POST's `200` with a `text/csv` representation, its columns and their units;
/// - every property's description where generators read it (see [`hoist_descriptions`]);
/// - in each POST's `requestBody`, the served examples of its route as named `examples` (the
///   bodies of `GET /examples/{name}`, so a client can try each as is), but [`NOT_IN_SPEC`];
/// - the "at least one of" rules of [`at_least_one_rules`], which utoipa cannot attach to a
///   derived object;
/// - the names of the examples and of the problem types as the `enum` of the path parameter
///   that names one.
fn complete(doc: &mut Value) {
    doc["security"] = json!([]);
    hoist_descriptions(doc);
    for (name, rule) in at_least_one_rules() {
        if let Some(schema) = doc
            .pointer_mut(&format!("/components/schemas/{name}"))
            .and_then(Value::as_object_mut)
        {
            schema.insert("allOf".to_string(), json!([rule]));
        }
    }
    let problem = json!({
        "application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}
    });
    let retry_after = json!({
        "description": "Seconds to wait before retrying.",
        "schema": {"type": "integer", "minimum": 0}
    });
    let Some(paths) = doc.get_mut("paths").and_then(Value::as_object_mut) else {
        return;
    };
    for (path, item) in paths.iter_mut() {
        let csv = match path.as_str() {
            "/modes" => Some(modes::MODES_CSV),
            "/response" => Some(response::RESPONSE_CSV),
            "/sweep" => Some(sweep::SWEEP_CSV),
            _ => None,
        };
        if let Some(csv) = csv
            && let Some(ok) = item.pointer_mut("/post/responses/200")
            && ok.pointer("/content/text~1csv").is_some()
        {
            let d = ok["description"].as_str().unwrap_or_default();
            // Both with `sections`: the envelope along the girder, one row per section.
            let sections = if path == "/modes" {
                String::new()
            } else {
                format!("\n\n{}", super::dto::sections::SECTIONS_CSV)
            };
            ok["description"] = json!(format!("{d}\n\n{csv}{sections}"));
        }
        if let Some(body) = item.pointer_mut("/post/requestBody/content/application~1json") {
            let named: serde_json::Map<String, Value> = super::examples::all()
                .iter()
                .filter(|e| e.route == path && !NOT_IN_SPEC.contains(&e.name))
                .map(|e| {
                    let example = json!({"summary": e.description, "value": e.body});
                    (e.name.to_string(), example)
                })
                .collect();
            if !named.is_empty() {
                body["examples"] = Value::Object(named);
            }
        }
        // The path parameters that name a listed thing take the list as their `enum`, so a
        // generated client offers the names and a schema-valid request never meets a 404.
        let names: Option<Vec<&str>> = match path.as_str() {
            "/examples/{name}" => Some(super::examples::all().iter().map(|e| e.name).collect()),
            "/problems/{type}" => Some(
                super::dto::problem::PROBLEM_TYPES
                    .iter()
                    .map(|t| t.slug)
                    .collect(),
            ),
            _ => None,
        };
        if let Some(names) = names
            && let Some(params) = item
                .pointer_mut("/get/parameters")
                .and_then(Value::as_array_mut)
        {
            for param in params.iter_mut().filter(|p| p["in"] == "path") {
                param["schema"]["enum"] = json!(names);
            }
        }
        let Some(item) = item.as_object_mut() else {
            continue;
        };
        for op in item.values_mut() {
            let Some(responses) = op.get_mut("responses").and_then(Value::as_object_mut) else {
                continue;
            };
            for (code, r) in responses.iter_mut() {
                if code == "503" || code == "504" {
                    r["headers"]["Retry-After"] = retry_after.clone();
                }
            }
            responses.entry("405").or_insert_with(|| {
                json!({
                    "description": "Method not allowed: `Allow` lists the route's methods",
                    "headers": {"Allow": {
                        "description": "The methods the route allows, e.g. `POST`.",
                        "schema": {"type": "string"}
                    }},
                    "content": problem.clone()
                })
            });
            responses.entry("default").or_insert_with(|| {
                json!({
                    "description": "Any other error, as a problem (RFC 9457)",
                    "content": problem.clone()
                })
            });
        }
    }
}

/// The generated document as the committed file should hold it (pretty, trailing newline).
pub fn spec_pretty() -> String {
    let mut s = serde_json::to_string_pretty(&spec_value()).unwrap_or_default();
    s.push('\n');
    s
}

/// utoipa writes a nullable object property as `oneOf: [{type: null}, {$ref, description}]`:
/// its description sits inside an alternative, where generated docstrings never look. This moves
/// it up to the property itself.
fn hoist_descriptions(doc: &mut Value) {
    let Some(schemas) = doc
        .pointer_mut("/components/schemas")
        .and_then(Value::as_object_mut)
    else {
        return;
    };
    for schema in schemas.values_mut() {
        let Some(props) = schema.get_mut("properties").and_then(Value::as_object_mut) else {
            continue;
        };
        for p in props.values_mut() {
            if p.get("description").is_some() {
                continue;
            }
            let Some(alts) = p.get_mut("oneOf").and_then(Value::as_array_mut) else {
                continue;
            };
            let found = alts
                .iter_mut()
                .find_map(|a| a.as_object_mut().and_then(|a| a.remove("description")));
            if let Some(d) = found {
                p["description"] = d;
            }
        }
    }
}
