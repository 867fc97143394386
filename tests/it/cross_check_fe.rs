//! Cross-check of the engine (model = exact, the self-adjoint one) against an independent
//! finite-element model of the same bridge (tests/it/support/fe.rs): convergence of the first 20
//! frequencies, mode counts, mass orthogonality and mode shapes, on the Innoshima bridge in all
//! six girder/cable variants, for the Timoshenko girder (shear and rotary inertia on) and the
//! Bernoulli-Euler girder.
//!
//! The FE model is a conforming Rayleigh-Ritz discretisation of the exact model's energy, so each
//! FE frequency is an upper bound of the exact one and decreases under (nested) mesh refinement.

use crate::support::fe::{self, FeModel};
use crate::support::model::*;
use bridge_dynamics::engine::global::mass_product;
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};

const MODES: usize = 20;

/// The six variants of Table 3 (hinged/continuous girder x roller / hinged N = 0 / hinged N != 0).
fn variants() -> Vec<(String, Bridge)> {
    let mut out = Vec::new();
    for girder in [Girder::Hinged, Girder::Continuous] {
        for (name, connection, axial) in [
            ("roller", Connection::Roller, 0.0),
            ("hinged N=0", Connection::Hinged, 0.0),
            ("hinged N!=0", Connection::Hinged, INNOSHIMA_TOWER_FORCE),
        ] {
            out.push((
                format!("{girder:?} girder, {name}"),
                innoshima(girder, connection, axial),
            ));
        }
    }
    out
}

/// The two theories checked, with the meshes (elements per span) of the convergence study.
///
/// Bernoulli-Euler (Hermite cubics) converges as h^4, the shear-dominated Timoshenko element
/// (here `phi = 12 E I / (k A G h^2)` is 10-600) as h^2; the Bernoulli-Euler meshes are
/// coarser so that the finest one stays well above the round-off floor of the FE model.
fn theories() -> [(&'static str, Theory, &'static [usize]); 2] {
    [
        (
            "Timoshenko (exact model)",
            exact(true, true),
            &[40, 80, 160, 320],
        ),
        ("Bernoulli-Euler", exact(false, false), &[10, 20, 40, 80]),
    ]
}

