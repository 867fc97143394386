//! Times the `innoshima-hslm-envelope` computation through the engine (modes included):
//! `profile_envelope [max_modes|0 for all to 30 Hz] [speed step] [rail support spacing|0]
//! [patch length|0]` (the last two: the track's load distribution of EN 1991-2 6.3.6);
//! `SECTIONS=N` adds N sections per span, `DUMP=file` writes their envelope there, `NOPOINTS=1`
//! leaves out the points.
use bridge_dynamics::engine::response::{Damping, ResponseOptions};
use bridge_dynamics::engine::trains::{Distribution, builtin_for, builtin_names, envelope};
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
use bridge_dynamics::model::{Connection, Girder, Theory};
use std::time::Instant;

/// The server's allocator (see `src/main.rs`).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(0);
    let step: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1.0);
    let length = |i: usize| {
        args.get(i)
            .and_then(|a| a.parse::<f64>().ok())
            .filter(|&l| l > 0.0)
    };
    let distribution = Distribution {
        rail_support_spacing: length(3),
        patch_length: length(4),
    };
    let t0 = Instant::now();
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let limit = if n == 0 {
        ModeLimit {
            max_modes: None,
            max_omega: Some(2.0 * std::f64::consts::PI * 30.0),
        }
    } else {
        ModeLimit {
            max_modes: Some(n),
            max_omega: None,
        }
    };
    let modes = natural_modes(&b, th, limit).unwrap().modes;
    let tm = t0.elapsed().as_secs_f64();
    let mut pts = bridge_dynamics::examples::innoshima_hslm_points();
    // `NOPOINTS=1`: the sections alone (an envelope along the girder without points).
    if std::env::var("NOPOINTS").is_ok() {
        pts.clear();
    }
    let trains: Vec<_> = builtin_names()
        .iter()
        .map(|n| distribution.train(&builtin_for(&b, n).unwrap()).unwrap())
        .collect();
    let count = ((100.0 - 40.0) / step).round() as usize + 1;
    let speeds: Vec<f64> = (0..count).map(|k| 40.0 + step * k as f64).collect();
    let opts = ResponseOptions {
        histories: false,
        accelerations: true,
        damping: Damping::Ratio(0.005),
        cost_limit: f64::INFINITY,
        // `SECTIONS=N`: N sections per span too (issue 10's envelope along the girder).
        sections: match std::env::var("SECTIONS").ok().and_then(|n| n.parse().ok()) {
            Some(n) => bridge_dynamics::engine::response::section_points(
                &b,
                bridge_dynamics::engine::response::SectionSpacing::PerSpan(n),
            )
            .unwrap(),
            None => Vec::new(),
        },
        ..Default::default()
    };
    let loads: Vec<_> = trains.iter().map(|t| t.at(speeds[0])).collect();
    let est = bridge_dynamics::engine::response::envelope_seconds(
        &b,
        &modes,
        pts.len(),
        &loads,
        &speeds,
        &opts,
    )
    .unwrap();
    println!("estimate {est:.2} core-seconds");
    let env = envelope(&b, &th, &modes, &trains, &speeds, &pts, &opts).unwrap();
    // `DUMP=file`: the sections' envelope, to compare two builds' answers.
    if let Ok(path) = std::env::var("DUMP") {
        std::fs::write(path, format!("{:#?}", env.sections)).unwrap();
    }
    let total = t0.elapsed().as_secs_f64();
    println!(
        "{} modes ({:.3} s), {} trains x {} speeds: {:.2} s in all; refined {} brackets with {} crossings",
        modes.len(),
        tm,
        trains.len(),
        speeds.len(),
        total,
        env.refinement.brackets,
        env.refinement.evaluations
    );
    for p in &env.points {
        println!(
            "span {} x {:.1}: max defl {:.6e} ({} {}), acc {:.6e} ({} {}), critical acc {:.6e} at {:.4} ({} evals)",
            p.point.span + 1,
            p.point.x,
            p.max_deflection,
            p.deflection_train,
            p.deflection_speed,
            p.max_acceleration,
            p.acceleration_train,
            p.acceleration_speed,
            p.critical_acceleration.value,
            p.critical_acceleration.speed,
            p.critical_acceleration.evaluations
        );
    }
}
