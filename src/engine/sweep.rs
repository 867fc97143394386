//! The amplification factor of Eq. (33) against speed or against the speed parameter `alpha` of
//! Eq. (34), for several measuring points at once, in parallel over speeds (rayon), with the
//! modes computed once by the caller.
//!
//! Eq. (34) as read in the paper notes: `alpha = mu_r(omega_1) v / (L_r omega_1)`, `omega_1` the
//! lowest circular frequency, `mu_r(omega_1) = sqrt(-kappa_2)` of span `r`'s wave parameters at
//! `omega_1` (Table 1's `mu`), `L_r` its length. For a simply supported span `mu = pi` and
//! `alpha = pi v / (L omega_1)`. `alpha = 0` is the static case: `delta = 0` by definition.

use super::modes::Mode;
use super::response::{
    Crossing, CrossingOrder, FirstError, MeasuringPoint, MovingLoad, Precedence, ResponseError,
    ResponseOptions, SectionEnvelope, check_axles, check_patch_on, fold_by_speed, maxima_at_speed,
    prepare_load, sections_static_case, sweep_seconds,
};
use crate::model::{Bridge, Theory};

/// A sweep's crossings folded: the sections' envelope and each speed's values.
#[derive(Default)]
struct SweepFold {
    sections: SectionEnvelope,
    per_speed: Vec<Option<SpeedValues>>,
    error: FirstError,
}

/// One speed's values in a sweep: per point its amplification, dynamic and free maxima; per
/// cable-like row its maximum, minimum and amplification.
struct SpeedValues {
    points: Vec<[f64; 3]>,
    cables: Vec<(f64, f64, Option<f64>)>,
}

/// The speeds of a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedGrid {
    /// Speeds `from, from + step, ..., to` (both included, `0 < from <= to`, `step > 0`).
    Speeds {
        /// First speed.
        from: f64,
        /// Last speed.
        to: f64,
        /// Step.
        step: f64,
    },
    /// Speed parameters `alpha` of Eq. (34) (`0 <= from <= to`, `step > 0`), taken in span
    /// `span` (0-based).
    Alpha {
        /// First alpha (may be 0: the static case).
        from: f64,
        /// Last alpha.
        to: f64,
        /// Step.
        step: f64,
        /// The span `r` of Eq. (34), 0-based.
        span: usize,
    },
}

/// The paper's diagrams (Figs. 9-12): `0 <= alpha <= 0.40` in steps of 0.0025 (161 speeds).
pub fn paper_alpha_grid(span: usize) -> SpeedGrid {
    SpeedGrid::Alpha {
        from: 0.0,
        to: 0.40,
        step: 0.0025,
        span,
    }
}

/// Statement of the definition of alpha used, for the record.
pub const ALPHA_DEFINITION: &str = "alpha = mu_r(omega_1) v / (L_r omega_1) (Eq. 34 as read in the paper notes): \
omega_1 the lowest circular frequency of the modes used, mu_r = sqrt(-kappa_2) of span r at omega_1 \
(Table 1's mu), L_r that span's length; pi v / (L omega_1) for a simply supported span";

/// One point's results along the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// The point.
    pub point: MeasuringPoint,
    /// Eq. (33) in percent at each speed (0 at alpha = 0).
    pub amplification: Vec<f64>,
    /// Maximum dynamic deflection in the forced phase at each speed (the static maximum at 0).
    pub dynamic_max: Vec<f64>,
    /// Maximum deflection over the free window at each speed (0 at speed 0).
    pub free_max: Vec<f64>,
    /// Maximum of the static modal curve (independent of the speed).
    pub static_max: f64,
    /// Maximum of the exact static curve.
    pub static_exact_max: f64,
}

