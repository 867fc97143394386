//! The additional horizontal cable force `H_p(t)` of a moving-load response (issue 10, item 3):
//! against the modal sum `sum_m H_p,m q_m` computed apart, the exact influence line of `H_p`
//! against the compatibility solve of `point_load` and the finite-element model, slow
//! crossings against the exact statics, and the HTTP answer and its refusals.

use crate::support::fe::FeModel;
use crate::support::http::{app, example, post_json};
use crate::support::model::paper_forms as variants;
use crate::support::model::*;
use bridge_dynamics::engine::response::{
    Damping, FreeWindow, MeasuringPoint, MovingLoad, ResponseOptions, moving_load_response,
};
use bridge_dynamics::engine::statics::{CableInfluence, point_load};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};
use nalgebra::DVector;
use serde_json::json;

/// Every key of `value` is a property of the spec's schema `schema`.
fn keys_in_schema(value: &serde_json::Value, schema: &str) {
    let spec = bridge_dynamics::http::openapi::spec_value();
    let props = spec["components"]["schemas"][schema]["properties"]
        .as_object()
        .unwrap_or_else(|| panic!("no schema {schema}"));
    for k in value.as_object().unwrap().keys() {
        assert!(props.contains_key(k), "{k} is not in {schema}");
    }
}

/// Load positions: the quarter points of every span.
fn quarter_points(bridge: &Bridge) -> Vec<(usize, f64)> {
    bridge
        .spans()
        .iter()
        .enumerate()
        .flat_map(|(i, s)| (1..4).map(move |k| (i, s.length * k as f64 / 4.0)))
        .collect()
}

/// The closed-form line (the compatibility system inverted once, `int eta dx` by Maxwell) equals
/// the same system solved per load with the integral by Gauss-Legendre quadrature
/// (`point_load`): two evaluations of the same equations, to rounding.
#[test]
fn cable_line_equals_the_compatibility_solve() {
    for theory in [paper(true, true), exact(true, true), exact(false, false)] {
        for (name, bridge) in variants() {
            let line = CableInfluence::new(&bridge, &theory).unwrap().unwrap();
            assert_eq!(line.unknowns(), bridge.cable_unknowns(), "{name}");
            let mut worst: f64 = 0.0;
            let mut peak: f64 = 0.0;
            for (span, x) in quarter_points(&bridge) {
                let sol = point_load(&bridge, &theory, span, x, 1.0).unwrap();
                for (c, h) in sol.cable_forces.iter().enumerate() {
                    worst = worst.max((line.value(c, span, x) - h).abs());
                    peak = peak.max(h.abs());
                }
            }
            assert!(peak > 0.0, "{name}");
            eprintln!("{name}: line vs point_load {:e} of the peak", worst / peak);
            assert!(worst <= 1e-10 * peak, "{name}: {worst:e} of {peak:e}");
        }
    }
}

/// `H_p` per unit load from the finite-element model: `K u = e_load`, `h = F^-1 B u`.
fn fe_cable_forces(fe: &FeModel, loads: &[(usize, usize)]) -> Vec<Vec<f64>> {
    let (k, _) = fe.dense();
    let lu = k.lu();
    let finv = fe.f.clone().try_inverse().unwrap();
    loads
        .iter()
        .map(|&(span, node)| {
            let dof = fe.spans[span].eta[node].expect("a free deflection DOF");
            let mut rhs = DVector::zeros(fe.ndof);
            rhs[dof] = 1.0;
            let u = lu.solve(&rhs).unwrap();
            (&finv * (&fe.b * u)).iter().copied().collect()
        })
        .collect()
}

