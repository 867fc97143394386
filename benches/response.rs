//! Moving-load engine benchmarks: one crossing of Innoshima (12 modes, one point, full history),
//! the paper's 161-speed alpha sweep including the modes, and HSLM-A1..A10 over 100 speeds.

use bridge_dynamics::engine::response::{
    MeasuringPoint, MovingLoad, ResponseOptions, SectionSpacing, moving_load_response,
    section_points,
};
use bridge_dynamics::engine::sweep::{SpeedGrid, paper_alpha_grid, sweep};
use bridge_dynamics::engine::trains::{builtin_for, builtin_names, envelope};
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::innoshima;
use bridge_dynamics::model::{Bridge, BridgeInput, Connection, Girder, Span, Theory};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// The server's allocator (see `src/main.rs`): the engine is timed as the service runs it.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn twelve() -> ModeLimit {
    ModeLimit {
        max_modes: Some(12),
        max_omega: None,
    }
}

fn single_crossing(c: &mut Criterion) {
    let b = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let th = Theory::default();
    let modes = natural_modes(&b, th, twelve()).unwrap().modes;
    let pt = [MeasuringPoint { span: 1, x: 385.0 }];
    let opts = ResponseOptions::default();
    c.bench_function("innoshima_12_modes_one_speed_history", |bch| {
        bch.iter(|| {
            moving_load_response(
                &b,
                &th,
                black_box(&modes),
                &MovingLoad::single(1.0, 20.0),
                &pt,
                &opts,
            )
            .unwrap()
        })
    });
}

fn alpha_sweep(c: &mut Criterion) {
    let b = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let th = Theory::default();
    let pt = [MeasuringPoint { span: 1, x: 385.0 }];
    let opts = ResponseOptions {
        histories: false,
        ..Default::default()
    };
    c.bench_function("innoshima_161_alpha_sweep_with_modes", |bch| {
        bch.iter(|| {
            let modes = natural_modes(black_box(&b), th, twelve()).unwrap().modes;
            sweep(
                &b,
                &th,
                &modes,
                &paper_alpha_grid(1),
                &MovingLoad::single(1.0, 1.0),
                &pt,
                &opts,
            )
            .unwrap()
        })
    });
}

fn railway_span() -> Bridge {
    // A 25 m composite railway span in kN and m (EI = 1.0e7 kN m^2, 150 kN/m).
    Bridge::new(BridgeInput {
        name: Some("25 m span".into()),
        units: Some("kN, m, s".into()),
        force_unit: Some("kN".into()),
        gravity: 9.81,
        girder: Girder::Hinged,
        spans: vec![Span {
            length: 25.0,
            dead_load: 150.0,
            youngs_modulus: 2.1e8,
            shear_modulus: 8.1e7,
            moment_of_inertia: 1.0e7 / 2.1e8,
            area: 1.0,
            shear_coefficient: 0.5,
        }],
        cable: None,
        towers: None,
        suspended: None,
        supports: None,
        ends: Default::default(),
    })
    .unwrap()
}

fn hslm(c: &mut Criterion) {
    let b = railway_span();
    let th = Theory::bernoulli_euler();
    // EN 1990 A2: modes up to 30 Hz.
    let modes = natural_modes(
        &b,
        th,
        ModeLimit {
            max_modes: None,
            max_omega: Some(2.0 * std::f64::consts::PI * 30.0),
        },
    )
    .unwrap()
    .modes;
    let trains: Vec<_> = builtin_names()
        .iter()
        .map(|n| builtin_for(&b, n).unwrap())
        .collect();
    let speeds: Vec<f64> = (0..100).map(|k| 40.0 + k as f64 * 0.75).collect();
    let pt = [MeasuringPoint { span: 0, x: 12.5 }];
    let opts = ResponseOptions {
        histories: false,
        free_window: bridge_dynamics::engine::response::FreeWindow::Periods(0.0),
        ..Default::default()
    };
    let mut g = c.benchmark_group("hslm");
    g.sample_size(10);
    g.bench_function("hslm_a1_a10_100_speeds", |bch| {
        bch.iter(|| envelope(&b, &th, black_box(&modes), &trains, &speeds, &pt, &opts).unwrap())
    });
    g.finish();
}

/// Issue 10's speed target: the paper's bridge, 12 modes, one force at 20 m/s, 41 sections per
/// span (123), all quantities, the cable force and the support rotations; one crossing
/// (statics included), and a
/// sweep of 20 speeds (its statics shared: the cost per crossing).
fn sections(c: &mut Criterion) {
    let b = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let th = Theory::default();
    let modes = natural_modes(&b, th, twelve()).unwrap().modes;
    let pt = [MeasuringPoint { span: 1, x: 385.0 }];
    let opts = ResponseOptions {
        histories: false,
        moments: true,
        accelerations: true,
        cable_force: true,
        support_rotations: true,
        sections: section_points(&b, SectionSpacing::PerSpan(41)).unwrap(),
        ..Default::default()
    };
    let mut g = c.benchmark_group("sections");
    g.sample_size(20);
    g.bench_function("innoshima_12_modes_123_sections_one_crossing", |bch| {
        bch.iter(|| {
            moving_load_response(
                &b,
                &th,
                black_box(&modes),
                &MovingLoad::single(1.0, 20.0),
                &pt,
                &opts,
            )
            .unwrap()
        })
    });
    g.bench_function("innoshima_12_modes_123_sections_20_speeds", |bch| {
        bch.iter(|| {
            sweep(
                &b,
                &th,
                black_box(&modes),
                &SpeedGrid::Speeds {
                    from: 11.0,
                    to: 30.0,
                    step: 1.0,
                },
                &MovingLoad::single(1.0, 1.0),
                &pt,
                &opts,
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, single_crossing, alpha_sweep, hslm, sections);
criterion_main!(benches);
