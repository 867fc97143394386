//! Envelopes along the girder (issue 10 item 1): the deflection, sagging moment, shear force
//! and acceleration at a list of sections, each with its largest and smallest value over a
//! crossing (forced phase and free window), the modal and the exact static extremes, and
//! Eq. (33).
//!
//! A section is a measuring point with three rows in the dense product of the outputs that
//! the cable forces use ([`super::Prepared::cables`], after the towers): the deflection
//! `V_m(x)`, the sagging moment `M_m(x) = -E I Theta_m'(x)` and the shear force
//! `Q_m(x) = k A G (V_m' - Theta_m)` (Eq. 11) of every mode, so every section and quantity
//! costs one row of one matrix product per block of samples, and its extremes are tracked and
//! refined on the closed form like a cable force's (never missed between samples). The
//! acceleration is the deflection row's second derivative (`q_m''` in the same product). The
//! exact static lines are [`SectionLines`] (deflection, moment and shear at every section from
//! one compatibility inverse).
//!
//! In a sweep or an envelope, each value is the extreme over the crossings, with the speed
//! and the train where it occurs ([`SectionEnvelope`]).

use super::extremes::{Crossing, Precedence, QuantityCritical, merge};
use super::maxima::{ExactEval, Tolerance, Tracker};
use super::prepared::{Line, PointData, Prepared};
use super::{AccelerationExtrema, CableForceResponse, Extremum, MeasuringPoint, ResponseError};
use crate::engine::modes::Mode;
use crate::engine::statics::{GirderQuantity, SectionLines};
use crate::model::{Bridge, Theory};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// How the sections fall along every span (both span ends included; a support's section
/// appears once per span, at the end of one and the start of the next).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SectionSpacing {
    /// `N >= 2` sections per span, evenly spaced.
    PerSpan(usize),
    /// Each span in the fewest equal parts no longer than this length (`0 < step <=` the
    /// shortest span).
    Step(f64),
}

/// Largest number of parts of a span (a guard against a step of nearly 0; the caller's limit
/// on the number of sections is far below).
const MOST_PARTS: f64 = 1e7;

/// The sections of `spacing`, in span and then `x` order.
pub fn section_points(
    bridge: &Bridge,
    spacing: SectionSpacing,
) -> Result<Vec<MeasuringPoint>, ResponseError> {
    let lengths: Vec<f64> = bridge.spans().iter().map(|s| s.length).collect();
    let per_span: Vec<usize> = match spacing {
        SectionSpacing::PerSpan(n) => {
            if n < 2 {
                return Err(ResponseError::InvalidOptions(format!(
                    "sections per span must be >= 2 (both span ends), got {n}"
                )));
            }
            vec![n; lengths.len()]
        }
        SectionSpacing::Step(step) => {
            let shortest = lengths.iter().copied().fold(f64::INFINITY, f64::min);
            if !(step.is_finite() && step > 0.0 && step <= shortest) {
                return Err(ResponseError::InvalidOptions(format!(
                    "the section step must be > 0 and at most the shortest span ({shortest}), \
                     got {step}"
                )));
            }
            lengths
                .iter()
                // The fewest parts no longer than the step (a step dividing the span exactly,
                // to rounding, gives its quotient).
                .map(|l| ((l / step) * (1.0 - 1e-12)).ceil().clamp(1.0, MOST_PARTS) as usize + 1)
                .collect()
        }
    };
    Ok(per_span
        .iter()
        .zip(&lengths)
        .enumerate()
        .flat_map(|(span, (&n, &l))| {
            (0..n).map(move |k| MeasuringPoint {
                span,
                x: if k + 1 == n {
                    l
                } else {
                    l * k as f64 / (n - 1) as f64
                },
            })
        })
        .collect())
}

/// The number of sections of `spacing` without building them (for limits and estimates);
/// `None` where [`section_points`] refuses the spacing.
pub fn section_count(bridge: &Bridge, spacing: SectionSpacing) -> Option<usize> {
    match spacing {
        SectionSpacing::PerSpan(n) if n >= 2 => n.checked_mul(bridge.spans().len()),
        SectionSpacing::PerSpan(_) => None,
        SectionSpacing::Step(_) => section_points(bridge, spacing).ok().map(|p| p.len()),
    }
}

