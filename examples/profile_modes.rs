//! Repeats one 200-mode solve, for profilers: `profile_modes [freq]`.
use bridge_dynamics::engine::modes::Solver;
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::innoshima;
use bridge_dynamics::model::{Connection, Girder, Theory};
fn main() {
    let b = innoshima(Girder::Continuous, Connection::Hinged, 10455.6);
    let limit = ModeLimit {
        max_modes: Some(200),
        max_omega: None,
    };
    let freq_only = std::env::args().nth(1).is_some();
    let mut n = 0;
    for _ in 0..50 {
        n += if freq_only {
            Solver::new(&b, Theory::default())
                .frequencies(limit)
                .unwrap()
                .len()
        } else {
            natural_modes(&b, Theory::default(), limit)
                .unwrap()
                .modes
                .len()
        };
    }
    println!("{n}");
}
