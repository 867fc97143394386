//! Property tests on random bridges: 1-5 spans of 50-1000 m with random loads and sections,
//! hinged or continuous girder, no cable / roller saddles / saddles hinged to towers with an
//! axial force up to 0.8 of the buckling load, random shear and rotary-inertia switches.
//!
//! * exact model: engine frequencies and counts against the independent FE model
//!   (tests/it/support/fe.rs), mass orthogonality, boundary conditions and cable equations, and
//!   monotonicity of the frequencies in a stiffness;
//! * paper model (Eq. 16, not self-adjoint): coincidence with the exact model without a cable,
//!   closeness and equal counts with one, near-orthogonality within a bound that grows with
//!   `c^2 s^2 = H_w / (k A G)`, and the same boundary conditions and cable equations.

use crate::support::fe::{self, FeModel};
use crate::support::model::*;
use bridge_dynamics::engine::Mode;
use bridge_dynamics::engine::global::mass_product;
use bridge_dynamics::model::{
    Bridge, BridgeInput, CableInput, CableSegmentInput, Connection, Girder, GirderModel, Span,
    Theory, Tower,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// A random bridge description (kept as data so that variants can be derived from it).
#[derive(Debug, Clone)]
struct Spec {
    girder: Girder,
    spans: Vec<Span>,
    cable: Option<CableSpec>,
    shear: bool,
    rotary: bool,
}

#[derive(Debug, Clone)]
struct CableSpec {
    tension: f64,
    eca: f64,
    connection: Connection,
    virtual_lengths: Vec<f64>,
    towers: Vec<Tower>,
}

impl Spec {
    fn bridge(&self) -> Bridge {
        Bridge::new(BridgeInput {
            name: None,
            units: None,
            force_unit: None,
            gravity: 9.81,
            girder: self.girder,
            spans: self.spans.clone(),
            cable: self.cable.as_ref().map(|c| CableInput {
                horizontal_tension: c.tension,
                youngs_modulus: 2.0e7,
                area: c.eca / 2.0e7,
                connection: c.connection,
                segments: Some(
                    c.virtual_lengths
                        .iter()
                        .map(|&lc| {
                            Some(CableSegmentInput {
                                sag: None,
                                chord_slope: None,
                                virtual_length: Some(lc),
                            })
                        })
                        .collect(),
                ),
                backstays: [None, None],
            }),
            towers: self
                .cable
                .as_ref()
                .filter(|c| c.connection == Connection::Hinged && !c.towers.is_empty())
                .map(|c| c.towers.iter().copied().map(Some).collect()),
            suspended: None,
            supports: None,
            ends: Default::default(),
        })
        .unwrap_or_else(|e| panic!("generated bridge is valid: {e}\n{self:?}"))
    }

    fn theory(&self, model: GirderModel) -> Theory {
        Theory {
            shear_deformation: self.shear,
            rotary_inertia: self.rotary,
            model,
        }
    }

    /// Largest `c^2 s^2 = H_w / (k A G)` over the spans (0 without cable or shear).
    fn cs2(&self) -> f64 {
        match (&self.cable, self.shear) {
            (Some(c), true) => self
                .spans
                .iter()
                .map(|s| c.tension / s.shear_stiffness())
                .fold(0.0, f64::max),
            _ => 0.0,
        }
    }
}

fn spec() -> impl Strategy<Value = Spec> {
    (1usize..=5)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(
                    (
                        50.0..1000.0f64,
                        5.0..30.0f64,
                        5e6..2e8f64,
                        10.0..80.0f64,
                        2.0..20.0f64,
                    ),
                    n,
                ),
                any::<bool>(),
                0u8..3,
                (0.5..2.0f64, 0.1..1.0f64),
                prop::collection::vec(1.0..1.3f64, n),
                prop::collection::vec((50.0..200.0f64, 5e7..5e8f64, 0.0..0.8f64), n - 1),
                (any::<bool>(), any::<bool>()),
            )
        })
        .prop_map(
            |(
                sections,
                continuous,
                cable_kind,
                (tension_factor, cable_area),
                lc_factors,
                towers,
                (shear, rotary),
            )| {
                // Cable tension of a sag ratio about 1/10 in the longest-loaded span, times a factor.
                let tension =
                    sections.iter().map(|s| s.0 * s.1).fold(0.0, f64::max) / 0.8 * tension_factor;
                let spans: Vec<Span> = sections
                    .iter()
                    .map(|&(l, w, ei, i_over_a, kag_factor)| {
                        // Keep H_w below E A / 2 (the validation requires H_w < E A).
                        let i_over_a = i_over_a.min(ei / (2.0 * tension));
                        span(l, w, ei, i_over_a, kag_factor * tension)
                    })
                    .collect();
                let connection = match cable_kind {
                    0 => None,
                    1 => Some(Connection::Roller),
                    _ => Some(Connection::Hinged),
                };
                let cable = connection.map(|connection| CableSpec {
                    tension,
                    eca: 2.0e7 * cable_area,
                    connection,
                    virtual_lengths: spans
                        .iter()
                        .zip(&lc_factors)
                        .map(|(s, f)| s.length * f)
                        .collect(),
                    towers: towers
                        .iter()
                        .map(|&(height, eti, frac)| Tower {
                            height,
                            youngs_modulus: 2.1e7,
                            moment_of_inertia: eti / 2.1e7,
                            // Buckling at K L = pi / 2: N_cr = pi^2 E I / (4 L^2).
                            axial_force: frac * std::f64::consts::PI.powi(2) * eti
                                / (4.0 * height * height),
                        })
                        .collect(),
                });
                Spec {
                    girder: if continuous {
                        Girder::Continuous
                    } else {
                        Girder::Hinged
                    },
                    spans,
                    cable,
                    shear,
                    rotary,
                }
            },
        )
}

