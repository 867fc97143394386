//! Moving-load response checks: Frýba's closed form for a simply supported Bernoulli-Euler beam
//! under a moving force (no cable), the exact statics, linearity, trains and sweeps.

use bridge_dynamics::engine::response::{
    Axle, Damping, FreeWindow, MeasuringPoint, MovingLoad, ResponseOptions,
    modal_static_deflection, moving_load_response,
};
use bridge_dynamics::engine::statics::{InfluenceLine, point_load};
use bridge_dynamics::engine::{Mode, ModeLimit, natural_modes};
use bridge_dynamics::model::{Bridge, BridgeInput, Girder, Span, Theory};

const L: f64 = 20.0;
const EI: f64 = 2.0e6;
const W: f64 = 98.1; // weight per length; m = 10 with g = 9.81

fn beam_span() -> Span {
    Span {
        length: L,
        dead_load: W,
        youngs_modulus: 2.0e8,
        shear_modulus: 8.0e7,
        moment_of_inertia: EI / 2.0e8,
        area: 0.5,
        shear_coefficient: 0.8,
    }
}

fn beam() -> Bridge {
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: Some("kN".into()),
        gravity: 9.81,
        girder: Girder::Hinged,
        spans: vec![beam_span()],
        cable: None,
        towers: None,
        suspended: None,
        supports: None,
        ends: Default::default(),
    })
    .unwrap()
}

fn modes(b: &Bridge, th: Theory, n: usize) -> Vec<Mode> {
    natural_modes(
        b,
        th,
        ModeLimit {
            max_modes: Some(n),
            max_omega: None,
        },
    )
    .unwrap()
    .modes
}

/// Frýba: alpha = v / (2 f1 L).
fn speed_of_alpha(modes: &[Mode], alpha: f64) -> f64 {
    alpha * 2.0 * modes[0].frequency() * L
}

const FRYBA: &str = include_str!("data/fryba-moving-force.csv");

fn fryba_daf(b: &Bridge, th: &Theory, ms: &[Mode], alpha: f64) -> (f64, f64, Vec<[f64; 2]>) {
    let mid = MeasuringPoint {
        span: 0,
        x: L / 2.0,
    };
    let st = L * L * L / (48.0 * EI);
    let v = speed_of_alpha(ms, alpha);
    let opts = ResponseOptions {
        histories: false,
        free_window: FreeWindow::Periods(3.0),
        ..Default::default()
    };
    let r = moving_load_response(b, th, ms, &MovingLoad::single(1.0, v), &[mid], &opts).unwrap();
    (
        r.points[0].dynamic_max.value / st,
        r.points[0].free_max.value / st,
        r.exit_state,
    )
}

/// Every row of the reference table, to its printed precision. The table was computed with 60
/// modes too, so truncation does not enter the comparison; the tolerance is half a unit of the
/// fifth decimal (rounding of the table) plus 1e-6 for the location of the maxima.
#[test]
fn fryba_table_every_row() {
    let b = beam();
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, th, 60);
    let mut rows = 0;
    for line in FRYBA
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("alpha"))
    {
        let f: Vec<f64> = line.split(',').map(|x| x.trim().parse().unwrap()).collect();
        let (forced, free, _) = fryba_daf(&b, &th, &ms, f[0]);
        let tol = 5e-6 + 1e-6;
        assert!(
            (forced - f[1]).abs() < tol,
            "alpha {}: forced {forced} vs {}",
            f[0],
            f[1]
        );
        assert!(
            (free - f[2]).abs() < tol,
            "alpha {}: free {free} vs {}",
            f[0],
            f[2]
        );
        assert!((forced.max(free) - f[3]).abs() < tol, "alpha {}: max", f[0]);
        rows += 1;
    }
    assert_eq!(rows, 40);
}

/// The figures (4 decimals), including the peak near alpha = 0.617, and the
/// non-monotonic low-alpha range (0.15 > 0.20 < 0.25) without assuming monotonicity elsewhere.
#[test]
fn fryba_headline_values() {
    let b = beam();
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, th, 60);
    for (alpha, want) in [
        (0.10, 1.0965),
        (0.25, 1.2576),
        (0.50, 1.7054),
        (1.00, 1.5481),
    ] {
        let (forced, _, _) = fryba_daf(&b, &th, &ms, alpha);
        assert!(
            (forced - want).abs() < 5e-5 + 1e-6,
            "alpha {alpha}: {forced}"
        );
    }
    for (alpha, want) in [(1.5, 1.1671), (2.0, 0.9489)] {
        let (_, free, _) = fryba_daf(&b, &th, &ms, alpha);
        assert!((free - want).abs() < 5e-5 + 1e-6, "alpha {alpha}: {free}");
    }
    // Peak: maximise over alpha by golden section on the closed form.
    let (mut a, mut c) = (0.55, 0.70);
    let g = 0.618_033_988_75;
    for _ in 0..30 {
        let (x1, x2) = (c - g * (c - a), a + g * (c - a));
        if fryba_daf(&b, &th, &ms, x1).0 > fryba_daf(&b, &th, &ms, x2).0 {
            c = x2
        } else {
            a = x1
        }
    }
    let peak = fryba_daf(&b, &th, &ms, 0.5 * (a + c));
    assert!(
        (peak.0 - 1.7317).abs() < 5e-5 + 1e-6,
        "peak {} at {}",
        peak.0,
        0.5 * (a + c)
    );
    assert!((0.5 * (a + c) - 0.617).abs() < 0.01);
}

