//! The exact statics on the bridges of issue 11 (`engine::statics`): clamped ends, elastic
//! bearings, per-support continuity, unsuspended spans, free cable segments and backstays.
//!
//! Every figure against an independent value: textbook closed forms of the force method
//! (clamped-clamped and propped beams, with Timoshenko's shear term where it has one; the
//! two-span beam on an elastic middle support), the limits of the bearing's stiffness (the
//! one span of `2 L`, the rigid two-span beam, both built as today's bridges), the cable
//! equations (4)-(9) evaluated on the static deflection by this module's own quadrature, the
//! free segments' and backstays' rows solved by hand, and Maxwell's reciprocity between the
//! deflection lines of two points.

use crate::support::model::{exact, integrate01, paper_spans, paper_tower};
use bridge_dynamics::engine::response::MeasuringPoint;
use bridge_dynamics::engine::statics::{
    CableInfluence, GirderQuantity, InfluenceLine, SectionInfluence, StaticSolution, point_load,
};
use bridge_dynamics::examples::INNOSHIMA_TOWER_FORCE;
use bridge_dynamics::model::{
    Backstay, Bridge, BridgeInput, CableInput, CableSegmentInput, Connection, End, Ends, Girder,
    Span, SupportInput, Theory, Tower,
};

/// The tests' 20 m steel girder (kN, m): `E I = 2e6`, `k A G = 3.2e7`.
fn girder_span(length: f64) -> Span {
    Span {
        length,
        dead_load: 98.1,
        youngs_modulus: 2.0e8,
        shear_modulus: 8.0e7,
        moment_of_inertia: 0.01,
        area: 0.5,
        shear_coefficient: 0.8,
    }
}

/// A girder without cable: `spans`, the interior supports, the ends.
fn beam(spans: Vec<Span>, supports: Option<Vec<SupportInput>>, ends: Ends) -> Bridge {
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder: Girder::Hinged,
        spans,
        suspended: None,
        cable: None,
        towers: None,
        supports,
        ends,
    })
    .expect("a valid beam")
}

fn ends(left: End, right: End) -> Ends {
    Ends { left, right }
}

fn at(span: usize, x: f64) -> MeasuringPoint {
    MeasuringPoint { span, x }
}

fn line(b: &Bridge, th: &Theory, p: MeasuringPoint, q: GirderQuantity) -> SectionInfluence {
    SectionInfluence::new(b, th, p, q).unwrap()
}

/// A clamped-clamped Bernoulli-Euler beam under a unit load at `a` (`b = L - a`): deflection
/// under the load `a^3 b^3 / (3 E I L^3)`, end moments (hogging) `a b^2 / L^2` and `a^2 b / L^2`;
/// the bending slope is 0 at both ends for every load position; the moment line at the left end
/// equals the negative of its end moment. To rounding.
#[test]
fn clamped_clamped_beam_is_the_textbook_one() {
    let l = 20.0;
    let b = beam(vec![girder_span(l)], None, ends(End::Clamped, End::Clamped));
    let ei = b.spans()[0].bending_stiffness();
    let th = Theory::bernoulli_euler();
    assert_eq!(b.moment_supports(), vec![0, 1]);
    let m0 = line(&b, &th, at(0, 0.0), GirderQuantity::Moment);
    let t0 = line(&b, &th, at(0, 0.0), GirderQuantity::Rotation);
    let t1 = line(&b, &th, at(0, l), GirderQuantity::Rotation);
    for k in 1..20 {
        let a = l * k as f64 / 20.0;
        let bb = l - a;
        let sol = point_load(&b, &th, 0, a, 1.0).unwrap();
        let want = a.powi(3) * bb.powi(3) / (3.0 * ei * l.powi(3));
        let got = sol.deflection(&b, &th, 0, a);
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "a = {a}: {got} vs {want}"
        );
        let (ma, mb) = (a * bb * bb / (l * l), a * a * bb / (l * l));
        assert!((sol.support_moments[0] - ma).abs() <= 1e-12 * l, "{sol:?}");
        assert!((sol.support_moments[1] - mb).abs() <= 1e-12 * l, "{sol:?}");
        assert!((m0.value(0, a) + ma).abs() <= 1e-12 * l);
        let slope_scale = l * l / ei;
        assert!(
            t0.value(0, a).abs() <= 1e-12 * slope_scale,
            "{}",
            t0.value(0, a)
        );
        assert!(
            t1.value(0, a).abs() <= 1e-12 * slope_scale,
            "{}",
            t1.value(0, a)
        );
    }
}