/// A fixed seed (reproducible runs) unless PROPTEST_RNG_SEED asks for another; no failure
/// files written into the source tree.
fn config(cases: u32) -> Config {
    let mut c = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    if std::env::var("PROPTEST_RNG_SEED").is_err() {
        c.rng_seed = RngSeed::Fixed(0x00b1_d9e5);
    }
    c
}

/// Number of modes considered per bridge.
fn modes_for(spec: &Spec) -> usize {
    3 * spec.spans.len() + 3
}

/// Elements per span: at least `per_half_wave` per half wave of the largest wavenumber at
/// `omega` (capped to keep a case fast).
fn mesh(bridge: &Bridge, theory: &Theory, omega: f64, per_half_wave: f64) -> Vec<usize> {
    // At least 16 elements in every span: a mode's evanescent tail in a short span must be
    // resolved too, or the pair of meshes is pre-asymptotic there.
    fe::mesh_for(bridge, theory, omega, per_half_wave, 16)
        .into_iter()
        .map(|m| m.min(600))
        .collect()
}

/// Orthogonality defect allowed for two engine modes of the exact model: the roots are refined
/// to 1e-14 and the shapes are null vectors of an equilibrated system, giving cross products of
/// ~1e-11 (cross-check test); two modes of relative gap `g` mix by the root error over `g`.
fn exact_orthogonality_tol(gap: f64) -> f64 {
    1e-9 + 1e-10 / gap
}

fn relative_gap(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.max(b)
}

