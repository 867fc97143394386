//! The exact static influence lines of the girder's moment, shear, slope and rotation at a
//! section (`engine::statics::SectionInfluence`, issue 10 item 6): closed forms on a simply
//! supported span, a second route for the deflection (Maxwell's line), on the paper's bridge
//! the moment and shear against the deflection curve itself, differentiated numerically, and
//! the moment against the independent finite-element model.

use crate::support::model::{BEAM_LENGTH as L, paper_forms as variants, simple_beam as beam};
use crate::support::model::{exact, paper};
use bridge_dynamics::engine::response::MeasuringPoint;
use bridge_dynamics::engine::statics::{
    GirderQuantity, InfluenceLine, SectionInfluence, point_load,
};
use bridge_dynamics::model::{Bridge, GirderModel, Theory};

fn line(b: &Bridge, th: &Theory, span: usize, x: f64, q: GirderQuantity) -> SectionInfluence {
    SectionInfluence::new(b, th, MeasuringPoint { span, x }, q).unwrap()
}

/// A simply supported span without a cable is statically determinate, with or without shear
/// deformation: the sagging moment at `x` under a unit load at `a` is `a (L - x) / L` (`a <= x`)
/// or `x (L - a) / L`, so `P L / 4` at mid-span and `P a b / L` under the load; the shear is
/// `-a / L` left of the section's load and `(L - a) / L` right of it, `P / 2` at the support
/// under a central load. To rounding.
#[test]
fn simply_supported_span_moment_and_shear_are_the_textbook_ones() {
    let b = beam();
    for th in [Theory::bernoulli_euler(), Theory::default()] {
        for x in [0.0, 3.0, 10.0, 17.5, L] {
            let m = line(&b, &th, 0, x, GirderQuantity::Moment);
            let q = line(&b, &th, 0, x, GirderQuantity::Shear);
            for k in 0..=40 {
                let a = L * k as f64 / 40.0;
                let want_m = if a <= x {
                    a * (L - x) / L
                } else {
                    x * (L - a) / L
                };
                // At a = x the shear just left of the load.
                let want_q = if a < x { -a / L } else { (L - a) / L };
                assert!(
                    (m.value(0, a) - want_m).abs() < 1e-12 * L,
                    "M({x}) load {a}"
                );
                assert!((q.value(0, a) - want_q).abs() < 1e-12, "Q({x}) load {a}");
            }
        }
        let mid = line(&b, &th, 0, L / 2.0, GirderQuantity::Moment);
        assert!((mid.value(0, L / 2.0) - L / 4.0).abs() < 1e-12 * L);
        let end = line(&b, &th, 0, 0.0, GirderQuantity::Shear);
        assert!((end.value(0, L / 2.0) - 0.5).abs() < 1e-12);
    }
}

/// The end rotations of a simply supported span without a cable (EN 1990 A2.4.4.2.3's
/// quantity): under a unit load at `a` the bending rotation at the left end is the textbook
/// `a (L - a) (2 L - a) / (6 E I L)` whatever the shear deformation, and the track's slope adds
/// the shear strain `Q / (k A G) = (L - a) / (L k A G)`; at the right end `-a (L^2 - a^2) /
/// (6 E I L)`. To rounding.
#[test]
fn simply_supported_span_end_rotations_are_the_textbook_ones() {
    let b = beam();
    let sp = &b.spans()[0];
    let (ei, kag) = (sp.bending_stiffness(), sp.shear_stiffness());
    for (th, shear) in [
        (Theory::bernoulli_euler(), 0.0),
        (Theory::default(), 1.0 / kag),
    ] {
        let rot0 = line(&b, &th, 0, 0.0, GirderQuantity::Rotation);
        let rot1 = line(&b, &th, 0, L, GirderQuantity::Rotation);
        let slope0 = line(&b, &th, 0, 0.0, GirderQuantity::Slope);
        for k in 1..40 {
            let a = L * k as f64 / 40.0;
            let t0 = a * (L - a) * (2.0 * L - a) / (6.0 * ei * L);
            let t1 = -a * (L * L - a * a) / (6.0 * ei * L);
            assert!(
                (rot0.value(0, a) - t0).abs() < 1e-12 * t0.abs(),
                "Theta(0), load {a}"
            );
            assert!(
                (rot1.value(0, a) - t1).abs() < 1e-12 * t1.abs(),
                "Theta(L), load {a}"
            );
            let s0 = t0 + shear * (L - a) / L;
            assert!(
                (slope0.value(0, a) - s0).abs() < 1e-12 * s0.abs(),
                "eta'(0), load {a}"
            );
        }
    }
}

