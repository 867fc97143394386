//! Trains of axle loads: the ten HSLM-A trains of EN 1991-2 Annex E (Table E.1) built in, units,
//! and the envelope over trains and speeds with the critical train and speed.
//!
//! The HSLM data (`data/hslm-a.csv`, a copy of the project's reference file) are in kN and m;
//! they may only be combined with a bridge that states its force unit (the API contract:
//! units are never mixed silently). Lengths of such a bridge are taken in metres.

use super::modes::Mode;
use super::response::{
    Axle, MeasuringPoint, MovingLoad, Prepared, Response, ResponseError, ResponseOptions,
    check_axles, maxima_at_speed, response_cost,
};
use crate::model::{Bridge, Theory};
use rayon::prelude::*;
use std::sync::OnceLock;

/// A force unit a bridge can state (`force_unit`), for combining it with built-in data in kN.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ForceUnit {
    /// Newton.
    Newton,
    /// Kilonewton.
    KiloNewton,
    /// Meganewton.
    MegaNewton,
    /// Tonne-force (9.80665 kN), the paper's unit.
    TonneForce,
}

impl ForceUnit {
    /// Parses `"N"`, `"kN"`, `"MN"`, `"tf"` (case-insensitive; also "t").
    pub fn parse(s: &str) -> Option<ForceUnit> {
        match s.trim().to_ascii_lowercase().as_str() {
            "n" | "newton" => Some(ForceUnit::Newton),
            "kn" | "kilonewton" => Some(ForceUnit::KiloNewton),
            "mn" | "meganewton" => Some(ForceUnit::MegaNewton),
            "tf" | "t" | "tonne-force" | "tonf" => Some(ForceUnit::TonneForce),
            _ => None,
        }
    }

    /// The unit in newtons.
    pub fn newtons(self) -> f64 {
        match self {
            ForceUnit::Newton => 1.0,
            ForceUnit::KiloNewton => 1e3,
            ForceUnit::MegaNewton => 1e6,
            ForceUnit::TonneForce => 9806.65,
        }
    }

    /// Factor converting a force in `self` to `to`.
    pub fn to(self, to: ForceUnit) -> f64 {
        self.newtons() / to.newtons()
    }

    /// The force unit the bridge states, or an error explaining that built-in data need it.
    pub fn of_bridge(bridge: &Bridge) -> Result<ForceUnit, ResponseError> {
        match bridge.force_unit() {
            None => Err(ResponseError::Units(
                "built-in data (HSLM trains in kN and m, EN 1991-2 damping by span length in m) need a bridge \
                 that states its force unit (N, kN, MN or tf) with lengths in m"
                    .into(),
            )),
            Some(s) => ForceUnit::parse(s).ok_or_else(|| {
                ResponseError::Units(format!("unknown force unit {s:?}: use N, kN, MN or tf (lengths in m)"))
            }),
        }
    }
}

/// A train: named axles (offsets from the first axle, forces in the unit of the bridge it is
/// used with).
#[derive(Debug, Clone, PartialEq)]
pub struct Train {
    /// Name, e.g. "HSLM-A1".
    pub name: String,
    /// Axles, first at offset 0.
    pub axles: Vec<Axle>,
}

/// The names of the built-in trains: "HSLM-A1" .. "HSLM-A10".
pub fn builtin_names() -> Vec<String> {
    (1..=10).map(|k| format!("HSLM-A{k}")).collect()
}

/// The HSLM-A table (EN 1991-2 Annex E, Table E.1), copied from the project's reference data.
const HSLM_CSV: &str = include_str!("data/hslm-a.csv");

fn hslm_table() -> &'static Vec<Train> {
    static TABLE: OnceLock<Vec<Train>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut trains: Vec<Train> = Vec::new();
        for line in HSLM_CSV.lines() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') || line.starts_with("train") {
                continue;
            }
            let f: Vec<&str> = line.split(',').collect();
            let (name, pos, load) = (f[0], f[2].parse::<f64>(), f[3].parse::<f64>());
            let (Ok(pos), Ok(load)) = (pos, load) else {
                continue;
            };
            if trains.last().is_none_or(|t| t.name != name) {
                trains.push(Train {
                    name: name.to_string(),
                    axles: Vec::new(),
                });
            }
            trains.last_mut().expect("pushed").axles.push(Axle {
                offset: pos,
                force: load,
            });
        }
        trains
    })
}

/// A built-in train by name, in kN and m (as in EN 1991-2 Table E.1).
pub fn builtin_kn(name: &str) -> Option<Train> {
    hslm_table()
        .iter()
        .find(|t| t.name.eq_ignore_ascii_case(name.trim()))
        .cloned()
}

