//! The contract as a generated client meets it (issue 12): one rule for null (an optional
//! request field given as `null` means the field left out, and the spec says so) and JSON
//! Schema's integers (`2.0` is the integer 2).

use crate::support::http::*;
use bridge_dynamics::http::{examples, openapi};
use serde_json::{Value, json};

/// The request schemas of the POST routes.
const REQUESTS: [&str; 3] = ["ModesRequest", "ResponseRequest", "SweepRequest"];

pub(crate) fn schemas() -> Value {
    openapi::spec_value()["components"]["schemas"].clone()
}

/// `schema` with its `$ref` (to a component) followed.
fn resolve<'a>(all: &'a Value, schema: &'a Value) -> &'a Value {
    let mut s = schema;
    while let Some(r) = s.get("$ref").and_then(Value::as_str) {
        s = &all[r.trim_start_matches("#/components/schemas/")];
    }
    s
}

/// Whether `schema` lets `null` through: a type list with `null`, or a `null` alternative.
fn accepts_null(all: &Value, schema: &Value) -> bool {
    let s = resolve(all, schema);
    let typed = match s.get("type") {
        Some(Value::String(t)) => t == "null",
        Some(Value::Array(ts)) => ts.iter().any(|t| t == "null"),
        _ => false,
    };
    typed
        || ["oneOf", "anyOf"].iter().any(|k| {
            s.get(*k)
                .and_then(Value::as_array)
                .is_some_and(|alts| alts.iter().any(|a| accepts_null(all, a)))
        })
}

/// Every schema reachable from `schema`, each once (object properties, items, alternatives),
/// with the name of the component it is or is inside.
fn reachable(
    all: &Value,
    schema: &Value,
    name: &str,
    seen: &mut Vec<String>,
    out: &mut Vec<(String, Value)>,
) {
    let mut name = name.to_string();
    if let Some(r) = schema.get("$ref").and_then(Value::as_str) {
        if seen.iter().any(|s| s == r) {
            return;
        }
        seen.push(r.to_string());
        name = r.trim_start_matches("#/components/schemas/").to_string();
    }
    let s = resolve(all, schema);
    out.push((name.clone(), s.clone()));
    if let Some(props) = s.get("properties").and_then(Value::as_object) {
        for p in props.values() {
            reachable(all, p, &name, seen, out);
        }
    }
    if let Some(items) = s.get("items") {
        reachable(all, items, &name, seen, out);
    }
    for k in ["oneOf", "anyOf", "allOf"] {
        for a in s.get(k).and_then(Value::as_array).into_iter().flatten() {
            reachable(all, a, &name, seen, out);
        }
    }
}

#[test]
fn every_optional_request_field_accepts_null_in_the_spec() {
    let all = schemas();
    let mut objects = Vec::new();
    for name in REQUESTS {
        reachable(
            &all,
            &json!({ "$ref": format!("#/components/schemas/{name}") }),
            name,
            &mut Vec::new(),
            &mut objects,
        );
    }
    let mut refused = Vec::new();
    let mut optional = 0;
    for (name, s) in &objects {
        let Some(props) = s.get("properties").and_then(Value::as_object) else {
            continue;
        };
        // An "at least one of" rule's alternative constrains fields its object declares (and
        // whose own schemas are checked there); it declares none itself.
        let requirement = s.as_object().is_some_and(|o| {
            o.keys()
                .all(|k| matches!(k.as_str(), "required" | "properties" | "description"))
        });
        if requirement {
            continue;
        }
        let required: Vec<&str> = s
            .get("required")
            .and_then(Value::as_array)
            .map(|r| r.iter().filter_map(Value::as_str).collect())
            .unwrap_or_default();
        for (field, p) in props {
            if required.contains(&field.as_str()) {
                continue;
            }
            optional += 1;
            if !accepts_null(&all, p) {
                refused.push(format!("{name}.{field}"));
            }
        }
    }
    // The requests have dozens of optional fields; a walk that found none would prove nothing.
    assert!(optional > 30, "only {optional} optional request fields");
    assert!(
        refused.is_empty(),
        "optional fields refusing null: {refused:?}"
    );
}

/// The pointers of every optional field present in `value`, by the schema (the required ones
/// are not optional, and a field under an absent parent is not there to null).
fn optional_pointers(all: &Value, schema: &Value, value: &Value, ptr: &str, out: &mut Vec<String>) {
    let s = resolve(all, schema);
    if s.get("oneOf").is_some() {
        // A nullable schema's one alternative, or the kind of a union that `value` is.
        if let Some(kind) = kind_of(all, s, value) {
            optional_pointers(all, kind, value, ptr, out);
        }
        return;
    }
    match value {
        Value::Object(o) => {
            let required: Vec<&str> = s
                .get("required")
                .and_then(Value::as_array)
                .map(|r| r.iter().filter_map(Value::as_str).collect())
                .unwrap_or_default();
            for (k, v) in o {
                let p = format!("{ptr}/{k}");
                if !required.contains(&k.as_str()) {
                    out.push(p.clone());
                }
                if let Some(ps) = s.get("properties").and_then(|ps| ps.get(k)) {
                    optional_pointers(all, ps, v, &p, out);
                }
            }
        }
        Value::Array(a) => {
            if let Some(items) = s.get("items") {
                for (i, v) in a.iter().enumerate() {
                    optional_pointers(all, items, v, &format!("{ptr}/{i}"), out);
                }
            }
        }
        _ => {}
    }
}

/// The object schemas a union stands for, nested unions flattened (a nullable schema's null
/// alternative left out).
fn leaves<'a>(all: &'a Value, schema: &'a Value, out: &mut Vec<&'a Value>) {
    let s = resolve(all, schema);
    match s.get("oneOf").and_then(Value::as_array) {
        Some(alts) => {
            for a in alts.iter().filter(|a| a["type"] != "null") {
                leaves(all, a, out);
            }
        }
        None => out.push(s),
    }
}

/// The one object schema of the union `schema` that an object `value` is of by its properties:
/// every property the kind requires given (not null), every property it has as null only left
/// out or null. None when there is not exactly one.
fn kind_of<'a>(all: &'a Value, schema: &'a Value, value: &Value) -> Option<&'a Value> {
    let mut ls = Vec::new();
    leaves(all, schema, &mut ls);
    if ls.len() == 1 {
        return Some(ls[0]);
    }
    let fits = |l: &&&Value| {
        let required = l["required"].as_array().into_iter().flatten();
        let absent = l["properties"]
            .as_object()
            .into_iter()
            .flatten()
            .filter(|(_, p)| p["type"] == "null")
            .map(|(k, _)| k);
        required
            .into_iter()
            .all(|r| value.get(r.as_str().unwrap()).is_some_and(|v| !v.is_null()))
            && absent
                .into_iter()
                .all(|k| value.get(k).is_none_or(Value::is_null))
    };
    match ls.iter().filter(fits).collect::<Vec<_>>().as_slice() {
        [one] => Some(**one),
        _ => None,
    }
}

fn with_null(body: &Value, ptr: &str) -> Value {
    let mut b = body.clone();
    *b.pointer_mut(ptr).expect("present") = Value::Null;
    b
}

fn without(body: &Value, ptr: &str) -> Value {
    let mut b = body.clone();
    let (parent, key) = ptr.rsplit_once('/').expect("a field");
    b.pointer_mut(parent)
        .and_then(Value::as_object_mut)
        .expect("an object")
        .remove(key);
    b
}

