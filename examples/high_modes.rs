//! How much of the peak acceleration (and of the deflection maximum) do the modes above the
//! Timoshenko cut-off carry? The paper's bridge in kN (hinged girder, hinged saddles, tower axial
//! force), 0.5 % damping, 9 points (1/8..7/8 of the main span, the side spans' middles), HSLM-A1
//! and HSLM-A4 at a few speeds; every mode to 30 Hz (EN 1990 A2) against the modes up to the
//! cut-off `omega_c = sqrt(k A G / J)`, `J = w I / (g A)` (the rotary inertia per length), and
//! against the modes up to 15 Hz. `share = 1 - truncated / all` (negative when the truncated
//! sum is the larger). A last section checks the 30 Hz reference against every mode to 45 Hz.
//! `cargo run --release --example high_modes`
use bridge_dynamics::engine::response::{
    Damping, MeasuringPoint, MovingLoad, Response, ResponseOptions, moving_load_response,
};
use bridge_dynamics::engine::trains::builtin_for;
use bridge_dynamics::engine::{Mode, ModeLimit, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
use bridge_dynamics::model::{Bridge, Connection, Girder, Theory};
use std::f64::consts::PI;
use std::time::Instant;

const TRAINS: [&str; 2] = ["HSLM-A1", "HSLM-A4"];
const SPEEDS: [f64; 4] = [45.0, 60.0, 80.0, 100.0];

fn points() -> Vec<(String, MeasuringPoint)> {
    let mut pts: Vec<(String, MeasuringPoint)> = (1..8)
        .map(|k| {
            (
                format!("S2 {k}/8"),
                MeasuringPoint {
                    span: 1,
                    x: 770.0 * k as f64 / 8.0,
                },
            )
        })
        .collect();
    pts.push(("S1 1/2".into(), MeasuringPoint { span: 0, x: 125.0 }));
    pts.push(("S3 1/2".into(), MeasuringPoint { span: 2, x: 125.0 }));
    pts
}

fn modes_to(b: &Bridge, th: Theory, omega: f64) -> Vec<Mode> {
    natural_modes(
        b,
        th,
        ModeLimit {
            max_modes: None,
            max_omega: Some(omega),
        },
    )
    .expect("modes")
    .modes
}

/// Peak acceleration `max(|max|, |min|)` at each point.
fn accelerations(r: &Response) -> Vec<f64> {
    r.points
        .iter()
        .map(|p| p.acceleration.expect("accelerations asked for").peak)
        .collect()
}

/// Largest dynamic deflection (downward), forced phase or free window, at each point.
fn deflections(r: &Response) -> Vec<f64> {
    r.points
        .iter()
        .map(|p| p.dynamic_max.value.max(p.free_max.value))
        .collect()
}

fn share(part: f64, all: f64) -> f64 {
    if all == 0.0 { 0.0 } else { 1.0 - part / all }
}

/// One row: train, point, speed and the three values.
struct Row {
    train: &'static str,
    point: usize,
    speed: f64,
    all: f64,
    cut: f64,
    hz15: f64,
}

fn print_table(title: &str, unit: &str, labels: &[String], rows: &[Row]) {
    println!("\n## {title}\n");
    println!(
        "{:<8} {:<7} {:>5} {:>12} {:>12} {:>8} {:>12} {:>8}",
        "train", "point", "v", "all 30 Hz", "<= omega_c", "share", "<= 15 Hz", "share"
    );
    println!(
        "{:<8} {:<7} {:>5} {:>12} {:>12} {:>8} {:>12} {:>8}",
        "", "", "m/s", unit, unit, "%", unit, "%"
    );
    for r in rows {
        println!(
            "{:<8} {:<7} {:>5.0} {:>12.5e} {:>12.5e} {:>8.2} {:>12.5e} {:>8.2}",
            r.train,
            labels[r.point],
            r.speed,
            r.all,
            r.cut,
            100.0 * share(r.cut, r.all),
            r.hz15,
            100.0 * share(r.hz15, r.all)
        );
    }
    summary(labels, rows, ["all 30 Hz", "omega_c", "15 Hz"]);
}

fn range(it: impl Iterator<Item = f64>) -> (f64, f64) {
    it.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    })
}

