//! Trains of axle loads: the ten HSLM-A trains of EN 1991-2 Annex E (Table E.1) built in, units,
//! and the envelope over trains and speeds with the critical train and speed.
//!
//! The HSLM data (`data/hslm-a.csv`, a copy of the project's reference file) are in kN and m;
//! they may only be combined with a bridge that states its force unit (the API contract:
//! units are never mixed silently). Lengths of such a bridge are taken in metres.

use super::modes::Mode;
use super::response::{
    Axle, CableForceResponse, Crossing, CrossingOrder, Enveloped, FirstError, MeasuringPoint,
    MovingLoad, Precedence, Prepared, Response, ResponseError, ResponseOptions, RowEnvelope,
    SectionEnvelope, Support, TowerQuantity, TowerTop, brent_min, check_axles, check_patch,
    check_patch_on, envelope_seconds, fold_by_speed, maxima_at_speed, prepare, split_tower_tops,
};
use crate::model::{Bridge, Theory};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::OnceLock;
use std::sync::{Arc, Mutex};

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
    /// The length each axle's force is spread over uniformly (see [`MovingLoad::patch`]).
    pub patch: Option<f64>,
}

impl Train {
    /// The train at speed `v`.
    pub fn at(&self, v: f64) -> MovingLoad {
        MovingLoad {
            axles: self.axles.clone(),
            speed: v,
            patch: self.patch,
        }
    }
}

/// The longitudinal distribution of axle loads by the track (EN 1991-2 6.3.6): what reaches
/// the girder of a point force on the rails. Each part is optional; none is the paper's point
/// force.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Distribution {
    /// By the rail (6.3.6.1, Fig. 6.4): each axle's force `P` over three rail supports `a`
    /// apart, `P/4, P/2, P/4` (length, > 0).
    pub rail_support_spacing: Option<f64>,
    /// By sleepers and ballast (6.3.6.2, Fig. 6.5): each force (each rail support's, with the
    /// rail distribution) spread uniformly over this length (> 0), for example a sleeper's
    /// width plus half the ballast's depth below it (4:1 on either side).
    pub patch_length: Option<f64>,
}

impl Distribution {
    /// The axles as they reach the girder and the patch length each is spread over. With the
    /// rail distribution the load's front is the first rail support's force, `a` ahead of the
    /// leading axle (offsets are from the front).
    pub fn apply(&self, axles: &[Axle]) -> Result<(Vec<Axle>, Option<f64>), ResponseError> {
        check_patch(self.patch_length)?;
        let Some(a) = self.rail_support_spacing else {
            return Ok((axles.to_vec(), self.patch_length));
        };
        if !(a.is_finite() && a > 0.0) {
            return Err(ResponseError::InvalidLoad(format!(
                "the rail support spacing must be a finite number > 0, got {a}"
            )));
        }
        let rail = axles
            .iter()
            .flat_map(|x| {
                [(0.0, 0.25), (a, 0.5), (2.0 * a, 0.25)].map(|(d, share)| Axle {
                    offset: x.offset + d,
                    force: share * x.force,
                })
            })
            .collect();
        Ok((rail, self.patch_length))
    }

    /// A load of `axles` at speed `v` as it reaches the girder.
    pub fn load(&self, axles: &[Axle], v: f64) -> Result<MovingLoad, ResponseError> {
        let (axles, patch) = self.apply(axles)?;
        Ok(MovingLoad {
            axles,
            speed: v,
            patch,
        })
    }