/// Every optional field of the examples, given as null, gets exactly the answer of the same
/// request without the field (the same status and the same bytes).
#[tokio::test]
async fn null_means_absent_for_every_optional_field_of_the_examples() {
    let app = app();
    let all = schemas();
    let mut checked = 0;
    let mut served = 0;
    for (route, schema, name) in [
        ("/modes", "ModesRequest", "innoshima-hinged-hinged-n"),
        ("/response", "ResponseRequest", "innoshima-response"),
        ("/sweep", "SweepRequest", "innoshima-section-study"),
        ("/sweep", "SweepRequest", "innoshima-sweep-alpha"),
        ("/sweep", "SweepRequest", "railway-span-hslm-envelope"),
    ] {
        let body = example(name);
        let mut ptrs = Vec::new();
        optional_pointers(
            &all,
            &json!({ "$ref": format!("#/components/schemas/{schema}") }),
            &body,
            "",
            &mut ptrs,
        );
        for ptr in ptrs {
            let a = post_json(&app, route, &with_null(&body, &ptr)).await;
            let b = post_json(&app, route, &without(&body, &ptr)).await;
            assert_eq!(
                a.status,
                b.status,
                "{name} {ptr}: null {} / absent {}",
                a.text(),
                b.text()
            );
            assert!(a.body == b.body, "{name} {ptr}: null and absent differ");
            assert!(a.status.as_u16() < 500, "{name} {ptr}: {}", a.text());
            checked += 1;
            served += usize::from(a.status == 200);
        }
    }
    // gravity, theory and its three switches, normalization, the cable's segment fields, the
    // load's speed... far more than a dozen; most of them answered with a 200.
    assert!(
        checked > 20,
        "only {checked} optional fields in the examples"
    );
    assert!(served * 2 > checked, "{served} of {checked} answered 200");
}

/// The fields that refused null before issue 12, one by one, on `/modes`.
#[tokio::test]
async fn the_defaulted_fields_take_null() {
    let app = app();
    let base = example("innoshima-hinged-roller");
    let mut with_theory = base.clone();
    with_theory["theory"] =
        json!({"shear_deformation": true, "rotary_inertia": true, "model": "paper"});
    let want = post_json(&app, "/modes", &base).await;
    assert_eq!(want.status, 200, "{}", want.text());
    for ptr in [
        "/bridge/gravity",
        "/theory",
        "/theory/model",
        "/theory/rotary_inertia",
        "/theory/shear_deformation",
        "/normalization",
    ] {
        let mut body = with_theory.clone();
        match body.pointer_mut(ptr) {
            Some(v) => *v = Value::Null,
            None => {
                let (parent, key) = ptr.rsplit_once('/').unwrap();
                body.pointer_mut(parent).unwrap()[key] = Value::Null;
            }
        }
        let a = post_json(&app, "/modes", &body).await;
        assert_eq!(a.status, 200, "{ptr}: {}", a.text());
        assert!(a.body == want.body, "{ptr}: null is not the default");
    }
}

/// `2.0` and `2e0` are integers (JSON Schema 2020-12); `2.5` and `1e300` are not taken for one.
#[tokio::test]
async fn integers_may_be_written_with_a_zero_fraction() {
    let app = app();
    let mut base = example("innoshima-hinged-roller");
    base["max_modes"] = json!(6);
    base["points_per_span"] = json!(5);
    let want = post_json(&app, "/modes", &base).await;
    assert_eq!(want.status, 200, "{}", want.text());
    assert_eq!(want.json()["modes"].as_array().unwrap().len(), 6);
    for (modes, per_span) in [(json!(6.0), json!(5.0)), (json!(6e0), json!(0.5e1))] {
        let mut body = base.clone();
        body["max_modes"] = modes;
        body["points_per_span"] = per_span;
        let a = post_json(&app, "/modes", &body).await;
        assert_eq!(a.status, 200, "{}", a.text());
        assert!(a.body == want.body, "6.0 modes differ from 6");
    }
    // Nested integers too: a point's span.
    let mut r = example("innoshima-response");
    let direct = post_json(&app, "/response", &r).await;
    assert_eq!(direct.status, 200, "{}", direct.text());
    let span = r["points"][0]["span"].as_u64().unwrap();
    r["points"][0]["span"] = json!(span as f64);
    let a = post_json(&app, "/response", &r).await;
    assert_eq!(a.status, 200, "{}", a.text());
    assert!(a.body == direct.body, "a span of 2.0 differs from 2");
    for bad in [json!(2.5), json!(1e300), json!(-0.5)] {
        let mut body = base.clone();
        body["max_modes"] = bad.clone();
        let a = post_json(&app, "/modes", &body).await;
        a.problem(422);
        assert_eq!(a.pointers(), vec!["/max_modes"], "{bad}: {}", a.text());
    }
}

