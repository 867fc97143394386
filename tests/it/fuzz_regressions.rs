//! The kept corpus of interesting inputs found by the fuzzers (`fuzz/`: cargo-fuzz targets
//! `http_body` and `bridge_struct`) and by schemathesis (`scripts/schemathesis.sh`), replayed
//! through the real router (parse -> schema validation -> model validation -> engines ->
//! rendering) with the fuzzers' small limits and their oracle (`fuzz/src/oracle.rs`, included
//! here so that a kept input is judged by the rules that found it): no panic, no 5xx, every 4xx
//! a problem+json, every 200 free of NaN/inf/null numbers. Each finding also states the answer
//! it must get. Runs in seconds.
//!
//! `FUZZ_SEEDS_DIR=fuzz/seeds cargo test --test it fuzz_regressions::write_fuzz_seeds -- --ignored`
//! writes the seed corpus of the `http_body` target (the built-in examples, small limits).

#[path = "../../fuzz/src/oracle.rs"]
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

// Findings fixed in the engine: nalgebra's plain Schur and SVD calls iterate without bound, and
// the nonsymmetric QR stalled on these matrices; the engine now caps the iterations.

/// http_body (timeout): the Table 3 bridge with a modest chord slope of the main span's cable
/// (0.0479 instead of 0; a realistic, merely asymmetric bridge) hangs `/modes` for 6 modes past
/// the deadline (504, the job kept its worker), in `Solver::family_roots` -> `count` ->
/// `negative_count` (src/engine/modes.rs): the Schur iteration stalled. Must answer 200 quickly.
#[test]
fn asymmetric_chord_slope_does_not_hang_modes() {
    let mut b = modes_body();
    b["bridge"]["cable"]["segments"][1]["chord_slope"] = json!(0.047863009232263824);
    let a = post(Route::Modes, &b);
    assert_eq!(a.status, 200);
}

/// http_body (timeout): the section study on the Table 3 bridge whose third span has
/// G = 80.01 (the study sets k = pi E / G, so k A G is unchanged) hangs `/sweep` past the
/// deadline, in `study::per_family` -> `Solver::frequencies` -> `count` (src/engine/study.rs,
/// src/engine/modes.rs); the study has no cost estimate before it starts. Must answer 200 or a
/// 422 quickly.
#[test]
fn study_with_a_tiny_shear_modulus_does_not_hang() {
    let mut b = example("innoshima-section-study");
    b["bridge"]["spans"][2]["shear_modulus"] = json!(80.01);
    let a = post(Route::Sweep, &b);
    assert!(a.status == 200 || a.status == 422, "{}", a.status);
}

