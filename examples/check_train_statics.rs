//! Brute force: the exact static extremes of every HSLM train at the sections of the 12-mode
//! envelope's bridge (`innoshima_kn`, hinged saddles), on a fine grid of front positions with
//! a golden-section polish, to hold against the engine's (`SECTIONS=41 DUMP=file
//! profile_envelope 12 1`). `check_train_statics <span> <x> [deflection|moment|shear] [step]`:
//! one section, every train; `... <train>` after the step: the engine's own single crossing
//! there instead; `check_train_statics all <step>`: every section and quantity, one line each.
use bridge_dynamics::engine::response::{
    MeasuringPoint, ResponseOptions, SectionSpacing, moving_load_response, section_points,
};
use bridge_dynamics::engine::statics::{GirderQuantity, SectionLines};
use bridge_dynamics::engine::trains::{Train, builtin_for, builtin_names};
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};
use rayon::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let trains: Vec<Train> = builtin_names()
        .iter()
        .map(|n| builtin_for(&b, n).unwrap())
        .collect();
    if args[1] == "all" {
        all_sections(&b, &trains, args[2].parse().unwrap());
        return;
    }
    let point = MeasuringPoint {
        span: args[1].parse().unwrap(),
        x: args[2].parse().unwrap(),
    };
    let q = match args.get(3).map(|s| s.as_str()) {
        Some("deflection") => GirderQuantity::Deflection,
        Some("shear") => GirderQuantity::Shear,
        _ => GirderQuantity::Moment,
    };
    let step: f64 = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(0.02);
    if let Some(train) = args.get(5) {
        engine_statics(&b, train, point);
        return;
    }
    let sl = SectionLines::new(&b, &Theory::default(), &[(point, q)]).unwrap();
    let (mut top, mut bottom) = (f64::NEG_INFINITY, f64::INFINITY);
    for t in &trains {
        let section = b.spans()[..point.span]
            .iter()
            .map(|s| s.length)
            .sum::<f64>()
            + point.x;
        let e = extremes(&b, &sl, 0, section, t, step);
        println!(
            "{}: max {:.10e} at {:.4}, min {:.10e} at {:.4}",
            t.name, e.max.0, e.max.1, e.min.0, e.min.1
        );
        (top, bottom) = (top.max(e.max.0), bottom.min(e.min.0));
    }
    println!("ENVELOPE max {top:.10e}, min {bottom:.10e}");
}

/// A curve's largest and smallest values, each `(value, front position)`.
struct Extremes {
    max: (f64, f64),
    min: (f64, f64),
}

/// Line `i` of `sl` under a unit load at `s` along the bridge (0 off it).
fn line_at(b: &Bridge, sl: &SectionLines, i: usize, s: f64) -> f64 {
    let mut start = 0.0;
    for (j, span) in b.spans().iter().enumerate() {
        if (start..=start + span.length).contains(&s) {
            return sl.value(i, j, s - start);
        }
        start += span.length;
    }
    0.0
}

