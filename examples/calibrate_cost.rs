//! The work estimate (core-seconds) against the measured time of single crossings on one core,
//! and of train envelopes (all ten HSLM-A trains, the refinement of the critical speeds
//! included) run on a pool of one thread: `calibrate_cost` prints one row per case,
//! `estimate / measured` last. The time measured is the computing thread's CPU time (the best
//! of three for a crossing), so that other work on the machine does not inflate it.
use bridge_dynamics::engine::response::{
    Damping, MovingLoad, ResponseOptions, envelope_seconds, moving_load_response, response_seconds,
};
use bridge_dynamics::engine::trains::{Distribution, builtin_for, builtin_names, envelope};
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
use bridge_dynamics::model::{Connection, Girder, Theory};
use cpu_time::ThreadTime;

fn main() {
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let all = natural_modes(
        &b,
        th,
        ModeLimit {
            max_modes: None,
            max_omega: Some(2.0 * std::f64::consts::PI * 30.0),
        },
    )
    .unwrap()
    .modes;
    let nine = bridge_dynamics::examples::innoshima_hslm_points();
    let train = builtin_for(&b, "HSLM-A1").unwrap();
    println!("modes points load speed acc | estimate s | measured s | ratio");
    // Every case runs on a pool of one thread, its time that thread's.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    // `calibrate_cost sections`: the cases with sections along the girder only.
    if std::env::args().any(|a| a == "sections") {
        return sections(&b, &th, &all, &nine, &one);
    }
    // `calibrate_cost polynomial`: modes with polynomial parts only.
    if std::env::args().any(|a| a == "polynomial") {
        return polynomial(&one);
    }
    // `calibrate_cost envelopes`: the envelopes only.
    let singles = !std::env::args().any(|a| a == "envelopes");
    for &n in [12usize, 50, 100, 267].iter().filter(|_| singles) {
        let modes = &all[..n];
        for &np in &[1usize, 9] {
            let spread = |rail: Option<f64>, patch: Option<f64>| Distribution {
                rail_support_spacing: rail,
                patch_length: patch,
            };
            for (name, axles, track) in [
                ("single", vec![train.axles[0]], spread(None, None)),
                ("HSLM-A1", train.axles.clone(), spread(None, None)),
                ("HSLM-A1/rail", train.axles.clone(), spread(Some(0.6), None)),
                (
                    "HSLM-A1/patch",
                    train.axles.clone(),
                    spread(None, Some(0.6)),
                ),
                (
                    "HSLM-A1/both",
                    train.axles.clone(),
                    spread(Some(0.6), Some(0.6)),
                ),
            ] {
                for &(v, acc) in &[(40.0, true), (60.0, true), (100.0, false)] {
                    let load: MovingLoad = track.load(&axles, v).unwrap();
                    let opts = ResponseOptions {
                        histories: false,
                        accelerations: acc,
                        damping: Damping::Ratio(0.005),
                        cost_limit: f64::INFINITY,
                        ..Default::default()
                    };
                    let est = response_seconds(&b, modes, np, &load, &opts).unwrap();
                    let best = best_of_three(&one, || {
                        moving_load_response(&b, &th, modes, &load, &nine[..np], &opts).unwrap();
                    });
                    println!(
                        "{n} {np} {name} {v} {acc} | {est:.4} | {best:.4} | {:.2}",
                        est / best
                    );
                }
            }
        }
    }
    // Envelopes: HSLM-A1..A10 over 40-100 m/s in 10 m/s steps, 9 points, accelerations.
    let trains: Vec<_> = builtin_names()
        .iter()
        .map(|t| builtin_for(&b, t).unwrap())
        .collect();
    // The speeds of `innoshima-hslm-envelope`: 40-100 m/s in 1 m/s steps.
    let speeds: Vec<f64> = (0..=60).map(|k| 40.0 + k as f64).collect();
    // Each also with the cable forces, the tower tops and the support rotations ("+rows"),
    // whose crossings march their whole free window.
    for &n in &[12usize, 50, 100, 267] {
        for rows in [false, true] {
            let modes = &all[..n];
            let opts = ResponseOptions {
                histories: false,
                accelerations: true,
                damping: Damping::Ratio(0.005),
                cost_limit: f64::INFINITY,
                cable_force: rows,
                tower_tops: rows,
                support_rotations: rows,
                ..Default::default()
            };
            let loads: Vec<MovingLoad> = trains.iter().map(|t| t.at(speeds[0])).collect();
            let est = envelope_seconds(&b, modes, nine.len(), &loads, &speeds, &opts).unwrap();
            let took = one.install(|| {
                let t = ThreadTime::now();
                envelope(&b, &th, modes, &trains, &speeds, &nine, &opts).unwrap();
                t.elapsed().as_secs_f64()
            });
            let what = if rows { "envelope+rows" } else { "envelope" };
            println!(
                "{n} 9 {what} 40-100 true | {est:.4} | {took:.4} | {:.2}",
                est / took
            );
        }
    }
}

