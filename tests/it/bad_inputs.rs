//! A corpus of bad inputs: each must get a 4xx `application/problem+json` answer naming the
//! offending field where there is one, and leave the service healthy. Then a deterministic
//! mutation run over the example bodies: whatever comes back, never a 5xx and never a NaN/null
//! number.

use crate::support::http::*;
use axum::http::StatusCode;
use serde_json::{Value, json};

fn modes_body() -> Value {
    example("innoshima-hinged-hinged-n")
}

/// Sets (or adds, in an object) the member at `pointer`.
fn set(mut v: Value, pointer: &str, new: Value) -> Value {
    if let Some(slot) = v.pointer_mut(pointer) {
        *slot = new;
        return v;
    }
    let (parent, key) = pointer.rsplit_once('/').unwrap();
    let obj = v.pointer_mut(parent).and_then(Value::as_object_mut);
    obj.unwrap_or_else(|| panic!("no {parent}"))
        .insert(key.to_string(), new);
    v
}

fn remove(mut v: Value, pointer: &str) -> Value {
    let (parent, key) = pointer.rsplit_once('/').unwrap();
    match v.pointer_mut(parent).unwrap() {
        Value::Object(o) => {
            o.remove(key);
        }
        Value::Array(a) => {
            a.remove(key.parse::<usize>().unwrap());
        }
        _ => panic!("{parent} is not a container"),
    }
    v
}

