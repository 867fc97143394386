//! The HTTP API end to end through the real router (`tower::ServiceExt::oneshot`): every route,
//! the representations (JSON, gzip, CSV, SVG), the error classes and the overload behaviour.
//! Model: every physics figure checked here is Table 3's, i.e. the paper model (Eq. 16).

use crate::support::http::*;
use axum::body::Body;
use axum::http::{Request, StatusCode};
use bridge_dynamics::http::{Config, router};
use serde_json::{Value, json};
use std::time::Duration;

// ---------------------------------------------------------------------------------------------
// Operations and documentation routes
// ---------------------------------------------------------------------------------------------

#[tokio::test]
async fn health_ready_metrics() {
    let app = app();
    let h = get(&app, "/healthz").await;
    assert_eq!(h.status, StatusCode::OK);
    assert_eq!(h.json()["status"], "ok");
    let r = get(&app, "/readyz").await;
    assert_eq!(r.status, StatusCode::OK);
    let _ = get(&app, "/examples").await;
    let m = get(&app, "/metrics").await;
    assert_eq!(m.status, StatusCode::OK);
    assert!(m.content_type().starts_with("text/plain"));
    let t = m.text();
    for name in [
        "bridge_http_requests_total{method=\"GET\",route=\"/healthz\",status=\"200\"} 1",
        "bridge_http_request_duration_seconds_bucket{route=\"/examples\"",
        "bridge_pool_queue_depth 0",
        "bridge_pool_workers",
        "bridge_ready 1",
    ] {
        assert!(t.contains(name), "metrics lack {name}:\n{t}");
    }
}

#[tokio::test]
async fn openapi_json_is_the_committed_file() {
    let app = app();
    let a = get(&app, "/openapi.json").await;
    assert_eq!(a.status, StatusCode::OK);
    assert!(a.content_type().starts_with("application/json"));
    let committed =
        std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json")).unwrap();
    assert!(
        a.body == committed,
        "served spec differs from the committed file"
    );
}

#[tokio::test]
async fn docs_are_served_from_the_binary() {
    let app = app();
    let a = get(&app, "/docs/").await;
    assert_eq!(a.status, StatusCode::OK);
    assert!(a.text().contains("swagger"), "{}", a.text());
    let r = get(&app, "/docs").await;
    assert!(r.status.is_redirection() || r.status == StatusCode::OK);
    // The UI's own assets come from the binary (vendored), and it points at /openapi.json.
    let init = get(&app, "/docs/swagger-initializer.js").await;
    assert_eq!(init.status, StatusCode::OK);
    assert!(init.text().contains("/openapi.json"));
}

