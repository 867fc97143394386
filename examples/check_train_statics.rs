//! Brute force: the exact static extremes of every HSLM train at the sections of the 12-mode
//! envelope's bridge (`innoshima_kn`, hinged saddles), on a fine grid of front positions with
//! a golden-section polish, to hold against the engine's (`SECTIONS=41 DUMP=file
//! profile_envelope 12 1`). `check_train_statics <span> <x> [deflection|moment|shear] [step]`:
//! one section, every train; `... <train>` after the step: the engine's own single crossing
//! there instead; `check_train_statics all <step>`: every section and quantity, one line each.
use bridge_dynamics::engine::response::MeasuringPoint;
use bridge_dynamics::engine::statics::{GirderQuantity, SectionLines};
use bridge_dynamics::engine::trains::{builtin_for, builtin_names};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
use bridge_dynamics::model::{Connection, Girder, Theory};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args[1] == "all" {
        all_sections(args[2].parse().unwrap());
        return;
    }
    let span: usize = args[1].parse().unwrap();
    let x: f64 = args[2].parse().unwrap();
    let q = match args.get(3).map(|s| s.as_str()) {
        Some("deflection") => GirderQuantity::Deflection,
        Some("shear") => GirderQuantity::Shear,
        _ => GirderQuantity::Moment,
    };
    let step: f64 = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(0.02);
    if let Some(train) = args.get(5) {
        engine_statics(train, span, x);
        return;
    }
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let sl = SectionLines::new(&b, &th, &[(MeasuringPoint { span, x }, q)]).unwrap();
    let lengths: Vec<f64> = b.spans().iter().map(|s| s.length).collect();
    let total: f64 = lengths.iter().sum();
    let il = |s: f64| -> f64 {
        if s < 0.0 || s > total {
            return 0.0;
        }
        let mut start = 0.0;
        for (j, &l) in lengths.iter().enumerate() {
            if s <= start + l || j + 1 == lengths.len() {
                return sl.value(0, j, (s - start).clamp(0.0, l));
            }
            start += l;
        }
        0.0
    };
    let (mut best_max, mut best_min) = (
        (f64::NEG_INFINITY, String::new(), 0.0),
        (f64::INFINITY, String::new(), 0.0),
    );
    for name in builtin_names() {
        let t = builtin_for(&b, &name).unwrap();
        let len = t.axles.iter().map(|a| a.offset).fold(0.0, f64::max);
        let f =
            |front: f64| -> f64 { t.axles.iter().map(|a| a.force * il(front - a.offset)).sum() };
        let n = ((total + len) / step).ceil() as usize;
        let (mut mx, mut mn) = ((f64::NEG_INFINITY, 0.0), (f64::INFINITY, 0.0));
        for k in 0..=n {
            let s = k as f64 * step;
            let v = f(s);
            if v > mx.0 {
                mx = (v, s);
            }
            if v < mn.0 {
                mn = (v, s);
            }
        }
        // Golden-section polish around each.
        let polish = |c: f64, sign: f64| -> (f64, f64) {
            let (mut a, mut bb) = (c - step, c + step);
            let g = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..80 {
                let (x1, x2) = (bb - g * (bb - a), a + g * (bb - a));
                if sign * f(x1) > sign * f(x2) {
                    bb = x2
                } else {
                    a = x1
                }
            }
            let m = 0.5 * (a + bb);
            (f(m), m)
        };
        let pm = polish(mx.1, 1.0);
        let pn = polish(mn.1, -1.0);
        let vmax = pm.0.max(mx.0);
        let vmin = pn.0.min(mn.0);
        println!(
            "{name}: max {vmax:.10e} at {:.4}, min {vmin:.10e} at {:.4}",
            pm.1, pn.1
        );
        if vmax > best_max.0 {
            best_max = (vmax, name.clone(), pm.1);
        }
        if vmin < best_min.0 {
            best_min = (vmin, name.clone(), pn.1);
        }
    }
    println!(
        "ENVELOPE max {:.10e} ({}), min {:.10e} ({})",
        best_max.0, best_max.1, best_min.0, best_min.1
    );
}