/// A sweep over speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Speeds (0 where alpha = 0).
    pub speed: Vec<f64>,
    /// `alpha` of Eq. (34) at each speed (in span `alpha_span`).
    pub alpha: Vec<f64>,
    /// The span (0-based) alpha is defined in.
    pub alpha_span: usize,
    /// `alpha / v`: `mu_r(omega_1) / (L_r omega_1)`.
    pub alpha_per_speed: f64,
    /// The definition of alpha ([`ALPHA_DEFINITION`]).
    pub alpha_definition: &'static str,
    /// One entry per point, in order.
    pub points: Vec<SweepPoint>,
    /// One entry per cable unknown with [`ResponseOptions::cable_force`] (else empty).
    pub cable_force: Vec<SweepCable>,
    /// One entry per tower with [`ResponseOptions::tower_tops`] (else empty).
    pub tower_tops: Vec<SweepTower>,
    /// The sections' envelopes over the speeds ([`ResponseOptions::sections`]; empty
    /// without), with the speed of each extreme (`train` 0); speed 0 counts as the static case.
    pub sections: SectionEnvelope,
    /// One entry per support with [`ResponseOptions::support_rotations`] (else empty): each
    /// quantity as a [`SweepCable`] (`unknown` its row in the dense product).
    pub support_rotations: Vec<crate::engine::response::Support<SweepCable>>,
}

/// One tower top's results along the sweep (see [`super::response::TowerTopResponse`]): each
/// quantity as a [`SweepCable`] (`unknown` the tower, 0-based).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTower {
    /// The tower (0-based), in [`Bridge::towers`]' order (the backstays' towers included).
    pub tower: usize,
    /// The support it stands on: 0 = left abutment, ..., n = right abutment.
    pub support: usize,
    /// Horizontal displacement of the top, positive to the right.
    pub displacement: SweepCable,
    /// Horizontal force on the top, `H_p,right - H_p,left` (an absent side 0), positive to the
    /// right.
    pub force: SweepCable,
    /// Base moment, signed as the force.
    pub base_moment: SweepCable,
}

impl SweepCable {
    /// `s` times the values (`s > 0`; the amplification stays).
    fn scaled(&self, unknown: usize, s: f64) -> SweepCable {
        let times = |v: &[f64]| v.iter().map(|y| y * s).collect();
        SweepCable {
            unknown,
            max: times(&self.max),
            min: times(&self.min),
            amplification: self.amplification.clone(),
            static_max: self.static_max * s,
            static_min: self.static_min * s,
            static_exact_max: self.static_exact_max * s,
            static_exact_min: self.static_exact_min * s,
        }
    }
}

/// One cable force's results along the sweep (see [`super::response::CableForceResponse`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCable {
    /// The cable unknown (0-based): 0 for roller saddles, the span index for hinged ones.
    pub unknown: usize,
    /// Largest `H_p` at each speed, over the forced phase and the free window (the static
    /// modal maximum at speed 0).
    pub max: Vec<f64>,
    /// Smallest `H_p` at each speed (the static modal minimum at speed 0).
    pub min: Vec<f64>,
    /// Eq. (33) in percent at each speed on the side of the larger static magnitude (0 at
    /// speed 0); `None` where that static extreme is 0.
    pub amplification: Option<Vec<f64>>,
    /// Static modal maximum and minimum (same modes).
    pub static_max: f64,
    /// See `static_max`.
    pub static_min: f64,
    /// Exact static maximum and minimum (influence line).
    pub static_exact_max: f64,
    /// See `static_exact_max`.
    pub static_exact_min: f64,
}

/// `mu_r(omega_1) / (L_r omega_1)`: alpha per unit speed (Eq. 34) in span `span` (0-based).
pub fn alpha_per_speed(bridge: &Bridge, theory: &Theory, omega1: f64, span: usize) -> f64 {
    let s = &bridge.spans()[span];
    let w = super::span::WaveParameters::new(
        s,
        bridge.gravity(),
        bridge.span_cable_tension(span),
        theory,
        omega1,
    );
    let mu = (-w.kappa[1]).max(0.0).sqrt();
    mu / (s.length * omega1)
}

