//! The tower tops of a moving-load response (issue 10, item 4): the horizontal force on each
//! tower's top (`H_p,j+1 - H_p,j`) against the cable forces of the same answer, the displacement
//! against the tower flexibility computed apart (the test model's own Eqs. 8-9), the base moment
//! against `F tan(K L) / K`, the exact static extremes against the finite-element model, the
//! dynamic force against the modal sum from the exit state and against Newmark, the sweep against
//! single responses, and the HTTP answer and its refusals.

use crate::support::fe::{FeModel, cable_flexibility};
use crate::support::http::{app, example, post_json};
use crate::support::model::*;
use bridge_dynamics::engine::response::{
    Damping, FreeWindow, MeasuringPoint, MovingLoad, ResponseOptions, TowerQuantity,
    moving_load_response,
};
use bridge_dynamics::engine::statics::point_load;
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};
use nalgebra::DMatrix;
use serde_json::json;

/// The hinged-saddle variants: hinged and continuous girders, N = 0 (Fig. 2b) and N != 0
/// (Fig. 2c).
fn variants() -> Vec<(&'static str, Bridge)> {
    vec![
        (
            "hinged girder, N=0",
            innoshima(Girder::Hinged, Connection::Hinged, 0.0),
        ),
        (
            "hinged girder, N!=0",
            innoshima(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE),
        ),
        (
            "continuous girder, N=0",
            innoshima(Girder::Continuous, Connection::Hinged, 0.0),
        ),
        (
            "continuous girder, N!=0",
            innoshima(
                Girder::Continuous,
                Connection::Hinged,
                INNOSHIMA_TOWER_FORCE,
            ),
        ),
    ]
}

/// Tower `j`'s flexibility as the test's finite-element model writes it into its own cable
/// flexibility matrix (Eqs. 8-9 from the bridge's data): minus its off-diagonal `(j, j+1)`.
fn test_flexibility(bridge: &Bridge, j: usize) -> f64 {
    -cable_flexibility(bridge)[(j, j + 1)]
}

/// Tower `j`'s base moment per unit top force: `L` (Eq. 8), `tan(K L) / K` with `N` (Eq. 9).
fn test_moment_arm(bridge: &Bridge, j: usize) -> f64 {
    let t = &bridge.towers()[j].tower;
    if t.axial_force == 0.0 {
        return t.height;
    }
    let k = (t.axial_force / (t.youngs_modulus * t.moment_of_inertia)).sqrt();
    (k * t.height).tan() / k
}

fn options() -> ResponseOptions {
    ResponseOptions {
        cable_force: true,
        tower_tops: true,
        free_window: FreeWindow::Periods(2.0),
        damping: Damping::None,
        ..Default::default()
    }
}

fn mid_main_span(bridge: &Bridge) -> MeasuringPoint {
    MeasuringPoint {
        span: 1,
        x: bridge.spans()[1].length / 2.0,
    }
}

fn peak_of(q: &TowerQuantity) -> f64 {
    q.max.value.abs().max(q.min.value.abs())
}

/// Every series and extreme of `q` is `s` times `base`'s, to rounding.
fn scaled_everywhere(name: &str, q: &TowerQuantity, base: &TowerQuantity, s: f64) -> usize {
    let (hq, hb) = (q.history.as_ref().unwrap(), base.history.as_ref().unwrap());
    let peak = peak_of(q);
    assert!(peak > 0.0, "{name}");
    let mut n = 0;
    for (a, b) in [
        (&hq.dynamic, &hb.dynamic),
        (&hq.static_modal, &hb.static_modal),
        (&hq.static_exact, &hb.static_exact),
    ] {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert!(
                (x - s * y).abs() <= 1e-13 * peak,
                "{name}: {x} vs {s} x {y}"
            );
            n += 1;
        }
    }
    for (x, y) in [
        (q.max, base.max),
        (q.min, base.min),
        (q.static_max, base.static_max),
        (q.static_min, base.static_min),
        (q.static_exact_max, base.static_exact_max),
        (q.static_exact_min, base.static_exact_min),
    ] {
        assert!((x.value - s * y.value).abs() <= 1e-13 * peak, "{name}");
        assert_eq!((x.time, x.position), (y.time, y.position), "{name}");
    }
    assert_eq!(q.amplification, base.amplification, "{name}");
    n
}