/// The exact `H_p` line against the independent finite-element model (exact girder model,
/// Bernoulli-Euler: Hermite cubics, static error O(h^4)), converged: under each halving of the
/// mesh the gap shrinks by more than 8 (the order is 4: a factor 16), and at the finest mesh it
/// is below 1e-6 of the line's peak.
#[test]
fn cable_line_against_the_finite_element_model() {
    let theory = exact(false, false);
    for (name, bridge) in variants() {
        let line = CableInfluence::new(&bridge, &theory).unwrap().unwrap();
        let mut gaps = Vec::new();
        let mut peak: f64 = 0.0;
        for per_span in [8usize, 16, 32, 64] {
            let fe = FeModel::new(&bridge, &theory, &vec![per_span; bridge.spans().len()]);
            let nodes: Vec<(usize, usize)> = (0..bridge.spans().len())
                .flat_map(|i| (1..4).map(move |k| (i, k * per_span / 4)))
                .collect();
            let h = fe_cable_forces(&fe, &nodes);
            let mut gap: f64 = 0.0;
            for (&(span, node), hf) in nodes.iter().zip(&h) {
                let x = bridge.spans()[span].length * node as f64 / per_span as f64;
                for (c, v) in hf.iter().enumerate() {
                    let mine = line.value(c, span, x);
                    gap = gap.max((mine - v).abs());
                    peak = peak.max(mine.abs());
                }
            }
            gaps.push(gap);
        }
        eprintln!("{name}: FE gaps {gaps:?} of peak {peak:e}");
        assert!(
            gaps.windows(2).all(|w| w[1] < w[0] / 8.0),
            "{name}: {gaps:?}"
        );
        assert!(gaps[3] < 1e-6 * peak, "{name}: {gaps:?} of {peak}");
    }
}

fn modes(bridge: &Bridge, theory: Theory, k: usize) -> Vec<bridge_dynamics::engine::Mode> {
    engine_modes(bridge, theory, k)
}

/// `H_p(t)` from the response's own rows against `sum_m H_p,m q_m(t)` computed apart: the
/// undamped free vibration from the exit state, `q_m(t) = q cos(w tau) + (q'/w) sin(w tau)`,
/// at every sample of the free window (and at the exit time itself), to 1e-9 of the peak.
#[test]
fn cable_force_is_the_modal_sum_of_cable_force_times_q() {
    let theory = paper(true, true);
    for (name, bridge) in variants() {
        let ms = modes(&bridge, theory, 12);
        let load = MovingLoad::single(1.0, 20.0);
        let opts = ResponseOptions {
            cable_force: true,
            free_window: FreeWindow::Periods(2.0),
            damping: Damping::None,
            ..Default::default()
        };
        let point = MeasuringPoint {
            span: 1,
            x: bridge.spans()[1].length / 2.0,
        };
        let r = moving_load_response(&bridge, &theory, &ms, &load, &[point], &opts).unwrap();
        assert_eq!(r.cable_force.len(), bridge.cable_unknowns(), "{name}");
        let tf = r.forced_duration;
        let nf = r.forced_samples;
        let mut checked = 0;
        let mut worst: f64 = 0.0;
        for (c, cf) in r.cable_force.iter().enumerate() {
            let h = cf.history.as_ref().unwrap();
            let peak = cf.max.value.abs().max(cf.min.value.abs());
            assert!(peak > 0.0, "{name}");
            for (j, &t) in r.time.iter().enumerate().skip(nf - 1) {
                let tau = t - tf;
                let sum: f64 = ms
                    .iter()
                    .zip(&r.exit_state)
                    .map(|(m, [q, dq])| {
                        let w = m.omega;
                        m.cable_force[c] * (q * (w * tau).cos() + dq / w * (w * tau).sin())
                    })
                    .sum();
                worst = worst.max((h.dynamic[j] - sum).abs() / peak);
                assert!(
                    (h.dynamic[j] - sum).abs() <= 1e-9 * peak,
                    "{name} H_p,{c} at t = {t}: {} vs {sum}",
                    h.dynamic[j]
                );
                checked += 1;
            }
            // The refined extremes bound every sample.
            for &y in &h.dynamic {
                assert!(y <= cf.max.value + 1e-12 * peak && y >= cf.min.value - 1e-12 * peak);
            }
            // The exact static history is the line under the load.
            let line = CableInfluence::new(&bridge, &theory).unwrap().unwrap();
            let starts: Vec<f64> = bridge
                .spans()
                .iter()
                .scan(0.0, |s, sp| {
                    let a = *s;
                    *s += sp.length;
                    Some(a)
                })
                .collect();
            for (j, &x) in r.position.iter().enumerate().take(nf) {
                let span = starts.iter().rposition(|&s| s <= x).unwrap();
                let xi = (x - starts[span]).min(bridge.spans()[span].length);
                let want = line.value(c, span, xi);
                assert!((h.static_exact[j] - want).abs() <= 1e-12 * peak.max(want.abs()));
            }
        }
        eprintln!("{name}: H_p vs the modal sum {worst:e} of the peak over {checked} samples");
        assert!(checked > 100, "{name}: {checked}");
    }
}

