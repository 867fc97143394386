//! Bridges as built (issue 11) at the HTTP layer: the new bridge fields (`spans[i].suspended`,
//! `null` cable segments and free ones, `cable.backstays`, `null` towers at piers, `supports`,
//! `ends`), their refusals (every impossible combination a 422 naming each offending field under
//! `/bridge`, none a 5xx), the new examples, the cable unknowns named in `/modes`, its CSV
//! columns and the SVG's elevation.
//!
//! The tests marked "engine" below post a new kind of bridge to `/modes` and so need the issue
//! 11 modes engine; the others hold whatever the engine does.

use crate::support::http::*;
use bridge_dynamics::http::dto::bridge::BridgeDto;
use bridge_dynamics::http::openapi;
use bridge_dynamics::http::render::svg;
use bridge_dynamics::http::routes::modes::elevation_of;
use bridge_dynamics::model::{self, Bridge, BridgeInput, Girder};
use serde_json::{Value, json};

/// The paper's tower with N = 10455.6 t.
fn tower() -> Value {
    example("innoshima-hinged-hinged-n")["bridge"]["towers"][0].clone()
}

/// The problem of a body `/modes` refuses: a 422 validation problem; its pointers, sorted.
async fn refused(body: &Value) -> Vec<String> {
    let a = post_json(&app(), "/modes", body).await;
    let p = a.problem(422);
    assert!(p["type"].as_str().unwrap().ends_with("/validation"), "{p}");
    let errors = p["errors"].as_array().unwrap();
    for e in errors {
        let detail = e["detail"].as_str().unwrap();
        assert!(!detail.is_empty(), "{p}");
    }
    let mut ptrs: Vec<String> = a.pointers();
    ptrs.sort();
    ptrs
}

fn sorted(v: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = v.iter().map(|s| s.to_string()).collect();
    v.sort();
    v
}

