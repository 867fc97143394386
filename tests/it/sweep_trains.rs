//! Sweeps, trains and envelopes, accelerations, bending moments and damping of the moving-load
//! engine, on a simply supported Bernoulli-Euler beam (no cable) whose modes are known in closed
//! form: `V_n = sqrt(2 / (m L)) sin(n pi x / L)`, `omega_n = (n pi / L)^2 sqrt(EI / m)`.

use bridge_dynamics::engine::response::{
    Axle, Damping, FreeWindow, MeasuringPoint, MovingLoad, Response, ResponseError,
    ResponseOptions, moving_load_response,
};
use bridge_dynamics::engine::sweep::{SpeedGrid, sweep};
use bridge_dynamics::engine::trains::{
    Critical, Distribution, Train, builtin_for, builtin_kn, envelope,
};
use bridge_dynamics::engine::{Mode, ModeLimit, natural_modes};
use bridge_dynamics::model::{Bridge, BridgeInput, Girder, Span, Theory};
use std::f64::consts::PI;

const L: f64 = 20.0;
const EI: f64 = 2.0e6;
const W: f64 = 98.1; // weight per length; mass 10 per length with g = 9.81

fn beam(force_unit: Option<&str>) -> Bridge {
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: force_unit.map(str::to_string),
        gravity: 9.81,
        girder: Girder::Hinged,
        spans: vec![Span {
            length: L,
            dead_load: W,
            youngs_modulus: 2.0e8,
            shear_modulus: 8.0e7,
            moment_of_inertia: EI / 2.0e8,
            area: 0.5,
            shear_coefficient: 0.8,
        }],
        cable: None,
        towers: None,
        suspended: None,
        supports: None,
        ends: Default::default(),
    })
    .unwrap()
}

fn modes(b: &Bridge, n: usize) -> Vec<Mode> {
    natural_modes(
        b,
        Theory::bernoulli_euler(),
        ModeLimit {
            max_modes: Some(n),
            max_omega: None,
        },
    )
    .unwrap()
    .modes
}

const MID: MeasuringPoint = MeasuringPoint {
    span: 0,
    x: L / 2.0,
};

/// The delta-alpha curve of a sweep is, point by point, the single-speed amplification at the
/// speed of that alpha (the same closed form, so to rounding: 1e-9 percent), with
/// `alpha = pi v / (L omega_1)` for a simply supported span and `delta = 0` at `alpha = 0`.
/// `delta` is Eq. (33) with the modal static maximum: `100 (dynamic_max / static_max - 1)`.
#[test]
fn sweep_matches_single_speed_calls() {
    let b = beam(None);
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, 12);
    let opts = ResponseOptions {
        histories: false,
        ..Default::default()
    };
    let grid = SpeedGrid::Alpha {
        from: 0.0,
        to: 0.4,
        step: 0.05,
        span: 0,
    };
    let load = MovingLoad::single(1.0, 1.0);
    let s = sweep(&b, &th, &ms, &grid, &load, &[MID], &opts).unwrap();
    assert_eq!(s.alpha.len(), 9);
    // mu = pi for the simply supported span (to the accuracy of omega_1 and the wave numbers).
    let want = PI / (L * ms[0].omega);
    assert!(
        (s.alpha_per_speed - want).abs() < 1e-10 * want,
        "{} vs {want}",
        s.alpha_per_speed
    );
    let p = &s.points[0];
    assert_eq!(s.speed[0], 0.0);
    assert_eq!(p.amplification[0], 0.0, "alpha = 0 is the static case");
    for k in 1..s.alpha.len() {
        let v = s.speed[k];
        assert!((s.alpha[k] - v * want).abs() < 1e-10 * s.alpha[k]);
        let r =
            moving_load_response(&b, &th, &ms, &MovingLoad::single(1.0, v), &[MID], &opts).unwrap();
        let pr = &r.points[0];
        assert!(
            (p.amplification[k] - pr.amplification).abs() < 1e-9,
            "alpha {}: sweep {} vs single {}",
            s.alpha[k],
            p.amplification[k],
            pr.amplification
        );
        let delta = 100.0 * (pr.dynamic_max.value / pr.static_max.value - 1.0);
        assert!((delta - pr.amplification).abs() < 1e-9);
        assert!((p.static_max - pr.static_max.value).abs() < 1e-14 * p.static_max);
        assert!((p.dynamic_max[k] - pr.dynamic_max.value).abs() < 1e-12 * p.static_max);
    }
    // The modal static maximum with 12 modes is the exact P L^3 / (48 EI) to the truncation
    // (tail sum_{odd n > 12} n^-4 / sum_odd n^-4 < 2e-4).
    let exact = L * L * L / (48.0 * EI);
    assert!((p.static_max - exact).abs() < 2e-4 * exact);
    assert!((p.static_exact_max - exact).abs() < 1e-12 * exact);
}