/// The extremes of train `t`'s static curve of line `i` (at `section` metres along the
/// bridge): every `step` metres of the front's travel, the best six local peaks of each sign
/// polished by golden sections within a step, and both sides of every place where an axle
/// is over a support or the section (1e-9 m either side: the one-sided limits where the line
/// jumps, which a grid never lands on).
fn extremes(
    b: &Bridge,
    sl: &SectionLines,
    i: usize,
    section: f64,
    t: &Train,
    step: f64,
) -> Extremes {
    let total: f64 = b.spans().iter().map(|s| s.length).sum();
    let length = t.axles.iter().map(|a| a.offset).fold(0.0, f64::max);
    let curve = |front: f64| -> f64 {
        t.axles
            .iter()
            .map(|a| a.force * line_at(b, sl, i, front - a.offset))
            .sum()
    };
    let mut supports = vec![0.0];
    for span in b.spans() {
        supports.push(supports[supports.len() - 1] + span.length);
    }
    let places: Vec<f64> = supports.into_iter().chain([section]).collect();
    let beside: Vec<(f64, f64)> = t
        .axles
        .iter()
        .flat_map(|a| places.iter().map(move |p| p + a.offset))
        .flat_map(|f| [f - 1e-9, f + 1e-9])
        .map(|f| (curve(f), f))
        .collect();
    let n = ((total + length) / step).ceil() as usize;
    let values: Vec<f64> = (0..=n).map(|k| curve(k as f64 * step)).collect();
    let side = |sign: f64| -> (f64, f64) {
        let y = |k: usize| sign * values[k];
        let mut peaks: Vec<usize> = (1..n)
            .filter(|&k| y(k) >= y(k - 1) && y(k) >= y(k + 1))
            .collect();
        peaks.sort_by(|&a, &b| y(b).total_cmp(&y(a)));
        let mut best = (f64::NEG_INFINITY, 0.0);
        for &k in peaks.iter().take(6) {
            let c = k as f64 * step;
            let (mut lo, mut hi) = (c - step, c + step);
            let g = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..60 {
                let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
                if sign * curve(x1) > sign * curve(x2) {
                    hi = x2;
                } else {
                    lo = x1;
                }
            }
            let m = 0.5 * (lo + hi);
            for (v, at) in [(y(k), c), (sign * curve(m), m)] {
                if v > best.0 {
                    best = (v, at);
                }
            }
        }
        for &(v, at) in &beside {
            if sign * v > best.0 {
                best = (sign * v, at);
            }
        }
        (sign * best.0, best.1)
    };
    Extremes {
        max: side(1.0),
        min: side(-1.0),
    }
}

/// The engine's own exact static moment extremes of one train at a section (a single
/// crossing with 41 sections per span, 12 modes).
fn engine_statics(b: &Bridge, train: &str, point: MeasuringPoint) {
    let th = Theory::default();
    let limit = ModeLimit {
        max_modes: Some(12),
        max_omega: None,
    };
    let modes = natural_modes(b, th, limit).unwrap().modes;
    let t = builtin_for(b, train).unwrap();
    let opts = ResponseOptions {
        histories: false,
        sections: section_points(b, SectionSpacing::PerSpan(41)).unwrap(),
        ..Default::default()
    };
    let at = [MeasuringPoint { span: 1, x: 385.0 }];
    let r = moving_load_response(b, &th, &modes, &t.at(50.0), &at, &opts).unwrap();
    for s in r.sections.iter().filter(|s| s.section == point) {
        println!(
            "engine {train}: moment static_exact max {:.10e} at {:.4}, min {:.10e}",
            s.moment.static_exact_max.value,
            s.moment.static_exact_max.position,
            s.moment.static_exact_min.value
        );
    }
}

/// Every section's brute-force static envelope over the trains: `span x quantity max min`
/// lines.
fn all_sections(b: &Bridge, trains: &[Train], step: f64) {
    let qs = [
        GirderQuantity::Deflection,
        GirderQuantity::Moment,
        GirderQuantity::Shear,
    ];
    let lines: Vec<_> = section_points(b, SectionSpacing::PerSpan(41))
        .unwrap()
        .into_iter()
        .flat_map(|p| qs.iter().map(move |&q| (p, q)))
        .collect();
    let sl = SectionLines::new(b, &Theory::default(), &lines).unwrap();
    let out: Vec<String> = (0..lines.len())
        .into_par_iter()
        .map(|i| {
            let (mut top, mut bottom) = (f64::NEG_INFINITY, f64::INFINITY);
            let (p, _) = lines[i];
            let section = b.spans()[..p.span].iter().map(|s| s.length).sum::<f64>() + p.x;
            for t in trains {
                let e = extremes(b, &sl, i, section, t, step);
                (top, bottom) = (top.max(e.max.0), bottom.min(e.min.0));
            }
            let (p, q) = lines[i];
            format!("{} {} {:?} {:.12e} {:.12e}", p.span, p.x, q, top, bottom)
        })
        .collect();
    for l in out {
        println!("{l}");
    }
}