/// Timoshenko's clamped-clamped beam (shear deformation on, no cable: the paper's model and the
/// exact one coincide). By the force method, the hogging end moments under a unit load at `a`
/// are `X_0,L = a b / (2 L) +- a b (b - a) / (2 L^2 (1 + Phi))` with `Phi = 12 E I / (k A G
/// L^2)` (`int M = 0` and `eta(L) = int Theta + [M] / (k A G) = 0` with `Theta = 0` at both
/// ends); under a central load the deflection is `L^3 / (192 E I) + L / (4 k A G)`; the bending
/// slope `Theta` is 0 at the clamps, the track's slope `eta'` there the shear strain
/// `Q / (k A G)`. To rounding.
#[test]
fn clamped_clamped_timoshenko_beam_has_the_shear_terms() {
    let l = 20.0;
    // A stocky section, so the shear terms are large: k A G = 3.2e5.
    let span = Span {
        shear_coefficient: 0.008,
        ..girder_span(l)
    };
    let b = beam(vec![span], None, ends(End::Clamped, End::Clamped));
    let (ei, kag) = (span.bending_stiffness(), span.shear_stiffness());
    let phi_big = 12.0 * ei / (kag * l * l);
    assert!(phi_big > 0.1, "{phi_big}");
    for th in [Theory::default(), exact(true, true), exact(true, false)] {
        let q0 = line(&b, &th, at(0, 0.0), GirderQuantity::Shear);
        let s0 = line(&b, &th, at(0, 0.0), GirderQuantity::Slope);
        let t0 = line(&b, &th, at(0, 0.0), GirderQuantity::Rotation);
        for k in 1..10 {
            let a = l * k as f64 / 10.0;
            let bb = l - a;
            let sol = point_load(&b, &th, 0, a, 1.0).unwrap();
            let mean = a * bb / (2.0 * l);
            let half = a * bb * (bb - a) / (2.0 * l * l * (1.0 + phi_big));
            assert!((sol.support_moments[0] - (mean + half)).abs() <= 1e-12 * l);
            assert!((sol.support_moments[1] - (mean - half)).abs() <= 1e-12 * l);
            let strain = q0.value(0, a) / kag;
            assert!((s0.value(0, a) - strain).abs() <= 1e-12 * strain.abs().max(1e-12));
            assert!(t0.value(0, a).abs() <= 1e-12 * l * l / ei);
        }
        let sol = point_load(&b, &th, 0, l / 2.0, 1.0).unwrap();
        let want = l.powi(3) / (192.0 * ei) + l / (4.0 * kag);
        let got = sol.deflection(&b, &th, 0, l / 2.0);
        assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
    }
}

/// The propped cantilever (clamped left, pinned right), Bernoulli-Euler, unit load at `a`
/// from the clamp: clamp moment `a b (L + b) / (2 L^2)`, prop reaction `a^2 (3 L - a) / (2 L^3)`
/// (the shear line at the pinned end), the deflection under the load the simple beam's
/// `a^2 b^2 / (3 E I L)` less the clamp moment times `a b (L + b) / (6 E I L)`. Mirrored
/// (pinned left, clamped right) the same with `a` and `b` exchanged.
#[test]
fn propped_cantilever_is_the_textbook_one() {
    let l = 20.0;
    let th = Theory::bernoulli_euler();
    let clamped_left = beam(vec![girder_span(l)], None, ends(End::Clamped, End::Pinned));
    let clamped_right = beam(vec![girder_span(l)], None, ends(End::Pinned, End::Clamped));
    let ei = girder_span(l).bending_stiffness();
    let prop = line(&clamped_left, &th, at(0, l), GirderQuantity::Shear);
    for k in 1..20 {
        let a = l * k as f64 / 20.0;
        let bb = l - a;
        let ma = a * bb * (l + bb) / (2.0 * l * l);
        let want = a * a * bb * bb / (3.0 * ei * l) - ma * a * bb * (l + bb) / (6.0 * ei * l);
        let sol = point_load(&clamped_left, &th, 0, a, 1.0).unwrap();
        assert_eq!(sol.support_moments.len(), 1);
        assert!((sol.support_moments[0] - ma).abs() <= 1e-12 * l);
        let got = sol.deflection(&clamped_left, &th, 0, a);
        assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
        // The shear just left of the prop is minus its reaction (load left of the section).
        let rb = a * a * (3.0 * l - a) / (2.0 * l.powi(3));
        assert!(
            (prop.value(0, a) + rb).abs() <= 1e-12,
            "{} vs {rb}",
            prop.value(0, a)
        );
        let mirror = point_load(&clamped_right, &th, 0, bb, 1.0).unwrap();
        assert!((mirror.support_moments[0] - ma).abs() <= 1e-12 * l);
        assert!((mirror.deflection(&clamped_right, &th, 0, bb) - want).abs() <= 1e-12 * want);
    }
}