/// The displacement is the tower flexibility (computed apart, the test model's Eqs. 8-9) times
/// the force, and the base moment `F tan(K L) / K` (`F L` without axial force), at every history
/// sample (dynamic, static modal, exact static) and at every extreme, to 1e-13 of the peak; the
/// engine's `flexibility` is the test model's to 1e-12.
#[test]
fn displacement_is_flexibility_times_force() {
    let theory = paper(true, true);
    for (name, bridge) in variants() {
        let ms = engine_modes(&bridge, theory, 12);
        let load = MovingLoad::single(1.0, 20.0);
        let r = moving_load_response(
            &bridge,
            &theory,
            &ms,
            &load,
            &[mid_main_span(&bridge)],
            &options(),
        )
        .unwrap();
        assert_eq!(r.tower_tops.len(), 2, "{name}");
        let mut samples = 0;
        for (j, t) in r.tower_tops.iter().enumerate() {
            assert_eq!(t.tower, j);
            let f = test_flexibility(&bridge, j);
            let a = test_moment_arm(&bridge, j);
            assert!(
                (t.flexibility / f - 1.0).abs() < 1e-12,
                "{name}: {} vs {f}",
                t.flexibility
            );
            assert!(
                (t.moment_arm / a - 1.0).abs() < 1e-12,
                "{name}: {} vs {a}",
                t.moment_arm
            );
            samples += scaled_everywhere(name, &t.displacement, &t.force, f);
            samples += scaled_everywhere(name, &t.base_moment, &t.force, a);
            eprintln!(
                "{name}: tower {}: f = {f:e}, arm = {a}, force in [{:e}, {:e}], displacement in \
                 [{:e}, {:e}]",
                j + 1,
                t.force.min.value,
                t.force.max.value,
                t.displacement.min.value,
                t.displacement.max.value
            );
        }
        assert!(samples > 1000, "{name}: {samples}");
    }
}

/// The force on tower `j` is `H_p,j+1 - H_p,j` of the answer's own cable forces, at every sample
/// of every history (1e-12 of the peak); the refined extremes bound every sample and are not
/// beaten by the difference of the cable forces' samples.
#[test]
fn force_is_the_difference_of_the_adjacent_cable_forces() {
    let theory = paper(true, true);
    for (name, bridge) in variants() {
        let ms = engine_modes(&bridge, theory, 12);
        let load = MovingLoad::single(1.0, 20.0);
        let r = moving_load_response(
            &bridge,
            &theory,
            &ms,
            &load,
            &[mid_main_span(&bridge)],
            &options(),
        )
        .unwrap();
        assert_eq!(r.cable_force.len(), 3, "{name}");
        let mut worst: f64 = 0.0;
        for (j, t) in r.tower_tops.iter().enumerate() {
            let (hl, hr) = (
                r.cable_force[j].history.as_ref().unwrap(),
                r.cable_force[j + 1].history.as_ref().unwrap(),
            );
            let h = t.force.history.as_ref().unwrap();
            let peak = peak_of(&t.force);
            for (mine, (l, rr)) in [
                (&h.dynamic, (&hl.dynamic, &hr.dynamic)),
                (&h.static_modal, (&hl.static_modal, &hr.static_modal)),
                (&h.static_exact, (&hl.static_exact, &hr.static_exact)),
            ] {
                assert_eq!(mine.len(), r.time.len());
                for (k, y) in mine.iter().enumerate() {
                    let want = rr[k] - l[k];
                    worst = worst.max((y - want).abs() / peak);
                    assert!(
                        (y - want).abs() <= 1e-12 * peak,
                        "{name} tower {} sample {k}: {y} vs {want}",
                        j + 1
                    );
                }
            }
            for &y in &h.dynamic {
                assert!(y <= t.force.max.value + 1e-12 * peak);
                assert!(y >= t.force.min.value - 1e-12 * peak);
            }
            for &y in &h.static_exact[..r.forced_samples] {
                assert!(y <= t.force.static_exact_max.value + 1e-12 * peak);
                assert!(y >= t.force.static_exact_min.value - 1e-12 * peak);
            }
            // The force pulls the top towards the loaded side's span: its extremes have both
            // signs.
            assert!(t.force.max.value > 0.0 && t.force.min.value < 0.0, "{name}");
        }
        eprintln!("{name}: force vs H_p,j+1 - H_p,j {worst:e} of the peak");
    }
}