/// The detail of the problem at `pointer` of a refused body.
async fn detail_at(body: &Value, pointer: &str) -> String {
    let p = post_json(&app(), "/modes", body).await.problem(422);
    p["errors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["pointer"] == pointer)
        .unwrap_or_else(|| panic!("no problem at {pointer}: {p}"))["detail"]
        .as_str()
        .unwrap()
        .to_string()
}

/// The validated bridge of an example.
fn bridge_of(name: &str) -> Bridge {
    let dto: BridgeDto = serde_json::from_value(example(name)["bridge"].clone()).unwrap();
    Bridge::new((&dto).into()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[tokio::test]
async fn a_null_segment_over_a_suspended_span_is_refused_at_the_segment() {
    let mut body = example("innoshima-hinged-roller");
    body["bridge"]["cable"]["segments"][2] = Value::Null;
    assert_eq!(refused(&body).await, sorted(&["/bridge/cable/segments/2"]));
    let d = detail_at(&body, "/bridge/cable/segments/2").await;
    assert!(d.contains("suspended"), "{d}");
    // In the middle it also cuts the cable in two: both are said.
    let mut body = example("innoshima-hinged-roller");
    body["bridge"]["cable"]["segments"][1] = Value::Null;
    assert_eq!(
        refused(&body).await,
        sorted(&["/bridge/cable/segments", "/bridge/cable/segments/1"])
    );
}

#[tokio::test]
async fn a_cable_in_two_pieces_is_refused_at_the_segments() {
    let mut body = example("innoshima-hinged-roller");
    body["bridge"]["spans"][1]["suspended"] = json!(false);
    body["bridge"]["cable"]["segments"][1] = Value::Null;
    assert_eq!(refused(&body).await, sorted(&["/bridge/cable/segments"]));
    let d = detail_at(&body, "/bridge/cable/segments").await;
    assert!(d.contains("one piece"), "{d}");
}

#[tokio::test]
async fn a_cable_that_suspends_no_span_is_refused_at_the_spans() {
    // With free segments over every span, and with the segments left out.
    for segments in [true, false] {
        let mut body = example("innoshima-hinged-roller");
        for i in 0..3 {
            body["bridge"]["spans"][i]["suspended"] = json!(false);
        }
        if !segments {
            body["bridge"]["cable"]
                .as_object_mut()
                .unwrap()
                .remove("segments");
        }
        assert_eq!(
            refused(&body).await,
            sorted(&["/bridge/spans"]),
            "{segments}"
        );
        let d = detail_at(&body, "/bridge/spans").await;
        assert!(d.contains("suspends no span"), "{d}");
    }
}

#[tokio::test]
async fn a_backstay_tower_with_roller_saddles_is_refused_at_the_tower() {
    let mut body = example("innoshima-hinged-roller");
    body["bridge"]["cable"]["backstays"] =
        json!({"left": {"virtual_length": 292.93, "tower": tower()}});
    assert_eq!(
        refused(&body).await,
        sorted(&["/bridge/cable/backstays/left/tower"])
    );
    // Without the tower the roller backstay is a valid bridge (the schema and the model).
    body["bridge"]["cable"]["backstays"] = json!({"left": {"virtual_length": 292.93}});
    let mut b = body.clone();
    assert!(
        openapi::validator()
            .check("ModesRequest", &mut b)
            .is_empty()
    );
    let dto: BridgeDto = serde_json::from_value(body["bridge"].clone()).unwrap();
    let bridge = Bridge::new((&dto).into()).unwrap();
    assert_eq!(bridge.cable_unknowns(), 1);
}

#[tokio::test]
async fn a_missing_backstay_tower_with_hinged_saddles_is_refused_at_the_tower() {
    let mut body = example("single-span-backstays");
    body["bridge"]["cable"]["backstays"]["right"]
        .as_object_mut()
        .unwrap()
        .remove("tower");
    assert_eq!(
        refused(&body).await,
        sorted(&["/bridge/cable/backstays/right/tower"])
    );
    let d = detail_at(&body, "/bridge/cable/backstays/right/tower").await;
    assert!(d.contains("required with hinged saddles"), "{d}");
    // null is absent.
    body["bridge"]["cable"]["backstays"]["right"]["tower"] = Value::Null;
    assert_eq!(
        refused(&body).await,
        sorted(&["/bridge/cable/backstays/right/tower"])
    );
}

#[tokio::test]
async fn a_backstay_beyond_an_end_the_cable_does_not_reach_is_refused() {
    let mut body = example("five-span-with-approaches");
    body["bridge"]["cable"]["backstays"] =
        json!({"left": {"virtual_length": 100.0, "tower": tower()}});
    assert_eq!(
        refused(&body).await,
        sorted(&["/bridge/cable/backstays/left"])
    );
}

#[tokio::test]
async fn a_null_tower_where_two_cable_segments_meet_is_refused_at_the_tower() {
    let mut body = example("innoshima-hinged-hinged-n");
    body["bridge"]["towers"][1] = Value::Null;
    assert_eq!(refused(&body).await, sorted(&["/bridge/towers/1"]));
    let d = detail_at(&body, "/bridge/towers/1").await;
    assert!(d.contains("meet at support 2"), "{d}");
    // And a tower where no cable runs (over a pier between two uncabled spans' ends).
    let mut body = example("five-span-with-approaches");
    body["bridge"]["spans"][1]["suspended"] = json!(false);
    body["bridge"]["cable"]["segments"][1] = Value::Null;
    body["bridge"]["towers"][0] = tower();
    assert_eq!(refused(&body).await, sorted(&["/bridge/towers/0"]));
}

#[tokio::test]
async fn a_bearing_stiffness_not_above_zero_is_refused_at_each_support() {
    let mut body = example("innoshima-hinged-roller");
    body["bridge"]["supports"] = json!([{"stiffness": 0.0}, {"stiffness": -3.0e4}]);
    assert_eq!(
        refused(&body).await,
        sorted(&[
            "/bridge/supports/0/stiffness",
            "/bridge/supports/1/stiffness"
        ])
    );
    // The schema states it.
    let s = &openapi::spec_value()["components"]["schemas"]["Support"]["properties"]["stiffness"];
    let lower = s["minimum"].as_f64().or(s["exclusiveMinimum"].as_f64());
    assert!(lower.is_some_and(|m| m >= 0.0), "{s}");
}

#[tokio::test]
async fn a_wrong_count_of_supports_is_refused_at_the_supports() {
    for k in [0, 1, 3] {
        let mut body = example("innoshima-hinged-roller");
        body["bridge"]["supports"] = Value::Array(vec![json!({}); k]);
        assert_eq!(refused(&body).await, sorted(&["/bridge/supports"]), "{k}");
        let d = detail_at(&body, "/bridge/supports").await;
        assert!(d.contains("exactly n - 1 = 2"), "{d}");
    }
}

#[tokio::test]
async fn the_new_fields_refuse_wrong_types_enums_and_unknown_keys() {
    let cases = [
        (
            "/bridge/ends",
            json!({"left": "fixed"}),
            "/bridge/ends/left",
        ),
        (
            "/bridge/ends",
            json!({"middle": "pinned"}),
            "/bridge/ends/middle",
        ),
        (
            "/bridge/supports",
            json!([{"girder": "rigid"}, {}]),
            "/bridge/supports/0/girder",
        ),
        (
            "/bridge/supports",
            json!([{}, {"k": 1.0}]),
            "/bridge/supports/1/k",
        ),
        (
            "/bridge/cable/backstays",
            json!({"left": {"tower": null}}),
            "/bridge/cable/backstays/left/virtual_length",
        ),
        (
            "/bridge/cable/backstays",
            json!({"centre": {"virtual_length": 1.0}}),
            "/bridge/cable/backstays/centre",
        ),
        (
            "/bridge/spans/0/suspended",
            json!("no"),
            "/bridge/spans/0/suspended",
        ),
        (
            "/bridge/cable/segments/0",
            json!(7),
            "/bridge/cable/segments/0",
        ),
        ("/bridge/towers/0", json!("pier"), "/bridge/towers/0"),
    ];
    for (at, value, want) in cases {
        let mut body = example("innoshima-hinged-roller");
        body["bridge"]["towers"] = json!([null, null]);
        let (parent, key) = at.rsplit_once('/').unwrap();
        match body.pointer_mut(parent).unwrap() {
            Value::Array(a) => a[key.parse::<usize>().unwrap()] = value.clone(),
            o => o[key] = value.clone(),
        }
        assert_eq!(refused(&body).await, sorted(&[want]), "{at} = {value}");
    }
}

/// Several impossible things at once: every one is listed.
#[tokio::test]
async fn every_offending_field_is_listed() {
    let mut body = example("innoshima-hinged-hinged-n");
    body["bridge"]["towers"][1] = Value::Null;
    body["bridge"]["supports"] = json!([{"stiffness": -1.0}, {}]);
    body["bridge"]["cable"]["backstays"] = json!({"left": {"virtual_length": -5.0}});
    assert_eq!(
        refused(&body).await,
        sorted(&[
            "/bridge/cable/backstays/left/tower",
            "/bridge/cable/backstays/left/virtual_length",
            "/bridge/supports/0/stiffness",
            "/bridge/towers/1",
        ])
    );
}

/// Every refused body of this module, on each compute route, is a 4xx (never a 5xx).
#[tokio::test]
async fn no_refusal_is_a_server_error_on_any_route() {
    let app = app();
    let mut bodies = Vec::new();
    let mut b = example("innoshima-hinged-hinged-n");
    b["bridge"]["towers"][0] = Value::Null;
    bodies.push(b);
    let mut b = example("innoshima-hinged-roller");
    b["bridge"]["cable"]["segments"][1] = Value::Null;
    bodies.push(b);
    let mut b = example("single-span-backstays");
    b["bridge"]["cable"]["backstays"]["left"]["tower"] = Value::Null;
    bodies.push(b);
    let mut b = example("five-span-with-approaches");
    b["bridge"]["supports"] = json!([{"stiffness": 0.0}]);
    bodies.push(b);
    let response = example("innoshima-response");
    let sweep = example("innoshima-sweep-alpha");
    for bridge_body in &bodies {
        for (route, base) in [
            ("/modes", bridge_body.clone()),
            ("/response", response.clone()),
            ("/sweep", sweep.clone()),
        ] {
            let mut body = base;
            body["bridge"] = bridge_body["bridge"].clone();
            let a = post_json(&app, route, &body).await;
            assert_eq!(a.status, 422, "{route}: {}", a.text());
            assert!(
                a.pointers().iter().all(|p| p.starts_with("/bridge/")),
                "{route}: {}",
                a.text()
            );
        }
    }
}

/// The schema's towers rule lets through a hinged cable whose segments need not meet (a null
/// segment, an unsuspended span), which the model then judges: no tower needed where the
/// cable runs over one span only; a 422 at `/bridge/towers` where segments still meet.
#[test]
fn the_towers_rule_leaves_bridges_with_gaps_in_the_cable_to_the_model() {
    let rule = &openapi::spec_value()["components"]["schemas"]["Bridge"]["allOf"][0]["anyOf"];
    assert_eq!(rule.as_array().unwrap().len(), 5, "{rule}");
    let mut body = example("five-span-with-approaches");
    let b = &mut body["bridge"];
    b["spans"][1]["suspended"] = json!(false);
    b["spans"][3]["suspended"] = json!(false);
    b["cable"]["segments"] = json!([null, null, {"sag": 76.0}, null, null]);
    b.as_object_mut().unwrap().remove("towers");
    let mut checked = body.clone();
    assert!(
        openapi::validator()
            .check("ModesRequest", &mut checked)
            .is_empty()
    );
    let dto: BridgeDto = serde_json::from_value(body["bridge"].clone()).unwrap();
    let bridge = Bridge::new((&dto).into()).unwrap();
    assert_eq!(bridge.cable_unknowns(), 1);
    assert!(bridge.towers().is_empty());
    // The same through `suspended` alone (segments left out: cable over suspended spans only).
    let mut body = example("innoshima-hinged-hinged-n");
    let b = &mut body["bridge"];
    b["spans"][0]["suspended"] = json!(false);
    b["spans"][2]["suspended"] = json!(false);
    b["cable"].as_object_mut().unwrap().remove("segments");
    b.as_object_mut().unwrap().remove("towers");
    let mut checked = body.clone();
    assert!(
        openapi::validator()
            .check("ModesRequest", &mut checked)
            .is_empty()
    );
    let dto: BridgeDto = serde_json::from_value(body["bridge"].clone()).unwrap();
    assert!(Bridge::new((&dto).into()).is_ok());
}

#[tokio::test]
async fn the_model_asks_for_towers_where_segments_still_meet() {
    let mut body = example("five-span-with-approaches");
    body["bridge"].as_object_mut().unwrap().remove("towers");
    assert_eq!(refused(&body).await, sorted(&["/bridge/towers"]));
}

/// Today's requests mean what they meant: the paper's examples map to the model's defaults (no
/// flags, supports, ends or backstays) and build the paper's kind of bridge.
#[test]
fn todays_examples_map_to_the_paper_kind() {
    for name in [
        "innoshima-hinged-roller",
        "innoshima-hinged-hinged-n0",
        "innoshima-hinged-hinged-n",
        "innoshima-continuous-roller",
        "innoshima-continuous-hinged-n0",
        "innoshima-continuous-hinged-n",
    ] {
        let dto: BridgeDto = serde_json::from_value(example(name)["bridge"].clone()).unwrap();
        let input: BridgeInput = (&dto).into();
        assert_eq!(input.suspended, None, "{name}");
        assert_eq!(input.supports, None, "{name}");
        assert_eq!(input.ends, model::Ends::default(), "{name}");
        let cable = input.cable.as_ref().unwrap();
        assert_eq!(cable.backstays, [None, None], "{name}");
        assert!(cable.segments.as_ref().unwrap().iter().all(Option::is_some));
        let bridge = Bridge::new(input).unwrap();
        assert!(bridge.is_paper_kind(), "{name}");
    }
}

/// The new fields at their defaults, or null, give the same bytes as left out.
#[tokio::test]
async fn the_new_fields_at_their_defaults_change_nothing() {
    let app = app();
    for name in ["innoshima-hinged-roller", "innoshima-continuous-hinged-n"] {
        let base = example(name);
        let want = post_json(&app, "/modes", &base).await;
        assert_eq!(want.status, 200, "{}", want.text());
        let girder = base["bridge"]["girder"].clone();
        let edits: Vec<(&str, Value)> = vec![
            ("/bridge/spans/0/suspended", Value::Null),
            ("/bridge/spans/1/suspended", json!(true)),
            ("/bridge/ends", Value::Null),
            ("/bridge/ends", json!({})),
            ("/bridge/ends", json!({"left": null, "right": "pinned"})),
            ("/bridge/supports", Value::Null),
            (
                "/bridge/supports",
                json!([{}, {"girder": null, "stiffness": null}]),
            ),
            ("/bridge/supports", json!([{"girder": girder}, {}])),
            ("/bridge/cable/backstays", Value::Null),
            ("/bridge/cable/backstays", json!({})),
            (
                "/bridge/cable/backstays",
                json!({"left": null, "right": null}),
            ),
        ];
        for (ptr, value) in edits {
            let mut body = base.clone();
            let (parent, key) = ptr.rsplit_once('/').unwrap();
            body.pointer_mut(parent).unwrap()[key] = value.clone();
            let a = post_json(&app, "/modes", &body).await;
            assert_eq!(a.status, 200, "{name} {ptr} = {value}: {}", a.text());
            assert!(
                a.body == want.body,
                "{name} {ptr} = {value}: a different answer"
            );
        }
    }
}

/// The new examples are valid bridges of the kinds they say (engine-free).
#[test]
fn the_new_examples_validate_as_described() {
    for name in [
        "single-span-backstays",
        "three-span-one-side-unsuspended",
        "five-span-with-approaches",
    ] {
        let mut body = example(name);
        assert!(
            openapi::validator()
                .check("ModesRequest", &mut body)
                .is_empty(),
            "{name}"
        );
        assert!(body["max_modes"].as_u64().is_some(), "{name}");
    }
    let n = bridge_dynamics::examples::INNOSHIMA_TOWER_FORCE;
    // The main span alone, its backstays with the side spans' virtual length and towers.
    let b = bridge_of("single-span-backstays");
    assert_eq!(b.spans().len(), 1);
    assert_eq!(b.spans()[0].length, 770.0);
    let c = b.cable().unwrap();
    assert_eq!(c.connection, model::Connection::Hinged);
    for bs in c.backstays {
        let bs = bs.unwrap();
        assert_eq!(bs.virtual_length, 292.93);
        assert_eq!(bs.tower.unwrap().axial_force, n);
    }
    assert_eq!(b.cable_unknowns(), 3);
    assert_eq!(b.backstay_unknowns(), [Some(0), Some(2)]);
    assert_eq!(b.cable_unknown_over_span(0), Some(1));
    let supports: Vec<usize> = b.towers().iter().map(|t| t.support).collect();
    assert_eq!(supports, vec![0, 1]);
    assert!(b.is_symmetric());
    // The right side span on no hangers, a free straight cable above it.
    let b = bridge_of("three-span-one-side-unsuspended");
    assert!(b.is_suspended(0) && b.is_suspended(1) && !b.is_suspended(2));
    assert_eq!(b.cable_unknown_of_span(2), None);
    assert_eq!(b.cable_unknown_over_span(2), Some(2));
    let free = b.cable().unwrap().segments[2].unwrap();
    let s: f64 = -0.32398;
    let straight = 250.0 * (1.0 + s * s).powf(1.5);
    assert!(
        (free.virtual_length / straight - 1.0).abs() < 1e-9,
        "{free:?}"
    );
    assert!(!b.is_symmetric());
    assert_eq!(b.towers().len(), 2);
    // Approach spans on piers, continuous over them, the paper's spans between.
    let b = bridge_of("five-span-with-approaches");
    let lengths: Vec<f64> = b.spans().iter().map(|s| s.length).collect();
    assert_eq!(lengths, vec![60.0, 250.0, 770.0, 250.0, 60.0]);
    let suspended: Vec<bool> = (0..5).map(|i| b.is_suspended(i)).collect();
    assert_eq!(suspended, vec![false, true, true, true, false]);
    let girders: Vec<Girder> = b.supports().iter().map(|s| s.girder).collect();
    assert_eq!(
        girders,
        vec![
            Girder::Continuous,
            Girder::Hinged,
            Girder::Hinged,
            Girder::Continuous
        ]
    );
    let towers: Vec<usize> = b.towers().iter().map(|t| t.support).collect();
    assert_eq!(towers, vec![2, 3]);
    assert!(b.towers().iter().all(|t| t.tower.axial_force == n));
    assert_eq!(b.cable_unknowns(), 3);
    assert!(b.is_symmetric());
}

/// `/modes` names its cable unknowns, each mode's `cable_force` has one entry per unknown, and
/// the CSV has a column per unknown named after it (today's bridges).
#[tokio::test]
async fn the_cable_unknowns_are_named_in_json_and_csv() {
    let app = app();
    for (name, want, columns) in [
        (
            "innoshima-hinged-hinged-n",
            json!([{"kind": "segment", "span": 1}, {"kind": "segment", "span": 2},
                   {"kind": "segment", "span": 3}]),
            vec![
                "cable_force_segment1",
                "cable_force_segment2",
                "cable_force_segment3",
            ],
        ),
        (
            "innoshima-hinged-roller",
            json!([{"kind": "cable"}]),
            vec!["cable_force_cable"],
        ),
    ] {
        let a = post_json(&app, "/modes", &example(name)).await;
        assert_eq!(a.status, 200, "{name}: {}", a.text());
        let r = a.json();
        assert_eq!(r["cable_unknowns"], want, "{name}");
        for m in r["modes"].as_array().unwrap() {
            assert_eq!(
                m["cable_force"].as_array().unwrap().len(),
                want.as_array().unwrap().len(),
                "{name}"
            );
        }
        let c = post_json(&app, "/modes?format=csv", &example(name)).await;
        let text = c.text();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(&header[header.len() - columns.len()..], columns.as_slice());
        // The cells are the modes' cable forces, in order.
        let first: Vec<&str> = lines.next().unwrap().split(',').collect();
        let h: Vec<f64> = first[first.len() - columns.len()..]
            .iter()
            .map(|x| x.parse().unwrap())
            .collect();
        let json_h: Vec<f64> = r["modes"][0]["cable_force"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        // The same numbers (serde_json's reading of the JSON may differ in the last bit).
        assert_eq!(h.len(), json_h.len());
        for (a, b) in h.iter().zip(&json_h) {
            assert!(
                (a - b).abs() <= 1e-15 * a.abs().max(b.abs()),
                "{name}: {a} {b}"
            );
        }
    }
    // Without a cable: none, and no cable columns.
    let mut girder = example("innoshima-hinged-roller");
    girder["bridge"].as_object_mut().unwrap().remove("cable");
    let r = post_json(&app, "/modes", &girder).await.json();
    assert_eq!(r["cable_unknowns"], json!([]));
    let c = post_json(&app, "/modes?format=csv", &girder).await.text();
    assert!(!c.lines().next().unwrap().contains("cable_force"), "{c}");
}

/// How many elements of a class an SVG has.
fn count(svg: &str, class: &str) -> usize {
    svg.matches(&format!("class=\"{class}\"")).count()
}

/// The elevation marks what the bridge is (engine-free: drawn from the validated bridge).
#[test]
fn the_elevation_marks_piers_hinges_ends_bearings_backstays_and_unsuspended_spans() {
    let draw = |b: &Bridge| svg::figure_with_elevation("t", Some(&elevation_of(b)), &[], 1);
    // The five-span bridge: two piers (approach spans), two towers, hinges at the towers, no
    // hinge over the piers (continuous), two unsuspended spans without hangers, pinned ends.
    let s = draw(&bridge_of("five-span-with-approaches"));
    assert_eq!(count(&s, "pier"), 2, "{s}");
    assert_eq!(count(&s, "tower"), 2);
    assert_eq!(count(&s, "hinge"), 2);
    assert_eq!(count(&s, "unsuspended"), 2);
    assert_eq!(count(&s, "pinned-end"), 2);
    assert_eq!(count(&s, "clamped-end"), 0);
    assert_eq!(count(&s, "backstay"), 0);
    assert_eq!(count(&s, "cable"), 3);
    assert_eq!(count(&s, "free-cable"), 0);
    let hangers_only_over = |s: &str, b: &Bridge| {
        let e = elevation_of(b);
        let w = 900.0 - 2.0 * 70.0 - 120.0;
        let x0 = 70.0 + 60.0;
        let total = e.supports_x[e.supports_x.len() - 1];
        s.split("class=\"hanger\" x1=\"").skip(1).all(|rest| {
            let x: f64 = rest.split('"').next().unwrap().parse().unwrap();
            let at = (x - x0) / w * total;
            (0..e.suspended.len())
                .any(|i| e.suspended[i] && at > e.supports_x[i] && at < e.supports_x[i + 1])
        })
    };
    let five = bridge_of("five-span-with-approaches");
    assert!(count(&s, "hanger") > 0 && hangers_only_over(&s, &five));
    // One side span unsuspended: a free cable above it, no hangers there.
    let b = bridge_of("three-span-one-side-unsuspended");
    let s = draw(&b);
    assert_eq!(count(&s, "free-cable"), 1);
    assert_eq!(count(&s, "unsuspended"), 1);
    assert!(hangers_only_over(&s, &b));
    // The single span: towers at both girder ends, two backstays with their anchorages.
    let s = draw(&bridge_of("single-span-backstays"));
    assert_eq!(count(&s, "backstay"), 2);
    assert_eq!(count(&s, "anchorage"), 2);
    assert_eq!(count(&s, "tower"), 2);
    // Clamped ends, an elastic bearing and a continuous support on the paper's bridge.
    let mut body = example("innoshima-hinged-roller");
    body["bridge"]["ends"] = json!({"left": "clamped"});
    body["bridge"]["supports"] = json!([{"stiffness": 1.0e5}, {"girder": "continuous"}]);
    let dto: BridgeDto = serde_json::from_value(body["bridge"].clone()).unwrap();
    let s = draw(&Bridge::new((&dto).into()).unwrap());
    assert_eq!(count(&s, "clamped-end"), 1);
    assert_eq!(count(&s, "pinned-end"), 1);
    assert_eq!(count(&s, "elastic-bearing"), 1);
    assert_eq!(count(&s, "hinge"), 1);
    assert_eq!(count(&s, "pier"), 0);
    assert_eq!(count(&s, "unsuspended"), 0);
    // A plain girder: no cable marks, no "unsuspended".
    let mut body = example("innoshima-hinged-roller");
    body["bridge"].as_object_mut().unwrap().remove("cable");
    let dto: BridgeDto = serde_json::from_value(body["bridge"].clone()).unwrap();
    let s = draw(&Bridge::new((&dto).into()).unwrap());
    for c in ["cable", "hanger", "unsuspended", "tower", "backstay"] {
        assert_eq!(count(&s, c), 0, "{c}");
    }
    assert_eq!(count(&s, "pier"), 2);
}

/// The `/modes` SVG carries the elevation above the mode panels (today's bridge).
#[tokio::test]
async fn the_modes_svg_draws_the_elevation() {
    let a = post_json(
        &app(),
        "/modes?format=svg",
        &example("innoshima-hinged-hinged-n"),
    )
    .await;
    assert_eq!(a.status, 200, "{}", a.text());
    let s = a.text();
    assert_eq!(count(&s, "elevation"), 1);
    assert_eq!(count(&s, "tower"), 2);
    assert_eq!(count(&s, "hinge"), 2);
    assert!(count(&s, "hanger") > 10);
}

/// Engine: a new example gives its 24 modes, with one cable force per named unknown, and its
/// CSV and SVG.
async fn gives_modes_with_its_cable_unknowns(name: &str, unknowns: Value) {
    let app = app();
    let a = post_json(&app, "/modes", &example(name)).await;
    assert_eq!(a.status, 200, "{name}: {}", a.text());
    let r = a.json();
    assert_eq!(r["cable_unknowns"], unknowns, "{name}");
    let modes = r["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 24, "{name}");
    for m in modes {
        assert_eq!(
            m["cable_force"].as_array().unwrap().len(),
            unknowns.as_array().unwrap().len(),
            "{name}"
        );
    }
    let c = post_json(&app, "/modes?format=csv", &example(name)).await;
    assert_eq!(c.status, 200, "{name}");
    let s = post_json(&app, "/modes?format=svg", &example(name)).await;
    assert_eq!(s.status, 200, "{name}");
}

/// Engine: the single span with backstays.
#[tokio::test]
async fn single_span_backstays_gives_modes() {
    gives_modes_with_its_cable_unknowns(
        "single-span-backstays",
        json!([{"kind": "backstay", "side": "left"}, {"kind": "segment", "span": 1},
               {"kind": "backstay", "side": "right"}]),
    )
    .await;
}

/// Engine: one side span unsuspended, a free segment above it.
#[tokio::test]
async fn three_span_one_side_unsuspended_gives_modes() {
    gives_modes_with_its_cable_unknowns(
        "three-span-one-side-unsuspended",
        json!([{"kind": "segment", "span": 1}, {"kind": "segment", "span": 2},
               {"kind": "segment", "span": 3}]),
    )
    .await;
}

/// Engine: approach spans on piers, no cable above them.
#[tokio::test]
async fn five_span_with_approaches_gives_modes() {
    gives_modes_with_its_cable_unknowns(
        "five-span-with-approaches",
        json!([{"kind": "segment", "span": 2}, {"kind": "segment", "span": 3},
               {"kind": "segment", "span": 4}]),
    )
    .await;
}

/// A section study rebuilds the bridge with new spans (`Bridge::with_spans`): a free, straight
/// cable segment (sag 0 by default) must survive it (it was refused as a given sag of 0).
#[test]
fn a_free_straight_segment_survives_a_rebuild_with_new_spans() {
    for name in [
        "three-span-one-side-unsuspended",
        "five-span-with-approaches",
        "single-span-backstays",
    ] {
        let b = bridge_of(name);
        let again = b
            .with_spans(b.spans().to_vec())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(again.cable(), b.cable(), "{name}");
        assert_eq!(again.towers(), b.towers(), "{name}");
        assert_eq!(again.supports(), b.supports(), "{name}");
    }
}

/// Engine: a unit force crossing each new example at 20 m/s through `/response`, with the cable
/// force, the tower tops, the support rotations and sections: every tower stands on the support
/// the bridge says, and its force is, at every instant, the cable force on its right minus the
/// one on its left (the cable unknowns in `/modes`' order; a side without cable 0), for the
/// dynamic, modal-static and exact-static histories alike.
#[tokio::test]
async fn moving_loads_on_the_new_examples_give_tower_forces_from_the_cable_either_side() {
    // (example, per tower: its support and the cable unknowns on its left and right)
    type Tower = (usize, Option<usize>, Option<usize>);
    let cases: [(&str, [Tower; 2]); 3] = [
        (
            "single-span-backstays",
            [(0, Some(0), Some(1)), (1, Some(1), Some(2))],
        ),
        (
            "three-span-one-side-unsuspended",
            [(1, Some(0), Some(1)), (2, Some(1), Some(2))],
        ),
        (
            "five-span-with-approaches",
            [(2, Some(0), Some(1)), (3, Some(1), Some(2))],
        ),
    ];
    let app = app();
    for (name, towers) in cases {
        let body = example(name);
        let bridge = body["bridge"].clone();
        let spans = bridge["spans"].as_array().unwrap();
        let main = (0..spans.len())
            .max_by(|&a, &b| {
                spans[a]["length"]
                    .as_f64()
                    .unwrap()
                    .total_cmp(&spans[b]["length"].as_f64().unwrap())
            })
            .unwrap();
        let request = json!({
            "bridge": bridge,
            "max_modes": 24,
            "load": {"force": 1.0, "speed": 20.0},
            "points": [{"span": main + 1, "x": spans[main]["length"].as_f64().unwrap() / 2.0}],
            "cable_force": true,
            "tower_tops": true,
            "support_rotations": true,
            "sections": {"per_span": 3},
        });
        let a = post_json(&app, "/response", &request).await;
        assert_eq!(a.status, 200, "{name}: {}", a.text());
        let r = a.json();
        let cables = r["cable_force"]["spans"].as_array().unwrap();
        assert_eq!(cables.len(), 3, "{name}");
        let tops = r["tower_tops"].as_array().unwrap();
        assert_eq!(tops.len(), 2, "{name}");
        assert_eq!(
            r["support_rotations"].as_array().unwrap().len(),
            spans.len() + 1,
            "{name}"
        );
        assert_eq!(r["sections"].as_array().unwrap().len(), 3 * spans.len());
        for (k, (top, &(support, left, right))) in tops.iter().zip(&towers).enumerate() {
            assert_eq!(top["tower"], k + 1, "{name}");
            assert_eq!(top["support"], support, "{name} tower {}", k + 1);
            for series in ["dynamic", "static", "static_exact"] {
                let h = |u: Option<usize>| -> Vec<f64> {
                    match u {
                        Some(u) => cables[u]["history"][series]
                            .as_array()
                            .unwrap()
                            .iter()
                            .map(|v| v.as_f64().unwrap())
                            .collect(),
                        None => Vec::new(),
                    }
                };
                let (hl, hr) = (h(left), h(right));
                let force: Vec<f64> = top["force"]["history"][series]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let scale = force.iter().fold(1e-30f64, |m, v| m.max(v.abs()));
                for (i, f) in force.iter().enumerate() {
                    let expected =
                        hr.get(i).copied().unwrap_or(0.0) - hl.get(i).copied().unwrap_or(0.0);
                    assert!(
                        (f - expected).abs() <= 1e-12 * scale,
                        "{name} tower {} {series} sample {i}: {f} vs {expected}",
                        k + 1
                    );
                }
            }
        }
    }
}

/// A hinged cable over one span without backstays has no tower with a saddle: `tower_tops` is
/// refused at its field (not an empty answer).
#[tokio::test]
async fn tower_tops_without_any_saddle_tower_is_refused() {
    let mut bridge = example("single-span-backstays")["bridge"].clone();
    bridge["cable"].as_object_mut().unwrap().remove("backstays");
    let request = json!({
        "bridge": bridge,
        "max_modes": 6,
        "load": {"force": 1.0, "speed": 20.0},
        "points": [{"span": 1, "x": 385.0}],
        "tower_tops": true,
    });
    let a = post_json(&app(), "/response", &request).await;
    a.problem(422);
    assert_eq!(
        a.pointers(),
        vec!["/tower_tops".to_string()],
        "{}",
        a.text()
    );
}