/// (description, route, body, status, pointer expected among the errors)
fn corpus() -> Vec<(&'static str, &'static str, Value, u16, Option<&'static str>)> {
    let m = modes_body;
    let r = || example("innoshima-response");
    let s = || example("innoshima-sweep-alpha");
    vec![
        (
            "negative length",
            "/modes",
            set(m(), "/bridge/spans/0/length", json!(-250.0)),
            422,
            Some("/bridge/spans/0/length"),
        ),
        (
            "zero dead load",
            "/modes",
            set(m(), "/bridge/spans/1/dead_load", json!(0.0)),
            422,
            Some("/bridge/spans/1/dead_load"),
        ),
        (
            "string for a number",
            "/modes",
            set(m(), "/bridge/spans/1/area", json!("0.08")),
            422,
            Some("/bridge/spans/1/area"),
        ),
        (
            "NaN as a string",
            "/modes",
            set(m(), "/bridge/gravity", json!("NaN")),
            422,
            Some("/bridge/gravity"),
        ),
        (
            "null for a number",
            "/modes",
            set(m(), "/bridge/spans/0/youngs_modulus", Value::Null),
            422,
            Some("/bridge/spans/0/youngs_modulus"),
        ),
        (
            "wrong tower count",
            "/modes",
            remove(m(), "/bridge/towers/1"),
            422,
            Some("/bridge/towers"),
        ),
        (
            "no towers with hinged cable",
            "/modes",
            remove(m(), "/bridge/towers"),
            422,
            Some("/bridge/towers"),
        ),
        (
            "wrong segment count",
            "/modes",
            remove(m(), "/bridge/cable/segments/2"),
            422,
            Some("/bridge/cable/segments"),
        ),
        (
            "buckling tower",
            "/modes",
            set(m(), "/bridge/towers/0/axial_force", json!(1e9)),
            422,
            Some("/bridge/towers/0/axial_force"),
        ),
        (
            "negative axial force",
            "/modes",
            set(m(), "/bridge/towers/1/axial_force", json!(-1.0)),
            422,
            Some("/bridge/towers/1/axial_force"),
        ),
        (
            "no spans",
            "/modes",
            set(m(), "/bridge/spans", json!([])),
            422,
            Some("/bridge/spans"),
        ),
        (
            "too many spans",
            "/modes",
            set(
                m(),
                "/bridge/spans",
                json!(vec![m()["bridge"]["spans"][0].clone(); 101]),
            ),
            422,
            Some("/bridge/spans"),
        ),
        (
            "unknown girder",
            "/modes",
            set(m(), "/bridge/girder", json!("fixed")),
            422,
            Some("/bridge/girder"),
        ),
        (
            "unknown connection",
            "/modes",
            set(m(), "/bridge/cable/connection", json!("glued")),
            422,
            Some("/bridge/cable/connection"),
        ),
        (
            "unknown top-level field",
            "/modes",
            set(m(), "/max_mode", json!(3)),
            422,
            None,
        ),
        (
            "typo in a span",
            "/modes",
            set(m(), "/bridge/spans/0/lenght", json!(3.0)),
            422,
            Some("/bridge/spans/0/lenght"),
        ),
        (
            "missing girder",
            "/modes",
            remove(m(), "/bridge/girder"),
            422,
            Some("/bridge/girder"),
        ),
        (
            "missing bridge",
            "/modes",
            json!({"max_modes": 3}),
            422,
            Some("/bridge"),
        ),
        (
            "negative max_modes",
            "/modes",
            set(m(), "/max_modes", json!(-3)),
            422,
            Some("/max_modes"),
        ),
        (
            "fractional max_modes",
            "/modes",
            set(m(), "/max_modes", json!(2.5)),
            422,
            Some("/max_modes"),
        ),
        (
            "zero max_frequency",
            "/modes",
            set(m(), "/max_frequency", json!(0.0)),
            422,
            Some("/max_frequency"),
        ),
        (
            "unknown max_frequency rule",
            "/modes",
            set(m(), "/max_frequency", json!("en1991")),
            422,
            Some("/max_frequency"),
        ),
        (
            "max_frequency rule in capitals",
            "/response",
            set(r(), "/max_frequency", json!("EN1990")),
            422,
            Some("/max_frequency"),
        ),
        (
            "max_frequency as an object",
            "/sweep",
            set(s(), "/max_frequency", json!({"rule": "en1990"})),
            422,
            Some("/max_frequency"),
        ),
        (
            "point in span 0",
            "/modes",
            set(m(), "/points", json!([{"span": 0, "x": 1.0}])),
            422,
            Some("/points/0/span"),
        ),
        (
            "point in span 4",
            "/modes",
            set(m(), "/points", json!([{"span": 4, "x": 1.0}])),
            422,
            Some("/points/0/span"),
        ),
        (
            "point beyond the span",
            "/modes",
            set(m(), "/points", json!([{"span": 1, "x": 251.0}])),
            422,
            Some("/points/0/x"),
        ),
        (
            "too many samples",
            "/modes",
            set(m(), "/points_per_span", json!(5000)),
            422,
            Some("/points_per_span"),
        ),
        ("array body", "/modes", json!([1, 2, 3]), 422, None),
        ("null body", "/modes", Value::Null, 422, None),
        (
            "theory typo",
            "/modes",
            set(m(), "/theory", json!({"shear": true})),
            422,
            Some("/theory/shear"),
        ),
        (
            "response without speed",
            "/response",
            remove(r(), "/load/speed"),
            422,
            Some("/load/speed"),
        ),
        (
            "response speed 0",
            "/response",
            set(r(), "/load/speed", json!(0.0)),
            422,
            Some("/load/speed"),
        ),
        (
            "response negative speed",
            "/response",
            set(r(), "/load/speed", json!(-20.0)),
            422,
            Some("/load/speed"),
        ),
        (
            "force and train",
            "/response",
            set(r(), "/load/train", json!("HSLM-A1")),
            422,
            Some("/load"),
        ),
        (
            "unknown train",
            "/response",
            set(remove(r(), "/load/force"), "/load/train", json!("TGV")),
            422,
            Some("/load/train"),
        ),
        (
            "no points",
            "/response",
            set(r(), "/points", json!([])),
            422,
            Some("/points"),
        ),
        (
            "damping ratio 1.5",
            "/response",
            set(r(), "/damping", json!({"ratio": 1.5})),
            422,
            Some("/damping/ratio"),
        ),
        (
            "two dampings",
            "/response",
            set(r(), "/damping", json!({"ratio": 0.01, "per_mode": [0.01]})),
            422,
            Some("/damping"),
        ),
        (
            "free window twice",
            "/response",
            set(r(), "/free_window", json!({"periods": 1.0, "seconds": 2.0})),
            422,
            Some("/free_window"),
        ),
        (
            "one sample",
            "/response",
            set(r(), "/samples", json!(1)),
            422,
            Some("/samples"),
        ),
        (
            "sweep step 0",
            "/sweep",
            set(s(), "/alpha/step", json!(0.0)),
            422,
            Some("/alpha/step"),
        ),
        (
            "sweep negative step",
            "/sweep",
            set(s(), "/alpha/step", json!(-0.1)),
            422,
            Some("/alpha/step"),
        ),
        (
            "sweep from > to",
            "/sweep",
            set(s(), "/alpha/from", json!(0.5)),
            422,
            Some("/alpha/to"),
        ),
        (
            "sweep too many steps",
            "/sweep",
            set(s(), "/alpha/step", json!(1e-7)),
            422,
            Some("/alpha/step"),
        ),
        (
            "sweep both grids",
            "/sweep",
            set(s(), "/speeds", json!({"from": 1.0, "to": 2.0, "step": 1.0})),
            422,
            Some("/speeds"),
        ),
        (
            "sweep no grid",
            "/sweep",
            remove(s(), "/alpha"),
            422,
            Some("/speeds"),
        ),
        (
            "sweep alpha span 9",
            "/sweep",
            set(s(), "/alpha_span", json!(9)),
            422,
            Some("/alpha_span"),
        ),
        (
            "study with load",
            "/sweep",
            set(
                example("innoshima-section-study"),
                "/load",
                json!({"force": 1.0}),
            ),
            422,
            Some("/load"),
        ),
        (
            "study r = 0",
            "/sweep",
            set(
                example("innoshima-section-study"),
                "/study/r_values/0",
                json!(0.0),
            ),
            422,
            Some("/study/r_values/0"),
        ),
    ]
}