/// The speeds of a grid (`alpha` converted with [`alpha_per_speed`] when needed): returns
/// `(speeds, alphas, alpha_span, alpha_per_speed)`; errors on an empty or invalid grid.
pub fn grid_speeds(
    bridge: &Bridge,
    theory: &Theory,
    modes: &[Mode],
    grid: &SpeedGrid,
) -> Result<(Vec<f64>, Vec<f64>, usize, f64), ResponseError> {
    let omega1 = modes.iter().map(|m| m.omega).fold(f64::INFINITY, f64::min);
    if modes.is_empty() {
        return Err(ResponseError::NoModes);
    }
    let (from, to, step, span) = match *grid {
        SpeedGrid::Speeds { from, to, step } => (from, to, step, 0),
        SpeedGrid::Alpha {
            from,
            to,
            step,
            span,
        } => (from, to, step, span),
    };
    if span >= bridge.spans().len() {
        return Err(ResponseError::InvalidOptions(format!(
            "alpha span {} does not exist",
            span + 1
        )));
    }
    if !(from.is_finite()
        && to.is_finite()
        && step.is_finite()
        && step > 0.0
        && from <= to
        && from >= 0.0)
    {
        return Err(ResponseError::InvalidOptions(format!(
            "need 0 <= from <= to and step > 0, got from {from}, to {to}, step {step}"
        )));
    }
    if matches!(grid, SpeedGrid::Speeds { .. }) && from <= 0.0 {
        return Err(ResponseError::InvalidSpeed(from));
    }
    // Both ends included: count with a relative slack of 1e-9 steps.
    let count = ((to - from) / step + 1e-9).floor() as usize + 1;
    if count > 1_000_000 {
        return Err(ResponseError::InvalidOptions(format!(
            "{count} speeds is too many"
        )));
    }
    let values: Vec<f64> = (0..count).map(|k| from + k as f64 * step).collect();
    let aps = alpha_per_speed(bridge, theory, omega1, span);
    if !(aps.is_finite() && aps > 0.0) {
        return Err(ResponseError::InvalidOptions(
            "alpha is undefined in this span (mu = 0)".into(),
        ));
    }
    Ok(match grid {
        SpeedGrid::Speeds { .. } => {
            let alphas = values.iter().map(|v| v * aps).collect();
            (values, alphas, span, aps)
        }
        SpeedGrid::Alpha { .. } => {
            let speeds = values.iter().map(|a| a / aps).collect();
            (speeds, values, span, aps)
        }
    })
}

