//! Bridges as built (issue 11): clamped ends, elastic bearings, per-support continuity,
//! unsuspended spans, free cable segments, backstays and null towers, checked three ways:
//!
//! * the independent FE model (support/fe.rs) against closed forms: the exact general solution
//!   of the Timoshenko (or Bernoulli-Euler) beam in each span, its boundary and joint conditions
//!   as a determinant whose roots are bracketed on a grid and bisected (`fe_*` tests; these do
//!   not use the engine);
//! * the engine against the same closed forms (1e-9 relative) and limits;
//! * the engine against the FE model on suspension bridges with every new option, counts equal
//!   and frequencies at the FE model's Richardson limit (the tolerance of cross_check_fe.rs).

use crate::support::fe::{self, FeModel, Section};
use crate::support::model::*;
use bridge_dynamics::engine::frequency::Symmetry;
use bridge_dynamics::examples::INNOSHIMA_TOWER_FORCE;
use bridge_dynamics::model::{
    Backstay, Bridge, CableSegmentInput, Connection, End, Ends, Girder, GirderModel, Span,
    SupportInput, Theory,
};
use nalgebra::DMatrix;

// ------------------------------------------------------------------------------------------
// Closed forms: the exact solution of each span, conditions at the ends and joints.
// ------------------------------------------------------------------------------------------

/// A joint between two spans of a closed-form beam: continuity of the girder and the bearing.
#[derive(Debug, Clone, Copy)]
struct Joint {
    continuous: bool,
    /// Bearing stiffness (force per length); `None` rigid.
    k: Option<f64>,
}

/// Wavenumbers of a span without tension at `omega`: `eta = e^{s x}` solves
/// `kAG EI u^2 + w^2 (kAG J + rho EI) u + rho w^2 (J w^2 - kAG) = 0`, `u = s^2` (Timoshenko;
/// Bernoulli-Euler/Rayleigh: `EI u^2 + J w^2 u - rho w^2 = 0`), roots `u = alpha^2 > 0` and
/// `u = -beta^2 < 0` below the cutoff `w^2 = kAG / J`. With `Theta = c(s) e^{s x}`,
/// `c(s) = (kAG s^2 + rho w^2) / (kAG s)` (from `kAG (eta'' - Theta') + rho w^2 eta = 0`):
/// `a = c(alpha)`, and for `cos(beta x)` `Theta = b sin(beta x)` with
/// `b = (rho w^2 - kAG beta^2) / (kAG beta)` (Bernoulli-Euler: `a = alpha`, `b = -beta`).
fn wavenumbers(sec: &Section, w: f64) -> (f64, f64, f64, f64) {
    assert_eq!(sec.tension, 0.0, "closed forms without cable tension");
    let w2 = w * w;
    let (qa, qb, qc) = match sec.kag {
        Some(kag) => {
            assert!(w2 * sec.j < kag, "below the second spectrum's cutoff");
            (
                kag * sec.ei,
                w2 * (kag * sec.j + sec.rho * sec.ei),
                sec.rho * w2 * (sec.j * w2 - kag),
            )
        }
        None => (sec.ei, sec.j * w2, -sec.rho * w2),
    };
    let d = (qb * qb - 4.0 * qa * qc).sqrt();
    let u1 = (-qb + d) / (2.0 * qa);
    let u2 = (-qb - d) / (2.0 * qa);
    let (alpha, beta) = (u1.sqrt(), (-u2).sqrt());
    match sec.kag {
        Some(kag) => (
            alpha,
            beta,
            alpha + sec.rho * w2 / (kag * alpha),
            sec.rho * w2 / (kag * beta) - beta,
        ),
        None => (alpha, beta, alpha, -beta),
    }
}

/// `[eta, Theta, M = EI Theta', Q = -EI Theta'' - J w^2 Theta]` of the four basis functions
/// `e^{-alpha x}`, `e^{-alpha (L - x)}`, `cos(beta x)`, `sin(beta x)` of a span at `x`.
fn basis_at(sec: &Section, l: f64, w: f64, x: f64) -> [[f64; 4]; 4] {
    let (al, be, a, b) = wavenumbers(sec, w);
    let (e1, e2) = ((-al * x).exp(), (-al * (l - x)).exp());
    let (c, s) = ((be * x).cos(), (be * x).sin());
    // eta, Theta, Theta', Theta'' per function.
    let f = [
        [e1, -a * e1, a * al * e1, -a * al * al * e1],
        [e2, a * e2, a * al * e2, a * al * al * e2],
        [c, b * s, b * be * c, -b * be * be * s],
        [s, -b * c, b * be * s, b * be * be * c],
    ];
    let jw2 = sec.j * w * w;
    let mut out = [[0.0; 4]; 4];
    for k in 0..4 {
        out[0][k] = f[k][0];
        out[1][k] = f[k][1];
        out[2][k] = sec.ei * f[k][2];
        out[3][k] = -sec.ei * f[k][3] - jw2 * f[k][1];
    }
    out
}

/// The characteristic determinant of a chain of spans: 4 unknowns per span; at each end
/// `eta = 0` and `M = 0` (pinned) or `Theta = 0` (clamped); at each joint either
/// `eta_l = eta_r = 0` (rigid) or `eta_l = eta_r`, `Q_r - Q_l = k eta` (elastic, from the
/// energy `k eta^2 / 2`), and `Theta_l = Theta_r`, `M_l = M_r` (continuous) or `M_l = M_r = 0`
/// (hinged).
fn char_det(pieces: &[(Section, f64)], clamped: [bool; 2], joints: &[Joint], w: f64) -> f64 {
    let n = pieces.len();
    assert_eq!(joints.len() + 1, n);
    let mut a = DMatrix::<f64>::zeros(4 * n, 4 * n);
    let mut row = 0;
    let put = |a: &mut DMatrix<f64>, span: usize, vals: [f64; 4], sign: f64, row: usize| {
        for k in 0..4 {
            a[(row, 4 * span + k)] += sign * vals[k];
        }
    };
    let ends = [
        basis_at(&pieces[0].0, pieces[0].1, w, 0.0),
        basis_at(&pieces[n - 1].0, pieces[n - 1].1, w, pieces[n - 1].1),
    ];
    for (side, (span, at)) in [(0usize, &ends[0]), (n - 1, &ends[1])]
        .into_iter()
        .enumerate()
    {
        put(&mut a, span, at[0], 1.0, row);
        row += 1;
        put(
            &mut a,
            span,
            if clamped[side] { at[1] } else { at[2] },
            1.0,
            row,
        );
        row += 1;
    }
    for (j, joint) in joints.iter().enumerate() {
        let l = basis_at(&pieces[j].0, pieces[j].1, w, pieces[j].1);
        let r = basis_at(&pieces[j + 1].0, pieces[j + 1].1, w, 0.0);
        match joint.k {
            None => {
                put(&mut a, j, l[0], 1.0, row);
                put(&mut a, j + 1, r[0], 1.0, row + 1);
            }
            Some(k) => {
                put(&mut a, j, l[0], 1.0, row);
                put(&mut a, j + 1, r[0], -1.0, row);
                put(&mut a, j + 1, r[3], 1.0, row + 1);
                put(&mut a, j, l[3], -1.0, row + 1);
                put(&mut a, j + 1, r[0], -k, row + 1);
            }
        }
        if joint.continuous {
            put(&mut a, j, l[1], 1.0, row + 2);
            put(&mut a, j + 1, r[1], -1.0, row + 2);
            put(&mut a, j, l[2], 1.0, row + 3);
            put(&mut a, j + 1, r[2], -1.0, row + 3);
        } else {
            put(&mut a, j, l[2], 1.0, row + 2);
            put(&mut a, j + 1, r[2], 1.0, row + 3);
        }
        row += 4;
    }
    assert_eq!(row, 4 * n);
    a.determinant()
}

