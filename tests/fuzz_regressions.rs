//! The kept corpus of interesting inputs found by the fuzzers (`fuzz/`: cargo-fuzz targets
//! `http_body` and `bridge_struct`) and by schemathesis (`scripts/schemathesis.sh`), replayed
//! through the real router (parse -> schema validation -> model validation -> engines ->
//! rendering) with the fuzzers' small limits and their oracle (`fuzz/src/oracle.rs`, included
//! here so that a kept input is judged by the rules that found it): no panic, no 5xx, every 4xx
//! a problem+json, every 200 free of NaN/inf/null numbers. Each finding also states the answer
//! it must get. Runs in seconds.
//!
//! `FUZZ_SEEDS_DIR=fuzz/seeds cargo test --test fuzz_regressions write_fuzz_seeds -- --ignored`
//! writes the seed corpus of the `http_body` target (the built-in examples, small limits).

#[path = "../fuzz/src/oracle.rs"]
mod oracle;

use bridge_dynamics::model::{Bridge, BridgeInput, Theory};
use oracle::{Answer, Route, check_spectrum, run_case};
use serde_json::{Value, json};

fn example(name: &str) -> Value {
    bridge_dynamics::http::examples::get(name)
        .unwrap_or_else(|| panic!("no example {name}"))
        .body
        .clone()
}

fn post(route: Route, body: &Value) -> Answer {
    run_case(route, 0, &serde_json::to_vec(body).unwrap())
}

fn problem(a: &Answer) -> Value {
    serde_json::from_slice(&a.body).unwrap()
}