/// bridge_struct: 23 crashes and 8 timeouts of one class. Bridges with magnitudes far outside
/// double precision's comfortable range (a dead load of 1.45e-147, a cable modulus of 2.9e-315,
/// a cable tension of 1e-300) passed `Bridge::new` (only the HTTP layer refused them) and gave a
/// non-finite cable force or a near-endless root search. The magnitude rule and the derived
/// conditioning checks now live in the model, so a library caller gets the same refusal as the
/// service: each must be a validation error naming the field, and a 422 through `/modes`.
#[test]
fn extreme_magnitudes_are_refused_by_the_model() {
    let cases = [
        (
            r#"{"cable":{"area":0.04562,"connection":"roller","horizontal_tension":1980.6,"segments":[{"virtual_length":30.0},{"virtual_length":30.0},{"virtual_length":30.0}],"youngs_modulus":2000000.0},"girder":"hinged","gravity":9.81,"spans":[{"area":0.00827121,"dead_load":1.4503143789917792e-147,"length":61.456101723004934,"moment_of_inertia":0.45,"shear_coefficient":0.0518519,"shear_modulus":810000.0,"youngs_modulus":2100000.0},{"area":0.00827121,"dead_load":2.109,"length":77.0,"moment_of_inertia":0.45,"shear_coefficient":0.0518519,"shear_modulus":810000.0,"youngs_modulus":2100000.0},{"area":0.00827121,"dead_load":1.4503143789917792e-147,"length":61.456101723004934,"moment_of_inertia":0.45,"shear_coefficient":0.0518519,"shear_modulus":810000.0,"youngs_modulus":2100000.0}],"towers":[{"axial_force":1045.56,"height":13.59491,"moment_of_inertia":0.664,"youngs_modulus":2100000.0},{"axial_force":1045.56,"height":13.59491,"moment_of_inertia":0.664,"youngs_modulus":2100000.0}]}"#,
            "/spans/0/dead_load",
        ),
        (
            r#"{"cable":{"area":0.04562,"connection":"roller","horizontal_tension":19806.0,"youngs_modulus":2.90118978e-315},"girder":"hinged","gravity":9.81,"spans":[{"area":0.0827121,"dead_load":43.308842807981215,"length":250.0,"moment_of_inertia":4.5,"shear_coefficient":0.518519,"shear_modulus":8100000.0,"youngs_modulus":21000000.0},{"area":0.0827121,"dead_load":43.308842807981215,"length":250.0,"moment_of_inertia":4.5,"shear_coefficient":0.518519,"shear_modulus":8100000.0,"youngs_modulus":21000000.0}]}"#,
            "/cable/youngs_modulus",
        ),
        (
            r#"{"cable":{"area":0.04562,"connection":"roller","horizontal_tension":1e-300,"youngs_modulus":2000000.0},"girder":"hinged","gravity":9.81,"spans":[{"area":0.009551444299583293,"dead_load":2.435435205710067,"length":250.0,"moment_of_inertia":4.5,"shear_coefficient":0.518519,"shear_modulus":3805046.9415322584,"youngs_modulus":21000000.0},{"area":0.009551444299583293,"dead_load":2.435435205710067,"length":250.0,"moment_of_inertia":4.5,"shear_coefficient":0.518519,"shear_modulus":3805046.9415322584,"youngs_modulus":21000000.0}]}"#,
            "/cable/horizontal_tension",
        ),
        // Each input inside the range, but a derived product outside it: E I = 1e40.
        (
            r#"{"girder":"hinged","gravity":9.81,"spans":[{"area":1.0,"dead_load":10.0,"length":50.0,"moment_of_inertia":1e20,"shear_coefficient":0.5,"shear_modulus":8.1e6,"youngs_modulus":1e20}]}"#,
            "/spans/0/moment_of_inertia",
        ),
    ];
    for (json, pointer) in cases {
        let dto: bridge_dynamics::http::dto::bridge::BridgeDto =
            serde_json::from_str(json).unwrap();
        let input: BridgeInput = (&dto).into();
        let err = Bridge::new(input).expect_err(pointer);
        assert!(
            err.0.iter().any(|e| e.pointer == pointer),
            "{pointer}: got {err}"
        );
        let body = json!({"bridge": serde_json::from_str::<Value>(json).unwrap(), "max_modes": 1});
        let a = post(Route::Modes, &body);
        assert_eq!(a.status, 422, "{pointer}");
        assert!(
            pointers(&a).contains(&format!("/bridge{pointer}")),
            "{:?}",
            pointers(&a)
        );
    }
}