/// The cases with sections along the girder (issue 10): single crossings of one force and of
/// HSLM-A1 with 11 and 41 sections per span, the cable force and the support rotations (the
/// benchmark's outputs), and the train envelope with 41 per span.
fn sections(
    b: &bridge_dynamics::model::Bridge,
    th: &Theory,
    all: &[bridge_dynamics::engine::modes::Mode],
    nine: &[bridge_dynamics::engine::response::MeasuringPoint],
    one: &rayon::ThreadPool,
) {
    use bridge_dynamics::engine::response::{SectionSpacing, section_points};
    let train = builtin_for(b, "HSLM-A1").unwrap();
    let options = |per_span: usize| ResponseOptions {
        histories: false,
        accelerations: true,
        damping: Damping::Ratio(0.005),
        cost_limit: f64::INFINITY,
        cable_force: true,
        support_rotations: true,
        sections: section_points(b, SectionSpacing::PerSpan(per_span)).unwrap(),
        ..Default::default()
    };
    for &n in &[12usize, 50, 100, 267] {
        let modes = &all[..n];
        for per_span in [11usize, 41] {
            let opts = options(per_span);
            for (name, axles) in [
                ("single", vec![train.axles[0]]),
                ("HSLM-A1", train.axles.clone()),
            ] {
                for v in [20.0, 60.0, 100.0] {
                    let load = MovingLoad {
                        axles: axles.clone(),
                        speed: v,
                        patch: None,
                    };
                    let est = response_seconds(b, modes, 1, &load, &opts).unwrap();
                    // `ESTIMATES=1`: the estimates alone.
                    if std::env::var("ESTIMATES").is_ok() {
                        println!("{n} 1+{per_span}/span {name} {v} true | {est:.4} | - | -");
                        continue;
                    }
                    let best = best_of_three(one, || {
                        moving_load_response(b, th, modes, &load, &nine[..1], &opts).unwrap();
                    });
                    println!(
                        "{n} 1+{per_span}/span {name} {v} true | {est:.4} | {best:.4} | {:.2}",
                        est / best
                    );
                }
            }
        }
    }
    let trains: Vec<_> = builtin_names()
        .iter()
        .map(|t| builtin_for(b, t).unwrap())
        .collect();
    let speeds: Vec<f64> = (0..=60).map(|k| 40.0 + k as f64).collect();
    for &n in &[12usize, 50, 267] {
        let modes = &all[..n];
        let opts = options(41);
        let loads: Vec<MovingLoad> = trains.iter().map(|t| t.at(speeds[0])).collect();
        let est = envelope_seconds(b, modes, nine.len(), &loads, &speeds, &opts).unwrap();
        if std::env::var("ESTIMATES").is_ok() {
            println!("{n} 9+41/span envelope 40-100 true | {est:.4} | - | -");
            continue;
        }
        let took = one.install(|| {
            let t = ThreadTime::now();
            envelope(b, th, modes, &trains, &speeds, nine, &opts).unwrap();
            t.elapsed().as_secs_f64()
        });
        println!(
            "{n} 9+41/span envelope 40-100 true | {est:.4} | {took:.4} | {:.2}",
            est / took
        );
    }
}