/// A patch load's exact static `H_p` is the line's integral over the patch: the history's
/// `static_exact` against composite Simpson on the line itself (split at the supports, where
/// it is kinked), to 1e-10 of the peak; and the refined static maxima bound the history.
#[test]
fn patch_load_cable_statics_integrate_the_line() {
    let theory = paper(true, true);
    let bridge = innoshima(Girder::Continuous, Connection::Hinged, 0.0);
    let ms = modes(&bridge, theory, 12);
    let b = 60.0;
    let load = MovingLoad {
        patch: Some(b),
        ..MovingLoad::single(2.0, 30.0)
    };
    let opts = ResponseOptions {
        cable_force: true,
        ..Default::default()
    };
    let point = MeasuringPoint { span: 0, x: 100.0 };
    let r = moving_load_response(&bridge, &theory, &ms, &load, &[point], &opts).unwrap();
    let line = CableInfluence::new(&bridge, &theory).unwrap().unwrap();
    let lengths: Vec<f64> = bridge.spans().iter().map(|s| s.length).collect();
    // int_x0^x1 H_c(s) ds, Simpson with 400 panels on each span's piece.
    let integral = |c: usize, x0: f64, x1: f64| {
        let mut sum = 0.0;
        let mut start = 0.0;
        for (i, &l) in lengths.iter().enumerate() {
            let (a, e) = (x0.max(start), x1.min(start + l));
            if e > a {
                let n = 400;
                let h = (e - a) / n as f64;
                let f = |k: usize| line.value(c, i, (a + k as f64 * h - start).clamp(0.0, l));
                let mut s = f(0) + f(n);
                for k in 1..n {
                    s += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k);
                }
                sum += s * h / 3.0;
            }
            start += l;
        }
        sum
    };
    let nf = r.forced_samples;
    for (c, cf) in r.cable_force.iter().enumerate() {
        let h = cf.history.as_ref().unwrap();
        let peak = cf
            .static_exact_max
            .value
            .abs()
            .max(cf.static_exact_min.value.abs());
        assert!(peak > 0.0);
        let mut worst: f64 = 0.0;
        for (j, &x) in r.position.iter().enumerate().take(nf).step_by(7) {
            let want = 2.0 / b * integral(c, x - b, x);
            worst = worst.max((h.static_exact[j] - want).abs() / peak);
        }
        eprintln!("patch H_p,{c}: static exact vs Simpson {worst:e} of the peak");
        assert!(worst < 1e-10, "{c}: {worst:e}");
        for &y in &h.static_exact[..nf] {
            assert!(y <= cf.static_exact_max.value + 1e-12 * peak);
            assert!(y >= cf.static_exact_min.value - 1e-12 * peak);
        }
        for &y in &h.static_modal[..nf] {
            assert!(y <= cf.static_max.value + 1e-12 * peak);
            assert!(y >= cf.static_min.value - 1e-12 * peak);
        }
    }
}

/// Slow crossings (exact model): as the speed falls and modes are added, the dynamic maximum
/// of `H_p` tends to the exact static maximum. At a fixed speed the undamped free vibration
/// that entering each span excites stays (about 3 % of the static value at 2 m/s on this
/// bridge, falling with the speed), so both limits are taken together; each step brings the
/// maximum closer.
#[test]
fn slow_crossing_tends_to_the_exact_static_maximum() {
    let theory = exact(true, true);
    let bridge = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let point = MeasuringPoint {
        span: 1,
        x: bridge.spans()[1].length / 2.0,
    };
    let opts = ResponseOptions {
        cable_force: true,
        histories: false,
        free_window: FreeWindow::Seconds(0.0),
        ..Default::default()
    };
    let mut gaps = Vec::new();
    for (k, v) in [(2usize, 1.0), (6, 0.25), (12, 0.1), (20, 0.04)] {
        let ms = modes(&bridge, theory, k);
        let load = MovingLoad::single(1.0, v);
        let r = moving_load_response(&bridge, &theory, &ms, &load, &[point], &opts).unwrap();
        let cf = &r.cable_force[0];
        gaps.push((cf.max.value - cf.static_exact_max.value).abs() / cf.static_exact_max.value);
    }
    eprintln!("slow crossing gaps {gaps:?}");
    assert!(gaps.windows(2).all(|w| w[1] < w[0]), "{gaps:?}");
}

