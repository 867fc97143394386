//! The free-vibration engine on the paper's example: every returned shape satisfies the
//! boundary conditions and the cable equations, the double side-span roots come as groups, the
//! families are complete by their own counts, and the two girder models relate as the paper notes say.

use bridge_dynamics::engine::global::mass_product;
use bridge_dynamics::engine::modes::Solver;
use bridge_dynamics::engine::{Mode, ModeLimit, Spectrum, Symmetry, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
use bridge_dynamics::model::{Bridge, Connection, Girder, GirderModel, Theory};

fn all_cases() -> Vec<Bridge> {
    let mut out = Vec::new();
    for girder in [Girder::Hinged, Girder::Continuous] {
        for (c, n) in [
            (Connection::Roller, 0.0),
            (Connection::Hinged, 0.0),
            (Connection::Hinged, INNOSHIMA_TOWER_FORCE),
        ] {
            out.push(innoshima(girder, c, n));
        }
    }
    out
}

fn solve(b: &Bridge, model: GirderModel, k: usize) -> Spectrum {
    let th = Theory {
        model,
        ..Theory::default()
    };
    natural_modes(
        b,
        th,
        ModeLimit {
            max_modes: Some(k),
            max_omega: None,
        },
    )
    .unwrap()
}

/// Largest |f| on a fine grid of a span (the scale residuals are measured against).
fn span_scale(
    m: &Mode,
    i: usize,
    f: impl Fn(&bridge_dynamics::engine::global::SpanShape, f64) -> f64,
) -> f64 {
    (0..=400)
        .map(|k| f(&m.spans[i], k as f64 / 400.0).abs())
        .fold(0.0, f64::max)
}

/// Residuals of every condition, each relative to the size of the field it constrains. The
/// shapes come from a null vector with residual ~1e-12, so 1e-8 leaves room for the scaling of
/// exponential terms at high modes while still catching any wrong condition (which is O(1)).
fn s_len(b: &Bridge, i: usize) -> f64 {
    b.spans()[i].length
}

fn check_conditions(b: &Bridge, m: &Mode) {
    let n = b.spans().len();
    // A deflection scale that also covers the shear-rotation modes (V = 0, uniform slope).
    let v_scale = (0..n)
        .map(|i| {
            span_scale(m, i, |s, x| s.deflection(x))
                .max(span_scale(m, i, |s, x| s.slope(x) * s.basis.length))
        })
        .fold(0.0, f64::max);
    let t_scale = (0..n)
        .map(|i| {
            span_scale(m, i, |s, x| s.slope(x))
                .max(span_scale(m, i, |s, x| s.deflection(x)) / s_len(b, i))
        })
        .fold(0.0, f64::max);
    // Moments against E I Theta / L as well (a shear-rotation mode carries almost none).
    let m_scale = (0..n)
        .map(|i| {
            span_scale(m, i, |s, x| s.moment(x))
                .max(b.spans()[i].bending_stiffness() * t_scale / s_len(b, i))
        })
        .fold(0.0, f64::max);
    let tol = 1e-8;
    for (i, s) in m.spans.iter().enumerate() {
        for xi in [0.0, 1.0] {
            assert!(
                s.deflection(xi).abs() < tol * v_scale,
                "mode {} span {i}: V({xi}) = {}",
                m.order,
                s.deflection(xi)
            );
        }
    }
    match b.girder() {
        Girder::Hinged => {
            for (i, s) in m.spans.iter().enumerate() {
                for xi in [0.0, 1.0] {
                    assert!(
                        s.moment(xi).abs() < tol * m_scale,
                        "mode {} ({} rad/s, {:?}, group {:?}) span {i}: M({xi}) = {} vs {m_scale}, residual {}",
                        m.order,
                        m.omega,
                        m.symmetry,
                        m.group,
                        s.moment(xi),
                        m.residual
                    );
                }
            }
        }
        Girder::Continuous => {
            assert!(m.spans[0].moment(0.0).abs() < tol * m_scale);
            assert!(m.spans[n - 1].moment(1.0).abs() < tol * m_scale);
            for j in 0..n - 1 {
                let (l, r) = (&m.spans[j], &m.spans[j + 1]);
                assert!(
                    (l.slope(1.0) - r.slope(0.0)).abs() < tol * t_scale,
                    "mode {} tower {j}: slope",
                    m.order
                );
                assert!(
                    (l.moment(1.0) - r.moment(0.0)).abs() < tol * m_scale,
                    "mode {} tower {j}: moment",
                    m.order
                );
            }
        }
    }
    // Cable equations (6)-(9): F h = sum (w_i / H_w) int V_i dx.
    let f = b.cable_flexibility();
    let nh = b.cable_unknowns();
    let hw = b.cable_tension();
    let mut rhs = vec![0.0; nh];
    let mut size = vec![0.0f64; nh];
    for (i, s) in m.spans.iter().enumerate() {
        let c = b.cable_unknown_of_span(i).unwrap();
        let term = b.spans()[i].dead_load / hw * s.integral();
        rhs[c] += term;
        size[c] += (b.spans()[i].dead_load / hw * b.spans()[i].length * v_scale).abs();
    }
    for c in 0..nh {
        let lhs: f64 = (0..nh).map(|d| f[c * nh + d] * m.cable_force[d]).sum();
        assert!(
            (lhs - rhs[c]).abs() < tol * size[c],
            "mode {} cable {c}: {lhs} vs {}",
            m.order,
            rhs[c]
        );
    }
}

#[test]
fn shapes_satisfy_boundary_and_cable_conditions() {
    for b in all_cases() {
        for model in [GirderModel::Paper, GirderModel::Exact] {
            for m in solve(&b, model, 60).modes {
                check_conditions(&b, &m);
            }
        }
    }
}

#[test]
fn exact_model_modes_are_mass_orthonormal() {
    // Self-adjoint: orthogonal to rounding of the shapes (1e-12 from the null vectors).
    for b in all_cases() {
        let th = Theory {
            model: GirderModel::Exact,
            ..Theory::default()
        };
        let s = solve(&b, GirderModel::Exact, 40);
        for (i, a) in s.modes.iter().enumerate() {
            for c in &s.modes[..=i] {
                let p = bridge_dynamics::engine::global::mass_product_quadrature(
                    &b, &th, &a.spans, &c.spans,
                );
                let want = if a.order == c.order { 1.0 } else { 0.0 };
                assert!(
                    (p - want).abs() < 1e-9,
                    "modes {} {}: {p}",
                    a.order,
                    c.order
                );
            }
        }
    }
}

#[test]
fn paper_model_modes_are_nearly_orthogonal() {
    // The paper notes: normalised cross products up to ~6e-4 in the example under Eq. (16) (we
    // find 6.4e-4 for the hinged-span girder, up to 2.8e-3 for the continuous one by mode 30: the
    // slope continuity at the towers adds to the defect). The defect is a fraction of
    // c^2 s^2 = H_w / (k A G) = 0.057: bound it by a tenth of that, which a wrong normalisation,
    // a swapped shape or a mode from the wrong root (O(1) products) cannot pass.
    let mut worst = 0.0f64;
    for b in all_cases() {
        let th = Theory::default();
        let s = solve(&b, GirderModel::Paper, 30);
        for (i, a) in s.modes.iter().enumerate() {
            assert!((mass_product(&b, &th, &a.spans, &a.spans) - 1.0).abs() < 1e-10);
            for c in &s.modes[..i] {
                let p = mass_product(&b, &th, &a.spans, &c.spans).abs();
                if p > worst {
                    eprintln!(
                        "{:?} {:?}: modes {} and {} ({:?}, {:.4} s / {:.4} s): {p:.2e}",
                        b.girder(),
                        b.cable().unwrap().connection,
                        a.order,
                        c.order,
                        a.symmetry,
                        a.period(),
                        c.period()
                    );
                }
                worst = worst.max(p);
            }
        }
    }
    eprintln!("largest normalised cross product under Eq. (16): {worst:.2e}");
    assert!(worst < 0.1 * 0.057, "{worst}");
    assert!(
        worst > 1e-6,
        "the paper model should not be exactly orthogonal: {worst}"
    );
}

#[test]
fn side_span_double_roots_form_groups_with_one_member_per_family() {
    for connection in [Connection::Roller, Connection::Hinged] {
        let b = innoshima(Girder::Hinged, connection, 0.0);
        let s = solve(&b, GirderModel::Paper, 24);
        let pair: Vec<&Mode> = s
            .modes
            .iter()
            .filter(|m| (m.period() - 1.4514).abs() < 5e-5)
            .collect();
        assert_eq!(pair.len(), 2);
        assert_eq!(pair[0].group, pair[1].group);
        assert!(pair[0].group.is_some());
        let mut fams: Vec<Symmetry> = pair.iter().map(|m| m.symmetry).collect();
        fams.sort();
        assert_eq!(fams, vec![Symmetry::Symmetric, Symmetry::Antisymmetric]);
        // Each side span vibrates alone with no cable force, the main span at rest.
        for m in pair {
            assert!(
                m.cable_force
                    .iter()
                    .all(|h| h.abs() < 1e-9 * m.spans[0].deflection(0.25).abs().max(1.0))
            );
            let main = span_scale(m, 1, |s, x| s.deflection(x));
            let side = span_scale(m, 0, |s, x| s.deflection(x));
            assert!(main < 1e-8 * side);
        }
        // Groups are exactly the sets of frequencies within 1e-8.
        for w in s.modes.windows(2) {
            let close = (w[1].omega - w[0].omega) <= 1e-8 * w[0].omega;
            assert_eq!(close, w[0].group.is_some() && w[0].group == w[1].group);
        }
    }
}

#[test]
fn counts_prove_the_lists_complete() {
    for b in all_cases() {
        for model in [GirderModel::Paper, GirderModel::Exact] {
            let th = Theory {
                model,
                ..Theory::default()
            };
            let s = solve(&b, model, 80);
            let solver = Solver::new(&b, th);
            // Midway between consecutive distinct frequencies the count equals the number below.
            for (k, w) in s.modes.windows(2).enumerate() {
                if w[1].omega > w[0].omega * (1.0 + 1e-6) {
                    let mid = 0.5 * (w[0].omega + w[1].omega);
                    assert_eq!(
                        solver.count_below(mid).unwrap(),
                        k + 1,
                        "{model:?} {:?} between {} and {}",
                        b.girder(),
                        w[0].omega,
                        w[1].omega
                    );
                }
            }
            // Family orders run 1, 2, 3, ... without gaps.
            for fam in [Symmetry::Symmetric, Symmetry::Antisymmetric] {
                let orders: Vec<usize> = s
                    .modes
                    .iter()
                    .filter(|m| m.symmetry == fam)
                    .map(|m| m.family_order)
                    .collect();
                assert_eq!(orders, (1..=orders.len()).collect::<Vec<_>>());
            }
        }
    }
}

#[test]
fn exact_model_moves_periods_as_the_paper_notes_say() {
    // Paper notes: the exact elimination moves every period by 0.7-2 %, e.g. 4.0357 s instead of
    // 4.0821 s for the 2nd antisymmetric mode (hinged-span, roller).
    let b = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let paper = solve(&b, GirderModel::Paper, 24);
    let exact = solve(&b, GirderModel::Exact, 24);
    let second_anti = |s: &Spectrum| {
        s.modes
            .iter()
            .filter(|m| m.symmetry == Symmetry::Antisymmetric)
            .nth(1)
            .unwrap()
            .period()
    };
    assert!((second_anti(&paper) - 4.0821).abs() < 1e-4);
    assert!(
        (second_anti(&exact) - 4.0357).abs() < 1e-4,
        "{}",
        second_anti(&exact)
    );
    for (p, e) in paper.modes.iter().zip(&exact.modes).take(12) {
        let shift = p.period() / e.period() - 1.0;
        assert!((0.0..0.025).contains(&shift), "mode {}: {shift}", p.order);
    }
}

#[test]
fn antisymmetric_modes_of_the_roller_bridge_carry_no_cable_force() {
    let b = innoshima(Girder::Continuous, Connection::Roller, 0.0);
    for m in solve(&b, GirderModel::Paper, 40).modes {
        if m.symmetry == Symmetry::Antisymmetric {
            assert!(
                m.cable_force[0].abs() < 1e-9,
                "mode {}: {}",
                m.order,
                m.cable_force[0]
            );
        } else {
            assert_eq!(m.symmetry, Symmetry::Symmetric);
        }
    }
}

#[test]
fn frequency_limit_and_count_limit_agree_and_never_split_groups() {
    let b = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let th = Theory::default();
    let by_count = solve(&b, GirderModel::Paper, 30);
    let top = by_count.modes.last().unwrap().omega;
    let by_freq = natural_modes(
        &b,
        th,
        ModeLimit {
            max_modes: None,
            max_omega: Some(top),
        },
    )
    .unwrap();
    assert_eq!(by_count.modes.len(), by_freq.modes.len());
    for (a, c) in by_count.modes.iter().zip(&by_freq.modes) {
        assert!((a.omega - c.omega).abs() < 1e-12 * a.omega);
    }
    // The 1.4514 s pair are modes 7 and 8 (with the rest of Table 3's ordering): a limit of 7 returns both.
    let pair_at = by_count
        .modes
        .iter()
        .position(|m| (m.period() - 1.4514).abs() < 5e-5)
        .unwrap();
    let cut = solve(&b, GirderModel::Paper, pair_at + 1);
    assert_eq!(cut.modes.len(), pair_at + 2);
}

/// A continuous girder whose span 2 has a simply supported frequency (a pole of the flexibility)
/// close to, but not at, a true root: an earlier root search returned the pole and lost the
/// root. Reference values from the independent finite-element model of tests/it/support/fe.rs
/// (converged to ~1e-7).
#[test]
fn regression_root_next_to_a_pole_is_not_the_pole() {
    use bridge_dynamics::model::{BridgeInput, CableInput, CableSegmentInput, Span};
    let span = |length, dead_load, moment_of_inertia, area, shear_coefficient| Span {
        length,
        dead_load,
        youngs_modulus: 2.1e7,
        shear_modulus: 8.1e6,
        moment_of_inertia,
        area,
        shear_coefficient,
    };
    let seg = |lc| CableSegmentInput {
        sag: None,
        chord_slope: None,
        virtual_length: Some(lc),
    };
    let b = Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder: Girder::Continuous,
        spans: vec![
            span(905.6134, 20.45831, 4.325097, 0.0564893, 0.3981658),
            span(867.5842, 28.49790, 2.155318, 0.0510538, 0.7045291),
            span(320.5207, 7.461612, 3.041823, 0.0673579, 0.4024708),
        ],
        cable: Some(CableInput {
            horizontal_tension: 15452.70,
            youngs_modulus: 2.0e7,
            area: 1.118937e7 / 2.0e7,
            connection: Connection::Roller,
            segments: Some(vec![
                Some(seg(970.2773)),
                Some(seg(867.5842)),
                Some(seg(345.2067)),
            ]),
            backstays: [None, None],
        }),
        towers: None,
        suspended: None,
        supports: None,
        ends: Default::default(),
    })
    .unwrap();
    let limit = ModeLimit {
        max_modes: Some(8),
        max_omega: None,
    };
    let be = natural_modes(&b, Theory::bernoulli_euler(), limit).unwrap();
    assert!(
        (be.modes[2].omega / 0.7053051 - 1.0).abs() < 1e-6,
        "{}",
        be.modes[2].omega
    );
    let exact = Theory {
        model: GirderModel::Exact,
        ..Theory::default()
    };
    let ts = natural_modes(&b, exact, limit).unwrap();
    // The FE reference is given to 5 digits.
    assert!(
        (ts.modes[3].omega / 0.94611 - 1.0).abs() < 1e-5,
        "{}",
        ts.modes[3].omega
    );
    for m in be.modes.iter().chain(&ts.modes) {
        assert!(
            m.residual < 1e-9,
            "mode {} residual {}",
            m.order,
            m.residual
        );
    }
}