/// Sections and loads over the bridge: the eighth points of every span (ends included).
fn stations(b: &Bridge) -> Vec<(usize, f64)> {
    b.spans()
        .iter()
        .enumerate()
        .flat_map(|(i, s)| (0..=8).map(move |k| (i, s.length * k as f64 / 8.0)))
        .collect()
}

/// The deflection's line by the section's route (the compatibility system inverted, the load's
/// actions at the section) equals Maxwell's line (the deflection under a load at the section),
/// on the paper's bridge in all four forms and both girder models, to 1e-10 of the peak.
#[test]
fn deflection_by_both_routes() {
    for th in [paper(true, true), exact(true, true), exact(false, false)] {
        for (name, b) in variants() {
            let mut worst: f64 = 0.0;
            let mut peak: f64 = 0.0;
            for (s, x) in [(0usize, 125.0), (1, 385.0), (1, 96.25), (2, 200.0)] {
                let a = line(&b, &th, s, x, GirderQuantity::Deflection);
                let m = InfluenceLine::new(&b, &th, MeasuringPoint { span: s, x }).unwrap();
                for (ls, lx) in stations(&b) {
                    let (u, v) = (a.value(ls, lx), m.value(ls, lx));
                    worst = worst.max((u - v).abs());
                    peak = peak.max(v.abs());
                }
            }
            assert!(worst <= 1e-10 * peak, "{name}: {worst:e} of {peak:e}");
        }
    }
}

