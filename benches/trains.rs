//! Train benchmarks on the paper's bridge in kN (hinged girder, hinged saddles, tower axial
//! force), 9 points (1/8..7/8 of the main span and the side spans' middles), accelerations on,
//! 0.5 % damping: one HSLM-A1 crossing and one single force with every mode to 30 Hz (267
//! modes), and the whole HSLM-A envelope (ten trains, 40..=100 m/s step 1) with 12 modes,
//! the modes included.

use bridge_dynamics::engine::response::{
    Damping, MeasuringPoint, MovingLoad, ResponseOptions, moving_load_response,
};
use bridge_dynamics::engine::trains::{builtin_for, builtin_names, envelope};
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

/// The server's allocator (see `src/main.rs`): the engine is timed as the service runs it.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn bridge() -> Bridge {
    innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE)
}

/// 1/8..7/8 of the main span, then the side spans' middles.
fn points() -> Vec<MeasuringPoint> {
    bridge_dynamics::examples::innoshima_hslm_points()
}

fn options() -> ResponseOptions {
    ResponseOptions {
        histories: false,
        accelerations: true,
        damping: Damping::Ratio(0.005),
        cost_limit: f64::MAX,
        ..Default::default()
    }
}

fn crossings(c: &mut Criterion) {
    let b = bridge();
    let th = Theory::default();
    // EN 1990 A2: every mode to 30 Hz (267 modes).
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
    assert_eq!(modes.len(), 267);
    let pts = points();
    let opts = options();
    let train = MovingLoad {
        patch: None,
        axles: builtin_for(&b, "HSLM-A1").unwrap().axles,
        speed: 60.0,
    };
    let single = MovingLoad::single(195.0, 60.0);
    let mut g = c.benchmark_group("trains");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("hslm_a1_267_modes_9_points", |bch| {
        bch.iter(|| moving_load_response(&b, &th, black_box(&modes), &train, &pts, &opts).unwrap())
    });
    g.bench_function("single_force_267_modes_9_points", |bch| {
        bch.iter(|| moving_load_response(&b, &th, black_box(&modes), &single, &pts, &opts).unwrap())
    });
    g.finish();
}

fn hslm_envelope(c: &mut Criterion) {
    let b = bridge();
    let th = Theory::default();
    let pts = points();
    let opts = options();
    let trains: Vec<_> = builtin_names()
        .iter()
        .map(|n| builtin_for(&b, n).unwrap())
        .collect();
    assert_eq!(trains.len(), 10);
    let speeds: Vec<f64> = (40..=100).map(f64::from).collect();
    let limit = ModeLimit {
        max_modes: Some(12),
        max_omega: None,
    };
    let mut g = c.benchmark_group("trains");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    g.bench_function("hslm_envelope_12_modes", |bch| {
        bch.iter(|| {
            let modes = natural_modes(black_box(&b), th, limit).unwrap().modes;
            envelope(&b, &th, &modes, &trains, &speeds, &pts, &opts).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, crossings, hslm_envelope);
criterion_main!(benches);