/// One quantity at a section along a crossing: the shape of a cable force's result (no
/// history): `max`, `min` (dynamic, both phases), `static_max`, `static_min` (modal, same
/// modes), `static_exact_max`, `static_exact_min` (the exact influence line) and
/// `amplification` (Eq. 33 on the side of the larger modal static magnitude; `None` where it
/// is 0).
pub type SectionQuantity = CableForceResponse;

/// The envelope at one section along one crossing.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionResponse {
    /// The section (0-based span, `x` from its left end).
    pub section: MeasuringPoint,
    /// Deflection, positive downward.
    pub deflection: SectionQuantity,
    /// Bending moment `M = -E I Theta'`, sagging positive.
    pub moment: SectionQuantity,
    /// Shear force `Q = k A G (eta' - Theta)` (Eq. 11), `dM/dx` in the static case.
    pub shear: SectionQuantity,
    /// Vertical acceleration, positive downward (`peak` the larger magnitude).
    pub acceleration: AccelerationExtrema,
}

/// The three rows of a section, in order.
pub(super) const ROWS: usize = 3;
const QUANTITIES: [GirderQuantity; ROWS] = [
    GirderQuantity::Deflection,
    GirderQuantity::Moment,
    GirderQuantity::Shear,
];

impl Prepared {
    /// Adds the sections' rows after every other cable-like row (cable forces, towers): per
    /// section its deflection, sagging moment and shear rows, with the exact lines of one
    /// [`SectionLines`]. Call it last.
    pub(crate) fn with_sections(
        mut self,
        bridge: &Bridge,
        theory: &Theory,
        modes: &[Mode],
        sections: &[MeasuringPoint],
    ) -> Result<Self, ResponseError> {
        assert_eq!(self.section_count, 0, "sections are added once");
        if sections.is_empty() {
            return Ok(self);
        }
        self.section_count = sections.len();
        super::prepared::check_points(bridge, sections)?;
        // Per row and side, then per section's acceleration and side.
        self.section_bounds = Arc::new(Bounds::new(2 * ROWS * sections.len() + 2 * sections.len()));
        let lines: Vec<(MeasuringPoint, GirderQuantity)> = sections
            .iter()
            .flat_map(|&p| QUANTITIES.map(|q| (p, q)))
            .collect();
        let sl = Arc::new(
            SectionLines::new(bridge, theory, &lines)
                .map_err(|e| ResponseError::Statics(e.to_string()))?,
        );
        for (i, &(p, q)) in lines.iter().enumerate() {
            let l = bridge.spans()[p.span].length;
            let xi = p.x / l;
            let v = modes
                .iter()
                .map(|m| match q {
                    GirderQuantity::Deflection => m.deflection(p.span, p.x),
                    GirderQuantity::Moment => -m.spans[p.span].moment(xi),
                    _ => m.spans[p.span].shear(xi),
                })
                .collect();
            self.cables.push(PointData {
                point: p,
                v,
                m: Vec::new(),
                il: Line::Section(sl.clone(), i),
            });
        }
        Ok(self)
    }

    /// Number of sections.
    pub(super) fn sections(&self) -> usize {
        self.section_count
    }

    /// Where the sections' rows start in `cables` (they end it).
    pub(crate) fn sections_from(&self) -> usize {
        self.cables.len() - ROWS * self.section_count
    }
}

/// Below this fraction of the largest static magnitude of its quantity over all sections, a
/// section's static extreme is a modal residue of a zero (a support's deflection, a hinged
/// end's moment): Eq. (33) is left out there.
const ZERO_STATIC: f64 = 1e-9;

