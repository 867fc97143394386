//! Axle loads spread along the girder (EN 1991-2 6.3.6): a uniform patch per axle, marched
//! exactly as the difference of its edges in the integrated system, against the limit of many
//! point forces spread over the patch (Richardson on the midpoint rule, computed by the point
//! march only), histories and maxima alike.

use bridge_dynamics::engine::response::{
    Axle, Damping, MeasuringPoint, MovingLoad, Response, ResponseOptions, moving_load_response,
};
use bridge_dynamics::engine::{Mode, ModeLimit, natural_modes};
use bridge_dynamics::examples::innoshima;
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};

/// The patch's axles as `n` point forces each, at the midpoints of `n` equal cells of the
/// patch, with a weightless axle at the load's front and one at its back so that the forced
/// phase (and so every sample time) is the patch load's.
fn midpoint_forces(load: &MovingLoad, n: usize) -> MovingLoad {
    let b = load.patch.expect("a patch load");
    let mut axles = vec![Axle {
        offset: 0.0,
        force: 0.0,
    }];
    for a in &load.axles {
        for j in 0..n {
            axles.push(Axle {
                offset: a.offset + (j as f64 + 0.5) * b / n as f64,
                force: a.force / n as f64,
            });
        }
    }
    axles.push(Axle {
        offset: load.length(),
        force: 0.0,
    });
    MovingLoad {
        axles,
        speed: load.speed,
        patch: None,
    }
}

fn response(
    b: &Bridge,
    th: &Theory,
    ms: &[Mode],
    load: &MovingLoad,
    pts: &[MeasuringPoint],
) -> Response {
    let options = ResponseOptions {
        damping: Damping::Ratio(0.01),
        moments: true,
        accelerations: true,
        cost_limit: f64::INFINITY,
        samples: 801,
        ..Default::default()
    };
    moving_load_response(b, th, ms, load, pts, &options).unwrap()
}

/// Two patches (12 m and 12 m long, 40 m apart) over the paper's bridge, 24 modes, at three
/// points: deflection, moment and acceleration histories, and every maximum, equal to the
/// limit of the midpoint rule (Richardson from 512 and 1024 forces per patch).
#[test]
fn a_patch_is_the_limit_of_point_forces_spread_over_it() {
    let b = innoshima(Girder::Hinged, Connection::Hinged, 10455.6);
    let th = Theory::default();
    let limit = ModeLimit {
        max_modes: Some(24),
        max_omega: None,
    };
    let ms = natural_modes(&b, th, limit).unwrap().modes;
    let pts = [
        MeasuringPoint { span: 1, x: 385.0 },
        MeasuringPoint { span: 0, x: 100.0 },
        MeasuringPoint { span: 2, x: 211.0 },
    ];
    let load = MovingLoad {
        axles: vec![
            Axle {
                offset: 0.0,
                force: 1.0,
            },
            Axle {
                offset: 40.0,
                force: 0.7,
            },
        ],
        speed: 37.0,
        patch: Some(12.0),
    };
    let r = response(&b, &th, &ms, &load, &pts);
    let coarsest = response(&b, &th, &ms, &midpoint_forces(&load, 256), &pts);
    let coarse = response(&b, &th, &ms, &midpoint_forces(&load, 512), &pts);
    let fine = response(&b, &th, &ms, &midpoint_forces(&load, 1024), &pts);
    assert_eq!(r.time, fine.time);
    let limit = |c: f64, f: f64| (4.0 * f - c) / 3.0;
    for p in 0..pts.len() {
        // The refined maxima: the largest deflection and the moment's extremes, smooth in the
        // cell length like their histories.
        let (x, c, f) = (&r.points[p], &coarse.points[p], &fine.points[p]);
        let (xm, cm, fm) = (x.moment.unwrap(), c.moment.unwrap(), f.moment.unwrap());
        for (what, got, (lc, lf)) in [
            (
                "deflection",
                x.dynamic_max.value,
                (c.dynamic_max.value, f.dynamic_max.value),
            ),
            ("largest moment", xm.max.value, (cm.max.value, fm.max.value)),
            ("least moment", xm.min.value, (cm.min.value, fm.min.value)),
        ] {
            let want = limit(lc, lf);
            assert!(
                (got - want).abs() <= 1e-9 * want.abs(),
                "point {p} {what}: {got} vs {want}"
            );
        }
        let (h, hcc, hc, hf) = (
            r.points[p].history.as_ref().unwrap(),
            coarsest.points[p].history.as_ref().unwrap(),
            coarse.points[p].history.as_ref().unwrap(),
            fine.points[p].history.as_ref().unwrap(),
        );
        let series = |k: &bridge_dynamics::engine::response::PointHistory| {
            [
                k.dynamic.clone(),
                k.moment.clone().unwrap(),
                k.acceleration.clone().unwrap(),
                k.static_exact.clone(),
                k.static_modal.clone(),
            ]
        };
        let (s5, cc5, c5, f5) = (series(h), series(hcc), series(hc), series(hf));
        for q in 0..5 {
            let (s, cc, c, f) = (&s5[q], &cc5[q], &c5[q], &f5[q]);
            let peak = s.iter().fold(0.0f64, |a, y| a.max(y.abs()));
            let (mut residual, mut e_coarsest, mut e_coarse, mut e_fine) =
                (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for j in 0..s.len() {
                residual = residual.max((s[j] - limit(c[j], f[j])).abs());
                e_coarsest = e_coarsest.max((s[j] - cc[j]).abs());
                e_coarse = e_coarse.max((s[j] - c[j]).abs());
                e_fine = e_fine.max((s[j] - f[j]).abs());
            }
            println!(
                "point {p} series {q}: patch - limit {:.1e}, patch - midpoint {:.1e} / {:.1e} / {:.1e} of {peak:.3e}",
                residual / peak,
                e_coarsest / peak,
                e_coarse / peak,
                e_fine / peak
            );
            // The midpoint rule converges to the patch, at second order at least (were the
            // patch off the limit by d, the errors would stall at d and the rates fall to 1).
            for (k, rate) in [e_coarsest / e_coarse, e_coarse / e_fine]
                .into_iter()
                .enumerate()
            {
                assert!(
                    rate >= 3.5,
                    "point {p} series {q} doubling {k}: rate {rate}"
                );
            }
            // Where the error is a series in the cell length (the dynamic deflection and moment:
            // integrals of the modal forces over time), the Richardson limit is the patch to
            // rounding. The acceleration and the static curves follow the forces themselves,
            // whose midpoint errors where a support (or, for the exact influence line, the
            // point) lies inside a patch are not such series: the rates above are their check.
            if matches!(q, 0 | 1) {
                assert!(
                    residual <= 1e-9 * peak,
                    "point {p} series {q}: {residual:e} of {peak:e}"
                );
            }
        }
    }
}
