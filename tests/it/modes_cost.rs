//! The mode solve's work estimate and cancellation (issue 13, item 6): the estimate refuses
//! what cannot finish within the deadline on the one core the solve uses, with the moving-load
//! routes' 422; a cancelled solve returns at the check that finds it cancelled, wherever that
//! is; and a /modes job abandoned at its deadline gives its worker back.

use crate::support::http::*;
use bridge_dynamics::engine::ModeLimit;
use bridge_dynamics::engine::modes::cost::{SolveWork, modes_seconds};
use bridge_dynamics::engine::modes::{ModesError, Solver};
use bridge_dynamics::engine::progress::{Progress, ProgressHandle};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, chain, innoshima};
use bridge_dynamics::http::{self, Config};
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};
use serde_json::{Value, json};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn modes(k: usize) -> ModeLimit {
    ModeLimit {
        max_modes: Some(k),
        max_omega: None,
    }
}

/// The issue's case: 100 spans (the server's limit) of a continuous girder on a hinged cable,
/// 2000 modes (the server's limit). It takes about 66 s on one core of the project's machine.
fn issue_case() -> Bridge {
    chain(100, Girder::Continuous, Some(Connection::Hinged))
}

// ---------------------------------------------------------------------------------------------
// The estimate
// ---------------------------------------------------------------------------------------------

#[test]
fn the_issue_case_is_over_the_default_serial_limit() {
    let limit = Config::default().serial_work_limit();
    // The default: the deadline (30 s) on the one core the solve uses, whatever the cores.
    assert!((limit - 30.0).abs() < 1e-9, "{limit}");
    let e = modes_seconds(&issue_case(), Theory::default(), modes(2000), 0).unwrap();
    assert!(e > 2.0 * limit, "estimate {e} core-seconds");
}

#[test]
fn the_estimate_grows_with_spans_modes_and_samples() {
    let th = Theory::default();
    let e = |n: usize, k: usize, samples: usize| {
        modes_seconds(
            &chain(n, Girder::Continuous, Some(Connection::Hinged)),
            th,
            modes(k),
            samples,
        )
        .unwrap()
    };
    assert!(e(30, 200, 0) > 2.0 * e(10, 200, 0));
    assert!(e(30, 2000, 0) > 5.0 * e(30, 200, 0));
    assert!(e(30, 200, 1000) > e(30, 200, 0));
}

#[test]
fn groups_of_equal_spans_are_expected_whole() {
    // 98 equal main spans of a hinged girder vibrate alone at their span frequencies: groups of
    // 98 modes, and a limit of 10 modes gets the whole first group.
    let b = chain(100, Girder::Hinged, None);
    let w = SolveWork::new(&b, Theory::default(), modes(10), 0).unwrap();
    assert!(w.groups.contains(&98), "{:?}", w.groups);
    assert!(w.modes >= 98, "{}", w.modes);
    let s = Solver::new(&b, Theory::default()).solve(modes(10)).unwrap();
    assert!(s.modes.len() <= w.modes, "{} > {}", s.modes.len(), w.modes);
}