/// Error texts read as one sentence: the value is named once, a bound is written briefly.
#[tokio::test]
async fn error_texts_name_the_value_once() {
    let app = app();
    let mut body = example("innoshima-hinged-roller");
    body["bridge"]["spans"][0]["length"] = Value::Null;
    body["bridge"]["spans"][1]["area"] = json!([1, 2]);
    body["bridge"]["spans"][2]["dead_load"] = json!(0.0);
    let a = post_json(&app, "/modes", &body).await;
    a.problem(422);
    let detail = |ptr: &str| -> String {
        a.json()["errors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["pointer"] == ptr)
            .unwrap_or_else(|| panic!("no error at {ptr}: {}", a.text()))["detail"]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(
        detail("/bridge/spans/0/length"),
        "must be a number, not null"
    );
    assert_eq!(
        detail("/bridge/spans/1/area"),
        "must be a number, not an array of 2 items"
    );
    assert_eq!(
        detail("/bridge/spans/2/dead_load"),
        "must be >= 1e-30, not 0.0"
    );
    // Malformed JSON: serde_json's position, once.
    let m = post_raw(
        &app,
        "/modes",
        "application/json",
        b"{\"bridge\": ".to_vec(),
    )
    .await;
    let d = m.problem(400)["detail"].as_str().unwrap().to_string();
    assert_eq!(d.matches("line").count(), 1, "{d}");
}

/// A `/response` body of the example with its load replaced.
fn response_with_load(load: Value) -> Value {
    let mut b = example("innoshima-response");
    b["load"] = load;
    b["histories"] = json!(false);
    b
}

/// The load is a union told apart by the property each kind requires; a problem inside a load
/// points at its field, a load of no kind or of two kinds is one problem at `/load`.
#[tokio::test]
async fn a_load_is_one_kind_and_its_problems_point_at_its_fields() {
    let app = app();
    for (load, want) in [
        (json!({"force": "heavy", "speed": 20.0}), "/load/force"),
        (json!({"force": 1.0}), "/load/speed"),
        (json!({"force": 1.0, "speed": 0.0}), "/load/speed"),
        (
            json!({"axles": [{"offset": 0.0, "force": 1.0}, {"offset": "x", "force": 1.0}], "speed": 20.0}),
            "/load/axles/1/offset",
        ),
        (json!({"axles": [], "speed": 20.0}), "/load/axles"),
        (json!({"train": "HSLM-A11", "speed": 20.0}), "/load/train"),
        (
            json!({"force": 1.0, "axles": [{"offset": 0.0, "force": 1.0}], "speed": 20.0}),
            "/load",
        ),
        (json!({"speed": 20.0}), "/load"),
        (json!({"force": null, "speed": 20.0}), "/load"),
    ] {
        let a = post_json(&app, "/response", &response_with_load(load.clone())).await;
        a.problem(422);
        assert_eq!(a.pointers(), vec![want.to_string()], "{load}: {}", a.text());
    }
    // The other kinds' properties as null are absent.
    let plain = post_json(
        &app,
        "/response",
        &response_with_load(json!({"force": 1.0, "speed": 20.0})),
    )
    .await;
    assert_eq!(plain.status, 200, "{}", plain.text());
    let nulls = json!({"force": 1.0, "speed": 20.0, "axles": null, "train": null});
    let a = post_json(&app, "/response", &response_with_load(nulls)).await;
    assert_eq!(a.status, 200, "{}", a.text());
    assert!(a.body == plain.body);
    // A sweep's load has no speed.
    let mut s = example("innoshima-sweep-alpha");
    s["load"]["speed"] = json!(20.0);
    let a = post_json(&app, "/sweep", &s).await;
    a.problem(422);
    assert_eq!(a.pointers(), vec!["/load/speed"], "{}", a.text());
    s["load"]["speed"] = Value::Null;
    assert_eq!(post_json(&app, "/sweep", &s).await.status, 200);
}

/// The spec states the load's kinds, the sweep's load without `speed`, and the enums.
#[test]
fn the_spec_states_the_unions_and_the_enums() {
    let all = schemas();
    for (union, kinds, speed) in [
        (
            "ResponseLoad",
            ["ForceLoad", "AxlesLoad", "TrainLoad"],
            true,
        ),
        (
            "SweepLoad",
            ["SweepForceLoad", "SweepAxlesLoad", "SweepTrainLoad"],
            false,
        ),
    ] {
        let alts: Vec<&str> = all[union]["oneOf"]
            .as_array()
            .unwrap_or_else(|| panic!("{union} is no oneOf: {}", all[union]))
            .iter()
            .map(|a| {
                a["$ref"]
                    .as_str()
                    .unwrap()
                    .trim_start_matches("#/components/schemas/")
            })
            .collect();
        assert_eq!(alts, kinds);
        for (k, own) in kinds.iter().zip(["force", "axles", "train"]) {
            let s = &all[k];
            assert_eq!(s["additionalProperties"], false, "{k}");
            let required: Vec<&str> = s["required"]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| r.as_str().unwrap())
                .collect();
            assert!(required.contains(&own), "{k} does not require {own}");
            assert_eq!(required.contains(&"speed"), speed, "{k}: speed required?");
            if !speed {
                assert_eq!(s["properties"]["speed"]["type"], "null", "{k}: speed");
            }
        }
    }
    let trains: Vec<String> = (1..=10).map(|k| format!("HSLM-A{k}")).collect();
    assert_eq!(all["TrainName"]["enum"], json!(trains));
    assert_eq!(all["ForceUnit"]["enum"], json!(["N", "kN", "MN", "tf"]));
}

/// The spec states damping's forms (at most one of `ratio`, `per_mode` and `en1991`) and the
/// free window's (exactly one of `periods` and `seconds`) as unions: each form requires its own
/// property and has the others as null only, and the undamped form requires nothing, so no
/// body is of two forms (JSON Schema's `oneOf`).
#[test]
fn the_spec_states_damping_and_the_free_window_as_unions() {
    let all = schemas();
    let own = ["ratio", "per_mode", "en1991"];
    for (union, kinds, props) in [
        (
            "Damping",
            vec![
                ("DampingByRatio", Some("ratio")),
                ("DampingPerMode", Some("per_mode")),
                ("DampingByEn1991", Some("en1991")),
                ("NoDamping", None),
            ],
            own.as_slice(),
        ),
        (
            "FreeWindow",
            vec![
                ("FreeWindowByPeriods", Some("periods")),
                ("FreeWindowBySeconds", Some("seconds")),
            ],
            ["periods", "seconds"].as_slice(),
        ),
    ] {
        let names: Vec<&str> = kinds.iter().map(|k| k.0).collect();
        assert_eq!(alternatives(&all, union), names, "{union}");
        assert!(all[union]["description"].as_str().is_some(), "{union}");
        for (k, mine) in &kinds {
            let s = &all[*k];
            assert_eq!(s["type"], "object", "{k}");
            assert_eq!(s["additionalProperties"], false, "{k}");
            let required = s["required"].as_array().cloned().unwrap_or_default();
            assert_eq!(
                required,
                mine.map(|m| vec![json!(m)]).unwrap_or_default(),
                "{k}"
            );
            for p in props {
                let schema = &s["properties"][*p];
                if Some(*p) == *mine {
                    assert!(!accepts_null(&all, schema), "{k}.{p} is its own: not null");
                } else {
                    assert_eq!(schema["type"], "null", "{k}.{p}: null only");
                    assert!(schema["description"].as_str().is_some(), "{k}.{p}");
                }
            }
        }
    }
    // Where the requests take them.
    for (request, field, union) in [
        ("ResponseRequest", "damping", "Damping"),
        ("ResponseRequest", "free_window", "FreeWindow"),
        ("SpeedSweepBySpeeds", "damping", "Damping"),
        ("EnvelopeSweepByAlpha", "damping", "Damping"),
    ] {
        let p = all[request]["properties"][field].to_string();
        assert!(
            p.contains(&format!("#/components/schemas/{union}\"")),
            "{request}.{field}: {p}"
        );
    }
    // The schema check alone tells the forms apart, at the fields.
    let mut body = example("innoshima-response");
    for (damping, want) in [
        (json!({"ratio": 0.01, "per_mode": [0.01]}), vec!["/damping"]),
        (
            json!({"ratio": 0.01, "per_mode": null, "en1991": null}),
            vec![],
        ),
        (json!({}), vec![]),
        (json!({"ratio": null}), vec![]),
        (
            json!({"per_mode": [0.01, 1.0]}),
            vec!["/damping/per_mode/1"],
        ),
        (json!({"ratio": 1.5}), vec!["/damping/ratio"]),
        (
            json!({"en1991": {"bridge_type": "wood"}}),
            vec!["/damping/en1991/bridge_type"],
        ),
        (json!({"ratio": 0.01, "typo": 1}), vec!["/damping/typo"]),
    ] {
        body["damping"] = damping.clone();
        assert_eq!(schema_pointers("ResponseRequest", &body), want, "{damping}");
    }
    body.as_object_mut().unwrap().remove("damping");
    for (window, want) in [
        (
            json!({"periods": 1.0, "seconds": 2.0}),
            vec!["/free_window"],
        ),
        (json!({}), vec!["/free_window"]),
        (json!({"periods": null, "seconds": 2.0}), vec![]),
        (json!({"seconds": -1.0}), vec!["/free_window/seconds"]),
    ] {
        body["free_window"] = window.clone();
        assert_eq!(schema_pointers("ResponseRequest", &body), want, "{window}");
    }
}

/// At most one form of damping and exactly one of the free window's, through the routes: two
/// forms are one problem at `/damping` (at `/free_window`), saying the rule; the other forms'
/// properties as null are absent, and an empty `damping` is no damping.
#[tokio::test]
async fn damping_is_at_most_one_form_and_a_free_window_exactly_one() {
    let app = app();
    let mut body = example("innoshima-response");
    body["histories"] = json!(false);
    let plain = post_json(&app, "/response", &body).await;
    assert_eq!(plain.status, 200, "{}", plain.text());
    for empty in [
        json!({}),
        json!({"ratio": null, "per_mode": null, "en1991": null}),
    ] {
        body["damping"] = empty;
        let a = post_json(&app, "/response", &body).await;
        assert_eq!(a.status, 200, "{}", a.text());
        assert!(a.body == plain.body, "an empty damping is none");
    }
    body["damping"] = json!({"ratio": 0.02});
    let ratio = post_json(&app, "/response", &body).await;
    assert_eq!(ratio.status, 200, "{}", ratio.text());
    body["damping"] = json!({"ratio": 0.02, "per_mode": null});
    let a = post_json(&app, "/response", &body).await;
    assert!(a.body == ratio.body, "{}", a.text());
    body["damping"] = json!({"ratio": 0.02, "en1991": {"bridge_type": "steel_composite"}});
    let a = post_json(&app, "/response", &body).await;
    let p = a.problem(422);
    assert_eq!(a.pointers(), vec!["/damping"], "{}", a.text());
    assert_eq!(
        p["errors"][0]["detail"],
        "must give at most one of `ratio`, `per_mode` and `en1991`, not `ratio` and `en1991`"
    );
    body.as_object_mut().unwrap().remove("damping");
    for (window, ok) in [
        (json!({"periods": 2.0, "seconds": 3.0}), false),
        (json!({}), false),
        (json!({"periods": 2.0, "seconds": null}), true),
    ] {
        body["free_window"] = window.clone();
        let a = post_json(&app, "/response", &body).await;
        if ok {
            assert_eq!(a.status, 200, "{window}: {}", a.text());
        } else {
            a.problem(422);
            assert_eq!(a.pointers(), vec!["/free_window"], "{window}: {}", a.text());
            assert!(
                a.text().contains("exactly one of `periods` and `seconds`"),
                "{}",
                a.text()
            );
        }
    }
    // /sweep takes the same damping.
    let mut s = example("innoshima-sweep-alpha");
    s["damping"] = json!({"per_mode": [0.01], "en1991": {"bridge_type": "steel_composite"}});
    let a = post_json(&app, "/sweep", &s).await;
    a.problem(422);
    assert_eq!(a.pointers(), vec!["/damping"], "{}", a.text());
}

/// A force unit outside the list is refused on every route, `/modes` included, at its field.
#[tokio::test]
async fn an_unknown_force_unit_is_refused_everywhere() {
    let app = app();
    for (route, name) in [
        ("/modes", "innoshima-hinged-roller"),
        ("/response", "innoshima-response"),
        ("/sweep", "innoshima-section-study"),
    ] {
        let mut b = example(name);
        b["bridge"]["force_unit"] = json!("lbf");
        let a = post_json(&app, route, &b).await;
        a.problem(422);
        assert_eq!(
            a.pointers(),
            vec!["/bridge/force_unit"],
            "{route}: {}",
            a.text()
        );
        b["bridge"]["force_unit"] = json!("kN");
        assert_eq!(
            post_json(&app, route, &b).await.status,
            200,
            "{route} with kN"
        );
    }
}

/// Problem types are a registry: URIs under `/problems/`, an `enum` in the spec, each
/// described by `GET /problems/{type}`; a problem of the service carries one of them.
#[tokio::test]
async fn problem_types_are_a_documented_registry() {
    let app = app();
    let all = schemas();
    let types: Vec<String> = all["Problem"]["properties"]["type"]["enum"]
        .as_array()
        .expect("an enum of problem types")
        .iter()
        .map(|t| t.as_str().unwrap().to_string())
        .collect();
    assert!(types.len() >= 8, "{types:?}");
    for t in &types {
        let slug = t.strip_prefix("/problems/").expect("under /problems/");
        let a = get(&app, t).await;
        assert_eq!(a.status, 200, "{t}: {}", a.text());
        let doc = a.json();
        assert_eq!(doc["type"], t.as_str());
        assert!(!doc["description"].as_str().unwrap().is_empty(), "{slug}");
    }
    get(&app, "/problems/no-such-type").await.problem(404);
    // Problems the service gives carry registered types.
    let mut bad = example("innoshima-hinged-roller");
    bad["max_modes"] = json!(0);
    let v = post_json(&app, "/modes", &bad).await.problem(422);
    assert!(
        types.contains(&v["type"].as_str().unwrap().to_string()),
        "{v}"
    );
    let nf = get(&app, "/nowhere").await.problem(404);
    assert!(
        types.contains(&nf["type"].as_str().unwrap().to_string()),
        "{nf}"
    );
}

/// The bridge's rule is in the schema: a hinged cable over two or more spans needs `towers`
/// (an "at least one of" rule: not a hinged cable, one span, or towers). Without them (or with
/// null) it is one 422 at `/bridge/towers` in the rule's words; a roller cable needs none; the
/// count stays the model's check.
#[tokio::test]
async fn a_hinged_cable_over_several_spans_needs_towers_in_the_schema() {
    let app = app();
    let rule = &schemas()["Bridge"]["allOf"][0];
    let alternatives = rule["anyOf"].as_array().expect("an anyOf of requirements");
    assert_eq!(
        alternatives[0]["properties"]["cable"]["not"]["properties"]["connection"]["enum"],
        json!(["hinged"])
    );
    assert_eq!(alternatives[1]["properties"]["spans"]["maxItems"], 1);
    assert_eq!(alternatives[2]["required"], json!(["towers"]));
    let hinged = example("innoshima-hinged-hinged-n");
    assert!(hinged["bridge"]["towers"].is_array());
    for towers in [None, Some(Value::Null)] {
        let mut body = hinged.clone();
        match &towers {
            None => body["bridge"].as_object_mut().unwrap().remove("towers"),
            Some(t) => body["bridge"]
                .as_object_mut()
                .unwrap()
                .insert("towers".into(), t.clone()),
        };
        let p = post_json(&app, "/modes", &body).await.problem(422);
        let errors = p["errors"].as_array().unwrap();
        assert_eq!(errors.len(), 1, "{p}");
        assert_eq!(errors[0]["pointer"], "/bridge/towers", "{p}");
        assert!(
            errors[0]["detail"]
                .as_str()
                .unwrap()
                .starts_with("is required with a hinged cable connection over two or more spans"),
            "{p}"
        );
    }
    // The count is the model's: one tower too few.
    let mut short = hinged.clone();
    short["bridge"]["towers"].as_array_mut().unwrap().pop();
    let p = post_json(&app, "/modes", &short).await.problem(422);
    assert_eq!(p["errors"][0]["pointer"], "/bridge/towers", "{p}");
    // A roller cable needs none.
    let roller = example("innoshima-hinged-roller");
    assert!(roller["bridge"].get("towers").is_none());
    assert_eq!(post_json(&app, "/modes", &roller).await.status, 200);
}

/// The path parameters that name a listed thing state the list as their `enum`: every
/// example `GET /examples` lists and every registered problem type, and each name serves a 200
/// (a schema-valid request never meets a 404; an unlisted name still gets one).
#[tokio::test]
async fn named_path_parameters_are_enums_of_what_is_served() {
    let app = app();
    let spec = openapi::spec_value();
    let param_enum = |path: &str| -> Vec<String> {
        let params = spec["paths"][path]["get"]["parameters"].as_array().unwrap();
        let p = params.iter().find(|p| p["in"] == "path").unwrap();
        p["schema"]["enum"]
            .as_array()
            .unwrap_or_else(|| panic!("{path}: no enum"))
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect()
    };
    let names = param_enum("/examples/{name}");
    let listed: Vec<String> = get(&app, "/examples").await.json()["examples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(names, listed);
    for n in &names {
        assert_eq!(
            get(&app, &format!("/examples/{n}")).await.status,
            200,
            "{n}"
        );
    }
    let slugs = param_enum("/problems/{type}");
    let registry: Vec<String> = schemas()["Problem"]["properties"]["type"]["enum"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            t.as_str()
                .unwrap()
                .trim_start_matches("/problems/")
                .to_string()
        })
        .collect();
    assert_eq!(slugs, registry);
    for s in &slugs {
        assert_eq!(
            get(&app, &format!("/problems/{s}")).await.status,
            200,
            "{s}"
        );
    }
    get(&app, "/examples/no-such-example").await.problem(404);
}

/// The metadata integrators' linters ask for, and what every operation declares.
#[test]
fn every_operation_is_described_and_declares_its_errors() {
    let spec = openapi::spec_value();
    assert_eq!(
        spec["servers"],
        json!([{"url": "/", "description": "The service itself, wherever it is served from"}])
    );
    assert_eq!(spec["security"], json!([]));
    assert_eq!(spec["info"]["license"]["identifier"], "MIT");
    assert!(spec["info"]["contact"].is_object());
    let mut ids = Vec::new();
    for (path, item) in spec["paths"].as_object().unwrap() {
        for (method, op) in item.as_object().unwrap() {
            let at = format!("{method} {path}");
            let id = op["operationId"]
                .as_str()
                .unwrap_or_else(|| panic!("{at}: no operationId"));
            assert!(
                ["compute", "get", "list"].iter().any(|v| id.starts_with(v)),
                "{at}: operationId {id} is not a verb"
            );
            ids.push(id.to_string());
            assert!(op["summary"].is_string(), "{at}: no summary");
            assert!(op["description"].is_string(), "{at}: no description");
            let r = &op["responses"];
            assert!(r["default"].is_object(), "{at}: no default response");
            assert!(
                r["405"]["headers"]["Allow"].is_object(),
                "{at}: 405 without Allow"
            );
            if let Some(busy) = r.get("503") {
                assert!(
                    busy["headers"]["Retry-After"].is_object(),
                    "{at}: 503 without Retry-After"
                );
            }
            let client_errors = r
                .as_object()
                .unwrap()
                .keys()
                .filter(|k| k.starts_with('4'))
                .count();
            assert!(client_errors > 0, "{at}: no 4xx");
            if method == "post" {
                let examples = op["requestBody"]["content"]["application/json"]["examples"]
                    .as_object()
                    .unwrap_or_else(|| panic!("{at}: no named examples"));
                let served = bridge_dynamics::http::examples::all()
                    .iter()
                    .filter(|e| e.route == path && !openapi::NOT_IN_SPEC.contains(&e.name))
                    .count();
                assert_eq!(examples.len(), served, "{at}");
            }
        }
    }
    for id in [
        "computeModes",
        "computeResponse",
        "computeSweep",
        "listExamples",
        "getExample",
    ] {
        assert!(ids.iter().any(|i| i == id), "no {id} in {ids:?}");
    }
    // Schema names a generated client reads well: no `Dto`, no `ResponseResponse`.
    let odd: Vec<&String> = spec["components"]["schemas"]
        .as_object()
        .unwrap()
        .keys()
        .filter(|k| k.ends_with("Dto") || k.as_str() == "ResponseResponse")
        .collect();
    assert!(odd.is_empty(), "schema names: {odd:?}");
}

/// `/sweep`'s result is a discriminated union: every result carries `kind`, has every field its
/// kind's schema requires and none that the schema does not list.
#[tokio::test]
async fn a_sweep_result_is_its_kind() {
    let app = app();
    let all = schemas();
    let union = &all["SweepResult"];
    assert_eq!(union["discriminator"]["propertyName"], "kind");
    for (name, kind, schema) in [
        ("innoshima-sweep-alpha", "speed_sweep", "SpeedSweepResult"),
        (
            "railway-span-hslm-envelope",
            "envelope",
            "EnvelopeSweepResult",
        ),
        ("innoshima-section-study", "study", "StudySweepResult"),
    ] {
        assert_eq!(
            union["discriminator"]["mapping"][kind],
            format!("#/components/schemas/{schema}")
        );
        let a = post_json(&app, "/sweep", &example(name)).await;
        assert_eq!(a.status, 200, "{name}: {}", a.text());
        let r = a.json();
        assert_eq!(r["kind"], kind, "{name}");
        let s = &all[schema];
        for req in s["required"].as_array().unwrap() {
            let k = req.as_str().unwrap();
            assert!(r.get(k).is_some(), "{name}: no {k}");
        }
        let props = s["properties"].as_object().unwrap();
        for k in r.as_object().unwrap().keys() {
            assert!(props.contains_key(k), "{name}: {k} is not in {schema}");
        }
    }
}

/// Found by schemathesis once the load became a union: a speed so small that the crossing's
/// duration is not finite overflowed the sample count of the work estimate (a 500). Now the
/// estimate is over the limit: a 422, never a 5xx; the same for a sweep's alphas.
#[tokio::test]
async fn a_vanishing_speed_is_over_the_work_limit_not_a_server_error() {
    let app = app();
    let load = json!({"axles": [{"force": 0.0, "offset": 0.0}], "force": null, "speed": 5e-324, "train": null});
    let a = post_json(&app, "/response", &response_with_load(load)).await;
    assert!(a.status.is_client_error(), "{} {}", a.status, a.text());
    a.problem(a.status.as_u16());
    let mut s = example("innoshima-sweep-alpha");
    s["alpha"] = json!({"from": 5e-324, "to": 5e-324, "step": 1.0});
    let a = post_json(&app, "/sweep", &s).await;
    assert!(a.status.is_client_error(), "{} {}", a.status, a.text());
}

/// The leaf kinds of `/sweep`'s request, by name.
const SWEEP_KINDS: [&str; 5] = [
    "SpeedSweepBySpeeds",
    "SpeedSweepByAlpha",
    "EnvelopeSweepBySpeeds",
    "EnvelopeSweepByAlpha",
    "StudySweepRequest",
];

/// The names of a union's alternatives.
fn alternatives(all: &Value, union: &str) -> Vec<String> {
    all[union]["oneOf"]
        .as_array()
        .unwrap_or_else(|| panic!("{union} is no oneOf: {}", all[union]))
        .iter()
        .map(|a| {
            a["$ref"]
                .as_str()
                .unwrap()
                .trim_start_matches("#/components/schemas/")
                .to_string()
        })
        .collect()
}

/// The spec states `/sweep`'s three jobs as a union, two of them unions over `speeds` or
/// `alpha`; the kinds exclude each other: of any two, one requires a property that the other
/// has as null only, so no body is of two kinds (JSON Schema's `oneOf`).
#[test]
fn the_spec_states_the_sweep_jobs() {
    let all = schemas();
    assert_eq!(
        alternatives(&all, "SweepRequest"),
        [
            "SpeedSweepRequest",
            "EnvelopeSweepRequest",
            "StudySweepRequest"
        ]
    );
    assert_eq!(
        alternatives(&all, "SpeedSweepRequest"),
        ["SpeedSweepBySpeeds", "SpeedSweepByAlpha"]
    );
    assert_eq!(
        alternatives(&all, "EnvelopeSweepRequest"),
        ["EnvelopeSweepBySpeeds", "EnvelopeSweepByAlpha"]
    );
    let required = |k: &str| -> Vec<String> {
        all[k]["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_str().unwrap().to_string())
            .collect()
    };
    let null_only = |k: &str, p: &str| all[k]["properties"][p]["type"] == "null";
    let fields = |k: &str| -> Vec<String> {
        all[k]["properties"]
            .as_object()
            .unwrap()
            .keys()
            .cloned()
            .collect()
    };
    for (k, own) in SWEEP_KINDS.iter().zip([
        &["load", "points", "speeds"][..],
        &["load", "points", "alpha"],
        &["envelope", "points", "speeds"],
        &["envelope", "points", "alpha"],
        &["study"],
    ]) {
        assert_eq!(all[k]["type"], "object", "{k}");
        assert_eq!(all[k]["additionalProperties"], false, "{k}");
        let mut want: Vec<String> = own.iter().map(|s| s.to_string()).collect();
        want.insert(0, "bridge".into());
        assert_eq!(required(k), want, "{k}");
        for p in own.iter() {
            assert!(
                !accepts_null(&all, &all[k]["properties"][p]),
                "{k}.{p} takes null"
            );
        }
        // Every kind lists the same fields (the flat body's), its own or null only.
        assert_eq!(fields(k), fields(SWEEP_KINDS[0]), "{k}");
    }
    for (i, a) in SWEEP_KINDS.iter().enumerate() {
        for b in &SWEEP_KINDS[i + 1..] {
            let apart = required(a).iter().any(|p| null_only(b, p))
                || required(b).iter().any(|p| null_only(a, p));
            assert!(apart, "{a} and {b} do not exclude each other");
        }
    }
    // Speeds are > 0, and so are an envelope's alphas; a speed sweep's alpha may be 0.
    let range = |k: &str, p: &str| {
        let r = &all[k]["properties"][p]["$ref"];
        r.as_str()
            .unwrap_or_default()
            .trim_start_matches("#/components/schemas/")
            .to_string()
    };
    for (k, p, want) in [
        ("SpeedSweepBySpeeds", "speeds", "PositiveRange"),
        ("EnvelopeSweepBySpeeds", "speeds", "PositiveRange"),
        ("EnvelopeSweepByAlpha", "alpha", "PositiveRange"),
        ("SpeedSweepByAlpha", "alpha", "Range"),
    ] {
        assert_eq!(range(k, p), want, "{k}.{p}");
    }
    assert_eq!(
        all["PositiveRange"]["properties"]["from"]["exclusiveMinimum"],
        0
    );
    assert_eq!(all["Range"]["properties"]["from"]["minimum"], 0);
    // A sweep's load has no speed (each kind of `SweepLoad`).
    for k in alternatives(&all, "SweepLoad") {
        assert!(null_only(&k, "speed"), "{k}.speed");
    }
}

/// The pointers of the schema check of `body` against the component `schema`, sorted.
fn schema_pointers(schema: &str, body: &Value) -> Vec<String> {
    let mut b = body.clone();
    let mut p: Vec<String> = openapi::validator()
        .check(schema, &mut b)
        .into_iter()
        .map(|e| e.pointer)
        .collect();
    p.sort();
    p.dedup();
    p
}

/// Every served example fits its route's schema, and a `/sweep` example exactly one of its
/// leaf kinds (each checked as a schema of its own, without the union's choice of a kind).
#[test]
fn every_served_example_fits_its_schema_and_one_kind() {
    let mut sweeps = 0;
    for e in examples::all() {
        let schema = match e.route {
            "/modes" => "ModesRequest",
            "/response" => "ResponseRequest",
            _ => "SweepRequest",
        };
        assert_eq!(
            schema_pointers(schema, &e.body),
            Vec::<String>::new(),
            "{}",
            e.name
        );
        if e.route == "/sweep" {
            let fits: Vec<&str> = SWEEP_KINDS
                .iter()
                .copied()
                .filter(|k| schema_pointers(k, &e.body).is_empty())
                .collect();
            assert_eq!(fits.len(), 1, "{}: fits {fits:?}", e.name);
            sweeps += 1;
        }
    }
    assert_eq!(sweeps, 4);
}

/// A sweep is one job: a body of no job, or of two, or over both `speeds` and `alpha`, is
/// refused by the schema (no leaf kind takes it) and by the server with the same pointers,
/// each a field; a problem inside a kind points at its field.
#[tokio::test]
async fn a_sweep_is_one_job_and_its_problems_point_at_its_fields() {
    let app = app();
    let speed = example("innoshima-sweep-alpha");
    let envelope = example("railway-span-hslm-envelope");
    let study = example("innoshima-section-study");
    let with = |base: &Value, k: &str, v: Value| {
        let mut b = base.clone();
        b[k] = v;
        b
    };
    let without = |base: &Value, k: &str| {
        let mut b = base.clone();
        b.as_object_mut().unwrap().remove(k);
        b
    };
    let grid = json!({"from": 10.0, "to": 20.0, "step": 5.0});
    for (what, body, want) in [
        (
            "speeds and alpha",
            with(&speed, "speeds", grid.clone()),
            &["/alpha", "/speeds"][..],
        ),
        ("no grid", without(&speed, "alpha"), &["/speeds"]),
        (
            "no grid, speeds null",
            with(&without(&speed, "alpha"), "speeds", Value::Null),
            &["/speeds"],
        ),
        (
            "envelope over both",
            with(
                &envelope,
                "alpha",
                json!({"from": 0.1, "to": 0.2, "step": 0.1}),
            ),
            &["/alpha", "/speeds"],
        ),
        (
            "load and envelope",
            with(&speed, "envelope", json!({})),
            &["/envelope", "/load"],
        ),
        (
            "study and load",
            with(&study, "load", json!({"force": 1.0})),
            &["/load", "/study"],
        ),
        ("no job", without(&speed, "load"), &["/load"]),
        (
            "no job, load null",
            with(&speed, "load", Value::Null),
            &["/load"],
        ),
        (
            "study with points",
            with(&study, "points", json!([{"span": 2, "x": 385.0}])),
            &["/points"],
        ),
        (
            "study with alpha_span",
            with(&study, "alpha_span", json!(2)),
            &["/alpha_span"],
        ),
        (
            "speed sweep without points",
            without(&speed, "points"),
            &["/points"],
        ),
        (
            "envelope with a study",
            with(&envelope, "study", study["study"].clone()),
            &["/envelope", "/study"],
        ),
        (
            "bad force",
            with(&speed, "load", json!({"force": "heavy"})),
            &["/load/force"],
        ),
        (
            "load of two kinds",
            with(&speed, "load", json!({"force": 1.0, "train": "HSLM-A1"})),
            &["/load"],
        ),
        (
            "unknown train",
            with(&envelope, "envelope", json!({"trains": ["HSLM-A11"]})),
            &["/envelope/trains/0"],
        ),
        (
            "bad r",
            with(&study, "study", json!({"r_values": [0.01], "pi": -1.0})),
            &["/study/pi"],
        ),
        (
            "bad alpha step",
            with(
                &speed,
                "alpha",
                json!({"from": 0.0, "to": 0.4, "step": 0.0}),
            ),
            &["/alpha/step"],
        ),
        (
            "a speed of 0",
            with(
                &envelope,
                "speeds",
                json!({"from": 0.0, "to": 100.0, "step": 2.0}),
            ),
            &["/speeds/from"],
        ),
        (
            "an envelope at alpha 0",
            with(
                &without(&envelope, "speeds"),
                "alpha",
                json!({"from": 0.0, "to": 0.2, "step": 0.1}),
            ),
            &["/alpha/from"],
        ),
        (
            "a train twice",
            with(
                &envelope,
                "envelope",
                json!({"trains": ["HSLM-A1", "HSLM-A2", "HSLM-A1"]}),
            ),
            &["/envelope/trains/2"],
        ),
        (
            "r = 0",
            with(&study, "study", json!({"r_values": [0.01, 0.0], "pi": 0.2})),
            &["/study/r_values/1"],
        ),
        (
            "a mode's damping of 1",
            with(&speed, "damping", json!({"per_mode": [0.01, 1.0]})),
            &["/damping/per_mode/1"],
        ),
        ("not an object", json!([speed.clone()]), &[""]),
    ] {
        let want: Vec<String> = want.iter().map(|p| p.to_string()).collect();
        assert_eq!(
            schema_pointers("SweepRequest", &body),
            want,
            "{what}: the schema"
        );
        let fits: Vec<&str> = SWEEP_KINDS
            .iter()
            .copied()
            .filter(|k| schema_pointers(k, &body).is_empty())
            .collect();
        assert!(fits.is_empty(), "{what}: a body of {fits:?}");
        let a = post_json(&app, "/sweep", &body).await;
        a.problem(422);
        let mut got = a.pointers();
        got.sort();
        got.dedup();
        assert_eq!(got, want, "{what}: {}", a.text());
    }
}

/// The other jobs' properties given as null are absent: the answer is that of the body
/// without them (the section study refused `"load": null` before the jobs were a union).
#[tokio::test]
async fn a_sweep_takes_the_other_jobs_fields_as_null() {
    let app = app();
    for (name, nulls) in [
        (
            "innoshima-section-study",
            &[
                "load",
                "envelope",
                "points",
                "speeds",
                "alpha",
                "alpha_span",
            ][..],
        ),
        ("innoshima-sweep-alpha", &["speeds", "envelope", "study"]),
        ("railway-span-hslm-envelope", &["alpha", "load", "study"]),
    ] {
        let body = example(name);
        let plain = post_json(&app, "/sweep", &body).await;
        assert_eq!(plain.status, 200, "{name}: {}", plain.text());
        let mut b = body.clone();
        for k in nulls {
            assert!(b.get(*k).is_none(), "{name} has {k}");
            b[*k] = Value::Null;
        }
        assert_eq!(
            schema_pointers("SweepRequest", &b),
            Vec::<String>::new(),
            "{name}"
        );
        let a = post_json(&app, "/sweep", &b).await;
        assert_eq!(a.status, 200, "{name}: {}", a.text());
        assert!(a.body == plain.body, "{name}: null differs from absent");
    }
}

/// The object schema of a response value: a nullable schema's one alternative, a result union's
/// kind by its `kind` tag, an untagged union's one kind by its properties ([`kind_of`]).
fn response_kind<'a>(all: &'a Value, schema: &'a Value, value: &Value) -> &'a Value {
    let s = resolve(all, schema);
    if s.get("oneOf").is_none() {
        return s;
    }
    let mut ls = Vec::new();
    leaves(all, s, &mut ls);
    ls.iter()
        .copied()
        .find(|l| {
            ls.len() == 1
                || l["properties"]["kind"]["enum"]
                    .as_array()
                    .is_some_and(|e| e.contains(&value["kind"]))
        })
        .or_else(|| kind_of(all, s, value))
        .unwrap_or_else(|| panic!("no kind of {s} for the value"))
}

/// Walks a response with its schema: every null written is a field the schema requires and
/// lets be null; every field the schema requires is there. Returns the nulls seen.
pub(crate) fn walk_response(all: &Value, schema: &Value, value: &Value, ptr: &str) -> usize {
    let s = response_kind(all, schema, value);
    match value {
        Value::Object(o) => {
            let required: Vec<&str> = s["required"]
                .as_array()
                .into_iter()
                .flatten()
                .filter_map(Value::as_str)
                .collect();
            for r in &required {
                assert!(o.contains_key(*r), "{ptr}: no {r}");
            }
            let mut nulls = 0;
            for (k, v) in o {
                let p = format!("{ptr}/{k}");
                let ps = &s["properties"][k];
                assert!(!ps.is_null(), "{p}: not in the schema");
                if v.is_null() {
                    assert!(required.contains(&k.as_str()), "{p}: null, not required");
                    assert!(accepts_null(all, ps), "{p}: null, not nullable");
                    nulls += 1;
                } else {
                    nulls += walk_response(all, ps, v, &p);
                }
            }
            nulls
        }
        Value::Array(a) => a
            .iter()
            .enumerate()
            .map(|(i, v)| walk_response(all, &s["items"], v, &format!("{ptr}/{i}")))
            .sum(),
        _ => 0,
    }
}

/// One rule for null in responses: a value that does not apply is left out (a history not
/// asked for); the one field written as null (a single mode's `group`) is required and
/// nullable, so a generated type has it always and optional nowhere.
#[tokio::test]
async fn responses_leave_out_what_is_absent_and_write_null_only_where_required() {
    let app = app();
    let all = schemas();
    let mut nulls = 0;
    for (route, name, schema) in [
        ("/modes", "innoshima-hinged-roller", "ModesResponse"),
        ("/response", "innoshima-response", "ResponseResult"),
        ("/sweep", "innoshima-sweep-alpha", "SweepResult"),
        ("/sweep", "railway-span-hslm-envelope", "SweepResult"),
        ("/sweep", "innoshima-section-study", "SweepResult"),
    ] {
        let a = post_json(&app, route, &example(name)).await;
        assert_eq!(a.status, 200, "{name}: {}", a.text());
        let r = a.json();
        nulls += walk_response(
            &all,
            &json!({ "$ref": format!("#/components/schemas/{schema}") }),
            &r,
            "",
        );
    }
    // The single modes of the example write `group: null`.
    assert!(nulls > 0, "no null seen: the walk proves nothing");
    let group = &all["Mode"];
    assert!(
        group["required"]
            .as_array()
            .unwrap()
            .contains(&json!("group"))
    );
}

/// A CSV column as the spec names it: a point's columns with its number, span and x as
/// `p{k}_span{s}_x{x}_...`, a tower's as `tower{t}_...`, a support's as
/// `support{j}_{side}_...`, a study's curves as `{symmetry}_{family_order}_ratio`, a mode's
/// cable force above span s as `cable_force_segment{s}`.
fn column_pattern(c: &str) -> String {
    if let Some(s) = c.strip_prefix("cable_force_segment")
        && s.parse::<usize>().is_ok()
    {
        return "cable_force_segment{s}".to_string();
    }
    if let Some((j, rest)) = c.strip_prefix("support").and_then(|s| s.split_once('_'))
        && j.parse::<usize>().is_ok()
        && let Some((side, rest)) = rest.split_once('_')
        && ["left", "right", "kink"].contains(&side)
    {
        return format!("support{{j}}_{{side}}_{rest}");
    }
    if let Some((t, rest)) = c.strip_prefix("tower").and_then(|s| s.split_once('_'))
        && t.parse::<usize>().is_ok()
    {
        return format!("tower{{t}}_{rest}");
    }
    let parts: Vec<&str> = c.splitn(4, '_').collect();
    if let [p, s, x, rest] = parts.as_slice()
        && p.starts_with('p')
        && s.starts_with("span")
        && x.starts_with('x')
    {
        return format!("p{{k}}_span{{s}}_x{{x}}_{rest}");
    }
    if let Some(family) = c.strip_suffix("_ratio")
        && let Some((sym, order)) = family.rsplit_once('_')
        && ["symmetric", "antisymmetric", "none"].contains(&sym)
        && order.parse::<usize>().is_ok()
    {
        return "{symmetry}_{family_order}_ratio".to_string();
    }
    c.to_string()
}

/// Each CSV answer's columns are named, with their units, in the description of its route's
/// 200 response: every column of every kind of answer.
#[tokio::test]
async fn every_csv_column_is_described_in_the_spec() {
    let app = app();
    let spec = openapi::spec_value();
    let mut response = example("innoshima-response");
    response["moments"] = json!(true);
    response["accelerations"] = json!(true);
    response["tower_tops"] = json!(true);
    response["support_rotations"] = json!(true);
    let mut seen = 0;
    for (route, body) in [
        ("/modes", example("innoshima-hinged-roller")),
        ("/modes", example("innoshima-hinged-hinged-n")),
        ("/response", response),
        ("/sweep", example("innoshima-sweep-alpha")),
        ("/sweep", example("railway-span-hslm-envelope")),
        ("/sweep", example("innoshima-section-study")),
    ] {
        let ok = &spec["paths"][route]["post"]["responses"]["200"];
        assert!(ok["content"]["text/csv"].is_object(), "{route}: no CSV");
        let description = ok["description"].as_str().unwrap();
        let a = post_json(&app, &format!("{route}?format=csv"), &body).await;
        assert_eq!(a.status, 200, "{route}: {}", a.text());
        assert!(a.content_type().starts_with("text/csv"), "{route}");
        let text = a.text();
        let header = text.lines().next().unwrap();
        for c in header.split(',') {
            let want = format!("`{}`", column_pattern(c));
            assert!(
                description.contains(&want),
                "{route}: {c} ({want}) not described"
            );
            seen += 1;
        }
    }
    assert!(seen > 30, "only {seen} columns");
}

/// The "at least one of" rules of a component: its `allOf` entries that are an `anyOf`, each as
/// its description and its alternatives.
fn at_least_one_rules(all: &Value, name: &str) -> Vec<(String, Vec<Value>)> {
    all[name]["allOf"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|r| {
            Some((
                r["description"].as_str()?.to_string(),
                r["anyOf"].as_array()?.clone(),
            ))
        })
        .collect()
}

/// The spec states the "at least one of" rules beside the objects' own schemas (an `allOf` of
/// an `anyOf` of requirements, so that a generated client keeps the object's model): `/modes`
/// needs a mode limit, `max_modes` or `max_frequency` not null (null is absent), and an
/// envelope needs a train, in `trains` or `custom_trains`, or both left out (all ten). The
/// track's `load_distribution` has no such rule: `{}` is point forces, as it always was.
#[test]
fn the_spec_states_the_at_least_one_rules() {
    let all = schemas();
    let not_null = json!({"not": {"type": "null"}});
    let limits = at_least_one_rules(&all, "ModesRequest");
    assert_eq!(limits.len(), 1, "{}", all["ModesRequest"]);
    let (description, alts) = &limits[0];
    assert_eq!(
        description,
        "Give `max_modes` or `max_frequency` (or both)."
    );
    assert_eq!(
        alts,
        &vec![
            json!({"required": ["max_modes"], "properties": {"max_modes": not_null}}),
            json!({"required": ["max_frequency"], "properties": {"max_frequency": not_null}}),
        ]
    );
    let trains = at_least_one_rules(&all, "Envelope");
    assert_eq!(trains.len(), 1, "{}", all["Envelope"]);
    let (description, alts) = &trains[0];
    assert!(
        description.starts_with("Name at least one train"),
        "{description}"
    );
    let listed =
        |k: &str| json!({"required": [k], "properties": {k: {"type": "array", "minItems": 1}}});
    assert_eq!(
        alts,
        &vec![
            listed("trains"),
            listed("custom_trains"),
            json!({"properties": {"trains": {"type": "null"}, "custom_trains": {"type": "null"}}}),
        ]
    );
    // The objects keep their own schemas: a model for a client generator, not a union.
    for name in ["ModesRequest", "Envelope"] {
        assert_eq!(all[name]["type"], "object", "{name}");
        assert!(all[name].get("anyOf").is_none(), "{name}");
        assert!(all[name]["properties"].is_object(), "{name}");
    }
    assert!(all["LoadDistribution"].get("allOf").is_none());
    assert!(all["LoadDistribution"]["required"].is_null());
}

/// `/modes` without a mode limit (neither `max_modes` nor `max_frequency`, or both null) is one
/// problem, at `/max_modes`, saying the rule; either limit alone, or both, pass.
#[tokio::test]
async fn a_mode_limit_is_required_at_its_field() {
    let app = app();
    let body = example("innoshima-hinged-roller");
    let mut none = body.clone();
    none.as_object_mut().unwrap().remove("max_modes");
    none.as_object_mut().unwrap().remove("max_frequency");
    let mut nulls = none.clone();
    nulls["max_modes"] = Value::Null;
    nulls["max_frequency"] = Value::Null;
    for bad in [none.clone(), nulls] {
        let a = post_json(&app, "/modes", &bad).await;
        let p = a.problem(422);
        assert_eq!(a.pointers(), vec!["/max_modes"], "{}", a.text());
        assert_eq!(
            p["errors"][0]["detail"],
            "give `max_modes` or `max_frequency` (or both)"
        );
    }
    for limits in [
        json!({"max_modes": 2}),
        json!({"max_frequency": 0.2, "max_modes": null}),
        json!({"max_modes": 2, "max_frequency": 0.2}),
    ] {
        let mut ok = none.clone();
        for (k, v) in limits.as_object().unwrap() {
            ok[k] = v.clone();
        }
        ok["points_per_span"] = json!(0);
        let a = post_json(&app, "/modes", &ok).await;
        assert_eq!(a.status, 200, "{limits}: {}", a.text());
        assert!(
            !a.json()["modes"].as_array().unwrap().is_empty(),
            "{limits}"
        );
    }
    // The rule does not hide the field's own problems: `max_modes: 0` is its bound only.
    let mut zero = none;
    zero["max_modes"] = json!(0);
    let a = post_json(&app, "/modes", &zero).await;
    a.problem(422);
    assert_eq!(a.pointers(), vec!["/max_modes"], "{}", a.text());
    assert!(a.text().contains("must be >= 1"), "{}", a.text());
}

/// An envelope without a train (`trains` empty with no custom train, `custom_trains` empty
/// with `trains` left out, both empty) is one problem, at the list that is empty, saying the
/// rule; a non-empty list beside an empty one, or both left out (all ten), pass the schema.
#[tokio::test]
async fn an_envelope_names_at_least_one_train_at_its_field() {
    let app = app();
    let body = example("railway-span-hslm-envelope");
    let custom = json!([{"name": "mine", "axles": [{"offset": 0.0, "force": 100.0}]}]);
    for (envelope, at) in [
        (json!({"trains": []}), "/envelope/trains"),
        (
            json!({"trains": [], "custom_trains": null}),
            "/envelope/trains",
        ),
        (json!({"custom_trains": []}), "/envelope/custom_trains"),
        (
            json!({"trains": null, "custom_trains": []}),
            "/envelope/custom_trains",
        ),
        (
            json!({"trains": [], "custom_trains": []}),
            "/envelope/trains",
        ),
    ] {
        let mut b = body.clone();
        b["envelope"] = envelope.clone();
        let a = post_json(&app, "/sweep", &b).await;
        let p = a.problem(422);
        assert_eq!(a.pointers(), vec![at], "{envelope}: {}", a.text());
        assert_eq!(
            p["errors"][0]["detail"],
            "name at least one train, in `trains` or `custom_trains` (leave both out for all ten \
             built-in trains)",
            "{envelope}"
        );
    }
    let v = openapi::validator();
    for envelope in [
        json!({}),
        json!({"trains": null, "custom_trains": null}),
        json!({"trains": ["HSLM-A1"]}),
        json!({"trains": ["HSLM-A1"], "custom_trains": []}),
        json!({"trains": [], "custom_trains": custom}),
        json!({"custom_trains": custom}),
    ] {
        let mut b = body.clone();
        b["envelope"] = envelope.clone();
        let errs = v.check("SweepRequest", &mut b);
        assert!(errs.is_empty(), "{envelope}: {errs:?}");
    }
    // One of them through the route: a custom train beside an empty `trains`.
    let mut b = body.clone();
    b["envelope"] = json!({"trains": [], "custom_trains": custom});
    let a = post_json(&app, "/sweep", &b).await;
    assert_eq!(a.status, 200, "{}", a.text());
}