/// bridge_struct (session 2): a cable tension of 1.98e12 over a girder of area 8.3e-10 (soft in
/// shear) took 6-19 s for one mode in the fuzz build: every count took `J(omega)` by a linear
/// scan of up to 200 000 span frequencies. The count is now a binary search on cumulative
/// multiplicities; the request must answer (200 or 422), its frequency finite.
#[test]
fn huge_cable_tension_over_a_tiny_girder_area_is_answered() {
    let body: Value = serde_json::from_str(r#"{"bridge":{"cable":{"area":0.5868542862802478,"connection":"roller","horizontal_tension":1980600000000.0,"youngs_modulus":2000000.0},"girder":"continuous","gravity":9.81,"spans":[{"area":8.271209999999999e-10,"dead_load":21.09,"length":770.0,"moment_of_inertia":4.5,"shear_coefficient":0.0518519,"shear_modulus":8100000000.0,"youngs_modulus":2701433.5843676464}]},"max_modes":1,"theory":{"model":"paper","rotary_inertia":false,"shear_deformation":true}}"#).unwrap();
    let a = post(Route::Modes, &body);
    assert!(a.status == 200 || a.status == 422, "{}", a.status);
    if a.status == 200 {
        let r = problem(&a);
        assert!(r["modes"][0]["omega"].as_f64().unwrap().is_finite());
    }
}

// ---------------------------------------------------------------------------------------------
// The kept corpus: inputs that reached new code in the fuzzers (minimised), replayed as they are
// ---------------------------------------------------------------------------------------------

/// Raw bodies `(route, representation, body)`: representation 0 JSON, 1 CSV, 2 SVG, 3 weighted
/// Accept.
const RAW: &[(Route, u8, &str)] = &[
    (Route::Modes, 0, ""),
    (Route::Modes, 0, "{"),
    (Route::Modes, 0, "[]"),
    (Route::Response, 0, "null"),
    (Route::Sweep, 0, "{\"study\":{}}"),
    (
        Route::Response,
        0,
        "66666666666666666666666666666z66666666666666666",
    ),
    (
        Route::Sweep,
        3,
        "[[[[[[[[[[[[[[\"force_unit\"[[[[[[[[[[[[[[[[[[[[[[[[[[[[[o\"rfm\"",
    ),
    (
        Route::Modes,
        2,
        "{\"bridge\":{\"name\":\"Inn\n{\"bridge\":{\"name\":\"Innoshima",
    ),
    (Route::Sweep, 2, "{\"brifge\":{\"1\\"),
];

/// Edits of the fuzzers' base requests that reached new code (`http_body`'s patch mode, taken
/// from its corpus): `(route, representation, [(JSON pointer, new value as JSON)])`, applied to
/// [`fuzz_base`].
type Edits = &'static [(&'static str, &'static str)];
const EDITS: &[(Route, u8, Edits)] = &[
    (
        Route::Response,
        1,
        &[
            ("/load/force", "0.01"),
            ("/points/1/x", "3.092531890239806e-128"),
        ],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/spans/2/youngs_modulus", "210000.0")],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/spans/2/shear_modulus", "4272751")],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans/1/moment_of_inertia", "2482451439128899685"),
            ("/bridge/spans/2/dead_load", "0.999365"),
        ],
    ),
    (
        Route::Response,
        1,
        &[("/bridge/spans/1/shear_modulus", "0.08881473388759799")],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/spans/1/shear_coefficient", "5.1851899999999995")],
    ),
    (Route::Response, 0, &[("/bridge/cable/segments/2", "0.01")]),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans", "1.5848931924611136"),
            ("/load", "9.758464234785294e+183"),
        ],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/spans/1/moment_of_inertia", "120321084910954")],
    ),
    (
        Route::Response,
        1,
        &[
            ("/bridge/spans/2/youngs_modulus", "55"),
            ("/points/1/x", "124.971125"),
        ],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans/1/moment_of_inertia", "\"paper\""),
            ("/points", "\"paper\""),
        ],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans/1/moment_of_inertia", "2481042943442642286"),
            ("/points/1/x", "2.8213680088075306e-289"),
        ],
    ),
    (Route::Response, 2, &[("/load/speed", "0.2")]),
    (
        Route::Response,
        0,
        &[("/bridge/cable/segments/2/chord_slope", "-0.0032398")],
    ),
    (
        Route::Response,
        1,
        &[("/load/force", "2.4246302748826e-310")],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/spans/1/youngs_modulus", "815.0")],
    ),
    (
        Route::Response,
        1,
        &[("/bridge/spans/1/moment_of_inertia", "4.904e-18")],
    ),
    (Route::Response, 0, &[("/points/1/x", "\"paper\"")]),
    (
        Route::Response,
        1,
        &[("/bridge/spans/2/shear_coefficient", "0.005685447777859681")],
    ),
    (
        Route::Modes,
        2,
        &[("/bridge", "\"8\""), ("/theory", "\"\"")],
    ),
    (
        Route::Response,
        1,
        &[("/load/force", "6805605746313420382")],
    ),
    (
        Route::Response,
        0,
        &[
            ("/accelerations", "\"MN\""),
            ("/bridge/spans/0/area", "1746.0"),
        ],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans/1/youngs_modulus", "7024042521704362607"),
            ("/load/speed", "2676586463812199714"),
        ],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/spans/2/length", "250000.0")],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/cable/area", "7310321226143991397"),
            ("/load/force", "0.01"),
        ],
    ),
    (
        Route::Response,
        2,
        &[("/bridge/spans/1/dead_load", "473.0")],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans/1", "\"roller\""),
            ("/bridge/spans/2/shear_modulus", "-8100000.0"),
        ],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans/1/moment_of_inertia", "9007199254740992.0"),
            ("/load/speeds", "0.039810717055349734"),
        ],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/cable/segments/2/segments", "9007199254740992.0")],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans/1/moment_of_inertia", "1905.0"),
            ("/points/1/x", "2.8213680088075306e-289"),
        ],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/cable", "null"),
            ("/points/0", "0.09120108393559097"),
        ],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans/0/moment_of_inertia", "\"\""),
            ("/points/1/x", "\"\""),
        ],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/spans/0/moment_of_inertia", "0.04216")],
    ),
    (
        Route::Response,
        1,
        &[
            ("/bridge/spans/2/youngs_modulus", "685.0"),
            ("/points/1/x", "124.971125"),
        ],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/cable/segments/0/0", "1e-08")],
    ),
    (
        Route::Response,
        0,
        &[("/points/1/span", "-1.0"), ("/points/1/x", "\"paper\"")],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/cable/segments/2/sag", "0.08319000000000001")],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/0", "0.01"), ("/bridge/1", "0.01")],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans/0/dead_load", "1.0"),
            ("/points/1/x", "1.25"),
        ],
    ),
    (
        Route::Sweep,
        2,
        &[
            ("/alpha", "2462480935396693718"),
            ("/bridge/towers", "-1.0"),
        ],
    ),
    (
        Route::Response,
        3,
        &[("/bridge/spans/0/shear_modulus", "1854.0")],
    ),
    (
        Route::Sweep,
        2,
        &[
            ("/alpha", "-2965947086361143594"),
            ("/bridge/cable/segments/0/sag", "-2965947086361143594"),
        ],
    ),
    (
        Route::Sweep,
        2,
        &[("/alpha/from", "0.0"), ("/alpha/to", "0.4")],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/spans/2/shear_modulus", "1271.0")],
    ),
    (Route::Response, 0, &[("/points/1/x", "0.01")]),
    (Route::Response, 1, &[("/bridge/spans/0/length", "667.0")]),
    (
        Route::Response,
        0,
        &[
            ("/bridge/spans/2/shear_modulus", "111525507449189"),
            ("/load/force", "1.156055740800165e+247"),
        ],
    ),
    (
        Route::Response,
        1,
        &[
            ("/bridge/spans/1/moment_of_inertia", "4.904e-13"),
            ("/bridge/spans/2/length", "1246.0"),
        ],
    ),
    (
        Route::Response,
        0,
        &[
            (
                "/bridge/spans/0/moment_of_inertia",
                "\"\\u001a\\u001a\\u0012\\u0001\\\"\\\"sh\\u0000\\u0000\\u0000\\u0000 \\u05c3l0s\\\"\\u0000Kvity\\\"\"",
            ),
            (
                "/points/1/span",
                "\"\\u001a\\u0012\\u0001\\\"\\\"sh\\u0000\\u0000\\u0000\\u0000 \\u05c3l\\u001ab\\u001a\"",
            ),
        ],
    ),
    (
        Route::Response,
        0,
        &[
            (
                "/bridge/spans/1/moment_of_inertia",
                "1.3236179967787435e+219",
            ),
            ("/points/1/x", "null"),
        ],
    ),
    (
        Route::Response,
        1,
        &[(
            "/bridge/spans/2/moment_of_inertia",
            "4.2160000000000005e-18",
        )],
    ),
    (
        Route::Response,
        0,
        &[("/accelerations", "\"N\""), ("/points/0", "\"kN\"")],
    ),
    (
        Route::Response,
        2,
        &[("/points/0/x", "3.8499999999999995e-18")],
    ),
    (
        Route::Response,
        0,
        &[("/load/axles", "3.7619882706717227e-191")],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/spans/1", "\"paper\""), ("/points/1", "\"\"")],
    ),
    (
        Route::Response,
        2,
        &[("/bridge/cable/youngs_modulus", "1.9999999999999998e-13")],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/cable/segments/2/chord_slope", "\"continuous\"")],
    ),
    (
        Route::Response,
        0,
        &[
            ("/bridge/gravity", "4.946610171986962e+173"),
            ("/points/1/x", "\"paper\""),
        ],
    ),
    (
        Route::Modes,
        1,
        &[("/points_per_span", "2459649771287372645")],
    ),
    (
        Route::Response,
        1,
        &[
            ("/bridge/spans/1/shear_modulus", "0.0008100000000000001"),
            ("/bridge/spans/2/youngs_modulus", "2.1"),
        ],
    ),
    (
        Route::Response,
        0,
        &[("/bridge/spans/2/dead_load", "2.109e-39")],
    ),
];