/// A built-in train by name, its forces converted to the bridge's stated force unit; refused
/// when the bridge does not state one.
pub fn builtin_for(bridge: &Bridge, name: &str) -> Result<Train, ResponseError> {
    let unit = ForceUnit::of_bridge(bridge)?;
    let mut t = builtin_kn(name).ok_or_else(|| {
        ResponseError::InvalidLoad(format!(
            "unknown train {name:?}; built in: HSLM-A1 .. HSLM-A10"
        ))
    })?;
    let f = ForceUnit::KiloNewton.to(unit);
    for a in &mut t.axles {
        a.force *= f;
    }
    Ok(t)
}

/// The envelope at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopePoint {
    /// The point.
    pub point: MeasuringPoint,
    /// Largest dynamic deflection (forced phase and free window) over all trains and speeds.
    pub max_deflection: f64,
    /// The train and speed where it occurs.
    pub deflection_train: String,
    /// Speed of the largest deflection.
    pub deflection_speed: f64,
    /// Largest amplification (Eq. 33, percent) and where.
    pub max_amplification: f64,
    /// Train of the largest amplification.
    pub amplification_train: String,
    /// Speed of the largest amplification.
    pub amplification_speed: f64,
    /// Largest acceleration magnitude (when accelerations are asked for; else 0).
    pub max_acceleration: f64,
    /// Train of the largest acceleration.
    pub acceleration_train: String,
    /// Speed of the largest acceleration.
    pub acceleration_speed: f64,
    /// The critical deflection with its speed refined between the grid speeds.
    pub critical_deflection: Critical,
    /// The critical amplification, refined.
    pub critical_amplification: Critical,
    /// The critical acceleration, refined (the grid values when accelerations are not asked
    /// for: all 0).
    pub critical_acceleration: Critical,
}

/// A critical speed of one train: the largest value of a criterion at a point, located between
/// the grid speeds around the grid's arg-max (never below the grid's value).
#[derive(Debug, Clone, PartialEq)]
pub struct Critical {
    /// The train.
    pub train: String,
    /// The critical speed.
    pub speed: f64,
    /// The value there.
    pub value: f64,
    /// The bracket `[lo, hi]` searched (the grid neighbours of the grid's arg-max).
    pub bracket: (f64, f64),
    /// Evaluations spent in the refinement.
    pub evaluations: usize,
}

/// What a critical speed maximises at a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criterion {
    /// The dynamic deflection (forced phase and free window).
    Deflection,
    /// Eq. (33).
    Amplification,
    /// The acceleration peak.
    Acceleration,
}

impl Criterion {
    fn of(self, r: &Response, p: usize) -> f64 {
        let pr = &r.points[p];
        match self {
            Criterion::Deflection => pr.dynamic_max.value.max(pr.free_max.value),
            Criterion::Amplification => pr.amplification,
            Criterion::Acceleration => pr.acceleration.map_or(0.0, |a| a.peak),
        }
    }
}

/// `table[t][k][p]`: a criterion's value for train `t` at speed `k` at point `p`.
type Table = Vec<Vec<Vec<f64>>>;

/// `(t, k, value)` of the largest `table[t][k][p]` (the first on ties).
fn argmax(table: &Table, p: usize) -> (usize, usize, f64) {
    let mut best = (0, 0, f64::NEG_INFINITY);
    for (t, row) in table.iter().enumerate() {
        for (k, v) in row.iter().enumerate() {
            if v[p] > best.2 {
                best = (t, k, v[p]);
            }
        }
    }
    best
}

/// Relative speed tolerance of the refinement (of the bracket's width).
pub const CRITICAL_SPEED_TOLERANCE: f64 = 1e-4;

