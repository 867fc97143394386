//! Repeats one 200-mode solve, for profilers.
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::innoshima;
use bridge_dynamics::model::{Connection, Girder, Theory};
fn main() {
    let b = innoshima(Girder::Hinged, Connection::Hinged, 10455.6);
    let mut n = 0;
    for _ in 0..20 {
        n += natural_modes(
            &b,
            Theory::default(),
            ModeLimit {
                max_modes: Some(200),
                max_omega: None,
            },
        )
        .unwrap()
        .modes
        .len();
    }
    println!("{n}");
}
