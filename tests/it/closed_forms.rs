//! Closed-form checks of the engine's natural frequencies.
//!
//! Tolerance: the engine refines roots to 1e-14 relative and promises 1e-10; the closed forms
//! are evaluated in double precision (quadratic roots without cancellation, transcendental
//! roots bisected to the last bit), so roots must agree to 1e-9 relative.

use crate::support::fe::Section;
use crate::support::model::*;
use bridge_dynamics::engine::Symmetry;
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
use bridge_dynamics::model::{Bridge, Connection, Girder, Span, Theory};
use std::f64::consts::PI;

const ROOT_TOL: f64 = 1e-9;

/// Engine frequencies up to `omega_max` (rad/s), with their families.
fn spectrum(bridge: &Bridge, theory: Theory, omega_max: f64) -> Vec<(f64, Symmetry)> {
    natural_modes(
        bridge,
        theory,
        ModeLimit {
            max_modes: None,
            max_omega: Some(omega_max),
        },
    )
    .expect("engine solves")
    .modes
    .iter()
    .map(|m| (m.omega, m.symmetry))
    .collect()
}

fn assert_same(name: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{name}: {got:?} vs {want:?}");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            rel(*g, *w) < ROOT_TOL,
            "{name}: root {} engine {g} closed form {w} (rel {:.2e})",
            k + 1,
            rel(*g, *w)
        );
    }
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// The Innoshima main-span section on a short, thick span (second spectrum within reach).
fn thick_span(length: f64) -> Span {
    let mut s = innoshima(Girder::Hinged, Connection::Roller, 0.0).spans()[1];
    s.length = length;
    s
}

/// All four theory switches, in both models (which coincide without a cable).
fn all_theories() -> Vec<Theory> {
    let mut out = Vec::new();
    for shear in [false, true] {
        for rotary in [false, true] {
            out.push(exact(shear, rotary));
            out.push(paper(shear, rotary));
        }
    }
    out
}

/// Simply supported single Timoshenko span without cable: the classical two-spectrum formula
/// (`V = sin(n pi x / L)`, the 2x2 problem in `W = omega^2`:
/// `rho J W^2 - [rho (EI u + kAG) + J kAG u] W + EI kAG u^2 = 0`, `u = (n pi / L)^2`), both
/// branches, and the n = 0 mode of the second spectrum (`V = 0`, `Theta` uniform,
/// `omega^2 = kAG / J`); shear off: Rayleigh `W = EI u^2 / (rho + J u)`; rotary off: one branch.
#[test]
fn simply_supported_timoshenko_span_both_spectra() {
    let span = thick_span(60.0);
    let bridge = beam(Girder::Hinged, vec![span], 9.81);
    let omega_max = 600.0;
    for theory in all_theories() {
        let sec = Section::of(&bridge, 0, &theory);
        // n = 0 of the second spectrum: V = 0, Theta uniform (M = E I Theta' = 0 at the ends),
        // at omega^2 = kAG / J, whenever both effects are on.
        let mut want: Vec<f64> = [ss_exact(&sec, span.length, 0).1.sqrt()]
            .into_iter()
            .filter(|&w| w < omega_max)
            .collect();
        for n in 1..200 {
            let (lo, hi) = ss_exact(&sec, span.length, n);
            if lo.sqrt() < omega_max {
                want.push(lo.sqrt());
            }
            if hi.sqrt() < omega_max {
                want.push(hi.sqrt());
            }
        }
        let want = sorted(want);
        let got: Vec<f64> = spectrum(&bridge, theory, omega_max)
            .iter()
            .map(|m| m.0)
            .collect();
        let second = theory.shear_deformation && theory.rotary_inertia;
        if second {
            // The second spectrum starts above sqrt(kAG / J) = 53 rad/s and is in range.
            let cutoff = (span.shear_stiffness() / sec.j).sqrt();
            assert!(
                want.iter().filter(|&&w| w > cutoff).count() >= 3,
                "{want:?}"
            );
        }
        assert!(want.len() >= 5);
        assert_same(&format!("{theory:?}"), &got, &want);
    }
}