/// Boundary conditions and cable equations of one mode, as relative residuals.
fn residuals(bridge: &Bridge, theory: &Theory, m: &Mode) -> Vec<(String, f64)> {
    let n = bridge.spans().len();
    let samples = |i: usize| 16 * panels(bridge, theory, i, m.omega);
    let mut vmax: f64 = 0.0;
    let mut tmax: f64 = 0.0;
    let mut mmax: f64 = 0.0;
    for (i, s) in m.spans.iter().enumerate() {
        let k = samples(i);
        for q in 0..=k {
            let (v, t, mo) = s.fields(q as f64 / k as f64);
            vmax = vmax.max(v.abs());
            tmax = tmax.max(t.abs());
            mmax = mmax.max(mo.abs());
        }
    }
    // Scales that stay meaningful for a mode with V = 0 (the n = 0 second-spectrum mode, Theta
    // uniform): deflection against L |Theta|, moment against E I |Theta| / L.
    let lmax = bridge.spans().iter().map(|s| s.length).fold(0.0, f64::max);
    let eil = bridge
        .spans()
        .iter()
        .map(|s| s.bending_stiffness() / s.length)
        .fold(0.0, f64::max);
    let vmax = vmax + lmax * tmax;
    let mmax = mmax + eil * tmax;
    let mut out = Vec::new();
    for (i, s) in m.spans.iter().enumerate() {
        out.push((format!("V(0) span {i}"), s.deflection(0.0).abs() / vmax));
        out.push((format!("V(L) span {i}"), s.deflection(1.0).abs() / vmax));
        let hinged_left = i == 0 || bridge.girder() == Girder::Hinged;
        let hinged_right = i == n - 1 || bridge.girder() == Girder::Hinged;
        if hinged_left {
            out.push((format!("M(0) span {i}"), s.moment(0.0).abs() / mmax));
        }
        if hinged_right {
            out.push((format!("M(L) span {i}"), s.moment(1.0).abs() / mmax));
        }
        if !hinged_right {
            let r = &m.spans[i + 1];
            out.push((
                format!("slope jump at tower {i}"),
                (s.slope(1.0) - r.slope(0.0)).abs() / tmax,
            ));
            out.push((
                format!("moment jump at tower {i}"),
                (s.moment(1.0) - r.moment(0.0)).abs() / mmax,
            ));
        }
    }
    let nh = bridge.cable_unknowns();
    if nh > 0 {
        let f = bridge.cable_flexibility();
        let hw = bridge.cable_tension();
        let mut lhs = vec![0.0; nh];
        let mut scale = vec![0.0; nh];
        for c in 0..nh {
            for d in 0..nh {
                lhs[c] += f[c * nh + d] * m.cable_force[d];
                scale[c] += (f[c * nh + d] * m.cable_force[d]).abs();
            }
        }
        for (i, s) in m.spans.iter().enumerate() {
            let c = bridge.cable_unknown_of_span(i).unwrap();
            let w = bridge.spans()[i].dead_load / hw;
            let p = panels(bridge, theory, i, m.omega);
            let l = bridge.spans()[i].length;
            lhs[c] -= w * span_integral(bridge, theory, m.omega, i, s);
            scale[c] += w * l * integrate01(p, |xi| s.deflection(xi).abs());
        }
        // Scale: the terms of the equation, and the largest cable drive of any span (a mode
        // confined to one span has all terms ~0 in the other spans' equations).
        let drive = (0..n)
            .map(|i| {
                let p = panels(bridge, theory, i, m.omega);
                bridge.spans()[i].dead_load / hw
                    * bridge.spans()[i].length
                    * integrate01(p, |xi| m.spans[i].deflection(xi).abs())
            })
            .fold(0.0, f64::max);
        for c in 0..nh {
            out.push((
                format!("cable equation {c}"),
                lhs[c].abs() / (scale[c] + drive),
            ));
        }
    }
    out
}