fn pointers(a: &Answer) -> Vec<String> {
    problem(a)["errors"]
        .as_array()
        .map(|e| {
            e.iter()
                .map(|x| x["pointer"].as_str().unwrap_or("").to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// The Table 3 bridge as a small `/modes` request.
fn modes_body() -> Value {
    let mut b = example("innoshima-hinged-hinged-n");
    b["max_modes"] = json!(6);
    b["points_per_span"] = json!(5);
    b
}

// ---------------------------------------------------------------------------------------------
// Findings, each with the answer it must get
// ---------------------------------------------------------------------------------------------

/// schemathesis and http_body: a wrong-typed string of more than 60 bytes whose 57th byte falls
/// inside a multi-byte character panicked in the validator's shortening of the value
/// (`String::truncate` off a char boundary, src/http/validate.rs) -> 500. Must be a 422 naming
/// the field.
#[test]
fn multibyte_string_in_a_number_field_is_a_422() {
    let mut b = modes_body();
    b["bridge"]["gravity"] = json!("é".repeat(40));
    let a = post(Route::Modes, &b);
    assert_eq!(a.status, 422);
    assert_eq!(pointers(&a), vec!["/bridge/gravity"]);
    // The same in a sweep grid, as schemathesis sent it (`alpha.step` a string of odd characters).
    let mut s = example("innoshima-sweep-alpha");
    s["alpha"]["step"] = json!(
        "\u{e}\u{8c}\u{e}r\u{ac}\u{ca}\u{10f324}:\u{61103}\u{e7}\u{a9}A\u{b5264}\u{25cd}\u{9f}\u{c6479}I\u{18}\u{f14ee}\u{fc}\u{d7c12}ie\u{9b}"
    );
    let a = post(Route::Sweep, &s);
    assert_eq!(a.status, 422);
    assert!(pointers(&a).contains(&"/alpha/step".to_string()));
}

/// http_body (timeout): a span with a vanishing bending stiffness (E = 2.1e-13) makes the
/// shortest wave of the mode shapes astronomically short; the sign rule of the normalisation
/// sampled one point per radian of it (about 1e10 points) and `/modes` hung past the deadline
/// (504, the job kept a worker busy). Must answer (here 200 or a 422) quickly.
#[test]
fn vanishing_bending_stiffness_does_not_hang_modes() {
    let mut b = modes_body();
    b["bridge"]["spans"][1]["youngs_modulus"] = json!(2.1e-13);
    b["bridge"]["towers"][1]["height"] = json!(24.73866939972545);
    let a = run_case(Route::Modes, 1, &serde_json::to_vec(&b).unwrap());
    assert!(a.status == 200 || a.status == 422, "{}", a.status);
}

/// http_body (timeout): a side span with E = 2.1e-16 under the cable's tension has
/// `K = sqrt(H_w / (E I))` near 1e10; the exact static influence line integrated it with
/// `K L / 4` Gauss panels (about 6e11) and `/sweep` hung. Must answer quickly.
#[test]
fn vanishing_bending_stiffness_does_not_hang_the_static_integrals() {
    let mut b = example("innoshima-sweep-alpha");
    if let Some(o) = b.as_object_mut() {
        o.remove("alpha");
    }
    b["max_modes"] = json!(4);
    b["speeds"] = json!({"from": 10.0, "to": 100.0, "step": 30.0});
    b["bridge"]["spans"][2]["youngs_modulus"] = json!(2.1e-16);
    b["bridge"]["cable"]["youngs_modulus"] = json!(2.0000000000000002e-21);
    let a = post(Route::Sweep, &b);
    assert!(a.status == 200 || a.status == 422, "{}", a.status);
}

// ---------------------------------------------------------------------------------------------
// The kept corpus: inputs that reached new code in the fuzzers (minimised), replayed as they are
// ---------------------------------------------------------------------------------------------

/// `(route, representation, body)`: representation 0 JSON, 1 CSV, 2 SVG, 3 weighted Accept.
const CORPUS: &[(Route, u8, &str)] = &[
    (Route::Modes, 0, ""),
    (Route::Modes, 0, "{"),
    (Route::Modes, 0, "[]"),
    (Route::Response, 0, "null"),
    (Route::Sweep, 0, "{\"study\":{}}"),
];

#[test]
fn kept_corpus_replays_cleanly() {
    for (route, format, body) in CORPUS {
        let a = run_case(*route, *format, body.as_bytes());
        assert!(a.status < 500, "{body}");
    }
}

/// Every built-in example, in every representation, passes the oracle with the small limits.
#[test]
fn examples_pass_the_oracle_in_every_representation() {
    let mut m = modes_body();
    m["max_modes"] = json!(4);
    let mut r = example("innoshima-response");
    r["max_modes"] = json!(4);
    r["samples"] = json!(64);
    let mut s = example("innoshima-sweep-alpha");
    s["max_modes"] = json!(4);
    s["alpha"] = json!({"from": 0.0, "to": 0.4, "step": 0.1});
    for (route, body) in [(Route::Modes, m), (Route::Response, r), (Route::Sweep, s)] {
        for format in 0..4 {
            let a = run_case(route, format, &serde_json::to_vec(&body).unwrap());
            assert_eq!(a.status, 200, "{}: {}", route.path(), format);
        }
    }
}

/// The structured target's oracle on the Table 3 bridge (a smoke test of `check_spectrum`).
#[test]
fn structured_oracle_on_the_example_bridge() {
    let body = modes_body();
    let dto: bridge_dynamics::http::api::BridgeDto =
        serde_json::from_value(body["bridge"].clone()).unwrap();
    let bridge = Bridge::new(BridgeInput::from(&dto)).unwrap();
    check_spectrum(&bridge, Theory::default(), 6);
}

/// Writes the seed corpus of `http_body` (byte 0: route | format << 2; the rest the body; and
/// the three patch-mode seeds) into `$FUZZ_SEEDS_DIR`.
#[test]
#[ignore = "writes files; run by hand to refresh fuzz/seeds"]
fn write_fuzz_seeds() {
    let Some(dir) = std::env::var_os("FUZZ_SEEDS_DIR") else {
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&dir).unwrap();
    for e in bridge_dynamics::http::examples::all() {
        let route = match e.route {
            "/modes" => 0u8,
            "/response" => 1,
            _ => 2,
        };
        let mut body = e.body.clone();
        if body.get("max_modes").is_some() {
            body["max_modes"] = json!(4);
        }
        if let Some(a) = body.get_mut("alpha") {
            *a = json!({"from": 0.0, "to": 0.4, "step": 0.1});
        }
        for format in 0..3u8 {
            let mut bytes = vec![route | (format << 2)];
            bytes.extend(serde_json::to_vec(&body).unwrap());
            std::fs::write(dir.join(format!("{}_{format}", e.name)), bytes).unwrap();
        }
    }
    for route in 0..3u8 {
        std::fs::write(dir.join(format!("patch_{route}")), [0x10 | route]).unwrap();
    }
}