/// A two-span continuous Bernoulli-Euler beam (spans `L`) on an elastic middle bearing `k`,
/// unit load at `a` of the left span, by the force method on the simple beam of `l = 2 L` with
/// the bearing's reaction `R` the redundant: `delta_P = a (3 l^2 - 4 a^2) / (48 E I)` at
/// mid-span, `R = delta_P / (l^3 / (48 E I) + 1 / k)`, the bearing's deflection `R / k`, the
/// support moment (hogging) `R L / 2 - a / 2`, the deflection under the load
/// `a^2 (l - a)^2 / (3 E I l) - R a (3 l^2 - 4 a^2) / (48 E I)`; the abutments' reactions and
/// the bearing's add up to the load. For stiffnesses from a thousandth to a thousand times
/// the beam's own `48 E I / l^3`.
#[test]
fn elastic_middle_support_is_the_force_methods_beam() {
    let l1 = 20.0;
    let l = 2.0 * l1;
    let ei = girder_span(l1).bending_stiffness();
    let th = Theory::bernoulli_euler();
    let own = 48.0 * ei / l.powi(3);
    for ratio in [1e-3, 0.3, 1.0, 7.0, 1e3] {
        let k = ratio * own;
        let b = beam(
            vec![girder_span(l1); 2],
            Some(vec![SupportInput {
                girder: Some(Girder::Continuous),
                stiffness: Some(k),
            }]),
            Ends::default(),
        );
        assert_eq!(b.elastic_supports(), vec![(1, k)]);
        let r0 = line(&b, &th, at(0, 0.0), GirderQuantity::Shear);
        let r2 = line(&b, &th, at(1, l1), GirderQuantity::Shear);
        for j in 1..10 {
            let a = l1 * j as f64 / 10.0;
            let dp = a * (3.0 * l * l - 4.0 * a * a) / (48.0 * ei);
            let r = dp / (l.powi(3) / (48.0 * ei) + 1.0 / k);
            let sol = point_load(&b, &th, 0, a, 1.0).unwrap();
            let d = sol.support_deflections[0];
            assert!(
                (d - r / k).abs() <= 1e-11 * (r / k),
                "k {k}: {d} vs {}",
                r / k
            );
            let x = r * l1 / 2.0 - a / 2.0;
            assert!(
                (sol.support_moments[0] - x).abs() <= 1e-11 * l1,
                "{sol:?} vs {x}"
            );
            let want = a * a * (l - a).powi(2) / (3.0 * ei * l) - r * dp;
            let got = sol.deflection(&b, &th, 0, a);
            assert!(
                (got - want).abs() <= 1e-11 * want,
                "k {k}, a {a}: {got} vs {want}"
            );
            // Vertical equilibrium: R_0 + k d + R_2 = 1 (no cable).
            let sum = r0.value(0, a) + k * d - r2.value(0, a);
            assert!((sum - 1.0).abs() <= 1e-11, "{sum}");
        }
    }
}

/// The limits of the bearing: as `k -> 0` the two spans become the simple beam of `2 L` (today's
/// one-span bridge), as `k -> infinity` the rigid two-span continuous beam (today's continuous
/// girder); the deflection lines approach them in proportion to `k` and `1 / k`, with and
/// without shear deformation.
#[test]
fn elastic_middle_support_tends_to_one_span_and_to_a_rigid_support() {
    let l1 = 20.0;
    let one = beam(vec![girder_span(2.0 * l1)], None, Ends::default());
    let rigid = Bridge::new(BridgeInput {
        girder: Girder::Continuous,
        supports: None,
        ..input_of(&beam(vec![girder_span(l1); 2], None, Ends::default()))
    })
    .unwrap();
    let ei = girder_span(l1).bending_stiffness();
    let own = 48.0 * ei / (2.0 * l1).powi(3);
    let elastic = |k: f64| {
        beam(
            vec![girder_span(l1); 2],
            Some(vec![SupportInput {
                girder: Some(Girder::Continuous),
                stiffness: Some(k),
            }]),
            Ends::default(),
        )
    };
    for th in [Theory::bernoulli_euler(), exact(true, true)] {
        let p = at(0, 7.0);
        let ref_one = InfluenceLine::new(&one, &th, at(0, 7.0)).unwrap();
        let ref_rigid = InfluenceLine::new(&rigid, &th, p).unwrap();
        let mut errs = Vec::new();
        for ratio in [1e-4, 1e-6, 1e4, 1e6] {
            let b = elastic(ratio * own);
            let il = InfluenceLine::new(&b, &th, p).unwrap();
            let mut worst = 0.0f64;
            let mut scale = 0.0f64;
            for j in 0..=40 {
                let xx = 2.0 * l1 * j as f64 / 40.0;
                let (span, x) = if xx <= l1 { (0, xx) } else { (1, xx - l1) };
                let want = if ratio < 1.0 {
                    ref_one.value(0, xx)
                } else {
                    ref_rigid.value(span, x)
                };
                worst = worst.max((il.value(span, x) - want).abs());
                scale = scale.max(want.abs());
            }
            errs.push(worst / scale);
        }
        // First order in k (and 1/k): a hundredfold stiffer (softer) is a hundredfold nearer.
        for (e, small) in errs.iter().zip([1e-4, 1e-6, 1e-4, 1e-6]) {
            assert!(*e < 10.0 * small, "{th:?}: {errs:?}");
        }
        assert!(
            errs[1] < 2e-2 * errs[0] && errs[3] < 2e-2 * errs[2],
            "{errs:?}"
        );
    }
}