/// The exact static force's history against the compatibility system solved per load
/// (`point_load`, `int eta dx` by Gauss-Legendre) at every forced sample, to 1e-10 of the peak;
/// and the exact static extremes against the independent finite-element model (exact girder
/// model, Bernoulli-Euler; its own cable and tower flexibilities), its nodal influence line's
/// extremes refined by the quartic through the five nodes around each: converging under mesh
/// halving (by more than 8 each time; the model's order is 4) and below 1e-7 of the peak at 64
/// elements per span (finer, the FE model's rounding floor shows, about 1e-7).
#[test]
fn exact_static_extremes_against_the_compatibility_solve_and_the_fe_model() {
    let theory = exact(false, false);
    for (name, bridge) in variants() {
        let ms = engine_modes(&bridge, theory, 8);
        let load = MovingLoad::single(1.0, 20.0);
        let r = moving_load_response(
            &bridge,
            &theory,
            &ms,
            &load,
            &[mid_main_span(&bridge)],
            &options(),
        )
        .unwrap();
        let lengths: Vec<f64> = bridge.spans().iter().map(|s| s.length).collect();
        let starts: Vec<f64> = lengths
            .iter()
            .scan(0.0, |s, l| {
                let a = *s;
                *s += l;
                Some(a)
            })
            .collect();
        // The history against point_load.
        let mut worst: f64 = 0.0;
        for (j, t) in r.tower_tops.iter().enumerate() {
            let h = t.force.history.as_ref().unwrap();
            let peak = peak_of(&t.force);
            for (k, &x) in r
                .position
                .iter()
                .enumerate()
                .take(r.forced_samples)
                .step_by(5)
            {
                let span = starts.iter().rposition(|&s| s <= x).unwrap();
                let xi = (x - starts[span]).min(lengths[span]);
                let sol = point_load(&bridge, &theory, span, xi, 1.0).unwrap();
                let want = sol.cable_forces[j + 1] - sol.cable_forces[j];
                worst = worst.max((h.static_exact[k] - want).abs() / peak);
            }
        }
        eprintln!("{name}: exact static force vs point_load {worst:e} of the peak");
        assert!(worst < 1e-10, "{name}: {worst:e}");
        // The extremes against the FE model.
        let mut gaps = Vec::new();
        for per_span in [16usize, 32, 64] {
            let fe = FeModel::new(&bridge, &theory, &vec![per_span; lengths.len()]);
            let (kk, _) = fe.dense();
            let lu = kk.lu();
            let finv = fe.f.clone().try_inverse().unwrap();
            let mut gap: f64 = 0.0;
            for j in 0..bridge.towers().len() {
                // The force line per span at the nodes (0 at the supports).
                let mut best = [(f64::NEG_INFINITY, 0.0), (f64::NEG_INFINITY, 0.0)];
                for (span, mesh) in fe.spans.iter().enumerate() {
                    let nodes: Vec<usize> = (0..=per_span).collect();
                    let mut rhs = DMatrix::zeros(fe.ndof, nodes.len());
                    for (c, &node) in nodes.iter().enumerate() {
                        if let Some(d) = mesh.eta[node] {
                            rhs[(d, c)] = 1.0;
                        }
                    }
                    let u = lu.solve(&rhs).unwrap();
                    let hp = &finv * (&fe.b * u);
                    let line: Vec<f64> = (0..nodes.len())
                        .map(|c| hp[(j + 1, c)] - hp[(j, c)])
                        .collect();
                    let step = lengths[span] / per_span as f64;
                    for (side, sign) in [1.0f64, -1.0].into_iter().enumerate() {
                        let (k, _) = line
                            .iter()
                            .enumerate()
                            .map(|(k, v)| (k, sign * v))
                            .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
                        // The quartic through the five nodes around it, maximised between
                        // the nodes next to it.
                        let k = k.clamp(2, per_span - 2);
                        let ys: Vec<f64> = (k - 2..=k + 2).map(|i| sign * line[i]).collect();
                        let quartic = |u: f64| -> f64 {
                            (0..5)
                                .map(|i| {
                                    let li: f64 = (0..5)
                                        .filter(|&m| m != i)
                                        .map(|m| (u - m as f64) / (i as f64 - m as f64))
                                        .product();
                                    ys[i] * li
                                })
                                .sum()
                        };
                        let top = (0..=4000)
                            .map(|i| quartic(1.0 + i as f64 / 2000.0))
                            .fold(f64::NEG_INFINITY, f64::max);
                        if top > best[side].0 {
                            best[side] = (top, step);
                        }
                    }
                }
                let t = &r.tower_tops[j].force;
                let peak = peak_of(t);
                let (fmax, fmin) = (best[0].0, -best[1].0);
                gap = gap
                    .max((t.static_exact_max.value - fmax).abs() / peak)
                    .max((t.static_exact_min.value - fmin).abs() / peak);
                // The displacement's statics are the flexibility times these.
                let f = test_flexibility(&bridge, j);
                let d = &r.tower_tops[j].displacement;
                assert!(
                    (d.static_exact_max.value - f * t.static_exact_max.value).abs()
                        < 1e-13 * f * peak
                );
            }
            gaps.push(gap);
        }
        eprintln!("{name}: exact static extremes vs FE (16, 32, 64 per span) {gaps:?}");
        assert!(
            gaps.windows(2).all(|w| w[1] < w[0] / 8.0),
            "{name}: {gaps:?}"
        );
        assert!(gaps[2] < 1e-7, "{name}: {gaps:?}");
    }
}