#[tokio::test]
async fn response_cable_force_roller_and_hinged() {
    let app = app();
    // The example bridge has hinged saddles: a `spans` list, one per span.
    let mut body = example("innoshima-response");
    body["cable_force"] = json!(true);
    let a = post_json(&app, "/response", &body).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let r = a.json();
    let spans = r["cable_force"]["spans"].as_array().expect("spans");
    assert_eq!(spans.len(), 3);
    keys_in_schema(&r, "ResponseResult");
    for s in spans {
        keys_in_schema(s, "CableForceValues");
        keys_in_schema(&s["history"], "CableForceHistory");
        for k in [
            "max",
            "min",
            "static_max",
            "static_min",
            "static_exact_max",
            "static_exact_min",
        ] {
            assert!(s[k].is_number(), "lacks {k}: {s}");
        }
        assert!(s["max_at"]["time"].is_number() && s["min_at"]["position"].is_number());
        assert_eq!(
            s["history"]["dynamic"].as_array().unwrap().len(),
            r["time"].as_array().unwrap().len()
        );
        let (d, st) = (
            s["max"].as_f64().unwrap(),
            s["static_max"].as_f64().unwrap(),
        );
        let (dn, sn) = (
            s["min"].as_f64().unwrap(),
            s["static_min"].as_f64().unwrap(),
        );
        // A static minimum of 0 (the load off the bridge) is written 0.0, not -0.0.
        assert!(sn < 0.0 || sn.is_sign_positive(), "{sn}");
        let want = if st.abs() >= sn.abs() {
            100.0 * (d - st) / st
        } else {
            100.0 * (dn - sn) / sn
        };
        let amp = s["amplification"].as_f64().unwrap();
        assert!((amp - want).abs() <= 1e-9 * amp.abs().max(1.0));
    }
    // Roller saddles: one object; no histories asked, none given.
    body["bridge"]["cable"]["connection"] = json!("roller");
    body["bridge"].as_object_mut().unwrap().remove("towers");
    body["histories"] = json!(false);
    let a = post_json(&app, "/response", &body).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let r = a.json();
    let c = &r["cable_force"];
    assert!(c["max"].as_f64().unwrap() > 0.0, "{c}");
    assert!(c.get("spans").is_none() && c.get("history").is_none());
    // Not asked: not there.
    body["cable_force"] = json!(false);
    let a = post_json(&app, "/response", &body).await;
    assert_eq!(a.status, 200, "{}", a.text());
    assert!(a.json().get("cable_force").is_none());
}

#[tokio::test]
async fn cable_force_without_a_cable_is_refused() {
    let app = app();
    let mut body = example("innoshima-response");
    body["bridge"].as_object_mut().unwrap().remove("cable");
    body["bridge"].as_object_mut().unwrap().remove("towers");
    body["cable_force"] = json!(true);
    let a = post_json(&app, "/response", &body).await;
    a.problem(422);
    assert!(
        a.pointers().contains(&"/cable_force".to_string()),
        "{}",
        a.text()
    );
    // Not a boolean: a 4xx, never a 5xx.
    body["cable_force"] = json!("yes");
    let a = post_json(&app, "/response", &body).await;
    assert!(a.status.is_client_error(), "{}", a.status);
}

/// The cable forces enter the work estimate (rows of the product, trackers, two static curves
/// each) and the output-size estimate (three series each with histories).
#[test]
fn cable_force_is_counted_in_the_estimates() {
    use bridge_dynamics::engine::response::response_seconds;
    use bridge_dynamics::http::dto::response::ResponseRequest;
    use bridge_dynamics::http::limits::response_values;
    use bridge_dynamics::http::pipeline::Format;
    let theory = paper(true, true);
    let bridge = innoshima(Girder::Hinged, Connection::Hinged, 0.0);
    let ms = modes(&bridge, theory, 12);
    let load = MovingLoad::single(1.0, 20.0);
    let off = ResponseOptions::default();
    let on = ResponseOptions {
        cable_force: true,
        ..Default::default()
    };
    let without = response_seconds(&bridge, &ms, 1, &load, &off).unwrap();
    let with = response_seconds(&bridge, &ms, 1, &load, &on).unwrap();
    // Three cable unknowns next to one point: at least twice the work.
    assert!(with > 2.0 * without, "{with} vs {without}");
    let mut body = example("innoshima-response");
    let req: ResponseRequest = serde_json::from_value(body.clone()).unwrap();
    let (a, samples) = (response_values(&req, Format::Json), 401 + 101);
    body["cable_force"] = json!(true);
    let req: ResponseRequest = serde_json::from_value(body).unwrap();
    let b = response_values(&req, Format::Json);
    // Three spans, three series of every sample each.
    assert!(b >= a + 3 * 3 * samples, "{b} vs {a}");
}