/// Bernoulli-Euler limit: `omega_n = (n pi / L)^2 sqrt(E I g / w)`, also over a hinged-span
/// girder of three different spans (each simply supported: the union of their spectra).
#[test]
fn bernoulli_euler_simply_supported_spans() {
    let spans = vec![
        span(120.0, 12.0, 4e7, 30.0, 2e5),
        span(345.0, 18.0, 9e7, 45.0, 4e5),
        span(80.0, 9.0, 2e7, 20.0, 1e5),
    ];
    for theory in [exact(false, false), paper(false, false)] {
        for (k, s) in spans.iter().enumerate() {
            let one = beam(Girder::Hinged, vec![*s], 9.81);
            let want: Vec<f64> = (1..=12)
                .map(|n| {
                    (n as f64 * PI / s.length).powi(2)
                        * (s.bending_stiffness() * 9.81 / s.dead_load).sqrt()
                })
                .collect();
            let got: Vec<f64> = natural_modes(
                &one,
                theory,
                ModeLimit {
                    max_modes: Some(12),
                    max_omega: None,
                },
            )
            .unwrap()
            .modes
            .iter()
            .map(|m| m.omega)
            .collect();
            assert_same(&format!("span {k}"), &got, &want);
        }
        let all = beam(Girder::Hinged, spans.clone(), 9.81);
        let omega_max = 30.0;
        let mut want = Vec::new();
        for s in &spans {
            for n in 1.. {
                let w = (n as f64 * PI / s.length).powi(2)
                    * (s.bending_stiffness() * 9.81 / s.dead_load).sqrt();
                if w >= omega_max {
                    break;
                }
                want.push(w);
            }
        }
        let got: Vec<f64> = spectrum(&all, theory, omega_max)
            .iter()
            .map(|m| m.0)
            .collect();
        assert_same("three hinged spans", &got, &sorted(want));
    }
}

/// Axial tension without cable coupling: in a symmetric hinged-span bridge the antisymmetric
/// modes have no cable force with roller saddles, so every span vibrates simply supported under
/// the tension `H_w`: the antisymmetric family is exactly the union of the main span's even-n
/// and the side spans' frequencies of a tensioned simply supported beam. With hinged saddles
/// the main-span even-n modes (no cable force anywhere) still belong to it, and the side-span
/// even-n modes (`int eta dx = 0`) are exactly double: once in each family.
///
/// Bernoulli-Euler: `omega_n^2 = (g / w) ((n pi / L)^4 E I + (n pi / L)^2 H)`; Timoshenko,
/// exact model: the tensioned 2x2 problem (`ss_exact`); paper model: Eq. (16) with
/// `lambda^2 = -(n pi)^2` (`ss_paper`).
#[test]
fn tensioned_beam_modes_of_a_symmetric_hinged_span_bridge() {
    let omega_max = 30.0;
    for (cname, connection, axial) in [
        ("roller", Connection::Roller, 0.0),
        ("hinged N=0", Connection::Hinged, 0.0),
        ("hinged N!=0", Connection::Hinged, INNOSHIMA_TOWER_FORCE),
    ] {
        let bridge = innoshima(Girder::Hinged, connection, axial);
        let hw = bridge.cable_tension();
        for theory in [
            exact(false, false),
            exact(true, true),
            paper(true, true),
            exact(true, false),
            paper(false, true),
        ] {
            let name = format!("{cname}, {theory:?}");
            let ss = |i: usize, n: usize| -> f64 {
                let s = &bridge.spans()[i];
                if !theory.shear_deformation && !theory.rotary_inertia {
                    let k = n as f64 * PI / s.length;
                    (9.81 / s.dead_load * (k.powi(4) * s.bending_stiffness() + k * k * hw)).sqrt()
                } else {
                    match theory.model {
                        bridge_dynamics::model::GirderModel::Exact => {
                            ss_exact(&Section::of(&bridge, i, &theory), s.length, n)
                                .0
                                .sqrt()
                        }
                        bridge_dynamics::model::GirderModel::Paper => {
                            ss_paper(s, 9.81, hw, &theory, n).0.sqrt()
                        }
                    }
                }
            };
            let freq = |i: usize, even_only: bool| -> Vec<f64> {
                (1..200)
                    .filter(|n| !even_only || n % 2 == 0)
                    .map(|n| ss(i, n))
                    .take_while(|&w| w < omega_max)
                    .collect()
            };
            let modes = spectrum(&bridge, theory, omega_max);
            let anti: Vec<f64> = modes
                .iter()
                .filter(|m| m.1 == Symmetry::Antisymmetric)
                .map(|m| m.0)
                .collect();
            let sym: Vec<f64> = modes
                .iter()
                .filter(|m| m.1 == Symmetry::Symmetric)
                .map(|m| m.0)
                .collect();
            let main_even = freq(1, true);
            let side_even = freq(0, true);
            assert!(main_even.len() >= 5 && side_even.len() >= 2, "{name}");
            if connection == Connection::Roller {
                let mut want = main_even.clone();
                want.extend(freq(0, false));
                assert_same(
                    &format!("{name}: antisymmetric family"),
                    &anti,
                    &sorted(want),
                );
            }
            let contains =
                |family: &[f64], w: f64| family.iter().filter(|&&g| rel(g, w) < ROOT_TOL).count();
            for &w in &main_even {
                assert_eq!(
                    contains(&anti, w),
                    1,
                    "{name}: main-span even mode {w} in {anti:?}"
                );
                assert_eq!(
                    contains(&sym, w),
                    0,
                    "{name}: main-span even mode {w} is antisymmetric"
                );
            }
            for &w in &side_even {
                assert_eq!(
                    contains(&anti, w),
                    1,
                    "{name}: side-span even mode {w} in {anti:?}"
                );
                assert_eq!(
                    contains(&sym, w),
                    1,
                    "{name}: side-span even mode {w} in {sym:?}"
                );
            }
        }
    }
}

