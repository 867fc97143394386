//! A train envelope's cable forces, tower tops and support rotations (issue 10): every value
//! the extreme over the trains and grid speeds, checked against the same crossings computed one
//! by one (the engine's single responses; over HTTP, each train's own speed sweep), the
//! critical train and speed those of the extreme, the statics the extremes over the trains;
//! the answer's shape against the spec; the refusals that remain.

use crate::support::http::{app, example, post_json};
use bridge_dynamics::engine::response::{
    Crossing, Damping, Enveloped, ExtremeValues, Extremes, MeasuringPoint, QuantityCritical,
    Response, ResponseOptions, moving_load_response,
};
use bridge_dynamics::engine::trains::{Envelope, Train, builtin_for, envelope};
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
use bridge_dynamics::model::{Connection, Girder, Theory};
use serde_json::{Value, json};

/// Relative agreement "to rounding" (the same crossing computed twice).
const ROUNDING: f64 = 1e-12;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= ROUNDING * a.abs().max(b.abs()).max(1e-300)
}

/// Every cable-like quantity of a single response, labelled, in a fixed order.
fn rows_of_response(r: &Response) -> Vec<(String, ExtremeValues)> {
    let mut out = Vec::new();
    for (i, c) in r.cable_force.iter().enumerate() {
        out.push((format!("cable {i}"), c.extremes()));
    }
    for t in &r.tower_tops {
        for (q, v) in [
            ("displacement", &t.displacement),
            ("force", &t.force),
            ("base_moment", &t.base_moment),
        ] {
            out.push((format!("tower {} {q}", t.tower), v.extremes()));
        }
    }
    for s in &r.support_rotations {
        for (side, v) in [
            ("left", &s.left),
            ("right", &s.right),
            ("kink", &Some(s.kink.clone())),
        ] {
            if let Some(v) = v {
                out.push((
                    format!("support {} {side} slope", s.support),
                    v.slope.extremes(),
                ));
                out.push((
                    format!("support {} {side} theta", s.support),
                    v.theta.extremes(),
                ));
            }
        }
    }
    out
}

/// The same of an envelope, each with the crossings of its extremes.
fn rows_of_envelope(e: &Envelope) -> Vec<(String, ExtremeValues, QuantityCritical)> {
    fn one<Q: Extremes>(
        label: String,
        q: &Enveloped<Q>,
    ) -> (String, ExtremeValues, QuantityCritical) {
        (label, q.value.extremes(), q.critical)
    }
    let mut out = Vec::new();
    for (i, c) in e.cable_force.iter().enumerate() {
        out.push(one(format!("cable {i}"), c));
    }
    for t in &e.tower_tops {
        for (q, v) in [
            ("displacement", &t.displacement),
            ("force", &t.force),
            ("base_moment", &t.base_moment),
        ] {
            out.push(one(format!("tower {} {q}", t.tower), v));
        }
    }
    for s in &e.support_rotations {
        for (side, v) in [
            ("left", &s.left),
            ("right", &s.right),
            ("kink", &Some(s.kink.clone())),
        ] {
            if let Some(v) = v {
                out.push(one(format!("support {} {side} slope", s.support), &v.slope));
                out.push(one(format!("support {} {side} theta", s.support), &v.theta));
            }
        }
    }
    out
}