    /// A train as it reaches the girder.
    pub fn train(&self, t: &Train) -> Result<Train, ResponseError> {
        let (axles, patch) = self.apply(&t.axles)?;
        Ok(Train {
            name: t.name.clone(),
            axles,
            patch,
        })
    }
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
                    patch: None,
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

/// A critical speed: the largest value of a criterion at a point, located between the grid
/// speeds around the best of the grid's candidates (never below the grid's arg-max).
#[derive(Debug, Clone, PartialEq)]
pub struct Critical {
    /// The train.
    pub train: String,
    /// The critical speed.
    pub speed: f64,
    /// The value there.
    pub value: f64,
    /// The bracket `[lo, hi]` refined (the grid neighbours of the candidate's grid speed).
    pub bracket: (f64, f64),
    /// Single-speed values this criterion read in the refinement (shared evaluations counted
    /// for each criterion that read them).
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

/// Grid candidates refined per point and criterion: the best local maxima over the speeds of
/// each train, the best few over all trains. A peak that falls between two grid speeds can
/// exceed the grid's arg-max, so its neighbours in the ranking are refined too.
pub const REFINED_CANDIDATES: usize = 3;

/// Interior speeds evaluated in every refined bracket before the criteria are refined one by
/// one (shared by all points and criteria that refine the bracket).
const COARSE: usize = 4;

/// `(t, k)` of the best local maxima over speeds of `table[t][.][p]`, at most
/// [`REFINED_CANDIDATES`], best first; every train contributes its best local maximum first.
fn candidates(table: &Table, p: usize) -> Vec<(usize, usize, f64)> {
    let mut all: Vec<(usize, usize, f64)> = Vec::new();
    for (t, row) in table.iter().enumerate() {
        let n = row.len();
        let mut best: Option<(usize, usize, f64)> = None;
        for k in 0..n {
            let v = row[k][p];
            let left = k == 0 || v >= row[k - 1][p];
            let right = k + 1 == n || v >= row[k + 1][p];
            if left && right && best.is_none_or(|b| v > b.2) {
                best = Some((t, k, v));
            }
        }
        all.extend(best);
    }
    all.sort_by(|a, b| b.2.total_cmp(&a.2));
    all.truncate(REFINED_CANDIDATES);
    all
}

/// The single-speed responses of a refinement, shared by all points and criteria (a speed is
/// computed once however many criteria ask for it).
struct Evaluations<'a> {
    prep: &'a Prepared,
    trains: &'a [Train],
    statics: &'a [Vec<super::response::PointStatics>],
    section_statics: &'a [Vec<super::response::CableStatics>],
    options: &'a ResponseOptions,
    done: Mutex<HashMap<(usize, u64), Arc<Response>>>,
}

impl Evaluations<'_> {
    fn at(&self, t: usize, v: f64) -> Result<Arc<Response>, ResponseError> {
        let key = (t, v.to_bits());
        if let Some(r) = self.done.lock().expect("not poisoned").get(&key) {
            return Ok(r.clone());
        }
        self.options.progress.plan(1);
        let load = self.trains[t].at(v);
        let r = Arc::new(maxima_at_speed(
            self.prep,
            &load,
            self.options,
            &self.statics[t],
            &self.section_statics[t],
        )?);
        self.done
            .lock()
            .expect("not poisoned")
            .insert(key, r.clone());
        Ok(r)
    }

    fn count(&self) -> usize {
        self.done.lock().expect("not poisoned").len()
    }
}

/// The speeds sampled in bracket `[lo, hi]` around the grid speed `mid`: the ends, the grid
/// speed and [`COARSE`] interior speeds.
fn bracket_speeds(lo: f64, mid: f64, hi: f64) -> Vec<f64> {
    let mut v = vec![
        lo,
        lo + (mid - lo) / 3.0,
        lo + 2.0 * (mid - lo) / 3.0,
        mid,
        mid + (hi - mid) / 3.0,
        mid + 2.0 * (hi - mid) / 3.0,
        hi,
    ];
    debug_assert_eq!(v.len(), COARSE + 3);
    v.dedup();
    v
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
    /// What the refinement of the critical speeds spent.
    pub refinement: Refinement,
    /// The sections' envelopes over every train and grid speed
    /// ([`ResponseOptions::sections`]; empty without), with the train and grid speed of each
    /// extreme (not refined between the grid speeds).
    pub sections: SectionEnvelope,
    /// One entry per cable unknown with [`ResponseOptions::cable_force`] (else empty): the
    /// additional horizontal cable force's extremes over every train and grid speed, with the
    /// train and grid speed of each (not refined between the grid speeds), the static extremes
    /// over the trains and the largest Eq. (33).
    pub cable_force: Vec<Enveloped<CableForceResponse>>,
    /// One entry per tower with [`ResponseOptions::tower_tops`] (else empty), each quantity
    /// enveloped as the cable forces are.
    pub tower_tops: Vec<TowerTop<Enveloped<TowerQuantity>>>,
    /// One entry per support with [`ResponseOptions::support_rotations`] (else empty), each
    /// quantity enveloped as the cable forces are.
    pub support_rotations: Vec<Support<Enveloped<TowerQuantity>>>,
}