/// Single-span suspension bridge, Bernoulli-Euler, roller, in the Irvine-Caughey / Luco-Turmo
/// form: `mu^2 V'''' - V'' - Omega^2 V = -lambda^2 int_0^1 V`, `V = V'' = 0` at both ends, with
/// `mu^2 = E I / (H_w L^2)`, `lambda^2 = (w L / H_w)^2 L E_c A_c / (H_w L_c)`,
/// `Omega = omega L sqrt(w / (g H_w))`.
///
/// Antisymmetric: `Omega = 2 n pi sqrt(1 + mu^2 (2 n pi)^2)`. Symmetric: with
/// `V = A cosh(alpha t) + B cos(beta t) + lambda^2 I / Omega^2`, `t = xi - 1/2`,
/// `alpha^2, -beta^2 = (1 +- sqrt(1 + 4 mu^2 Omega^2)) / (2 mu^2)`, the boundary conditions and
/// the definition of `I` give
/// `cos(b/2) (a^2+b^2)/a^2 (Omega^2/lambda^2 - 1) + 2 b^2 cos(b/2) tanh(a/2) / a^3 + 2 sin(b/2) / b = 0`.
#[test]
fn single_span_suspension_bridge_irvine_caughey() {
    let (mu, lam) = (0.05f64, 2.0 * PI);
    let (hw, l, w, g) = (1.0e4, 500.0, 10.0, 9.81);
    let ei = mu * mu * hw * l * l;
    let lc = 550.0;
    // lambda^2 = (w L / H_w)^2 L E_c A_c / (H_w L_c)
    let eca = lam * lam * hw * lc / ((w * l / hw).powi(2) * l);
    let s = span(l, w, ei, 25.0, 4.0e5);
    let bridge = suspension(
        Girder::Hinged,
        vec![s],
        hw,
        eca,
        Connection::Roller,
        Some(vec![lc]),
        None,
    );
    let scale = l * (w / (g * hw)).sqrt();
    // Check the realised parameters.
    let c = bridge.cable().unwrap();
    let lam2 = (w * l / hw).powi(2) * l * c.youngs_modulus * c.area
        / (hw * c.segments[0].unwrap().virtual_length);
    assert!(
        rel(lam2, lam * lam) < 1e-14 && rel(s.bending_stiffness() / (hw * l * l), mu * mu) < 1e-14
    );

    let symmetric = |om: f64| -> f64 {
        let root = (1.0 + 4.0 * mu * mu * om * om).sqrt();
        let a = ((1.0 + root) / (2.0 * mu * mu)).sqrt();
        let b = ((root - 1.0) / (2.0 * mu * mu)).sqrt();
        (b / 2.0).cos() * (a * a + b * b) / (a * a) * (om * om / (lam * lam) - 1.0)
            + 2.0 * b * b * (b / 2.0).cos() * (a / 2.0).tanh() / a.powi(3)
            + 2.0 * (b / 2.0).sin() / b
    };
    let mut sym = Vec::new();
    let step = 1e-3;
    let mut x = step;
    while sym.len() < 3 {
        if symmetric(x) * symmetric(x + step) < 0.0 {
            sym.push(bisect(symmetric, x, x + step));
        }
        x += step;
    }
    let anti: Vec<f64> = (1..=2)
        .map(|n| {
            let k = 2.0 * n as f64 * PI;
            k * (1.0 + mu * mu * k * k).sqrt()
        })
        .collect();
    // The published values (5 decimals): half a unit of the last digit.
    for (mine, printed) in sym.iter().zip([6.35592, 10.66102, 20.00882]) {
        assert!(
            (mine - printed).abs() < 5e-6,
            "symmetric {mine} vs {printed}"
        );
    }
    for (mine, printed) in anti.iter().zip([6.58595, 14.84101]) {
        assert!(
            (mine - printed).abs() < 5e-6,
            "antisymmetric {mine} vs {printed}"
        );
    }
    for theory in [exact(false, false), paper(false, false)] {
        let modes = natural_modes(
            &bridge,
            theory,
            ModeLimit {
                max_modes: None,
                max_omega: Some(20.5 / scale),
            },
        )
        .unwrap()
        .modes;
        let got: Vec<f64> = modes.iter().map(|m| m.omega * scale).collect();
        let mut want = sym.clone();
        want.extend(&anti);
        assert_same("Irvine-Caughey", &got, &sorted(want));
        // Each mode has the symmetry of its closed form (the span is mirror symmetric).
        for m in &modes {
            let om = m.omega * scale;
            let is_sym = sym.iter().any(|&s| rel(s, om) < ROOT_TOL);
            let (a, b) = (m.spans[0].deflection(0.3), m.spans[0].deflection(0.7));
            let amp = (0..=20)
                .map(|k| m.spans[0].deflection(k as f64 / 20.0).abs())
                .fold(0.0, f64::max);
            let defect = if is_sym { a - b } else { a + b };
            assert!(
                defect.abs() < 1e-8 * amp,
                "Omega {om}: V(0.3) = {a}, V(0.7) = {b}"
            );
            // Antisymmetric modes carry no cable force.
            if !is_sym {
                assert!(m.cable_force[0].abs() * 9.81 / (m.omega * m.omega * hw) < 1e-8 * amp);
            }
        }
    }
}