/// Eq. (33) against speed or alpha at several points, in parallel over the speeds. `load` gives
/// the axles (its speed is ignored). Histories are never returned here. The static maxima are
/// computed once; at speed 0 (alpha = 0) the amplification is 0 by definition and the dynamic
/// maximum is the static one.
pub fn sweep(
    bridge: &Bridge,
    theory: &Theory,
    modes: &[Mode],
    grid: &SpeedGrid,
    load: &MovingLoad,
    points: &[MeasuringPoint],
    options: &ResponseOptions,
) -> Result<Sweep, ResponseError> {
    check_axles(&load.axles)?;
    check_patch_on(bridge, load.patch)?;
    let (speeds, alphas, alpha_span, aps) = grid_speeds(bridge, theory, modes, grid)?;
    let cost = sweep_seconds(bridge, modes, points.len(), load, &speeds, options)?;
    if cost > options.cost_limit {
        return Err(ResponseError::TooExpensive {
            cost,
            limit: options.cost_limit,
        });
    }
    let (prep, statics, cable_statics) =
        prepare_load(bridge, theory, modes, load, points, options)?;
    options
        .progress
        .plan(speeds.iter().filter(|&&v| v != 0.0).count() as u64);
    let order = Precedence::new(&speeds);
    // Each crossing folded in as soon as it is done (its sections are never all held); the
    // points' and the cable forces' values per speed kept in their slots.
    let folded = fold_by_speed(
        &speeds,
        CrossingOrder::of(&prep),
        |i| {
            let v = speeds[i];
            if v == 0.0 {
                Ok(None)
            } else {
                maxima_at_speed(&prep, &load.at_speed(v), options, &statics, &cable_statics)
                    .map(Some)
            }
        },
        SweepFold {
            per_speed: (0..speeds.len()).map(|_| None).collect(),
            ..Default::default()
        },
        |f, i, r| match r {
            Err(e) => f.error.keep(i, e),
            Ok(None) => {}
            Ok(Some(r)) => {
                let at = Crossing {
                    speed: speeds[i],
                    train: 0,
                };
                f.sections.add(&r.sections, at, &order);
                f.per_speed[i] = Some(SpeedValues {
                    points: r
                        .points
                        .iter()
                        .map(|p| [p.amplification, p.dynamic_max.value, p.free_max.value])
                        .collect(),
                    cables: r
                        .cable_force
                        .iter()
                        .map(|c| (c.max.value, c.min.value, c.amplification))
                        .collect(),
                });
            }
        },
    );
    folded.error.result()?;
    let (per_speed, mut sections) = (folded.per_speed, folded.sections);
    let mut out: Vec<SweepPoint> = points
        .iter()
        .zip(&statics)
        .map(|(p, s)| {
            let ((_, sm), (_, se)) = s.deflection;
            SweepPoint {
                point: *p,
                amplification: Vec::with_capacity(speeds.len()),
                dynamic_max: Vec::with_capacity(speeds.len()),
                free_max: Vec::with_capacity(speeds.len()),
                static_max: sm,
                static_exact_max: se,
            }
        })
        .collect();
    // The sections' rows follow the cable forces' and the towers' (see `prepare_load`).
    let mut cables: Vec<SweepCable> = cable_statics[..prep.sections_from()]
        .iter()
        .enumerate()
        .map(|(c, [((_, smax), (_, emax)), ((_, smin), (_, emin))])| {
            let side = smax.abs() >= smin.abs();
            let static_side = if side { *smax } else { *smin };
            SweepCable {
                unknown: c,
                max: Vec::with_capacity(speeds.len()),
                min: Vec::with_capacity(speeds.len()),
                amplification: (static_side != 0.0).then(|| Vec::with_capacity(speeds.len())),
                static_max: *smax,
                static_min: *smin,
                static_exact_max: *emax,
                static_exact_min: *emin,
            }
        })
        .collect();
    // The static case from the statics every crossing shares (the envelope's).
    if !sections.sections.is_empty() && per_speed.iter().any(Option::is_none) {
        let still = sections_static_case(&sections.sections);
        sections.add(
            &still,
            Crossing {
                speed: 0.0,
                train: 0,
            },
            &order,
        );
    }
    for values in per_speed {
        match values {
            None => {
                for sp in &mut out {
                    sp.amplification.push(0.0);
                    sp.dynamic_max.push(sp.static_max);
                    sp.free_max.push(0.0);
                }
                for c in &mut cables {
                    c.max.push(c.static_max);
                    c.min.push(c.static_min);
                    if let Some(a) = &mut c.amplification {
                        a.push(0.0);
                    }
                }
            }
            Some(values) => {
                for (sp, [amplification, dynamic, free]) in out.iter_mut().zip(values.points) {
                    sp.amplification.push(amplification);
                    sp.dynamic_max.push(dynamic);
                    sp.free_max.push(free);
                }
                for (c, (max, min, amplification)) in cables.iter_mut().zip(values.cables) {
                    c.max.push(max);
                    c.min.push(min);
                    if let (Some(a), Some(v)) = (&mut c.amplification, amplification) {
                        a.push(v);
                    }
                }
            }
        }
    }
    // The support rotations' rows come last, the towers' force rows follow the cable forces'
    // (see `prepare_load`).
    let support_rotations = if prep.support_rows > 0 {
        let rows = cables.split_off(cables.len() - prep.support_rows);
        crate::engine::response::support_rotations(bridge.spans().len(), rows)
    } else {
        Vec::new()
    };
    let tower_tops = cables
        .split_off(prep.towers_from)
        .iter()
        .enumerate()
        .map(|(j, c)| {
            let t = &bridge.towers()[j];
            SweepTower {
                tower: j,
                support: t.support,
                displacement: c.scaled(j, t.tower.flexibility()),
                force: c.scaled(j, 1.0),
                base_moment: c.scaled(j, t.tower.moment_arm()),
            }
        })
        .collect();
    Ok(Sweep {
        speed: speeds,
        alpha: alphas,
        alpha_span,
        alpha_per_speed: aps,
        alpha_definition: ALPHA_DEFINITION,
        points: out,
        cable_force: cables,
        tower_tops,
        sections,
        support_rotations,
    })
}
