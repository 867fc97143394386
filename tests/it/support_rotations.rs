//! The support rotations of a moving-load response (issue 10 items 5-6): the track's slope
//! `eta'` and the bending rotation `Theta` just left and just right of every support and their
//! kink. The exact statics against the simply supported span's closed forms and against the
//! independent finite-element model on the paper's bridge (both girders, both saddles, shear
//! deformation on, so that `eta' != Theta`), the dynamic values against the modal sums of the
//! shapes' own slopes (exit state; Newmark in the forced phase), slow crossings against the
//! exact statics, the sweep against single responses, the estimates, and the HTTP answer, its
//! CSV and SVG and its refusals.

use crate::support::fe::{ElementShape, FeModel, Section};
use crate::support::http::{app, example, post_json};
use crate::support::model::*;
use crate::support::model::{BEAM_LENGTH as L, paper_forms as variants, simple_beam as beam};
use bridge_dynamics::engine::Mode;
use bridge_dynamics::engine::response::{
    Damping, FreeWindow, MeasuringPoint, MovingLoad, ResponseOptions, SupportRotationResponse,
    TowerQuantity, moving_load_response,
};
use bridge_dynamics::engine::statics::{GirderQuantity, SectionInfluence};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};
use nalgebra::DMatrix;
use serde_json::json;

fn options() -> ResponseOptions {
    ResponseOptions {
        support_rotations: true,
        free_window: FreeWindow::Periods(2.0),
        damping: Damping::None,
        ..Default::default()
    }
}

/// Figures in scientific notation.
fn sci(v: &[f64]) -> String {
    let t: Vec<String> = v.iter().map(|g| format!("{g:.2e}")).collect();
    format!("[{}]", t.join(", "))
}

fn peak_of(q: &TowerQuantity) -> f64 {
    q.max.value.abs().max(q.min.value.abs())
}

/// Every quantity of a support with its name: `(side, quantity, slope?, values)`; `side` "left",
/// "right" or "kink".
fn quantities(s: &SupportRotationResponse) -> Vec<(&'static str, &'static str, &TowerQuantity)> {
    let mut out = Vec::new();
    for (name, side) in [
        ("left", s.left.as_ref()),
        ("right", s.right.as_ref()),
        ("kink", Some(&s.kink)),
    ] {
        if let Some(side) = side {
            out.push((name, "slope", &side.slope));
            out.push((name, "theta", &side.theta));
        }
    }
    out
}

/// `max_a f(a)` on `[0, l]` by a fine scan and golden sections (f smooth and unimodal near its
/// peak), to 1e-13 of `l`.
fn maximise(l: f64, f: impl Fn(f64) -> f64) -> f64 {
    let n: usize = 2000;
    let k = (0..=n)
        .max_by(|&i, &j| f(l * i as f64 / n as f64).total_cmp(&f(l * j as f64 / n as f64)))
        .unwrap();
    let (mut a, mut b) = (
        l * (k.saturating_sub(1)) as f64 / n as f64,
        l * ((k + 1).min(n)) as f64 / n as f64,
    );
    let g = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-13 * l {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c) >= f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    f(0.5 * (a + b))
}

/// A simply supported span without a cable: the answer has the two abutments, the left one only
/// its `right` side and the right one only its `left` side, each kink the side (negated at the
/// right abutment). The exact static extremes of a single crossing force are the closed forms'
/// suprema over the load's position: `Theta` at the left end `a b (L + b) / (6 E I L)` (b = L - a),
/// largest `L^2 / (9 sqrt 3 E I)`, the track's slope adding the reaction's shear strain `b / (L k
/// A G)` (largest by a golden-section search of the closed form); at the right end the same
/// negated. To 1e-10, with and without shear deformation. The lines are 0 with the load off the
/// bridge, so the other extremes are 0.
#[test]
fn simply_supported_span_end_slopes_are_the_closed_forms() {
    let b = beam();
    let sp = &b.spans()[0];
    let (ei, kag) = (sp.bending_stiffness(), sp.shear_stiffness());
    for (th, phi) in [
        (Theory::bernoulli_euler(), 0.0),
        (Theory::default(), 1.0 / kag),
    ] {
        let ms = engine_modes(&b, th, 12);
        let r = moving_load_response(
            &b,
            &th,
            &ms,
            &MovingLoad::single(1.0, 10.0),
            &[MeasuringPoint {
                span: 0,
                x: L / 2.0,
            }],
            &options(),
        )
        .unwrap();
        let s = &r.support_rotations;
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].support, s[1].support), (0, 1));
        assert!(s[0].left.is_none() && s[0].right.is_some());
        assert!(s[1].left.is_some() && s[1].right.is_none());
        let theta_max = L * L / (9.0 * 3f64.sqrt() * ei);
        let bending = |a: f64| a * (L - a) * (2.0 * L - a) / (6.0 * ei * L);
        let slope_max = maximise(L, |a| bending(a) + phi * (L - a) / L);
        let theta_found = maximise(L, bending);
        assert!((theta_found / theta_max - 1.0).abs() < 1e-13);
        let right0 = s[0].right.as_ref().unwrap();
        let left1 = s[1].left.as_ref().unwrap();
        let mut worst: f64 = 0.0;
        for (q, want_max) in [
            (&right0.theta, theta_max),
            (&right0.slope, slope_max),
            (&left1.theta, theta_max),
            (&left1.slope, slope_max),
        ] {
            // The left end's lines are >= 0, the right end's <= 0.
            let (hi, lo) = if q.static_exact_max.value > 0.0 {
                (q.static_exact_max.value, q.static_exact_min.value)
            } else {
                (-q.static_exact_min.value, -q.static_exact_max.value)
            };
            worst = worst.max((hi / want_max - 1.0).abs());
            assert!((hi / want_max - 1.0).abs() < 1e-10, "{hi} vs {want_max}");
            assert!(lo.abs() < 1e-14 * want_max, "{lo}");
        }
        assert!(right0.slope.static_exact_max.value > 0.0);
        assert!(left1.slope.static_exact_min.value < 0.0);
        // The kinks: the side at the left abutment, its negative at the right one.
        assert_eq!(s[0].kink.slope.max.value, right0.slope.max.value);
        assert_eq!(
            s[0].kink.theta.static_exact_max,
            right0.theta.static_exact_max
        );
        assert!((s[1].kink.slope.max.value + left1.slope.min.value).abs() < 1e-15 * slope_max);
        assert!(
            (s[1].kink.theta.static_exact_max.value + left1.theta.static_exact_min.value).abs()
                < 1e-15 * theta_max
        );
        eprintln!(
            "simply supported (phi = {phi:e}): end slope {slope_max:e}, rotation {theta_max:e}, \
             exact statics within {worst:e}"
        );
    }
}