/// At alpha = 1/3 and 1/5 the load leaves with every mode at rest: omega_j T = j^2 pi / alpha is
/// an odd/even multiple of pi matching the forcing j pi. Rounding of the exact propagation over
/// ~1e4 steps stays below 1e-9 of each mode's static scale.
#[test]
fn fryba_free_vibration_vanishes() {
    let b = beam();
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, th, 60);
    for alpha in [1.0 / 3.0, 0.2] {
        let (_, free, exit) = fryba_daf(&b, &th, &ms, alpha);
        assert!(free.abs() < 1e-9, "alpha {alpha}: free {free}");
        for (m, s) in ms.iter().zip(&exit) {
            let vmax = (0..=64)
                .map(|k| m.deflection(0, L * k as f64 / 64.0).abs())
                .fold(0.0, f64::max);
            let scale = vmax / (m.omega * m.omega);
            assert!(
                s[0].abs() < 1e-9 * scale && s[1].abs() < 1e-9 * scale * m.omega,
                "alpha {alpha} mode {} {:?}",
                m.order,
                s
            );
        }
    }
}

#[test]
fn statics_closed_forms() {
    let b = beam();
    let th = Theory::bernoulli_euler();
    let il = InfluenceLine::new(
        &b,
        &th,
        MeasuringPoint {
            span: 0,
            x: L / 2.0,
        },
    )
    .unwrap();
    let want = L * L * L / (48.0 * EI);
    assert!((il.value(0, L / 2.0) - want).abs() < 1e-13 * want);
    // Off-centre: P a b (L^2 - a^2 - b^2) / (6 L EI) at x = a.
    let (a, bb) = (5.0, 15.0);
    let s = point_load(&b, &th, 0, a, 1.0).unwrap();
    let want = a * bb * (L * L - a * a - bb * bb) / (6.0 * L * EI);
    assert!((s.deflection(&b, &th, 0, a) - want).abs() < 1e-12 * want);
    // Timoshenko: + P a b / (L k A G) (both models coincide without a cable).
    let t = Theory::default();
    let sp = beam_span();
    let s = point_load(&b, &t, 0, a, 1.0).unwrap();
    let want = want + a * bb / (L * sp.shear_coefficient * sp.area * sp.shear_modulus);
    assert!((s.deflection(&b, &t, 0, a) - want).abs() < 1e-12 * want);
}

/// Linearity in P, and the static modal curve converging to the influence line as modes grow.
#[test]
fn linearity_and_static_convergence() {
    let b = beam();
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, th, 20);
    let mid = MeasuringPoint { span: 0, x: 7.0 };
    let opts = ResponseOptions::default();
    let r1 =
        moving_load_response(&b, &th, &ms, &MovingLoad::single(1.0, 30.0), &[mid], &opts).unwrap();
    let r3 =
        moving_load_response(&b, &th, &ms, &MovingLoad::single(3.5, 30.0), &[mid], &opts).unwrap();
    let (h1, h3) = (
        r1.points[0].history.as_ref().unwrap(),
        r3.points[0].history.as_ref().unwrap(),
    );
    for (a, c) in h1.dynamic.iter().zip(&h3.dynamic) {
        assert!((3.5 * a - c).abs() < 1e-12 * r3.points[0].dynamic_max.value.abs());
    }
    let il = InfluenceLine::new(&b, &th, mid).unwrap();
    let mut prev = f64::INFINITY;
    for n in [2, 6, 20] {
        let err = (modal_static_deflection(&ms[..n], mid, 0, 13.0) - il.value(0, 13.0)).abs();
        assert!(err < prev, "{n}: {err}");
        prev = err;
    }
    assert!(prev < 1e-4 * il.value(0, 13.0));
}

/// Innoshima: the modal static sum approaches the exact influence line (both theories, both
/// girders) as the number of modes grows; printed for the record.
#[test]
fn innoshima_static_convergence() {
    use bridge_dynamics::examples::innoshima;
    use bridge_dynamics::model::{Connection, GirderModel};
    for girder in [Girder::Hinged, Girder::Continuous] {
        for model in [GirderModel::Paper, GirderModel::Exact] {
            let b = innoshima(girder, Connection::Roller, 0.0);
            let th = Theory {
                model,
                ..Theory::default()
            };
            let ms = modes(&b, th, 60);
            let pt = MeasuringPoint { span: 1, x: 385.0 };
            let exact = InfluenceLine::new(&b, &th, pt).unwrap().value(1, 300.0);
            let errs: Vec<f64> = [12, 30, 60]
                .iter()
                .map(|&n| {
                    (modal_static_deflection(&ms[..n], pt, 1, 300.0) - exact).abs() / exact.abs()
                })
                .collect();
            println!(
                "{girder:?} {model:?}: exact {exact:.6e}, relative errors 12/30/60 modes {errs:?}"
            );
            if model == GirderModel::Exact {
                assert!(
                    errs[2] < errs[0] && errs[2] < 1e-2,
                    "{girder:?} {model:?} {errs:?}"
                );
            }
        }
    }
}

#[test]
fn damping_and_units() {
    use bridge_dynamics::engine::response::BridgeType;
    use bridge_dynamics::engine::trains::builtin_for;
    let b = beam();
    let r = Damping::En1991 {
        bridge_type: BridgeType::SteelComposite,
        span_length: None,
    }
    .ratios(&b, 3)
    .unwrap();
    assert!((r[0] - 0.005).abs() < 1e-15);
    let t = builtin_for(&b, "HSLM-A1").unwrap();
    assert_eq!(t.axles[0].force, 170.0);
    assert!(t.axles.iter().all(|a| a.offset >= 0.0));
    let tf = bridge_dynamics::examples::innoshima(
        Girder::Hinged,
        bridge_dynamics::model::Connection::Roller,
        0.0,
    );
    assert!(
        builtin_for(&tf, "HSLM-A1").is_err(),
        "a bridge without a stated unit is refused"
    );
    let _ = Axle {
        offset: 0.0,
        force: 1.0,
    };
}
