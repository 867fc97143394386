//! The Rust side of `scripts/compare_numpy.py`: the Innoshima moving-load response (Table 3
//! bridge: hinged-span girder, cable hinged to the towers, N != 0), 12 modes, a unit force at
//! v = 20 m/s, deflection at the centre of span 2 (x = 385 m); modes and response timed
//! separately, the median of `--reps` repetitions. Prints one JSON object.
//!
//! `cargo run --release --example compare_response -- [--model paper|exact] [--reps N]`

use bridge_dynamics::engine::ModeLimit;
use bridge_dynamics::engine::modes::Solver;
use bridge_dynamics::engine::response::{
    MeasuringPoint, MovingLoad, ResponseOptions, moving_load_response,
};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
use bridge_dynamics::model::{Connection, Girder, GirderModel, Theory};
use serde_json::json;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let model = match arg("--model").as_deref() {
        Some("paper") => GirderModel::Paper,
        _ => GirderModel::Exact,
    };
    let reps: usize = arg("--reps").and_then(|r| r.parse().ok()).unwrap_or(20);
    let bridge = innoshima(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let theory = Theory {
        model,
        ..Theory::default()
    };
    let load = MovingLoad::single(1.0, 20.0);
    let points = [MeasuringPoint { span: 1, x: 385.0 }];
    let options = ResponseOptions::default();

    let (mut t_modes, mut t_resp) = (Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..reps.max(1) {
        let t0 = Instant::now();
        let spectrum = Solver::new(&bridge, theory)
            .solve(ModeLimit {
                max_modes: Some(12),
                max_omega: None,
            })
            .expect("the Innoshima modes");
        let t1 = Instant::now();
        let r = moving_load_response(&bridge, &theory, &spectrum.modes, &load, &points, &options)
            .expect("the Innoshima response");
        let t2 = Instant::now();
        t_modes.push((t1 - t0).as_secs_f64());
        t_resp.push((t2 - t1).as_secs_f64());
        last = Some((spectrum, r));
    }
    let (spectrum, r) = last.expect("one repetition");
    let p = &r.points[0];
    let h = p.history.as_ref().expect("histories");
    let n = r.forced_samples;
    let out = json!({
        "model": format!("{model:?}").to_lowercase(),
        "reps": reps,
        "modes_used": spectrum.modes.len(),
        "omega": spectrum.modes.iter().map(|m| m.omega).collect::<Vec<_>>(),
        "symmetry": spectrum.modes.iter().map(|m| format!("{:?}", m.symmetry)).collect::<Vec<_>>(),
        "dynamic_max": p.dynamic_max.value,
        "dynamic_max_time": p.dynamic_max.time,
        "static_max": p.static_max.value,
        "static_exact_max": p.static_exact_max.value,
        "amplification": p.amplification,
        "free_max": p.free_max.value,
        "forced_duration": r.forced_duration,
        "time": &r.time[..n],
        "dynamic": &h.dynamic[..n],
        "static_modal": &h.static_modal[..n],
        "t_modes_s": median(t_modes.clone()),
        "t_response_s": median(t_resp.clone()),
        "t_total_s": median(t_modes.iter().zip(&t_resp).map(|(a, b)| a + b).collect()),
    });
    println!("{out}");
}