/// The paper's bridge in kN (hinged saddles, the towers' axial force), 12 modes, HSLM-A1 and
/// HSLM-A4 at three speeds: the engine's envelope of every cable force, tower-top quantity and
/// support quantity equals the extremes over the single crossings (`moving_load_response`, one
/// per train and speed), with the train and speed of each, the statics the extremes over the
/// trains, the amplification the largest over the crossings.
#[test]
fn envelope_rows_are_the_extremes_of_the_single_crossings() {
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let ms = natural_modes(
        &b,
        th,
        ModeLimit {
            max_modes: Some(12),
            max_omega: None,
        },
    )
    .unwrap()
    .modes;
    let trains: Vec<Train> = ["HSLM-A1", "HSLM-A4"]
        .iter()
        .map(|n| builtin_for(&b, n).unwrap())
        .collect();
    let speeds = [50.0, 62.0, 75.0];
    let pts = [MeasuringPoint { span: 1, x: 385.0 }];
    let opts = ResponseOptions {
        histories: false,
        accelerations: true,
        damping: Damping::Ratio(0.005),
        cable_force: true,
        tower_tops: true,
        support_rotations: true,
        ..Default::default()
    };
    let env = envelope(&b, &th, &ms, &trains, &speeds, &pts, &opts).unwrap();
    assert_eq!(env.cable_force.len(), 3);
    assert_eq!(env.tower_tops.len(), 2);
    assert_eq!(env.support_rotations.len(), 4);
    // The crossings one by one, in the envelope's order (train, then speed).
    let mut singles: Vec<(Crossing, Vec<(String, ExtremeValues)>)> = Vec::new();
    for (t, train) in trains.iter().enumerate() {
        for &v in &speeds {
            let r = moving_load_response(&b, &th, &ms, &train.at(v), &pts, &opts).unwrap();
            singles.push((Crossing { speed: v, train: t }, rows_of_response(&r)));
        }
    }
    let rows = rows_of_envelope(&env);
    assert_eq!(rows.len(), singles[0].1.len());
    assert_eq!(rows.len(), 3 + 2 * 3 + 2 * (2 * 3 + 3 + 1));
    let mut critical_trains = std::collections::HashSet::new();
    for (i, (label, got, crit)) in rows.iter().enumerate() {
        let all: Vec<(Crossing, ExtremeValues)> = singles
            .iter()
            .map(|(c, r)| {
                assert_eq!(&r[i].0, label);
                (*c, r[i].1)
            })
            .collect();
        let best = |key: &dyn Fn(&ExtremeValues) -> Option<f64>| {
            let mut b: Option<(Crossing, f64)> = None;
            for (c, e) in &all {
                if let Some(y) = key(e)
                    && b.is_none_or(|(_, x)| y > x)
                {
                    b = Some((*c, y));
                }
            }
            b
        };
        let (cmax, vmax) = best(&|e| Some(e.max.value)).unwrap();
        let (cmin, vmin) = best(&|e| Some(-e.min.value)).unwrap();
        assert!(
            close(got.max.value, vmax),
            "{label}: max {} vs {vmax}",
            got.max.value
        );
        assert!(
            close(got.min.value, -vmin),
            "{label}: min {} vs {}",
            got.min.value,
            -vmin
        );
        assert_eq!(crit.max, cmax, "{label}: crossing of the max");
        assert_eq!(crit.min, cmin, "{label}: crossing of the min");
        critical_trains.insert(cmax.train);
        // The time and position of the extreme are its crossing's.
        let at = all.iter().find(|(c, _)| *c == cmax).unwrap().1;
        assert!(close(got.max.time, at.max.time) && close(got.max.position, at.max.position));
        for (name, g, want) in [
            (
                "static_max",
                got.static_max.value,
                best(&|e| Some(e.static_max.value)).unwrap().1,
            ),
            (
                "static_min",
                -got.static_min.value,
                best(&|e| Some(-e.static_min.value)).unwrap().1,
            ),
            (
                "static_exact_max",
                got.static_exact_max.value,
                best(&|e| Some(e.static_exact_max.value)).unwrap().1,
            ),
            (
                "static_exact_min",
                -got.static_exact_min.value,
                best(&|e| Some(-e.static_exact_min.value)).unwrap().1,
            ),
        ] {
            assert!(close(g, want), "{label}: {name} {g} vs {want}");
        }
        match best(&|e| e.amplification) {
            Some((c, a)) => {
                assert!(
                    close(got.amplification.unwrap(), a),
                    "{label}: amplification"
                );
                assert_eq!(
                    crit.amplification, c,
                    "{label}: crossing of the amplification"
                );
            }
            None => assert!(got.amplification.is_none(), "{label}"),
        }
        // The statics differ between the two trains: the extreme over them is not just the
        // first train's.
        assert!(got.static_exact_max.value >= all[0].1.static_exact_max.value);
    }
    eprintln!(
        "envelope rows: {} quantities, critical trains of the maxima {critical_trains:?}",
        rows.len()
    );
}

/// A small envelope request: the paper's bridge in kN, 12 modes, HSLM-A1 and HSLM-A4 at 50, 60
/// and 70 m/s, one point.
fn envelope_request() -> Value {
    let mut env = example("innoshima-hslm-envelope");
    let o = env.as_object_mut().unwrap();
    o.remove("max_frequency");
    env["max_modes"] = json!(12);
    env["envelope"]["trains"] = json!(["HSLM-A1", "HSLM-A4"]);
    env["speeds"] = json!({"from": 50.0, "to": 70.0, "step": 10.0});
    env["points"] = json!([{"span": 2, "x": 385.0}]);
    env
}

/// The leaves of an answer's cable forces, tower tops and support rotations: `(label, value)`
/// with `value` each quantity's object, in a fixed order; `root` the object holding them.
fn json_rows(root: &Value) -> Vec<(String, Value)> {
    let mut out = Vec::new();
    if let Some(spans) = root["cable_force"]["spans"].as_array() {
        for (i, c) in spans.iter().enumerate() {
            out.push((format!("cable {i}"), c.clone()));
        }
    }
    for t in root["tower_tops"].as_array().into_iter().flatten() {
        for q in ["displacement", "force", "base_moment"] {
            out.push((format!("tower {} {q}", t["tower"]), t[q].clone()));
        }
    }
    for s in root["support_rotations"].as_array().into_iter().flatten() {
        for side in ["left", "right", "kink"] {
            let Some(v) = s.get(side) else { continue };
            for q in ["slope", "theta"] {
                out.push((format!("support {} {side} {q}", s["support"]), v[q].clone()));
            }
        }
    }
    out
}