/// Eq. (33) of each quantity of the sections: `100 (max - static_max) / static_max` with the
/// modal static (same modes, as for the points) on the side (max or min) of the larger exact
/// static magnitude; `None` where that exact extreme is 0 or the modal one is a residue of a
/// zero ([`ZERO_STATIC`]).
fn amplifications(sections: &mut [SectionResponse]) {
    type Pick = fn(&mut SectionResponse) -> &mut SectionQuantity;
    let picks: [Pick; 3] = [|s| &mut s.deflection, |s| &mut s.moment, |s| &mut s.shear];
    for pick in picks {
        let scale = sections
            .iter_mut()
            .map(|s| {
                let q = pick(s);
                q.static_max.value.abs().max(q.static_min.value.abs())
            })
            .fold(0.0, f64::max);
        for s in sections.iter_mut() {
            let q = pick(s);
            let max_side = q.static_exact_max.value.abs() >= q.static_exact_min.value.abs();
            let (dynamic, modal, exact) = if max_side {
                (q.max.value, q.static_max.value, q.static_exact_max.value)
            } else {
                (q.min.value, q.static_min.value, q.static_exact_min.value)
            };
            q.amplification = (exact != 0.0 && modal.abs() > ZERO_STATIC * scale)
                .then(|| 100.0 * (dynamic - modal) / modal);
        }
    }
}

/// The largest refined value of each section extreme over the crossings of one computation
/// (a sweep's speeds, an envelope's trains and speeds), raw and divided by the crossing's own
/// modal static extreme on its side (Eq. 33's ratio, which orders the amplifications of one
/// load's crossings like their extremes but not across trains), in each extreme's own sign
/// (`-min` for a minimum). A crossing refines an extreme on the closed form only where its
/// upper estimate ([`Tracker::upper`], the bound below which [`Tracker::finish`] refines
/// nothing) reaches one of them: below both, the crossing cannot give the envelope's value or
/// its largest Eq. (33) there, and it keeps its best sample, which is never the envelope's.
/// Every value an envelope reports is therefore refined, whatever the order the crossings run
/// in; a single response refines everything (the bounds start at minus infinity).
#[derive(Debug, Default)]
pub(crate) struct Bounds {
    raw: Vec<AtomicU64>,
    ratio: Vec<AtomicU64>,
}

/// Raises `a` (an `f64`'s bits) to `v` where `v` is larger.
pub(super) fn raise(a: &AtomicU64, v: f64) {
    let mut cur = a.load(Ordering::Relaxed);
    while v > f64::from_bits(cur) {
        match a.compare_exchange_weak(cur, v.to_bits(), Ordering::Relaxed, Ordering::Relaxed) {
            Ok(_) => break,
            Err(c) => cur = c,
        }
    }
}

impl Bounds {
    fn new(n: usize) -> Bounds {
        let inf = || AtomicU64::new(f64::NEG_INFINITY.to_bits());
        Bounds {
            raw: (0..n).map(|_| inf()).collect(),
            ratio: (0..n).map(|_| inf()).collect(),
        }
    }

    /// The level below which extreme `i` of a crossing (in its tracker's sign), whose modal
    /// static extreme on its side is `statics` (0: no ratio), can give neither the envelope's
    /// value nor its largest Eq. (33) ratio: the tracker may pass over a block below it
    /// ([`Tracker::push_pair_block_above`]); minus infinity before any crossing refined it.
    pub(super) fn floor(&self, i: usize, sign: f64, statics: f64) -> f64 {
        let s = sign * statics;
        let raw = f64::from_bits(self.raw[i].load(Ordering::Relaxed));
        if s > 0.0 {
            raw.min(f64::from_bits(self.ratio[i].load(Ordering::Relaxed)) * s)
        } else {
            raw
        }
    }

    /// Extreme `i` of a crossing from its tracker (of sign `sign`: 1 a maximum, -1 a
    /// minimum), `statics` the crossing's modal static extreme on its side (0: no ratio).
    pub(super) fn refine<C: Clone>(
        &self,
        i: usize,
        tr: Tracker<C>,
        sign: f64,
        statics: f64,
        eval: &mut ExactEval<'_, C>,
        tol: Tolerance,
    ) -> (f64, f64) {
        let s = sign * statics;
        let up = tr.upper();
        let below = |a: &AtomicU64, v: f64| v < f64::from_bits(a.load(Ordering::Relaxed));
        let skip = below(&self.raw[i], up) && (s <= 0.0 || below(&self.ratio[i], up / s));
        if skip {
            return tr.best();
        }
        let (t, y) = tr.finish(eval, tol);
        raise(&self.raw[i], sign * y);
        if s > 0.0 {
            raise(&self.ratio[i], sign * y / s);
        }
        (t, y)
    }
}

