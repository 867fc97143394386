//! Times one train crossing against one single force on the paper's bridge in kN with every
//! mode to 30 Hz and 9 points, and the same train with the track's load distributions of
//! EN 1991-2 6.3.6 (rail supports 0.6 m apart, patches of 0.6 m, both):
//! `profile_trains [modes] [speed] [reps]`.
use bridge_dynamics::engine::response::{
    Damping, MovingLoad, ResponseOptions, moving_load_response,
};
use bridge_dynamics::engine::trains::{Distribution, builtin_for};
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
use bridge_dynamics::model::{Connection, Girder, Theory};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(267);
    let v: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(60.0);
    let reps: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(3);
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let t0 = Instant::now();
    let modes = natural_modes(
        &b,
        th,
        ModeLimit {
            max_modes: Some(n),
            max_omega: None,
        },
    )
    .unwrap()
    .modes;
    println!(
        "{} modes to {:.2} Hz in {:.1} ms",
        modes.len(),
        modes.last().unwrap().frequency(),
        t0.elapsed().as_secs_f64() * 1e3
    );
    let pts = bridge_dynamics::examples::innoshima_hslm_points();
    let opts = ResponseOptions {
        histories: false,
        accelerations: true,
        damping: Damping::Ratio(0.005),
        cost_limit: f64::INFINITY,
        ..Default::default()
    };
    let train = builtin_for(&b, "HSLM-A1").unwrap();
    let spread = |rail: Option<f64>, patch: Option<f64>| {
        Distribution {
            rail_support_spacing: rail,
            patch_length: patch,
        }
        .load(&train.axles, v)
        .unwrap()
    };
    for (name, load) in [
        ("single", MovingLoad::single(195.0, v)),
        ("HSLM-A1", spread(None, None)),
        ("HSLM-A1, rail 0.6 m", spread(Some(0.6), None)),
        ("HSLM-A1, patch 0.6 m", spread(None, Some(0.6))),
        (
            "HSLM-A1, rail 0.6 m + patch 0.6 m",
            spread(Some(0.6), Some(0.6)),
        ),
    ] {
        let mut best = f64::INFINITY;
        let mut r = None;
        for _ in 0..reps {
            let t = Instant::now();
            r = Some(moving_load_response(&b, &th, &modes, &load, &pts, &opts).unwrap());
            best = best.min(t.elapsed().as_secs_f64());
        }
        let r = r.unwrap();
        println!(
            "{name}: {} axles, {:.1} ms; mid-span max {:.6e} acc {:.6e}",
            load.axles.len(),
            best * 1e3,
            r.points[3].dynamic_max.value,
            r.points[3].acceleration.unwrap().peak
        );
    }
}