/// A hinged girder over an elastic bearing: each span simply supported, the bearing takes the
/// reaction `a / L` of a load at `a` of the left span and deflects `a / (L k)`; the span's
/// deflection under the load is the simple beam's (with Timoshenko's `a b / (L k A G)`) plus
/// its rigid-body share `(a / L) d`, the right span turns rigidly: `d (1 - x / L)`; and the
/// support's slope on either side includes the bearing's motion, `+d / L` left, `-d / L` right.
#[test]
fn hinged_girder_on_an_elastic_bearing() {
    let l = 20.0;
    let k = 5.0e3;
    let b = beam(
        vec![girder_span(l); 2],
        Some(vec![SupportInput {
            girder: None,
            stiffness: Some(k),
        }]),
        Ends::default(),
    );
    let s = girder_span(l);
    let (ei, kag) = (s.bending_stiffness(), s.shear_stiffness());
    for (th, phi) in [
        (Theory::bernoulli_euler(), 0.0),
        (Theory::default(), 1.0 / kag),
    ] {
        let right_of = line(&b, &th, at(1, 0.0), GirderQuantity::Slope);
        for j in 1..10 {
            let a = l * j as f64 / 10.0;
            let bb = l - a;
            let sol = point_load(&b, &th, 0, a, 1.0).unwrap();
            assert!(sol.support_moments.is_empty());
            let d = a / (l * k);
            assert!((sol.support_deflections[0] - d).abs() <= 1e-12 * d);
            let want = a * a * bb * bb / (3.0 * ei * l) + phi * a * bb / l + (a / l) * d;
            let got = sol.deflection(&b, &th, 0, a);
            assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
            let x = 6.0;
            let far = sol.deflection(&b, &th, 1, x);
            assert!((far - d * (1.0 - x / l)).abs() <= 1e-12 * d);
            assert!((right_of.value(0, a) + d / l).abs() <= 1e-12 * d / l);
        }
    }
}

/// The `BridgeInput` of a plain beam (to rebuild it with other data).
fn input_of(b: &Bridge) -> BridgeInput {
    BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: b.gravity(),
        girder: b.girder(),
        spans: b.spans().to_vec(),
        suspended: None,
        cable: None,
        towers: None,
        supports: None,
        ends: b.ends(),
    }
}

/// The paper's side and main spans (tonne-force, m), its cable and tower (N != 0).
fn side() -> Span {
    paper_spans().0
}

fn main_span() -> Span {
    paper_spans().1
}

fn tower() -> Tower {
    paper_tower(INNOSHIMA_TOWER_FORCE)
}

const SIDE_VIRTUAL_LENGTH: f64 = 292.93;
const EC_AC: f64 = 2.0e7 * 0.4562;

fn cable(segments: Vec<Option<CableSegmentInput>>, backstays: [Option<Backstay>; 2]) -> CableInput {
    CableInput {
        horizontal_tension: 19806.0,
        youngs_modulus: 2.0e7,
        area: 0.4562,
        connection: Connection::Hinged,
        segments: Some(segments),
        backstays,
    }
}

fn segment(sag: f64, slope: f64) -> Option<CableSegmentInput> {
    Some(CableSegmentInput {
        sag: Some(sag),
        chord_slope: Some(slope),
        virtual_length: None,
    })
}

/// The paper's bridge with its left side span unsuspended under a free cable segment of the
/// side span's virtual length (hinged saddles on both towers), `girder` at both towers.
fn one_side_unsuspended(girder: Girder, supports: Option<Vec<SupportInput>>, e: Ends) -> Bridge {
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder,
        spans: vec![side(), main_span(), side()],
        suspended: Some(vec![false, true, true]),
        cable: Some(cable(
            vec![
                Some(CableSegmentInput {
                    sag: None,
                    chord_slope: None,
                    virtual_length: Some(SIDE_VIRTUAL_LENGTH),
                }),
                segment(76.0, 0.0),
                segment(8.319, -0.32398),
            ],
            [None, None],
        )),
        towers: Some(vec![Some(tower()); 2]),
        supports,
        ends: e,
    })
    .expect("a valid bridge")
}

/// The paper's main span alone with backstays of the side spans' virtual length, hinged saddles
/// on towers at both girder ends.
fn single_span_backstays() -> Bridge {
    let stay = Some(Backstay {
        virtual_length: SIDE_VIRTUAL_LENGTH,
        tower: Some(tower()),
    });
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder: Girder::Hinged,
        spans: vec![main_span()],
        suspended: None,
        cable: Some(cable(vec![segment(76.0, 0.0)], [stay, stay])),
        towers: None,
        supports: None,
        ends: Ends::default(),
    })
    .expect("a valid bridge")
}

/// `int_0^L eta dx` of span `i` of a static solution, by this module's quadrature (composite
/// Gauss-Legendre, split at the load).
fn span_integral(b: &Bridge, th: &Theory, sol: &StaticSolution, i: usize) -> f64 {
    let l = b.spans()[i].length;
    let f = |x0: f64, x1: f64| {
        (x1 - x0) * integrate01(64, |t| sol.deflection(b, th, i, x0 + (x1 - x0) * t))
    };
    if sol.load.span == i {
        f(0.0, sol.load.x) + f(sol.load.x, l)
    } else {
        f(0.0, l)
    }
}

/// The cable equations (6)-(9) hold on the static deflection, integrated independently: per
/// cable unknown `sum_d F_cd H_d = (w_i / H_w) int eta_i dx` over the span it loads (none for a
/// free segment or a backstay), to 1e-9 of the largest term.
fn assert_cable_equations(b: &Bridge, th: &Theory, sol: &StaticSolution) {
    let nh = b.cable_unknowns();
    let f = b.cable_flexibility_matrix();
    let hw = b.cable_tension();
    for c in 0..nh {
        let lhs: f64 = (0..nh).map(|d| f[c * nh + d] * sol.cable_forces[d]).sum();
        let scale = (0..nh)
            .map(|d| (f[c * nh + d] * sol.cable_forces[d]).abs())
            .fold(0.0, f64::max);
        let rhs: f64 = (0..b.spans().len())
            .filter(|&i| b.cable_unknown_of_span(i) == Some(c))
            .map(|i| b.spans()[i].dead_load / hw * span_integral(b, th, sol, i))
            .sum();
        assert!(
            (lhs - rhs).abs() <= 1e-9 * scale.max(rhs.abs()),
            "unknown {c}: {lhs} vs {rhs} ({sol:?})"
        );
    }
}

