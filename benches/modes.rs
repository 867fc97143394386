//! Free-vibration benchmarks: Innoshima, all twelve cases of Table 3 (girder x connection x
//! model), the first 50 and 200 modes with shapes, and frequencies alone; and bridges as built
//! (issue 11): the main span alone with backstays, one side span unsuspended, five spans with
//! approach spans on piers, and the paper's bridge on elastic bearings with clamped ends.

use bridge_dynamics::engine::modes::Solver;
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima, innoshima_input};
use bridge_dynamics::model::{
    Backstay, Bridge, CableSegmentInput, Connection, End, Ends, Girder, GirderModel, SupportInput,
    Theory,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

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

/// The bridges as built, each from the paper's data with hinged saddles and `N != 0`.
fn as_built() -> Vec<(&'static str, Bridge)> {
    let base = innoshima_input(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let tower = base.towers.as_ref().unwrap()[0].unwrap();
    let segments = base.cable.as_ref().unwrap().segments.clone().unwrap();
    let mut single = base.clone();
    single.spans = vec![base.spans[1]];
    single.towers = None;
    let cable = single.cable.as_mut().unwrap();
    cable.segments = Some(vec![segments[1]]);
    let backstay = Some(Backstay {
        virtual_length: 292.93,
        tower: Some(tower),
    });
    cable.backstays = [backstay, backstay];
    let mut one_side = base.clone();
    one_side.suspended = Some(vec![true, true, false]);
    one_side.cable.as_mut().unwrap().segments.as_mut().unwrap()[2] = Some(CableSegmentInput {
        chord_slope: Some(-0.32398),
        ..CableSegmentInput::default()
    });
    let mut five = base.clone();
    let mut approach = base.spans[0];
    approach.length = 60.0;
    five.spans = vec![
        approach,
        base.spans[0],
        base.spans[1],
        base.spans[2],
        approach,
    ];
    five.suspended = Some(vec![false, true, true, true, false]);
    five.cable.as_mut().unwrap().segments =
        Some(vec![None, segments[0], segments[1], segments[2], None]);
    five.towers = Some(vec![None, Some(tower), Some(tower), None]);
    let continuous = SupportInput {
        girder: Some(Girder::Continuous),
        stiffness: None,
    };
    five.supports = Some(vec![
        continuous,
        SupportInput::default(),
        SupportInput::default(),
        continuous,
    ]);
    let mut bearings = base.clone();
    bearings.girder = Girder::Continuous;
    let bearing = SupportInput {
        girder: None,
        stiffness: Some(5e4),
    };
    bearings.supports = Some(vec![bearing, bearing]);
    bearings.ends = Ends {
        left: End::Clamped,
        right: End::Clamped,
    };
    [
        ("single-span-backstays", single),
        ("three-span-one-side-unsuspended", one_side),
        ("five-span-with-approaches", five),
        ("bearings-clamped-ends", bearings),
    ]
    .into_iter()
    .map(|(name, input)| (name, Bridge::new(input).expect("a valid bridge")))
    .collect()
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