/// The refinement of an envelope's critical speeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Refinement {
    /// Grid candidates (train, grid speed) whose brackets were refined, over all points and
    /// criteria ([`REFINED_CANDIDATES`] per point and criterion at most, shared).
    pub brackets: usize,
    /// Single-speed crossings computed for the refinement (besides the grid's).
    pub evaluations: usize,
}

/// The grid's crossings folded ([`envelope`]): per train, speed and point the criteria, and
/// the rows' envelopes.
#[derive(Default)]
struct GridEnvelope {
    deflection: Vec<Vec<Vec<f64>>>,
    acceleration: Vec<Vec<Vec<f64>>>,
    amplification: Vec<Vec<Vec<f64>>>,
    sections: SectionEnvelope,
    cable_force: Vec<Enveloped<CableForceResponse>>,
    tower_tops: Vec<TowerTop<Enveloped<TowerQuantity>>>,
    support_rotations: Vec<Support<Enveloped<TowerQuantity>>>,
    error: FirstError,
}

/// The envelope of the response over trains and speeds (parallel over trains x speeds): for
/// every point the largest dynamic deflection (forced phase or free window), amplification and
/// acceleration (when `options.accelerations`), with the critical train and speed; and the
/// envelopes over every train and grid speed of the sections, the cable forces, the tower tops
/// and the support rotations that `options` asks for (tower tops refused without hinged
/// saddles), each extreme with its train and grid speed.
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
        check_patch_on(bridge, t.patch)?;
    }
    if let Some(v) = speeds.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(ResponseError::InvalidSpeed(*v));
    }
    let loads: Vec<MovingLoad> = trains.iter().map(|t| t.at(speeds[0])).collect();
    let cost = envelope_seconds(bridge, modes, points.len(), &loads, speeds, options)?;
    if cost > options.cost_limit {
        return Err(ResponseError::TooExpensive {
            cost,
            limit: options.cost_limit,
        });
    }
    // Only the largest values over both phases matter here (see `free_extremes`).
    let options = &ResponseOptions {
        free_extremes: false,
        ..options.clone()
    };
    let prep = prepare(bridge, theory, modes, points, options)?;
    // The static maxima of every train (speed-independent), in parallel like the crossings,
    // and those of the sections' rows.
    let samples = prep.static_samples();
    let statics: Vec<_> = loads
        .par_iter()
        .map(|l| prep.static_maxima(l, samples, options.moments))
        .collect();
    // The cable-like rows' (sections, cable forces, towers, supports): every train's at once,
    // so that a train's extreme below another's needs no refinement of its own.
    let section_statics = prep.cable_statics_of_loads(&loads, samples);
    let jobs: Vec<(usize, usize)> = (0..trains.len())
        .flat_map(|t| (0..speeds.len()).map(move |k| (t, k)))
        .collect();
    options.progress.plan(jobs.len() as u64);
    // With sections, fastest first: every train at a speed before the next slower one.
    let job_speeds: Vec<f64> = jobs.iter().map(|&(_, k)| speeds[k]).collect();
    let np = points.len();
    let table = vec![vec![vec![0.0; np]; speeds.len()]; trains.len()];
    let order = Precedence::new(speeds);
    // Each crossing folded in as soon as it is done (its sections are never all held).
    let grid = fold_by_speed(
        &job_speeds,
        CrossingOrder::of(&prep),
        |i| {
            let (t, k) = jobs[i];
            let load = loads[t].at_speed(speeds[k]);
            let mut r = maxima_at_speed(&prep, &load, options, &statics[t], &section_statics[t])?;
            split_tower_tops(bridge, &prep, &mut r);
            Ok(r)
        },
        GridEnvelope {
            deflection: table.clone(),
            acceleration: table.clone(),
            amplification: table,
            ..Default::default()
        },
        |g, i, r: Result<Response, ResponseError>| {
            let r = match r {
                Ok(r) => r,
                Err(e) => return g.error.keep(i, e),
            };
            let (t, k) = jobs[i];
            let at = Crossing {
                speed: speeds[k],
                train: t,
            };
            g.sections.add(&r.sections, at, &order);
            g.cable_force.add_rows(&r.cable_force, at, &order);
            g.tower_tops.add_rows(&r.tower_tops, at, &order);
            g.support_rotations
                .add_rows(&r.support_rotations, at, &order);
            for p in 0..r.points.len() {
                g.deflection[t][k][p] = Criterion::Deflection.of(&r, p);
                g.amplification[t][k][p] = Criterion::Amplification.of(&r, p);
                g.acceleration[t][k][p] = Criterion::Acceleration.of(&r, p);
            }
        },
    );
    let GridEnvelope {
        deflection,
        acceleration,
        amplification,
        sections,
        cable_force,
        tower_tops,
        support_rotations,
        error,
    } = grid;
    error.result()?;
    // Refinement: for every point and criterion the best few grid candidates (local maxima of
    // any train), their brackets sampled once for all criteria, then Brent's method around
    // each criterion's best sample.
    let criteria = [
        (Criterion::Deflection, &deflection),
        (Criterion::Amplification, &amplification),
        (Criterion::Acceleration, &acceleration),
    ];
    // The refinement reads only the points: with cable-like rows, its crossings use a
    // preparation without them, marched as a points-only envelope's (only the modes the
    // points need, the free window cut where it provably stays below).
    let points_only = ResponseOptions {
        cable_force: false,
        tower_tops: false,
        support_rotations: false,
        sections: Vec::new(),
        ..options.clone()
    };
    let rows = options.cable_force
        || options.tower_tops
        || options.support_rotations
        || !options.sections.is_empty();
    let point_prep = if rows {
        Some(prepare(bridge, theory, modes, points, &points_only)?)
    } else {
        None
    };
    let no_rows = vec![Vec::new(); trains.len()];
    let (evals_prep, evals_rows, evals_options) = match &point_prep {
        Some(point_prep) => (point_prep, &no_rows, &points_only),
        None => (&prep, &section_statics, options),
    };
    let evals = Evaluations {
        prep: evals_prep,
        trains,
        statics: &statics,
        section_statics: evals_rows,
        options: evals_options,
        done: Mutex::new(HashMap::new()),
    };
    let grid_index: HashMap<(usize, u64), usize> = jobs
        .iter()
        .enumerate()
        .map(|(i, &(t, k))| ((t, speeds[k].to_bits()), i))
        .collect();
    let bracket = |k: usize| {
        (
            speeds[k.saturating_sub(1)],
            speeds[k],
            speeds[(k + 1).min(speeds.len() - 1)],
        )
    };
    let tasks: Vec<(usize, usize)> = (0..np).flat_map(|p| (0..3).map(move |c| (p, c))).collect();
    let active = |c: usize| c != 2 || options.accelerations;
    let mut brackets: Vec<(usize, usize)> = tasks
        .iter()
        .filter(|&&(_, c)| active(c))
        .flat_map(|&(p, c)| {
            candidates(criteria[c].1, p)
                .into_iter()
                .map(|(t, k, _)| (t, k))
        })
        .filter(|&(_, k)| speeds.len() > 1 && bracket(k).0 < bracket(k).2)
        .collect();
    brackets.sort_unstable();
    brackets.dedup();
    let grid_index = &grid_index;
    let coarse: Vec<(usize, f64)> = brackets
        .iter()
        .flat_map(|&(t, k)| {
            let (lo, mid, hi) = bracket(k);
            bracket_speeds(lo, mid, hi)
                .into_iter()
                .filter(move |v| !grid_index.contains_key(&(t, v.to_bits())))
                .map(move |v| (t, v))
        })
        .collect();
    coarse
        .par_iter()
        .map(|&(t, v)| evals.at(t, v).map(|_| ()))
        .collect::<Result<Vec<()>, ResponseError>>()?;
    // A criterion's value at (train, speed): the grid's table or a refinement evaluation.
    let value = |c: usize, p: usize, t: usize, v: f64| -> Result<f64, ResponseError> {
        match grid_index.get(&(t, v.to_bits())) {
            Some(&i) => {
                let (t, k) = jobs[i];
                Ok(criteria[c].1[t][k][p])
            }
            None => Ok(criteria[c].0.of(&*evals.at(t, v)?, p)),
        }
    };
    let refined: Vec<Result<Critical, ResponseError>> = tasks
        .par_iter()
        .map(|&(p, c)| {
            let data = criteria[c].1;
            let (t0, k0, grid) = argmax(data, p);
            let unrefined = Critical {
                train: trains[t0].name.clone(),
                speed: speeds[k0],
                value: grid,
                bracket: (bracket(k0).0, bracket(k0).2),
                evaluations: 0,
            };
            let cands = candidates(data, p);
            if !active(c) || cands.is_empty() {
                return Ok(unrefined);
            }
            // The best sample over every candidate's bracket.
            let mut best = (t0, k0, speeds[k0], grid, 0usize);
            for &(t, k, _) in &cands {
                let (lo, mid, hi) = bracket(k);
                if lo >= hi {
                    continue;
                }
                for v in bracket_speeds(lo, mid, hi) {
                    let y = value(c, p, t, v)?;
                    if y > best.3 {
                        best = (t, k, v, y, 0);
                    }
                }
            }
            let (t, k, vbest, ybest, _) = best;
            let (lo, mid, hi) = bracket(k);
            if lo >= hi {
                return Ok(unrefined);
            }
            // Brent's method between the best sample's neighbours in its bracket.
            let sp = bracket_speeds(lo, mid, hi);
            let i = sp.iter().position(|&v| v == vbest).unwrap_or(0);
            let (a, b) = (sp[i.saturating_sub(1)], sp[(i + 1).min(sp.len() - 1)]);
            let mut error = None;
            let mut spent = 0usize;
            let tol = CRITICAL_SPEED_TOLERANCE * (hi - lo);
            let (mut vr, mut yr) = (vbest, ybest);
            if a < b {
                let (x, fx) = brent_min(
                    &mut |v| {
                        spent += 1;
                        match value(c, p, t, v) {
                            Ok(y) => -y,
                            Err(e) => {
                                error.get_or_insert(e);
                                f64::INFINITY
                            }
                        }
                    },
                    a,
                    b,
                    tol,
                );
                if let Some(e) = error {
                    return Err(e);
                }
                if -fx > yr {
                    (vr, yr) = (x, -fx);
                }
            }
            Ok(Critical {
                train: trains[t].name.clone(),
                speed: vr,
                value: yr,
                bracket: (lo, hi),
                evaluations: spent + cands.len() * (COARSE + 3),
            })
        })
        .collect();
    let mut refined = refined.into_iter();
    let mut next = || refined.next().expect("three criteria per point");
    let mut crit = Vec::with_capacity(np);
    for _ in 0..np {
        crit.push([next()?, next()?, next()?]);
    }
    let refinement = Refinement {
        brackets: brackets.len(),
        evaluations: evals.count(),
    };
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
        refinement,
        sections,
        cable_force,
        tower_tops,
        support_rotations,
    })
}

