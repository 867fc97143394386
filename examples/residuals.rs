use bridge_dynamics::engine::{ModeLimit, frequency::simply_supported_frequencies, natural_modes};
use bridge_dynamics::examples::innoshima;
use bridge_dynamics::model::{Connection, Girder, GirderModel, Theory};
fn main() {
    let b = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let th = Theory {
        model: GirderModel::Exact,
        ..Theory::default()
    };
    let s = natural_modes(
        &b,
        th,
        ModeLimit {
            max_modes: Some(200),
            max_omega: None,
        },
    )
    .unwrap();
    for m in &s.modes {
        if m.residual > 1e-10 {
            println!(
                "{} {:.12} {:?} {:?} {:.2e} H={:?}",
                m.order, m.omega, m.symmetry, m.group, m.residual, m.cable_force
            );
            for i in 0..3 {
                for (w, n) in simply_supported_frequencies(&b, i, &th, m.omega * 1.01) {
                    if (w / m.omega - 1.0).abs() < 1e-3 {
                        println!("   span {i} n={n} w={w:.12}");
                    }
                }
            }
        }
    }
}