/// A 2-axle train is the superposition of its axles' single-force responses, the second delayed
/// by spacing / v. Spacing = L and matching sample steps make the sample times coincide, so the
/// histories compare sample by sample, to rounding (1e-9 of the peak).
#[test]
fn two_axle_train_is_superposition() {
    let b = beam(None);
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, 20);
    let v = 30.0;
    let (p1, p2) = (1.0, 0.6);
    let k = 200; // steps per span crossing
    let pt = MeasuringPoint { span: 0, x: 7.0 };
    // Single force: forced [0, L/v] in k steps, then a free window of 2 L / v in 2k steps.
    let single_opts = ResponseOptions {
        samples: k + 1,
        free_samples: 2 * k + 1,
        free_window: FreeWindow::Seconds(2.0 * L / v),
        ..Default::default()
    };
    let u = moving_load_response(
        &b,
        &th,
        &ms,
        &MovingLoad::single(1.0, v),
        &[pt],
        &single_opts,
    )
    .unwrap();
    let uh = &u.points[0].history.as_ref().unwrap().dynamic;
    // Train: forced [0, 2 L / v] in 2k steps, free window L / v in k steps.
    let train = MovingLoad {
        patch: None,
        axles: vec![
            Axle {
                offset: 0.0,
                force: p1,
            },
            Axle {
                offset: L,
                force: p2,
            },
        ],
        speed: v,
    };
    let train_opts = ResponseOptions {
        samples: 2 * k + 1,
        free_samples: k + 1,
        free_window: FreeWindow::Seconds(L / v),
        ..Default::default()
    };
    let r = moving_load_response(&b, &th, &ms, &train, &[pt], &train_opts).unwrap();
    let th_ = &r.points[0].history.as_ref().unwrap().dynamic;
    assert_eq!(uh.len(), 3 * k + 1);
    assert_eq!(th_.len(), 3 * k + 1);
    for j in 0..=3 * k {
        assert!((r.time[j] - u.time[j]).abs() < 1e-12 * r.time[3 * k]);
    }
    let peak = th_.iter().fold(0.0f64, |a, y| a.max(y.abs()));
    for j in 0..=3 * k {
        let want = p1 * uh[j] + if j >= k { p2 * uh[j - k] } else { 0.0 };
        assert!(
            (th_[j] - want).abs() < 1e-9 * peak,
            "sample {j}: {} vs {want}",
            th_[j]
        );
    }
}

/// HSLM-A1 as parsed from the built-in copy equals the project's reference csv (parsed here
/// independently): axle count, positions, loads and total length.
#[test]
fn hslm_a1_parsed() {
    let csv = include_str!("data/hslm-a.csv");
    let rows: Vec<(f64, f64)> = csv
        .lines()
        .filter(|l| l.starts_with("HSLM-A1,"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[2].parse().unwrap(), f[3].parse().unwrap())
        })
        .collect();
    let t = builtin_kn("HSLM-A1").unwrap();
    assert_eq!(t.axles.len(), rows.len());
    assert_eq!(t.axles.len(), 50);
    for (a, (x, p)) in t.axles.iter().zip(&rows) {
        assert_eq!((a.offset, a.force), (*x, *p));
    }
    let length = t.axles.iter().map(|a| a.offset).fold(0.0, f64::max);
    assert_eq!(length, rows.last().unwrap().0);
    assert!((length - 397.525).abs() < 1e-9);
    assert!(t.axles.iter().all(|a| a.force == 170.0));
    // Units: kN into a bridge in kN unchanged, into tonne-force divided by 9.80665; a bridge
    // without a stated force unit is refused.
    let kn = builtin_for(&beam(Some("kN")), "HSLM-A1").unwrap();
    assert_eq!(kn.axles[0].force, 170.0);
    let tf = builtin_for(&beam(Some("tf")), "HSLM-A1").unwrap();
    assert!((tf.axles[0].force - 170.0 / 9.80665).abs() < 1e-12);
    assert!(matches!(
        builtin_for(&beam(None), "HSLM-A1"),
        Err(ResponseError::Units(_))
    ));
}

