//! Free-vibration benchmarks: Innoshima, all twelve cases of Table 3 (girder x connection x
//! model), the first 50 and 200 modes with shapes, and frequencies alone.

use bridge_dynamics::engine::modes::Solver;
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
use bridge_dynamics::model::{Connection, Girder, GirderModel, Theory};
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

criterion_group!(benches, modes);
criterion_main!(benches);
