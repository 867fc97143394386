//! The work estimate of the mode solve (core-seconds, `engine::modes::cost`) against the
//! measured time of the solve on one core: `calibrate_modes [quick]` prints one row per case,
//! `estimate / measured` last. The cases run from the paper's 3-span bridge to 100-span chains
//! (the server's span limit), 10 to 2000 modes, with the girder and cable variants whose
//! unknowns differ most: a continuous girder on a hinged cable (`2n - 1` unknowns), a hinged
//! girder on a roller cable (1 unknown) and a hinged girder without cable (no unknown: every
//! span frequency an `n`-fold root).
use bridge_dynamics::engine::ModeLimit;
use bridge_dynamics::engine::modes::{Solver, cost::modes_seconds};
use bridge_dynamics::examples::chain;
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};

/// CPU time of the calling thread in seconds (`/proc/thread-self/schedstat`, nanoseconds on
/// the CPU): the core-seconds of a computation, whatever else loads the machine meanwhile.
fn thread_cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").expect("Linux schedstat");
    let ns: f64 = s
        .split_whitespace()
        .next()
        .and_then(|x| x.parse().ok())
        .expect("a number");
    ns * 1e-9
}

/// One row: the estimate and the measured core-seconds of a full solve (and, with `phases`,
/// of the frequencies alone).
fn row(name: &str, b: &Bridge, k: usize, phases: bool) {
    let th = Theory::default();
    let limit = ModeLimit {
        max_modes: Some(k),
        max_omega: None,
    };
    let est = modes_seconds(b, th, limit, 0).expect("an estimate");
    let freq = if phases {
        let t = thread_cpu_seconds();
        let _ = Solver::new(b, th).frequencies(limit);
        format!(" | freq {:.3}", thread_cpu_seconds() - t)
    } else {
        String::new()
    };
    // Small solves are repeated to at least 0.2 s, for the schedstat clock's resolution.
    let (mut runs, t) = (0, thread_cpu_seconds());
    let s = loop {
        let s = Solver::new(b, th).solve(limit);
        runs += 1;
        if thread_cpu_seconds() - t >= 0.2 {
            break s;
        }
    };
    let took = (thread_cpu_seconds() - t) / runs as f64;
    let got = match s {
        Ok(s) => s.modes.len().to_string(),
        Err(e) => format!("error: {e}"),
    };
    println!(
        "{name} | {} | {k} ({got}) | {est:.3} | {took:.3} | {:.2}{freq}",
        b.spans().len(),
        est / took
    );
}

/// Seconds from a cancellation to the solve's return, for cancellations at `after` seconds.
fn release(name: &str, b: &Bridge, k: usize, after: &[f64]) {
    use bridge_dynamics::engine::progress::{Progress, ProgressHandle};
    use std::sync::Arc;
    use std::time::{Duration, Instant};
    let limit = ModeLimit {
        max_modes: Some(k),
        max_omega: None,
    };
    for &a in after {
        let p = Arc::new(Progress::new());
        let solver =
            Solver::new(b, Theory::default()).with_progress(ProgressHandle::new(p.clone()));
        let (r, latency) = std::thread::scope(|s| {
            let canceller = s.spawn(|| {
                std::thread::sleep(Duration::from_secs_f64(a));
                p.cancel();
                Instant::now()
            });
            let r = solver.solve(limit);
            let end = Instant::now();
            let at = canceller.join().expect("canceller");
            (r, end.saturating_duration_since(at).as_secs_f64())
        });
        println!(
            "release {name} | {} spans | {k} modes | cancelled at {a} s | {} | returned {latency:.3} s later | {} checks",
            b.spans().len(),
            match r {
                Err(e) => e.to_string(),
                Ok(_) => "finished first".into(),
            },
            p.checks()
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let has = |a: &str| args.iter().any(|x| x == a);
    let (quick, phases) = (has("quick"), has("phases"));
    let kinds: [(&str, Girder, Option<Connection>); 3] = [
        (
            "continuous+hinged cable",
            Girder::Continuous,
            Some(Connection::Hinged),
        ),
        (
            "hinged+roller cable",
            Girder::Hinged,
            Some(Connection::Roller),
        ),
        ("hinged, no cable", Girder::Hinged, None),
    ];
    if has("release") {
        for (name, girder, cable) in kinds {
            release(name, &chain(100, girder, cable), 2000, &[0.5, 2.0, 5.0]);
        }
        return;
    }
    if has("estimates") {
        // The estimates alone (no solve), for refitting against a table measured before.
        for (name, girder, cable) in kinds {
            for n in [3, 10, 30, 100] {
                let b = chain(n, girder, cable);
                for k in [10, 200, 2000] {
                    let limit = ModeLimit {
                        max_modes: Some(k),
                        max_omega: None,
                    };
                    let est = modes_seconds(&b, Theory::default(), limit, 0).expect("an estimate");
                    println!("{name} | {n} | {k} | {est:.3}");
                }
            }
        }
        return;
    }
    let spans: &[usize] = if quick { &[3, 30] } else { &[3, 10, 30, 100] };
    let counts: &[usize] = if quick { &[10, 200] } else { &[10, 200, 2000] };
    println!("bridge | spans | modes (found) | estimate s | measured s | ratio");
    for (name, girder, cable) in kinds {
        for &n in spans {
            let b = chain(n, girder, cable);
            for &k in counts {
                row(name, &b, k, phases);
            }
        }
    }
}