/// The envelope's critical train and speed are the arg-max of its own table over trains x
/// speeds, and its maxima equal single-speed calls of the critical train.
#[test]
fn envelope_critical_speed_is_the_grid_argmax() {
    let b = beam(Some("kN"));
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, 6);
    let trains: Vec<Train> = ["HSLM-A1", "HSLM-A4"]
        .iter()
        .map(|n| builtin_for(&b, n).unwrap())
        .collect();
    let speeds: Vec<f64> = (0..12).map(|k| 40.0 + 6.0 * k as f64).collect();
    let opts = ResponseOptions {
        histories: false,
        accelerations: true,
        free_window: FreeWindow::Periods(0.0),
        ..Default::default()
    };
    let env = envelope(&b, &th, &ms, &trains, &speeds, &[MID], &opts).unwrap();
    let ep = &env.points[0];
    let mut best = (f64::NEG_INFINITY, 0, 0);
    let mut best_acc = (f64::NEG_INFINITY, 0, 0);
    for t in 0..trains.len() {
        for k in 0..speeds.len() {
            if env.deflection[t][k][0] > best.0 {
                best = (env.deflection[t][k][0], t, k);
            }
            if env.acceleration[t][k][0] > best_acc.0 {
                best_acc = (env.acceleration[t][k][0], t, k);
            }
        }
    }
    assert_eq!(ep.max_deflection, best.0);
    assert_eq!(ep.deflection_train, trains[best.1].name);
    assert_eq!(ep.deflection_speed, speeds[best.2]);
    assert_eq!(ep.max_acceleration, best_acc.0);
    assert_eq!(ep.acceleration_speed, speeds[best_acc.2]);
    let load = MovingLoad {
        patch: None,
        axles: trains[best.1].axles.clone(),
        speed: speeds[best.2],
    };
    let r = moving_load_response(&b, &th, &ms, &load, &[MID], &opts).unwrap();
    let pr = &r.points[0];
    assert!((pr.dynamic_max.value.max(pr.free_max.value) - best.0).abs() < 1e-12 * best.0);
    assert!(ep.max_deflection > 0.0 && ep.max_acceleration > 0.0);
    // Built-in trains on a bridge without a stated unit are refused before anything runs.
    assert!(matches!(
        builtin_for(&beam(None), "HSLM-A4"),
        Err(ResponseError::Units(_))
    ));
}

/// The refined critical speeds lie between the grid neighbours of the grid's arg-max, are never
/// below the grid's values, and agree with an independent fine scan of the bracket (201 single
/// speeds): the refined value is at least the scan's best less a hair, and its speed is within a
/// few scan steps of the scan's arg-max. The resonance peak of an HSLM train on a 20 m span is
/// much narrower than a 6 m/s grid, so the grid alone misses it by far.
#[test]
fn envelope_refines_the_critical_speed_between_grid_speeds() {
    let b = beam(Some("kN"));
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, 6);
    let trains: Vec<Train> = ["HSLM-A1", "HSLM-A4"]
        .iter()
        .map(|n| builtin_for(&b, n).unwrap())
        .collect();
    let speeds: Vec<f64> = (0..12).map(|k| 40.0 + 6.0 * k as f64).collect();
    let opts = ResponseOptions {
        histories: false,
        accelerations: true,
        free_window: FreeWindow::Periods(0.0),
        ..Default::default()
    };
    let env = envelope(&b, &th, &ms, &trains, &speeds, &[MID], &opts).unwrap();
    let ep = &env.points[0];
    for (crit, grid_value, grid_train) in [
        (
            &ep.critical_deflection,
            ep.max_deflection,
            &ep.deflection_train,
        ),
        (
            &ep.critical_acceleration,
            ep.max_acceleration,
            &ep.acceleration_train,
        ),
        (
            &ep.critical_amplification,
            ep.max_amplification,
            &ep.amplification_train,
        ),
    ] {
        // The best of the grid's candidates: the grid's arg-max or another train's peak that
        // rises higher between two grid speeds.
        let _ = grid_train;
        assert!(
            crit.value >= grid_value,
            "{} < grid {}",
            crit.value,
            grid_value
        );
        let (lo, hi) = crit.bracket;
        assert!(lo <= crit.speed && crit.speed <= hi);
        assert!(crit.evaluations > 0 && crit.evaluations < 200);
        // The criterion `crit` stands for, read off a single-speed response.
        let value_of = |crit: &Critical, r: &Response| {
            let pr = &r.points[0];
            if std::ptr::eq(crit, &ep.critical_deflection) {
                pr.dynamic_max.value.max(pr.free_max.value)
            } else if std::ptr::eq(crit, &ep.critical_acceleration) {
                pr.acceleration.unwrap().peak
            } else {
                pr.amplification
            }
        };
        // The independent check: a fine scan of the bracket with the same train.
        let train = trains.iter().find(|t| t.name == crit.train).unwrap();
        let n = 200;
        let step = (hi - lo) / n as f64;
        let mut scan = (0.0, f64::NEG_INFINITY);
        for j in 0..=n {
            let v = lo + step * j as f64;
            let load = MovingLoad {
                patch: None,
                axles: train.axles.clone(),
                speed: v,
            };
            let r = moving_load_response(&b, &th, &ms, &load, &[MID], &opts).unwrap();
            let val = value_of(crit, &r);
            if val > scan.1 {
                scan = (v, val);
            }
        }
        assert!(
            crit.value >= scan.1 - 1e-9 * scan.1.abs(),
            "refined {} below the scan's {} (at {} vs {})",
            crit.value,
            scan.1,
            crit.speed,
            scan.0
        );
        assert!(
            (crit.speed - scan.0).abs() <= 2.0 * step,
            "refined speed {} vs the scan's {} (step {step})",
            crit.speed,
            scan.0
        );
        // And the refined value is what a single call at the refined speed gives.
        let load = MovingLoad {
            patch: None,
            axles: train.axles.clone(),
            speed: crit.speed,
        };
        let r = moving_load_response(&b, &th, &ms, &load, &[MID], &opts).unwrap();
        let again = value_of(crit, &r);
        assert!((again - crit.value).abs() <= 1e-12 * crit.value.abs().max(1e-300));
    }
    eprintln!(
        "deflection: grid {} at {} -> refined {} at {}",
        ep.max_deflection,
        ep.deflection_speed,
        ep.critical_deflection.value,
        ep.critical_deflection.speed
    );
    eprintln!(
        "acceleration: grid {} at {} -> refined {} at {}",
        ep.max_acceleration,
        ep.acceleration_speed,
        ep.critical_acceleration.value,
        ep.critical_acceleration.speed
    );
}