/// The roots of [`char_det`] below `w_hi`: sign changes on a grid fine in `sqrt(w)` (the
/// wavenumbers' scale), each bisected to the last bit. Simple roots only (the cases have none
/// double); the FE and engine counts check that none was missed.
fn closed_roots(
    pieces: &[(Section, f64)],
    clamped: [bool; 2],
    joints: &[Joint],
    w_hi: f64,
) -> Vec<f64> {
    let f = |w: f64| char_det(pieces, clamped, joints, w);
    let steps = 6000;
    let grid: Vec<f64> = (1..=steps)
        .map(|k| (k as f64 / steps as f64).powi(2) * w_hi)
        .collect();
    let mut out = Vec::new();
    let mut prev = (grid[0], f(grid[0]));
    for &w in &grid[1..] {
        let v = f(w);
        if prev.1 == 0.0 || prev.1 * v < 0.0 {
            out.push(bisect(f, prev.0, w));
        }
        prev = (w, v);
    }
    out
}

/// The beam of the closed-form checks: 10 m, `EI = 1e6`, `I/A = 0.05` (slenderness 45) and
/// `kAG = 5e5` (`EI / (kAG L^2) = 0.02`): shear and rotary inertia change the third
/// clamped-clamped frequency by about 15 %, so the Timoshenko closed forms are tested for real.
fn test_span(length: f64) -> Span {
    span(length, 9.81, 1.0e6, 0.05, 5.0e5)
}

/// A closed-form case: the bridge (a beam without cable) and its pieces/conditions.
struct BeamCase {
    name: &'static str,
    bridge: Bridge,
    clamped: [bool; 2],
    joints: Vec<Joint>,
}

impl BeamCase {
    fn pieces(&self, theory: &Theory) -> Vec<(Section, f64)> {
        (0..self.bridge.spans().len())
            .map(|i| {
                (
                    Section::of(&self.bridge, i, theory),
                    self.bridge.spans()[i].length,
                )
            })
            .collect()
    }
    fn roots(&self, theory: &Theory, w_hi: f64) -> Vec<f64> {
        closed_roots(&self.pieces(theory), self.clamped, &self.joints, w_hi)
    }
}

fn end(clamped: bool) -> End {
    if clamped { End::Clamped } else { End::Pinned }
}

fn beam_case(
    name: &'static str,
    lengths: &[f64],
    clamped: [bool; 2],
    joints: Vec<Joint>,
) -> BeamCase {
    let supports = (!joints.is_empty()).then(|| {
        joints
            .iter()
            .map(|j| SupportInput {
                girder: Some(if j.continuous {
                    Girder::Continuous
                } else {
                    Girder::Hinged
                }),
                stiffness: j.k,
            })
            .collect()
    });
    BeamCase {
        name,
        bridge: beam_as_built(
            Girder::Hinged,
            lengths.iter().map(|&l| test_span(l)).collect(),
            supports,
            Ends {
                left: end(clamped[0]),
                right: end(clamped[1]),
            },
        ),
        clamped,
        joints,
    }
}

/// The unit of the bearing stiffnesses: `EI / L^3` of the 10 m test span (1e6 / 1e3).
const K_UNIT: f64 = 1.0e6 / 1000.0;

/// The closed-form cases: single spans clamped-clamped and clamped-pinned, a two-span beam with
/// clamped ends (unequal spans, continuous), two equal spans on an elastic middle bearing
/// (continuous, and hinged at the bearing), and a three-span beam mixing a clamped end, a hinge
/// on a bearing and a rigid continuous support.
fn beam_cases() -> Vec<BeamCase> {
    let rigid_cont = Joint {
        continuous: true,
        k: None,
    };
    vec![
        beam_case("clamped-clamped", &[10.0], [true, true], vec![]),
        beam_case("clamped-pinned", &[10.0], [true, false], vec![]),
        beam_case(
            "two-span clamped, continuous",
            &[10.0, 14.0],
            [true, true],
            vec![rigid_cont],
        ),
        beam_case(
            "two equal spans, elastic middle (k = 30 EI/L^3), continuous",
            &[10.0, 10.0],
            [false, false],
            vec![Joint {
                continuous: true,
                k: Some(30.0 * K_UNIT),
            }],
        ),
        beam_case(
            "two spans, hinge on an elastic bearing (k = 50 EI/L^3), clamped-pinned",
            &[10.0, 12.0],
            [true, false],
            vec![Joint {
                continuous: false,
                k: Some(50.0 * K_UNIT),
            }],
        ),
        beam_case(
            "three spans: clamped, hinge on a bearing, rigid continuous",
            &[8.0, 10.0, 9.0],
            [true, false],
            vec![
                Joint {
                    continuous: false,
                    k: Some(20.0 * K_UNIT),
                },
                rigid_cont,
            ],
        ),
    ]
}