/// The three-span bridge with its left side span unsuspended, hinged girder: a load on the
/// unsuspended span reaches no cable (every `H_p` 0, the other spans undeflected) and deflects
/// it as a plain simply supported Timoshenko beam (`a^2 b^2 / (3 E I L) + a b / (L k A G)`:
/// shear stays in the paper's model where no tension acts); the free segment's equation, with
/// nothing loading it, ties its `H_p` to the main span's through the tower between them,
/// `(L_c / (E_c A_c) + f_t) H_0 = f_t H_1`; the cable equations hold on the deflection; the
/// `H_p` lines (Maxwell's route) equal `point_load`'s (quadrature's).
#[test]
fn unsuspended_side_span_and_free_segment() {
    let b = one_side_unsuspended(Girder::Hinged, None, Ends::default());
    assert_eq!(b.cable_unknowns(), 3);
    assert_eq!(b.cable_unknown_of_span(0), None);
    assert_eq!(b.cable_unknown_over_span(0), Some(0));
    let ft = tower().flexibility();
    let lines = CableInfluence::new(&b, &Theory::default())
        .unwrap()
        .unwrap();
    for th in [
        Theory::default(),
        exact(true, true),
        Theory::bernoulli_euler(),
    ] {
        let s = side();
        let (ei, kag) = (s.bending_stiffness(), s.shear_stiffness());
        let phi = if th.shear_deformation { 1.0 / kag } else { 0.0 };
        let a = 90.0;
        let sol = point_load(&b, &th, 0, a, 1.0).unwrap();
        assert!(sol.cable_forces.iter().all(|&h| h == 0.0), "{sol:?}");
        let l = s.length;
        let want = a * a * (l - a).powi(2) / (3.0 * ei * l) + phi * a * (l - a) / l;
        let got = sol.deflection(&b, &th, 0, a);
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "{th:?}: {got} vs {want}"
        );
        assert_eq!(sol.deflection(&b, &th, 1, 300.0), 0.0);
        for (span, x) in [(1, 200.0), (1, 385.0), (2, 60.0)] {
            let sol = point_load(&b, &th, span, x, 1.0).unwrap();
            let h = &sol.cable_forces;
            assert!(h[1] > 0.0, "{sol:?}");
            let free = (SIDE_VIRTUAL_LENGTH / EC_AC + ft) * h[0] - ft * h[1];
            assert!(free.abs() <= 1e-12 * ft * h[1], "{free}");
            assert_cable_equations(&b, &th, &sol);
        }
    }
    let th = Theory::default();
    for (span, x) in [(0, 90.0), (1, 200.0), (1, 385.0), (2, 60.0), (2, 250.0)] {
        let sol = point_load(&b, &th, span, x, 1.0).unwrap();
        for c in 0..3 {
            let v = lines.value(c, span, x);
            assert!(
                (v - sol.cable_forces[c]).abs() <= 1e-9 * sol.cable_forces[1].abs(),
                "unknown {c} at {span}/{x}: {v} vs {sol:?}"
            );
        }
    }
}

/// The paper's bridge behind a 60 m approach span on a pier (no cable over it: the cable ends
/// on the pier's support, a rigid anchorage there) with the old left side span unsuspended under
/// a free segment; continuous girder over every support, a clamped right end, and an elastic
/// bearing of stiffness `k` at `bearing` (1: the pier between the approach and the unsuspended
/// span; 2: the tower under the main span's end).
fn approach_bridge(bearing: usize, k: f64) -> Bridge {
    let approach = Span {
        length: 60.0,
        ..side()
    };
    let mut supports = vec![SupportInput::default(); 3];
    supports[bearing - 1].stiffness = Some(k);
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder: Girder::Continuous,
        spans: vec![approach, side(), main_span(), side()],
        suspended: Some(vec![false, false, true, true]),
        cable: Some(cable(
            vec![
                None,
                Some(CableSegmentInput {
                    sag: None,
                    chord_slope: None,
                    virtual_length: Some(SIDE_VIRTUAL_LENGTH),
                }),
                segment(76.0, 0.0),
                segment(8.319, -0.32398),
            ],
            [None, None],
        )),
        towers: Some(vec![None, Some(tower()), Some(tower())]),
        supports: Some(supports),
        ends: ends(End::Pinned, End::Clamped),
    })
    .expect("a valid bridge")
}