#[tokio::test]
async fn every_bad_input_is_a_4xx_problem_naming_the_field() {
    let app = app();
    for (what, route, body, status, pointer) in corpus() {
        let a = post_json(&app, route, &body).await;
        assert_eq!(a.status.as_u16(), status, "{what}: {}", a.text());
        a.problem(status);
        if let Some(p) = pointer {
            assert!(
                a.pointers().iter().any(|x| x == p),
                "{what}: {p} not in {:?}",
                a.pointers()
            );
        }
        assert_eq!(
            get(&app, "/healthz").await.status,
            StatusCode::OK,
            "after {what}"
        );
    }
}

#[tokio::test]
async fn raw_bodies() {
    let app = app();
    let cases: Vec<(&str, Vec<u8>, u16)> = vec![
        ("not JSON", b"hello".to_vec(), 400),
        ("truncated", b"{\"bridge\": {\"girder\": ".to_vec(), 400),
        (
            "number out of range",
            br#"{"bridge": {"gravity": 1e400}}"#.to_vec(),
            400,
        ),
        ("bare NaN", br#"{"max_modes": NaN}"#.to_vec(), 400),
        ("trailing garbage", b"{} {}".to_vec(), 400),
        (
            "invalid UTF-8",
            vec![b'{', b'"', 0xff, 0xfe, b'"', b':', b'1', b'}'],
            400,
        ),
        (
            "deep nesting",
            format!("{}{}", "[".repeat(10_000), "]".repeat(10_000)).into_bytes(),
            400,
        ),
    ];
    for (what, body, status) in cases {
        let a = post_raw(&app, "/modes", "application/json", body).await;
        assert_eq!(a.status.as_u16(), status, "{what}: {}", a.text());
        a.problem(status);
    }
    for ct in [
        "text/plain",
        "application/x-www-form-urlencoded",
        "multipart/form-data",
        "application/xml",
    ] {
        post_raw(&app, "/modes", ct, b"{}".to_vec())
            .await
            .problem(415);
    }
    // application/json with a charset, and a +json type, are accepted.
    let body = serde_json::to_vec(&modes_body()).unwrap();
    let a = post_raw(
        &app,
        "/modes",
        "application/json; charset=utf-8",
        body.clone(),
    )
    .await;
    assert_eq!(a.status, StatusCode::OK);
}

fn lcg(state: &mut u64) -> u64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    *state >> 33
}

fn no_null(v: &Value, key: &str) -> bool {
    match v {
        Value::Null => key == "group",
        Value::Array(a) => a.iter().all(|x| no_null(x, key)),
        Value::Object(o) => o.iter().all(|(k, x)| no_null(x, k)),
        _ => true,
    }
}

#[tokio::test]
async fn mutated_examples_never_get_a_5xx() {
    let app = app();
    let mut seed = 0x5eed_u64;
    let replacements: [&[u8]; 10] = [
        b"0", b"-", b"9", b"e", b"\"", b"}", b"null", b"1e308", b"-1", b"99999",
    ];
    for (route, name) in [
        ("/modes", "innoshima-hinged-hinged-n"),
        ("/modes", "innoshima-continuous-roller"),
        ("/response", "innoshima-response"),
    ] {
        let text = serde_json::to_vec(&example(name)).unwrap();
        for _ in 0..60 {
            let mut t = text.clone();
            let pos = (lcg(&mut seed) as usize) % t.len();
            let rep = replacements[(lcg(&mut seed) as usize) % replacements.len()];
            let len = 1 + (lcg(&mut seed) as usize) % 3;
            let end = (pos + len).min(t.len());
            t.splice(pos..end, rep.iter().copied());
            let a = post_raw(&app, route, "application/json", t.clone()).await;
            assert!(
                !a.status.is_server_error(),
                "{route} got {} for {}: {}",
                a.status,
                String::from_utf8_lossy(&t),
                a.text()
            );
            if a.status.is_success() {
                if a.content_type().starts_with("application/json") {
                    assert!(
                        no_null(&a.json(), ""),
                        "null number for {}",
                        String::from_utf8_lossy(&t)
                    );
                }
            } else {
                a.problem(a.status.as_u16());
            }
        }
    }
}