/// The FE model's support values under a unit load at every free node: per support and side
/// present, `(Theta, eta')` lines, each `[span][node]` (0 at the supports' nodes).
type FeLines = Vec<(usize, &'static str, [Vec<Vec<f64>>; 2])>;

fn fe_support_lines(bridge: &Bridge, theory: &Theory, per_span: usize) -> FeLines {
    let n = bridge.spans().len();
    let fe = FeModel::new(bridge, theory, &vec![per_span; n]);
    let (k, _) = fe.dense();
    let lu = k.lu();
    let nodes: Vec<(usize, usize)> = (0..n)
        .flat_map(|s| (1..per_span).map(move |k| (s, k)))
        .collect();
    let mut rhs = DMatrix::zeros(fe.ndof, nodes.len());
    for (c, &(s, k)) in nodes.iter().enumerate() {
        rhs[(fe.spans[s].eta[k].unwrap(), c)] = 1.0;
    }
    let u = lu.solve(&rhs).unwrap();
    // eta' = Theta + gamma at a span end: the node's Theta DOF and the shear strain gamma =
    // eta' - Theta, constant in each element (the element's own shape functions), extrapolated
    // linearly to the end from the two end elements' (their mean is their middle's to O(h^2)).
    let track = |s: usize, end: bool, c: usize| -> f64 {
        let mesh = &fe.spans[s];
        let sec = Section::of(bridge, s, theory);
        let h = mesh.length / mesh.elements as f64;
        let shape = ElementShape::new(h, sec.kag.map_or(0.0, |kag| sec.ei / kag));
        let v = shape.values(0.0);
        let gamma = |e: usize| -> f64 {
            let dofs = [
                mesh.eta[e],
                mesh.theta[e],
                mesh.eta[e + 1],
                mesh.theta[e + 1],
            ];
            (0..4)
                .map(|d| dofs[d].map_or(0.0, |g| (v.deta[d] - v.theta[d]) * u[(g, c)]))
                .sum()
        };
        let ne = mesh.elements;
        let (e1, e2, node) = if end { (ne - 1, ne - 2, ne) } else { (0, 1, 0) };
        mesh.theta[node].map_or(0.0, |d| u[(d, c)]) + 1.5 * gamma(e1) - 0.5 * gamma(e2)
    };
    let mut out = Vec::new();
    for j in 0..=n {
        for (name, span, end) in [("left", j.wrapping_sub(1), true), ("right", j, false)] {
            if span >= n {
                continue;
            }
            let node = if end { per_span } else { 0 };
            let theta_dof = fe.spans[span].theta[node].expect("a pinned end's slope");
            let mut lines: [Vec<Vec<f64>>; 2] = [
                vec![vec![0.0; per_span + 1]; n],
                vec![vec![0.0; per_span + 1]; n],
            ];
            for (c, &(s, k)) in nodes.iter().enumerate() {
                lines[0][s][k] = u[(theta_dof, c)];
                lines[1][s][k] = track(span, end, c);
            }
            out.push((j, name, lines));
        }
    }
    out
}

/// The largest value of a span's nodal line `y[1..ne-1]` (the support nodes' values are the load
/// on the support): the quartic through five consecutive free nodes around each node, maximised
/// between its neighbours, extrapolated to the span's ends from the first or last five (the
/// one-sided limit where the load reaches the support).
fn fe_line_max(y: &[f64]) -> f64 {
    let ne = y.len() - 1;
    let mut best = f64::NEG_INFINITY;
    for k in 1..ne {
        let i0 = (k.saturating_sub(2)).clamp(1, ne - 5);
        let ys: Vec<f64> = (i0..i0 + 5).map(|i| y[i]).collect();
        let quartic = |u: f64| -> f64 {
            (0..5)
                .map(|i| {
                    let li: f64 = (0..5)
                        .filter(|&m| m != i)
                        .map(|m| (u - (i0 + m) as f64) / (i as f64 - m as f64))
                        .product();
                    ys[i] * li
                })
                .sum()
        };
        let (lo, hi) = ((k - 1) as f64, (k + 1) as f64);
        for i in 0..=400 {
            best = best.max(quartic(lo + (hi - lo) * i as f64 / 400.0));
        }
    }
    best
}

/// The exact statics on the paper's bridge in four forms with shear deformation (exact model):
/// (1) the support lines of `SectionInfluence` (the engine's exact lines of these rows) against
/// the independent FE model's (its support DOF `Theta`, and `eta'` from the end element's own
/// shape functions) under a unit load at every free node, converging under mesh halving; (2)
/// the answer's exact static extremes against the FE lines' (quartic refinement, the one-sided
/// limits at the supports included); (3) a continuous girder's `Theta` is the same on both sides
/// of a tower, its `eta'` not (the reaction's shear strain), a hinged girder's both differ; the
/// kinks are right - left.
#[test]
fn support_statics_against_the_fe_model() {
    let theory = exact(true, false);
    for (name, bridge) in variants() {
        let n = bridge.spans().len();
        let ms = engine_modes(&bridge, theory, 8);
        let r = moving_load_response(
            &bridge,
            &theory,
            &ms,
            &MovingLoad::single(1.0, 20.0),
            &[MeasuringPoint { span: 1, x: 385.0 }],
            &options(),
        )
        .unwrap();
        assert_eq!(r.support_rotations.len(), n + 1);
        let meshes = [16usize, 32, 64, 128];
        // Per mesh, per support side and quantity (Theta, eta'): the FE values at the coarsest
        // mesh's free nodes and the FE line's (max, min); and the exact values there.
        let mut fe_values: Vec<Vec<[Vec<f64>; 2]>> = Vec::new();
        let mut fe_extremes: Vec<Vec<[(f64, f64); 2]>> = Vec::new();
        let mut exact_values: Vec<[Vec<f64>; 2]> = Vec::new();
        let mut ours: Vec<[(f64, f64, f64); 2]> = Vec::new();
        for (m, &per_span) in meshes.iter().enumerate() {
            let fe = fe_support_lines(&bridge, &theory, per_span);
            let stride = per_span / meshes[0];
            let (mut values, mut extremes) = (Vec::new(), Vec::new());
            for (j, side, lines) in &fe {
                let s = &r.support_rotations[*j];
                let mine = if *side == "left" { &s.left } else { &s.right };
                let mine = mine.as_ref().unwrap();
                let (span, x) = if *side == "left" {
                    (j - 1, bridge.spans()[j - 1].length)
                } else {
                    (*j, 0.0)
                };
                let mut v2: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
                let mut e2 = [(0.0, 0.0); 2];
                let mut x2: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
                let mut o2 = [(0.0, 0.0, 0.0); 2];
                for (qi, (quantity, q)) in [
                    (GirderQuantity::Rotation, &mine.theta),
                    (GirderQuantity::Slope, &mine.slope),
                ]
                .into_iter()
                .enumerate()
                {
                    let si = SectionInfluence::new(
                        &bridge,
                        &theory,
                        MeasuringPoint { span, x },
                        quantity,
                    )
                    .unwrap();
                    let (mut fmax, mut fmin) = (0.0f64, 0.0f64);
                    for (ls, y) in lines[qi].iter().enumerate() {
                        let h = bridge.spans()[ls].length / meshes[0] as f64;
                        for k in 1..meshes[0] {
                            v2[qi].push(y[k * stride]);
                            if m == 0 {
                                x2[qi].push(si.value(ls, k as f64 * h));
                            }
                        }
                        fmax = fmax.max(fe_line_max(y));
                        let neg: Vec<f64> = y.iter().map(|v| -v).collect();
                        fmin = fmin.min(-fe_line_max(&neg));
                    }
                    e2[qi] = (fmax, fmin);
                    let peak = q
                        .static_exact_max
                        .value
                        .abs()
                        .max(q.static_exact_min.value.abs());
                    o2[qi] = (q.static_exact_max.value, q.static_exact_min.value, peak);
                }
                values.push(v2);
                extremes.push(e2);
                if m == 0 {
                    exact_values.push(x2);
                    ours.push(o2);
                }
            }
            fe_values.push(values);
            fe_extremes.push(extremes);
        }
        // The gaps per mesh (of each line's peak), and of the Richardson limits (the FE error is
        // of order 2) of the meshes 32 and 64 and of 64 and 128 per span.
        let mut line_gaps = [vec![0.0f64; meshes.len()], vec![0.0f64; meshes.len()]];
        let mut extreme_gaps = [vec![0.0f64; meshes.len()], vec![0.0f64; meshes.len()]];
        let (mut rich_line, mut rich_extreme) = ([[0.0f64; 2]; 2], [[0.0f64; 2]; 2]);
        let limit = |coarse: f64, fine: f64| (4.0 * fine - coarse) / 3.0;
        for (c, exact_c) in exact_values.iter().enumerate() {
            for qi in 0..2 {
                let (emax, emin, peak) = ours[c][qi];
                for m in 0..meshes.len() {
                    for (v, e) in fe_values[m][c][qi].iter().zip(&exact_c[qi]) {
                        line_gaps[qi][m] = line_gaps[qi][m].max((v - e).abs() / peak);
                    }
                    let (fmax, fmin) = fe_extremes[m][c][qi];
                    extreme_gaps[qi][m] = extreme_gaps[qi][m]
                        .max((emax - fmax).abs() / peak)
                        .max((emin - fmin).abs() / peak);
                }
                for (p, m) in [1usize, 2].into_iter().enumerate() {
                    let (a, b) = (&fe_values[m][c][qi], &fe_values[m + 1][c][qi]);
                    for (k, e) in exact_c[qi].iter().enumerate() {
                        let lim = limit(a[k], b[k]);
                        rich_line[qi][p] = rich_line[qi][p].max((lim - e).abs() / peak);
                    }
                    let (x1, x2) = (fe_extremes[m][c][qi], fe_extremes[m + 1][c][qi]);
                    rich_extreme[qi][p] = rich_extreme[qi][p]
                        .max((emax - limit(x1.0, x2.0)).abs() / peak)
                        .max((emin - limit(x1.1, x2.1)).abs() / peak);
                }
            }
        }
        for (qi, q) in ["Theta", "eta'"].into_iter().enumerate() {
            eprintln!(
                "{name}: {q} support lines vs FE (16..128 per span) {}, Richardson (32/64, \
                 64/128) {}; extremes {}, Richardson {} (of the peak)",
                sci(&line_gaps[qi]),
                sci(&rich_line[qi]),
                sci(&extreme_gaps[qi]),
                sci(&rich_extreme[qi])
            );
        }
        for qi in 0..2 {
            // A factor near 4 per halving.
            let g = &line_gaps[qi];
            assert!(g.windows(2).all(|w| w[1] < w[0] / 3.0), "{name}: {g:?}");
            // The Richardson limits converge to the engine's lines and extremes.
            for r in [&rich_line[qi], &rich_extreme[qi]] {
                assert!(r[1] < r[0] / 2.0 && r[1] < 2e-5, "{name}: {r:?}");
            }
        }
        // Left and right at the towers.
        for s in &r.support_rotations[1..n] {
            let (l, rt) = (s.left.as_ref().unwrap(), s.right.as_ref().unwrap());
            let hl = l.theta.history.as_ref().unwrap();
            let hr = rt.theta.history.as_ref().unwrap();
            let sl = l.slope.history.as_ref().unwrap();
            let sr = rt.slope.history.as_ref().unwrap();
            let peak = peak_of(&l.theta);
            let theta_jump = hl
                .static_exact
                .iter()
                .zip(&hr.static_exact)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let slope_jump = sl
                .static_exact
                .iter()
                .zip(&sr.static_exact)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let dyn_jump = hl
                .dynamic
                .iter()
                .zip(&hr.dynamic)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if bridge.girder() == Girder::Continuous {
                assert!(theta_jump < 1e-10 * peak, "{name}: {theta_jump:e}");
                assert!(dyn_jump < 1e-10 * peak, "{name}: {dyn_jump:e}");
                assert!(slope_jump > 1e-3 * peak, "{name}: {slope_jump:e}");
            } else {
                assert!(theta_jump > 0.1 * peak, "{name}: {theta_jump:e}");
                assert!(slope_jump > 0.1 * peak, "{name}: {slope_jump:e}");
            }
            // The kink is right - left at every sample.
            let k = s.kink.slope.history.as_ref().unwrap();
            for i in 0..k.dynamic.len() {
                let want = sr.dynamic[i] - sl.dynamic[i];
                assert!((k.dynamic[i] - want).abs() <= 1e-12 * peak_of(&l.slope));
                let want = sr.static_exact[i] - sl.static_exact[i];
                assert!((k.static_exact[i] - want).abs() <= 1e-12 * peak_of(&l.slope));
            }
            eprintln!(
                "{name}: support {}: Theta jump {:.2e}, eta' jump {:.2e} of the peak",
                s.support,
                theta_jump / peak,
                slope_jump / peak
            );
        }
    }
}

/// `q_m` of every mode on the forced samples by Newmark (average acceleration, the modal
/// force `V_m(v t)` of a unit force), `m` steps between samples `dt` apart.
fn newmark_states(
    bridge: &Bridge,
    ms: &[Mode],
    v: f64,
    dt: f64,
    samples: usize,
    m: usize,
) -> Vec<Vec<f64>> {
    let lengths: Vec<f64> = bridge.spans().iter().map(|s| s.length).collect();
    let shape = |mode: &Mode, x: f64| {
        let mut start = 0.0;
        for (i, &l) in lengths.iter().enumerate() {
            if x > start && x < start + l {
                return mode.deflection(i, x - start);
            }
            start += l;
        }
        0.0
    };
    let h = dt / m as f64;
    ms.iter()
        .map(|mode| {
            let w2 = mode.omega * mode.omega;
            let k = w2 + 4.0 / (h * h);
            let (mut q, mut dq, mut a) = (0.0, 0.0, shape(mode, 0.0));
            let mut out = vec![0.0; samples];
            for (j, o) in out.iter_mut().enumerate().skip(1) {
                for s in 1..=m {
                    let t = ((j - 1) * m + s) as f64 * h;
                    let f = shape(mode, v * t);
                    let q1 = (f + 4.0 / (h * h) * q + 4.0 / h * dq + a) / k;
                    let dq1 = 2.0 * (q1 - q) / h - dq;
                    a = 4.0 * (q1 - q) / (h * h) - 4.0 * dq / h - a;
                    (q, dq) = (q1, dq1);
                }
                *o = q;
            }
            out
        })
        .collect()
}

/// The modal weight of a support quantity: the shapes' own `track_slope` (slope) or `slope`
/// (Theta) at the span end, summed right - left for the kink.
fn weight(mode: &Mode, n: usize, support: usize, side: &str, q: &str) -> f64 {
    let at = |span: usize, xi: f64| {
        let s = &mode.spans[span];
        if q == "slope" {
            s.track_slope(xi)
        } else {
            s.slope(xi)
        }
    };
    let left = if support > 0 {
        at(support - 1, 1.0)
    } else {
        0.0
    };
    let right = if support < n { at(support, 0.0) } else { 0.0 };
    match side {
        "left" => left,
        "right" => right,
        _ => right - left,
    }
}

/// The dynamic values are the modal sums of the shapes' slopes: in the free window `sum_m w_m
/// q_m(t)` with the undamped free vibration from the exit state (to 1e-9 of the peak), in the
/// forced phase against Newmark's integration of the same modal equations (the closed form within
/// half of Newmark's h vs h/2 difference of the finer integration, at every forced sample); on
/// the paper's bridge, paper's model with shear and rotary inertia.
#[test]
fn dynamic_support_rotations_are_the_modal_sums() {
    let theory = paper(true, true);
    for (name, bridge) in [variants().swap_remove(1), variants().swap_remove(3)] {
        let n = bridge.spans().len();
        let ms = engine_modes(&bridge, theory, 12);
        let v = 20.0;
        let r = moving_load_response(
            &bridge,
            &theory,
            &ms,
            &MovingLoad::single(1.0, v),
            &[MeasuringPoint { span: 1, x: 385.0 }],
            &options(),
        )
        .unwrap();
        let (tf, nf) = (r.forced_duration, r.forced_samples);
        let dt = r.time[1] - r.time[0];
        let coarse = newmark_states(&bridge, &ms, v, dt, nf, 40);
        let fine = newmark_states(&bridge, &ms, v, dt, nf, 80);
        let (mut free_worst, mut forced_worst, mut spread_worst) = (0.0f64, 0.0f64, 0.0f64);
        let mut checked = 0;
        for s in &r.support_rotations {
            for (side, q, values) in quantities(s) {
                let w: Vec<f64> = ms
                    .iter()
                    .map(|m| weight(m, n, s.support, side, q))
                    .collect();
                let h = &values.history.as_ref().unwrap().dynamic;
                let peak = peak_of(values);
                for (k, &time) in r.time.iter().enumerate().skip(nf - 1) {
                    let tau = time - tf;
                    let sum: f64 = ms
                        .iter()
                        .zip(&r.exit_state)
                        .zip(&w)
                        .map(|((m, [q, dq]), w)| {
                            let om = m.omega;
                            w * (q * (om * tau).cos() + dq / om * (om * tau).sin())
                        })
                        .sum();
                    free_worst = free_worst.max((h[k] - sum).abs() / peak);
                    checked += 1;
                }
                let (mut spread, mut gap) = (0.0f64, 0.0f64);
                for k in 0..nf {
                    let c: f64 = (0..ms.len()).map(|m| w[m] * coarse[m][k]).sum();
                    let f: f64 = (0..ms.len()).map(|m| w[m] * fine[m][k]).sum();
                    spread = spread.max((c - f).abs());
                    gap = gap.max((h[k] - f).abs());
                }
                assert!(spread < 1e-3 * peak, "{name} {side} {q}: {spread:e}");
                assert!(
                    gap < 0.5 * spread,
                    "{name} support {} {side} {q}: {gap:e} vs {spread:e}",
                    s.support
                );
                forced_worst = forced_worst.max(gap / peak);
                spread_worst = spread_worst.max(spread / peak);
                // The refined extremes bound every sample.
                for &y in h {
                    assert!(y <= values.max.value + 1e-12 * peak);
                    assert!(y >= values.min.value - 1e-12 * peak);
                }
            }
        }
        eprintln!(
            "{name}: free window vs the modal sum {free_worst:e}, forced phase vs Newmark \
             {forced_worst:e} (Newmark h vs h/2 up to {spread_worst:e}) of the peak"
        );
        assert!(free_worst < 1e-12, "{name}: {free_worst:e}");
        assert!(checked > 1000);
    }
}

/// The largest gaps over the main span's two ends (the inner supports' four sides) of `a`'s
/// extremes to `b`'s, of the exact static peak: `[Theta, eta']`.
fn end_gaps(
    r: &bridge_dynamics::engine::response::Response,
    a: fn(&TowerQuantity) -> (f64, f64),
    b: fn(&TowerQuantity) -> (f64, f64),
) -> [f64; 2] {
    let mut gaps = [0.0f64; 2];
    for s in &r.support_rotations[1..3] {
        for (side, name, v) in quantities(s) {
            if side == "kink" {
                continue;
            }
            let i = usize::from(name == "slope");
            let peak = v.static_exact_max.value.max(-v.static_exact_min.value);
            let ((a0, a1), (b0, b1)) = (a(v), b(v));
            gaps[i] = gaps[i].max((a0 - b0).abs().max((a1 - b1).abs()) / peak);
        }
    }
    gaps
}

/// Slow crossings (exact model, shear and rotary inertia) at the main span's ends, in two steps.
/// (1) With 12 modes, as the speed falls from 1 to 0.01 m/s the dynamic extremes tend to the
/// modal statics (the same modes), by more than 4 per tenth of the speed (measured 16 and 5 on
/// the hinged girder, 13 and 7 on the continuous one: 1.4e-2, 8.9e-4, 1.8e-4 of the peak there);
/// (2) as modes are added, the modal statics tend to the exact
/// ones: 2, 6, 20, 60 modes each closer (not monotone in between: with 8 to 16 modes the side
/// spans' modes enter and the gap grows again before it falls), `eta'` more slowly than `Theta`
/// (it carries the shear force at the support, whose modal sum converges slowly); and at 60
/// modes and 0.01 m/s the dynamic extremes are within 0.2 % (Theta) and 0.7 % (eta') of the
/// exact static ones.
#[test]
fn slow_crossing_tends_to_the_exact_static_extremes() {
    let theory = exact(true, true);
    let dynamic: fn(&TowerQuantity) -> (f64, f64) = |v| (v.max.value, v.min.value);
    let modal: fn(&TowerQuantity) -> (f64, f64) = |v| (v.static_max.value, v.static_min.value);
    let exact_static: fn(&TowerQuantity) -> (f64, f64) =
        |v| (v.static_exact_max.value, v.static_exact_min.value);
    for bridge in [
        innoshima(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE),
        innoshima(Girder::Continuous, Connection::Roller, 0.0),
    ] {
        let opts = ResponseOptions {
            support_rotations: true,
            histories: false,
            free_window: FreeWindow::Seconds(0.0),
            ..Default::default()
        };
        let run = |k: usize, v: f64| {
            let ms = engine_modes(&bridge, theory, k);
            moving_load_response(
                &bridge,
                &theory,
                &ms,
                &MovingLoad::single(1.0, v),
                &[MeasuringPoint { span: 1, x: 385.0 }],
                &opts,
            )
            .unwrap()
        };
        let by_speed: Vec<[f64; 2]> = [1.0, 0.1, 0.01]
            .into_iter()
            .map(|v| end_gaps(&run(12, v), dynamic, modal))
            .collect();
        let by_modes: Vec<[f64; 2]> = [2usize, 6, 20, 60]
            .into_iter()
            .map(|k| end_gaps(&run(k, 1.0), modal, exact_static))
            .collect();
        let last = end_gaps(&run(60, 0.01), dynamic, exact_static);
        eprintln!(
            "{:?} girder (Theta; eta'): dynamic vs modal static at 1, 0.1, 0.01 m/s (12 modes) \
             {}; {}, modal vs exact static at 2, 6, 20, 60 modes {}; {}, dynamic (60 modes, \
             0.01 m/s) vs exact static {:.2e}; {:.2e} (of the peak)",
            bridge.girder(),
            sci(&by_speed.iter().map(|g| g[0]).collect::<Vec<_>>()),
            sci(&by_speed.iter().map(|g| g[1]).collect::<Vec<_>>()),
            sci(&by_modes.iter().map(|g| g[0]).collect::<Vec<_>>()),
            sci(&by_modes.iter().map(|g| g[1]).collect::<Vec<_>>()),
            last[0],
            last[1]
        );
        for i in 0..2 {
            assert!(
                by_speed.windows(2).all(|w| w[1][i] < w[0][i] / 4.0),
                "{by_speed:?}"
            );
            assert!(
                by_modes.windows(2).all(|w| w[1][i] < w[0][i]),
                "{by_modes:?}"
            );
        }
        assert!(last[0] < 2e-3 && last[1] < 7e-3, "{last:?}");
    }
}

/// A speed sweep's support rotations are the single responses' at each speed (1e-9 of the
/// peak), the statics at alpha = 0.
#[test]
fn sweep_support_rotations_equal_single_responses() {
    use bridge_dynamics::engine::sweep::{SpeedGrid, sweep};
    let theory = paper(true, true);
    let bridge = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let ms = engine_modes(&bridge, theory, 12);
    let point = MeasuringPoint { span: 1, x: 385.0 };
    let opts = ResponseOptions {
        support_rotations: true,
        tower_tops: false,
        cable_force: true,
        histories: false,
        ..Default::default()
    };
    let grid = SpeedGrid::Speeds {
        from: 10.0,
        to: 50.0,
        step: 20.0,
    };
    let load = MovingLoad::single(1.0, 1.0);
    let s = sweep(&bridge, &theory, &ms, &grid, &load, &[point], &opts).unwrap();
    assert_eq!(s.support_rotations.len(), 4);
    assert_eq!(s.cable_force.len(), 1);
    for (k, &v) in s.speed.iter().enumerate() {
        let r = moving_load_response(
            &bridge,
            &theory,
            &ms,
            &MovingLoad::single(1.0, v),
            &[point],
            &opts,
        )
        .unwrap();
        assert_eq!(r.cable_force.len(), 1);
        for (ss, rs) in s.support_rotations.iter().zip(&r.support_rotations) {
            assert_eq!(ss.support, rs.support);
            assert_eq!(ss.left.is_some(), rs.left.is_some());
            assert_eq!(ss.right.is_some(), rs.right.is_some());
            let pairs = [
                (ss.left.as_ref(), rs.left.as_ref()),
                (ss.right.as_ref(), rs.right.as_ref()),
                (Some(&ss.kink), Some(&rs.kink)),
            ];
            for (a, b) in pairs {
                let (Some(a), Some(b)) = (a, b) else { continue };
                for (sq, rq) in [(&a.slope, &b.slope), (&a.theta, &b.theta)] {
                    let peak = peak_of(rq);
                    assert!((sq.max[k] - rq.max.value).abs() <= 1e-9 * peak, "v {v}");
                    assert!((sq.min[k] - rq.min.value).abs() <= 1e-9 * peak, "v {v}");
                    assert_eq!(sq.static_exact_max, rq.static_exact_max.value);
                    assert_eq!(sq.static_exact_min, rq.static_exact_min.value);
                    assert_eq!(sq.amplification.as_ref().map(|a| a[k]), rq.amplification);
                }
            }
        }
    }
    let zero = SpeedGrid::Alpha {
        from: 0.0,
        to: 0.0,
        step: 0.1,
        span: 1,
    };
    let s0 = sweep(&bridge, &theory, &ms, &zero, &load, &[point], &opts).unwrap();
    for s in &s0.support_rotations {
        assert_eq!(
            (s.kink.slope.max[0], s.kink.slope.min[0]),
            (s.kink.slope.static_max, s.kink.slope.static_min)
        );
    }
}

/// The support rows enter the work estimate and the output-size estimate (per support and
/// side and kink two quantities, three series each).
#[test]
fn support_rotations_are_counted_in_the_estimates() {
    use bridge_dynamics::engine::response::{response_seconds, support_row_count};
    use bridge_dynamics::http::dto::response::ResponseRequest;
    use bridge_dynamics::http::limits::response_values;
    use bridge_dynamics::http::pipeline::Format;
    let theory: Theory = paper(true, true);
    let bridge = innoshima(Girder::Hinged, Connection::Hinged, 0.0);
    let ms = engine_modes(&bridge, theory, 12);
    let load = MovingLoad::single(1.0, 20.0);
    let off = ResponseOptions::default();
    let on = ResponseOptions {
        support_rotations: true,
        ..Default::default()
    };
    let without = response_seconds(&bridge, &ms, 1, &load, &off).unwrap();
    let with = response_seconds(&bridge, &ms, 1, &load, &on).unwrap();
    // 3 spans: 2 x (6 sides + 4 kinks) = 20 rows.
    assert_eq!(support_row_count(3), 20);
    assert!(with > 3.0 * without, "{with} vs {without}");
    let mut body = example("innoshima-response");
    let req: ResponseRequest = serde_json::from_value(body.clone()).unwrap();
    let (a, samples) = (response_values(&req, Format::Json), 401 + 101);
    body["support_rotations"] = json!(true);
    let req: ResponseRequest = serde_json::from_value(body).unwrap();
    let b = response_values(&req, Format::Json);
    assert!(b >= a + 20 * 3 * samples, "{b} vs {a}");
    eprintln!("estimates: work {without:.3} -> {with:.3} core-s, output values {a} -> {b}");
}

/// Every key of `value` is a property of the spec's schema `schema`.
fn keys_in_schema(value: &serde_json::Value, schema: &str) {
    let spec = bridge_dynamics::http::openapi::spec_value();
    let props = spec["components"]["schemas"][schema]["properties"]
        .as_object()
        .unwrap_or_else(|| panic!("no schema {schema}"));
    for k in value.as_object().unwrap().keys() {
        assert!(props.contains_key(k), "{k} is not in {schema}");
    }
}

/// `POST /response` with `support_rotations`: one entry per support, the abutments' outer sides
/// omitted, every quantity with its extremes, statics and history in the spec's schemas; the
/// kink right - left; the CSV's columns equal to the JSON histories; the SVG draws them; not
/// asked, not there.
#[tokio::test]
async fn response_support_rotations_over_http() {
    let app = app();
    let mut body = example("innoshima-response");
    body["support_rotations"] = json!(true);
    let a = post_json(&app, "/response", &body).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let r = a.json();
    keys_in_schema(&r, "ResponseResult");
    let supports = r["support_rotations"]
        .as_array()
        .expect("support_rotations");
    assert_eq!(supports.len(), 4);
    let n = r["time"].as_array().unwrap().len();
    for (j, s) in supports.iter().enumerate() {
        keys_in_schema(s, "SupportRotation");
        assert_eq!(s["support"], json!(j));
        assert_eq!(s.get("left").is_some(), j > 0, "{s}");
        assert_eq!(s.get("right").is_some(), j < 3, "{s}");
        for side in ["left", "right", "kink"] {
            let Some(v) = s.get(side) else { continue };
            keys_in_schema(v, "SupportRotationSide");
            for q in ["slope", "theta"] {
                keys_in_schema(&v[q], "SupportRotationValues");
                keys_in_schema(&v[q]["history"], "SupportRotationHistory");
                for k in [
                    "max",
                    "min",
                    "static_max",
                    "static_min",
                    "static_exact_max",
                    "static_exact_min",
                ] {
                    assert!(v[q][k].is_number(), "{side} {q} lacks {k}: {v}");
                }
                assert!(v[q]["max_at"]["time"].is_number());
                assert_eq!(v[q]["history"]["dynamic"].as_array().unwrap().len(), n);
            }
        }
    }
    // The CSV: 3 series of 2 quantities per side and kink (6 sides, 4 kinks), equal to the JSON.
    let c = post_json(&app, "/response?format=csv", &body).await;
    assert_eq!(c.status, 200, "{}", c.text());
    let text = c.text();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let cols: Vec<(usize, &&str)> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.starts_with("support"))
        .collect();
    assert_eq!(cols.len(), 10 * 2 * 3, "{header:?}");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), n);
    for (k, name) in cols {
        let (j, rest) = name
            .strip_prefix("support")
            .unwrap()
            .split_once('_')
            .unwrap();
        let j: usize = j.parse().unwrap();
        let mut parts = rest.splitn(3, '_');
        let (side, q, series) = (
            parts.next().unwrap(),
            parts.next().unwrap(),
            parts.next().unwrap(),
        );
        let want = &supports[j][side][q]["history"][series];
        for (i, row) in rows.iter().enumerate() {
            let (got, w): (f64, f64) = (row[k].parse().unwrap(), want[i].as_f64().unwrap());
            assert!(
                (got - w).abs() <= 4e-16 * w.abs(),
                "{name} row {i}: {got} vs {w}"
            );
        }
    }
    // The SVG draws the track slopes.
    let s = post_json(&app, "/response?format=svg", &body).await;
    assert_eq!(s.status, 200);
    let t = s.text();
    for want in [
        "Track slope right of support 0",
        "Track slope left of support 3",
        "Track slope kink (right - left) at support 1",
    ] {
        assert!(t.contains(want), "lacks {want}");
    }
    // Not asked: not there.
    body["support_rotations"] = json!(false);
    let a = post_json(&app, "/response", &body).await;
    assert_eq!(a.status, 200, "{}", a.text());
    assert!(a.json().get("support_rotations").is_none());
    assert!(
        !post_json(&app, "/response?format=svg", &body)
            .await
            .text()
            .contains("Track slope")
    );
}

