//! An independent check of the closed form: Newmark's average-acceleration integration of the
//! same modal equations (q'' + 2 zeta omega q' + omega^2 q = sum_a P_a V_m(x_a(t))), with the
//! modal force evaluated directly from `Mode::deflection` (not from the engine's term split;
//! for a patch load, by Gauss-Legendre over each patch's part on each span).

use bridge_dynamics::engine::response::{
    Axle, Damping, MeasuringPoint, MovingLoad, ResponseOptions, moving_load_response,
};
use bridge_dynamics::engine::{Mode, ModeLimit, natural_modes};
use bridge_dynamics::examples::innoshima;
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};

fn locate(b: &Bridge, x: f64) -> Option<(usize, f64)> {
    let mut start = 0.0;
    for (i, s) in b.spans().iter().enumerate() {
        if x > start && x < start + s.length {
            return Some((i, x - start));
        }
        start += s.length;
    }
    None
}

/// `int_x0^x1 f` over the bridge, 8-point Gauss-Legendre on each span's part (the shapes are
/// smooth within a span and the parts are at most a patch long).
fn patch_integral(b: &Bridge, f: impl Fn(f64) -> f64, x0: f64, x1: f64) -> f64 {
    const NODES: [(f64, f64); 4] = [
        (0.183_434_642_495_649_8, 0.362_683_783_378_362),
        (0.525_532_409_916_329, 0.313_706_645_877_887_3),
        (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
        (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
    ];
    let mut sum = 0.0;
    let mut start = 0.0;
    for s in b.spans() {
        let (lo, hi) = (x0.max(start), x1.min(start + s.length));
        if hi > lo {
            let (c, r) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            for (x, w) in NODES {
                sum += w * r * (f(c - r * x) + f(c + r * x));
            }
        }
        start += s.length;
    }
    sum
}

/// Deflection history at `pt` on the times `k h m` by Newmark (gamma = 1/2, beta = 1/4) with
/// step `h`, for `steps` steps.
#[allow(clippy::too_many_arguments)]
fn newmark(
    b: &Bridge,
    modes: &[Mode],
    zeta: &[f64],
    load: &MovingLoad,
    pt: MeasuringPoint,
    h: f64,
    steps: usize,
    every: usize,
) -> Vec<f64> {
    let point = |m: &Mode, x: f64| locate(b, x).map_or(0.0, |(s, x)| m.deflection(s, x));
    let force = |m: &Mode, t: f64| -> f64 {
        let front = load.speed * t;
        match load.patch {
            None => load
                .axles
                .iter()
                .map(|a| a.force * point(m, front - a.offset))
                .sum(),
            Some(len) => load
                .axles
                .iter()
                .map(|a| {
                    a.force / len
                        * patch_integral(
                            b,
                            |x| point(m, x),
                            front - a.offset - len,
                            front - a.offset,
                        )
                })
                .sum(),
        }
    };
    let vr: Vec<f64> = modes.iter().map(|m| m.deflection(pt.span, pt.x)).collect();
    let mut out = vec![0.0; steps / every + 1];
    for (k, m) in modes.iter().enumerate() {
        let (w, z) = (m.omega, zeta[k]);
        let (mut q, mut v) = (0.0, 0.0);
        let mut a = force(m, 0.0);
        let keff = w * w + 2.0 * z * w * 2.0 / h + 4.0 / (h * h);
        for j in 0..steps {
            let t1 = (j + 1) as f64 * h;
            let f1 = force(m, t1);
            // Average acceleration: q1 = q + h v + h^2/4 (a + a1), v1 = v + h/2 (a + a1).
            let rhs = f1
                + (4.0 / (h * h)) * (q + h * v + h * h / 4.0 * a)
                + 2.0 * z * w * (2.0 / h * q + v);
            let q1 = rhs / keff;
            let a1 = 4.0 / (h * h) * (q1 - q - h * v) - a;
            let v1 = v + h / 2.0 * (a + a1);
            q = q1;
            v = v1;
            a = a1;
            if (j + 1) % every == 0 {
                out[(j + 1) / every] += vr[k] * q;
            }
        }
    }
    out
}

fn compare(b: &Bridge, th: Theory, load: MovingLoad, damping: Damping, label: &str) -> f64 {
    let modes = natural_modes(
        b,
        th,
        ModeLimit {
            max_modes: Some(12),
            max_omega: None,
        },
    )
    .unwrap()
    .modes;
    let pt = MeasuringPoint { span: 1, x: 385.0 };
    let opts = ResponseOptions {
        damping: damping.clone(),
        ..ResponseOptions::default()
    };
    let r = moving_load_response(b, &th, &modes, &load, &[pt], &opts).unwrap();
    let hist = r.points[0].history.as_ref().unwrap();
    let nf = r.forced_samples - 1;
    let every = 40;
    let h = r.forced_duration / (nf * every) as f64;
    let nm = newmark(
        b,
        &modes,
        &r.damping_ratios,
        &load,
        pt,
        h,
        nf * every,
        every,
    );
    let scale = hist.dynamic[..=nf]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let err = (0..=nf)
        .map(|k| (nm[k] - hist.dynamic[k]).abs())
        .fold(0.0, f64::max);
    println!(
        "{label}: max |newmark - closed form| / max = {:.2e}, delta = {:.3} %",
        err / scale,
        r.points[0].amplification
    );
    // Plotting accuracy: 1e-3 of the peak. Newmark's period error (omega h)^2 / 12 with
    // omega_12 h < 0.03 accumulates below 2e-4 rad per cycle of the fastest mode.
    assert!(err < 1e-3 * scale, "{label}: {err} vs {scale}");
    scale
}

#[test]
fn innoshima_hinged_closed_form_matches_newmark() {
    compare(
        &innoshima(Girder::Hinged, Connection::Roller, 0.0),
        Theory::default(),
        MovingLoad::single(1.0, 20.0),
        Damping::None,
        "hinged",
    );
}

#[test]
fn innoshima_continuous_closed_form_matches_newmark() {
    compare(
        &innoshima(Girder::Continuous, Connection::Roller, 0.0),
        Theory::default(),
        MovingLoad::single(1.0, 20.0),
        Damping::None,
        "continuous",
    );
}

#[test]
fn damped_two_axle_train_matches_newmark() {
    let load = MovingLoad {
        patch: None,
        axles: vec![
            Axle {
                offset: 0.0,
                force: 1.0,
            },
            Axle {
                offset: 60.0,
                force: 0.7,
            },
        ],
        speed: 20.0,
    };
    compare(
        &innoshima(Girder::Hinged, Connection::Hinged, 0.0),
        Theory::default(),
        load,
        Damping::Ratio(0.02),
        "damped train",
    );
}

/// HSLM-A1 (50 axles) over the paper's bridge in kN, with EN 1991-2 damping: the closed form of
/// the march by aggregates against Newmark on the same modal equations, whose modal force sums
/// the 50 axles one by one (no aggregate, no shape-term split).
#[test]
fn hslm_a1_fifty_axles_match_newmark() {
    let b = bridge_dynamics::examples::innoshima_kn(
        Girder::Hinged,
        Connection::Hinged,
        bridge_dynamics::examples::INNOSHIMA_TOWER_FORCE,
    );
    let train = bridge_dynamics::engine::trains::builtin_for(&b, "HSLM-A1").unwrap();
    assert_eq!(train.axles.len(), 50);
    compare(
        &b,
        Theory::default(),
        MovingLoad {
            patch: None,
            axles: train.axles,
            speed: 45.0,
        },
        Damping::Ratio(0.005),
        "HSLM-A1",
    );
}

/// Two axles spread over 60 m patches (the load's front at the first patch's front edge): the
/// patch's closed form (its edges in the integrated system) against Newmark with the modal
/// force integrated over each patch. The same axles as point forces peak 1.8 % higher, more than
/// ten times Newmark's tolerance: the check tells a patch from its axles.
#[test]
fn patch_load_matches_newmark() {
    let axles = vec![
        Axle {
            offset: 0.0,
            force: 1.0,
        },
        Axle {
            offset: 60.0,
            force: 0.7,
        },
    ];
    let b = innoshima(Girder::Hinged, Connection::Hinged, 0.0);
    let patch = compare(
        &b,
        Theory::default(),
        MovingLoad {
            axles: axles.clone(),
            speed: 20.0,
            patch: Some(60.0),
        },
        Damping::Ratio(0.02),
        "patch train",
    );
    let points = compare(
        &b,
        Theory::default(),
        MovingLoad {
            axles,
            speed: 20.0,
            patch: None,
        },
        Damping::Ratio(0.02),
        "point train",
    );
    println!("peak deflection: patches {patch:.6e}, points {points:.6e}");
    assert!(points > 1.01 * patch, "{points} vs {patch}");
}