/// In the free window the force is `sum_m (H_p,j+1,m - H_p,j,m) q_m(t)` with `q_m` the undamped
/// free vibration from the exit state, computed apart, at every sample (1e-9 of the peak).
#[test]
fn free_tower_force_is_the_modal_sum() {
    let theory = paper(true, true);
    for (name, bridge) in variants() {
        let ms = engine_modes(&bridge, theory, 12);
        let load = MovingLoad::single(1.0, 20.0);
        let r = moving_load_response(
            &bridge,
            &theory,
            &ms,
            &load,
            &[mid_main_span(&bridge)],
            &options(),
        )
        .unwrap();
        let (tf, nf) = (r.forced_duration, r.forced_samples);
        let mut worst: f64 = 0.0;
        let mut checked = 0;
        for (j, t) in r.tower_tops.iter().enumerate() {
            let h = t.force.history.as_ref().unwrap();
            let peak = peak_of(&t.force);
            for (k, &time) in r.time.iter().enumerate().skip(nf - 1) {
                let tau = time - tf;
                let sum: f64 = ms
                    .iter()
                    .zip(&r.exit_state)
                    .map(|(m, [q, dq])| {
                        let w = m.omega;
                        (m.cable_force[j + 1] - m.cable_force[j])
                            * (q * (w * tau).cos() + dq / w * (w * tau).sin())
                    })
                    .sum();
                worst = worst.max((h.dynamic[k] - sum).abs() / peak);
                checked += 1;
            }
        }
        eprintln!("{name}: free tower force vs the modal sum {worst:e} of the peak");
        assert!(worst < 1e-9, "{name}: {worst:e}");
        assert!(checked > 100);
    }
}