/// The acceleration history is the second time derivative of the deflection history: central
/// differences of the deflection agree to their truncation error `h^2 |eta''''| / 12`. With 4
/// modes (omega_4 = 16 omega_1) and 8000 steps over the crossing at Frýba's alpha = 0.2,
/// `omega_4 h = 0.031`, so the error is below `(omega_4 h)^2 / 12 = 8e-5` of the fastest mode's
/// acceleration; asserted at 1e-3 of the peak, away from the entry and the exit (where the
/// acceleration has a kink). The reported extrema are those of the closed form, at least the
/// largest sample and above it by no more than the sampling could hide.
#[test]
fn acceleration_is_second_derivative_of_deflection() {
    let b = beam(None);
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, 4);
    let v = 0.2 * 2.0 * ms[0].frequency() * L;
    let n = 8000;
    let opts = ResponseOptions {
        samples: n + 1,
        accelerations: true,
        free_window: FreeWindow::Periods(0.0),
        ..Default::default()
    };
    let r = moving_load_response(&b, &th, &ms, &MovingLoad::single(1.0, v), &[MID], &opts).unwrap();
    let h = r.forced_duration / n as f64;
    let hist = r.points[0].history.as_ref().unwrap();
    let (y, a) = (&hist.dynamic, hist.acceleration.as_ref().unwrap());
    let peak = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut worst: f64 = 0.0;
    for j in 20..n - 20 {
        let fd = (y[j + 1] - 2.0 * y[j] + y[j - 1]) / (h * h);
        worst = worst.max((fd - a[j]).abs());
    }
    assert!(worst < 1e-3 * peak, "{worst} vs peak {peak}");
    let ae = r.points[0].acceleration.unwrap();
    let smax = a.iter().fold(f64::NEG_INFINITY, |m, &x| m.max(x));
    let smin = a.iter().fold(f64::INFINITY, |m, &x| m.min(x));
    assert!(ae.max.value >= smax - 1e-12 * peak && ae.max.value < smax + 1e-3 * peak);
    assert!(ae.min.value <= smin + 1e-12 * peak && ae.min.value > smin - 1e-3 * peak);
    assert_eq!(ae.peak, ae.max.value.abs().max(ae.min.value.abs()));
}