/// Ranges and means of the shares; `names`: the reference set and the two truncations.
fn summary(labels: &[String], rows: &[Row], names: [&str; 3]) {
    let [all, a, b] = names;
    let pct = |r: &Row, x: f64| 100.0 * share(x, r.all);
    let (lo, hi) = range(rows.iter().map(|r| pct(r, r.cut)));
    let (lo15, hi15) = range(rows.iter().map(|r| pct(r, r.hz15)));
    println!("\nshare above {a}: {lo:.2} % .. {hi:.2} %; above {b}: {lo15:.2} % .. {hi15:.2} %");
    let mean = |f: &dyn Fn(&Row) -> bool, g: &dyn Fn(&Row) -> f64| {
        let v: Vec<f64> = rows.iter().filter(|r| f(r)).map(g).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    println!("by point (over trains and speeds): mean / max share above {a}, mean share above {b}");
    for (i, l) in labels.iter().enumerate() {
        let (_, hi) = range(rows.iter().filter(|r| r.point == i).map(|r| pct(r, r.cut)));
        println!(
            "  {l:<7} {:>7.2} % {:>7.2} % {:>7.2} %",
            mean(&|r| r.point == i, &|r| pct(r, r.cut)),
            hi,
            mean(&|r| r.point == i, &|r| pct(r, r.hz15)),
        );
    }
    println!("by train and speed (over points): mean / max share above {a}, mean share above {b}");
    for t in TRAINS {
        for v in SPEEDS {
            let sel = |r: &Row| r.train == t && r.speed == v;
            let (_, hi) = range(rows.iter().filter(|r| sel(r)).map(|r| pct(r, r.cut)));
            println!(
                "  {t:<8} {v:>5.0} {:>7.2} % {:>7.2} % {:>7.2} %",
                mean(&sel, &|r| pct(r, r.cut)),
                hi,
                mean(&sel, &|r| pct(r, r.hz15)),
            );
        }
    }
    if let Some(top) = rows
        .iter()
        .max_by(|a, b| pct(a, a.cut).total_cmp(&pct(b, b.cut)))
    {
        println!(
            "largest share above {a}: {:.2} % at {} {} {:.0} m/s ({all} {:.5e}, <= {a} {:.5e})",
            pct(top, top.cut),
            top.train,
            labels[top.point],
            top.speed,
            top.all,
            top.cut
        );
    }
}

fn main() {
    let t0 = Instant::now();
    let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
    let th = Theory::default();
    let g = b.gravity();

    println!("# Modes above the Timoshenko cut-off: share of the peaks (Innoshima in kN)\n");
    println!(
        "hinged girder, hinged saddles, N = {INNOSHIMA_TOWER_FORCE} tf; damping 0.5 %; Theory::default()"
    );
    // omega_c = sqrt(k A G / J), J = w I / (g A) per span.
    let mut omega_c = f64::INFINITY;
    for (i, s) in b.spans().iter().enumerate() {
        let j = s.dead_load * s.moment_of_inertia / (g * s.area);
        let w = (s.shear_stiffness() / j).sqrt();
        println!(
            "span {}: k A G = {:.6e} kN, J = w I / (g A) = {:.6e} t m, omega_c = {:.4} rad/s ({:.4} Hz)",
            i + 1,
            s.shear_stiffness(),
            j,
            w,
            w / (2.0 * PI)
        );
        omega_c = omega_c.min(w);
    }
    let omega_30 = 2.0 * PI * 30.0;
    let omega_15 = 2.0 * PI * 15.0;
    let all = modes_to(&b, th, omega_30);
    let cut = modes_to(&b, th, omega_c);
    let hz15 = modes_to(&b, th, omega_15);
    // The convergence check of the reference: every mode to 45 Hz.
    let hz45 = modes_to(&b, th, 2.0 * PI * 45.0);
    // The truncated sets are the leading modes of the larger ones.
    for m in [&cut, &hz15, &all] {
        assert!(
            m.iter()
                .zip(&hz45)
                .all(|(a, b)| (a.omega - b.omega).abs() <= 1e-9 * b.omega)
        );
    }
    println!(
        "cut-off used: omega_c = {:.4} rad/s ({:.4} Hz), the smallest over the spans (main span)",
        omega_c,
        omega_c / (2.0 * PI)
    );
    println!(
        "modes: {} to 30 Hz (last {:.3} Hz); {} up to omega_c (last {:.3} Hz), {} above; {} up to 15 Hz (last {:.3} Hz)",
        all.len(),
        all.last().unwrap().frequency(),
        cut.len(),
        cut.last().unwrap().frequency(),
        all.len() - cut.len(),
        hz15.len(),
        hz15.last().unwrap().frequency()
    );
    println!(
        "convergence check: {} modes to 45 Hz (last {:.3} Hz)",
        hz45.len(),
        hz45.last().unwrap().frequency()
    );

    let pts = points();
    let labels: Vec<String> = pts.iter().map(|p| p.0.clone()).collect();
    let mp: Vec<MeasuringPoint> = pts.iter().map(|p| p.1).collect();
    let opts = ResponseOptions {
        histories: false,
        accelerations: true,
        damping: Damping::Ratio(0.005),
        cost_limit: f64::MAX,
        ..Default::default()
    };
    let mut acc = Vec::new();
    let mut defl = Vec::new();
    // The same against the modes to 45 Hz: shares above 30 Hz and above omega_c.
    let mut acc45 = Vec::new();
    let mut defl45 = Vec::new();
    for t in TRAINS {
        let axles = builtin_for(&b, t).expect("built-in train").axles;
        for v in SPEEDS {
            let load = MovingLoad {
                patch: None,
                axles: axles.clone(),
                speed: v,
            };
            let run = |m: &[Mode]| moving_load_response(&b, &th, m, &load, &mp, &opts).unwrap();
            let (ra, rc, r15, r45) = (run(&all), run(&cut), run(&hz15), run(&hz45));
            let (aa, ac, a15) = (accelerations(&ra), accelerations(&rc), accelerations(&r15));
            let (da, dc, d15) = (deflections(&ra), deflections(&rc), deflections(&r15));
            let (a45, d45) = (accelerations(&r45), deflections(&r45));
            for i in 0..mp.len() {
                acc45.push(Row {
                    train: t,
                    point: i,
                    speed: v,
                    all: a45[i],
                    cut: aa[i],
                    hz15: ac[i],
                });
                defl45.push(Row {
                    train: t,
                    point: i,
                    speed: v,
                    all: d45[i],
                    cut: da[i],
                    hz15: dc[i],
                });
                acc.push(Row {
                    train: t,
                    point: i,
                    speed: v,
                    all: aa[i],
                    cut: ac[i],
                    hz15: a15[i],
                });
                defl.push(Row {
                    train: t,
                    point: i,
                    speed: v,
                    all: da[i],
                    cut: dc[i],
                    hz15: d15[i],
                });
            }
        }
    }
    print_table("Peak acceleration |a| (m/s^2)", "m/s^2", &labels, &acc);
    print_table(
        "Deflection maximum (m, downward, forced phase or free window)",
        "m",
        &labels,
        &defl,
    );
    println!("\n## Convergence of the 30 Hz reference: against every mode to 45 Hz\n");
    println!("(share = 1 - truncated / 45 Hz; the tables above take the 30 Hz sum as the whole)");
    let names = ["45 Hz", "30 Hz", "omega_c"];
    println!("\n### Peak acceleration");
    summary(&labels, &acc45, names);
    println!("\n### Deflection maximum");
    summary(&labels, &defl45, names);
    eprintln!("done in {:.2} s", t0.elapsed().as_secs_f64());
}
