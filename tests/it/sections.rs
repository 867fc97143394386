//! Envelopes along the girder (`sections`, issue 10 items 1, 7, 8): the layout of the
//! sections, the sections' envelope against the point results at the same places, the exact
//! static envelopes against closed forms (a simply supported span: `P L / 4`, `P a b / L`,
//! `P / 2`), slow crossings tending to the exact static envelopes as modes are added, the
//! static moment's slope against the static shear, sweeps and train envelopes against single
//! crossings (`critical`), and the HTTP answer, its CSV and SVG and its refusals.

use crate::support::http::{app, example, post_json, send, state};
use crate::support::model::{BEAM_LENGTH as L, simple_beam as beam};
use crate::support::model::{engine_modes, exact};
use bridge_dynamics::engine::Mode;
use bridge_dynamics::engine::response::{
    FreeWindow, MeasuringPoint, MovingLoad, ResponseOptions, SectionQuantity, SectionResponse,
    SectionSpacing, moving_load_response, section_points,
};
use bridge_dynamics::engine::statics::{GirderQuantity, SectionLines};
use bridge_dynamics::engine::sweep::{SpeedGrid, sweep};
use bridge_dynamics::engine::trains::{builtin_for, envelope};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima, innoshima_kn};
use bridge_dynamics::http::state::Config;
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};
use serde_json::{Value, json};

fn paper_bridge() -> Bridge {
    innoshima(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE)
}

/// `per_span` puts N sections on every span with both ends (a support twice, once per span);
/// `step` the fewest equal parts no longer than the step; both refuse what makes no sense.
#[test]
fn sections_are_laid_out_per_span_with_both_ends() {
    let b = paper_bridge();
    let s = section_points(&b, SectionSpacing::PerSpan(41)).unwrap();
    assert_eq!(s.len(), 123);
    for (span, l) in [(0usize, 250.0), (1, 770.0), (2, 250.0)] {
        let on: Vec<&MeasuringPoint> = s.iter().filter(|p| p.span == span).collect();
        assert_eq!(on.len(), 41);
        assert_eq!(on[0].x, 0.0);
        assert_eq!(on[40].x, l);
        assert!((on[20].x - l / 2.0).abs() < 1e-12);
        assert!(
            on.windows(2)
                .all(|w| (w[1].x - w[0].x - l / 40.0).abs() < 1e-9)
        );
    }
    // In span then x order.
    assert!(
        s.windows(2)
            .all(|w| (w[0].span, w[0].x) < (w[1].span, w[1].x))
    );
    // A step of 100 m: 250 m in 3 parts (83.3 m), 770 m in 8 (96.25 m).
    let s = section_points(&b, SectionSpacing::Step(100.0)).unwrap();
    let count = |span| s.iter().filter(|p| p.span == span).count();
    assert_eq!((count(0), count(1), count(2)), (4, 9, 4));
    // A step dividing the span exactly gives its quotient, not one part more.
    let s = section_points(&b, SectionSpacing::Step(125.0)).unwrap();
    assert_eq!(s.iter().filter(|p| p.span == 0).count(), 3);
    for bad in [
        SectionSpacing::PerSpan(1),
        SectionSpacing::PerSpan(0),
        SectionSpacing::Step(0.0),
        SectionSpacing::Step(-1.0),
        SectionSpacing::Step(f64::NAN),
        SectionSpacing::Step(250.5),
    ] {
        assert!(section_points(&b, bad).is_err(), "{bad:?}");
    }
}