/// The approach bridge with its bearing at the pier between two unsuspended spans: the cable
/// equations hold on the deflection, the clamp's `Theta` is 0, the `H_p` lines equal
/// `point_load`'s, and the deflection lines are reciprocal (Maxwell: `eta(p; load at q) =
/// eta(q; load at p)`; the bearing's law is Eq. (19b)'s with no tension in either span), in
/// both girder models.
#[test]
fn approach_bridge_cable_equations_and_reciprocity() {
    let b = approach_bridge(1, 800.0);
    assert_eq!(b.moment_supports(), vec![1, 2, 3, 4]);
    assert_eq!(b.cable_unknowns(), 3);
    let points = [
        at(0, 30.0),
        at(1, 0.0),
        at(1, 90.0),
        at(2, 200.0),
        at(2, 600.0),
        at(3, 100.0),
    ];
    for th in [Theory::default(), exact(true, true)] {
        let lines = CableInfluence::new(&b, &th).unwrap().unwrap();
        let clamp = line(&b, &th, at(3, 250.0), GirderQuantity::Rotation);
        let ils: Vec<InfluenceLine> = points
            .iter()
            .map(|&p| InfluenceLine::new(&b, &th, p).unwrap())
            .collect();
        let scale = ils[3].value(2, 200.0);
        for (i, p) in points.iter().enumerate() {
            let sol = point_load(&b, &th, p.span, p.x, 1.0).unwrap();
            assert_eq!(sol.support_deflections.len(), 1);
            assert!(sol.cable_forces[1].abs() > 0.0, "{sol:?}");
            assert_cable_equations(&b, &th, &sol);
            for c in 0..3 {
                let v = lines.value(c, p.span, p.x);
                let h = sol.cable_forces[c];
                assert!(
                    (v - h).abs() <= 1e-9 * sol.cable_forces[1].abs(),
                    "{v} vs {h}"
                );
            }
            assert!(clamp.value(p.span, p.x).abs() <= 1e-12 * scale / 250.0);
            for (j, q) in points.iter().enumerate() {
                let (pq, qp) = (ils[i].value(q.span, q.x), ils[j].value(p.span, p.x));
                assert!((pq - qp).abs() <= 1e-9 * scale, "{p:?} {q:?}: {pq} vs {qp}");
            }
        }
    }
}

/// The approach bridge with its bearing under the main span's end (a suspended span on one
/// side): the bearing deflects by its reaction over its stiffness, the spans' vertical end
/// forces `V = Q + H_w eta'` (Eq. 19b; the girder's shear alone on the unsuspended side)
/// giving `V_right(0) - V_left(L) = k d`, read off the shear and slope lines at both sides of the
/// support (another route than `point_load`'s redundants); the cable equations hold on the
/// deflection, and the deflection lines are reciprocal, in both girder models.
#[test]
fn bearing_under_a_suspended_span_obeys_its_law() {
    let k = 2.0e3;
    let b = approach_bridge(2, k);
    let hw = b.cable_tension();
    let points = [
        at(0, 30.0),
        at(1, 200.0),
        at(2, 0.0),
        at(2, 50.0),
        at(2, 385.0),
        at(3, 100.0),
    ];
    for th in [Theory::default(), exact(true, true)] {
        let left = line(&b, &th, at(1, 250.0), GirderQuantity::Shear);
        let right = line(&b, &th, at(2, 0.0), GirderQuantity::Shear);
        let right_slope = line(&b, &th, at(2, 0.0), GirderQuantity::Slope);
        let ils: Vec<InfluenceLine> = points
            .iter()
            .map(|&p| InfluenceLine::new(&b, &th, p).unwrap())
            .collect();
        let scale = ils[4].value(2, 385.0);
        for (i, p) in points.iter().enumerate() {
            let sol = point_load(&b, &th, p.span, p.x, 1.0).unwrap();
            let d = sol.support_deflections[0];
            let v_right = right.value(p.span, p.x) + hw * right_slope.value(p.span, p.x);
            let reaction = v_right - left.value(p.span, p.x);
            assert!(
                (k * d - reaction).abs() <= 1e-9 * reaction.abs(),
                "{p:?}: {d} {reaction}"
            );
            assert!(d.abs() > 0.0);
            assert_cable_equations(&b, &th, &sol);
            for (j, q) in points.iter().enumerate() {
                let (pq, qp) = (ils[i].value(q.span, q.x), ils[j].value(p.span, p.x));
                assert!((pq - qp).abs() <= 1e-9 * scale, "{p:?} {q:?}: {pq} vs {qp}");
            }
        }
    }
}

/// The single-span bridge with backstays and towers at both girder ends (hinged saddles): the
/// backstays carry no load, so each backstay's equation gives `H_b = f_t H_m / f_b` with
/// `f_b = L_b / (E_c A_c) + f_t`, and the main span's then reads
/// `(L_c / (E_c A_c) + 2 f_t - 2 f_t^2 / f_b) H_m = (w / H_w) int eta dx`, with the integral by
/// this module's quadrature; the lines of [`CableInfluence`] equal `point_load`'s.
#[test]
fn single_span_with_backstays() {
    let b = single_span_backstays();
    assert_eq!(b.cable_unknowns(), 3);
    assert_eq!(b.backstay_unknowns(), [Some(0), Some(2)]);
    let towers = b.towers();
    assert_eq!(towers.len(), 2);
    assert_eq!(
        (towers[0].support, towers[0].left, towers[0].right),
        (0, Some(0), Some(1))
    );
    assert_eq!(
        (towers[1].support, towers[1].left, towers[1].right),
        (1, Some(1), Some(2))
    );
    let ft = tower().flexibility();
    let fb = SIDE_VIRTUAL_LENGTH / EC_AC + ft;
    let lm = b.cable().unwrap().segments[0].unwrap().virtual_length;
    for th in [Theory::default(), exact(true, true)] {
        let lines = CableInfluence::new(&b, &th).unwrap().unwrap();
        for x in [0.0, 100.0, 385.0, 700.0] {
            let sol = point_load(&b, &th, 0, x, 1.0).unwrap();
            let h = &sol.cable_forces;
            let integral = span_integral(&b, &th, &sol, 0);
            let w = b.spans()[0].dead_load / b.cable_tension();
            let hm = w * integral / (lm / EC_AC + 2.0 * ft - 2.0 * ft * ft / fb);
            let hb = ft * hm / fb;
            let tol = 1e-9 * hm.abs().max(1e-12);
            assert!((h[1] - hm).abs() <= tol, "x {x}: {h:?} vs {hm}");
            assert!(
                (h[0] - hb).abs() <= tol && (h[2] - hb).abs() <= tol,
                "{h:?} vs {hb}"
            );
            for (c, hc) in h.iter().enumerate() {
                assert!((lines.value(c, 0, x) - hc).abs() <= tol);
            }
        }
    }
}

