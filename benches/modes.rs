//! Free-vibration benchmarks: Innoshima, all twelve cases of Table 3 (girder x connection x
//! model), the first 50 and 200 modes with shapes, and frequencies alone; and bridges as built
//! (issue 11): the three served examples (the main span alone with backstays, one side span
//! unsuspended, five spans with approach spans on piers) and the paper's bridge on elastic
//! bearings with clamped ends.

use bridge_dynamics::engine::modes::Solver;
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima, innoshima_input};
use bridge_dynamics::http::dto::bridge::BridgeDto;
use bridge_dynamics::model::{
    Bridge, BridgeInput, Connection, End, Ends, Girder, GirderModel, SupportInput, Theory,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// The server's allocator (see `src/main.rs`): the engine is timed as the service runs it.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn cases() -> Vec<(String, bridge_dynamics::model::Bridge, Theory)> {
    let mut out = Vec::new();
    for model in [GirderModel::Paper, GirderModel::Exact] {
        for girder in [Girder::Hinged, Girder::Continuous] {
            for (name, connection, n) in [
                ("roller", Connection::Roller, 0.0),
                ("hinged-n0", Connection::Hinged, 0.0),
                ("hinged-n", Connection::Hinged, INNOSHIMA_TOWER_FORCE),
            ] {
                let theory = Theory {
                    model,
                    ..Theory::default()
                };
                out.push((
                    format!("{model:?}-{girder:?}-{name}").to_lowercase(),
                    innoshima(girder, connection, n),
                    theory,
                ));
            }
        }
    }
    out
}

fn modes(c: &mut Criterion) {
    let mut group = c.benchmark_group("modes");
    group.sample_size(20);
    for (name, bridge, theory) in cases() {
        for k in [50usize, 200] {
            let limit = ModeLimit {
                max_modes: Some(k),
                max_omega: None,
            };
            group.bench_function(format!("{name}/{k}"), |b| {
                b.iter(|| black_box(natural_modes(&bridge, theory, limit).unwrap().modes.len()))
            });
        }
        let limit = ModeLimit {
            max_modes: Some(200),
            max_omega: None,
        };
        group.bench_function(format!("{name}/200-frequencies-only"), |b| {
            b.iter(|| {
                black_box(
                    Solver::new(&bridge, theory)
                        .frequencies(limit)
                        .unwrap()
                        .len(),
                )
            })
        });
    }
    group.finish();
}

/// The bridges as built: the three served examples (`GET /examples/{name}`) as `/modes`
/// validates them, and the paper's bridge on bearings with clamped ends.
fn as_built() -> Vec<(&'static str, Bridge)> {
    let served = |name: &str| {
        let body = &bridge_dynamics::http::examples::get(name)
            .expect("a served example")
            .body;
        let dto: BridgeDto = serde_json::from_value(body["bridge"].clone()).expect("its bridge");
        Bridge::new(BridgeInput::from(&dto)).expect("a valid bridge")
    };
    let mut bearings = innoshima_input(
        Girder::Continuous,
        Connection::Hinged,
        INNOSHIMA_TOWER_FORCE,
    );
    let bearing = SupportInput {
        girder: None,
        stiffness: Some(5e4),
    };
    bearings.supports = Some(vec![bearing, bearing]);
    bearings.ends = Ends {
        left: End::Clamped,
        right: End::Clamped,
    };
    vec![
        ("single-span-backstays", served("single-span-backstays")),
        (
            "three-span-one-side-unsuspended",
            served("three-span-one-side-unsuspended"),
        ),
        (
            "five-span-with-approaches",
            served("five-span-with-approaches"),
        ),
        (
            "bearings-clamped-ends",
            Bridge::new(bearings).expect("a valid bridge"),
        ),
    ]
}

fn modes_as_built(c: &mut Criterion) {
    let mut group = c.benchmark_group("as-built");
    group.sample_size(20);
    let limit = ModeLimit {
        max_modes: Some(50),
        max_omega: None,
    };
    for (name, bridge) in as_built() {
        for model in [GirderModel::Paper, GirderModel::Exact] {
            let theory = Theory {
                model,
                ..Theory::default()
            };
            let label = format!("{name}/{model:?}/50").to_lowercase();
            group.bench_function(label, |b| {
                b.iter(|| black_box(natural_modes(&bridge, theory, limit).unwrap().modes.len()))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, modes, modes_as_built);
criterion_main!(benches);