/// A speed sweep's cable forces are the single responses' at each speed (the same closed form,
/// maxima refined to the time tolerance): to 1e-9 of the peak; at alpha = 0 they are the statics.
#[test]
fn sweep_cable_force_equals_single_responses() {
    use bridge_dynamics::engine::sweep::{SpeedGrid, sweep};
    let theory = paper(true, true);
    for (name, bridge) in variants().into_iter().take(2) {
        let ms = modes(&bridge, theory, 12);
        let point = MeasuringPoint { span: 1, x: 385.0 };
        let opts = ResponseOptions {
            cable_force: true,
            histories: false,
            ..Default::default()
        };
        let grid = SpeedGrid::Speeds {
            from: 10.0,
            to: 50.0,
            step: 20.0,
        };
        let load = MovingLoad::single(1.0, 1.0);
        let s = sweep(&bridge, &theory, &ms, &grid, &load, &[point], &opts).unwrap();
        assert_eq!(s.cable_force.len(), bridge.cable_unknowns(), "{name}");
        for (k, &v) in s.speed.iter().enumerate() {
            let r = moving_load_response(
                &bridge,
                &theory,
                &ms,
                &MovingLoad::single(1.0, v),
                &[point],
                &opts,
            )
            .unwrap();
            for (sc, rc) in s.cable_force.iter().zip(&r.cable_force) {
                let peak = rc.max.value.abs().max(rc.min.value.abs());
                assert!(
                    (sc.max[k] - rc.max.value).abs() <= 1e-9 * peak,
                    "{name} v {v}"
                );
                assert!(
                    (sc.min[k] - rc.min.value).abs() <= 1e-9 * peak,
                    "{name} v {v}"
                );
                assert_eq!(sc.static_exact_max, rc.static_exact_max.value);
                assert_eq!(sc.amplification.as_ref().map(|a| a[k]), rc.amplification);
            }
        }
        let zero = SpeedGrid::Alpha {
            from: 0.0,
            to: 0.0,
            step: 0.1,
            span: 1,
        };
        let s0 = sweep(&bridge, &theory, &ms, &zero, &load, &[point], &opts).unwrap();
        for c in &s0.cable_force {
            assert_eq!((c.max[0], c.min[0]), (c.static_max, c.static_min));
        }
    }
}

#[tokio::test]
async fn sweep_cable_force_over_http_and_its_refusals() {
    let app = app();
    let mut body = example("innoshima-sweep-alpha");
    body["alpha"] = json!({"from": 0.0, "to": 0.1, "step": 0.05});
    body["cable_force"] = json!(true);
    let a = post_json(&app, "/sweep", &body).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let r = a.json();
    let spans = r["cable_force"]["spans"].as_array().expect("spans");
    assert_eq!(spans.len(), 3);
    keys_in_schema(&r, "SpeedSweepResult");
    for s in spans {
        keys_in_schema(s, "SweepCableForceValues");
        for k in ["max", "min", "amplification"] {
            assert_eq!(s[k].as_array().unwrap().len(), 3, "{k}: {s}");
        }
        assert_eq!(s["max"][0], s["static_max"]);
        assert!(s["static_exact_max"].is_number() && s["static_exact_min"].is_number());
    }
    // Not asked: not there.
    body["cable_force"] = json!(false);
    let a = post_json(&app, "/sweep", &body).await;
    assert_eq!(a.status, 200, "{}", a.text());
    assert!(a.json().get("cable_force").is_none());
    // No cable: refused at the field.
    let mut nocable = body.clone();
    nocable["cable_force"] = json!(true);
    nocable["bridge"].as_object_mut().unwrap().remove("cable");
    nocable["bridge"].as_object_mut().unwrap().remove("towers");
    let a = post_json(&app, "/sweep", &nocable).await;
    a.problem(422);
    assert!(
        a.pointers().contains(&"/cable_force".to_string()),
        "{}",
        a.text()
    );
    // An envelope on a bridge without a cable: refused at the field too.
    let mut env = example("innoshima-hslm-envelope");
    env["cable_force"] = json!(true);
    env["bridge"].as_object_mut().unwrap().remove("cable");
    env["bridge"].as_object_mut().unwrap().remove("towers");
    let a = post_json(&app, "/sweep", &env).await;
    a.problem(422);
    assert!(
        a.pointers().contains(&"/cable_force".to_string()),
        "{}",
        a.text()
    );
}