/// On the paper's bridge (tension in the girder's equation, the cable's uplift, tower moments
/// of a continuous girder) the moment and shear lines against the static deflection curve under
/// each load (the compatibility solve of `point_load`, deflection closed forms only):
/// `M = -E I (eps eta'' + phi q)` away from the load (`phi = 1 / (k A G)`, `eps = 1 + H_w phi`
/// in the exact model with shear deformation, `phi = 0` in the paper's model with a cable and
/// without shear deformation; `q` the cable's uplift) and `Q = dM/dx`, by sixth-order central differences in the
/// section's position, to 1e-6 of each line's peak; and `Q` by the line against `dM/dx` of the
/// line, the same differences.
#[test]
fn moment_and_shear_against_the_deflection_curve() {
    for th in [paper(true, true), exact(false, false), exact(true, true)] {
        for (name, b) in variants() {
            let (mut worst_m, mut peak_m, mut worst_q, mut peak_q) =
                (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for (ls, lx) in [(0usize, 62.5), (1, 192.5), (1, 500.0), (2, 180.0)] {
                let sol = point_load(&b, &th, ls, lx, 1.0).unwrap();
                for (s, x) in [(0usize, 100.0), (1, 385.0), (1, 250.0), (2, 60.0)] {
                    let ei = b.spans()[s].bending_stiffness();
                    let h = 0.5;
                    let eta =
                        |d: f64| sol.quantity(&b, &th, GirderQuantity::Deflection, s, x + d * h);
                    let mo = |d: f64| sol.quantity(&b, &th, GirderQuantity::Moment, s, x + d * h);
                    // Sixth-order central differences.
                    let d2 = (2.0 * eta(-3.0) - 27.0 * eta(-2.0) + 270.0 * eta(-1.0)
                        - 490.0 * eta(0.0)
                        + 270.0 * eta(1.0)
                        - 27.0 * eta(2.0)
                        + 2.0 * eta(3.0))
                        / (180.0 * h * h);
                    let d1 = (-mo(-3.0) + 9.0 * mo(-2.0) - 45.0 * mo(-1.0) + 45.0 * mo(1.0)
                        - 9.0 * mo(2.0)
                        + mo(3.0))
                        / (60.0 * h);
                    let m = line(&b, &th, s, x, GirderQuantity::Moment).value(ls, lx);
                    let q = line(&b, &th, s, x, GirderQuantity::Shear).value(ls, lx);
                    assert!(
                        (m - mo(0.0)).abs() <= 1e-10 * m.abs().max(1.0),
                        "{name}: line vs solve"
                    );
                    // eps = 1 in the paper's model with a cable and without shear deformation.
                    let phi = if th.shear_deformation && th.model == GirderModel::Exact {
                        1.0 / b.spans()[s].shear_stiffness()
                    } else {
                        0.0
                    };
                    // The cable's uplift, a uniform load on the span: `M = -(E I eps eta'' +
                    // E I phi q)` with `q = -(w / H_w) H_p` (downward positive).
                    let uplift = b.cable_unknown_of_span(s).map_or(0.0, |c| {
                        -b.spans()[s].dead_load / b.cable_tension() * sol.cable_forces[c]
                    });
                    let want = -ei * ((1.0 + b.cable_tension() * phi) * d2 + phi * uplift);
                    worst_m = worst_m.max((m - want).abs());
                    peak_m = peak_m.max(m.abs());
                    worst_q = worst_q.max((q - d1).abs());
                    peak_q = peak_q.max(q.abs());
                }
            }
            eprintln!(
                "{name}: moment {:.1e}, shear {:.1e} of the peaks",
                worst_m / peak_m,
                worst_q / peak_q
            );
            assert!(
                worst_m <= 1e-6 * peak_m,
                "{name}: moment {worst_m:e} of {peak_m:e}"
            );
            assert!(
                worst_q <= 1e-6 * peak_q,
                "{name}: shear {worst_q:e} of {peak_q:e}"
            );
        }
    }
}

/// The moment line against the independent finite-element model (exact girder model,
/// Bernoulli-Euler: Hermite cubics; the moment `-E I eta''` at a node as the mean of its two
/// elements' end curvatures, error O(h^2)), on the paper's bridge in its four forms, a section
/// in each span and loads at the other spans' quarter points: under each halving of the mesh
/// the gap shrinks by more than 3 (the order is 2: a factor 4), and the Richardson limit of
/// the two finest meshes is within 1e-5 of the line's peak (9e-7 here).
#[test]
fn moment_line_against_the_finite_element_model() {
    use crate::support::fe::FeModel;
    use nalgebra::DVector;
    let th = exact(false, false);
    for (name, b) in variants() {
        let n = b.spans().len();
        // Sections at nodes of every mesh: 3/8 of each span; loads at quarter points.
        let sections: Vec<(usize, usize)> = (0..n).map(|i| (i, 3)).collect();
        let loads: Vec<(usize, usize)> = (0..n).flat_map(|i| [(i, 2), (i, 6)]).collect();
        let mut fe_values: Vec<Vec<f64>> = Vec::new();
        let meshes = [16usize, 32, 64, 128];
        for &per_span in &meshes {
            let fe = FeModel::new(&b, &th, &vec![per_span; n]);
            let (k, _) = fe.dense();
            let lu = k.lu();
            let eighth = per_span / 8;
            let mut vals = Vec::new();
            for &(ls, lq) in &loads {
                let mut rhs = DVector::zeros(fe.ndof);
                rhs[fe.spans[ls].eta[lq * eighth].expect("free")] = 1.0;
                let u = lu.solve(&rhs).unwrap();
                let at = |s: usize, node: usize| {
                    (
                        fe.spans[s].eta[node].map_or(0.0, |d| u[d]),
                        fe.spans[s].theta[node].map_or(0.0, |d| u[d]),
                    )
                };
                for &(s, q) in &sections {
                    let node = q * eighth;
                    let h = b.spans()[s].length / per_span as f64;
                    let ((e0, t0), (e1, t1), (e2, t2)) =
                        (at(s, node - 1), at(s, node), at(s, node + 1));
                    // eta'' at the node's right end of the left element and left end of the
                    // right element (Hermite cubics).
                    let left = (6.0 * e0 + 2.0 * h * t0 - 6.0 * e1 + 4.0 * h * t1) / (h * h);
                    let right = (-6.0 * e1 - 4.0 * h * t1 + 6.0 * e2 - 2.0 * h * t2) / (h * h);
                    vals.push(-b.spans()[s].bending_stiffness() * 0.5 * (left + right));
                }
            }
            fe_values.push(vals);
        }
        let mut exact_values = Vec::new();
        for &(ls, lq) in &loads {
            for &(s, q) in &sections {
                let x = b.spans()[s].length * q as f64 / 8.0;
                let lx = b.spans()[ls].length * lq as f64 / 8.0;
                exact_values.push(line(&b, &th, s, x, GirderQuantity::Moment).value(ls, lx));
            }
        }
        let peak = exact_values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let gap = |v: &[f64]| {
            v.iter()
                .zip(&exact_values)
                .fold(0.0f64, |a, (f, e)| a.max((f - e).abs()))
        };
        let gaps: Vec<f64> = fe_values.iter().map(|v| gap(v)).collect();
        let richardson: Vec<f64> = fe_values[2]
            .iter()
            .zip(&fe_values[3])
            .map(|(c, f)| (4.0 * f - c) / 3.0)
            .collect();
        let rg = gap(&richardson);
        let gaps_text: Vec<String> = gaps.iter().map(|g| format!("{g:.2e}")).collect();
        eprintln!("{name}: FE moment gaps {gaps_text:?}, Richardson {rg:.1e}, of peak {peak:.3e}");
        assert!(
            gaps.windows(2).all(|w| w[1] < w[0] / 3.0),
            "{name}: {gaps:?}"
        );
        assert!(rg < 1e-5 * peak, "{name}: Richardson {rg:e} of {peak:e}");
    }
}