/// The two theories (exact model: the FE model's).
fn theories() -> [(&'static str, Theory); 2] {
    [
        ("Timoshenko", exact(true, true)),
        ("Bernoulli-Euler", exact(false, false)),
    ]
}

// ------------------------------------------------------------------------------------------
// The FE model's Richardson limit.
// ------------------------------------------------------------------------------------------

/// The FE model's convergence rate: the interdependent Timoshenko element with consistent mass
/// converges as `h^2`, the Hermite Bernoulli-Euler element as `h^4` (cross_check_fe.rs observes
/// both).
fn theoretical_rate(theory: &Theory) -> f64 {
    if theory.shear_deformation { 2.0 } else { 4.0 }
}

/// Richardson extrapolation of three frequencies on meshes h, h/2, h/4: the limit with the
/// element's rate `p`, and the observed rate.
///
/// Unlike cross_check_fe.rs, the limit uses the element's rate, not the observed one: with two
/// terms in the error (`h^2` and `h^4`) the observed rate is off by a few 1e-3 and the
/// observed-rate limit is biased by `d2 ln 2 2^p / (2^p - 1)^2` per unit of rate error, more
/// than its own error estimate (a clamped Timoshenko beam's sixth mode: observed 2.004, bias
/// 2.0e-6 against an estimate of 8.6e-7). With the known rate the remaining error is the next
/// term's and the estimate below bounds it; the observed rate is checked against the known one.
fn richardson(w: &[f64], p: f64) -> (f64, f64) {
    let (d1, d2) = (w[0] - w[1], w[1] - w[2]);
    let observed = (d1 / d2).log2();
    (w[2] - d2 / (2f64.powf(p) - 1.0), observed)
}

/// The FE model's first `count` frequencies on four nested meshes (`base` times 1, 2, 4, 8).
struct FeLimit {
    /// Per mode: the finest FE value, the Richardson limit of the three finest, the estimate of
    /// its error `|fine - coarse|` (the limit of the three coarsest), the round-off floor.
    modes: Vec<(f64, f64, f64, f64)>,
    finest: FeModel,
}

fn fe_limit(bridge: &Bridge, theory: &Theory, base: &[usize], count: usize) -> FeLimit {
    let models: Vec<FeModel> = [1, 2, 4, 8]
        .iter()
        .map(|&f| {
            let m: Vec<usize> = base.iter().map(|&b| b * f).collect();
            FeModel::new(bridge, theory, &m)
        })
        .collect();
    let fe: Vec<Vec<f64>> = models.iter().map(|m| m.omegas(count)).collect();
    let finest = models.into_iter().last().expect("meshes");
    let p = theoretical_rate(theory);
    let modes = (0..count)
        .map(|k| {
            let w: Vec<f64> = fe.iter().map(|f| f[k]).collect();
            let (fine, p1) = richardson(&w[1..], p);
            let (coarse, p0) = richardson(&w[..3], p);
            let floor = finest.roundoff_floor(w[3] * w[3]);
            if std::env::var("AS_BUILT_DEBUG").is_ok() {
                eprintln!(
                    "mode {}: {w:?} rates {p0:.3} {p1:.3} limits {coarse} {fine}",
                    k + 1
                );
            }
            // The asymptotic regime: the observed rate of the finest three within 0.25 of the
            // element's (unless the changes are at the round-off floor).
            if (w[2] - w[3]).abs() > 100.0 * floor * w[3] {
                assert!(
                    (p1 - p).abs() < 0.25,
                    "mode {}: observed rate {p1:.3}, not {p} (meshes {base:?} x 1, 2, 4, 8: {w:?})",
                    k + 1
                );
            }
            (w[3], fine, rel(fine, coarse), floor)
        })
        .collect();
    FeLimit { modes, finest }
}

/// Asserts that `reference` (closed form or engine) sits at the FE limit: the finest FE value
/// is an upper bound (conforming Rayleigh-Ritz, up to the round-off floor), and
/// `|limit - reference| <= |limit - coarser limit| + floor` (cross_check_fe.rs's criterion).
fn assert_at_fe_limit(what: &str, fe: &FeLimit, reference: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for (k, (&(finest, fine, estimate, floor), &r)) in fe.modes.iter().zip(reference).enumerate() {
        assert!(
            (finest - r) / r > -floor,
            "{what}: mode {}: FE {finest} below {r}",
            k + 1
        );
        let defect = rel(fine, r);
        let tol = estimate + floor;
        worst = worst.max(defect / tol);
        assert!(
            defect <= tol,
            "{what}: mode {} ({r}): FE finest {finest}, limit {fine}, |limit - reference| {defect:.3e} > {tol:.3e}",
            k + 1
        );
    }
    worst
}

/// Elements per span: `per` elements per `unit` metres, at least 4.
fn base_mesh(bridge: &Bridge, per: f64, unit: f64) -> Vec<usize> {
    bridge
        .spans()
        .iter()
        .map(|s| ((s.length / unit * per).round() as usize).max(4))
        .collect()
}

// ------------------------------------------------------------------------------------------
// The closed forms themselves.
// ------------------------------------------------------------------------------------------

/// The determinant's roots reproduce the textbook tables (Blevins): Bernoulli-Euler beta L of
/// clamped-clamped `cos cosh = 1` and clamped-pinned `tan = tanh` beams to their 7 printed
/// digits; two equal clamped spans continuous over a rigid support are the union of both
/// (symmetric modes clamp the middle, antisymmetric ones pin it); and unequal clamped spans
/// satisfy the slope-deflection equation `S(L1) + S(L2) = 0`,
/// `S = EI beta (sin cosh - cos sinh) / (1 - cos cosh)` (the rotational stiffness of a span
/// clamped at its far end; 4 EI / L static), to 1e-10.
#[test]
fn closed_forms_reproduce_textbook_tables() {
    let be = exact(false, false);
    let table_cc = [4.730041, 7.853205, 10.995608];
    let table_cp = [3.926602, 7.068583, 10.210176];
    let sec = Section::of(
        &beam_case("cc", &[10.0], [true, true], vec![]).bridge,
        0,
        &be,
    );
    let to_beta_l = |w: f64| 10.0 * (sec.rho * w * w / sec.ei).powf(0.25);
    let w_of = |bl: f64| (bl / 10.0).powi(2) * (sec.ei / sec.rho).sqrt();
    let w_hi = w_of(12.0);
    for (clamped, table) in [([true, true], table_cc), ([true, false], table_cp)] {
        let roots = closed_roots(&[(sec, 10.0)], clamped, &[], w_hi);
        assert_eq!(roots.len(), 3, "{clamped:?}: {roots:?}");
        for (r, t) in roots.iter().zip(table) {
            // Seven printed digits: half a unit of the last.
            assert!(
                (to_beta_l(*r) - t).abs() <= 5e-7,
                "{clamped:?}: {} vs {t}",
                to_beta_l(*r)
            );
        }
        // And the transcendental equations themselves at the roots.
        for r in &roots {
            let x = to_beta_l(*r);
            let eq = if clamped[1] {
                x.cos() * x.cosh() - 1.0
            } else {
                x.tan() - x.tanh()
            };
            assert!(
                eq.abs() < 1e-8 * x.cosh(),
                "{clamped:?}: residual {eq} at {x}"
            );
        }
    }
    let cont = Joint {
        continuous: true,
        k: None,
    };
    let two = closed_roots(&[(sec, 10.0), (sec, 10.0)], [true, true], &[cont], w_hi);
    let mut union: Vec<f64> = table_cc.iter().chain(&table_cp).map(|&b| w_of(b)).collect();
    union.sort_by(f64::total_cmp);
    assert_eq!(two.len(), union.len(), "{two:?}");
    for (a, b) in two.iter().zip(&union) {
        assert!(rel(*a, *b) < 2e-7, "two equal clamped spans: {a} vs {b}");
    }
    // Unequal spans: slope-deflection.
    let (l1, l2) = (10.0, 14.0);
    let s = |l: f64, w: f64| {
        let beta = (sec.rho * w * w / sec.ei).powf(0.25);
        let x = beta * l;
        (
            sec.ei * beta * (x.sin() * x.cosh() - x.cos() * x.sinh()),
            1.0 - x.cos() * x.cosh(),
        )
    };
    let f = |w: f64| {
        let ((n1, d1), (n2, d2)) = (s(l1, w), s(l2, w));
        (n1 * d2 + n2 * d1) / (d1.abs() + d2.abs()).max(1.0)
    };
    let roots = closed_roots(&[(sec, l1), (sec, l2)], [true, true], &[cont], w_hi);
    assert!(roots.len() >= 4, "{roots:?}");
    for r in &roots {
        // Bracket the slope-deflection root next to each determinant root.
        let sd = bisect(f, r * (1.0 - 1e-6), r * (1.0 + 1e-6));
        assert!(rel(sd, *r) < 1e-10, "two spans {l1}/{l2}: {sd} vs {r}");
    }
}

/// The FE model (clamped ends: `Theta` fixed; bearings: a spring on a shared deflection DOF;
/// hinge or continuity per support) converges to every closed form, Timoshenko and
/// Bernoulli-Euler: counts equal between the roots and each root at the FE model's Richardson
/// limit (the cross-check's tolerance). No engine involved.
#[test]
fn fe_matches_closed_forms() {
    let mut worst: f64 = 0.0;
    for case in beam_cases() {
        for (tname, theory) in theories() {
            let sec = Section::of(&case.bridge, 0, &theory);
            // About the sixth Bernoulli-Euler root of the shortest span, below the cutoff.
            let w_hi = ((16.0f64 / 8.0).powi(2) * (sec.ei / sec.rho).sqrt()).min(
                sec.kag
                    .map_or(f64::INFINITY, |kag| 0.9 * (kag / sec.j.max(1e-300)).sqrt()),
            );
            let roots = case.roots(&theory, w_hi);
            let count = roots.len().min(6);
            assert!(count >= 3, "{}, {tname}: {roots:?}", case.name);
            let base = base_mesh(
                &case.bridge,
                if theory.shear_deformation { 16.0 } else { 6.0 },
                10.0,
            );
            let fe = fe_limit(&case.bridge, &theory, &base, count);
            let what = format!("{}, {tname}", case.name);
            worst = worst.max(assert_at_fe_limit(&what, &fe, &roots[..count]));
            for (w, below) in midpoints(&roots, 1e-3) {
                if below > count {
                    continue;
                }
                assert_eq!(
                    fe.finest.count_below_omega(w),
                    below,
                    "{what}: FE count at {w}"
                );
            }
            eprintln!(
                "{what}: closed form {:?}; FE limit rel. error {:?}",
                &roots[..count],
                fe.modes
                    .iter()
                    .zip(&roots)
                    .map(|(m, r)| format!("{:.1e}", rel(m.1, *r)))
                    .collect::<Vec<_>>()
            );
        }
    }
    eprintln!("largest |FE limit - closed form| / tolerance: {worst:.3e}");
}

/// Two equal spans (length L) on an elastic middle bearing, continuous, pinned ends, in the
/// closed form: as `k -> 0` they become one span of `2 L` (`ss_exact`, n half waves) and as
/// `k -> infinity` the rigid two-span beam (its own closed form with a rigid joint, which for
/// Bernoulli-Euler is the union of the simply supported span, `n pi`, and the pinned-clamped
/// span, `tan = tanh`). Bounds: the bearing adds `k eta(L)^2 / 2` to the energy, so to first
/// order `lambda(k) - lambda(0) = k phi(L)^2 <= k / (rho L)` for the mass-normalised `2 L`
/// modes (`phi^2 <= 2 / (rho 2 L)`), and it only stiffens (`lambda(k) >= lambda(0)`); towards
/// the rigid support the defect `lambda_rigid - lambda(k)` is `O(1/k)`: a thousand times
/// stiffer, a thousand times smaller (checked between 0.5e-3 and 2e-3).
fn elastic_limits(
    tname: &str,
    theory: Theory,
    mut freq: impl FnMut(Option<f64>, usize) -> Vec<f64>,
    what: &str,
) {
    {
        let case = beam_case("k", &[10.0, 10.0], [false, false], vec![]);
        let sec = Section::of(&case.bridge, 0, &theory);
        let modes = 5;
        // k -> 0.
        let k0 = 1e-6 * K_UNIT;
        let small = freq(Some(k0), modes);
        for (n, w) in small.iter().enumerate() {
            let (w2, _) = ss_exact(&sec, 20.0, n + 1);
            let lam = w * w;
            let bound = k0 / (sec.rho * 10.0);
            assert!(
                lam - w2 >= -1e-10 * w2 && lam - w2 <= 1.5 * bound + 1e-10 * w2,
                "{what}, {tname}: k -> 0, mode {}: {lam} vs 2L span {w2}, bound {bound}",
                n + 1
            );
        }
        // k -> infinity.
        let rigid = freq(None, modes);
        let cont = Joint {
            continuous: true,
            k: None,
        };
        if theory.shear_deformation {
            let pieces = [(sec, 10.0), (sec, 10.0)];
            let closed = closed_roots(&pieces, [false, false], &[cont], rigid[modes - 1] * 1.2);
            for (a, b) in rigid.iter().zip(&closed) {
                assert!(
                    rel(*a, *b) < 1e-9,
                    "{what}, {tname}: rigid {a} vs closed {b}"
                );
            }
        } else {
            // Union of n pi and the pinned-clamped roots (3.926602, 7.068583, ...).
            let w_of = |bl: f64| (bl / 10.0).powi(2) * (sec.ei / sec.rho).sqrt();
            let pc = |k: usize| {
                let mid = (k as f64 + 0.25) * std::f64::consts::PI;
                bisect(|x| x.tan() - x.tanh(), mid - 0.1, mid + 0.1)
            };
            let mut union: Vec<f64> = (1..=3)
                .flat_map(|k| [w_of(k as f64 * std::f64::consts::PI), w_of(pc(k))])
                .collect();
            union.sort_by(f64::total_cmp);
            for (a, b) in rigid.iter().zip(&union) {
                assert!(rel(*a, *b) < 1e-9, "{what}, {tname}: rigid {a} vs {b}");
            }
        }
        let mut d = |k: f64| -> Vec<f64> {
            freq(Some(k), modes)
                .iter()
                .zip(&rigid)
                .map(|(w, r)| (r * r - w * w) / (r * r))
                .collect()
        };
        let (d1, d2) = (d(1e5 * K_UNIT), d(1e8 * K_UNIT));
        for n in 0..modes {
            // Antisymmetric modes (even n) leave the bearing at rest: no defect at all.
            if d1[n].abs() < 1e-9 {
                assert!(
                    d2[n].abs() < 1e-9,
                    "{what}, {tname}: mode {}: {d1:?} {d2:?}",
                    n + 1
                );
                continue;
            }
            let ratio = d2[n] / d1[n];
            assert!(
                d1[n] > 0.0 && (0.5e-3..=2e-3).contains(&ratio),
                "{what}, {tname}: k -> infinity, mode {}: defects {} -> {} (ratio {ratio:.3e})",
                n + 1,
                d1[n],
                d2[n]
            );
        }
    }
}

/// The closed form with an elastic middle bearing, continuous girder.
fn closed_elastic(theory: &Theory, k: Option<f64>, modes: usize) -> Vec<f64> {
    let case = beam_case("k", &[10.0, 10.0], [false, false], vec![]);
    let sec = Section::of(&case.bridge, 0, theory);
    let joint = Joint {
        continuous: true,
        k,
    };
    let mut w_hi = (sec.ei / sec.rho).sqrt() * 0.3;
    loop {
        let r = closed_roots(&[(sec, 10.0), (sec, 10.0)], [false, false], &[joint], w_hi);
        if r.len() >= modes {
            return r[..modes].to_vec();
        }
        w_hi *= 1.5;
    }
}

/// The closed form itself tends to both limits (a check of the determinant with a bearing).
#[test]
fn closed_form_elastic_support_limits() {
    for (tname, theory) in theories() {
        elastic_limits(
            tname,
            theory,
            |k, m| closed_elastic(&theory, k, m),
            "closed form",
        );
    }
}

/// The FE model with a bearing equals the closed form at every stiffness from 1e-6 to 1e9
/// `EI/L^3` (Richardson limit), so the limits hold for it too.
#[test]
fn fe_elastic_support_matches_closed_form_at_all_stiffnesses() {
    for (tname, theory) in theories() {
        for k in [1e-6, 1.0, 1e3, 1e6, 1e9] {
            let joint = Joint {
                continuous: true,
                k: Some(k * K_UNIT),
            };
            let case = beam_case("k", &[10.0, 10.0], [false, false], vec![joint]);
            let closed = closed_elastic(&theory, Some(k * K_UNIT), 5);
            let per = if theory.shear_deformation { 16 } else { 6 };
            let fe = fe_limit(&case.bridge, &theory, &[per, per], 5);
            assert_at_fe_limit(&format!("bearing k = {k:e} EI/L^3, {tname}"), &fe, &closed);
        }
    }
}

// ------------------------------------------------------------------------------------------
// The FE model's cable against the model's numbering.
// ------------------------------------------------------------------------------------------

/// The bridges as built of the engine cross-checks: each new option alone and combined.
fn bridges_as_built() -> Vec<(&'static str, Bridge)> {
    let (side, main) = paper_spans();
    let t0 = paper_tower(0.0);
    let tn = paper_tower(INNOSHIMA_TOWER_FORCE);
    let approach = Span {
        length: 60.0,
        ..side
    };
    let paper_segs = || vec![seg(8.319, 0.32398), seg(76.0, 0.0), seg(8.319, -0.32398)];
    let backstay = |tower| {
        Some(Backstay {
            virtual_length: PAPER_SIDE_VIRTUAL_LENGTH,
            tower,
        })
    };
    let sup = |girder: Option<Girder>, stiffness: Option<f64>| SupportInput { girder, stiffness };
    let clamped = Ends {
        left: End::Clamped,
        right: End::Clamped,
    };
    vec![
        (
            "single span, backstays, hinged saddles N != 0",
            as_built(
                Girder::Hinged,
                vec![main],
                None,
                Connection::Hinged,
                vec![seg(76.0, 0.0)],
                [backstay(Some(tn)), backstay(Some(tn))],
                None,
                None,
                Ends::default(),
            ),
        ),
        (
            "single span, backstays, roller saddles",
            as_built(
                Girder::Hinged,
                vec![main],
                None,
                Connection::Roller,
                vec![seg(76.0, 0.0)],
                [backstay(None), backstay(None)],
                None,
                None,
                Ends::default(),
            ),
        ),
        (
            "three spans, right side unsuspended with a free segment, hinged girder, hinged N=0",
            as_built(
                Girder::Hinged,
                vec![side, main, side],
                Some(vec![true, true, false]),
                Connection::Hinged,
                vec![
                    seg(8.319, 0.32398),
                    seg(76.0, 0.0),
                    free_seg(PAPER_SIDE_VIRTUAL_LENGTH),
                ],
                [None, None],
                Some(vec![Some(t0), Some(t0)]),
                None,
                Ends::default(),
            ),
        ),
        (
            "three spans, right side unsuspended with a free segment, continuous girder, roller",
            as_built(
                Girder::Continuous,
                vec![side, main, side],
                Some(vec![true, true, false]),
                Connection::Roller,
                vec![
                    seg(8.319, 0.32398),
                    seg(76.0, 0.0),
                    free_seg(PAPER_SIDE_VIRTUAL_LENGTH),
                ],
                [None, None],
                None,
                None,
                Ends::default(),
            ),
        ),
        (
            "five spans, unsuspended 60 m approaches without cable on piers (null towers), continuous over the piers, hinged at the towers, hinged N != 0",
            as_built(
                Girder::Hinged,
                vec![approach, side, main, side, approach],
                Some(vec![false, true, true, true, false]),
                Connection::Hinged,
                vec![
                    None,
                    seg(8.319, 0.32398),
                    seg(76.0, 0.0),
                    seg(8.319, -0.32398),
                    None,
                ],
                [None, None],
                Some(vec![None, Some(tn), Some(tn), None]),
                Some(vec![
                    sup(Some(Girder::Continuous), None),
                    sup(None, None),
                    sup(None, None),
                    sup(Some(Girder::Continuous), None),
                ]),
                Ends::default(),
            ),
        ),
        (
            "five spans with approaches, continuous throughout, roller",
            as_built(
                Girder::Continuous,
                vec![approach, side, main, side, approach],
                Some(vec![false, true, true, true, false]),
                Connection::Roller,
                vec![
                    None,
                    seg(8.319, 0.32398),
                    seg(76.0, 0.0),
                    seg(8.319, -0.32398),
                    None,
                ],
                [None, None],
                None,
                None,
                Ends::default(),
            ),
        ),
        (
            "paper's bridge, mixed continuity (continuous at the left tower), hinged N != 0",
            as_built(
                Girder::Hinged,
                vec![side, main, side],
                None,
                Connection::Hinged,
                paper_segs(),
                [None, None],
                Some(vec![Some(tn), Some(tn)]),
                Some(vec![sup(Some(Girder::Continuous), None), sup(None, None)]),
                Ends::default(),
            ),
        ),
        (
            "paper's bridge, elastic bearings at both towers (k = 300), continuous, roller",
            as_built(
                Girder::Continuous,
                vec![side, main, side],
                None,
                Connection::Roller,
                paper_segs(),
                [None, None],
                None,
                Some(vec![sup(None, Some(300.0)), sup(None, Some(300.0))]),
                Ends::default(),
            ),
        ),
        (
            "paper's bridge, hinged girder on an elastic bearing at the right tower (k = 100), hinged N=0",
            as_built(
                Girder::Hinged,
                vec![side, main, side],
                None,
                Connection::Hinged,
                paper_segs(),
                [None, None],
                Some(vec![Some(t0), Some(t0)]),
                Some(vec![sup(None, None), sup(None, Some(100.0))]),
                Ends::default(),
            ),
        ),
        (
            "two unsuspended approach spans on an elastic pier between them (k = 300), continuous, then the paper's three spans, hinged N != 0",
            as_built(
                Girder::Continuous,
                vec![approach, approach, side, main, side],
                Some(vec![false, false, true, true, true]),
                Connection::Hinged,
                vec![
                    None,
                    None,
                    seg(8.319, 0.32398),
                    seg(76.0, 0.0),
                    seg(8.319, -0.32398),
                ],
                [None, None],
                Some(vec![None, None, Some(tn), Some(tn)]),
                Some(vec![
                    sup(None, Some(300.0)),
                    sup(None, None),
                    sup(None, None),
                    sup(None, None),
                ]),
                Ends::default(),
            ),
        ),
        (
            "paper's bridge, clamped ends, continuous, hinged N != 0",
            as_built(
                Girder::Continuous,
                vec![side, main, side],
                None,
                Connection::Hinged,
                paper_segs(),
                [None, None],
                Some(vec![Some(tn), Some(tn)]),
                None,
                clamped,
            ),
        ),
        (
            "paper's bridge, left end clamped, hinged girder, roller",
            as_built(
                Girder::Hinged,
                vec![side, main, side],
                None,
                Connection::Roller,
                paper_segs(),
                [None, None],
                None,
                None,
                Ends {
                    left: End::Clamped,
                    right: End::Pinned,
                },
            ),
        ),
        (
            "combined: single span with backstays (hinged N != 0), clamped ends",
            as_built(
                Girder::Hinged,
                vec![main],
                None,
                Connection::Hinged,
                vec![seg(76.0, 0.0)],
                [backstay(Some(tn)), backstay(Some(tn))],
                None,
                None,
                clamped,
            ),
        ),
        (
            "combined: left side unsuspended with a free segment, elastic bearing under the left tower (k = 200), continuous, right end clamped, hinged N=0",
            as_built(
                Girder::Continuous,
                vec![side, main, side],
                Some(vec![false, true, true]),
                Connection::Hinged,
                vec![
                    free_seg(PAPER_SIDE_VIRTUAL_LENGTH),
                    seg(76.0, 0.0),
                    seg(8.319, -0.32398),
                ],
                [None, None],
                Some(vec![Some(t0), Some(t0)]),
                Some(vec![
                    sup(None, Some(200.0)),
                    sup(Some(Girder::Hinged), None),
                ]),
                Ends {
                    left: End::Pinned,
                    right: End::Clamped,
                },
            ),
        ),
    ]
}

/// The FE model numbers the cable unknowns from the bridge's data; it must be the model's
/// numbering (left backstay, segments, right backstay), with the saddle towers between the
/// unknowns the model names, and its F (built from the segments', backstays' and towers' data)
/// the model's Eqs. (6)-(9) matrix. A model check: passes without the engine.
#[test]
fn fe_cable_numbering_and_flexibility_match_the_model() {
    for (name, b) in bridges_as_built() {
        let num = fe::cable_numbering(&b);
        let n = b.spans().len();
        assert_eq!(num.count, b.cable_unknowns(), "{name}");
        for i in 0..n {
            assert_eq!(
                num.over[i],
                b.cable_unknown_over_span(i),
                "{name}: over {i}"
            );
            assert_eq!(
                num.loading[i],
                b.cable_unknown_of_span(i),
                "{name}: loading {i}"
            );
            let tension = if b.is_suspended(i) { 19806.0 } else { 0.0 };
            assert_eq!(b.span_cable_tension(i), tension, "{name}: span {i}");
        }
        assert_eq!(num.backstays, b.backstay_unknowns(), "{name}");
        for t in b.towers() {
            assert_eq!(
                fe::saddle_sides(&num, t.support),
                (t.left, t.right),
                "{name}: tower at support {}",
                t.support
            );
        }
        let mine = fe::cable_flexibility(&b);
        let engine = b.cable_flexibility();
        let nh = mine.nrows();
        assert_eq!(engine.len(), nh * nh, "{name}");
        for r in 0..nh {
            for c in 0..nh {
                assert!(
                    (mine[(r, c)] - engine[r * nh + c]).abs() <= 1e-12 * mine.amax(),
                    "{name}: F[{r}][{c}] {} vs {}",
                    mine[(r, c)],
                    engine[r * nh + c]
                );
            }
        }
        // A free segment or backstay loads nothing: its row of B is zero.
        let fe = FeModel::new(&b, &exact(true, true), &base_mesh(&b, 2.0, 250.0));
        // One spring per elastic bearing, at the model's supports.
        let springs: Vec<usize> = fe.bearings.iter().map(|&(j, _)| j).collect();
        let model: Vec<usize> = b.elastic_supports().iter().map(|&(j, _)| j).collect();
        assert_eq!(springs, model, "{name}: bearings");
        for u in 0..nh {
            let loads = (0..n).any(|i| num.loading[i] == Some(u));
            let row = fe.b.row(u).amax();
            assert_eq!(row > 0.0, loads, "{name}: B row {u} = {row}");
        }
    }
}

// ------------------------------------------------------------------------------------------
// The engine (fails until the engine for issue 11 lands).
// ------------------------------------------------------------------------------------------

/// The engine on the closed-form beams: every root to 1e-9 relative (the engine's roots are
/// converged to ~1e-12 and the closed forms to the last bit; 1e-9 leaves room for the
/// determinant's conditioning, not for a model error), both girder theories and both girder
/// models (without a cable the paper's Eq. 16 is the Timoshenko beam itself), with the engine's
/// count equal to the closed form's between the roots.
#[test]
fn engine_matches_closed_forms() {
    let mut failures = Vec::new();
    for case in beam_cases() {
        for (tname, theory) in theories() {
            let sec = Section::of(&case.bridge, 0, &theory);
            let w_hi = ((16.0f64 / 8.0).powi(2) * (sec.ei / sec.rho).sqrt()).min(
                sec.kag
                    .map_or(f64::INFINITY, |kag| 0.9 * (kag / sec.j.max(1e-300)).sqrt()),
            );
            let roots = case.roots(&theory, w_hi);
            let count = roots.len().min(6);
            for model_theory in [
                theory,
                Theory {
                    model: GirderModel::Paper,
                    ..theory
                },
            ] {
                let what = format!("{}, {tname}, {:?}", case.name, model_theory.model);
                let got = match bridge_dynamics::engine::natural_modes(
                    &case.bridge,
                    model_theory,
                    bridge_dynamics::engine::ModeLimit {
                        max_modes: Some(count),
                        max_omega: None,
                    },
                ) {
                    Ok(s) => s.modes.iter().map(|m| m.omega).collect::<Vec<_>>(),
                    Err(e) => {
                        failures.push(format!("{what}: engine error {e}"));
                        continue;
                    }
                };
                let errs: Vec<f64> = got.iter().zip(&roots).map(|(a, b)| rel(*a, *b)).collect();
                let errs: Vec<String> = errs.iter().map(|e| format!("{e:.1e}")).collect();
                eprintln!(
                    "{what}: closed {:?} engine {got:?} rel {errs:?}",
                    &roots[..count]
                );
                let bad =
                    got.len() != count || got.iter().zip(&roots).any(|(a, b)| rel(*a, *b) > 1e-9);
                if bad {
                    failures.push(format!(
                        "{what}: engine {got:?} vs closed form {:?}",
                        &roots[..count]
                    ));
                }
                for (w, below) in midpoints(&roots, 1e-6) {
                    if below > count {
                        continue;
                    }
                    match bridge_dynamics::engine::modes::Solver::new(&case.bridge, model_theory)
                        .count_below(w)
                    {
                        Ok(c) if c == below => {}
                        other => {
                            failures.push(format!("{what}: count at {w}: {other:?}, want {below}"))
                        }
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The engine's bearing tends to both limits (see [`elastic_limits`]).
#[test]
fn engine_elastic_support_limits() {
    for (tname, theory) in theories() {
        elastic_limits(
            tname,
            theory,
            |k, m| {
                let case = beam_case(
                    "k",
                    &[10.0, 10.0],
                    [false, false],
                    vec![Joint {
                        continuous: true,
                        k,
                    }],
                );
                engine_modes(&case.bridge, theory, m)
                    .iter()
                    .map(|x| x.omega)
                    .collect()
            },
            "engine",
        );
    }
}

/// Every bridge as built, both theories: the engine's first 16 frequencies at the FE model's
/// Richardson limit (cross_check_fe.rs's tolerance), every FE value above the engine's, and the
/// FE count equal to the engine's at every decisive midpoint (half gap over 2e-3, the finest FE
/// errors being below 1e-3).
#[test]
fn engine_matches_fe_on_bridges_as_built() {
    const MODES: usize = 16;
    let mut failures = Vec::new();
    for (name, bridge) in bridges_as_built() {
        for (tname, theory, per) in [
            ("Timoshenko", exact(true, true), 40.0),
            ("Bernoulli-Euler", exact(false, false), 10.0),
        ] {
            let what = format!("{name}, {tname}");
            let base = base_mesh(&bridge, per, 250.0);
            let fe = fe_limit(&bridge, &theory, &base, MODES + 2);
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let engine: Vec<f64> = engine_modes(&bridge, theory, MODES)
                    .iter()
                    .take(MODES)
                    .map(|m| m.omega)
                    .collect();
                assert_eq!(engine.len(), MODES, "{what}: engine count");
                let worst = assert_at_fe_limit(&what, &fe, &engine);
                let fe_w: Vec<f64> = fe.modes.iter().map(|m| m.0).collect();
                let mut checked = 0;
                for (w, below) in midpoints(&engine, 1e-3) {
                    let e = engine_count(&bridge, theory, w);
                    let f = fe.finest.count_below_omega(w);
                    assert_eq!(e, below, "{what}: engine count at {w}");
                    assert_eq!(f, below, "{what}: FE count at {w} (FE {fe_w:?})");
                    checked += 1;
                }
                assert!(checked >= 8, "{what}: only {checked} decisive midpoints");
                eprintln!("{what}: ok, worst defect/tolerance {worst:.2}; engine {engine:.6?}");
            }));
            if let Err(e) = result {
                let msg = panic_message(&*e);
                let fe_w: Vec<f64> = fe.modes.iter().map(|m| m.1).collect();
                failures.push(format!("{what}: {msg}\n   FE limits {fe_w:.6?}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// A single-span bridge whose backstays have (almost) zero length tends to the single-span
/// bridge anchored at the span ends. With hinged saddles the short backstay's compatibility
/// `eps h_b / (E A) + f_t (h_b - h) = 0` holds the tower top, so the main segment's effective
/// flexibility is `L_c / (E A) + 2 f_t eps / (E A) / (f_t + eps / (E A))`, between `F0 = L_c/(E A)`
/// and `F0 + delta`, `delta = 2 eps / (E A)` (rollers: exactly `F0 + delta`). Since
/// `K(F0 + delta) >= F0 / (F0 + delta) K(F0)` in the Loewner order, every eigenvalue satisfies
/// `F0 / (F0 + delta) <= lambda_eps / lambda_0 <= 1`, plus 1e-10 for the roots. Backstays of
/// zero length (inextensible: accepted) are the limit itself, every frequency equal.
#[test]
fn tiny_backstays_tend_to_the_anchored_single_span() {
    let (_, main) = paper_spans();
    let tn = paper_tower(INNOSHIMA_TOWER_FORCE);
    for (eps, (tname, theory)) in [1e-3, 0.0]
        .into_iter()
        .flat_map(|eps| theories().into_iter().map(move |t| (eps, t)))
    {
        for (cname, connection, tower) in [
            ("hinged N != 0", Connection::Hinged, Some(tn)),
            ("roller", Connection::Roller, None),
        ] {
            let anchored = as_built(
                Girder::Hinged,
                vec![main],
                None,
                connection,
                vec![seg(76.0, 0.0)],
                [None, None],
                None,
                None,
                Ends::default(),
            );
            let bs = Some(Backstay {
                virtual_length: eps,
                tower,
            });
            let tiny = as_built(
                Girder::Hinged,
                vec![main],
                None,
                connection,
                vec![seg(76.0, 0.0)],
                [bs, bs],
                None,
                None,
                Ends::default(),
            );
            let c = anchored.cable().unwrap();
            let eca = c.youngs_modulus * c.area;
            let f0 = c.segments[0].unwrap().virtual_length / eca;
            let delta = 2.0 * eps / eca;
            let a = engine_modes(&anchored, theory, 12);
            let b = engine_modes(&tiny, theory, 12);
            assert_eq!(a.len(), b.len());
            for (k, (ma, mb)) in a.iter().zip(&b).enumerate() {
                let r = (mb.omega / ma.omega).powi(2);
                assert!(
                    r <= 1.0 + 1e-10 && r >= f0 / (f0 + delta) - 1e-10,
                    "{tname}, {cname}: mode {}: {} vs anchored {} (ratio^2 {r}, lower bound {})",
                    k + 1,
                    mb.omega,
                    ma.omega,
                    f0 / (f0 + delta)
                );
            }
        }
    }
}

/// Three spans whose side spans are unsuspended under free segments, on a hinged girder, are
/// exactly the single-span bridge with backstays of the same virtual lengths (and towers), plus
/// the side spans as simply supported beams without tension (`ss_exact`): the spectra agree
/// to 1e-9, mode by mode.
#[test]
fn unsuspended_side_spans_split_off_exactly() {
    let (side, main) = paper_spans();
    let tn = paper_tower(INNOSHIMA_TOWER_FORCE);
    let bs = Some(Backstay {
        virtual_length: PAPER_SIDE_VIRTUAL_LENGTH,
        tower: Some(tn),
    });
    let single = as_built(
        Girder::Hinged,
        vec![main],
        None,
        Connection::Hinged,
        vec![seg(76.0, 0.0)],
        [bs, bs],
        None,
        None,
        Ends::default(),
    );
    let three = as_built(
        Girder::Hinged,
        vec![side, main, side],
        Some(vec![false, true, false]),
        Connection::Hinged,
        vec![
            free_seg(PAPER_SIDE_VIRTUAL_LENGTH),
            seg(76.0, 0.0),
            free_seg(PAPER_SIDE_VIRTUAL_LENGTH),
        ],
        [None, None],
        Some(vec![Some(tn), Some(tn)]),
        None,
        Ends::default(),
    );
    for (tname, theory) in theories() {
        let modes = 20;
        let got: Vec<f64> = engine_modes(&three, theory, modes)
            .iter()
            .map(|m| m.omega)
            .collect();
        let mut want: Vec<f64> = engine_modes(&single, theory, modes)
            .iter()
            .map(|m| m.omega)
            .collect();
        let sec = Section::of(&three, 0, &theory);
        assert_eq!(sec.tension, 0.0);
        for n in 1..=modes {
            let (w2, _) = ss_exact(&sec, side.length, n);
            want.push(w2.sqrt());
            want.push(w2.sqrt());
        }
        want.sort_by(f64::total_cmp);
        assert!(got.len() >= modes);
        for (k, (g, w)) in got.iter().zip(&want).take(modes).enumerate() {
            assert!(rel(*g, *w) < 1e-9, "{tname}: mode {}: {g} vs {w}", k + 1);
        }
    }
}

/// The paper's three-span bridge (hinged girder, hinged saddles N != 0) whose side spans'
/// dead load is scaled by `eps -> 0` (cable segments kept at the paper's virtual lengths):
/// hangers load the cable with `(eps w / H_w) int eta` and the side spans' mass vanishes, so
/// their own modes leave the range and the rest tends to the single-span bridge with backstays
/// of the side segments' virtual lengths. The defect must fall at least fivefold per decade of
/// `eps` and be below 1e-4 relative at `eps = 1e-4`.
#[test]
fn negligible_side_span_load_tends_to_backstays() {
    let (side, main) = paper_spans();
    let tn = paper_tower(INNOSHIMA_TOWER_FORCE);
    let bs = Some(Backstay {
        virtual_length: PAPER_SIDE_VIRTUAL_LENGTH,
        tower: Some(tn),
    });
    let single = as_built(
        Girder::Hinged,
        vec![main],
        None,
        Connection::Hinged,
        vec![seg(76.0, 0.0)],
        [bs, bs],
        None,
        None,
        Ends::default(),
    );
    for (tname, theory) in theories() {
        let modes = 8;
        let limit: Vec<f64> = engine_modes(&single, theory, modes)
            .iter()
            .map(|m| m.omega)
            .collect();
        let defect = |eps: f64| -> f64 {
            let light = Span {
                dead_load: side.dead_load * eps,
                ..side
            };
            let b = as_built(
                Girder::Hinged,
                vec![light, main, light],
                None,
                Connection::Hinged,
                vec![
                    free_seg(PAPER_SIDE_VIRTUAL_LENGTH),
                    seg(76.0, 0.0),
                    free_seg(PAPER_SIDE_VIRTUAL_LENGTH),
                ],
                [None, None],
                Some(vec![Some(tn), Some(tn)]),
                None,
                Ends::default(),
            );
            let got: Vec<f64> = engine_modes(&b, theory, modes)
                .iter()
                .map(|m| m.omega)
                .collect();
            got.iter()
                .zip(&limit)
                .map(|(g, l)| rel(*g, *l))
                .fold(0.0, f64::max)
        };
        let (d2, d3, d4) = (defect(1e-2), defect(1e-3), defect(1e-4));
        eprintln!("{tname}: defects at eps 1e-2, 1e-3, 1e-4: {d2:.2e} {d3:.2e} {d4:.2e}");
        assert!(
            d3 <= 0.2 * d2 && d4 <= 0.2 * d3 && d4 < 1e-4,
            "{tname}: {d2:e} {d3:e} {d4:e}"
        );
    }
}

/// Mirror-symmetric bridges of the new kinds are still split into symmetric and antisymmetric
/// families, both present, with the frequencies of the unsplit solve of the same bridge made
/// asymmetric by a perturbation that cannot move them beyond a bound: for Bernoulli-Euler the
/// left span's shear modulus (unused) by 1e-6 (identical physics: 1e-9); for Timoshenko by
/// 1e-8, a stiffer shear term, so `lambda <= lambda' <= (1 + 1e-8) lambda` (0.5e-8 in omega,
/// plus 1e-9). A single span mirrors itself: there the left backstay's tower is made stiffer by
/// 1e-8 (hinged: `F' in [F / (1 + 1e-8), F]`, the same bound) or the left backstay 1e-8
/// shorter (roller, the same bound).
#[test]
fn symmetric_bridges_of_the_new_kinds_split_into_families() {
    let symmetric: Vec<(&str, Bridge)> = bridges_as_built()
        .into_iter()
        .filter(|(_, b)| b.is_symmetric())
        .collect();
    assert!(symmetric.len() >= 5, "{}", symmetric.len());
    let mut failures = Vec::new();
    for (name, b) in symmetric {
        for (tname, theory) in theories() {
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let eps = if theory.shear_deformation { 1e-8 } else { 1e-6 };
                let perturbed = perturb(&b, eps);
                assert!(!perturbed.is_symmetric(), "{name}: perturbation");
                let split = engine_modes(&b, theory, 16);
                let whole = engine_modes(&perturbed, theory, 16);
                let fams: Vec<Symmetry> = split.iter().map(|m| m.symmetry).collect();
                assert!(
                    fams.contains(&Symmetry::Symmetric) && fams.contains(&Symmetry::Antisymmetric),
                    "{name}, {tname}: {fams:?}"
                );
                assert!(whole.iter().all(|m| m.symmetry == Symmetry::None), "{name}");
                let tol = if theory.shear_deformation || b.spans().len() == 1 {
                    0.5 * eps + 1e-9
                } else {
                    1e-9
                };
                for (k, (s, w)) in split.iter().zip(&whole).enumerate() {
                    assert!(
                        rel(s.omega, w.omega) <= tol,
                        "{name}, {tname}: mode {} split {} vs unsplit {}",
                        k + 1,
                        s.omega,
                        w.omega
                    );
                }
                eprintln!("{name}, {tname}: families {fams:?} ok");
            }));
            if let Err(e) = result {
                failures.push(format!("{name}, {tname}: {}", panic_message(&*e)));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The message of a caught panic.
fn panic_message(e: &(dyn std::any::Any + Send)) -> String {
    e.downcast_ref::<String>()
        .cloned()
        .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default()
}

/// The perturbation of [`symmetric_bridges_of_the_new_kinds_split_into_families`].
fn perturb(b: &Bridge, eps: f64) -> Bridge {
    let n = b.spans().len();
    let c = b.cable().expect("a cable");
    let interior = |j: usize| b.towers().iter().find(|t| t.support == j).map(|t| t.tower);
    let mut spans = b.spans().to_vec();
    let mut backstays = c.backstays;
    if n > 1 {
        spans[0].shear_modulus *= 1.0 + eps;
    } else if let Some(bs) = &mut backstays[0] {
        match &mut bs.tower {
            Some(t) => t.moment_of_inertia *= 1.0 + eps,
            None => bs.virtual_length *= 1.0 - eps,
        }
    }
    as_built(
        b.girder(),
        spans,
        Some((0..n).map(|i| b.is_suspended(i)).collect()),
        c.connection,
        c.segments
            .iter()
            .map(|s| {
                s.map(|s| CableSegmentInput {
                    sag: Some(s.sag),
                    chord_slope: Some(s.chord_slope),
                    virtual_length: Some(s.virtual_length),
                })
            })
            .collect(),
        backstays,
        (c.connection == Connection::Hinged && n > 1).then(|| (1..n).map(interior).collect()),
        Some(
            b.supports()
                .iter()
                .map(|s| SupportInput {
                    girder: Some(s.girder),
                    stiffness: s.stiffness,
                })
                .collect(),
        ),
        b.ends(),
    )
}

/// The engine's modes of every bridge as built are mass-orthonormal by this crate's own
/// quadrature (`mass_inner`, independent of the engine's `mass_product`): the exact model is
/// self-adjoint, so distinct modes are orthogonal in `sum (w/g) int (V V + (I/A) Theta Theta)`;
/// 1e-8 as in cross_check_fe.rs (roots to 1e-10, 16-point panels). A model whose boundary
/// terms break self-adjointness (for instance a bearing's equilibrium without a force the
/// girder equation integrates to) shows here. And their `cable_force` per cable unknown
/// (segments, free segments, backstays) satisfies the cable equations built by the FE model.
#[test]
fn engine_modes_of_bridges_as_built_are_orthonormal_and_satisfy_the_cable_equations() {
    let mut failures = Vec::new();
    let beams = beam_cases().into_iter().map(|c| (c.name, c.bridge));
    for (name, bridge) in bridges_as_built().into_iter().chain(beams) {
        for (tname, theory) in theories() {
            let modes = match bridge_dynamics::engine::natural_modes(
                &bridge,
                theory,
                bridge_dynamics::engine::ModeLimit {
                    max_modes: Some(10),
                    max_omega: None,
                },
            ) {
                Ok(s) => s.modes,
                Err(e) => {
                    failures.push(format!("{name}, {tname}: engine error {e}"));
                    continue;
                }
            };
            let mut worst: f64 = 0.0;
            for (a, ma) in modes.iter().enumerate() {
                for mb in modes.iter().take(a + 1) {
                    let p = mass_inner(
                        &bridge,
                        &theory,
                        ma.omega.max(mb.omega),
                        &ma.spans,
                        &mb.spans,
                    );
                    let want = if std::ptr::eq(ma, mb) { 1.0 } else { 0.0 };
                    worst = worst.max((p - want).abs());
                }
            }
            if worst > 1e-8 {
                failures.push(format!(
                    "{name}, {tname}: max |<m_i, m_j> - delta_ij| = {worst:.3e}"
                ));
            }
            // The cable equations with the FE model's own F and numbering and this crate's
            // quadrature: `F h = sum over suspended spans (w_i / H_w) int V_i dx` (a free
            // segment's or backstay's row has no load: its `H_p` only balances the towers).
            let Some(cable) = bridge.cable() else {
                continue;
            };
            let num = fe::cable_numbering(&bridge);
            let f = fe::cable_flexibility(&bridge);
            let hw = cable.horizontal_tension;
            let nh = num.count;
            let mut worst: f64 = 0.0;
            for m in &modes {
                if m.cable_force.len() != nh {
                    failures.push(format!(
                        "{name}, {tname}: {} cable forces, {nh} unknowns",
                        m.cable_force.len()
                    ));
                    break;
                }
                // The mode's largest deflection anywhere (mass-normalised modes: ~ 1/sqrt(m L)).
                let vmax = m
                    .spans
                    .iter()
                    .flat_map(|s| (0..=64).map(move |k| s.deflection(k as f64 / 64.0).abs()))
                    .fold(0.0, f64::max);
                let mut q = vec![0.0; nh];
                let mut scale = vec![0.0; nh];
                for i in 0..bridge.spans().len() {
                    if let Some(c) = num.loading[i] {
                        let t = bridge.spans()[i].dead_load / hw
                            * span_integral(&bridge, &theory, m.omega, i, &m.spans[i]);
                        q[c] += t;
                        // The equation's natural size: its load at the mode's largest
                        // deflection (a mode may leave the suspended spans at rest, and its
                        // terms cancel in the integral).
                        scale[c] +=
                            bridge.spans()[i].dead_load / hw * bridge.spans()[i].length * vmax;
                    }
                }
                // Residual of each equation against the system's size (the largest equation's
                // terms): a mode that leaves one segment's spans at rest has that row at noise.
                let mut res: f64 = 0.0;
                let mut size: f64 = 0.0;
                for c in 0..nh {
                    let lhs: f64 = (0..nh).map(|d| f[(c, d)] * m.cable_force[d]).sum();
                    let terms: f64 = (0..nh).map(|d| (f[(c, d)] * m.cable_force[d]).abs()).sum();
                    res = res.max((lhs - q[c]).abs());
                    size = size.max(scale[c] + terms);
                }
                if size > 0.0 {
                    worst = worst.max(res / size);
                }
            }
            // Roots to 1e-10 and 16-point panels: the equations hold to ~1e-10 of their terms.
            if worst > 1e-8 {
                failures.push(format!(
                    "{name}, {tname}: cable equations off by {worst:.3e} of their terms"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