/// The forced phase against Newmark's integration of the same modal equations (the cable-force
/// test's integrator): the closed form within half of Newmark's h vs h/2 difference of the finer
/// integration, at every forced sample.
#[test]
fn forced_tower_force_matches_newmark() {
    let theory = paper(true, true);
    let bridge = innoshima(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let ms = engine_modes(&bridge, theory, 12);
    let v = 20.0;
    let r = moving_load_response(
        &bridge,
        &theory,
        &ms,
        &MovingLoad::single(1.0, v),
        &[mid_main_span(&bridge)],
        &options(),
    )
    .unwrap();
    let nf = r.forced_samples;
    let dt = r.time[1] - r.time[0];
    let newmark = |j: usize, m: usize| -> Vec<f64> {
        let l = crate::cable_force::newmark_cable_force(&bridge, &ms, j, v, dt, nf, m);
        let rr = crate::cable_force::newmark_cable_force(&bridge, &ms, j + 1, v, dt, nf, m);
        rr.iter().zip(&l).map(|(a, b)| a - b).collect()
    };
    for (j, t) in r.tower_tops.iter().enumerate() {
        let h = &t.force.history.as_ref().unwrap().dynamic;
        let (coarse, fine) = (newmark(j, 20), newmark(j, 40));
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
        let peak = peak_of(&t.force);
        eprintln!(
            "tower {}: closed form vs Newmark {:e}, Newmark h vs h/2 {:e} (of the peak)",
            j + 1,
            gap / peak,
            spread / peak
        );
        assert!(spread < 1e-3 * peak, "{j}: {spread}");
        assert!(gap < 0.5 * spread, "{j}: {gap} vs {spread}");
    }
}

/// A speed sweep's tower tops are the single responses' at each speed (1e-9 of the peak), the
/// statics at alpha = 0.
#[test]
fn sweep_tower_tops_equal_single_responses() {
    use bridge_dynamics::engine::sweep::{SpeedGrid, sweep};
    let theory = paper(true, true);
    let bridge = innoshima(
        Girder::Continuous,
        Connection::Hinged,
        INNOSHIMA_TOWER_FORCE,
    );
    let ms = engine_modes(&bridge, theory, 12);
    let point = MeasuringPoint { span: 1, x: 385.0 };
    let opts = ResponseOptions {
        tower_tops: true,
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
    assert_eq!(s.tower_tops.len(), 2);
    assert!(s.cable_force.is_empty());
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
        assert!(r.cable_force.is_empty());
        for (st, rt) in s.tower_tops.iter().zip(&r.tower_tops) {
            for (sq, rq) in [
                (&st.displacement, &rt.displacement),
                (&st.force, &rt.force),
                (&st.base_moment, &rt.base_moment),
            ] {
                let peak = peak_of(rq);
                assert!((sq.max[k] - rq.max.value).abs() <= 1e-9 * peak, "v {v}");
                assert!((sq.min[k] - rq.min.value).abs() <= 1e-9 * peak, "v {v}");
                assert_eq!(sq.static_exact_max, rq.static_exact_max.value);
                assert_eq!(sq.static_exact_min, rq.static_exact_min.value);
                assert_eq!(sq.amplification.as_ref().map(|a| a[k]), rq.amplification);
            }
        }
    }
    let zero = SpeedGrid::Alpha {
        from: 0.0,
        to: 0.0,
        step: 0.1,
        span: 1,
    };
    let s0 = sweep(&bridge, &theory, &ms, &zero, &load, &[point], &opts).unwrap();
    for t in &s0.tower_tops {
        assert_eq!(
            (t.force.max[0], t.force.min[0]),
            (t.force.static_max, t.force.static_min)
        );
    }
}

/// The engine refuses tower tops without hinged saddles.
#[test]
fn engine_refuses_tower_tops_on_rollers() {
    let theory = paper(true, true);
    let bridge = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let ms = engine_modes(&bridge, theory, 4);
    let e = moving_load_response(
        &bridge,
        &theory,
        &ms,
        &MovingLoad::single(1.0, 20.0),
        &[mid_main_span(&bridge)],
        &options(),
    );
    assert!(e.is_err(), "{e:?}");
}

/// The towers enter the work estimate (a row each) and the output-size estimate (three
/// quantities, three series each).
#[test]
fn tower_tops_are_counted_in_the_estimates() {
    use bridge_dynamics::engine::response::response_seconds;
    use bridge_dynamics::http::dto::response::ResponseRequest;
    use bridge_dynamics::http::limits::response_values;
    use bridge_dynamics::http::pipeline::Format;
    let theory: Theory = paper(true, true);
    let bridge = innoshima(Girder::Hinged, Connection::Hinged, 0.0);
    let ms = engine_modes(&bridge, theory, 12);
    let load = MovingLoad::single(1.0, 20.0);
    let off = ResponseOptions::default();
    let on = ResponseOptions {
        tower_tops: true,
        ..Default::default()
    };
    let without = response_seconds(&bridge, &ms, 1, &load, &off).unwrap();
    let with = response_seconds(&bridge, &ms, 1, &load, &on).unwrap();
    // Two towers next to one point: at least 1.5 times the work.
    assert!(with > 1.5 * without, "{with} vs {without}");
    let mut body = example("innoshima-response");
    let req: ResponseRequest = serde_json::from_value(body.clone()).unwrap();
    let (a, samples) = (response_values(&req, Format::Json), 401 + 101);
    body["tower_tops"] = json!(true);
    let req: ResponseRequest = serde_json::from_value(body).unwrap();
    let b = response_values(&req, Format::Json);
    // Two towers, three quantities of three series each.
    assert!(b >= a + 2 * 3 * 3 * samples, "{b} vs {a}");
}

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

#[tokio::test]
async fn response_tower_tops_over_http() {
    let app = app();
    let mut body = example("innoshima-response");
    body["tower_tops"] = json!(true);
    body["cable_force"] = json!(true);
    let a = post_json(&app, "/response", &body).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let r = a.json();
    keys_in_schema(&r, "ResponseResult");
    let towers = r["tower_tops"].as_array().expect("tower_tops");
    assert_eq!(towers.len(), 2);
    let spans = r["cable_force"]["spans"].as_array().unwrap();
    let n = r["time"].as_array().unwrap().len();
    for (j, t) in towers.iter().enumerate() {
        keys_in_schema(t, "TowerTop");
        assert_eq!(t["tower"], json!(j + 1));
        let f = t["flexibility"].as_f64().unwrap();
        for q in ["displacement", "force", "base_moment"] {
            keys_in_schema(&t[q], "TowerTopValues");
            keys_in_schema(&t[q]["history"], "TowerTopHistory");
            for k in ["max", "min", "static_exact_max", "static_exact_min"] {
                assert!(t[q][k].is_number(), "{q} lacks {k}: {t}");
            }
            assert_eq!(t[q]["history"]["dynamic"].as_array().unwrap().len(), n);
        }
        // The HTTP force is the difference of the HTTP cable forces' histories.
        let h = |v: &serde_json::Value| -> Vec<f64> {
            v["history"]["dynamic"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        let (l, rr, force, disp) = (
            h(&spans[j]),
            h(&spans[j + 1]),
            h(&t["force"]),
            h(&t["displacement"]),
        );
        let peak = t["force"]["max"].as_f64().unwrap().abs();
        for k in 0..n {
            assert!((force[k] - (rr[k] - l[k])).abs() <= 1e-12 * peak);
            assert!((disp[k] - f * force[k]).abs() <= 1e-13 * f * peak);
        }
    }
    // Not asked: not there.
    body["tower_tops"] = json!(false);
    let a = post_json(&app, "/response", &body).await;
    assert_eq!(a.status, 200, "{}", a.text());
    assert!(a.json().get("tower_tops").is_none());
}

#[tokio::test]
async fn tower_tops_refusals() {
    let app = app();
    // Roller saddles: 422 at /tower_tops.
    let mut body = example("innoshima-response");
    body["tower_tops"] = json!(true);
    body["bridge"]["cable"]["connection"] = json!("roller");
    let a = post_json(&app, "/response", &body).await;
    a.problem(422);
    assert_eq!(
        a.pointers(),
        vec!["/tower_tops".to_string()],
        "{}",
        a.text()
    );
    // No cable at all: the same field.
    let mut nocable = example("innoshima-response");
    nocable["tower_tops"] = json!(true);
    nocable["bridge"].as_object_mut().unwrap().remove("cable");
    nocable["bridge"].as_object_mut().unwrap().remove("towers");
    let a = post_json(&app, "/response", &nocable).await;
    a.problem(422);
    assert!(
        a.pointers().contains(&"/tower_tops".to_string()),
        "{}",
        a.text()
    );
    // A misspelt field is an error, not a default; a non-boolean a 4xx; never a 5xx.
    for (k, v) in [
        ("tower_top", json!(true)),
        ("tower_tops", json!("yes")),
        ("tower_tops", json!(1)),
    ] {
        let mut b = example("innoshima-response");
        b[k] = v;
        let a = post_json(&app, "/response", &b).await;
        assert!(a.status.is_client_error(), "{k}: {}", a.status);
    }
    // A speed sweep on rollers: 422 at /tower_tops; on hinged saddles: the answer has them.
    let mut sweep = example("innoshima-sweep-alpha");
    sweep["alpha"] = json!({"from": 0.0, "to": 0.1, "step": 0.05});
    sweep["tower_tops"] = json!(true);
    let a = post_json(&app, "/sweep", &sweep).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let r = a.json();
    keys_in_schema(&r, "SpeedSweepResult");
    let towers = r["tower_tops"].as_array().expect("tower_tops");
    assert_eq!(towers.len(), 2);
    for t in towers {
        keys_in_schema(t, "SweepTowerTop");
        for q in ["displacement", "force", "base_moment"] {
            keys_in_schema(&t[q], "SweepTowerTopValues");
            assert_eq!(t[q]["max"].as_array().unwrap().len(), 3);
            assert_eq!(t[q]["max"][0], t[q]["static_max"]);
        }
    }
    sweep["bridge"]["cable"]["connection"] = json!("roller");
    let a = post_json(&app, "/sweep", &sweep).await;
    a.problem(422);
    assert_eq!(
        a.pointers(),
        vec!["/tower_tops".to_string()],
        "{}",
        a.text()
    );
    // An envelope on rollers: refused at the field too.
    let mut env = example("innoshima-hslm-envelope");
    env["tower_tops"] = json!(true);
    env["bridge"]["cable"]["connection"] = json!("roller");
    let a = post_json(&app, "/sweep", &env).await;
    a.problem(422);
    assert_eq!(
        a.pointers(),
        vec!["/tower_tops".to_string()],
        "{}",
        a.text()
    );
    // The study has no tower tops.
    let mut study = example("innoshima-section-study");
    study["tower_tops"] = json!(true);
    let a = post_json(&app, "/sweep", &study).await;
    assert!(a.status.is_client_error(), "{}", a.status);
    assert!(
        a.pointers().contains(&"/tower_tops".to_string()),
        "{}",
        a.text()
    );
}

/// The answer's tower displacements close the cable equations (7) of the modes: in the free
/// window, with `int eta_i dx = sum_m q_m(t) int V_m,i dx` (the exit state's free vibration, the
/// integrals by this crate's quadrature), `L_c,i/(E_c A_c) H_p,i - (w_i/H_w) int eta_i dx =
/// -delta_i-1 + delta_i` (tower `i - 1` left of span `i`, tower `i` right of it; none beyond the
/// anchorages) holds with the answer's `cable_force` and `displacement` histories, to 1e-8 of the
/// equation's largest term over the window: the displacement is the one the modes were computed
/// with (on this bridge the towers' displacements are most of `(w_i/H_w) int eta_i dx`, the
/// cable's own stretch a few per cent of it, so a wrong flexibility fails by far).
#[test]
fn displacements_close_the_cable_equations_of_the_modes() {
    let theory = paper(true, true);
    for (name, bridge) in variants() {
        let ms = engine_modes(&bridge, theory, 12);
        let load = MovingLoad::single(1.0, 20.0);
        let r = moving_load_response(
            &bridge,
            &theory,
            &ms,
            &load,
            &[mid_main_span(&bridge)],
            &options(),
        )
        .unwrap();
        let cable = bridge.cable().unwrap();
        let eca = cable.youngs_modulus * cable.area;
        let hw = cable.horizontal_tension;
        let n = bridge.spans().len();
        let integrals: Vec<Vec<f64>> = ms
            .iter()
            .map(|m| {
                (0..n)
                    .map(|i| span_integral(&bridge, &theory, m.omega, i, &m.spans[i]))
                    .collect()
            })
            .collect();
        let (tf, nf) = (r.forced_duration, r.forced_samples);
        let disp = |j: usize, k: usize| {
            r.tower_tops[j]
                .displacement
                .history
                .as_ref()
                .unwrap()
                .dynamic[k]
        };
        // Per span: the largest residual and the largest term over the window.
        let (mut residual, mut scale) = (vec![0.0f64; n], vec![0.0f64; n]);
        for (k, &time) in r.time.iter().enumerate().skip(nf - 1) {
            let tau = time - tf;
            for i in 0..n {
                let eta: f64 = ms
                    .iter()
                    .zip(&r.exit_state)
                    .zip(&integrals)
                    .map(|((m, [q, dq]), int)| {
                        let w = m.omega;
                        int[i] * (q * (w * tau).cos() + dq / w * (w * tau).sin())
                    })
                    .sum();
                let h = r.cable_force[i].history.as_ref().unwrap().dynamic[k];
                let (stretch, sag) = (
                    cable.segments[i].unwrap().virtual_length / eca * h,
                    bridge.spans()[i].dead_load / hw * eta,
                );
                let left = if i > 0 { disp(i - 1, k) } else { 0.0 };
                let right = if i + 1 < n { disp(i, k) } else { 0.0 };
                residual[i] = residual[i].max((stretch - sag - (right - left)).abs());
                scale[i] = scale[i].max(stretch.abs()).max(sag.abs());
            }
        }
        let worst = residual
            .iter()
            .zip(&scale)
            .map(|(r, s)| r / s)
            .fold(0.0, f64::max);
        eprintln!(
            "{name}: Eq. (7) with the answer's displacements, residual {worst:e} of its terms"
        );
        assert!(worst < 1e-8, "{name}: {worst:e}");
    }
}

/// Slow crossings (exact model): as the speed falls and modes are added, the dynamic extremes of
/// the tower force tend to the exact static ones (as the cable force's do), each step closer:
/// 0.61, 1.1e-2, 9.0e-3, 5.4e-4 of the static peak from (2 modes, 1 m/s) to (20 modes, 0.04 m/s).
#[test]
fn slow_crossing_tends_to_the_exact_static_extremes() {
    let theory = exact(true, true);
    let bridge = innoshima(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let opts = ResponseOptions {
        tower_tops: true,
        histories: false,
        free_window: FreeWindow::Seconds(0.0),
        ..Default::default()
    };
    let mut gaps = Vec::new();
    for (k, v) in [(2usize, 1.0), (6, 0.25), (12, 0.1), (20, 0.04)] {
        let ms = engine_modes(&bridge, theory, k);
        let load = MovingLoad::single(1.0, v);
        let r = moving_load_response(
            &bridge,
            &theory,
            &ms,
            &load,
            &[mid_main_span(&bridge)],
            &opts,
        )
        .unwrap();
        let f = &r.tower_tops[0].force;
        let peak = f.static_exact_max.value.max(-f.static_exact_min.value);
        gaps.push(
            ((f.max.value - f.static_exact_max.value)
                .abs()
                .max((f.min.value - f.static_exact_min.value).abs()))
                / peak,
        );
    }
    eprintln!("tower force slow crossing gaps {gaps:?}");
    assert!(gaps.windows(2).all(|w| w[1] < w[0]), "{gaps:?}");
    assert!(gaps[3] < 2e-3, "{gaps:?}");
}

/// The SVG answer draws the cable forces and the tower tops beside the points' histories.
#[tokio::test]
async fn tower_tops_in_the_svg() {
    let app = app();
    let mut body = example("innoshima-response");
    body["tower_tops"] = json!(true);
    body["cable_force"] = json!(true);
    let s = post_json(&app, "/response?format=svg", &body).await;
    assert_eq!(s.status, 200, "{}", s.text());
    let t = s.text();
    assert!(t.trim_end().ends_with("</svg>"));
    for want in [
        "Tower 1 top displacement",
        "Tower 2 top displacement",
        "Cable force H_p,3",
    ] {
        assert!(t.contains(want), "lacks {want}");
    }
    // Not asked: not drawn.
    let plain = post_json(&app, "/response?format=svg", &example("innoshima-response")).await;
    assert!(!plain.text().contains("Tower 1"));
}

/// The CSV answer carries each tower's nine series, equal to the JSON answer's histories (to the
/// last digit).
#[tokio::test]
async fn tower_tops_in_the_csv() {
    let app = app();
    let mut body = example("innoshima-response");
    body["tower_tops"] = json!(true);
    let j = post_json(&app, "/response", &body).await.json();
    let c = post_json(&app, "/response?format=csv", &body).await;
    assert_eq!(c.status, 200, "{}", c.text());
    let text = c.text();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let towers: Vec<&&str> = header.iter().filter(|h| h.starts_with("tower")).collect();
    assert_eq!(towers.len(), 2 * 9, "{header:?}");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(k, _)| header[*k].starts_with("tower"))
                .map(|(_, v)| v.parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), j["time"].as_array().unwrap().len());
    for (k, name) in towers.iter().enumerate() {
        let (t, rest) = name.strip_prefix("tower").unwrap().split_once('_').unwrap();
        let t: usize = t.parse().unwrap();
        let (q, series) = ["displacement", "force", "base_moment"]
            .iter()
            .find_map(|q| rest.strip_prefix(q).map(|s| (*q, &s[1..])))
            .unwrap();
        let want = &j["tower_tops"][t - 1][q]["history"][series];
        for (i, row) in rows.iter().enumerate() {
            // (serde_json's default parser may be an ulp off the written text.)
            let w = want[i].as_f64().unwrap();
            assert!(
                (row[k] - w).abs() <= 4e-16 * w.abs(),
                "{name} row {i}: {} vs {w}",
                row[k]
            );
        }
    }
}