/// `sum_m H_p,m q_m(t)` with `q_m` integrated by Newmark (average acceleration, the modal force
/// `P V_m(v t)` from `Mode::deflection`) on the forced-phase samples, with `m` steps between
/// samples of spacing `dt`.
pub(crate) fn newmark_cable_force(
    bridge: &Bridge,
    ms: &[bridge_dynamics::engine::Mode],
    c: usize,
    v: f64,
    dt: f64,
    samples: usize,
    m: usize,
) -> Vec<f64> {
    let lengths: Vec<f64> = bridge.spans().iter().map(|s| s.length).collect();
    let shape = |mode: &bridge_dynamics::engine::Mode, x: f64| {
        let mut start = 0.0;
        for (i, &l) in lengths.iter().enumerate() {
            if x > start && x < start + l {
                return mode.deflection(i, x - start);
            }
            start += l;
        }
        0.0
    };
    let h = dt / m as f64;
    let mut out = vec![0.0; samples];
    for mode in ms {
        let w2 = mode.omega * mode.omega;
        let k = w2 + 4.0 / (h * h);
        let (mut q, mut dq, mut a) = (0.0, 0.0, shape(mode, 0.0));
        for (j, o) in out.iter_mut().enumerate().skip(1) {
            for s in 1..=m {
                let t = ((j - 1) * m + s) as f64 * h;
                let f = shape(mode, v * t);
                let q1 = (f + 4.0 / (h * h) * q + 4.0 / h * dq + a) / k;
                let dq1 = 2.0 * (q1 - q) / h - dq;
                a = 4.0 * (q1 - q) / (h * h) - 4.0 * dq / h - a;
                (q, dq) = (q1, dq1);
            }
            *o += mode.cable_force[c] * q;
        }
    }
    out
}

/// The forced phase: `H_p(t)` against Newmark's integration of the same modal equations, an
/// independent method. Newmark is second order: if it converges to the closed form, its error at
/// step `h / 2` is about a third of the difference between steps `h` and `h / 2` (measured: 0.33),
/// so the closed form must lie within half that difference of the finer integration at every
/// forced sample.
#[test]
fn forced_cable_force_matches_newmark() {
    let theory = paper(true, true);
    let bridge = innoshima(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let ms = modes(&bridge, theory, 12);
    let v = 20.0;
    let opts = ResponseOptions {
        cable_force: true,
        ..Default::default()
    };
    let point = MeasuringPoint { span: 1, x: 385.0 };
    let r = moving_load_response(
        &bridge,
        &theory,
        &ms,
        &MovingLoad::single(1.0, v),
        &[point],
        &opts,
    )
    .unwrap();
    let nf = r.forced_samples;
    let dt = r.time[1] - r.time[0];
    for (c, cf) in r.cable_force.iter().enumerate() {
        let h = &cf.history.as_ref().unwrap().dynamic;
        let coarse = newmark_cable_force(&bridge, &ms, c, v, dt, nf, 20);
        let fine = newmark_cable_force(&bridge, &ms, c, v, dt, nf, 40);
        let spread = coarse
            .iter()
            .zip(&fine)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let gap = h[..nf]
            .iter()
            .zip(&fine)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let peak = cf.max.value.abs();
        eprintln!(
            "H_p,{c}: closed form vs Newmark {:e}, Newmark h vs h/2 {:e} (of the peak)",
            gap / peak,
            spread / peak
        );
        assert!(spread < 1e-3 * peak, "{c}: {spread}");
        assert!(gap < 0.5 * spread, "{c}: {gap} vs {spread}");
    }
}