#[test]
fn cable_flexibility_matches_eqs_6_to_9() {
    // The FE model builds F from Eqs. (6)-(9) itself; it must be the engine's matrix.
    for (name, bridge) in variants() {
        let mine = fe::cable_flexibility(&bridge);
        let engine = bridge.cable_flexibility();
        let n = mine.nrows();
        assert_eq!(engine.len(), n * n, "{name}");
        for r in 0..n {
            for c in 0..n {
                let (a, b) = (mine[(r, c)], engine[r * n + c]);
                // Same formulas evaluated in a different order: agreement to rounding.
                assert!(
                    (a - b).abs() <= 1e-12 * mine.amax(),
                    "{name} F[{r}][{c}]: {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn fe_element_is_the_exact_timoshenko_element() {
    // The interdependent-interpolation element reproduces the exact Timoshenko stiffness
    // (Przemieniecki): EI/((1+phi) h^3) [[12, 6h, -12, 6h], [6h, (4+phi)h^2, -6h, (2-phi)h^2], ...].
    let (ei, kag, h) = (1.03e8, 3.47e5, 4.8);
    let sec = fe::Section {
        ei,
        kag: Some(kag),
        rho: 2.0,
        j: 0.0,
        tension: 0.0,
    };
    let em = fe::element_matrices(&sec, h);
    let phi = 12.0 * ei / (kag * h * h);
    let f = ei / ((1.0 + phi) * h.powi(3));
    let want = [
        [12.0, 6.0 * h, -12.0, 6.0 * h],
        [6.0 * h, (4.0 + phi) * h * h, -6.0 * h, (2.0 - phi) * h * h],
        [-12.0, -6.0 * h, 12.0, -6.0 * h],
        [6.0 * h, (2.0 - phi) * h * h, -6.0 * h, (4.0 + phi) * h * h],
    ];
    for r in 0..4 {
        for c in 0..4 {
            let w = f * want[r][c];
            // Gauss quadrature of polynomials and a 4x4 inverse: rounding only.
            assert!(
                (em.k[r][c] - w).abs() <= 1e-9 * f * want[1][1],
                "K[{r}][{c}] {} vs {w}",
                em.k[r][c]
            );
        }
    }
    // Shear off: the Hermite element, 13/35 rho h and 156/420 consistent mass.
    let sec = fe::Section { kag: None, ..sec };
    let em = fe::element_matrices(&sec, h);
    assert!((em.k[0][0] - 12.0 * ei / h.powi(3)).abs() < 1e-9 * em.k[0][0]);
    assert!((em.m[0][0] - 156.0 / 420.0 * 2.0 * h).abs() < 1e-12);
    assert!((em.load[1] - h * h / 12.0).abs() < 1e-12);
}

#[test]
fn fe_inertia_count_agrees_with_dense_eigenvalues() {
    // The banded inertia count (used for the fine meshes) against nalgebra's dense symmetric
    // eigen-solution on a coarse mesh: the same eigenvalues to the dense solver's accuracy.
    for (name, bridge) in variants() {
        for (tname, theory, _) in theories() {
            let model = FeModel::new(&bridge, &theory, &[12, 24, 12]);
            let (dense, _) = model.dense_eigen();
            for (k, lam) in dense.iter().take(MODES).enumerate() {
                let bis = model.eigenvalue(k + 1);
                // Both are backward stable to ~1e-13 at this size (cond ~ 1e3 .. 1e4).
                assert!(
                    rel(bis, *lam) < 1e-9,
                    "{name}, {tname}: mode {} {bis} vs {lam}",
                    k + 1
                );
            }
        }
    }
}

/// Richardson extrapolation of three frequencies on meshes h, h/2, h/4 with the observed rate:
/// `(limit, rate)`.
fn richardson(w: &[f64]) -> (f64, f64) {
    let (d1, d2) = (w[0] - w[1], w[1] - w[2]);
    let p = (d1 / d2).log2();
    (w[2] - d2 / (2f64.powf(p) - 1.0), p)
}

/// (a) Convergence of the first 20 frequencies under mesh refinement.
#[test]
fn fe_frequencies_converge_to_the_engine() {
    let mut worst_vs_error: f64 = 0.0;
    let mut worst_vs_estimate: f64 = 0.0;
    for (name, bridge) in variants() {
        for (tname, theory, meshes) in theories() {
            let engine: Vec<f64> = engine_modes(&bridge, theory, MODES)
                .iter()
                .take(MODES)
                .map(|m| m.omega)
                .collect();
            assert_eq!(engine.len(), MODES);
            let models: Vec<FeModel> = meshes
                .iter()
                .map(|&ne| FeModel::new(&bridge, &theory, &[ne, ne, ne]))
                .collect();
            let fe: Vec<Vec<f64>> = models.iter().map(|m| m.omegas(MODES)).collect();
            let finest = models.last().expect("meshes");
            let nm = meshes.len();
            let mut line = Vec::new();
            let mut rates = Vec::new();
            for k in 0..MODES {
                let w: Vec<f64> = fe.iter().map(|f| f[k]).collect();
                let e: Vec<f64> = w.iter().map(|x| (x - engine[k]) / engine[k]).collect();
                let floor = finest.roundoff_floor(w[nm - 1] * w[nm - 1]);
                // Rayleigh-Ritz: upper bounds, decreasing with nested refinement.
                assert!(
                    e[nm - 1] > -floor,
                    "{name}, {tname}: mode {} below the engine: {e:?}",
                    k + 1
                );
                assert!(
                    w.windows(2).all(|p| p[0] >= p[1]),
                    "{name}, {tname}: mode {} not monotone {w:?}",
                    k + 1
                );
                // Richardson limits with the observed rate, from the three finest meshes and
                // from the three coarsest, from the FE values alone.
                let (fine, p) = richardson(&w[nm - 3..]);
                let (coarse, _) = richardson(&w[nm - 4..nm - 1]);
                rates.push(p);
                // The engine must sit at the FE model's extrapolated limit, within the change
                // between successive extrapolants (the standard a-posteriori estimate of the
                // finer one's error under monotone convergence), plus the round-off floor.
                let defect = rel(fine, engine[k]);
                let estimate = rel(fine, coarse);
                let tol = estimate + floor;
                worst_vs_error = worst_vs_error.max(defect / e[nm - 1]);
                worst_vs_estimate = worst_vs_estimate.max(defect / tol);
                assert!(
                    defect <= tol,
                    "{name}, {tname}: mode {} (omega {}): FE errors {e:?}, rate {p:.3}, |limit - engine| {defect:.3e} > {tol:.3e}",
                    k + 1,
                    engine[k]
                );
                line.push(
                    e.iter()
                        .map(|x| format!("{x:.1e}"))
                        .collect::<Vec<_>>()
                        .join("/"),
                );
            }
            let (pmin, pmax) = rates
                .iter()
                .fold((f64::MAX, f64::MIN), |a, &p| (a.0.min(p), a.1.max(p)));
            eprintln!(
                "{name}, {tname}, meshes {meshes:?}: rates {pmin:.2}..{pmax:.2}; errors {}",
                line.join(" ")
            );
        }
    }
    eprintln!(
        "largest |engine - Richardson limit| / finest FE error: {worst_vs_error:.3e}; / tolerance: {worst_vs_estimate:.3e}"
    );
}

/// (b) The FE eigenvalue count equals the engine's count between its eigenvalues, and the
/// exactly double side-span roots of the hinged-span girder appear twice in both.
#[test]
fn fe_counts_equal_engine_counts() {
    for (name, bridge) in variants() {
        for (tname, theory, meshes) in theories() {
            let modes = engine_modes(&bridge, theory, MODES + 4);
            let omegas: Vec<f64> = modes.iter().map(|m| m.omega).collect();
            let model = FeModel::new(&bridge, &theory, &[meshes[2]; 3]);
            let fe_omegas = model.omegas(MODES + 4);
            // A midpoint is decisive for the FE count when the FE error of the mode below it is
            // less than the half gap (the FE value above is an upper bound anyway); the finest
            // errors are below 1e-3, so gaps over 2e-3 qualify.
            let mut checked = 0;
            for (omega, below) in midpoints(&omegas, 1e-3) {
                if below > MODES {
                    continue;
                }
                let e = engine_count(&bridge, theory, omega);
                let f = model.count_below_omega(omega);
                assert_eq!(e, below, "{name}, {tname}: engine count at {omega}");
                assert_eq!(
                    f, below,
                    "{name}, {tname}: FE count at {omega} (FE {fe_omegas:?})"
                );
                checked += 1;
            }
            assert!(
                checked >= 12,
                "{name}, {tname}: only {checked} decisive midpoints"
            );
            // Groups of equal frequency: same multiplicity in both.
            let mut k = 0;
            while k < MODES {
                let mut m = 1;
                while k + m < omegas.len() && rel(omegas[k + m], omegas[k]) < 1e-8 {
                    m += 1;
                }
                if m > 1 {
                    let w = omegas[k];
                    let jump = engine_count(&bridge, theory, w * (1.0 + 1e-7))
                        - engine_count(&bridge, theory, w * (1.0 - 1e-7));
                    assert_eq!(jump, m, "{name}, {tname}: engine group at {w}");
                    // The FE pair is exactly double too (the side spans have identical meshes):
                    // FE eigenvalues k+1..k+m coincide to the inertia count's resolution.
                    let fw = &fe_omegas[k..k + m];
                    assert!(
                        rel(fw[m - 1], fw[0]) < 1e-9,
                        "{name}, {tname}: FE group {fw:?}"
                    );
                    assert!(
                        rel(fw[0], w) < 1e-3,
                        "{name}, {tname}: FE group {fw:?} vs engine {w}"
                    );
                    let fjump = model.count_below_omega(fw[0] * (1.0 + 1e-8))
                        - model.count_below_omega(fw[0] * (1.0 - 1e-8));
                    assert_eq!(fjump, m, "{name}, {tname}: FE group at {fw:?}");
                }
                k += m;
            }
        }
    }
}

/// The hinged-span girder has exactly double side-span roots (a side span vibrating alone with
/// `int eta dx = 0`, no cable force): 1.4514 s in the paper's model (paper notes), and the
/// exact model's counterpart, the tensioned simply supported side span with two half waves,
/// twice in the engine and twice in the FE model.
#[test]
fn double_side_span_root_appears_twice() {
    for (name, bridge) in variants().into_iter().take(3) {
        let modes = engine_modes(&bridge, Theory::default(), 24);
        let hits: Vec<_> = modes
            .iter()
            .filter(|m| (m.period() - 1.4514).abs() < 5e-5)
            .collect();
        assert_eq!(
            hits.len(),
            2,
            "{name}: {:?}",
            hits.iter().map(|m| m.period()).collect::<Vec<_>>()
        );
        let ex = exact(true, true);
        let (w2, _) = ss_exact(
            &fe::Section::of(&bridge, 0, &ex),
            bridge.spans()[0].length,
            2,
        );
        let w = w2.sqrt();
        let modes = engine_modes(&bridge, ex, 24);
        let hits: Vec<_> = modes.iter().filter(|m| rel(m.omega, w) < 1e-9).collect();
        assert_eq!(hits.len(), 2, "{name}: exact model, closed form {w}");
        assert_eq!(hits[0].group, hits[1].group, "{name}: one group");
        assert!(hits[0].group.is_some());
        // FE (160 elements per span): its error there is < 2e-4 (convergence test), so the pair
        // lies in [w, w (1 + 2e-3)], and nothing else does (next root 2 % away).
        let model = FeModel::new(&bridge, &ex, &[160, 160, 160]);
        let jump =
            model.count_below_omega(w * (1.0 + 2e-3)) - model.count_below_omega(w * (1.0 - 1e-9));
        assert_eq!(jump, 2, "{name}: FE pair near {w}");
        let engine_jump = engine_count(&bridge, ex, w * (1.0 + 1e-7))
            - engine_count(&bridge, ex, w * (1.0 - 1e-7));
        assert_eq!(engine_jump, 2, "{name}: engine count across {w}");
    }
}

/// (c) Engine modes are mass-orthonormal, and they are the FE eigenvectors (MAC near 1).
#[test]
fn engine_modes_are_orthogonal_and_match_fe_shapes() {
    let mut worst_orth: f64 = 0.0;
    let mut worst_norm: f64 = 0.0;
    let mut worst_mac: f64 = 0.0;
    let mut worst_mac_ratio: f64 = 0.0;
    for (name, bridge) in variants() {
        for (tname, theory, _) in theories() {
            let modes_all = engine_modes(&bridge, theory, MODES + 4);
            let modes = &modes_all[..MODES];
            for (a, ma) in modes.iter().enumerate() {
                for (b, mb) in modes.iter().enumerate().take(a + 1) {
                    let engine = mass_product(&bridge, &theory, &ma.spans, &mb.spans);
                    let mine = mass_inner(
                        &bridge,
                        &theory,
                        ma.omega.max(mb.omega),
                        &ma.spans,
                        &mb.spans,
                    );
                    let want = if a == b { 1.0 } else { 0.0 };
                    // Roots to 1e-10 relative and 16-point quadrature: products to ~1e-10.
                    assert!(
                        (engine - want).abs() < 1e-9,
                        "{name}, {tname}: <{a},{b}> engine {engine}"
                    );
                    assert!(
                        (mine - want).abs() < 1e-9,
                        "{name}, {tname}: <{a},{b}> own quadrature {mine}"
                    );
                    if a == b {
                        worst_norm = worst_norm.max((mine - 1.0).abs());
                    } else {
                        worst_orth = worst_orth.max(mine.abs()).max(engine.abs());
                    }
                }
            }
            // Shapes against the FE eigenvectors (dense solution, 80 elements per span).
            let model = FeModel::new(&bridge, &theory, &[80, 80, 80]);
            let (lams, vecs) = model.dense_eigen();
            let eig_err: Vec<f64> = (0..MODES)
                .map(|k| lams[k] / modes[k].omega.powi(2) - 1.0)
                .collect();
            let max_err = eig_err.iter().copied().fold(0.0, f64::max);
            for (k, m) in modes.iter().enumerate() {
                let u =
                    model.nodal_vector(|i, xi| (m.spans[i].deflection(xi), m.spans[i].slope(xi)));
                let mu = model.mass_times(&u);
                let uu = u.dot(&mu);
                // The FE eigenvectors of the engine mode's group (modes of equal frequency).
                let in_group = |j: usize| rel(modes_all[j].omega, m.omega) < 1e-8;
                let group: Vec<usize> = (0..MODES).filter(|&j| in_group(j)).collect();
                // Mass-weighted MAC with the group's FE eigenvectors (M-orthonormal).
                let mac: f64 = group
                    .iter()
                    .map(|&j| vecs.column(j).dot(&mu).powi(2) / uu)
                    .sum();
                // First-order perturbation: the FE eigenvector is u_k + sum_j c_j u_j with
                // |c_j| <= |delta_jk| / |lambda_j - lambda_k|, |delta_jk| <= sqrt(delta_jj delta_kk)
                // and delta_jj the FE eigenvalue errors; so 1 - MAC <= (max error / gap)^2 in
                // relative terms, plus 1e-9 for the nodal interpolation and quadrature.
                let gap = (0..MODES + 4)
                    .filter(|&j| !in_group(j))
                    .map(|j| ((modes_all[j].omega / m.omega).powi(2) - 1.0).abs())
                    .fold(f64::MAX, f64::min);
                let tol = (max_err / gap).powi(2) + 1e-9;
                worst_mac = worst_mac.max(1.0 - mac);
                worst_mac_ratio = worst_mac_ratio.max((1.0 - mac) / tol);
                assert!(
                    1.0 - mac <= tol,
                    "{name}, {tname}: mode {} MAC {mac}, bound {tol:.3e}, FE eigenvalue error {:.3e} (group {group:?})",
                    k + 1,
                    eig_err[k]
                );
            }
        }
    }
    eprintln!(
        "exact model: max |<m_i, m_j>| = {worst_orth:.2e}, max |<m_i, m_i> - 1| = {worst_norm:.2e}, max 1 - MAC = {worst_mac:.2e} (80 elements per span; at most {worst_mac_ratio:.2} x its bound)"
    );
}