/// The engine's own exact static extremes of one train at the sections (a single crossing).
#[allow(dead_code)]
pub fn engine_statics(train: &str, span: usize, x: f64) {
    use bridge_dynamics::engine::response::{
        ResponseOptions, SectionSpacing, moving_load_response, section_points,
    };
    use bridge_dynamics::engine::{ModeLimit, natural_modes};
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let modes = natural_modes(
        &b,
        th,
        ModeLimit {
            max_modes: Some(12),
            max_omega: None,
        },
    )
    .unwrap()
    .modes;
    let t = builtin_for(&b, train).unwrap();
    let opts = ResponseOptions {
        histories: false,
        accelerations: true,
        sections: section_points(&b, SectionSpacing::PerSpan(41)).unwrap(),
        ..Default::default()
    };
    let r = moving_load_response(
        &b,
        &th,
        &modes,
        &t.at(50.0),
        &[MeasuringPoint { span: 1, x: 385.0 }],
        &opts,
    )
    .unwrap();
    for s in &r.sections {
        if s.section.span == span && (s.section.x - x).abs() < 1e-9 {
            println!(
                "engine {train}: moment static_exact max {:.10e} at {:.4}, min {:.10e}",
                s.moment.static_exact_max.value,
                s.moment.static_exact_max.position,
                s.moment.static_exact_min.value
            );
        }
    }
}

/// Every section's brute-force static envelope over the trains (`all` as the first argument):
/// `span x quantity max min` lines, a grid of `step` metres polished by golden sections.
#[allow(dead_code)]
pub fn all_sections(step: f64) {
    use bridge_dynamics::engine::response::{SectionSpacing, section_points};
    use rayon::prelude::*;
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let secs = section_points(&b, SectionSpacing::PerSpan(41)).unwrap();
    let qs = [
        GirderQuantity::Deflection,
        GirderQuantity::Moment,
        GirderQuantity::Shear,
    ];
    let lines: Vec<_> = secs
        .iter()
        .flat_map(|&p| qs.iter().map(move |&q| (p, q)))
        .collect();
    let sl = SectionLines::new(&b, &th, &lines).unwrap();
    let lengths: Vec<f64> = b.spans().iter().map(|s| s.length).collect();
    let total: f64 = lengths.iter().sum();
    let trains: Vec<_> = builtin_names()
        .iter()
        .map(|n| builtin_for(&b, n).unwrap())
        .collect();
    let out: Vec<String> = (0..lines.len())
        .into_par_iter()
        .map(|i| {
            let il = |s: f64| -> f64 {
                if s < 0.0 || s > total {
                    return 0.0;
                }
                let mut start = 0.0;
                for (j, &l) in lengths.iter().enumerate() {
                    if s <= start + l || j + 1 == lengths.len() {
                        return sl.value(i, j, (s - start).clamp(0.0, l));
                    }
                    start += l;
                }
                0.0
            };
            let (mut emax, mut emin) = (f64::NEG_INFINITY, f64::INFINITY);
            for t in &trains {
                let len = t.axles.iter().map(|a| a.offset).fold(0.0, f64::max);
                let f = |front: f64| -> f64 {
                    t.axles.iter().map(|a| a.force * il(front - a.offset)).sum()
                };
                let n = ((total + len) / step).ceil() as usize;
                let vals: Vec<f64> = (0..=n).map(|k| f(k as f64 * step)).collect();
                let polish = |c: f64, sign: f64| -> f64 {
                    let (mut a, mut bb) = (c - step, c + step);
                    let g = 0.5 * (5f64.sqrt() - 1.0);
                    for _ in 0..60 {
                        let (x1, x2) = (bb - g * (bb - a), a + g * (bb - a));
                        if sign * f(x1) > sign * f(x2) {
                            bb = x2
                        } else {
                            a = x1
                        }
                    }
                    f(0.5 * (a + bb))
                };
                // Polish the best few local peaks of each sign.
                for sign in [1.0, -1.0] {
                    let mut peaks: Vec<(f64, usize)> = (1..n)
                        .filter(|&k| {
                            sign * vals[k] >= sign * vals[k - 1]
                                && sign * vals[k] >= sign * vals[k + 1]
                        })
                        .map(|k| (sign * vals[k], k))
                        .collect();
                    peaks.sort_by(|a, b| b.0.total_cmp(&a.0));
                    for &(_, k) in peaks.iter().take(6) {
                        let v = polish(k as f64 * step, sign).max(vals[k] * sign / sign);
                        let v = if sign > 0.0 {
                            v.max(vals[k])
                        } else {
                            v.min(vals[k])
                        };
                        if sign > 0.0 {
                            emax = emax.max(v)
                        } else {
                            emin = emin.min(v)
                        }
                    }
                }
            }
            let (p, q) = lines[i];
            format!("{} {} {:?} {:.12e} {:.12e}", p.span, p.x, q, emax, emin)
        })
        .collect();
    for l in out {
        println!("{l}");
    }
}