proptest! {
    #![proptest_config(config(40))]

    /// Exact model: the first 3n+3 engine frequencies lie at the FE model's limit, and the
    /// engine's count equals the FE count between them.
    #[test]
    fn engine_frequencies_and_counts_match_fe(spec in spec()) {
        let bridge = spec.bridge();
        let theory = spec.theory(GirderModel::Exact);
        let k = modes_for(&spec);
        let modes = engine_modes(&bridge, theory, k + 1);
        let omegas: Vec<f64> = modes.iter().map(|m| m.omega).collect();
        let top = omegas[k - 1];
        // Frequencies: each mode on three nested meshes resolving its own waves (16, 32, 64
        // elements per half wave), so that low modes stay far above the FE round-off floor.
        for (j, &omega_j) in omegas.iter().enumerate().take(k) {
            let m1 = mesh(&bridge, &theory, 1.2 * omega_j, 16.0);
            let w: Vec<f64> = [1, 2, 4]
                .iter()
                .map(|f| {
                    let m: Vec<usize> = m1.iter().map(|e| f * e).collect();
                    FeModel::new(&bridge, &theory, &m).eigenvalue(j + 1).sqrt()
                })
                .collect();
            let finest: Vec<usize> = m1.iter().map(|e| 4 * e).collect();
            let floor = FeModel::new(&bridge, &theory, &finest).roundoff_floor(w[2] * w[2]);
            // Upper bounds, decreasing under (nested) refinement.
            prop_assert!(w[2] >= omega_j * (1.0 - floor), "mode {}: FE {:?} below engine {} (mesh {:?})", j + 1, w, omega_j, finest);
            prop_assert!(w[0] >= w[1] * (1.0 - floor) && w[1] >= w[2] * (1.0 - floor), "mode {}: FE not monotone {:?}", j + 1, w);
            // Richardson estimate of the finest error with the observed rate (kept within
            // [0.5, 4], the element's asymptotic rates being 2 and 4), times 2 for
            // pre-asymptotic meshes.
            let (d1, d2) = (w[0] - w[1], w[1] - w[2]);
            let p = if d2 > 0.0 && d1 > 0.0 { (d1 / d2).log2().clamp(0.5, 4.0) } else { 0.5 };
            let est = 2.0 * d2.abs() / (2f64.powf(p) - 1.0) / omega_j + floor;
            prop_assert!(
                rel(w[2], omega_j) <= est,
                "mode {}: engine {} FE {:?} (finest mesh {:?}): error {:.3e} > estimate {:.3e} (rate {:.2})",
                j + 1, omega_j, w, finest, rel(w[2], omega_j), est, p
            );
        }
        // Counts: one mesh pair for the top mode; FE error estimates of every mode on it.
        let coarse = FeModel::new(&bridge, &theory, &mesh(&bridge, &theory, 1.2 * top, 8.0));
        let fine_mesh: Vec<usize> = coarse.spans.iter().map(|s| 2 * s.elements).collect();
        let fine = FeModel::new(&bridge, &theory, &fine_mesh);
        let err_est: Vec<f64> = (0..k)
            .map(|j| {
                let (wc, wf) = (coarse.eigenvalue(j + 1).sqrt(), fine.eigenvalue(j + 1).sqrt());
                2.0 * (wc - wf).abs() / 3.0 / omegas[j] + fine.roundoff_floor(wf * wf)
            })
            .collect();
        // Counts at midpoints: the engine's count must be the index; the FE count too wherever
        // the FE values of all modes below are certainly below the midpoint (each is at most
        // omega_j (1 + estimate_j)); it can never exceed the engine's count (upper bounds).
        let mut decisive = 0;
        for (omega, below) in midpoints(&omegas, 1e-6) {
            if below > k {
                continue;
            }
            prop_assert_eq!(engine_count(&bridge, theory, omega), below, "engine count at {}", omega);
            let f = fine.count_below_omega(omega);
            prop_assert!(f <= below, "FE count {} above the engine's {} at {}", f, below, omega);
            if (0..below).all(|j| omegas[j] * (1.0 + err_est[j]) < omega) {
                prop_assert_eq!(f, below, "FE count at {}", omega);
                decisive += 1;
            }
        }
        prop_assert!(decisive * 2 >= k.min(omegas.len() - 1) || spec.spans.len() > 3, "only {} decisive midpoints", decisive);
    }

    /// Exact model: mass orthonormality (engine product and an independent quadrature),
    /// boundary conditions and cable equations; paper model: the same boundary conditions and
    /// cable equations, and near-orthogonality.
    #[test]
    fn modes_are_orthogonal_and_satisfy_boundary_conditions(spec in spec()) {
        let bridge = spec.bridge();
        let k = modes_for(&spec);
        for model in [GirderModel::Exact, GirderModel::Paper] {
            let theory = spec.theory(model);
            let modes = engine_modes(&bridge, theory, k);
            for m in &modes {
                for (what, r) in residuals(&bridge, &theory, m) {
                    // Null vectors of the equilibrated boundary system at roots refined to
                    // 1e-14; sampled maxima are within a few % of the true ones.
                    prop_assert!(r < 1e-8, "{:?}: mode {} (omega {}): {} residual {:.3e}", model, m.order, m.omega, what, r);
                }
            }
            for (a, ma) in modes.iter().enumerate() {
                for mb in modes.iter().take(a + 1) {
                    let engine = mass_product(&bridge, &theory, &ma.spans, &mb.spans);
                    let mine = mass_inner(&bridge, &theory, ma.omega.max(mb.omega), &ma.spans, &mb.spans);
                    if ma.order == mb.order {
                        prop_assert!((engine - 1.0).abs() < 1e-12 && (mine - 1.0).abs() < 1e-9, "norm {} {}", engine, mine);
                        continue;
                    }
                    let gap = relative_gap(ma.omega, mb.omega);
                    let tol = match model {
                        GirderModel::Exact => exact_orthogonality_tol(gap),
                        // The paper's operator differs from the self-adjoint one by terms of
                        // relative size eps = c^2 s^2; to first order it mixes modes i, j by
                        // eps lambda / |lambda_i - lambda_j| ~ eps / (2 gap) (the example,
                        // c^2 s^2 = 0.057, shows 6e-4). Bound: eps max(1, 1 / (2 gap)), plus the
                        // exact model's allowance.
                        GirderModel::Paper => spec.cs2() * (1.0 / (2.0 * gap)).max(1.0) + exact_orthogonality_tol(gap),
                    };
                    prop_assert!(mine.abs() <= tol, "{:?}: <{}, {}> = {:.3e} > {:.3e}", model, ma.order, mb.order, mine, tol);
                    prop_assert!((engine - mine).abs() < 1e-9, "mass products differ: {} vs {}", engine, mine);
                }
            }
        }
    }

    /// Exact model: raising E of one span, or H_w with the cable and tower flexibilities scaled
    /// so that the cable stiffness `B^T F^-1 B` (B proportional to 1/H_w) is unchanged, only adds
    /// energy: by min-max every frequency rises.
    #[test]
    fn frequencies_rise_with_stiffness(spec in spec(), which in 0usize..5, factor in 1.05..1.6f64) {
        let bridge = spec.bridge();
        let theory = spec.theory(GirderModel::Exact);
        let k = modes_for(&spec);
        let base: Vec<f64> = engine_modes(&bridge, theory, k).iter().take(k).map(|m| m.omega).collect();
        // Roots to 1e-10 relative: a rise is checked to that resolution.
        let tol = 1e-10;
        let mut stiffer = spec.clone();
        let i = which % spec.spans.len();
        stiffer.spans[i].youngs_modulus *= factor;
        // G (so k A G) and I / A (so J = w I / (g A)) unchanged.
        let up: Vec<f64> = engine_modes(&stiffer.bridge(), theory, k).iter().take(k).map(|m| m.omega).collect();
        for j in 0..k {
            prop_assert!(up[j] >= base[j] * (1.0 - tol), "E x {} in span {}: mode {} {} -> {}", factor, i, j + 1, base[j], up[j]);
        }
        if let Some(c) = &spec.cable {
            let mut tense = spec.clone();
            let t = tense.cable.as_mut().unwrap();
            t.tension *= factor;
            let s2 = factor * factor;
            t.eca *= s2;
            for tw in &mut t.towers {
                // Flexibility (L/N)(tan(KL)/KL - 1) or L^3/(3EI): scaled by 1/s2 with K unchanged.
                tw.moment_of_inertia *= s2;
                tw.axial_force *= s2;
            }
            let fits = tense.spans.iter().all(|s| {
                c.tension * factor < 0.9 * s.shear_stiffness() && c.tension * factor < 0.9 * s.youngs_modulus * s.area
            });
            if fits {
                let up: Vec<f64> = engine_modes(&tense.bridge(), theory, k).iter().take(k).map(|m| m.omega).collect();
                for j in 0..k {
                    prop_assert!(up[j] >= base[j] * (1.0 - tol), "H_w x {}: mode {} {} -> {}", factor, j + 1, base[j], up[j]);
                }
            }
        }
    }

    /// Paper model: identical to the exact model without a cable; with one, within the factor
    /// `sqrt(1 + c^2 s^2)` of it and with the same count below any frequency away from both
    /// spectra.
    #[test]
    fn paper_model_against_exact_model(spec in spec()) {
        let bridge = spec.bridge();
        let k = modes_for(&spec);
        let ex = engine_modes(&bridge, spec.theory(GirderModel::Exact), k + 2);
        let pa = engine_modes(&bridge, spec.theory(GirderModel::Paper), k + 2);
        let cs2 = spec.cs2();
        // The two characteristic equations differ only by the factor a = 1 + c^2 s^2 on the
        // bending and rotary terms: a simply supported span's omega^2 moves by a factor within
        // [1/a, a] (support/model.rs: ss_exact vs ss_paper), and the coupling is the same in both.
        let bound = (1.0 + cs2).sqrt() - 1.0 + 1e-9;
        for j in 0..k {
            let r = rel(pa[j].omega, ex[j].omega);
            if cs2 == 0.0 {
                // Same equations: the same roots to the root tolerance.
                prop_assert!(r < 1e-10, "no cable/shear: mode {} paper {} exact {}", j + 1, pa[j].omega, ex[j].omega);
            } else {
                prop_assert!(r <= bound, "mode {}: paper {} exact {} ({:.3e} > {:.3e})", j + 1, pa[j].omega, ex[j].omega, r, bound);
            }
        }
        if cs2 > 0.0 {
            let (sp, se) = (paper(spec.shear, spec.rotary), exact(spec.shear, spec.rotary));
            for j in 0..k {
                // A frequency between consecutive roots of both models (when there is one).
                let lo = ex[j].omega.max(pa[j].omega);
                let hi = ex[j + 1].omega.min(pa[j + 1].omega);
                if hi > lo * (1.0 + 1e-6) {
                    let omega = 0.5 * (lo + hi);
                    prop_assert_eq!(engine_count(&bridge, sp, omega), j + 1);
                    prop_assert_eq!(engine_count(&bridge, se, omega), j + 1);
                }
            }
        }
    }
}

