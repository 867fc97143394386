use bridge_dynamics::engine::{ModeLimit, Symmetry, natural_modes};
use bridge_dynamics::examples::innoshima;
use bridge_dynamics::model::{Connection, Girder, GirderModel, Theory};
fn main() {
    for model in [GirderModel::Paper, GirderModel::Exact] {
        for g in [Girder::Hinged, Girder::Continuous] {
            for (c, n) in [
                (Connection::Roller, 0.0),
                (Connection::Hinged, 0.0),
                (Connection::Hinged, 10455.6),
            ] {
                let b = innoshima(g, c, n);
                let th = Theory {
                    model,
                    ..Theory::default()
                };
                let t0 = std::time::Instant::now();
                let s = natural_modes(
                    &b,
                    th,
                    ModeLimit {
                        max_modes: Some(50),
                        max_omega: None,
                    },
                )
                .unwrap();
                let dt = t0.elapsed();
                let fam = |sy| {
                    s.modes
                        .iter()
                        .filter(|m| m.symmetry == sy)
                        .take(6)
                        .map(|m| format!("{:.4}", m.period()))
                        .collect::<Vec<_>>()
                        .join(" ")
                };
                println!(
                    "{model:?} {g:?} {c:?} N={n}: {:?} ({} modes)\n  A: {}\n  S: {}",
                    dt,
                    s.modes.len(),
                    fam(Symmetry::Antisymmetric),
                    fam(Symmetry::Symmetric)
                );
                let t0 = std::time::Instant::now();
                let s = natural_modes(
                    &b,
                    th,
                    ModeLimit {
                        max_modes: Some(200),
                        max_omega: None,
                    },
                )
                .unwrap();
                let solver = bridge_dynamics::engine::modes::Solver::new(&b, th);
                let t1 = std::time::Instant::now();
                let f = solver
                    .frequencies(ModeLimit {
                        max_modes: Some(200),
                        max_omega: None,
                    })
                    .unwrap();
                println!("  200 freqs only: {:?} ({})", t1.elapsed(), f.len());
                println!(
                    "  200 modes: {:?}, top period {:.5}, max residual {:.1e}",
                    t0.elapsed(),
                    s.modes.last().unwrap().period(),
                    s.modes.iter().map(|m| m.residual).fold(0.0, f64::max)
                );
            }
        }
    }
}
#[allow(dead_code)]
fn roots_only() {}