/// The modal static of the first `n` modes (the modes engine, mass-normalised): the deflection
/// at `p` and the cable forces under a unit load at `q`, `sum_m V_m(p) V_m(q) / omega_m^2` and
/// `sum_m H_p,m V_m(q) / omega_m^2`.
fn modal_statics(
    modes: &[bridge_dynamics::engine::Mode],
    p: MeasuringPoint,
    q: MeasuringPoint,
    nh: usize,
) -> (f64, Vec<f64>) {
    use bridge_dynamics::engine::response::modal_static_deflection;
    let eta = modal_static_deflection(modes, p, q.span, q.x);
    let h = (0..nh)
        .map(|c| {
            modes
                .iter()
                .map(|m| m.cable_force[c] * m.deflection(q.span, q.x) / (m.omega * m.omega))
                .sum()
        })
        .collect();
    (eta, h)
}

/// The modal static converges to the exact static as modes are added, on every new kind of
/// bridge (the exact model, whose static limit is this module's; the modes engine is
/// independent of the flexibility method): the deflection at one point under a load at
/// another and, with a cable, the cable forces; 15, 40 and 80 modes, printed for the record.
/// The errors fall as modes are added and end below 2 % of the exact value (the largest cable
/// force's for the cable).
#[test]
fn modal_static_converges_to_the_exact_static() {
    use crate::support::model::engine_modes;
    let th = exact(true, true);
    let l = 20.0;
    let cases: Vec<(&str, Bridge, MeasuringPoint, MeasuringPoint)> = vec![
        (
            "clamped-clamped",
            beam(vec![girder_span(l)], None, ends(End::Clamped, End::Clamped)),
            at(0, 6.0),
            at(0, 13.0),
        ),
        (
            "two spans on an elastic bearing",
            beam(
                vec![girder_span(l); 2],
                Some(vec![SupportInput {
                    girder: Some(Girder::Continuous),
                    stiffness: Some(2.0e4),
                }]),
                ends(End::Clamped, End::Pinned),
            ),
            at(0, 12.0),
            at(1, 5.0),
        ),
        (
            "one side span unsuspended",
            one_side_unsuspended(Girder::Continuous, None, Ends::default()),
            at(1, 300.0),
            at(0, 120.0),
        ),
        (
            "single span with backstays",
            single_span_backstays(),
            at(0, 385.0),
            at(0, 200.0),
        ),
        (
            "approach, bearing at the pier",
            approach_bridge(1, 800.0),
            at(2, 300.0),
            at(1, 120.0),
        ),
        (
            "approach, bearing under the main span",
            approach_bridge(2, 2.0e3),
            at(2, 300.0),
            at(2, 100.0),
        ),
    ];
    let counts = [15, 40, 80];
    for (name, b, p, q) in cases {
        let ms = engine_modes(&b, th, counts[2]);
        let exact_eta = InfluenceLine::new(&b, &th, p).unwrap().value(q.span, q.x);
        let nh = b.cable_unknowns();
        let exact_h: Vec<f64> = CableInfluence::new(&b, &th)
            .unwrap()
            .map(|cl| (0..nh).map(|c| cl.value(c, q.span, q.x)).collect())
            .unwrap_or_default();
        let h_scale = exact_h.iter().fold(0.0f64, |a, h| a.max(h.abs()));
        let errs: Vec<(f64, f64)> = counts
            .iter()
            .map(|&n| {
                let (eta, h) = modal_statics(&ms[..n], p, q, nh);
                let eh = h
                    .iter()
                    .zip(&exact_h)
                    .map(|(a, b)| (a - b).abs() / h_scale)
                    .fold(0.0, f64::max);
                ((eta - exact_eta).abs() / exact_eta.abs(), eh)
            })
            .collect();
        println!("{name}: exact {exact_eta:.6e}, H_p {exact_h:?}; errors 15/40/80 modes {errs:?}");
        assert!(
            errs[2].0 < errs[0].0 && errs[2].0 < 2e-2,
            "{name}: {errs:?}"
        );
        if nh > 0 {
            assert!(
                errs[2].1 < errs[0].1.max(1e-12) && errs[2].1 < 2e-2,
                "{name}: {errs:?}"
            );
        }
    }
}