/// The static modal moment at mid-span under the load at mid-span is `+P L / 4` (sagging
/// positive, `M = -E I Theta'`) up to the modal truncation: with `M_n V_n / omega_n^2 =
/// (2 L / pi^2) / n^2` for odd n, the relative error with N modes is exactly
/// `1 - (8 / pi^2) sum_{odd n <= N} n^-2 ~ 4 / (pi^2 N)` (1/n^2: slower than the deflection's
/// 1/n^4). Asserted to 1e-6 of that tail formula, and the deflection's truncation error is
/// checked to be far smaller.
#[test]
fn static_moment_converges_to_pl_over_4() {
    let b = beam(None);
    let th = Theory::bernoulli_euler();
    let all = modes(&b, 40);
    // Even samples: the load is at mid-span at the middle sample.
    let opts = ResponseOptions {
        samples: 401,
        moments: true,
        histories: false,
        ..Default::default()
    };
    let mut prev = f64::INFINITY;
    for n in [5usize, 10, 20, 40] {
        let ms = &all[..n];
        let r = moving_load_response(&b, &th, ms, &MovingLoad::single(1.0, 0.5), &[MID], &opts)
            .unwrap();
        let m = r.points[0].moment.unwrap().static_extreme;
        let tail = 1.0
            - 8.0 / (PI * PI)
                * (1..=n)
                    .step_by(2)
                    .map(|k| 1.0 / (k * k) as f64)
                    .sum::<f64>();
        let rel = (m - L / 4.0) / (L / 4.0);
        assert!(m > 0.0, "a sagging moment is positive");
        assert!(
            (rel.abs() - tail).abs() < 1e-6,
            "{n} modes: relative error {rel:e} vs tail {tail:e}"
        );
        assert!(rel.abs() < prev);
        prev = rel.abs();
        let st = r.points[0].static_max.value;
        let exact = L * L * L / (48.0 * EI);
        assert!(
            ((st - exact) / exact).abs() < 0.1 * tail,
            "{n} modes: deflection"
        );
    }
    assert!(prev < 0.011);
}

/// With zeta > 0 the free vibration of a mode decays as exp(-zeta omega t): over one damped
/// period `T_d = 2 pi / (omega sqrt(1 - zeta^2))` every free sample shrinks by exactly
/// `exp(-zeta omega T_d)` (one mode, so the free motion is a single damped sinusoid; closed
/// form, so to rounding: 1e-10).
#[test]
fn damped_free_vibration_decays() {
    let b = beam(None);
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, 1);
    let zeta: f64 = 0.04;
    let w = ms[0].omega;
    let td = 2.0 * PI / (w * (1.0 - zeta * zeta).sqrt());
    let per = 100;
    let opts = ResponseOptions {
        damping: Damping::Ratio(zeta),
        free_window: FreeWindow::Seconds(4.0 * td),
        free_samples: 4 * per + 1,
        ..Default::default()
    };
    let v = 0.7 * 2.0 * ms[0].frequency() * L;
    let r = moving_load_response(&b, &th, &ms, &MovingLoad::single(1.0, v), &[MID], &opts).unwrap();
    let y = &r.points[0].history.as_ref().unwrap().dynamic;
    let f0 = r.forced_samples - 1;
    let decay = (-zeta * w * td).exp();
    let amp = y[f0..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(amp > 0.0);
    for j in 0..3 * per {
        let (a, c) = (y[f0 + j], y[f0 + j + per]);
        assert!(
            (c - decay * a).abs() < 1e-10 * amp,
            "sample {j}: {c} vs {}",
            decay * a
        );
    }
    // The free maximum decays too: over the window it is at most the first period's.
    assert!(r.points[0].free_max.value <= amp * (1.0 + 1e-12));
}

/// A train on a multi-span suspension bridge is the superposition of its axles' single-force
/// responses, each delayed by its offset / v, with damping, in the paper's and the exact model:
/// deflections, accelerations and moments at several points, sample by sample, to 1e-9 of each
/// history's peak. The offsets are whole numbers of the single force's sample step (so the
/// sample times coincide) but not of the spans: axles cross supports inside steps.
#[test]
fn train_on_suspension_bridge_is_superposition_of_delayed_forces() {
    use bridge_dynamics::examples::innoshima;
    use bridge_dynamics::model::{Connection, GirderModel};
    for model in [GirderModel::Paper, GirderModel::Exact] {
        let b = innoshima(Girder::Hinged, Connection::Hinged, 10455.6);
        let th = Theory {
            model,
            ..Theory::default()
        };
        let pts = [
            MeasuringPoint { span: 1, x: 385.0 },
            MeasuringPoint { span: 0, x: 100.0 },
            MeasuringPoint { span: 2, x: 211.0 },
        ];
        let offsets = [0usize, 3, 17, 18, 90, 131];
        let forces = [1.0, 0.8, 1.3, 1.3, 0.5, 2.0];
        check_superposition(&b, th, 24, 37.0, &offsets, &forces, &pts);
    }
}

/// The same on a 20 m span under 40 closely spaced axles, a train much longer than the bridge:
/// the span is never empty for long stretches, so any rounding residue of the growing shape
/// terms (sinh, cosh) in the aggregates would grow without bound.
#[test]
fn long_train_on_short_span_is_superposition_of_delayed_forces() {
    let b = beam(None);
    let offsets: Vec<usize> = (0..40).map(|k| 60 * k + k % 3).collect();
    let forces: Vec<f64> = (0..40).map(|k| 1.0 + 0.1 * (k % 5) as f64).collect();
    let pts = [MID, MeasuringPoint { span: 0, x: 3.0 }];
    check_superposition(
        &b,
        Theory::bernoulli_euler(),
        12,
        41.0,
        &offsets,
        &forces,
        &pts,
    );
}