#[test]
fn a_frequency_limit_is_estimated_from_the_span_frequencies_below_it() {
    let b = innoshima(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let omega = 2.0 * std::f64::consts::PI * 2.0;
    let limit = ModeLimit {
        max_modes: None,
        max_omega: Some(omega),
    };
    let w = SolveWork::new(&b, Theory::default(), limit, 0).unwrap();
    let found = Solver::new(&b, Theory::default()).solve(limit).unwrap();
    // N(omega) = J(omega) - neg(Phi) <= J(omega): never fewer modes than the solve finds.
    assert!(
        w.modes >= found.modes.len(),
        "{} < {}",
        w.modes,
        found.modes.len()
    );
    assert!(
        w.modes <= found.modes.len() + 3,
        "{} modes expected",
        w.modes
    );
}

// ---------------------------------------------------------------------------------------------
// Cancellation in the engine
// ---------------------------------------------------------------------------------------------

fn cancellable(p: &Arc<Progress>) -> ProgressHandle {
    ProgressHandle::new(p.clone())
}

#[test]
fn a_cancelled_solve_returns_at_its_first_check() {
    let b = innoshima(
        Girder::Continuous,
        Connection::Hinged,
        INNOSHIMA_TOWER_FORCE,
    );
    let p = Arc::new(Progress::new());
    p.cancel();
    let r = Solver::new(&b, Theory::default())
        .with_progress(cancellable(&p))
        .solve(modes(24));
    assert_eq!(r.unwrap_err(), ModesError::Cancelled);
    assert_eq!(p.checks(), 1);
}

/// Cancelling at the `k`-th check of a solve that makes `total` checks stops it at exactly that
/// check, for checks spread over the whole solve (the range's bound, the pole windows, the
/// bisection, Brent's method, the shapes): none of them swallows the cancellation, and none
/// goes on working after it.
fn stops_at_every_check(b: &Bridge, k: usize) {
    let th = Theory::default();
    let p = Arc::new(Progress::new());
    let full = Solver::new(b, th)
        .with_progress(cancellable(&p))
        .solve(modes(k))
        .unwrap();
    let total = p.checks();
    // At least one check per mode (its root and its shape).
    assert!(
        total as usize >= full.modes.len(),
        "{total} checks for {} modes",
        full.modes.len()
    );
    let mut at: Vec<u64> = (1..=8).map(|i| (total * i / 8).max(1)).collect();
    at.extend([1, 2, total - 1]);
    for n in at {
        let p = Arc::new(Progress::new());
        p.cancel_at_check(n);
        let r = Solver::new(b, th)
            .with_progress(cancellable(&p))
            .solve(modes(k));
        assert_eq!(
            r.unwrap_err(),
            ModesError::Cancelled,
            "at check {n} of {total}"
        );
        // The check that finds it cancelled returns at once; a determinant's evaluation reads
        // NaN instead, and its caller's own check (at most two more) returns.
        let made = p.checks();
        assert!(
            (n..=n + 2).contains(&made),
            "cancelled at check {n} of {total}, returned after check {made}"
        );
    }
}

#[test]
fn a_solve_stops_at_whichever_check_finds_it_cancelled() {
    // Coupled spans (roots between the poles: bisection and Brent's method) ...
    stops_at_every_check(&chain(8, Girder::Continuous, Some(Connection::Hinged)), 40);
    // ... and equal uncoupled spans (roots at the poles: windows and groups of shapes).
    stops_at_every_check(&chain(8, Girder::Hinged, None), 40);
    stops_at_every_check(
        &innoshima(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE),
        24,
    );
}

#[test]
fn an_uncancelled_handle_changes_nothing() {
    let b = innoshima(Girder::Hinged, Connection::Roller, 0.0);
    let th = Theory::default();
    let plain = Solver::new(&b, th).solve(modes(24)).unwrap();
    let p = Arc::new(Progress::new());
    let with = Solver::new(&b, th)
        .with_progress(cancellable(&p))
        .solve(modes(24))
        .unwrap();
    let w =
        |s: &bridge_dynamics::engine::Spectrum| s.modes.iter().map(|m| m.omega).collect::<Vec<_>>();
    assert_eq!(w(&plain), w(&with));
}

// ---------------------------------------------------------------------------------------------
// Through the router
// ---------------------------------------------------------------------------------------------

/// The JSON of [`chain`]: the built-in example's spans, cable segments and towers, repeated.
fn chain_json(n: usize) -> Value {
    let b = example("innoshima-hinged-hinged-n")["bridge"].clone();
    let (side, main) = (b["spans"][0].clone(), b["spans"][1].clone());
    let segs = &b["cable"]["segments"];
    let spans: Vec<Value> = (0..n)
        .map(|i| {
            if i > 0 && i + 1 < n {
                main.clone()
            } else {
                side.clone()
            }
        })
        .collect();
    let segments: Vec<Value> = (0..n)
        .map(|i| {
            if i == 0 {
                segs[0].clone()
            } else if i + 1 == n {
                segs[2].clone()
            } else {
                segs[1].clone()
            }
        })
        .collect();
    let mut bridge = b.clone();
    bridge["name"] = json!(format!("{n}-span chain"));
    bridge["girder"] = json!("continuous");
    bridge["spans"] = json!(spans);
    bridge["cable"]["segments"] = json!(segments);
    bridge["towers"] = json!(vec![b["towers"][0].clone(); n - 1]);
    bridge
}

fn modes_body(n: usize, k: usize) -> Value {
    json!({ "bridge": chain_json(n), "max_modes": k, "points_per_span": 0 })
}

#[tokio::test]
async fn the_issue_case_is_refused_with_the_limit_in_core_seconds() {
    let a = post_json(&app(), "/modes", &modes_body(100, 2000)).await;
    let p = a.problem(422);
    let detail = p["detail"].as_str().unwrap();
    assert!(detail.contains("core-seconds"), "{detail}");
    assert!(detail.contains("30.000 core-seconds"), "{detail}");
    let estimate = modes_seconds(&issue_case(), Theory::default(), modes(2000), 0).unwrap();
    assert!(detail.contains(&format!("{estimate:.3}")), "{detail}");
    assert_eq!(p["limit"].as_f64(), Some(30.0), "{p}");
}

/// A work limit that puts the serial limit at `factor` times the estimate of `body`.
fn config_around(estimate: f64, factor: f64) -> Config {
    let cores = rayon::current_num_threads().max(1) as f64;
    Config {
        work_limit: Some(estimate * factor * cores),
        ..Config::default()
    }
}

#[tokio::test]
async fn a_request_just_inside_the_limit_is_accepted_and_just_outside_refused() {
    let (n, k) = (6, 60);
    let b = chain(n, Girder::Continuous, Some(Connection::Hinged));
    let e = modes_seconds(&b, Theory::default(), modes(k), 0).unwrap();
    let inside = http::router(state(config_around(e, 1.001)));
    let a = post_json(&inside, "/modes", &modes_body(n, k)).await;
    assert_eq!(a.status, 200, "{}", a.text());
    assert_eq!(a.json()["modes"].as_array().unwrap().len(), k);
    let outside = http::router(state(config_around(e, 0.999)));
    let a = post_json(&outside, "/modes", &modes_body(n, k)).await;
    a.problem(422);
}

#[tokio::test]
async fn a_modes_job_abandoned_at_its_deadline_gives_its_worker_back() {
    // No work limit, and a deadline far below the issue case's minute of work: the job is
    // abandoned at once, and must stop computing long before it would have finished.
    let st = state(Config {
        deadline: Duration::from_millis(300),
        work_limit: Some(1e12),
        ..Config::default()
    });
    let app = http::router(st.clone());
    let a = post_json(&app, "/modes", &modes_body(100, 2000)).await;
    assert_eq!(a.status, 504, "{}", a.text());
    let t = Instant::now();
    // Generous for a loaded machine: the checks are milliseconds apart, the full solve takes
    // over a minute.
    while st.jobs.running() > 0 && t.elapsed() < Duration::from_secs(15) {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    assert_eq!(st.jobs.running(), 0, "the abandoned job still computes");
}

/// The section study is estimated as well (its solves, one per `r`, run in parallel): the
/// paper's study runs under a small limit, and the same study with 100 values of `r` and 50
/// modes per family (about a hundred times the work) is refused at once, before any solve, with
/// the estimate, the limit and the pointer `/study`.
#[tokio::test]
async fn section_studies_are_estimated() {
    let limited = http::router(state(Config {
        work_limit: Some(0.05),
        ..Config::default()
    }));
    let small = example("innoshima-section-study");
    let a = post_json(&limited, "/sweep", &small).await;
    assert_eq!(a.status, 200, "{}", a.text());
    assert_eq!(a.json()["kind"], "study");
    let mut big = small.clone();
    big["study"]["r_values"] = json!(
        (0..100)
            .map(|i| 0.002 + 0.0005 * i as f64)
            .collect::<Vec<_>>()
    );
    big["study"]["modes_per_family"] = json!(50);
    let t = Instant::now();
    let a = post_json(&limited, "/sweep", &big).await;
    let p = a.problem(422);
    assert!(t.elapsed() < Duration::from_secs(2), "{:?}", t.elapsed());
    assert_eq!(a.pointers(), vec!["/study".to_string()], "{p}");
    assert_eq!(p["limit"].as_f64(), Some(0.05), "{p}");
    assert!(p["value"].as_f64().unwrap() > 0.05, "{p}");
    assert!(
        p["detail"].as_str().unwrap().contains("section study"),
        "{p}"
    );
}

/// The EN 1990 cut-off's own solve (the first three frequencies) is estimated before it runs:
/// under a limit below its estimate the request is refused with that estimate as the value.
#[tokio::test]
async fn the_en1990_rule_s_own_solve_is_estimated() {
    let n = 20;
    let b = chain(n, Girder::Continuous, Some(Connection::Hinged));
    let e3 =
        bridge_dynamics::engine::modes::cost::frequencies_seconds(&b, Theory::default(), modes(3))
            .unwrap();
    let body = json!({ "bridge": chain_json(n), "max_frequency": "en1990", "points_per_span": 0 });
    let outside = http::router(state(config_around(e3, 0.5)));
    let a = post_json(&outside, "/modes", &body).await;
    let p = a.problem(422);
    let value = p["value"].as_f64().unwrap();
    assert!((value - e3).abs() <= 1e-9 * e3, "{value} against {e3}: {p}");
}
