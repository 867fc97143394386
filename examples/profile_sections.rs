//! Times issue 10's section crossing through the engine (the `sections` benchmark's case: the
//! paper's bridge, 12 modes, one force at 20 m/s, 41 sections per span, moments,
//! accelerations, the cable force and the support rotations, statics included):
//! `profile_sections [runs] [dump file]`. Prints the fastest and the median run (the fastest
//! is the steadier figure on a loaded machine) and the work estimate; with a dump file, writes the whole result
//! (`{:?}`) there, to compare two builds' answers number by number.
use bridge_dynamics::engine::response::{
    MeasuringPoint, MovingLoad, ResponseOptions, SectionSpacing, moving_load_response,
    response_seconds, section_points,
};
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::innoshima;
use bridge_dynamics::model::{Connection, Girder, Theory};
use std::time::Instant;

/// The server's allocator (see `src/main.rs`).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let runs: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(200);
    let b = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let th = Theory::default();
    let limit = ModeLimit {
        max_modes: Some(12),
        max_omega: None,
    };
    let modes = natural_modes(&b, th, limit).expect("modes").modes;
    let pt = [MeasuringPoint { span: 1, x: 385.0 }];
    let opts = ResponseOptions {
        histories: false,
        moments: true,
        accelerations: true,
        cable_force: true,
        support_rotations: true,
        sections: section_points(&b, SectionSpacing::PerSpan(41)).expect("sections"),
        ..Default::default()
    };
    let load = MovingLoad::single(1.0, 20.0);
    let mut times = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs.max(1) {
        let t0 = Instant::now();
        let r = moving_load_response(&b, &th, &modes, &load, &pt, &opts).expect("response");
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        last = Some(r);
    }
    times.sort_by(f64::total_cmp);
    let estimate = response_seconds(&b, &modes, pt.len(), &load, &opts).expect("estimate");
    println!(
        "one crossing with 123 sections: fastest {:.3} ms, median {:.3} ms ({} runs); \
         estimate {:.3} ms (x {:.2} the fastest)",
        times[0],
        times[times.len() / 2],
        times.len(),
        estimate * 1e3,
        estimate * 1e3 / times[0]
    );
    if let (Some(path), Some(r)) = (args.get(2), last) {
        std::fs::write(path, format!("{r:#?}")).expect("dump");
    }
}