/// Checks a train with axle `a` at `offsets[a]` single-force sample steps behind the first
/// against the superposition of the single-force histories.
fn check_superposition(
    b: &Bridge,
    th: Theory,
    n_modes: usize,
    v: f64,
    offsets: &[usize],
    forces: &[f64],
    pts: &[MeasuringPoint],
) {
    let ms = natural_modes(
        b,
        th,
        ModeLimit {
            max_modes: Some(n_modes),
            max_omega: None,
        },
    )
    .unwrap()
    .modes;
    let total: f64 = b.spans().iter().map(|s| s.length).sum();
    let n1 = 400; // single force: forced [0, total / v] in n1 sample steps
    let h = total / v / n1 as f64;
    let mmax = *offsets.iter().max().unwrap();
    let window = 300; // free samples of the train
    let base = ResponseOptions {
        damping: Damping::Ratio(0.02),
        moments: true,
        accelerations: true,
        cost_limit: f64::INFINITY,
        ..Default::default()
    };
    let single = moving_load_response(
        b,
        &th,
        &ms,
        &MovingLoad::single(1.0, v),
        pts,
        &ResponseOptions {
            samples: n1 + 1,
            free_samples: mmax + window + 1,
            free_window: FreeWindow::Seconds((mmax + window) as f64 * h),
            ..base.clone()
        },
    )
    .unwrap();
    let train = MovingLoad {
        patch: None,
        axles: offsets
            .iter()
            .zip(forces)
            .map(|(&k, &force)| Axle {
                offset: k as f64 * h * v,
                force,
            })
            .collect(),
        speed: v,
    };
    let r = moving_load_response(
        b,
        &th,
        &ms,
        &train,
        pts,
        &ResponseOptions {
            samples: n1 + mmax + 1,
            free_samples: window + 1,
            free_window: FreeWindow::Seconds(window as f64 * h),
            ..base.clone()
        },
    )
    .unwrap();
    let len = n1 + mmax + window + 1;
    assert_eq!(r.time.len(), len);
    assert_eq!(single.time.len(), len);
    for p in 0..pts.len() {
        let u = single.points[p].history.as_ref().unwrap();
        let t = r.points[p].history.as_ref().unwrap();
        let series = |hh: &bridge_dynamics::engine::response::PointHistory, q: usize| -> Vec<f64> {
            match q {
                0 => hh.dynamic.clone(),
                1 => hh.acceleration.clone().unwrap(),
                _ => hh.moment.clone().unwrap(),
            }
        };
        for q in 0..3 {
            let (us, ts) = (series(u, q), series(t, q));
            let peak = ts.iter().fold(0.0f64, |a, y| a.max(y.abs()));
            for j in 0..len {
                let want: f64 = offsets
                    .iter()
                    .zip(forces)
                    .filter(|(k, _)| j >= **k)
                    .map(|(k, f)| f * us[j - k])
                    .sum();
                assert!(
                    (ts[j] - want).abs() <= 1e-9 * peak,
                    "point {p} quantity {q} sample {j}: {} vs {want} (peak {peak})",
                    ts[j]
                );
            }
        }
    }
}

/// The envelope's value for a train and a speed is the single response's for that train and
/// speed (largest deflection over both phases, acceleration magnitude), although the envelope
/// skips the free window where a bound proves it cannot matter; on the paper's bridge in kN.
/// So is every refined critical value, at its train and speed. With point axles and with the
/// track's load distribution (rail supports and patches, EN 1991-2 6.3.6).
#[test]
fn envelope_values_are_single_responses() {
    check_envelope_values(Distribution::default());
    check_envelope_values(Distribution {
        rail_support_spacing: Some(0.6),
        patch_length: Some(0.6),
    });
}