/// On a bridge without a cable too, and on a speed sweep (schemas, one value per speed, the
/// static maximum at alpha = 0); refused in the study (a 4xx at `/support_rotations`; an
/// envelope's are in `envelope_rows.rs`); a non-boolean or a misspelt field is a 4xx naming it, never a 5xx.
#[tokio::test]
async fn support_rotations_on_sweeps_and_refusals() {
    let app = app();
    let mut nocable = example("innoshima-response");
    nocable["support_rotations"] = json!(true);
    nocable["bridge"].as_object_mut().unwrap().remove("cable");
    nocable["bridge"].as_object_mut().unwrap().remove("towers");
    let a = post_json(&app, "/response", &nocable).await;
    assert_eq!(a.status, 200, "{}", a.text());
    assert_eq!(a.json()["support_rotations"].as_array().unwrap().len(), 4);
    for (k, v) in [
        ("support_rotations", json!("yes")),
        ("support_rotations", json!(1)),
        ("support_rotation", json!(true)),
    ] {
        let mut b = example("innoshima-response");
        b[k] = v;
        let a = post_json(&app, "/response", &b).await;
        assert!(a.status.is_client_error(), "{k}: {}", a.status);
        assert!(
            a.text().contains(k),
            "{k}: the problem does not name it: {}",
            a.text()
        );
    }
    let mut sweep = example("innoshima-sweep-alpha");
    sweep["alpha"] = json!({"from": 0.0, "to": 0.1, "step": 0.05});
    sweep["support_rotations"] = json!(true);
    let a = post_json(&app, "/sweep", &sweep).await;
    assert_eq!(a.status, 200, "{}", a.text());
    let r = a.json();
    keys_in_schema(&r, "SpeedSweepResult");
    let supports = r["support_rotations"]
        .as_array()
        .expect("support_rotations");
    assert_eq!(supports.len(), 4);
    for s in supports {
        keys_in_schema(s, "SweepSupportRotation");
        for side in ["left", "right", "kink"] {
            let Some(v) = s.get(side) else { continue };
            keys_in_schema(v, "SweepSupportRotationSide");
            for q in ["slope", "theta"] {
                keys_in_schema(&v[q], "SweepSupportRotationValues");
                assert_eq!(v[q]["max"].as_array().unwrap().len(), 3);
                assert_eq!(v[q]["max"][0], v[q]["static_max"]);
            }
        }
    }
    assert!(supports[0].get("left").is_none() && supports[3].get("right").is_none());
    for (k, v) in [
        ("support_rotations", json!("yes")),
        ("support_rotations", json!(1)),
    ] {
        let mut b = sweep.clone();
        b[k] = v;
        let a = post_json(&app, "/sweep", &b).await;
        assert!(a.status.is_client_error(), "{k}: {}", a.status);
        assert!(a.text().contains(k), "{}", a.text());
    }
    let mut study = example("innoshima-section-study");
    study["support_rotations"] = json!(true);
    let a = post_json(&app, "/sweep", &study).await;
    assert!(a.status.is_client_error(), "{}", a.status);
    assert!(
        a.pointers().contains(&"/support_rotations".to_string()),
        "{}",
        a.text()
    );
}