/// The relative gap `|a - b| / scale`.
fn gap(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

/// The largest value of `curve` over `[0, travel]` by brute force: every 5 cm, then a
/// golden-section polish within a step of the best sample.
fn brute_max(curve: &dyn Fn(f64) -> f64, travel: f64) -> f64 {
    let step = 0.05;
    let n = (travel / step).ceil() as usize;
    let (mut top, mut at) = (f64::NEG_INFINITY, 0.0);
    for k in 0..=n {
        let v = curve(k as f64 * step);
        if v > top {
            (top, at) = (v, k as f64 * step);
        }
    }
    let (mut lo, mut hi) = (at - step, at + step);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if curve(x1) > curve(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    top.max(curve(0.5 * (lo + hi)))
}

/// A train's exact static extremes at the sections are the extremes of its curve: against a
/// brute-force search (every 5 cm of the front's travel, each the sum over the axles of
/// [`SectionLines::value`], then a golden-section polish), HSLM-A2's largest sagging moment at
/// four sections of the paper's bridge (in kN), where the search once came out up to 0.2 % low
/// (Brent's method in a bracket with several kinked peaks found one, not the highest), and its
/// largest hogging moment at a fifth, a smooth peak between two breaks that it once missed by
/// 8e-5. To 1e-9 of the value.
#[test]
fn train_static_extremes_are_a_brute_force_searchs() {
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let modes = engine_modes(&b, th, 12);
    let train = builtin_for(&b, "HSLM-A2").unwrap();
    // (span, x, 1 for the maximum or -1 for the minimum)
    let sections = [
        (1usize, 750.75, 1.0),
        (1, 731.5, 1.0),
        (0, 56.25, 1.0),
        (1, 77.0, 1.0),
        (1, 269.5, -1.0),
    ];
    let opts = ResponseOptions {
        histories: false,
        sections: section_points(&b, SectionSpacing::PerSpan(41)).unwrap(),
        ..Default::default()
    };
    let at = [MeasuringPoint { span: 1, x: 385.0 }];
    let r = moving_load_response(&b, &th, &modes, &train.at(50.0), &at, &opts).unwrap();
    let lengths: Vec<f64> = b.spans().iter().map(|s| s.length).collect();
    let total: f64 = lengths.iter().sum();
    let length = train.axles.iter().map(|a| a.offset).fold(0.0, f64::max);
    for (span, x, sign) in sections {
        let point = MeasuringPoint { span, x };
        let sl = SectionLines::new(&b, &th, &[(point, GirderQuantity::Moment)]).unwrap();
        let line = |s: f64| -> f64 {
            let mut start = 0.0;
            for (j, &l) in lengths.iter().enumerate() {
                if (0.0..=start + l).contains(&s) {
                    return sl.value(0, j, (s - start).clamp(0.0, l));
                }
                start += l;
            }
            0.0
        };
        let curve = |front: f64| -> f64 {
            sign * train
                .axles
                .iter()
                .map(|a| a.force * line(front - a.offset))
                .sum::<f64>()
        };
        let brute = sign * brute_max(&curve, total + length);
        let s = r
            .sections
            .iter()
            .find(|s| s.section == point)
            .expect("the section");
        let engine = if sign > 0.0 {
            s.moment.static_exact_max.value
        } else {
            s.moment.static_exact_min.value
        };
        assert!(
            (engine - brute).abs() <= 1e-9 * brute.abs(),
            "span {span} x {x}: engine {engine}, brute force {brute}"
        );
    }
}

/// A point's `moment.static_extreme`, the static modal moment of the larger magnitude (same
/// modes, `sum_m M_m(x_r) F_m(x) / omega_m^2`, sagging positive), is the extreme of that curve
/// over the train front's travel: against a brute-force search of the curve built from the
/// modes' own shapes (every 5 cm, then a golden-section polish), HSLM-A2 on the paper's bridge
/// with 12 modes at five points. To 1e-9 of the value. (It was once the largest sample of the
/// march, some 1e-4 low.)
#[test]
fn point_static_moment_is_a_brute_force_searchs() {
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let modes = engine_modes(&b, th, 12);
    let train = builtin_for(&b, "HSLM-A2").unwrap();
    let points = [
        MeasuringPoint { span: 1, x: 385.0 },
        MeasuringPoint { span: 1, x: 96.25 },
        MeasuringPoint { span: 1, x: 700.0 },
        MeasuringPoint { span: 0, x: 125.0 },
        MeasuringPoint { span: 2, x: 31.0 },
    ];
    let opts = ResponseOptions {
        histories: false,
        moments: true,
        ..Default::default()
    };
    let r = moving_load_response(&b, &th, &modes, &train.at(50.0), &points, &opts).unwrap();
    let lengths: Vec<f64> = b.spans().iter().map(|s| s.length).collect();
    let total: f64 = lengths.iter().sum();
    let length = train.axles.iter().map(|a| a.offset).fold(0.0, f64::max);
    // A mode's deflection under a force at `s` from the bridge's left end (0 off it).
    let shape = |m: &Mode, s: f64| -> f64 {
        let mut start = 0.0;
        for (j, &l) in lengths.iter().enumerate() {
            if (start..=start + l).contains(&s) {
                return m.deflection(j, s - start);
            }
            start += l;
        }
        0.0
    };
    for (p, point) in points.iter().enumerate() {
        let l = lengths[point.span];
        // The sagging moment per mode, over omega^2.
        let weights: Vec<f64> = modes
            .iter()
            .map(|m| -m.spans[point.span].moment(point.x / l) / (m.omega * m.omega))
            .collect();
        let curve = |front: f64| -> f64 {
            modes
                .iter()
                .zip(&weights)
                .map(|(m, w)| {
                    w * train
                        .axles
                        .iter()
                        .map(|a| a.force * shape(m, front - a.offset))
                        .sum::<f64>()
                })
                .sum()
        };
        let extreme = |sign: f64| brute_max(&|front| sign * curve(front), total + length);
        let (max, min) = (extreme(1.0), -extreme(-1.0));
        let brute = if max >= -min { max } else { min };
        let engine = r.points[p].moment.unwrap().static_extreme;
        assert!(
            (engine - brute).abs() <= 1e-9 * brute.abs(),
            "span {} x {}: engine {engine}, brute force {brute}",
            point.span,
            point.x
        );
    }
}

/// The maxima do not depend on the history samples (`ResponseOptions::samples`): without
/// histories, a crossing with 401 (the default) and with 1601 gives the same answer to the
/// last bit, the static extremes of the points, the cable force and the sections included
/// (their search has its own grid of positions); the paper's bridge, 12 modes, a force at
/// 20 m/s, 5 sections per span.
#[test]
fn the_maxima_do_not_depend_on_the_history_samples() {
    let b = paper_bridge();
    let th = Theory::default();
    let modes = engine_modes(&b, th, 12);
    let run = |samples: usize| {
        let opts = ResponseOptions {
            histories: false,
            samples,
            moments: true,
            accelerations: true,
            cable_force: true,
            sections: section_points(&b, SectionSpacing::PerSpan(5)).unwrap(),
            ..Default::default()
        };
        let at = [MeasuringPoint { span: 1, x: 385.0 }];
        moving_load_response(&b, &th, &modes, &MovingLoad::single(1.0, 20.0), &at, &opts).unwrap()
    };
    let (default, more) = (run(401), run(1601));
    assert_eq!(default.points, more.points);
    assert_eq!(default.cable_force, more.cable_force);
    assert_eq!(default.sections, more.sections);
}

/// A section is a measuring point: its deflection maximum is the point's (forced phase or free
/// window), its exact static maximum the point's, its moment and acceleration extremes the
/// point's, at the same times; on the paper's bridge, both theories' switches on, 12 modes, a
/// force at 20 m/s, 5 sections per span (the main span's middle among them) and the points at
/// every interior section. To 1e-9 of each quantity's peak.
#[test]
fn the_sections_envelope_equals_the_point_results_there() {
    let b = paper_bridge();
    let th = exact(true, true);
    let modes = engine_modes(&b, th, 12);
    let sections = section_points(&b, SectionSpacing::PerSpan(5)).unwrap();
    let points: Vec<MeasuringPoint> = sections
        .iter()
        .copied()
        .filter(|p| p.x > 0.0 && p.x < b.spans()[p.span].length)
        .collect();
    let opts = ResponseOptions {
        histories: false,
        moments: true,
        accelerations: true,
        sections: sections.clone(),
        ..Default::default()
    };
    let r = moving_load_response(
        &b,
        &th,
        &modes,
        &MovingLoad::single(1.0, 20.0),
        &points,
        &opts,
    )
    .unwrap();
    assert_eq!(r.sections.len(), sections.len());
    let peak = |f: &dyn Fn(&SectionResponse) -> f64| {
        r.sections.iter().map(|s| f(s).abs()).fold(0.0, f64::max)
    };
    let (dv, mv, av) = (
        peak(&|s| s.deflection.max.value),
        peak(&|s| s.moment.max.value),
        peak(&|s| s.acceleration.peak),
    );
    let mut worst: f64 = 0.0;
    for p in &r.points {
        let s = r
            .sections
            .iter()
            .find(|s| s.section == p.point)
            .expect("a section at every point");
        let m = p.moment.unwrap();
        let a = p.acceleration.unwrap();
        let gaps = [
            gap(
                s.deflection.max.value,
                p.dynamic_max.value.max(p.free_max.value),
                dv,
            ),
            gap(
                s.deflection.static_exact_max.value,
                p.static_exact_max.value,
                dv,
            ),
            gap(s.deflection.static_max.value, p.static_max.value, dv),
            gap(s.moment.max.value, m.max.value, mv),
            gap(s.moment.min.value, m.min.value, mv),
            gap(s.acceleration.max.value, a.max.value, av),
            gap(s.acceleration.min.value, a.min.value, av),
        ];
        for (k, g) in gaps.iter().enumerate() {
            assert!(*g < 1e-9, "point {:?}: quantity {k}: gap {g:e}", p.point);
            worst = worst.max(*g);
        }
        // The same times, to the refinement's tolerance.
        assert!((s.moment.max.time - m.max.time).abs() < 1e-6 * r.forced_duration);
        // Eq. (33) as the point's.
        let da = s.deflection.amplification.unwrap();
        if p.dynamic_max.value >= p.free_max.value {
            assert!(
                (da - p.amplification).abs() < 1e-7,
                "{da} {}",
                p.amplification
            );
        }
    }
    eprintln!("sections = points: worst gap {worst:e}");
    // At the supports: no deflection, Eq. (33) left out.
    for s in r.sections.iter().filter(|s| s.section.x == 0.0) {
        assert_eq!(s.deflection.static_exact_max.value, 0.0);
        assert!(s.deflection.max.value.abs() < 1e-9 * dv);
        assert!(s.deflection.amplification.is_none());
        assert!(s.moment.amplification.is_none());
    }
}

/// On a simply supported span without a cable the exact static envelopes are the textbook
/// ones: at `x`, under a unit force, the sagging moment's largest value is `x (L - x) / L` (`P
/// a b / L`, `P L / 4` at mid-span) and its smallest 0; the shear's `(L - x) / L` and `-x / L`
/// (`P / 2` either side of mid-span, `P` at the ends); the deflection's at mid-span `L^3 /
/// (48 E I) + L / (4 k A G)`, elsewhere the largest of the textbook deflection at `x` under a
/// load at `a` over a fine grid of `a` (Maxwell: the largest deflection of the curve under a
/// load at `x`, not under it). Both theories, to 1e-8 (the refinement's tolerance on a kink or
/// a jump of the line).
#[test]
fn static_envelopes_of_a_simply_supported_span_are_the_textbook_ones() {
    let b = beam();
    let s = &b.spans()[0];
    let (ei, kag) = (s.bending_stiffness(), s.shear_stiffness());
    for th in [Theory::bernoulli_euler(), exact(true, true)] {
        let modes = engine_modes(&b, th, 8);
        let sections = section_points(&b, SectionSpacing::PerSpan(9)).unwrap();
        let opts = ResponseOptions {
            histories: false,
            sections,
            ..Default::default()
        };
        let r = moving_load_response(
            &b,
            &th,
            &modes,
            &MovingLoad::single(1.0, 5.0),
            &[MeasuringPoint {
                span: 0,
                x: L / 2.0,
            }],
            &opts,
        )
        .unwrap();
        let shear_flex = if th.shear_deformation { 1.0 / kag } else { 0.0 };
        let mut worst: f64 = 0.0;
        for sec in &r.sections {
            let x = sec.section.x;
            let want = [
                (sec.moment.static_exact_max.value, x * (L - x) / L, L / 4.0),
                (sec.moment.static_exact_min.value, 0.0, L / 4.0),
                (sec.shear.static_exact_max.value, (L - x) / L, 1.0),
                (sec.shear.static_exact_min.value, -x / L, 1.0),
                (
                    sec.deflection.static_exact_max.value,
                    textbook_max_deflection(x, ei, shear_flex),
                    L.powi(3) / (48.0 * ei),
                ),
                (
                    sec.deflection.static_exact_min.value,
                    0.0,
                    L.powi(3) / (48.0 * ei),
                ),
            ];
            for (k, (got, want, scale)) in want.iter().enumerate() {
                let g = gap(*got, *want, *scale);
                assert!(g < 1e-8, "x = {x}, quantity {k}: {got} vs {want} ({g:e})");
                worst = worst.max(g);
            }
        }
        eprintln!("simply supported static envelopes: worst gap {worst:e}");
        let mid = &r.sections[4];
        assert!((mid.moment.static_exact_max.value - L / 4.0).abs() < 1e-8 * L);
        let pl3 = L.powi(3) / (48.0 * ei) + L / 4.0 * shear_flex;
        assert!(gap(mid.deflection.static_exact_max.value, pl3, pl3) < 1e-9);
        assert!(gap(mid.shear.static_exact_max.value, 0.5, 1.0) < 1e-8);
    }
}

/// The largest deflection at `x` of a simply supported span under a unit load anywhere: the
/// textbook `b x (L^2 - b^2 - x^2) / (6 E I L)` (`x <= a`, `b = L - a`, mirrored otherwise)
/// plus the shear strain's `x (L - a) / (L k A G)`, on 200001 load positions refined by a
/// parabola.
fn textbook_max_deflection(x: f64, ei: f64, shear_flex: f64) -> f64 {
    let d = |a: f64| {
        let (xx, aa) = if x <= a { (x, a) } else { (L - x, L - a) };
        let b = L - aa;
        b * xx * (L * L - b * b - xx * xx) / (6.0 * ei * L) + xx * b / L * shear_flex
    };
    let n = 200_000;
    let h = L / n as f64;
    let (mut best, mut k) = (f64::NEG_INFINITY, 0);
    for i in 0..=n {
        let v = d(i as f64 * h);
        if v > best {
            (best, k) = (v, i);
        }
    }
    if k == 0 || k == n {
        return best;
    }
    let (y0, y1, y2) = (d((k - 1) as f64 * h), best, d((k + 1) as f64 * h));
    let den = y0 - 2.0 * y1 + y2;
    if den < 0.0 {
        y1 - (y2 - y0) * (y2 - y0) / (8.0 * den)
    } else {
        y1
    }
}

/// The static moment's slope along the girder is the static shear (`dM/dx = Q`) on the paper's
/// bridge, both girders, with the shear deformation and the cable: the lines of 641 sections
/// per span under loads on every span, by fourth-order central differences away from the
/// load, to 1e-8 of the largest shear.
#[test]
fn static_moment_slope_is_the_static_shear() {
    for girder in [Girder::Hinged, Girder::Continuous] {
        let b = innoshima(girder, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
        let th = exact(true, true);
        let mut worst: f64 = 0.0;
        for span in 0..3 {
            let l = b.spans()[span].length;
            let h = l / 640.0;
            let xs: Vec<f64> = (0..=640).map(|k| k as f64 * h).collect();
            let lines: Vec<(MeasuringPoint, GirderQuantity)> = xs
                .iter()
                .flat_map(|&x| {
                    [GirderQuantity::Moment, GirderQuantity::Shear]
                        .map(|q| (MeasuringPoint { span, x }, q))
                })
                .collect();
            let sl = SectionLines::new(&b, &th, &lines).unwrap();
            let mut v = vec![0.0; sl.len()];
            for (ls, la) in [(0usize, 101.0), (1, 333.0), (2, 57.0)] {
                sl.values(ls, la, &mut v);
                let m = |k: usize| v[2 * k];
                let q = |k: usize| v[2 * k + 1];
                let qmax = (0..=640).map(|k| q(k).abs()).fold(0.0, f64::max);
                for (k, &x) in xs.iter().enumerate().take(639).skip(2) {
                    if ls == span && (x - la).abs() < 3.0 * h {
                        continue;
                    }
                    let dm = (m(k - 2) - 8.0 * m(k - 1) + 8.0 * m(k + 1) - m(k + 2)) / (12.0 * h);
                    let g = gap(dm, q(k), qmax);
                    assert!(
                        g < 1e-8,
                        "{girder:?} span {span} x {x} load {ls}/{la}: {g:e}"
                    );
                    worst = worst.max(g);
                }
            }
        }
        eprintln!("{girder:?}: dM/dx = Q worst gap {worst:e}");
    }
}

/// Slow crossings in the exact model: as modes are added (2, 6, 12, 20) and the speed drops
/// (1, 0.25, 0.1, 0.04 m/s), the dynamic envelopes of deflection and moment at every interior
/// section (9 per span) tend to the exact static envelopes (max and min), and to the static
/// envelopes of the same modes. The gaps, relative to each quantity's largest static
/// magnitude over the sections, shrink at every step.
#[test]
fn slow_crossings_tend_to_the_exact_static_envelopes() {
    let b = paper_bridge();
    let th = exact(true, true);
    let sections: Vec<MeasuringPoint> = section_points(&b, SectionSpacing::PerSpan(9))
        .unwrap()
        .into_iter()
        .filter(|p| p.x > 0.0 && p.x < b.spans()[p.span].length)
        .collect();
    let opts = ResponseOptions {
        histories: false,
        free_window: FreeWindow::Seconds(0.0),
        sections,
        ..Default::default()
    };
    let (mut gaps, mut modal) = (Vec::new(), Vec::new());
    for (k, v) in [(2usize, 1.0), (6, 0.25), (12, 0.1), (20, 0.04)] {
        let modes = engine_modes(&b, th, k);
        let r = moving_load_response(
            &b,
            &th,
            &modes,
            &MovingLoad::single(1.0, v),
            &[MeasuringPoint { span: 1, x: 385.0 }],
            &opts,
        )
        .unwrap();
        let of = |pick: fn(&SectionResponse) -> &SectionQuantity, modal: bool| {
            let scale = r
                .sections
                .iter()
                .map(|s| {
                    let q = pick(s);
                    q.static_exact_max
                        .value
                        .abs()
                        .max(q.static_exact_min.value.abs())
                })
                .fold(0.0, f64::max);
            r.sections
                .iter()
                .map(|s| {
                    let q = pick(s);
                    let (smax, smin) = if modal {
                        (q.static_max.value, q.static_min.value)
                    } else {
                        (q.static_exact_max.value, q.static_exact_min.value)
                    };
                    gap(q.max.value, smax, scale).max(gap(q.min.value, smin, scale))
                })
                .fold(0.0, f64::max)
        };
        gaps.push((of(|s| &s.deflection, false), of(|s| &s.moment, false)));
        modal.push((of(|s| &s.deflection, true), of(|s| &s.moment, true)));
    }
    eprintln!("slow crossings, (deflection, moment) gaps to the exact statics: {gaps:?}");
    eprintln!("slow crossings, (deflection, moment) gaps to the modal statics: {modal:?}");
    // The truncation: every step closer, the moment (a kinked line, its modal series
    // converging like 1/n) slower than the deflection; at 20 modes (measured) 1.1 % and 19 %.
    assert!(
        gaps.windows(2).all(|w| w[1].0 < w[0].0 && w[1].1 < w[0].1),
        "{gaps:?}"
    );
    assert!(gaps[3].0 < 0.02 && gaps[3].1 < 0.25, "{gaps:?}");
    // The dynamics: the slow crossing tends to the static curve of the same modes.
    assert!(
        modal.windows(2).all(|w| w[1].0 < w[0].0 && w[1].1 < w[0].1),
        "{modal:?}"
    );
    assert!(modal[3].0 < 1e-3 && modal[3].1 < 1e-3, "{modal:?}");
}

/// A sweep's sections are the extremes over its speeds, `critical` naming the speed of each;
/// equal to the single crossings' (to rounding).
#[test]
fn sweep_sections_are_the_extremes_over_the_speeds() {
    let b = paper_bridge();
    let th = Theory::default();
    let modes = engine_modes(&b, th, 8);
    let opts = ResponseOptions {
        histories: false,
        sections: section_points(&b, SectionSpacing::PerSpan(5)).unwrap(),
        ..Default::default()
    };
    let pt = [MeasuringPoint { span: 1, x: 385.0 }];
    let speeds = [15.0, 20.0, 25.0];
    let s = sweep(
        &b,
        &th,
        &modes,
        &SpeedGrid::Speeds {
            from: 15.0,
            to: 25.0,
            step: 5.0,
        },
        &MovingLoad::single(1.0, 1.0),
        &pt,
        &opts,
    )
    .unwrap();
    let singles: Vec<_> = speeds
        .iter()
        .map(|&v| {
            moving_load_response(&b, &th, &modes, &MovingLoad::single(1.0, v), &pt, &opts).unwrap()
        })
        .collect();
    assert_eq!(s.sections.sections.len(), 15);
    for (i, sec) in s.sections.sections.iter().enumerate() {
        let c = &s.sections.critical[i];
        let (mut best, mut at) = (f64::NEG_INFINITY, 0.0);
        let (mut least, mut least_at) = (f64::INFINITY, 0.0);
        for (r, &v) in singles.iter().zip(&speeds) {
            let q = &r.sections[i].moment;
            if q.max.value > best {
                (best, at) = (q.max.value, v);
            }
            if q.min.value < least {
                (least, least_at) = (q.min.value, v);
            }
        }
        assert_eq!(sec.moment.max.value, best, "section {i}");
        assert_eq!(c.moment.max.speed, at);
        assert_eq!(sec.moment.min.value, least);
        assert_eq!(c.moment.min.speed, least_at);
        let acc_best = singles
            .iter()
            .map(|r| r.sections[i].acceleration.max.value)
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(sec.acceleration.max.value, acc_best);
    }
}

/// A train envelope's sections: each extreme is the largest over the trains and speeds, and
/// its `critical` crossing (train, speed) gives it again as a single crossing.
#[test]
fn envelope_sections_name_their_train_and_speed() {
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let modes = engine_modes(&b, th, 6);
    let trains = vec![
        builtin_for(&b, "HSLM-A1").unwrap(),
        builtin_for(&b, "HSLM-A5").unwrap(),
    ];
    let speeds = [40.0, 60.0, 80.0];
    let opts = ResponseOptions {
        histories: false,
        accelerations: true,
        sections: section_points(&b, SectionSpacing::PerSpan(3)).unwrap(),
        ..Default::default()
    };
    let pt = [MeasuringPoint { span: 1, x: 385.0 }];
    let e = envelope(&b, &th, &modes, &trains, &speeds, &pt, &opts).unwrap();
    assert_eq!(e.sections.sections.len(), 9);
    let mid = 4;
    let sec = &e.sections.sections[mid];
    let c = e.sections.critical[mid];
    let single = |t: usize, v: f64| {
        // The envelope's crossings do not keep the free window's own extremes.
        let o = ResponseOptions {
            free_extremes: false,
            ..opts.clone()
        };
        moving_load_response(&b, &th, &modes, &trains[t].at(v), &pt, &o).unwrap()
    };
    let r = single(c.deflection.max.train, c.deflection.max.speed);
    assert!(
        gap(
            r.sections[mid].deflection.max.value,
            sec.deflection.max.value,
            sec.deflection.max.value
        ) < 1e-12,
        "{} vs {}",
        r.sections[mid].deflection.max.value,
        sec.deflection.max.value
    );
    let r = single(c.moment.min.train, c.moment.min.speed);
    assert!(
        gap(
            r.sections[mid].moment.min.value,
            sec.moment.min.value,
            sec.moment.max.value
        ) < 1e-12
    );
    // Every other crossing stays within it.
    for t in 0..2 {
        for &v in &speeds {
            let r = single(t, v);
            assert!(
                r.sections[mid].deflection.max.value <= sec.deflection.max.value * (1.0 + 1e-12)
            );
        }
    }
}

fn section_request() -> Value {
    let mut body = example("innoshima-response");
    body["sections"] = json!({"per_span": 5});
    body["histories"] = json!(false);
    body
}

/// The HTTP answer: one entry per section in span and x order with every field, spans
/// 1-based; the sweep's and the envelope's with `critical` (the envelope's naming trains).
#[tokio::test]
async fn the_answer_holds_the_sections() {
    let app = app();
    let a = post_json(&app, "/response", &section_request()).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let j = a.json();
    let s = j["sections"].as_array().unwrap();
    assert_eq!(s.len(), 15);
    assert_eq!(
        (s[0]["span"].as_u64(), s[14]["span"].as_u64()),
        (Some(1), Some(3))
    );
    let mid = &s[7];
    assert_eq!(mid["x"], json!(385.0));
    for k in ["deflection", "moment", "shear", "acceleration"] {
        for f in ["max", "min"] {
            assert!(mid[k][f].is_f64(), "{k}.{f}");
            assert!(mid[k][format!("{f}_at")]["time"].is_f64(), "{k}.{f}_at");
        }
    }
    for k in ["static_deflection", "static_moment", "static_shear"] {
        assert!(mid[k]["max"].is_f64() && mid[k]["min"].is_f64(), "{k}");
    }
    assert!(mid["deflection_amplification"].is_f64());
    assert!(mid["moment_amplification"].is_f64());
    assert!(mid.get("critical").is_none());
    // Sagging positive: the main span's middle sags under the load.
    assert!(mid["static_moment"]["max"].as_f64().unwrap() > 0.0);
    // At the abutment: no amplification.
    assert!(s[0].get("deflection_amplification").is_none());
    // The same point in `points` agrees.
    let p = &j["points"][0];
    let (a, b) = (
        p["static_exact_max"].as_f64().unwrap(),
        mid["static_deflection"]["max"].as_f64().unwrap(),
    );
    assert!(gap(a, b, a) < 1e-12, "{a} {b}");

    let mut sw = example("innoshima-sweep-alpha");
    sw["sections"] = json!({"per_span": 3});
    sw["max_modes"] = json!(6);
    sw["alpha"] = json!({"from": 0.05, "to": 0.15, "step": 0.05});
    let a = post_json(&app, "/sweep", &sw).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let j = a.json();
    let s = j["sections"].as_array().unwrap();
    assert_eq!(s.len(), 9);
    assert!(
        s[4]["critical"]["deflection"]["max"]["speed"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert!(s[4]["critical"]["deflection"]["max"].get("train").is_none());

    let mut env = example("innoshima-hslm-envelope");
    env["max_modes"] = json!(6);
    env["sections"] = json!({"per_span": 3});
    let a = post_json(&app, "/sweep", &env).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let j = a.json();
    let s = j["sections"].as_array().unwrap();
    assert_eq!(s.len(), 9);
    let trains: Vec<Value> = j["envelope"]["trains"].as_array().unwrap().clone();
    let named = &s[4]["critical"]["moment"]["max"]["train"];
    assert!(trains.contains(named), "{named}");
}

/// With sections, the CSV is one row per section, every column named in the spec's
/// description of the CSV answer with its unit; the SVG draws the envelopes along the bridge,
/// supports marked, units in the axis labels, an envelope's acceleration limit drawn.
#[tokio::test]
async fn sections_csv_and_svg() {
    let app = app();
    let spec = bridge_dynamics::http::openapi::spec_value();
    let a = post_json(&app, "/response?format=csv", &section_request()).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let text = a.text();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(lines.count(), 15);
    for route in ["/response", "/sweep"] {
        let d = spec["paths"][route]["post"]["responses"]["200"]["description"]
            .as_str()
            .unwrap();
        for c in &header {
            assert!(d.contains(&format!("`{c}`")), "{route}: {c} not described");
        }
    }
    let j = post_json(&app, "/response", &section_request())
        .await
        .json();
    let row: Vec<&str> = text.lines().nth(8).unwrap().split(',').collect();
    let mid = &j["sections"][7];
    assert_eq!(
        row[3].parse::<f64>().unwrap(),
        mid["deflection"]["max"].as_f64().unwrap()
    );
    assert_eq!(row[2].parse::<f64>().unwrap(), 250.0 + 385.0);

    let s = post_json(&app, "/response?format=svg", &section_request()).await;
    assert_eq!(s.status, 200);
    let t = s.text();
    assert!(t.trim_end().ends_with("</svg>"));
    for want in [
        "Deflection envelope",
        "Bending-moment envelope",
        "Acceleration envelope",
        "position along the bridge [length]",
        "moment M [force length]",
        "acceleration [length/s^2]",
    ] {
        assert!(t.contains(want), "lacks {want}");
    }
    let mut env = example("innoshima-hslm-envelope");
    env["max_modes"] = json!(4);
    env["sections"] = json!({"per_span": 3});
    env["envelope"]["acceleration_limit"] = json!(3.5);
    let s = post_json(&app, "/sweep?format=svg", &env).await;
    assert_eq!(s.status, 200, "{}", s.text());
    let t = s.text();
    assert!(t.contains("limit +3.5") && t.contains("[kN m]") && t.contains("[m/s^2]"));
    let c = post_json(&app, "/sweep?format=csv", &env).await;
    assert_eq!(c.text().lines().count(), 10);
}

/// Bad `sections`: unknown fields, fewer than 2 per span, a step of 0, negative or over the
/// shortest span, both or neither of `per_span` and `step`, too many sections, `sections` in
/// the section study, and work over the limit: each a 4xx naming the field, never a 5xx.
#[tokio::test]
async fn bad_sections_are_refused_at_the_field() {
    let app = app();
    let cases: Vec<(Value, &str)> = vec![
        (json!({"per_span": 5, "every": 3}), "/sections"),
        (json!({"per_span": 1}), "/sections/per_span"),
        (json!({"per_span": 0}), "/sections/per_span"),
        (json!({"step": 0.0}), "/sections/step"),
        (json!({"step": -5.0}), "/sections/step"),
        (json!({"step": 300.0}), "/sections/step"),
        (json!({"per_span": 5, "step": 10.0}), "/sections"),
        (json!({}), "/sections"),
        (json!({"per_span": 1000}), "/sections"),
        (json!({"step": 0.01}), "/sections"),
        (json!("many"), "/sections"),
    ];
    for (sections, at) in cases {
        let mut body = section_request();
        body["sections"] = sections.clone();
        let a = post_json(&app, "/response", &body).await;
        assert!(a.status.is_client_error(), "{sections}: {}", a.status);
        let ptrs = a.pointers();
        assert!(
            ptrs.iter().any(|p| p.starts_with(at)),
            "{sections}: {ptrs:?} ({})",
            a.text()
        );
        let mut sw = example("innoshima-hslm-envelope");
        sw["sections"] = sections.clone();
        let a = post_json(&app, "/sweep", &sw).await;
        assert!(a.status.is_client_error(), "sweep {sections}: {}", a.status);
        assert!(
            a.pointers().iter().any(|p| p.starts_with(at)),
            "sweep {sections}"
        );
    }
    let mut study = example("innoshima-section-study");
    study["sections"] = json!({"per_span": 3});
    let a = post_json(&app, "/sweep", &study).await;
    assert_eq!(a.status, 422);
    assert!(
        a.pointers().contains(&"/sections".to_string()),
        "{}",
        a.text()
    );
    // Over the work limit: a 422 naming the limit, at `/sections`.
    let tight = bridge_dynamics::http::router(state(Config {
        work_limit: Some(0.002),
        ..Config::default()
    }));
    let mut body = section_request();
    body["sections"] = json!({"per_span": 400});
    let a = send(
        &tight,
        axum::http::Request::post("/response")
            .header("content-type", "application/json")
            .body(axum::body::Body::from(body.to_string()))
            .unwrap(),
    )
    .await;
    assert_eq!(a.status, 422, "{}", a.text());
    let p = a.problem(422);
    assert!(
        p["detail"].as_str().unwrap().contains("core-seconds"),
        "{p}"
    );
    assert!(a.pointers().contains(&"/sections".to_string()), "{p}");
}

/// `SectionLines` (all the sections' lines from one compatibility inverse) gives the values of
/// `SectionInfluence` (one line each), for deflection, moment, shear, slope and rotation on
/// the paper's bridge, hinged and continuous girders, roller and hinged saddles, loads on every
/// span: to 1e-12 of each line's largest value.
#[test]
fn section_lines_are_the_section_influence_lines() {
    use bridge_dynamics::engine::statics::SectionInfluence;
    let th = exact(true, true);
    let mut worst: f64 = 0.0;
    for (girder, connection) in [
        (Girder::Hinged, Connection::Roller),
        (Girder::Continuous, Connection::Hinged),
    ] {
        let b = innoshima(girder, connection, INNOSHIMA_TOWER_FORCE);
        let quantities = [
            GirderQuantity::Deflection,
            GirderQuantity::Moment,
            GirderQuantity::Shear,
            GirderQuantity::Slope,
            GirderQuantity::Rotation,
        ];
        let sections = [(0usize, 0.0), (0, 80.0), (1, 385.0), (1, 770.0), (2, 200.0)];
        let lines: Vec<(MeasuringPoint, GirderQuantity)> = sections
            .iter()
            .flat_map(|&(span, x)| quantities.map(|q| (MeasuringPoint { span, x }, q)))
            .collect();
        let sl = SectionLines::new(&b, &th, &lines).unwrap();
        for (i, &(p, q)) in lines.iter().enumerate() {
            let si = SectionInfluence::new(&b, &th, p, q).unwrap();
            let loads: Vec<(usize, f64)> = (0..3)
                .flat_map(|s| {
                    let l = b.spans()[s].length;
                    (0..=20).map(move |k| (s, l * k as f64 / 20.0 + if k == 7 { 0.3 } else { 0.0 }))
                })
                .collect();
            let scale = loads
                .iter()
                .map(|&(s, a)| si.value(s, a).abs())
                .fold(f64::MIN_POSITIVE, f64::max);
            for &(s, a) in &loads {
                let g = gap(sl.value(i, s, a), si.value(s, a), scale);
                assert!(g < 1e-12, "{girder:?} {p:?} {q:?} load {s}/{a}: {g:e}");
                worst = worst.max(g);
            }
        }
    }
    eprintln!("SectionLines = SectionInfluence: worst gap {worst:e}");
}