/// The same JSON but for numbers, which agree to [`ROUNDING`].
fn same_to_rounding(a: &Value, b: &Value, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(close(x, y), "{at}: {x} vs {y}");
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                same_to_rounding(x, y, &format!("{at}/{i}"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}"
            );
            for (k, v) in x {
                same_to_rounding(v, &y[k], &format!("{at}/{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Over HTTP: the envelope's `cable_force`, `tower_tops` and `support_rotations` equal the
/// extremes over each train's own speed sweep (`POST /sweep` with `load` the train, the same
/// speeds), `critical` names the train and speed of the largest and smallest values and of the
/// largest amplification, the statics are the extremes over the trains; the answer fits the
/// spec, and without the options it has none of them.
#[tokio::test]
async fn the_envelope_answer_holds_the_rows_of_the_trains_sweeps() {
    let app = app();
    let mut body = envelope_request();
    let plain = post_json(&app, "/sweep", &body).await;
    assert_eq!(plain.status, 200, "{}", plain.text());
    let plain = plain.json();
    for k in ["cable_force", "tower_tops", "support_rotations"] {
        assert!(
            plain["envelope"].get(k).is_none() && plain.get(k).is_none(),
            "{k}"
        );
    }
    for k in ["cable_force", "tower_tops", "support_rotations"] {
        body[k] = json!(true);
    }
    let a = post_json(&app, "/sweep", &body).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let j = a.json();
    let all = crate::contract::schemas();
    crate::contract::walk_response(
        &all,
        &json!({"$ref": "#/components/schemas/SweepResult"}),
        &j,
        "",
    );
    // The top level keeps its speed-sweep fields out.
    for k in ["cable_force", "tower_tops", "support_rotations"] {
        assert!(j.get(k).is_none(), "{k} at the top level");
    }
    // The points' envelope is the same with or without the rows, to rounding (with rows the
    // crossings march their whole free window).
    same_to_rounding(
        &j["envelope"]["points"],
        &plain["envelope"]["points"],
        "points",
    );
    let env = &j["envelope"];
    let rows = json_rows(env);
    assert_eq!(rows.len(), 3 + 2 * 3 + 2 * (2 * 3 + 3 + 1));
    let trains = ["HSLM-A1", "HSLM-A4"];
    let mut sweeps = Vec::new();
    for t in trains {
        let mut s = body.clone();
        let o = s.as_object_mut().unwrap();
        o.remove("envelope");
        s["load"] = json!({ "train": t });
        let a = post_json(&app, "/sweep", &s).await;
        assert_eq!(a.status, 200, "{t}: {}", a.text());
        let r = a.json();
        assert_eq!(r["kind"], json!("speed_sweep"));
        sweeps.push(json_rows(&r));
    }
    let speeds = [50.0, 60.0, 70.0];
    for (i, (label, e)) in rows.iter().enumerate() {
        // (train, speed index, value) over every crossing, the first on ties.
        let best = |key: &str, sign: f64| {
            let mut b: Option<(usize, usize, f64)> = None;
            for (t, sw) in sweeps.iter().enumerate() {
                assert_eq!(&sw[i].0, label);
                for (k, y) in sw[i].1[key].as_array().into_iter().flatten().enumerate() {
                    let y = sign * f(y);
                    if b.is_none_or(|(_, _, x)| y > x) {
                        b = Some((t, k, y));
                    }
                }
            }
            b
        };
        let check = |key: &str, sign: f64, crit: &Value| {
            let (t, k, y) = best(key, sign).unwrap();
            let got = sign * f(&e[key]);
            assert!(close(got, y), "{label}: {key} {got} vs {y}");
            assert_eq!(crit["train"], json!(trains[t]), "{label}: {key}'s train");
            assert_eq!(f(&crit["speed"]), speeds[k], "{label}: {key}'s speed");
        };
        check("max", 1.0, &e["critical"]["max"]);
        check("min", -1.0, &e["critical"]["min"]);
        for key in ["max_at", "min_at"] {
            assert!(
                e[key]["time"].is_f64() && e[key]["position"].is_f64(),
                "{label}"
            );
        }
        match best("amplification", 1.0) {
            Some(_) => check("amplification", 1.0, &e["critical"]["amplification"]),
            None => {
                assert!(e.get("amplification").is_none(), "{label}");
                assert!(e["critical"].get("amplification").is_none(), "{label}");
            }
        }
        for (key, sign) in [
            ("static_max", 1.0),
            ("static_min", -1.0),
            ("static_exact_max", 1.0),
            ("static_exact_min", -1.0),
        ] {
            let want = sweeps
                .iter()
                .map(|sw| sign * f(&sw[i].1[key]))
                .fold(f64::NEG_INFINITY, f64::max);
            let got = sign * f(&e[key]);
            assert!(close(got, want), "{label}: {key} {got} vs {want}");
        }
    }
    // The towers' own constants are `/response`'s.
    let t = &env["tower_tops"][0];
    assert!(f(&t["flexibility"]) > 0.0 && f(&t["moment_arm"]) > 0.0);
    assert_eq!(t["tower"], json!(1));
}

/// The refusals that remain on an envelope: tower tops on roller saddles, a cable force or
/// tower tops without a cable (422 at the field); support rotations on a bridge without a
/// cable are answered.
#[tokio::test]
async fn envelope_rows_refusals() {
    let app = app();
    let mut rollers = envelope_request();
    rollers["tower_tops"] = json!(true);
    rollers["bridge"]["cable"]["connection"] = json!("roller");
    let a = post_json(&app, "/sweep", &rollers).await;
    a.problem(422);
    assert_eq!(
        a.pointers(),
        vec!["/tower_tops".to_string()],
        "{}",
        a.text()
    );
    // On rollers the cable force alone is answered: one `H_p`, no `spans`.
    rollers["tower_tops"] = json!(false);
    rollers["cable_force"] = json!(true);
    let a = post_json(&app, "/sweep", &rollers).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let c = &a.json()["envelope"]["cable_force"];
    assert!(c.get("spans").is_none() && c["max"].is_f64(), "{c}");
    let mut nocable = envelope_request();
    nocable["bridge"].as_object_mut().unwrap().remove("cable");
    nocable["bridge"].as_object_mut().unwrap().remove("towers");
    for k in ["cable_force", "tower_tops"] {
        let mut b = nocable.clone();
        b[k] = json!(true);
        let a = post_json(&app, "/sweep", &b).await;
        a.problem(422);
        assert!(a.pointers().contains(&format!("/{k}")), "{k}: {}", a.text());
    }
    let mut b = nocable.clone();
    b["support_rotations"] = json!(true);
    let a = post_json(&app, "/sweep", &b).await;
    assert_eq!(a.status, 200, "{}", a.text());
    assert_eq!(
        a.json()["envelope"]["support_rotations"]
            .as_array()
            .unwrap()
            .len(),
        4
    );
}

/// An envelope's cable forces, tower tops and support rotations enter its work estimate (their
/// rows in every crossing, the refinement's included; the free window no longer cut) and its
/// output-size estimate.
#[test]
fn envelope_rows_are_counted_in_the_estimates() {
    use bridge_dynamics::engine::response::{MovingLoad, envelope_seconds};
    use bridge_dynamics::http::dto::sweep::SweepRequest;
    use bridge_dynamics::http::limits::sweep_values;
    use bridge_dynamics::http::pipeline::Format;
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let ms = natural_modes(
        &b,
        Theory::default(),
        ModeLimit {
            max_modes: Some(12),
            max_omega: None,
        },
    )
    .unwrap()
    .modes;
    let loads: Vec<MovingLoad> = ["HSLM-A1", "HSLM-A4"]
        .iter()
        .map(|n| builtin_for(&b, n).unwrap().at(50.0))
        .collect();
    let speeds = [50.0, 60.0, 70.0];
    let off = ResponseOptions {
        histories: false,
        accelerations: true,
        ..Default::default()
    };
    let on = ResponseOptions {
        cable_force: true,
        tower_tops: true,
        support_rotations: true,
        ..off.clone()
    };
    let without = envelope_seconds(&b, &ms, 1, &loads, &speeds, &off).unwrap();
    let with = envelope_seconds(&b, &ms, 1, &loads, &speeds, &on).unwrap();
    // 3 cable unknowns, 2 towers and 20 support rows next to one point.
    assert!(with > 2.0 * without, "{with} vs {without}");
    let mut body = envelope_request();
    let req: SweepRequest = serde_json::from_value(body.clone()).unwrap();
    let a = sweep_values(&req, 3, Format::Json);
    for k in ["cable_force", "tower_tops", "support_rotations"] {
        body[k] = json!(true);
    }
    let req: SweepRequest = serde_json::from_value(body).unwrap();
    let b = sweep_values(&req, 3, Format::Json);
    // At least the answer's values: per quantity its 6 extremes, 2 occurrences of 2 values
    // each, an amplification and 3 crossings of 2 values each (29 quantities).
    assert!(b >= a + 29 * (6 + 4 + 1 + 6), "{b} vs {a}");
    eprintln!("envelope estimates: work {without:.4} -> {with:.4} core-s, values {a} -> {b}");
}