fn check_envelope_values(distribution: Distribution) {
    use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
    use bridge_dynamics::model::Connection;
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let ms = natural_modes(
        &b,
        th,
        ModeLimit {
            max_modes: Some(40),
            max_omega: None,
        },
    )
    .unwrap()
    .modes;
    let trains: Vec<Train> = ["HSLM-A1", "HSLM-A5"]
        .iter()
        .map(|n| distribution.train(&builtin_for(&b, n).unwrap()).unwrap())
        .collect();
    let speeds = [45.0, 63.0, 88.0];
    let pts = [
        MeasuringPoint { span: 1, x: 385.0 },
        MeasuringPoint { span: 1, x: 96.25 },
        MeasuringPoint { span: 0, x: 125.0 },
    ];
    let opts = ResponseOptions {
        histories: false,
        accelerations: true,
        damping: Damping::Ratio(0.005),
        ..Default::default()
    };
    let env = envelope(&b, &th, &ms, &trains, &speeds, &pts, &opts).unwrap();
    for (t, train) in trains.iter().enumerate() {
        for (k, &v) in speeds.iter().enumerate() {
            let load = train.at(v);
            let r = moving_load_response(&b, &th, &ms, &load, &pts, &opts).unwrap();
            for p in 0..pts.len() {
                let pr = &r.points[p];
                let d = pr.dynamic_max.value.max(pr.free_max.value);
                let a = pr.acceleration.unwrap().peak;
                assert!(
                    (env.deflection[t][k][p] - d).abs() <= 1e-12 * d.abs(),
                    "{} {v} point {p}: {} vs {d}",
                    train.name,
                    env.deflection[t][k][p]
                );
                assert!(
                    (env.acceleration[t][k][p] - a).abs() <= 1e-12 * a.abs(),
                    "{} {v} point {p}: {} vs {a}",
                    train.name,
                    env.acceleration[t][k][p]
                );
            }
        }
    }
    assert!(env.refinement.brackets > 0 && env.refinement.evaluations > 0);
    for (p, ep) in env.points.iter().enumerate() {
        for c in [&ep.critical_deflection, &ep.critical_acceleration] {
            let train = trains.iter().find(|t| t.name == c.train).unwrap();
            let r = moving_load_response(&b, &th, &ms, &train.at(c.speed), &pts, &opts).unwrap();
            let pr = &r.points[p];
            let single = if std::ptr::eq(c, &ep.critical_deflection) {
                pr.dynamic_max.value.max(pr.free_max.value)
            } else {
                pr.acceleration.unwrap().peak
            };
            assert!(
                (c.value - single).abs() <= 1e-9 * single.abs(),
                "point {p}: critical {} at {} ({}) vs {single}",
                c.value,
                c.speed,
                c.train
            );
        }
    }
}

/// The paper's bridge in kN (hinged girder, hinged saddles, the towers' axial force), the
/// default theory, and its modes within `limit`.
fn paper_bridge_in_kn(limit: ModeLimit) -> (Bridge, Theory, Vec<Mode>) {
    use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
    use bridge_dynamics::model::Connection;
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let modes = natural_modes(&b, th, limit).unwrap().modes;
    (b, th, modes)
}

/// Without histories a train's crossing samples differently: the forced grid aligned to the
/// train (events shared by the axles a pitch apart) and no history-sample minimum. With
/// histories the grid is uniform. The refined maxima of both agree: HSLM-A1 on the paper's
/// bridge in kN, 100 modes, 9 points, accelerations.
#[test]
fn maxima_do_not_depend_on_the_grid() {
    let (b, th, modes) = paper_bridge_in_kn(ModeLimit {
        max_modes: Some(100),
        max_omega: None,
    });
    let pts = bridge_dynamics::examples::innoshima_hslm_points();
    let train = builtin_for(&b, "HSLM-A1").unwrap();
    let load = MovingLoad {
        patch: None,
        axles: train.axles.clone(),
        speed: 61.3,
    };
    let run = |histories: bool| {
        let opts = ResponseOptions {
            histories,
            accelerations: true,
            damping: Damping::Ratio(0.005),
            cost_limit: f64::INFINITY,
            ..Default::default()
        };
        moving_load_response(&b, &th, &modes, &load, &pts, &opts).unwrap()
    };
    let (coarse, uniform) = (run(false), run(true));
    for (a, u) in coarse.points.iter().zip(&uniform.points) {
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y.abs().max(1e-300);
        assert!(
            close(a.dynamic_max.value, u.dynamic_max.value),
            "{:?} against {:?}",
            a.dynamic_max,
            u.dynamic_max
        );
        let (aa, ua) = (a.acceleration.unwrap(), u.acceleration.unwrap());
        assert!(close(aa.peak, ua.peak), "{} against {}", aa.peak, ua.peak);
        assert!(close(aa.max.value, ua.max.value) && close(aa.min.value, ua.min.value));
    }
}