/// Two equal continuous Bernoulli-Euler spans without cable: the antisymmetric modes are those
/// of a simply supported span, the symmetric ones those of a clamped-hinged span
/// (`tan(beta L) = tanh(beta L)`); the first is the simply supported one, the second the
/// clamped-hinged one. With shear and rotary inertia the antisymmetric modes are still the
/// simply supported Timoshenko span's (both spectra).
#[test]
fn two_equal_continuous_spans() {
    let s = span(150.0, 15.0, 6e7, 35.0, 3e5);
    let bridge = beam(Girder::Continuous, vec![s, s], 9.81);
    let c = (s.bending_stiffness() * 9.81 / s.dead_load).sqrt();
    let ss: Vec<f64> = (1..=6)
        .map(|n| (n as f64 * PI / s.length).powi(2) * c)
        .collect();
    let ch: Vec<f64> = (1..=6)
        .map(|n| {
            let f = |x: f64| x.sin() - x.cos() * x.tanh();
            let x = bisect(f, n as f64 * PI + 1e-3, n as f64 * PI + PI / 2.0 - 1e-3);
            (x / s.length).powi(2) * c
        })
        .collect();
    assert!(
        rel(
            ch[0] / c * s.length * s.length,
            3.926602312047919f64.powi(2)
        ) < 1e-12
    );
    for theory in [exact(false, false), paper(false, false)] {
        let modes = spectrum(&bridge, theory, ch[5] * 1.0001);
        let anti: Vec<f64> = modes
            .iter()
            .filter(|m| m.1 == Symmetry::Antisymmetric)
            .map(|m| m.0)
            .collect();
        let sym: Vec<f64> = modes
            .iter()
            .filter(|m| m.1 == Symmetry::Symmetric)
            .map(|m| m.0)
            .collect();
        assert_same("antisymmetric = simply supported", &anti, &ss);
        assert_same("symmetric = clamped-hinged", &sym, &ch);
        assert!(rel(modes[0].0, ss[0]) < ROOT_TOL && rel(modes[1].0, ch[0]) < ROOT_TOL);
    }
    // Timoshenko: antisymmetric family = simply supported Timoshenko span, both spectra.
    let thick = thick_span(60.0);
    let bridge = beam(Girder::Continuous, vec![thick, thick], 9.81);
    for theory in all_theories() {
        let sec = Section::of(&bridge, 0, &theory);
        let omega_max = 200.0;
        // Including n = 0 (V = 0, one uniform Theta over both spans: antisymmetric).
        let mut want: Vec<f64> = [ss_exact(&sec, thick.length, 0).1.sqrt()]
            .into_iter()
            .filter(|&w| w < omega_max)
            .collect();
        for n in 1..200 {
            let (lo, hi) = ss_exact(&sec, thick.length, n);
            want.extend(
                [lo.sqrt(), hi.sqrt()]
                    .into_iter()
                    .filter(|&w| w < omega_max),
            );
        }
        let anti: Vec<f64> = spectrum(&bridge, theory, omega_max)
            .iter()
            .filter(|m| m.1 == Symmetry::Antisymmetric)
            .map(|m| m.0)
            .collect();
        assert_same(
            &format!("two thick spans, {theory:?}"),
            &anti,
            &sorted(want),
        );
    }
}