/// A crossing of the single-span bridge with backstays, cable forces and tower tops asked for:
/// one row per cable unknown (backstays included) and one tower per saddle in
/// `Bridge::towers`' order (the two backstay towers, on supports 0 and 1); each tower's force
/// is its right cable force less its left one at every sample of the dynamic, modal static and
/// exact static histories, and its exact static maximum is the largest of the difference of the
/// `H_p` lines on a fine grid of load positions (to the grid's resolution).
#[test]
fn backstay_towers_in_a_crossing() {
    use crate::support::model::engine_modes;
    use bridge_dynamics::engine::response::{
        Damping, FreeWindow, MovingLoad, ResponseOptions, moving_load_response,
    };
    let b = single_span_backstays();
    let th = Theory::default();
    let ms = engine_modes(&b, th, 12);
    let options = ResponseOptions {
        cable_force: true,
        tower_tops: true,
        histories: true,
        free_window: FreeWindow::Periods(1.0),
        damping: Damping::None,
        ..Default::default()
    };
    let load = MovingLoad::single(1.0, 20.0);
    let r = moving_load_response(&b, &th, &ms, &load, &[at(0, 385.0)], &options).unwrap();
    assert_eq!(r.cable_force.len(), 3);
    assert_eq!(r.tower_tops.len(), 2);
    let lines = CableInfluence::new(&b, &th).unwrap().unwrap();
    for (j, (left, right)) in [(0, 1), (1, 2)].into_iter().enumerate() {
        let t = &r.tower_tops[j];
        assert_eq!((t.tower, t.support), (j, j));
        let h = t.force.history.as_ref().unwrap();
        let (hl, hr) = (
            r.cable_force[left].history.as_ref().unwrap(),
            r.cable_force[right].history.as_ref().unwrap(),
        );
        let peak = t.force.max.value.abs().max(t.force.min.value.abs());
        assert!(peak > 0.0);
        for (mine, l, rr) in [
            (&h.dynamic, &hl.dynamic, &hr.dynamic),
            (&h.static_modal, &hl.static_modal, &hr.static_modal),
            (&h.static_exact, &hl.static_exact, &hr.static_exact),
        ] {
            for k in 0..mine.len() {
                assert!(
                    (mine[k] - (rr[k] - l[k])).abs() <= 1e-12 * peak,
                    "tower {j} {k}"
                );
            }
        }
        let grid = (0..=7700)
            .map(|k| {
                let x = 770.0 * k as f64 / 7700.0;
                lines.value(right, 0, x) - lines.value(left, 0, x)
            })
            .fold(f64::NEG_INFINITY, f64::max);
        let got = t.force.static_exact_max.value;
        assert!(
            got >= grid - 1e-12 * grid.abs(),
            "tower {j}: {got} vs {grid}"
        );
        assert!(
            got <= grid + 1e-6 * grid.abs(),
            "tower {j}: {got} vs {grid}"
        );
    }
}

/// At an elastic bearing the support's slopes include its own motion: on the approach bridge
/// (bearing at support 1) the girder's deflection at the support is the bearing's deflection,
/// and the slope lines just left and right of it equal the one-sided differences of the static
/// deflection there (sixth-order, from inside each span), for loads on every span; the bearing
/// moves, so the rigid-body share `d / L` is a visible part of the slope.
#[test]
fn support_slopes_at_a_bearing_include_its_motion() {
    let b = approach_bridge(1, 800.0);
    let th = exact(true, true);
    let left = line(&b, &th, at(0, 60.0), GirderQuantity::Slope);
    let right = line(&b, &th, at(1, 0.0), GirderQuantity::Slope);
    for p in [at(0, 30.0), at(1, 90.0), at(2, 300.0), at(3, 100.0)] {
        let sol = point_load(&b, &th, p.span, p.x, 1.0).unwrap();
        let d = sol.support_deflections[0];
        let scale = d.abs();
        assert!((sol.deflection(&b, &th, 0, 60.0) - d).abs() <= 1e-12 * scale);
        assert!((sol.deflection(&b, &th, 1, 0.0) - d).abs() <= 1e-12 * scale);
        // One-sided sixth-order differences of eta at the span end, step h into the span.
        let one_sided = |span: usize, x0: f64, h: f64| {
            let f = |k: f64| sol.deflection(&b, &th, span, x0 + k * h);
            (-49.0 / 20.0 * f(0.0) + 6.0 * f(1.0) - 7.5 * f(2.0) + 20.0 / 3.0 * f(3.0)
                - 3.75 * f(4.0)
                + 1.2 * f(5.0)
                - f(6.0) / 6.0)
                / h
        };
        let (sl, sr) = (left.value(p.span, p.x), right.value(p.span, p.x));
        let (dl, dr) = (one_sided(0, 60.0, -0.5), one_sided(1, 0.0, 0.5));
        let tol = 1e-6 * sl.abs().max(sr.abs());
        assert!((sl - dl).abs() <= tol, "{p:?}: left {sl} vs {dl}");
        assert!((sr - dr).abs() <= tol, "{p:?}: right {sr} vs {dr}");
        assert!((d / 60.0).abs() > 1e-3 * sl.abs(), "{p:?}: {d} {sl}");
    }
}