/// The maxima do not depend on the search's sampling density either: the default
/// ([`SAMPLES_PER_PERIOD`] per period of the fastest mode here) and twice as many against
/// four times as many samples,
/// every value refined on the closed form. Five HSLM-A trains at two speeds on the paper's
/// bridge in kN with every mode to 30 Hz (267), 0.5 % damping, deflections, moments and
/// accelerations at 17 points over the three spans (near the towers too, where the high modes
/// carry most).
#[test]
fn maxima_do_not_depend_on_the_sampling_density() {
    use bridge_dynamics::engine::response::SAMPLES_PER_PERIOD;
    use rayon::prelude::*;
    let (b, th, modes) = paper_bridge_in_kn(ModeLimit {
        max_modes: None,
        max_omega: Some(2.0 * PI * 30.0),
    });
    assert!(modes.len() > 250, "{} modes", modes.len());
    let lengths: Vec<f64> = b.spans().iter().map(|s| s.length).collect();
    let pts: Vec<MeasuringPoint> = [
        (0, 0.5),
        (0, 0.93),
        (1, 0.02),
        (1, 0.1),
        (1, 0.2),
        (1, 0.3),
        (1, 0.4),
        (1, 0.5),
        (1, 0.6),
        (1, 0.7),
        (1, 0.8),
        (1, 0.9),
        (1, 0.97),
        (2, 0.05),
        (2, 0.25),
        (2, 0.5),
        (2, 0.75),
    ]
    .iter()
    .map(|&(span, f)| MeasuringPoint {
        span,
        x: f * lengths[span],
    })
    .collect();
    let cases: Vec<(&str, f64)> = ["HSLM-A1", "HSLM-A3", "HSLM-A5", "HSLM-A8", "HSLM-A10"]
        .iter()
        .flat_map(|&t| [(t, 47.3), (t, 88.9)])
        .collect();
    cases.par_iter().for_each(|&(name, speed)| {
        let train = builtin_for(&b, name).unwrap();
        let load = MovingLoad {
            patch: None,
            axles: train.axles.clone(),
            speed,
        };
        let run = |density: Option<f64>| {
            let opts = ResponseOptions {
                histories: false,
                accelerations: true,
                moments: true,
                damping: Damping::Ratio(0.005),
                cost_limit: f64::INFINITY,
                samples_per_period: density,
                ..Default::default()
            };
            moving_load_response(&b, &th, &modes, &load, &pts, &opts).unwrap()
        };
        let dense = run(Some(4.0 * SAMPLES_PER_PERIOD));
        for usual in [run(None), run(Some(2.0 * SAMPLES_PER_PERIOD))] {
            for (u, d) in usual.points.iter().zip(&dense.points) {
                let (ua, da) = (u.acceleration.unwrap(), d.acceleration.unwrap());
                let (um, dm) = (u.moment.unwrap(), d.moment.unwrap());
                let pairs = [
                    ("deflection", u.dynamic_max.value, d.dynamic_max.value),
                    ("free deflection", u.free_max.value, d.free_max.value),
                    ("acceleration max", ua.max.value, da.max.value),
                    ("acceleration min", ua.min.value, da.min.value),
                    ("moment max", um.max.value, dm.max.value),
                    ("moment min", um.min.value, dm.min.value),
                ];
                for (what, x, y) in pairs {
                    assert!(
                        (x - y).abs() <= 1e-9 * y.abs().max(1e-300),
                        "{name} at {speed} m/s, {:?}: {what} {x} against {y}",
                        u.point
                    );
                }
            }
        }
    });
}

/// The exact static maximum of a 50-axle train (its curve tabulated on a grid aligned to the
/// axles, the influence lines evaluated once per offset class) against the exact static curve
/// evaluated axle by axle at 20,001 history positions: never below any of them, and above the
/// largest by no more than the sampling's curvature error. The same for the modal static
/// maximum (its slope's kinks where axles cross the supports handled) against the modal static
/// history of the forced march. HSLM-A1 on the paper's bridge in kN, 9 points.
#[test]
fn a_train_s_static_maxima_bound_their_sampled_curves() {
    let (b, th, modes) = paper_bridge_in_kn(ModeLimit {
        max_modes: Some(12),
        max_omega: None,
    });
    let pts = bridge_dynamics::examples::innoshima_hslm_points();
    let train = builtin_for(&b, "HSLM-A1").unwrap();
    let load = MovingLoad {
        patch: None,
        axles: train.axles.clone(),
        speed: 50.0,
    };
    let opts = ResponseOptions {
        samples: 20_001,
        free_samples: 2,
        cost_limit: f64::INFINITY,
        ..Default::default()
    };
    let r = moving_load_response(&b, &th, &modes, &load, &pts, &opts).unwrap();
    for p in &r.points {
        let h = p.history.as_ref().unwrap();
        let sampled = h.static_exact[..r.forced_samples]
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let e = p.static_exact_max.value;
        assert!(
            e >= sampled - 1e-12 * sampled.abs() && e - sampled <= 1e-5 * sampled.abs(),
            "{:?}: exact maximum {e} against the sampled {sampled}",
            p.point
        );
        let modal = h.static_modal[..r.forced_samples]
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let m = p.static_max.value;
        assert!(
            m >= modal - 1e-12 * modal.abs() && m - modal <= 1e-5 * modal.abs(),
            "{:?}: modal static maximum {m} against the sampled {modal}",
            p.point
        );
    }
}