/// The fuzzers' base request of a route (the built-in examples with small limits).
fn fuzz_base(route: Route) -> Value {
    match route {
        Route::Modes => modes_body(),
        Route::Response => {
            let mut b = example("innoshima-response");
            b["max_modes"] = json!(6);
            b["samples"] = json!(64);
            b
        }
        Route::Sweep => {
            let mut b = example("innoshima-sweep-alpha");
            b["max_modes"] = json!(4);
            b["alpha"] = json!({"from": 0.0, "to": 0.4, "step": 0.1});
            b
        }
    }
}

/// Sets the member at `pointer` (adding it to its object when missing).
fn set(b: &mut Value, pointer: &str, v: Value) {
    let (parent, key) = pointer.rsplit_once('/').expect("a pointer");
    match b.pointer_mut(parent) {
        Some(Value::Object(o)) => {
            o.insert(key.to_string(), v);
        }
        Some(Value::Array(a)) => {
            let i: usize = key.parse().expect("an index");
            a[i] = v;
        }
        _ => panic!("{pointer}: no container in the base"),
    }
}

#[test]
fn kept_corpus_replays_cleanly() {
    for (route, format, body) in RAW {
        let a = run_case(*route, *format, body.as_bytes());
        assert!(a.status < 500, "{body}");
    }
    let mut statuses = std::collections::BTreeMap::new();
    for (route, format, edits) in EDITS {
        let mut b = fuzz_base(*route);
        for (pointer, value) in *edits {
            let v: Value = serde_json::from_str(value).unwrap();
            set(&mut b, pointer, v);
        }
        let a = run_case(*route, *format, &serde_json::to_vec(&b).unwrap());
        *statuses.entry(a.status).or_insert(0) += 1;
    }
    // The corpus exercises both success and refusal paths.
    assert!(
        statuses.contains_key(&200) && statuses.contains_key(&422),
        "{statuses:?}"
    );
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
    let dto: bridge_dynamics::http::dto::bridge::BridgeDto =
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