/// Modes whose shapes have polynomial parts (near-degenerate bases: a girder almost without
/// shear stiffness, `G = 1 kPa`, as schemathesis generated it): one 770 m span, 12 modes,
/// HSLM-A1 at three speeds, then the ten trains at the 31 speeds of its alpha grid.
fn polynomial(one: &rayon::ThreadPool) {
    use bridge_dynamics::engine::response::MeasuringPoint;
    use bridge_dynamics::model::{Bridge, BridgeInput, Span};
    let b = Bridge::new(BridgeInput {
        name: None,
        units: Some("kN, m, s".into()),
        force_unit: Some("kN".into()),
        gravity: 9.81,
        girder: Girder::Hinged,
        spans: vec![Span {
            length: 770.0,
            dead_load: 20.31,
            youngs_modulus: 2.1e7,
            shear_modulus: 1.0,
            moment_of_inertia: 4.904,
            area: 0.0827121,
            shear_coefficient: 0.518519,
        }],
        suspended: Some(vec![false]),
        cable: None,
        towers: None,
        supports: None,
        ends: Default::default(),
    })
    .unwrap();
    let th = Theory::default();
    let limit = ModeLimit {
        max_modes: Some(12),
        max_omega: None,
    };
    let modes = natural_modes(&b, th, limit).unwrap().modes;
    // `POINTS=n`: n points along the span (1: the generated request's, 12.5 m in); `ACC=0`:
    // no accelerations.
    let n: usize = std::env::var("POINTS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(1);
    let point: Vec<MeasuringPoint> = (0..n)
        .map(|k| MeasuringPoint {
            span: 0,
            x: if n == 1 {
                12.5
            } else {
                770.0 * (k + 1) as f64 / (n + 1) as f64
            },
        })
        .collect();
    let opts = ResponseOptions {
        histories: false,
        accelerations: std::env::var("ACC").map_or(true, |a| a != "0"),
        damping: Damping::Ratio(0.02),
        cost_limit: f64::INFINITY,
        ..Default::default()
    };
    let train = builtin_for(&b, "HSLM-A1").unwrap();
    for v in [6.0, 10.0, 40.0] {
        let load = train.at(v);
        let est = response_seconds(&b, &modes, n, &load, &opts).unwrap();
        let best = best_of_three(one, || {
            moving_load_response(&b, &th, &modes, &load, &point, &opts).unwrap();
        });
        println!(
            "12 {n} HSLM-A1 {v} {} | {est:.4} | {best:.4} | {:.2}",
            opts.accelerations,
            est / best
        );
    }
    let trains: Vec<_> = builtin_names()
        .iter()
        .map(|t| builtin_for(&b, t).unwrap())
        .collect();
    let speeds: Vec<f64> = (0..=30).map(|k| 5.757 + 0.2878 * k as f64).collect();
    let loads: Vec<MovingLoad> = trains.iter().map(|t| t.at(speeds[0])).collect();
    let est = envelope_seconds(&b, &modes, n, &loads, &speeds, &opts).unwrap();
    if std::env::var("ESTIMATES").is_ok() {
        println!(
            "12 {n} envelope 5.8-14.4 {} | {est:.4} | - | -",
            opts.accelerations
        );
        return;
    }
    let took = one.install(|| {
        let t = ThreadTime::now();
        envelope(&b, &th, &modes, &trains, &speeds, &point, &opts).unwrap();
        t.elapsed().as_secs_f64()
    });
    println!(
        "12 {n} envelope 5.8-14.4 {} | {est:.4} | {took:.4} | {:.2}",
        opts.accelerations,
        est / took
    );
}

/// The least thread CPU time of three runs of `run` on the pool `one` of one thread (a
/// crossing's statics run beside its march, on the pool: all of it on that thread).
fn best_of_three(one: &rayon::ThreadPool, run: impl Fn() + Send + Sync) -> f64 {
    one.install(|| {
        (0..3)
            .map(|_| {
                let t = ThreadTime::now();
                run();
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    })
}