/// Golden-section search for the maximum of `f` on `[lo, hi]`, knowing `f(mid) = f_mid` for a
/// grid point `mid` inside: returns the best `(x, f(x), evaluations)` seen, never worse than
/// the grid point. The bracket first gets 4 interior samples, so a peak narrower than the grid
/// step is caught even when the curve is not unimodal over the whole bracket.
fn maximise<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    lo: f64,
    hi: f64,
    mid: f64,
    f_mid: f64,
    tol: f64,
) -> Result<(f64, f64, usize), E> {
    let mut evals = 0;
    let mut best = (mid, f_mid);
    // Coarse pass: the ends and two points in each half.
    let mut grid = vec![
        lo,
        lo + (mid - lo) / 3.0,
        lo + 2.0 * (mid - lo) / 3.0,
        mid + (hi - mid) / 3.0,
        mid + 2.0 * (hi - mid) / 3.0,
        hi,
    ];
    grid.dedup();
    let mut xs = vec![(mid, f_mid)];
    for x in grid.into_iter().filter(|&x| x != mid) {
        let y = f(x)?;
        evals += 1;
        xs.push((x, y));
        if y > best.1 {
            best = (x, y);
        }
    }
    xs.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Golden section in the neighbours of the best sample.
    let i = xs.iter().position(|p| p.0 == best.0).unwrap_or(0);
    let (mut a, mut b) = (xs[i.saturating_sub(1)].0, xs[(i + 1).min(xs.len() - 1)].0);
    const R: f64 = 0.618_033_988_749_894_9;
    let mut c = b - R * (b - a);
    let mut d = a + R * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    evals += 2;
    while (b - a) > tol && evals < 200 {
        if fc > best.1 {
            best = (c, fc);
        }
        if fd > best.1 {
            best = (d, fd);
        }
        if fc >= fd {
            (b, d, fd) = (d, c, fc);
            c = b - R * (b - a);
            fc = f(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + R * (b - a);
            fd = f(d)?;
        }
        evals += 1;
    }
    for (x, y) in [(c, fc), (d, fd)] {
        if y > best.1 {
            best = (x, y);
        }
    }
    Ok((best.0, best.1, evals))
}

/// The envelope over trains and speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// The speeds.
    pub speeds: Vec<f64>,
    /// Train names, in order.
    pub trains: Vec<String>,
    /// `deflection[t][k][p]`: dynamic maximum of train `t` at speed `k` at point `p`.
    pub deflection: Vec<Vec<Vec<f64>>>,
    /// `acceleration[t][k][p]`: acceleration peak (0 when not asked for).
    pub acceleration: Vec<Vec<Vec<f64>>>,
    /// One entry per point.
    pub points: Vec<EnvelopePoint>,
}