/// Found by `modes_are_orthogonal_and_satisfy_boundary_conditions` (minimal input): one simply
/// supported 50 m Timoshenko span without cable, `k A G = 312.5 t`, `J = 5.097 t s^2`. Its 6th
/// mode is the n = 0 second-spectrum mode, `V = 0` and `Theta` uniform at `omega^2 = kAG / J`
/// (7.8302 rad/s); it must be returned, once, with that shape, and satisfy the boundary
/// conditions like every other mode.
#[test]
fn uniform_rotation_mode_of_a_simply_supported_timoshenko_span() {
    let s = Span {
        length: 50.0,
        dead_load: 5.0,
        youngs_modulus: 2.1e7,
        shear_modulus: 8.1e6,
        moment_of_inertia: 0.23809523809523808,
        area: 0.023809523809523808,
        shear_coefficient: 0.0016203703703703705,
    };
    let bridge = beam(Girder::Hinged, vec![s], 9.81);
    let j = s.dead_load * s.moment_of_inertia / (9.81 * s.area);
    let w0 = (s.shear_stiffness() / j).sqrt();
    let theory = Theory {
        shear_deformation: true,
        rotary_inertia: true,
        model: GirderModel::Exact,
    };
    let modes = engine_modes(&bridge, theory, 7);
    let hits: Vec<&Mode> = modes.iter().filter(|m| rel(m.omega, w0) < 1e-9).collect();
    assert_eq!(
        hits.len(),
        1,
        "{:?}",
        modes.iter().map(|m| m.omega).collect::<Vec<_>>()
    );
    let m = hits[0];
    let t0 = m.spans[0].slope(0.0);
    for q in 0..=10 {
        let xi = q as f64 / 10.0;
        // V = 0 and Theta uniform, relative to L |Theta| and |Theta|: rounding of the basis.
        assert!(m.spans[0].deflection(xi).abs() < 1e-8 * s.length * t0.abs());
        assert!((m.spans[0].slope(xi) - t0).abs() < 1e-8 * t0.abs());
    }
    for m in &modes {
        for (what, r) in residuals(&bridge, &theory, m) {
            assert!(
                r < 1e-8,
                "mode {} (omega {}): {what} residual {r:.3e}",
                m.order,
                m.omega
            );
        }
    }
}