#[cfg(test)]
mod tests {
    use super::{REFINED_CANDIDATES, bracket_speeds, candidates};

    /// Every train offers its best local maximum over the speeds (interior or at an end), the
    /// best few over all trains are kept, best first.
    #[test]
    fn candidates_are_the_best_local_maxima_of_each_train() {
        // table[t][k][p], one point.
        let table = vec![
            vec![vec![1.0], vec![3.0], vec![2.0], vec![2.5], vec![2.4]],
            vec![vec![0.5], vec![0.4], vec![0.3], vec![0.2], vec![0.9]],
            vec![vec![2.9], vec![2.0], vec![2.8], vec![1.0], vec![1.0]],
            vec![vec![0.1], vec![0.1], vec![0.1], vec![0.1], vec![0.1]],
        ];
        let c = candidates(&table, 0);
        assert_eq!(c.len(), REFINED_CANDIDATES);
        assert_eq!((c[0].0, c[0].1), (0, 1));
        assert_eq!((c[1].0, c[1].1), (2, 0));
        assert_eq!((c[2].0, c[2].1), (1, 4));
        let v = bracket_speeds(40.0, 41.0, 42.0);
        assert_eq!(v.len(), 7);
        assert!(v.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(bracket_speeds(40.0, 40.0, 41.0).len(), 4);
    }
}