/// Groups a crossing's section rows (cable-like results from `prep.sections_from()` on, three
/// per section) with their accelerations into sections.
pub(super) fn group(
    prep: &Prepared,
    rows: Vec<CableForceResponse>,
    accelerations: Vec<AccelerationExtrema>,
) -> Vec<SectionResponse> {
    let mut rows = rows.into_iter();
    let mut sections: Vec<SectionResponse> = accelerations
        .into_iter()
        .enumerate()
        .map(|(s, acceleration)| {
            let mut next = || rows.next().expect("three rows per section");
            let (deflection, moment, shear) = (next(), next(), next());
            SectionResponse {
                section: prep.cables[prep.sections_from() + ROWS * s].point,
                deflection,
                moment,
                shear,
                acceleration,
            }
        })
        .collect();
    amplifications(&mut sections);
    sections
}

/// Where each extreme of a section's envelope occurs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SectionCritical {
    /// Deflection.
    pub deflection: QuantityCritical,
    /// Moment.
    pub moment: QuantityCritical,
    /// Shear.
    pub shear: QuantityCritical,
    /// Acceleration (`amplification` and `statics` unused: the first crossing).
    pub acceleration: QuantityCritical,
}

/// The envelope at the sections over several crossings (speeds, trains): every value the
/// extreme over them, with [`SectionCritical`] naming the crossing of each. The static
/// extremes are the extremes over the trains (independent of the speed).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SectionEnvelope {
    /// One entry per section, in order.
    pub sections: Vec<SectionResponse>,
    /// One entry per section.
    pub critical: Vec<SectionCritical>,
}

impl SectionEnvelope {
    /// Adds one crossing's sections (in the same order as the ones before; of equal values,
    /// the one of the crossing that comes first in `order`).
    pub(crate) fn add(&mut self, sections: &[SectionResponse], at: Crossing, order: &Precedence) {
        if self.sections.is_empty() {
            self.sections = sections.to_vec();
            let all = QuantityCritical::all(at);
            self.critical = vec![
                SectionCritical {
                    deflection: all,
                    moment: all,
                    shear: all,
                    acceleration: all,
                };
                sections.len()
            ];
            return;
        }
        for ((a, c), b) in self
            .sections
            .iter_mut()
            .zip(&mut self.critical)
            .zip(sections)
        {
            merge(
                &mut a.deflection,
                &mut c.deflection,
                &b.deflection,
                at,
                order,
            );
            merge(&mut a.moment, &mut c.moment, &b.moment, at, order);
            merge(&mut a.shear, &mut c.shear, &b.shear, at, order);
            let (x, y, of) = (&mut a.acceleration, &b.acceleration, &mut c.acceleration);
            if order.beyond(1.0, y.max.value, x.max.value, at, of.max) {
                x.max = y.max;
                of.max = at;
            }
            if order.beyond(-1.0, y.min.value, x.min.value, at, of.min) {
                x.min = y.min;
                of.min = at;
            }
            x.peak = x.max.value.abs().max(x.min.value.abs());
            // An acceleration has neither statics nor an amplification: the first crossing
            // (as folding in order names them).
            if order.precedes(at, of.amplification) {
                of.amplification = at;
                of.statics = [at; 4];
            }
        }
    }
}

/// The sections of the static case (speed 0 of a sweep): every dynamic extreme the modal
/// static one (its time 0), no acceleration, no amplification beyond 0.
pub(crate) fn static_case(sections: &[SectionResponse]) -> Vec<SectionResponse> {
    let still = |e: Extremum| Extremum { time: 0.0, ..e };
    let q = |c: &SectionQuantity| SectionQuantity {
        max: still(c.static_max),
        min: still(c.static_min),
        amplification: c.amplification.map(|_| 0.0),
        ..c.clone()
    };
    sections
        .iter()
        .map(|s| SectionResponse {
            section: s.section,
            deflection: q(&s.deflection),
            moment: q(&s.moment),
            shear: q(&s.shear),
            acceleration: AccelerationExtrema::default(),
        })
        .collect()
}