#[tokio::test]
async fn examples_list_and_get() {
    let app = app();
    let l = get(&app, "/examples").await;
    assert_eq!(l.status, StatusCode::OK);
    let names: Vec<String> = l.json()["examples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap().to_string())
        .collect();
    for n in [
        "innoshima-hinged-roller",
        "innoshima-hinged-hinged-n0",
        "innoshima-hinged-hinged-n",
        "innoshima-continuous-roller",
        "innoshima-continuous-hinged-n0",
        "innoshima-continuous-hinged-n",
    ] {
        assert!(names.contains(&n.to_string()), "{n} missing");
        let e = get(&app, &format!("/examples/{n}")).await;
        assert_eq!(e.status, StatusCode::OK);
        let body = e.json();
        assert!(body["bridge"]["spans"].as_array().unwrap().len() == 3);
        if n.ends_with("roller") {
            assert!(body["bridge"].get("towers").is_none(), "{n} has towers");
            assert_eq!(body["bridge"]["cable"]["connection"], "roller");
        }
    }
    get(&app, "/examples/nope").await.problem(404);
}

#[tokio::test]
async fn every_example_posts_back_with_200() {
    let app = app();
    let list = get(&app, "/examples").await.json();
    for e in list["examples"].as_array().unwrap() {
        let name = e["name"].as_str().unwrap();
        let route = e["route"].as_str().unwrap();
        if name == "innoshima-hslm-envelope" {
            // 610 crossings with every mode to 30 Hz: too long for a test (see
            // innoshima_hslm_envelope_example_is_the_kn_bridge_and_validates).
            continue;
        }
        let body = get(&app, &format!("/examples/{name}")).await.json();
        let a = post_json(&app, route, &body).await;
        assert_eq!(a.status, StatusCode::OK, "{name}: {}", a.text());
        assert!(a.content_type().starts_with("application/json"));
        assert!(
            no_null_number(&a.json(), ""),
            "{name}: a null where a number belongs"
        );
    }
}

/// No null anywhere except where the contract allows it (`group`).
fn no_null_number(v: &Value, key: &str) -> bool {
    match v {
        Value::Null => key == "group",
        Value::Array(a) => a.iter().all(|x| no_null_number(x, key)),
        Value::Object(o) => o.iter().all(|(k, x)| no_null_number(x, k)),
        _ => true,
    }
}

// ---------------------------------------------------------------------------------------------
// POST /modes
// ---------------------------------------------------------------------------------------------

fn periods(modes: &Value, family: &str) -> Vec<f64> {
    modes["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["symmetry"] == family && m["group"].is_null())
        .map(|m| m["period"].as_f64().unwrap())
        .collect()
}

#[tokio::test]
async fn table3_hinged_span_hinged_connection_n_nonzero() {
    // Table 3, hinged-span girder, hinged connection, N != 0 (paper model, Eq. 16).
    let app = app();
    let body = example("innoshima-hinged-hinged-n");
    let a = post_json(&app, "/modes", &body).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let r = a.json();
    let anti = periods(&r, "antisymmetric");
    let sym = periods(&r, "symmetric");
    for (got, want) in anti.iter().zip([6.8640, 4.0754, 2.6645]) {
        assert!((got - want).abs() <= 1e-4, "antisymmetric {got} vs {want}");
    }
    for (got, want) in sym.iter().zip([6.0295, 4.0422]) {
        assert!((got - want).abs() <= 1e-4, "symmetric {got} vs {want}");
    }
    // The contract's fields.
    let m0 = &r["modes"][0];
    for k in [
        "order",
        "omega",
        "frequency",
        "period",
        "symmetry",
        "family_order",
        "group",
        "cable_force",
        "modal_mass",
    ] {
        assert!(m0.get(k).is_some(), "mode lacks {k}");
    }
    assert_eq!(m0["order"], 1);
    assert_eq!(m0["cable_force"].as_array().unwrap().len(), 3);
    assert!((m0["modal_mass"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    // The side-span double root (1.4514 s) is returned as a group of two.
    let group: Vec<&Value> = r["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| !m["group"].is_null())
        .collect();
    assert!(group.len() >= 2);
    assert!((group[0]["period"].as_f64().unwrap() - 1.4514).abs() < 1e-4);
    assert_eq!(r["normalization"]["kind"], "mass");
    assert!(r["counts"].as_array().unwrap().len() == 2);
    assert!(r["count_method"].as_str().unwrap().len() > 3);
    // Default samples: 11 per span.
    assert_eq!(r["samples"]["x"].as_array().unwrap().len(), 33);
    assert_eq!(m0["shape"]["v"].as_array().unwrap().len(), 33);
    // Ascending and sorted orders.
    let f: Vec<f64> = r["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency"].as_f64().unwrap())
        .collect();
    assert!(f.windows(2).all(|w| w[0] <= w[1]));
}

#[tokio::test]
async fn roller_examples_warn_about_nothing_and_have_one_cable_force() {
    let app = app();
    let r = post_json(&app, "/modes", &example("innoshima-hinged-roller")).await;
    assert_eq!(r.status, StatusCode::OK);
    let r = r.json();
    assert_eq!(r["modes"][0]["cable_force"].as_array().unwrap().len(), 1);
    // With towers given for a roller connection the model warns.
    let mut body = example("innoshima-hinged-roller");
    body["bridge"]["towers"] = example("innoshima-hinged-hinged-n")["bridge"]["towers"].clone();
    let w = post_json(&app, "/modes", &body).await.json();
    assert!(!w["warnings"].as_array().unwrap().is_empty());
}

#[tokio::test]
async fn max_frequency_points_and_max_deflection_normalisation() {
    let app = app();
    let mut body = example("innoshima-hinged-hinged-n");
    body.as_object_mut().unwrap().remove("max_modes");
    body["max_frequency"] = json!(0.3);
    body["normalization"] = json!("max_deflection");
    body["points"] = json!([{"span": 2, "x": 385.0}, {"span": 1, "x": 0.0}]);
    let a = post_json(&app, "/modes", &body).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let r = a.json();
    assert_eq!(r["normalization"]["kind"], "max_deflection");
    assert_eq!(r["samples"]["span"], json!([2, 1]));
    for m in r["modes"].as_array().unwrap() {
        assert!(m["frequency"].as_f64().unwrap() <= 0.3);
        let v = m["shape"]["v"].as_array().unwrap();
        assert!(v[0].as_f64().unwrap().abs() <= 1.0 + 1e-12);
        assert!(v[1].as_f64().unwrap().abs() < 1e-9, "V at an anchorage");
        assert!(m["modal_mass"].as_f64().unwrap() > 0.0);
    }
    // points_per_span = 0: no shapes.
    let mut b2 = example("innoshima-hinged-hinged-n");
    b2["points_per_span"] = json!(0);
    let r2 = post_json(&app, "/modes", &b2).await.json();
    assert!(r2["modes"][0].get("shape").is_none());
}

#[tokio::test]
async fn exact_model_and_bernoulli_euler_run() {
    let app = app();
    let mut body = example("innoshima-continuous-hinged-n");
    body["theory"] = json!({"model": "exact"});
    assert_eq!(
        post_json(&app, "/modes", &body).await.status,
        StatusCode::OK
    );
    body["theory"] = json!({"shear_deformation": false, "rotary_inertia": false});
    let r = post_json(&app, "/modes", &body).await;
    assert_eq!(r.status, StatusCode::OK);
    assert_eq!(r.json()["theory"]["model"], "paper");
}

#[tokio::test]
async fn modes_as_svg_and_csv() {
    let app = app();
    let body = example("innoshima-hinged-hinged-n");
    let s = post_accept(&app, "/modes", "image/svg+xml", &body).await;
    assert_eq!(s.status, StatusCode::OK);
    assert!(s.content_type().starts_with("image/svg+xml"));
    let t = s.text();
    assert!(t.starts_with("<?xml") && t.contains("<svg") && t.trim_end().ends_with("</svg>"));
    assert!(t.contains("<polyline") && !t.contains("NaN"));
    assert!(!t.contains("http://fonts") && !t.contains("@import"));
    let q = post_json(&app, "/modes?format=svg", &body).await;
    assert!(q.content_type().starts_with("image/svg+xml"));
    let c = post_json(&app, "/modes?format=csv", &body).await;
    assert!(c.content_type().starts_with("text/csv"));
    let text = c.text();
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("order,omega_rad_s,frequency_hz,period_s")
    );
    assert!(lines.next().unwrap().starts_with("1,"));
    // Unknown format and unacceptable Accept.
    post_json(&app, "/modes?format=pdf", &body)
        .await
        .problem(400);
    post_accept(&app, "/modes", "application/pdf", &body)
        .await
        .problem(406);
}

#[tokio::test]
async fn gzip_when_asked() {
    let app = app();
    let req = Request::post("/modes")
        .header("content-type", "application/json")
        .header("accept-encoding", "gzip")
        .body(Body::from(
            serde_json::to_vec(&example("innoshima-hinged-hinged-n")).unwrap(),
        ))
        .unwrap();
    let a = send(&app, req).await;
    assert_eq!(a.status, StatusCode::OK);
    assert_eq!(a.headers.get("content-encoding").unwrap(), "gzip");
    assert_eq!(&a.body[..2], &[0x1f, 0x8b]);
}

// ---------------------------------------------------------------------------------------------
// POST /response and /sweep
// ---------------------------------------------------------------------------------------------

#[tokio::test]
async fn response_json_csv_svg() {
    let app = app();
    let body = example("innoshima-response");
    let a = post_json(&app, "/response", &body).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let r = a.json();
    let p = &r["points"][0];
    for k in [
        "span",
        "x",
        "dynamic_max",
        "static_max",
        "amplification",
        "free_max",
        "static_exact_max",
    ] {
        assert!(p[k].is_number(), "point lacks {k}");
    }
    let (d, s, amp) = (
        p["dynamic_max"].as_f64().unwrap(),
        p["static_max"].as_f64().unwrap(),
        p["amplification"].as_f64().unwrap(),
    );
    assert!((amp - 100.0 * (d - s) / s).abs() < 1e-9 * amp.abs().max(1.0));
    assert_eq!(
        r["time"].as_array().unwrap().len(),
        p["history"]["dynamic"].as_array().unwrap().len()
    );
    let c = post_accept(&app, "/response", "text/csv", &body).await;
    assert!(c.content_type().starts_with("text/csv"));
    let text = c.text();
    assert!(
        text.lines()
            .next()
            .unwrap()
            .starts_with("time_s,position,phase,p1_span2_x385_dynamic")
    );
    assert_eq!(
        text.lines().count(),
        r["time"].as_array().unwrap().len() + 1
    );
    let s = post_json(&app, "/response?format=svg", &body).await;
    assert!(s.content_type().starts_with("image/svg+xml"));
    assert!(s.text().contains("stroke-dasharray"), "no static line");
}

#[tokio::test]
async fn response_options_and_train() {
    let app = app();
    let mut body = example("innoshima-response");
    body["damping"] = json!({"ratio": 0.01});
    body["moments"] = json!(true);
    body["accelerations"] = json!(true);
    body["histories"] = json!(false);
    body["load"] = json!({"axles": [{"offset": 0.0, "force": 1.0}, {"offset": 10.0, "force": 1.0}], "speed": 30.0});
    let a = post_json(&app, "/response", &body).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let r = a.json();
    assert!(r["points"][0]["moment"]["max"]["value"].is_number());
    assert!(r["points"][0]["acceleration"]["peak"].is_number());
    assert!(r["points"][0].get("history").is_none());
    // A built-in train needs a bridge that states its units.
    body["load"] = json!({"train": "HSLM-A1", "speed": 50.0});
    let p = post_json(&app, "/response", &body).await;
    p.problem(422);
    assert!(
        p.pointers().contains(&"/bridge/force_unit".to_string()),
        "{}",
        p.text()
    );
    body["bridge"]["force_unit"] = json!("tf");
    let ok = post_json(&app, "/response", &body).await;
    assert_eq!(ok.status, StatusCode::OK, "{}", ok.text());
}

/// Every bending moment the service returns is sagging positive, `M = -E I Theta'` (issue 10,
/// item 2): where a mode shape's deflection (positive downward) peaks inside the main span, its
/// moment has the deflection's sign (the girder curves away from the load, `Theta' ~ V''` of
/// the other sign), and the static moment at the main span's middle under a force crossing it
/// is positive, at the largest sagging moment of the crossing.
#[tokio::test]
async fn moments_are_sagging_positive() {
    let app = app();
    let mut body = example("innoshima-hinged-hinged-n");
    body["max_modes"] = json!(12);
    let xs: Vec<f64> = (1..40).map(|k| 770.0 * k as f64 / 40.0).collect();
    body["points"] = Value::Array(xs.iter().map(|&x| json!({"span": 2, "x": x})).collect());
    let r = post_json(&app, "/modes", &body).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text());
    // Per mode: its largest main-span deflection, and the moment there.
    let peaks: Vec<(f64, f64, f64)> = r.json()["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let v: Vec<f64> = serde_json::from_value(m["shape"]["v"].clone()).unwrap();
            let mo: Vec<f64> = serde_json::from_value(m["shape"]["moment"].clone()).unwrap();
            let k = (0..v.len())
                .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
                .unwrap();
            (v[k], mo[k], xs[k])
        })
        .collect();
    let largest = peaks.iter().fold(0.0f64, |a, p| a.max(p.0.abs()));
    let mut checked = 0;
    // The modes that move the main span (a side-span mode barely does).
    for (i, &(v, m, x)) in peaks.iter().enumerate() {
        if v.abs() > 0.05 * largest {
            assert!(v * m > 0.0, "mode {}: V {v} and M {m} at x = {x}", i + 1);
            checked += 1;
        }
    }
    assert!(checked >= 6, "{checked} modes checked");
    let mut body = example("innoshima-response");
    body["moments"] = json!(true);
    body["histories"] = json!(false);
    body["points"] = json!([{"span": 2, "x": 385.0}]);
    let r = post_json(&app, "/response", &body).await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text());
    let m = &r.json()["points"][0]["moment"];
    let (st, max, min) = (
        m["static_extreme"].as_f64().unwrap(),
        m["max"]["value"].as_f64().unwrap(),
        m["min"]["value"].as_f64().unwrap(),
    );
    assert!(
        st > 0.0 && max > 0.0 && max > min.abs(),
        "static {st}, max {max}, min {min}"
    );
}

#[tokio::test]
async fn sweep_alpha_speeds_and_study() {
    let app = app();
    let body = example("innoshima-sweep-alpha");
    let a = post_json(&app, "/sweep", &body).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let r = a.json();
    let p = &r["points"][0];
    assert_eq!(p["alpha"].as_array().unwrap().len(), 161);
    assert_eq!(p["amplification"][0], 0.0);
    assert!(r["alpha_definition"].as_str().unwrap().contains("alpha"));
    let c = post_json(&app, "/sweep?format=csv", &body).await;
    assert_eq!(c.text().lines().count(), 162);
    let s = post_accept(&app, "/sweep", "image/svg+xml", &body).await;
    assert!(s.text().contains("delta"));
    let mut sp = example("innoshima-sweep-alpha");
    sp.as_object_mut().unwrap().remove("alpha");
    sp["speeds"] = json!({"from": 10.0, "to": 50.0, "step": 10.0});
    let a = post_json(&app, "/sweep", &sp).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    assert_eq!(
        a.json()["points"][0]["speed"],
        json!([10.0, 20.0, 30.0, 40.0, 50.0])
    );
    let st = post_json(&app, "/sweep", &example("innoshima-section-study")).await;
    assert_eq!(st.status, StatusCode::OK, "{}", st.text());
    let curves = st.json()["study"]["curves"].as_array().unwrap().clone();
    assert_eq!(curves.len(), 10);
    let csv = post_json(
        &app,
        "/sweep?format=csv",
        &example("innoshima-section-study"),
    )
    .await;
    assert!(csv.text().starts_with("r,"));
}

/// The HSLM envelope through `/sweep`: the service's critical values equal the engine's
/// `trains::envelope` on the same bridge and grid (an independent path: the library called
/// directly), the refined values are at least the grid's, the tables have trains x speeds, and
/// the limit check agrees with the refined acceleration. CSV and SVG render; bad trains, a
/// missing force unit and `load` with `envelope` are 422s naming the field.
#[tokio::test]
async fn sweep_envelope_over_hslm_trains() {
    use bridge_dynamics::engine::trains::Distribution;
    let app = app();
    let body = example("railway-span-hslm-envelope");
    let a = post_json(&app, "/sweep", &body).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let r = a.json();
    let e = &r["envelope"];
    assert_eq!(e["trains"].as_array().unwrap().len(), 10);
    let speeds = e["speeds"].as_array().unwrap().len();
    assert_eq!(speeds, 31);
    let p = &e["points"][0];
    assert_eq!(p["deflection_table"].as_array().unwrap().len(), 10);
    assert_eq!(p["deflection_table"][0].as_array().unwrap().len(), speeds);
    for k in ["deflection", "amplification", "acceleration"] {
        let c = &p[k];
        assert!(
            c["value"].as_f64().unwrap() >= c["grid_value"].as_f64().unwrap(),
            "{k}"
        );
        let (lo, hi) = (
            c["bracket"][0].as_f64().unwrap(),
            c["bracket"][1].as_f64().unwrap(),
        );
        let v = c["speed"].as_f64().unwrap();
        assert!(lo <= v && v <= hi, "{k}: {v} outside [{lo}, {hi}]");
    }
    let acc = p["acceleration"]["value"].as_f64().unwrap();
    assert_eq!(p["acceleration_exceeds_limit"], json!(acc > 3.5));
    // The same envelope computed by the library.
    let lib = railway_envelope_by_library(&body, Distribution::default());
    let lp = &lib.points[0];
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    assert!(close(
        p["deflection"]["value"].as_f64().unwrap(),
        lp.critical_deflection.value
    ));
    assert!(close(
        p["deflection"]["speed"].as_f64().unwrap(),
        lp.critical_deflection.speed
    ));
    assert_eq!(
        p["deflection"]["train"],
        json!(lp.critical_deflection.train)
    );
    assert!(close(acc, lp.critical_acceleration.value));
    assert!(close(
        p["deflection"]["grid_value"].as_f64().unwrap(),
        lp.max_deflection
    ));
    // Representations.
    let c = post_json(&app, "/sweep?format=csv", &body).await;
    assert_eq!(c.status, StatusCode::OK);
    assert_eq!(c.text().lines().count(), 1 + 10 * speeds);
    let s = post_accept(&app, "/sweep", "image/svg+xml", &body).await;
    assert!(s.text().contains("envelope over trains"));
    // Errors.
    let mut b = body.clone();
    b["envelope"]["trains"] = json!(["HSLM-A11", "HSLM-A2", "HSLM-A2"]);
    let p = post_json(&app, "/sweep", &b).await;
    p.problem(422);
    let ptrs = p.pointers();
    assert!(ptrs.contains(&"/envelope/trains/0".to_string()), "{ptrs:?}");
    assert!(ptrs.contains(&"/envelope/trains/2".to_string()), "{ptrs:?}");
    let mut b = body.clone();
    b["bridge"].as_object_mut().unwrap().remove("force_unit");
    let p = post_json(&app, "/sweep", &b).await;
    p.problem(422);
    assert!(p.pointers().contains(&"/bridge/force_unit".to_string()));
    let mut b = body.clone();
    b["load"] = json!({"force": 1.0});
    post_json(&app, "/sweep", &b).await.problem(422);
    let mut b = body.clone();
    b["envelope"] =
        json!({"custom_trains": [{"name": "HSLM-A1", "axles": [{"offset": -1.0, "force": 1.0}]}]});
    let p = post_json(&app, "/sweep", &b).await;
    p.problem(422);
    let ptrs = p.pointers();
    assert!(
        ptrs.contains(&"/envelope/custom_trains/0/name".to_string()),
        "{ptrs:?}"
    );
    assert!(
        ptrs.iter()
            .any(|x| x.starts_with("/envelope/custom_trains/0/axles/0/offset")),
        "{ptrs:?}"
    );
}

/// Custom trains of an envelope are named uniquely: a second train of a name already taken is
/// a 422 at its `name` (the first keeps its own), since JSON Schema's `uniqueItems` compares
/// whole trains, not their names.
#[tokio::test]
async fn custom_train_names_are_unique() {
    let app = app();
    let mut body = example("railway-span-hslm-envelope");
    let axles = json!([{"offset": 0.0, "force": 100.0}, {"offset": 3.0, "force": 100.0}]);
    let other = json!([{"offset": 0.0, "force": 50.0}]);
    body["envelope"] = json!({"custom_trains": [
        {"name": "my train", "axles": axles},
        {"name": "other", "axles": other},
        {"name": "my train", "axles": other},
    ]});
    let p = post_json(&app, "/sweep", &body).await;
    p.problem(422);
    assert_eq!(
        p.pointers(),
        vec!["/envelope/custom_trains/2/name".to_string()],
        "{}",
        p.text()
    );
    assert!(
        p.text()
            .contains("`my train` is already a train of this envelope"),
        "{}",
        p.text()
    );
    // The same name as a built-in train that the envelope runs.
    body["envelope"] = json!({"trains": ["HSLM-A1"], "custom_trains": [
        {"name": "HSLM-A1", "axles": axles},
    ]});
    let p = post_json(&app, "/sweep", &body).await;
    p.problem(422);
    assert_eq!(
        p.pointers(),
        vec!["/envelope/custom_trains/0/name".to_string()],
        "{}",
        p.text()
    );
}

#[tokio::test]
async fn sweep_errors() {
    let app = app();
    let mut body = example("innoshima-sweep-alpha");
    body["alpha"] = json!({"from": 0.0, "to": 0.4, "step": 0.0});
    let p = post_json(&app, "/sweep", &body).await;
    p.problem(422);
    assert!(
        p.pointers().contains(&"/alpha/step".to_string()),
        "{}",
        p.text()
    );
    body["alpha"] = json!({"from": 0.0, "to": 1000.0, "step": 1e-6});
    let p = post_json(&app, "/sweep", &body).await;
    p.problem(422);
    assert!(p.pointers().contains(&"/alpha/step".to_string()));
    body["speeds"] = json!({"from": 1.0, "to": 2.0, "step": 1.0});
    let p = post_json(&app, "/sweep", &body).await;
    p.problem(422);
    let mut b = example("innoshima-sweep-alpha");
    b["load"]["speed"] = json!(10.0);
    let p = post_json(&app, "/sweep", &b).await;
    p.problem(422);
    assert!(p.pointers().contains(&"/load/speed".to_string()));
    let mut b = example("innoshima-sweep-alpha");
    b["alpha"] = json!({"from": 0.5, "to": 0.1, "step": 0.1});
    post_json(&app, "/sweep", &b).await.problem(422);
    let mut b = example("innoshima-sweep-alpha");
    b["speeds"] = json!({"from": 0.0, "to": 10.0, "step": 1.0});
    b.as_object_mut().unwrap().remove("alpha");
    let p = post_json(&app, "/sweep", &b).await;
    p.problem(422);
    assert!(p.pointers().contains(&"/speeds/from".to_string()));
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

#[tokio::test]
async fn not_found_and_method_not_allowed_are_problems() {
    let app = app();
    get(&app, "/nope").await.problem(404);
    get(&app, "/modes").await.problem(405);
    send(
        &app,
        Request::delete("/healthz").body(Body::empty()).unwrap(),
    )
    .await
    .problem(405);
}

#[tokio::test]
async fn malformed_json_wrong_content_type_and_too_large() {
    let app = app();
    post_raw(
        &app,
        "/modes",
        "application/json",
        b"{\"bridge\": ".to_vec(),
    )
    .await
    .problem(400);
    post_raw(&app, "/modes", "application/json", b"".to_vec())
        .await
        .problem(400);
    post_raw(&app, "/modes", "text/plain", b"{}".to_vec())
        .await
        .problem(415);
    send(
        &app,
        Request::post("/modes").body(Body::from("{}")).unwrap(),
    )
    .await
    .problem(415);
    // Over the default 1 MiB limit.
    let big = format!("{{\"pad\": \"{}\"}}", "x".repeat(1 << 21));
    let p = post_raw(&app, "/modes", "application/json", big.into_bytes())
        .await
        .problem(413);
    assert!(p["detail"].as_str().unwrap().contains("1048576"), "{p}");
    // A small configured limit.
    let small = router(state(Config {
        body_limit: 1000,
        ..Config::default()
    }));
    post_json(&small, "/modes", &example("innoshima-hinged-hinged-n"))
        .await
        .problem(413);
}

#[tokio::test]
async fn validation_lists_every_offending_field() {
    let app = app();
    let mut body = example("innoshima-hinged-hinged-n");
    body["bridge"]["spans"][0]["length"] = json!(-250.0);
    body["bridge"]["spans"][1]["dead_load"] = json!("heavy");
    body["bridge"]["spans"][2]
        .as_object_mut()
        .unwrap()
        .remove("area");
    body["bridge"]["cable"]["colour"] = json!("red");
    body["theory"]["model"] = json!("fancy");
    body["max_modes"] = json!(0);
    let p = post_json(&app, "/modes", &body).await;
    p.problem(422);
    let ptrs = p.pointers();
    for want in [
        "/bridge/spans/0/length",
        "/bridge/spans/1/dead_load",
        "/bridge/spans/2/area",
        "/bridge/cable/colour",
        "/theory/model",
        "/max_modes",
    ] {
        assert!(
            ptrs.contains(&want.to_string()),
            "{want} missing from {ptrs:?}"
        );
    }
}

#[tokio::test]
async fn engine_and_cost_limits_are_422_naming_the_limit() {
    let app = app();
    let mut body = example("innoshima-hinged-hinged-n");
    body["max_modes"] = json!(100_000);
    let p = post_json(&app, "/modes", &body).await;
    p.problem(422);
    assert!(p.text().contains("2000"));
    let mut body = example("innoshima-hinged-hinged-n");
    body.as_object_mut().unwrap().remove("max_modes");
    body["max_frequency"] = json!(1e9);
    let p = post_json(&app, "/modes", &body).await.problem(422);
    assert_eq!(p["limit"], 2000.0);
    assert!(p["value"].as_f64().unwrap() > 2000.0);
    // Neither limit.
    let mut body = example("innoshima-hinged-hinged-n");
    body.as_object_mut().unwrap().remove("max_modes");
    post_json(&app, "/modes", &body).await.problem(422);
    // Too many shape values.
    let mut body = example("innoshima-hinged-hinged-n");
    body["max_modes"] = json!(2000);
    body["points_per_span"] = json!(1001);
    let p = post_json(&app, "/modes", &body).await.problem(422);
    assert!(p["detail"].as_str().unwrap().contains("shape values"));
    // Moving-load cost: 500 modes x 2001 speeds is over the work limit.
    let mut body = example("innoshima-sweep-alpha");
    body["max_modes"] = json!(500);
    body["alpha"] = json!({"from": 0.0, "to": 0.4, "step": 0.0002});
    let p = post_json(&app, "/sweep", &body).await;
    let p = p.problem(422);
    assert!(p["limit"].as_f64().unwrap() > 0.0, "{p}");
    assert!(p["value"].as_f64().unwrap() > p["limit"].as_f64().unwrap());
    // The estimate is in core-seconds, named in the problem.
    assert!(
        p["detail"].as_str().unwrap().contains("core-seconds"),
        "{p}"
    );
}

// ---------------------------------------------------------------------------------------------
// Overload and deadlines
// ---------------------------------------------------------------------------------------------

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn saturated_pool_sheds_with_503_and_retry_after() {
    let st = state(Config {
        workers: 1,
        queue: 0,
        ..Config::default()
    });
    let app = router(st.clone());
    let (tx, rx) = std::sync::mpsc::channel::<()>();
    let st2 = st.clone();
    let blocker = tokio::spawn(async move {
        st2.jobs
            .run("/test", move || {
                let _ = rx.recv_timeout(Duration::from_secs(20));
                Ok(())
            })
            .await
    });
    for _ in 0..2000 {
        if st.jobs.running() == 1 {
            break;
        }
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    assert_eq!(st.jobs.running(), 1);
    let a = post_json(&app, "/modes", &example("innoshima-hinged-hinged-n")).await;
    a.problem(503);
    assert!(a.headers.get("retry-after").is_some());
    // Liveness and metrics still answer; readiness says saturated.
    assert_eq!(get(&app, "/healthz").await.status, StatusCode::OK);
    get(&app, "/readyz").await.problem(503);
    let m = get(&app, "/metrics").await.text();
    assert!(
        m.contains("bridge_shed_requests_total{route=\"/modes\"} 1"),
        "{m}"
    );
    assert!(m.contains("bridge_pool_running 1"));
    tx.send(()).unwrap();
    blocker.await.unwrap().unwrap();
    let ok = post_json(&app, "/modes", &example("innoshima-hinged-hinged-n")).await;
    assert_eq!(ok.status, StatusCode::OK);
    assert_eq!(get(&app, "/readyz").await.status, StatusCode::OK);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn queued_jobs_wait_and_a_job_past_its_deadline_is_504() {
    let st = state(Config {
        workers: 1,
        queue: 1,
        deadline: Duration::from_millis(300),
        ..Config::default()
    });
    let app = router(st.clone());
    let (tx, rx) = std::sync::mpsc::channel::<()>();
    let st2 = st.clone();
    let slow = tokio::spawn(async move {
        st2.jobs
            .run("/test", move || {
                let _ = rx.recv_timeout(Duration::from_secs(20));
                Ok(())
            })
            .await
    });
    // The slow job itself passes its deadline: 504 problem (and it keeps its worker).
    let r = slow.await.unwrap();
    let p = r.unwrap_err();
    assert_eq!(p.status, StatusCode::GATEWAY_TIMEOUT);
    // Queued behind the still-running job, a request waits, then passes its deadline too.
    let a = post_json(&app, "/modes", &example("innoshima-hinged-hinged-n")).await;
    a.problem(504);
    tx.send(()).unwrap();
    for _ in 0..2000 {
        if st.jobs.running() == 0 {
            break;
        }
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let ok = post_json(&app, "/modes", &example("innoshima-hinged-hinged-n")).await;
    assert_eq!(ok.status, StatusCode::OK, "{}", ok.text());
}

#[tokio::test]
async fn shutting_down_refuses_new_jobs() {
    let st = state(Config::default());
    let app = router(st.clone());
    st.jobs.begin_shutdown();
    get(&app, "/readyz").await.problem(503);
    let a = post_json(&app, "/modes", &example("innoshima-hinged-hinged-n")).await;
    a.problem(503);
    assert_eq!(get(&app, "/healthz").await.status, StatusCode::OK);
}

#[tokio::test]
async fn serves_on_a_random_port_and_shuts_down_gracefully() {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let st = state(Config::default());
    let server = tokio::spawn(bridge_dynamics::http::server::serve(
        listener,
        st,
        async move {
            let _ = rx.await;
        },
    ));
    let mut stream = tokio::net::TcpStream::connect(addr).await.unwrap();
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    stream
        .write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n")
        .await
        .unwrap();
    let mut buf = Vec::new();
    stream.read_to_end(&mut buf).await.unwrap();
    let text = String::from_utf8_lossy(&buf);
    assert!(text.starts_with("HTTP/1.1 200"), "{text}");
    tx.send(()).unwrap();
    server.await.unwrap().unwrap();
}

// ---------------------------------------------------------------------------------------------
// The mode cut-off: max_frequency as a number or "en1990" (EN 1990 A2.4.4.2.1(4)P)
// ---------------------------------------------------------------------------------------------

/// A 10 m simply supported Bernoulli-Euler span in kN and m (the railway example shortened):
/// f_j = j^2 f1, f1 = 12.9 Hz, so f3 = 116 Hz is above 30 Hz and 1.5 f1.
fn short_span() -> Value {
    let mut b = example("railway-span-hslm-envelope");
    b["bridge"]["spans"][0]["length"] = json!(10.0);
    json!({"bridge": b["bridge"], "theory": b["theory"]})
}

fn with(base: &Value, extra: Value) -> Value {
    let mut out = base.clone();
    for (k, v) in extra.as_object().unwrap() {
        out[k] = v.clone();
    }
    out
}

#[tokio::test]
async fn max_frequency_en1990_on_every_route() {
    let app = app();
    let span = short_span();
    // /modes: the cut-off follows f3 on a short stiff span, and f3 is its own third mode.
    let m = post_json(
        &app,
        "/modes",
        &with(&span, json!({"max_frequency": "en1990"})),
    )
    .await;
    assert_eq!(m.status, StatusCode::OK, "{}", m.text());
    let m = m.json();
    let freqs: Vec<f64> = m["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["frequency"].as_f64().unwrap())
        .collect();
    let c = &m["mode_cutoff"];
    assert_eq!(c["rule"], "en1990", "{c}");
    assert_eq!(freqs.len(), 3, "{freqs:?}");
    assert_eq!(c["modes"], 3);
    assert!((c["f1"].as_f64().unwrap() - freqs[0]).abs() <= 1e-9 * freqs[0]);
    assert!((c["f3"].as_f64().unwrap() - freqs[2]).abs() <= 1e-9 * freqs[2]);
    assert!(freqs[2] > 30.0 && freqs[2] > 1.5 * freqs[0]);
    assert_eq!(c["frequency"], c["f3"]);
    // /response and /sweep (a speed sweep and an envelope) report the same cut-off.
    let points = json!([{"span": 1, "x": 5.0}]);
    let r = post_json(
        &app,
        "/response",
        &with(
            &span,
            json!({"max_frequency": "en1990", "points": points, "load": {"force": 1.0, "speed": 30.0}, "histories": false}),
        ),
    )
    .await;
    assert_eq!(r.status, StatusCode::OK, "{}", r.text());
    assert_eq!(r.json()["mode_cutoff"], *c);
    assert_eq!(r.json()["modes_used"], 3);
    let speeds = json!({"from": 20.0, "to": 40.0, "step": 10.0});
    let s = post_json(
        &app,
        "/sweep",
        &with(
            &span,
            json!({"max_frequency": "en1990", "points": points, "load": {"force": 1.0}, "speeds": speeds}),
        ),
    )
    .await;
    assert_eq!(s.status, StatusCode::OK, "{}", s.text());
    assert_eq!(s.json()["mode_cutoff"], *c);
    let e = post_json(
        &app,
        "/sweep",
        &with(
            &span,
            json!({"max_frequency": "en1990", "points": points,
                   "speeds": {"from": 90.0, "to": 100.0, "step": 10.0},
                   "envelope": {"trains": ["HSLM-A1"]}}),
        ),
    )
    .await;
    assert_eq!(e.status, StatusCode::OK, "{}", e.text());
    assert_eq!(e.json()["mode_cutoff"], *c);
    // A number is a frequency as before; the count, given or the default 12, is the rule
    // when it is reached first.
    let n = post_json(&app, "/modes", &with(&span, json!({"max_frequency": 60.0}))).await;
    assert_eq!(
        n.json()["mode_cutoff"],
        json!({"rule": "max_frequency", "frequency": 60.0, "modes": 2})
    );
    let k = post_json(
        &app,
        "/modes",
        &with(&span, json!({"max_frequency": "en1990", "max_modes": 2})),
    )
    .await
    .json();
    assert_eq!(k["mode_cutoff"]["rule"], "max_modes");
    assert_eq!(k["mode_cutoff"]["modes"], 2);
    assert_eq!(k["mode_cutoff"]["frequency"], k["modes"][1]["frequency"]);
    let d = post_json(&app, "/response", &example("innoshima-response"))
        .await
        .json();
    assert_eq!(d["mode_cutoff"]["rule"], "max_modes");
    assert_eq!(d["mode_cutoff"]["modes"], 12);
    // The section study has no modes to cut.
    let st = post_json(&app, "/sweep", &example("innoshima-section-study"))
        .await
        .json();
    assert!(st.get("mode_cutoff").is_none());
}

#[tokio::test]
async fn max_frequency_en1990_of_the_innoshima_bridge_is_30_hz() {
    let app = app();
    let mut body = example("innoshima-hinged-hinged-n");
    body.as_object_mut().unwrap().remove("max_modes");
    body["max_frequency"] = json!("en1990");
    body["points_per_span"] = json!(0);
    let a = post_json(&app, "/modes", &body).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let m = a.json();
    let c = &m["mode_cutoff"];
    assert_eq!(c["rule"], "en1990");
    assert_eq!(c["frequency"], 30.0);
    // T1 = 6.8640 s (Table 3).
    assert!(
        (c["f1"].as_f64().unwrap() - 1.0 / 6.864).abs() < 1e-3,
        "{c}"
    );
    let modes = m["modes"].as_array().unwrap();
    assert_eq!(c["modes"].as_u64().unwrap() as usize, modes.len());
    assert!(modes.len() > 200, "{} modes below 30 Hz", modes.len());
    assert!(
        modes
            .iter()
            .all(|x| x["frequency"].as_f64().unwrap() <= 30.0)
    );
    // The double root at 1.4514 s lies above f3; f3 is the third entry, group members counted.
    let f3 = modes[2]["frequency"].as_f64().unwrap();
    assert!((c["f3"].as_f64().unwrap() - f3).abs() <= 1e-9 * f3, "{c}");
}

#[tokio::test]
async fn max_frequency_must_be_a_positive_number_or_en1990() {
    let app = app();
    let cases = [
        ("/modes", example("innoshima-hinged-hinged-n")),
        ("/response", example("innoshima-response")),
        ("/sweep", example("innoshima-sweep-alpha")),
    ];
    for (route, body) in cases {
        for (bad, says) in [
            (json!("en1991"), "en1990"),
            (json!(-1.0), "> 0"),
            (json!(true), "number"),
        ] {
            let mut b = body.clone();
            b["max_frequency"] = bad.clone();
            let a = post_json(&app, route, &b).await;
            let p = a.problem(422);
            assert_eq!(
                a.pointers(),
                vec!["/max_frequency".to_string()],
                "{route} {bad}: {p}"
            );
            assert!(
                p["errors"][0]["detail"].as_str().unwrap().contains(says),
                "{route} {bad}: {p}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The example innoshima-hslm-envelope
// ---------------------------------------------------------------------------------------------

/// The example's bridge is `examples::innoshima_kn` (same frequencies to rounding), its request
/// is what the issue describes, and it validates: with a zero work limit the server computes its
/// modes and work estimate and refuses it as over the limit, not as invalid. (The envelope
/// itself, 610 crossings with every mode to 30 Hz, is not run here.)
#[tokio::test]
async fn innoshima_hslm_envelope_example_is_the_kn_bridge_and_validates() {
    use bridge_dynamics::engine::{ModeLimit, natural_modes};
    use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
    use bridge_dynamics::http::dto::bridge::BridgeDto;
    use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};
    let body = example("innoshima-hslm-envelope");
    let dto: BridgeDto = serde_json::from_value(body["bridge"].clone()).unwrap();
    let bridge = Bridge::new((&dto).into()).unwrap();
    assert_eq!(body["bridge"]["force_unit"], "kN");
    let reference = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let limit = ModeLimit {
        max_modes: Some(40),
        max_omega: None,
    };
    let ours = natural_modes(&bridge, Theory::default(), limit)
        .unwrap()
        .modes;
    let theirs = natural_modes(&reference, Theory::default(), limit)
        .unwrap()
        .modes;
    assert_eq!(ours.len(), theirs.len());
    for (a, b) in ours.iter().zip(&theirs) {
        assert!(
            (a.omega - b.omega).abs() <= 1e-12 * b.omega,
            "{} vs {}",
            a.omega,
            b.omega
        );
    }
    // The tonne-force example has the same frequencies (every force and modulus x 9.81).
    assert!(
        (ours[0].period() - 6.864).abs() < 1e-3,
        "{}",
        ours[0].period()
    );
    // The request.
    assert_eq!(body["max_frequency"], "en1990");
    assert_eq!(
        body["speeds"],
        json!({"from": 40.0, "to": 100.0, "step": 1.0})
    );
    assert_eq!(body["envelope"]["trains"].as_array().unwrap().len(), 10);
    assert_eq!(body["envelope"]["acceleration_limit"], 3.5);
    assert_eq!(body["damping"]["en1991"]["bridge_type"], "steel_composite");
    let xs: Vec<(u64, f64)> = body["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["span"].as_u64().unwrap(), p["x"].as_f64().unwrap()))
        .collect();
    let mut want: Vec<(u64, f64)> = (1..8).map(|k| (2, 770.0 * k as f64 / 8.0)).collect();
    want.extend([(1, 125.0), (3, 125.0)]);
    assert_eq!(xs, want);
    // It validates; its modes (EN 1990: 30 Hz) and its work are computed, then the limit (1
    // core-second: above its mode solve's estimate, some 0.03, far below its 54).
    let app = router(state(Config {
        work_limit: Some(1.0),
        ..Config::default()
    }));
    let a = post_json(&app, "/sweep", &body).await;
    let p = a.problem(422);
    assert!(
        p["type"].as_str().unwrap().ends_with("limit-exceeded") && p.get("errors").is_none(),
        "{p}"
    );
    // Its cut-off: every mode to 30 Hz of the kN bridge.
    let mut modes = json!({"bridge": body["bridge"], "theory": body["theory"],
                           "max_frequency": "en1990", "points_per_span": 0});
    let m = post_json(&app, "/modes", &modes).await.json();
    assert_eq!(m["mode_cutoff"]["frequency"], 30.0);
    let n = m["mode_cutoff"]["modes"].as_u64().unwrap();
    assert!((250..=290).contains(&n), "{n} modes to 30 Hz");
    modes["max_frequency"] = json!(30.0);
    let same = post_json(&app, "/modes", &modes).await.json();
    assert_eq!(same["mode_cutoff"]["modes"], n);
}

// ---------------------------------------------------------------------------------------------
// NDJSON progress streams and cancellation
// ---------------------------------------------------------------------------------------------

/// Reads a whole NDJSON response: status, content type, lines.
async fn read_stream(resp: axum::response::Response) -> (StatusCode, String, Vec<Value>) {
    use http_body_util::BodyExt;
    let status = resp.status();
    let ct = resp
        .headers()
        .get("content-type")
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_string();
    let body = resp.into_body().collect().await.unwrap().to_bytes();
    (status, ct, ndjson_lines(&body))
}

/// Checks the progress lines of a stream (all but the last): counters that never go back.
fn check_progress(lines: &[Value]) {
    assert!(!lines.is_empty(), "no progress line");
    let (mut done, mut elapsed) = (0, 0.0);
    for l in lines {
        let p = &l["progress"];
        assert_eq!(p["unit"], "crossings", "{l}");
        let (d, t) = (p["done"].as_u64().unwrap(), p["total"].as_u64().unwrap());
        let e = p["elapsed_s"].as_f64().unwrap();
        assert!(d <= t && d >= done && e >= elapsed, "{l}");
        if let Some(eta) = p.get("eta_s") {
            assert!(eta.as_f64().unwrap() >= 0.0 && d > 0, "{l}");
        }
        (done, elapsed) = (d, e);
    }
}

#[tokio::test]
async fn ndjson_streams_progress_then_exactly_the_json_body() {
    let app = app();
    let mut body = example("innoshima-sweep-alpha");
    body["max_modes"] = json!(40);
    let plain = post_json(&app, "/sweep", &body).await;
    assert_eq!(plain.status, StatusCode::OK, "{}", plain.text());
    let (status, ct, lines) = read_stream(post_stream(&app, "/sweep", &body).await).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(ct, "application/x-ndjson");
    let (last, progress) = lines.split_last().unwrap();
    check_progress(progress);
    // The final counts: every crossing of the sweep (alpha = 0 is the static case).
    let p = &progress.last().unwrap()["progress"];
    assert_eq!(
        (p["done"].as_u64(), p["total"].as_u64()),
        (Some(160), Some(160))
    );
    // A timer: more than one line when the job takes longer than a second.
    if p["elapsed_s"].as_f64().unwrap() > 1.0 {
        assert!(progress.len() >= 2, "{lines:?}");
    }
    assert_eq!(last.as_object().unwrap().len(), 1, "{last}");
    assert_eq!(last["result"], plain.json());
    // The same on /response, and on an envelope.
    let body = example("innoshima-response");
    let plain = post_json(&app, "/response", &body).await.json();
    let (status, _, lines) = read_stream(post_stream(&app, "/response", &body).await).await;
    assert_eq!(status, StatusCode::OK);
    let (last, progress) = lines.split_last().unwrap();
    check_progress(progress);
    assert_eq!(last["result"], plain);
    let body = example("railway-span-hslm-envelope");
    let plain = post_json(&app, "/sweep", &body).await.json();
    let (_, _, lines) = read_stream(post_stream(&app, "/sweep", &body).await).await;
    let (last, progress) = lines.split_last().unwrap();
    check_progress(progress);
    let p = &progress.last().unwrap()["progress"];
    // 10 trains x 31 speeds and the refinements.
    assert!(
        p["done"].as_u64().unwrap() > 310 && p["done"] == p["total"],
        "{p}"
    );
    assert_eq!(last["result"], plain);
    // The section study counts no crossings: progress at 0 of 0, then its result.
    let body = example("innoshima-section-study");
    let plain = post_json(&app, "/sweep", &body).await.json();
    let (_, _, lines) = read_stream(post_stream(&app, "/sweep", &body).await).await;
    let (last, progress) = lines.split_last().unwrap();
    check_progress(progress);
    assert_eq!(last["result"], plain);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ndjson_errors_before_the_stream_keep_their_status() {
    let app = app();
    let body = example("innoshima-sweep-alpha");
    // Validation.
    let mut bad = body.clone();
    bad["max_frequency"] = json!("en1991");
    let a = send_answer(post_stream(&app, "/sweep", &bad).await).await;
    a.problem(422);
    assert_eq!(a.pointers(), vec!["/max_frequency".to_string()]);
    // A limit found by the job (the sweep's work): still an ordinary 422. 150 modes, found in
    // milliseconds: the job must find the limit within the stream's first 0.25 s, and in the one
    // test binary this runs beside the CPU-heavy property and FE tests (500 modes took longer
    // than that there). The work limit is set to 2 core-seconds, far below the sweep's estimate
    // (2001 crossings of 150 modes, tens of core-seconds) and far above its mode solve's
    // (hundredths), so the refusal does not hang on the calibration of the estimates.
    let limited = router(state(Config {
        work_limit: Some(2.0),
        ..Config::default()
    }));
    let mut heavy = body.clone();
    heavy["max_modes"] = json!(150);
    heavy["alpha"] = json!({"from": 0.0, "to": 0.4, "step": 0.0002});
    let p = send_answer(post_stream(&limited, "/sweep", &heavy).await)
        .await
        .problem(422);
    assert!(
        p["detail"].as_str().unwrap().contains("core-seconds"),
        "{p}"
    );
    // No stream on /modes: 406; not JSON: 415.
    let a = post_accept(
        &app,
        "/modes",
        "application/x-ndjson",
        &example("innoshima-hinged-hinged-n"),
    )
    .await;
    a.problem(406);
    let a = send(
        &app,
        Request::post("/response")
            .header("content-type", "text/plain")
            .header("accept", "application/x-ndjson")
            .body(Body::from("{}"))
            .unwrap(),
    )
    .await;
    a.problem(415);
    // A full pool: 503 with Retry-After.
    let st = state(Config {
        workers: 1,
        queue: 0,
        ..Config::default()
    });
    let app = router(st.clone());
    let (tx, rx) = std::sync::mpsc::channel::<()>();
    let st2 = st.clone();
    let blocker = tokio::spawn(async move {
        st2.jobs
            .run("/test", move || {
                let _ = rx.recv_timeout(Duration::from_secs(20));
                Ok(())
            })
            .await
    });
    wait_for(|| st.jobs.running() == 1).await;
    let a = send_answer(post_stream(&app, "/sweep", &body).await).await;
    a.problem(503);
    assert!(a.headers.get("retry-after").is_some());
    tx.send(()).unwrap();
    blocker.await.unwrap().unwrap();
}

async fn send_answer(resp: axum::response::Response) -> Answer {
    use http_body_util::BodyExt;
    let status = resp.status();
    let headers = resp.headers().clone();
    let body = resp
        .into_body()
        .collect()
        .await
        .unwrap()
        .to_bytes()
        .to_vec();
    Answer {
        status,
        headers,
        body,
    }
}

/// Waits (at most 60 s, generously) until `cond` holds.
async fn wait_for(cond: impl Fn() -> bool) {
    for _ in 0..6000 {
        if cond() {
            return;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    panic!("condition not reached within 60 s");
}

/// A sweep of many seconds (200 modes, 7,001 alphas), allowed by a server without work limits.
fn long_sweep() -> (Config, Value) {
    // Long enough (about ten times the deadlines below on a fast machine) that no test sees it
    // finish: 7,001 alphas with 200 modes.
    let config = Config {
        workers: 1,
        queue: 1,
        work_limit: Some(f64::INFINITY),
        max_speeds: 20_001,
        ..Config::default()
    };
    let mut body = example("innoshima-sweep-alpha");
    body["max_modes"] = json!(200);
    body["alpha"] = json!({"from": 0.05, "to": 0.4, "step": 0.00005});
    (config, body)
}

const CLIENT_GONE: &str = "bridge_jobs_cancelled_total{reason=\"client_gone\"}";
const DEADLINE: &str = "bridge_jobs_cancelled_total{reason=\"deadline\"}";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_leaving_mid_stream_cancels_its_job_and_frees_the_worker() {
    use http_body_util::BodyExt;
    let (config, body) = long_sweep();
    let st = state(config);
    let app = router(st.clone());
    assert_eq!(metric(&app, CLIENT_GONE).await, 0.0);
    let resp = post_stream(&app, "/sweep", &body).await;
    assert_eq!(resp.status(), StatusCode::OK);
    let mut stream = resp.into_body();
    let first = stream.frame().await.unwrap().unwrap().into_data().unwrap();
    let line: Value = serde_json::from_slice(&first).unwrap();
    assert!(line.get("progress").is_some(), "{line}");
    assert_eq!(st.jobs.running(), 1);
    // The client goes away: the job is cancelled and gives its worker back.
    drop(stream);
    wait_for(|| st.jobs.running() == 0).await;
    assert_eq!(metric(&app, CLIENT_GONE).await, 1.0);
    let ok = post_json(&app, "/modes", &example("innoshima-hinged-hinged-n")).await;
    assert_eq!(ok.status, StatusCode::OK, "{}", ok.text());
    assert_eq!(metric(&app, DEADLINE).await, 0.0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dropped_plain_request_cancels_its_job_too() {
    let (config, body) = long_sweep();
    let st = state(config);
    let app = router(st.clone());
    let app2 = app.clone();
    let client = tokio::spawn(async move { post_json(&app2, "/sweep", &body).await });
    wait_for(|| st.jobs.running() == 1).await;
    client.abort();
    let _ = client.await;
    wait_for(|| st.jobs.running() == 0).await;
    assert_eq!(metric(&app, CLIENT_GONE).await, 1.0);
    let ok = post_json(&app, "/modes", &example("innoshima-hinged-hinged-n")).await;
    assert_eq!(ok.status, StatusCode::OK, "{}", ok.text());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_deadline_cancels_the_job_plain_or_streaming() {
    let (config, body) = long_sweep();
    let st = state(Config {
        deadline: Duration::from_millis(1500),
        ..config
    });
    let app = router(st.clone());
    // Plain: 504, and the job stops instead of holding its worker.
    post_json(&app, "/sweep", &body).await.problem(504);
    wait_for(|| st.jobs.running() == 0).await;
    assert_eq!(metric(&app, DEADLINE).await, 1.0);
    // Streaming: progress lines, then the 504 problem as the last line.
    let (status, _, lines) = read_stream(post_stream(&app, "/sweep", &body).await).await;
    assert_eq!(status, StatusCode::OK);
    let (last, progress) = lines.split_last().unwrap();
    check_progress(progress);
    assert_eq!(last["error"]["status"], 504, "{last}");
    assert!(
        last["error"]["type"]
            .as_str()
            .unwrap()
            .ends_with("deadline-exceeded")
    );
    wait_for(|| st.jobs.running() == 0).await;
    assert_eq!(metric(&app, DEADLINE).await, 2.0);
    // A client that does not read its stream: the deadline still cancels the job.
    let unread = post_stream(&app, "/sweep", &body).await;
    assert_eq!(unread.status(), StatusCode::OK);
    wait_for(|| st.jobs.running() == 1).await;
    wait_for(|| st.jobs.running() == 0).await;
    assert_eq!(metric(&app, DEADLINE).await, 3.0);
    drop(unread);
    assert_eq!(metric(&app, CLIENT_GONE).await, 0.0);
    let ok = post_json(&app, "/modes", &example("innoshima-hinged-hinged-n")).await;
    assert_eq!(ok.status, StatusCode::OK, "{}", ok.text());
}

/// The track's load distribution (EN 1991-2 6.3.6) through both routes: the envelope of the
/// railway example with rail supports and patches equals the library's envelope of the
/// distributed trains and lies below the point axles' acceleration; `/response` equals the
/// library's response to the distributed load; bad distributions are 422s at their field.
#[tokio::test]
async fn the_track_s_load_distribution_on_both_routes() {
    use bridge_dynamics::engine::response::{
        Axle, MeasuringPoint, ResponseOptions, moving_load_response,
    };
    use bridge_dynamics::engine::trains::Distribution;
    use bridge_dynamics::engine::{ModeLimit, natural_modes};
    use bridge_dynamics::model::{Bridge, Theory};
    let app = app();
    let spread = json!({"rail_support_spacing": 0.6, "patch_length": 0.6});
    let track = Distribution {
        rail_support_spacing: Some(0.6),
        patch_length: Some(0.6),
    };
    let bare = example("railway-span-hslm-envelope");
    let mut body = bare.clone();
    body["load_distribution"] = spread.clone();
    let a = post_json(&app, "/sweep", &body).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let p = &a.json()["envelope"]["points"][0];
    let b0 = post_json(&app, "/sweep", &bare).await.json();
    let acc = p["acceleration"]["value"].as_f64().unwrap();
    let acc0 = b0["envelope"]["points"][0]["acceleration"]["value"]
        .as_f64()
        .unwrap();
    assert!(acc < acc0, "{acc} vs point axles {acc0}");
    let lib = railway_envelope_by_library(&body, track);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    assert!(close(acc, lib.points[0].critical_acceleration.value));
    assert!(close(
        p["deflection"]["value"].as_f64().unwrap(),
        lib.points[0].critical_deflection.value
    ));
    // `/response`: two axles, spread.
    let mut r = example("innoshima-response");
    r["histories"] = json!(false);
    r["load"] = json!({"axles": [{"offset": 0.0, "force": 1.0}, {"offset": 10.0, "force": 0.5}], "speed": 30.0});
    r["load_distribution"] = json!({"patch_length": 8.0});
    let a = post_json(&app, "/response", &r).await;
    assert_eq!(a.status, StatusCode::OK, "{}", a.text());
    let got = a.json()["points"][0]["dynamic_max"].as_f64().unwrap();
    let dto: bridge_dynamics::http::dto::bridge::BridgeDto =
        serde_json::from_value(r["bridge"].clone()).unwrap();
    let bridge = Bridge::new((&dto).into()).unwrap();
    let th = Theory::default();
    let max_modes = r["max_modes"].as_u64().map(|m| m as usize);
    let modes = natural_modes(
        &bridge,
        th,
        ModeLimit {
            max_modes,
            max_omega: None,
        },
    )
    .unwrap()
    .modes;
    let axles = [
        Axle {
            offset: 0.0,
            force: 1.0,
        },
        Axle {
            offset: 10.0,
            force: 0.5,
        },
    ];
    let load = Distribution {
        rail_support_spacing: None,
        patch_length: Some(8.0),
    }
    .load(&axles, 30.0)
    .unwrap();
    let pts: Vec<MeasuringPoint> = r["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| MeasuringPoint {
            span: q["span"].as_u64().unwrap() as usize - 1,
            x: q["x"].as_f64().unwrap(),
        })
        .collect();
    let opts = ResponseOptions {
        histories: false,
        ..Default::default()
    };
    let want = moving_load_response(&bridge, &th, &modes, &load, &pts, &opts).unwrap();
    assert!(
        close(got, want.points[0].dynamic_max.value),
        "{got} vs {:?}",
        want.points[0].dynamic_max
    );
    // Errors, at their fields.
    for (bad, at) in [
        (
            json!({"patch_length": 0.0}),
            "/load_distribution/patch_length",
        ),
        (
            json!({"rail_support_spacing": -1.0}),
            "/load_distribution/rail_support_spacing",
        ),
        // Shorter than 1e-6 of the bridge: its edges' integrals would cancel.
        (
            json!({"patch_length": 1e-9}),
            "/load_distribution/patch_length",
        ),
        (json!({"sleepers": 0.6}), "/load_distribution/sleepers"),
        (json!(0.6), "/load_distribution"),
    ] {
        r["load_distribution"] = bad.clone();
        let p = post_json(&app, "/response", &r).await;
        p.problem(422);
        assert!(
            p.pointers().contains(&at.to_string()),
            "{bad}: {}",
            p.text()
        );
    }
    let mut st = example("innoshima-section-study");
    st["load_distribution"] = spread;
    let p = post_json(&app, "/sweep", &st).await;
    p.problem(422);
    assert!(
        p.pointers().contains(&"/load_distribution".to_string()),
        "{}",
        p.text()
    );
}

/// The envelope of a `railway-span-hslm-envelope` body computed by the library directly (the
/// independent path of the envelope tests): its bridge, the exact model without shear or rotary
/// inertia, 3 modes, all ten HSLM-A trains as `track` distributes them, 40-100 m/s in 2 m/s
/// steps, 2 % damping, accelerations, at x = 12.5 m.
fn railway_envelope_by_library(
    body: &Value,
    track: bridge_dynamics::engine::trains::Distribution,
) -> bridge_dynamics::engine::trains::Envelope {
    use bridge_dynamics::engine::response::{Damping, MeasuringPoint, ResponseOptions};
    use bridge_dynamics::engine::trains::{builtin_for, builtin_names, envelope};
    use bridge_dynamics::engine::{ModeLimit, natural_modes};
    use bridge_dynamics::model::{Bridge, GirderModel, Theory};
    let dto: bridge_dynamics::http::dto::bridge::BridgeDto =
        serde_json::from_value(body["bridge"].clone()).unwrap();
    let bridge = Bridge::new((&dto).into()).unwrap();
    let theory = Theory {
        shear_deformation: false,
        rotary_inertia: false,
        model: GirderModel::Exact,
    };
    let limit = ModeLimit {
        max_modes: Some(3),
        max_omega: None,
    };
    let modes = natural_modes(&bridge, theory, limit).unwrap().modes;
    let trains: Vec<_> = builtin_names()
        .iter()
        .map(|n| track.train(&builtin_for(&bridge, n).unwrap()).unwrap())
        .collect();
    let grid: Vec<f64> = (0..31).map(|k| 40.0 + 2.0 * k as f64).collect();
    let opts = ResponseOptions {
        damping: Damping::Ratio(0.02),
        histories: false,
        accelerations: true,
        ..Default::default()
    };
    let pt = [MeasuringPoint { span: 0, x: 12.5 }];
    envelope(&bridge, &theory, &modes, &trains, &grid, &pt, &opts).unwrap()
}