/// The envelope of the response over trains and speeds (parallel over trains x speeds): for
/// every point the largest dynamic deflection (forced phase or free window), amplification and
/// acceleration (when `options.accelerations`), with the critical train and speed.
pub fn envelope(
    bridge: &Bridge,
    theory: &Theory,
    modes: &[Mode],
    trains: &[Train],
    speeds: &[f64],
    points: &[MeasuringPoint],
    options: &ResponseOptions,
) -> Result<Envelope, ResponseError> {
    if trains.is_empty() || speeds.is_empty() {
        return Err(ResponseError::InvalidLoad(
            "give at least one train and one speed".into(),
        ));
    }
    for t in trains {
        check_axles(&t.axles)?;
    }
    if let Some(v) = speeds.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(ResponseError::InvalidSpeed(*v));
    }
    let axles: usize = trains.iter().map(|t| t.axles.len()).max().unwrap_or(1);
    let cost = response_cost(
        modes.len(),
        axles,
        speeds.len() * trains.len(),
        points.len(),
        options.samples,
    );
    if cost > options.cost_limit {
        return Err(ResponseError::TooExpensive {
            cost,
            limit: options.cost_limit,
        });
    }
    let prep = Prepared::new(bridge, theory, modes, points, &options.damping)?;
    let statics: Vec<_> = trains
        .iter()
        .map(|t| prep.static_maxima(&t.axles, prep.static_samples().max(options.samples)))
        .collect();
    let jobs: Vec<(usize, usize)> = (0..trains.len())
        .flat_map(|t| (0..speeds.len()).map(move |k| (t, k)))
        .collect();
    options.progress.plan(jobs.len() as u64);
    let results: Vec<Result<Response, ResponseError>> = jobs
        .par_iter()
        .map(|&(t, k)| {
            let load = MovingLoad {
                axles: trains[t].axles.clone(),
                speed: speeds[k],
            };
            maxima_at_speed(&prep, &load, options, &statics[t])
        })
        .collect();
    let np = points.len();
    let mut deflection = vec![vec![vec![0.0; np]; speeds.len()]; trains.len()];
    let mut acceleration = vec![vec![vec![0.0; np]; speeds.len()]; trains.len()];
    let mut amplification = vec![vec![vec![0.0; np]; speeds.len()]; trains.len()];
    for (&(t, k), r) in jobs.iter().zip(results) {
        let r = r?;
        for p in 0..r.points.len() {
            deflection[t][k][p] = Criterion::Deflection.of(&r, p);
            amplification[t][k][p] = Criterion::Amplification.of(&r, p);
            acceleration[t][k][p] = Criterion::Acceleration.of(&r, p);
        }
    }
    // The grid's arg-max, then its refinement, of every point's three criteria, in parallel.
    let criteria = [
        (Criterion::Deflection, &deflection),
        (Criterion::Amplification, &amplification),
        (Criterion::Acceleration, &acceleration),
    ];
    let tasks: Vec<(usize, usize)> = (0..np).flat_map(|p| (0..3).map(move |c| (p, c))).collect();
    let refined: Vec<Result<Critical, ResponseError>> = tasks
        .par_iter()
        .map(|&(p, c)| {
            let (criterion, data) = criteria[c];
            let (t, k, grid) = argmax(data, p);
            let lo = speeds[k.saturating_sub(1)];
            let hi = speeds[(k + 1).min(speeds.len() - 1)];
            let skip = lo == hi || (criterion == Criterion::Acceleration && !options.accelerations);
            if skip {
                return Ok(Critical {
                    train: trains[t].name.clone(),
                    speed: speeds[k],
                    value: grid,
                    bracket: (lo, hi),
                    evaluations: 0,
                });
            }
            let eval = |v: f64| -> Result<f64, ResponseError> {
                options.progress.plan(1);
                let load = MovingLoad {
                    axles: trains[t].axles.clone(),
                    speed: v,
                };
                let r = maxima_at_speed(&prep, &load, options, &statics[t])?;
                Ok(criterion.of(&r, p))
            };
            let tol = CRITICAL_SPEED_TOLERANCE * (hi - lo);
            let (speed, value, evaluations) = maximise(eval, lo, hi, speeds[k], grid, tol)?;
            Ok(Critical {
                train: trains[t].name.clone(),
                speed,
                value,
                bracket: (lo, hi),
                evaluations,
            })
        })
        .collect();
    let mut refined = refined.into_iter();
    let mut next = || refined.next().expect("three criteria per point");
    let mut crit = Vec::with_capacity(np);
    for _ in 0..np {
        crit.push([next()?, next()?, next()?]);
    }
    let pts = crit
        .into_iter()
        .enumerate()
        .map(|(p, [cd, ca, cc])| {
            let arg = |data: &Table| {
                let (t, k, v) = argmax(data, p);
                (v, trains[t].name.clone(), speeds[k])
            };
            let (d, dt, ds) = arg(&deflection);
            let (a, at, as_) = arg(&amplification);
            let (c, ct, cs) = arg(&acceleration);
            EnvelopePoint {
                point: points[p],
                max_deflection: d,
                deflection_train: dt,
                deflection_speed: ds,
                max_amplification: a,
                amplification_train: at,
                amplification_speed: as_,
                max_acceleration: c,
                acceleration_train: ct,
                acceleration_speed: cs,
                critical_deflection: cd,
                critical_amplification: ca,
                critical_acceleration: cc,
            }
        })
        .collect();
    Ok(Envelope {
        speeds: speeds.to_vec(),
        trains: trains.iter().map(|t| t.name.clone()).collect(),
        deflection,
        acceleration,
        points: pts,
    })
}

#[cfg(test)]
mod tests {
    use super::maximise;

    /// A smooth peak off the grid point is located to the tolerance; a narrow peak inside the
    /// bracket, away from the grid point, is found through the coarse pass; a monotone function
    /// ends at the bracket's end; the result is never below the grid value.
    #[test]
    fn maximise_finds_the_peak_in_the_bracket() {
        let f = |x: f64| Ok::<f64, ()>(-(x - 0.37) * (x - 0.37));
        let (x, y, n) = maximise(f, 0.0, 1.0, 0.5, f(0.5).unwrap(), 1e-7).unwrap();
        assert!((x - 0.37).abs() < 1e-6, "{x}");
        assert!(y <= 0.0 && y > -1e-12 && n < 60);
        // Narrow peak near 0.8 (width 0.05), grid point at 0.5 where f is tiny.
        let g = |x: f64| Ok::<f64, ()>((-((x - 0.8) / 0.05).powi(2)).exp());
        let (x, y, _) = maximise(g, 0.0, 1.0, 0.5, g(0.5).unwrap(), 1e-7).unwrap();
        assert!((x - 0.8).abs() < 1e-5 && (y - 1.0).abs() < 1e-9, "{x} {y}");
        let h = |x: f64| Ok::<f64, ()>(x);
        let (x, _, _) = maximise(h, 2.0, 3.0, 2.5, 2.5, 1e-9).unwrap();
        assert_eq!(x, 3.0);
        // Grid point at the bracket's end, already the best.
        let k = |x: f64| Ok::<f64, ()>(-x);
        let (x, y, _) = maximise(k, 2.0, 3.0, 2.0, -2.0, 1e-9).unwrap();
        assert_eq!((x, y), (2.0, -2.0));
    }
}
