//! Everything of a moving-load computation that does not depend on the speed: the modal
//! system, the measuring points (modal values, exact influence lines), the marched modes, and
//! the static maxima under a load (speed-independent, once per load).

use super::grid::{StaticGrid, load_static_grid, static_positions};
use super::march::Plan;
use super::maxima::{broken_max, largest_second_difference, true_max, true_max_with_breaks};
use super::modal::ModalSystem;
use super::{
    Axle, Damping, FreeWindow, MAXIMUM_TIME_TOLERANCE, MeasuringPoint, MovingLoad, ResponseError,
};
use crate::engine::modes::Mode;
use crate::engine::statics::{CableInfluence, GirderQuantity, InfluenceLine, SectionLines};
use crate::model::{Bridge, SaddleTower, Theory};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};

/// Breaks of influence lines (and of the curves under a train) closer than this fraction of
/// the bridge's length (with the train's) are one (the same support or point, to rounding).
const SAME_BREAK: f64 = 1e-12;

/// The exact static curve of a load is searched piece by piece between its breaks while it
/// has at least this many samples per break ([`Prepared::exact_max`]; a long train's are
/// denser, and the search of every sampled peak, [`true_max`], is the cheaper there).
const SAMPLES_PER_BREAK: usize = 8;

/// Modes whose static weight at a point is below this fraction of the total do not set the
/// resolution of the maximum search (they still enter every value exactly).
const SIGNIFICANCE: f64 = 1e-6;

/// A mode whose value at every measuring point is below this fraction of its largest value
/// (the point is at a node of the mode, e.g. an antisymmetric mode at mid-span) contributes
/// nothing above rounding there and is not marched.
const NODE: f64 = 1e-13;

/// Per measuring point (or cable force): modal values and the exact influence line.
#[derive(Debug, Clone)]
pub(super) struct PointData {
    pub(super) point: MeasuringPoint,
    /// `V_m(x_r)` per mode (for a cable force, `H_p,m`).
    pub(super) v: Vec<f64>,
    /// The sagging moment `M_m(x_r) = -E I Theta_m'(x_r)` per mode (empty for a cable force):
    /// with the deflection positive downward, positive where the girder sags.
    pub(super) m: Vec<f64>,
    pub(super) il: Line,
}

impl PointData {
    /// Whether the output's modal static extremes are wanted: every output's but a section's
    /// shear, whose static extremes the answer gives from its exact line only (and whose
    /// Eq. (33) it does not give), so its modal static is left at 0 ("no ratio").
    pub(super) fn modal_static(&self) -> bool {
        !matches!(&self.il, Line::Section(sl, i) if sl.quantity(*i) == GirderQuantity::Shear)
    }
}

/// The exact influence line of an output.
#[derive(Debug, Clone)]
pub(super) enum Line {
    /// Deflection at a measuring point (kinked there).
    Deflection(InfluenceLine),
    /// The additional horizontal force `H_p` of a cable unknown (kinked at the supports only).
    Cable(Arc<CableInfluence>, usize),
    /// The horizontal force on the top of a tower, `H_p` of the cable unknown on its right
    /// less that on its left (hinged saddles; a side without cable pulls with nothing; kinked
    /// at the supports only): [`tower_force`] of the lines.
    Tower(Arc<CableInfluence>, SaddleTower),
    /// Line `i` of a section's quantity (deflection, moment or shear; kinked or, the shear,
    /// jumping at the section, see [`super::sections`]).
    Section(Arc<SectionLines>, usize),
    /// A sum of girder quantities at sections, each with its weight: a support's slope or
    /// rotation on one side, or their kink (right less left; see [`super::supports`]). At a
    /// span end the line jumps only where the load crosses that support.
    Sections(Vec<(f64, Arc<SectionLines>, usize)>),
}

impl Line {
    fn value(&self, span: usize, x: f64) -> f64 {
        match self {
            Line::Deflection(il) => il.value(span, x),
            Line::Cable(cl, c) => cl.value(*c, span, x),
            Line::Tower(cl, t) => tower_force(t, |c| cl.value(c, span, x)),
            Line::Section(sl, i) => sl.value(*i, span, x),
            Line::Sections(terms) => terms
                .iter()
                .map(|(w, sl, i)| w * sl.value(*i, span, x))
                .sum(),
        }
    }
}

impl Line {
    /// [`Line::value`] with the load approaching `x` of span `span` from the left (`load_left`)
    /// or the right: the one-sided limits where the line jumps ([`Line::jumps`]); `value` is
    /// the limit from the right.
    fn limit(&self, span: usize, x: f64, load_left: bool) -> f64 {
        match self {
            Line::Section(sl, i) => sl.limit(*i, span, x, load_left),
            Line::Sections(terms) => terms
                .iter()
                .map(|(w, sl, i)| w * sl.limit(*i, span, x, load_left))
                .sum(),
            Line::Deflection(_) | Line::Cable(..) | Line::Tower(..) => self.value(span, x),
        }
    }

    /// Whether the line may jump at its breaks (the supports, its own section), not only
    /// kink: a section's shear (the load crossing it), and its slope and rotation (the
    /// reaction's shear strain on the loaded side).
    fn jumps(&self) -> bool {
        match self {
            Line::Section(sl, i) => !matches!(
                sl.quantity(*i),
                GirderQuantity::Deflection | GirderQuantity::Moment
            ),
            Line::Sections(_) => true,
            Line::Deflection(_) | Line::Cable(..) | Line::Tower(..) => false,
        }
    }
}

/// `H_p[right] - H_p[left]` of a saddle tower from the cable unknowns' values `h` (an absent
/// side 0): the horizontal force on its top, positive to the right (Eqs. 7-8).
pub(crate) fn tower_force(tower: &SaddleTower, h: impl Fn(usize) -> f64) -> f64 {
    let side = |c: Option<usize>| c.map_or(0.0, &h);
    side(tower.right) - side(tower.left)
}

/// The static extremes of one cable force: `[max, min]`, each as [`StaticMaxima`] (values in
/// the curve's own sign).
pub(crate) type CableStatics = [StaticMaxima; 2];

/// Everything that does not depend on the speed.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    pub(super) sys: ModalSystem,
    pub(super) points: Vec<PointData>,
    /// The cable forces `H_p` (one per cable unknown) when asked for ([`Prepared::with_cable_force`]),
    /// then the towers' top forces ([`Prepared::with_tower_tops`]): outputs linear in the
    /// `H_p`, each a deflection-like row of the dense product.
    pub(super) cables: Vec<PointData>,
    /// Where the towers' rows start in `cables` (its length without towers).
    pub(crate) towers_from: usize,
    /// The number of sections ([`Prepared::with_sections`]): their rows, three per section,
    /// end `cables`, after the support rotations'.
    pub(crate) section_count: usize,
    /// The sections' extremes refined so far by the crossings of this computation (shared by
    /// the crossings of a sweep or an envelope, see [`super::sections::Bounds`]).
    pub(super) section_bounds: Arc<super::sections::Bounds>,
    /// The support rotations' rows at the end of `cables` ([`Prepared::with_support_rotations`];
    /// 0 without).
    pub(crate) support_rows: usize,
    /// Lowest circular frequency.
    pub(crate) omega1: f64,
    /// Fastest mode that matters for the deflection at some point.
    pub(super) search_omega: f64,
    /// Fastest mode.
    pub(super) max_omega: f64,
    /// The modes with a deflection at some point ([`NODE`]).
    pub(super) plan_v: Arc<Plan>,
    /// The modes with a deflection or a moment at some point.
    pub(super) plan_vm: Arc<Plan>,
    /// Every mode (for the exit state).
    pub(super) plan_all: Arc<Plan>,
    /// The edges' system of patch loads and its plans (built on first use).
    edges: OnceLock<Arc<Edges>>,
}

/// The system of the edges of patch loads ([`ModalSystem::integrated`]) and its plans of the
/// same modes as the point system's.
#[derive(Debug)]
struct Edges {
    sys: ModalSystem,
    plans: [Plan; 3],
}

/// Which modes a march carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Carried {
    /// The modes with a deflection at some point.
    Deflection,
    /// The modes with a deflection or a moment at some point.
    DeflectionAndMoment,
    /// Every mode.
    All,
}

pub(super) fn check_points(
    bridge: &Bridge,
    points: &[MeasuringPoint],
) -> Result<(), ResponseError> {
    for (index, p) in points.iter().enumerate() {
        let n = bridge.spans().len();
        if p.span >= n {
            return Err(ResponseError::InvalidPoint {
                index,
                detail: format!("span {} does not exist (the bridge has {n})", p.span + 1),
            });
        }
        let l = bridge.spans()[p.span].length;
        if !(p.x.is_finite() && p.x >= 0.0 && p.x <= l) {
            return Err(ResponseError::InvalidPoint {
                index,
                detail: format!("x must be in [0, {l}], got {}", p.x),
            });
        }
    }
    Ok(())
}

/// The shortest patch, as a fraction of the bridge's length: a patch is marched as its two
/// edges, whose running integrals of a mode (up to the bridge's length times the mode's
/// deflection) cancel to the patch's force, so a patch this short keeps all but six digits.
pub const LEAST_PATCH: f64 = 1e-6;

/// A patch length is a finite number > 0 (or none: point forces).
pub(crate) fn check_patch(patch: Option<f64>) -> Result<(), ResponseError> {
    match patch {
        Some(b) if !(b.is_finite() && b > 0.0) => Err(ResponseError::InvalidLoad(format!(
            "the patch length must be a finite number > 0, got {b}"
        ))),
        _ => Ok(()),
    }
}

/// [`check_patch`], and a patch at least [`LEAST_PATCH`] of the bridge's length.
pub(crate) fn check_patch_on(bridge: &Bridge, patch: Option<f64>) -> Result<(), ResponseError> {
    check_patch(patch)?;
    let total: f64 = bridge.spans().iter().map(|s| s.length).sum();
    match patch {
        Some(b) if b < LEAST_PATCH * total => Err(ResponseError::InvalidLoad(format!(
            "the patch length must be at least {LEAST_PATCH:e} of the bridge's length \
             ({:e}), got {b}: shorter, its edges' integrals would cancel to fewer digits",
            LEAST_PATCH * total
        ))),
        _ => Ok(()),
    }
}

pub(crate) fn check_axles(axles: &[Axle]) -> Result<(), ResponseError> {
    if axles.is_empty() {
        return Err(ResponseError::InvalidLoad("at least one axle".into()));
    }
    for (i, a) in axles.iter().enumerate() {
        if !(a.offset.is_finite() && a.offset >= 0.0) {
            return Err(ResponseError::InvalidLoad(format!(
                "axle {i}: offset must be >= 0, got {}",
                a.offset
            )));
        }
        if !a.force.is_finite() {
            return Err(ResponseError::InvalidLoad(format!(
                "axle {i}: force must be finite"
            )));
        }
    }
    Ok(())
}

/// Support `j`'s position from the bridge's left end (0 the left abutment, `n` the right).
fn support_position(sys: &ModalSystem, j: usize) -> f64 {
    sys.span_start.get(j).copied().unwrap_or(sys.total)
}

/// The exact static extremes of an envelope's loads so far, per output of
/// [`Prepared::cable_statics_above`] (in its sign): a load's extreme below them can never be
/// the envelope's.
struct StaticFloors(Vec<AtomicU64>);

impl StaticFloors {
    /// Floors for the cable-like rows of `prep` (two outputs per row), minus infinity.
    fn new(prep: &Prepared) -> StaticFloors {
        let n = 2 * prep.cables.len();
        StaticFloors(
            (0..n)
                .map(|_| AtomicU64::new(f64::NEG_INFINITY.to_bits()))
                .collect(),
        )
    }

    fn get(&self, i: usize) -> f64 {
        f64::from_bits(self.0[i].load(Ordering::Relaxed))
    }

    fn raise(&self, i: usize, v: f64) {
        if v.is_finite() {
            super::sections::raise(&self.0[i], v);
        }
    }
}

/// What a sampled curve's samples bound ([`sample_bounds`]).
struct SampleBounds {
    /// The best sample `(x, y)`: a lower bound of the maximum.
    best: (f64, f64),
    /// An upper bound of the maximum: the best sample and the largest second difference,
    /// the rise [`true_max`] allows between samples of a curve the grid resolves.
    upper: f64,
    /// The same two for the curve's negative (the opposite extreme), and where its best
    /// sample is.
    opposite: f64,
    opposite_upper: f64,
    opposite_at: f64,
}

impl SampleBounds {
    /// The bounds of the curve's negative (each side's is computed for both, negated
    /// exactly: the negative's samples are the samples negated).
    fn negated(&self) -> SampleBounds {
        SampleBounds {
            best: (self.opposite_at, self.opposite),
            upper: self.opposite_upper,
            opposite: self.best.1,
            opposite_upper: self.upper,
            opposite_at: self.best.0,
        }
    }

    /// The best sample, when it stands for the maximum: the curve provably stays below
    /// `floor` (a value another load's curve reaches), the side of the larger magnitude is
    /// known from the samples alone (Eq. 33 takes it), and the extreme is not zero (a zero
    /// extreme is refined: `exact != 0` there).
    fn below(&self, floor: f64) -> Option<(f64, f64)> {
        let side_known = self.upper < self.opposite || self.best.1 > self.opposite_upper;
        (self.upper < floor && self.best.1 != 0.0 && side_known).then_some(self.best)
    }
}

fn sample_bounds(xs: &[f64], ys: &[f64]) -> SampleBounds {
    let n = ys.len();
    let mut best = (xs[0], ys[0]);
    let mut low = (xs[0], ys[0]);
    for (&x, &y) in xs.iter().zip(ys) {
        if y > best.1 {
            best = (x, y);
        }
        if y < low.1 {
            low = (x, y);
        }
    }
    let margin = largest_second_difference(ys);
    // Nor does the curve rise above a sampled local maximum by more than twice the largest
    // second difference about it (the samples `j - 2 ..= j + 2`, which see every kink and
    // jump of its bracket: the bound the refinement prunes its candidates by, see
    // `true_max_with_breaks`), which is far tighter than the whole curve's where a train's
    // axles kink or jump the curve elsewhere.
    let d2 = |k: usize| {
        if k >= 1 && k + 1 < n {
            (ys[k + 1] - 2.0 * ys[k] + ys[k - 1]).abs()
        } else {
            0.0
        }
    };
    let (mut up, mut down) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for j in 0..n {
        let (before, after) = (j.checked_sub(1).map(|i| ys[i]), ys.get(j + 1).copied());
        let top = before.is_none_or(|b| ys[j] >= b) && after.is_none_or(|a| ys[j] >= a);
        let bottom = before.is_none_or(|b| ys[j] <= b) && after.is_none_or(|a| ys[j] <= a);
        if top || bottom {
            let local = 2.0 * d2(j.saturating_sub(1)).max(d2(j)).max(d2(j + 1));
            if top {
                up = up.max(ys[j] + local);
            }
            if bottom {
                down = down.max(local - ys[j]);
            }
        }
    }
    SampleBounds {
        best,
        upper: (best.1 + margin).min(up),
        opposite: -low.1,
        opposite_upper: (-low.1 + margin).min(down),
        opposite_at: low.0,
    }
}

impl Prepared {
    pub(crate) fn new(
        bridge: &Bridge,
        theory: &Theory,
        modes: &[Mode],
        points: &[MeasuringPoint],
        damping: &Damping,
    ) -> Result<Self, ResponseError> {
        if modes.is_empty() {
            return Err(ResponseError::NoModes);
        }
        check_points(bridge, points)?;
        let zeta = damping.ratios(bridge, modes.len())?;
        let sys = ModalSystem::new(bridge, modes, &zeta);
        // Largest |V| and |M| of every mode (17 samples per span).
        let sampled_max = |m: &Mode, f: &dyn Fn(&crate::engine::global::SpanShape, f64) -> f64| {
            m.spans
                .iter()
                .flat_map(|s| (0..=16).map(move |k| f(s, k as f64 / 16.0).abs()))
                .fold(0.0, f64::max)
        };
        let vmax: Vec<f64> = modes
            .iter()
            .map(|m| sampled_max(m, &|s, xi| s.deflection(xi)))
            .collect();
        let mmax: Vec<f64> = modes
            .iter()
            .map(|m| sampled_max(m, &|s, xi| s.moment(xi)))
            .collect();
        let mut pts = Vec::with_capacity(points.len());
        let mut search_omega: f64 = 0.0;
        let (mut on_v, mut on_m) = (vec![false; modes.len()], vec![false; modes.len()]);
        for p in points {
            let l = bridge.spans()[p.span].length;
            let v: Vec<f64> = modes.iter().map(|m| m.deflection(p.span, p.x)).collect();
            let mo: Vec<f64> = modes
                .iter()
                .map(|m| -m.spans[p.span].moment(p.x / l))
                .collect();
            for i in 0..modes.len() {
                on_v[i] |= v[i].abs() > NODE * vmax[i];
                on_m[i] |= mo[i].abs() > NODE * mmax[i];
            }
            // Static weight of each mode at the point: |V_m(x_r)| max|V_m| / omega_m^2.
            let w: Vec<f64> = modes
                .iter()
                .zip(&v)
                .zip(&vmax)
                .map(|((m, vr), vm)| vr.abs() * vm / (m.omega * m.omega))
                .collect();
            let total: f64 = w.iter().sum();
            for (m, wm) in modes.iter().zip(&w) {
                if *wm >= SIGNIFICANCE * total {
                    search_omega = search_omega.max(m.omega);
                }
            }
            let il = InfluenceLine::new(bridge, theory, *p)
                .map_err(|e| ResponseError::Statics(e.to_string()))?;
            pts.push(PointData {
                point: *p,
                v,
                m: mo,
                il: Line::Deflection(il),
            });
        }
        let omega1 = modes.iter().map(|m| m.omega).fold(f64::INFINITY, f64::min);
        let max_omega = modes.iter().map(|m| m.omega).fold(0.0, f64::max);
        if search_omega == 0.0 {
            search_omega = omega1;
        }
        let pick = |f: &dyn Fn(usize) -> bool| -> Vec<usize> {
            let mut a: Vec<usize> = (0..modes.len()).filter(|&i| f(i)).collect();
            if a.is_empty() {
                a.push(0);
            }
            a
        };
        let plan_v = Arc::new(Plan::new(&sys, pick(&|i| on_v[i])));
        let plan_vm = Arc::new(Plan::new(&sys, pick(&|i| on_v[i] || on_m[i])));
        let plan_all = Arc::new(Plan::new(&sys, (0..modes.len()).collect()));
        Ok(Prepared {
            sys,
            points: pts,
            cables: Vec::new(),
            towers_from: 0,
            section_count: 0,
            section_bounds: Default::default(),
            support_rows: 0,
            omega1,
            search_omega,
            max_omega,
            plan_v,
            plan_vm,
            plan_all,
            edges: OnceLock::new(),
        })
    }

    /// Adds the cable forces `H_p` (one per cable unknown) as outputs: modal values `H_p,m`
    /// (the modes' `cable_force`) and the exact influence lines of [`CableInfluence`]. A
    /// bridge without a cable has none.
    pub(crate) fn with_cable_force(
        mut self,
        bridge: &Bridge,
        theory: &Theory,
        modes: &[Mode],
    ) -> Result<Self, ResponseError> {
        let Some(cl) = CableInfluence::new(bridge, theory)
            .map_err(|e| ResponseError::Statics(e.to_string()))?
        else {
            return Ok(self);
        };
        let cl = Arc::new(cl);
        self.cables = (0..cl.unknowns())
            .map(|c| PointData {
                point: MeasuringPoint { span: 0, x: 0.0 },
                v: modes
                    .iter()
                    .map(|m| m.cable_force.get(c).copied().unwrap_or(0.0))
                    .collect(),
                m: Vec::new(),
                il: Line::Cable(cl.clone(), c),
            })
            .collect();
        self.towers_from = self.cables.len();
        Ok(self)
    }

    /// Adds the horizontal forces on the tower tops (hinged saddles; after
    /// [`Prepared::with_cable_force`], if that is called), one per [`Bridge::towers`] in its
    /// order (the backstays' towers at the girder ends included): a tower takes `H_p` of the
    /// cable unknown on its right less that on its left ([`tower_force`]), positive to the right
    /// (Eqs. 7-8). Its modal values are the same difference of the modes' `cable_force`, its
    /// exact line the same difference of the [`CableInfluence`] lines. A bridge without towers
    /// has none.
    pub(crate) fn with_tower_tops(
        mut self,
        bridge: &Bridge,
        theory: &Theory,
        modes: &[Mode],
    ) -> Result<Self, ResponseError> {
        if bridge.towers().is_empty() {
            return Ok(self);
        }
        let Some(cl) = CableInfluence::new(bridge, theory)
            .map_err(|e| ResponseError::Statics(e.to_string()))?
        else {
            return Ok(self);
        };
        let cl = Arc::new(cl);
        let h = |m: &Mode, c: usize| m.cable_force.get(c).copied().unwrap_or(0.0);
        self.cables.truncate(self.towers_from);
        self.cables
            .extend(bridge.towers().iter().map(|t| PointData {
                point: MeasuringPoint { span: 0, x: 0.0 },
                v: modes.iter().map(|m| tower_force(t, |c| h(m, c))).collect(),
                m: Vec::new(),
                il: Line::Tower(cl.clone(), *t),
            }));
        Ok(self)
    }

    /// Adds the support rotations (last, after the cable forces and the towers): per support
    /// the track's slope `eta'` and the bending rotation `Theta` just left and just right of
    /// it and their kinks, in [`super::supports::support_rows`]' order. Modal values the shapes'
    /// `track_slope` and `slope` at the span ends, exact lines those of
    /// [`GirderQuantity::Slope`] and [`GirderQuantity::Rotation`] there (one [`SectionLines`]
    /// for them all, as [`crate::engine::statics::SectionInfluence`] would give each).
    pub(crate) fn with_support_rotations(
        mut self,
        bridge: &Bridge,
        theory: &Theory,
        modes: &[Mode],
    ) -> Result<Self, ResponseError> {
        let n = bridge.spans().len();
        let rows = super::supports::support_rows(n);
        // Every row's terms are lines of one `SectionLines` (the slope or the rotation at a
        // span end), so that a load position's redundants are solved once for them all.
        let mut keys: Vec<(usize, bool, GirderQuantity)> = Vec::new();
        let mut row_terms: Vec<Vec<(f64, usize, bool, usize)>> = Vec::with_capacity(rows.len());
        for row in &rows {
            let mut terms = Vec::new();
            for (w, span, end) in row.terms(n) {
                let key = (span, end, row.quantity);
                let i = match keys.iter().position(|k| *k == key) {
                    Some(i) => i,
                    None => {
                        keys.push(key);
                        keys.len() - 1
                    }
                };
                terms.push((w, span, end, i));
            }
            row_terms.push(terms);
        }
        let lines: Vec<(MeasuringPoint, GirderQuantity)> = keys
            .iter()
            .map(|&(span, end, q)| {
                let x = if end {
                    bridge.spans()[span].length
                } else {
                    0.0
                };
                (MeasuringPoint { span, x }, q)
            })
            .collect();
        let sl = Arc::new(
            SectionLines::new(bridge, theory, &lines)
                .map_err(|e| ResponseError::Statics(e.to_string()))?,
        );
        self.cables.truncate(self.cables.len() - self.support_rows);
        for (row, terms) in rows.iter().zip(row_terms) {
            let slope = row.quantity == GirderQuantity::Slope;
            let v = modes
                .iter()
                .map(|m| {
                    terms
                        .iter()
                        .map(|&(w, span, end, _)| {
                            let xi = if end { 1.0 } else { 0.0 };
                            let s = &m.spans[span];
                            w * if slope {
                                s.track_slope(xi)
                            } else {
                                s.slope(xi)
                            }
                        })
                        .sum()
                })
                .collect();
            self.cables.push(PointData {
                point: MeasuringPoint { span: 0, x: 0.0 },
                v,
                m: Vec::new(),
                il: Line::Sections(
                    terms
                        .into_iter()
                        .map(|(w, _, _, i)| (w, sl.clone(), i))
                        .collect(),
                ),
            });
        }
        self.support_rows = rows.len();
        Ok(self)
    }

    /// The system a load is marched in and the plan of the modes `carried`: the modes'
    /// own for point forces, the edges' for a patch load (see [`MovingLoad::marched`]).
    pub(super) fn marched(&self, load: &MovingLoad, carried: Carried) -> (&ModalSystem, &Plan) {
        let i = carried as usize;
        let plans = [&self.plan_v, &self.plan_vm, &self.plan_all];
        if load.patch.is_none() {
            return (&self.sys, plans[i]);
        }
        let edges = self.edges.get_or_init(|| {
            let sys = self.sys.integrated();
            let plans = plans.map(|p| Plan::new(&sys, p.active.clone()));
            Arc::new(Edges { sys, plans })
        });
        (&edges.sys, &edges.plans[i])
    }

    pub(super) fn free_window(&self, w: &FreeWindow) -> Result<f64, ResponseError> {
        w.seconds(self.omega1)
    }

    /// The exact static curve of point `p` under the load, as a function of the position `x`
    /// of its front (the leading axle, or the leading patch's front edge).
    pub(super) fn static_exact_at(&self, p: usize, load: &MovingLoad, x: f64) -> f64 {
        self.static_exact_of(&self.points[p], load, x)
    }

    /// [`Prepared::static_exact_at`] of cable force `c`.
    pub(super) fn cable_static_exact_at(&self, c: usize, load: &MovingLoad, x: f64) -> f64 {
        self.static_exact_of(&self.cables[c], load, x)
    }

    fn static_exact_of(&self, pd: &PointData, load: &MovingLoad, x: f64) -> f64 {
        let mut s = 0.0;
        match load.patch {
            None => {
                for a in &load.axles {
                    if let Some((sp, xi)) = self.sys.locate(x - a.offset) {
                        s += a.force * pd.il.value(sp, xi * self.sys.span_length[sp]);
                    }
                }
            }
            Some(b) => {
                for a in &load.axles {
                    let front = x - a.offset;
                    s += a.force / b * self.influence_integral(pd, front - b, front);
                }
            }
        }
        s
    }

    /// Where an output's influence line may kink or jump along the bridge (from its left end):
    /// every support (the bridge's ends too: the line is 0 off it), and a deflection's or a
    /// section's own point; each with whether the line may jump there (not only kink).
    fn line_breaks(&self, pd: &PointData) -> Vec<(f64, bool)> {
        let sys = &self.sys;
        let n = sys.span_length.len();
        let jumps = pd.il.jumps();
        let mut out: Vec<(f64, bool)> = (0..=n)
            .map(|j| (support_position(sys, j), jumps || j == 0 || j == n))
            .collect();
        if let Line::Deflection(_) | Line::Section(..) = pd.il {
            let s = sys.span_start[pd.point.span] + pd.point.x;
            match out
                .iter_mut()
                .find(|b| (b.0 - s).abs() <= SAME_BREAK * sys.total)
            {
                Some(b) => b.1 |= jumps,
                None => out.push((s, jumps)),
            }
        }
        out
    }

    /// The one-sided limit of an output's line at its break `s` ([`Prepared::line_breaks`]),
    /// the load approaching it from the left (`left`) or the right: at a support, the span on
    /// that side at its end (0 beyond the bridge's ends), else at the line's own point.
    fn line_limit(&self, pd: &PointData, s: f64, left: bool) -> f64 {
        self.break_limit(pd, s, left, |span, x, left| pd.il.limit(span, x, left))
    }

    /// [`Prepared::line_limit`] with the line's one-sided values `limit(span, x, left)`.
    fn break_limit(
        &self,
        pd: &PointData,
        s: f64,
        left: bool,
        limit: impl Fn(usize, f64, bool) -> f64,
    ) -> f64 {
        match self.support_at(s, SAME_BREAK * self.sys.total) {
            Some(j) => self
                .support_end(j, left)
                .map_or(0.0, |(span, x)| limit(span, x, left)),
            None => limit(pd.point.span, pd.point.x, left),
        }
    }

    /// The support within `tol` of `s`, if any.
    fn support_at(&self, s: f64, tol: f64) -> Option<usize> {
        (0..=self.sys.span_length.len())
            .find(|&j| (support_position(&self.sys, j) - s).abs() <= tol)
    }

    /// Where a load at support `j` approaching from the left (`left`) or the right stands:
    /// the end of the span on that side, `(span, x)` (none beyond the bridge's ends).
    fn support_end(&self, j: usize, left: bool) -> Option<(usize, f64)> {
        let n = self.sys.span_length.len();
        match j {
            0 if left => None,
            j if j == n && !left => None,
            j if left => Some((j - 1, self.sys.span_length[j - 1])),
            j => Some((j, 0.0)),
        }
    }

    /// [`Prepared::static_exact_of`] of a point-force load at `x` where an axle stands on a
    /// break of the line (`line` its [`Prepared::line_breaks`]), with the load approaching
    /// from the left (`left`) or the right: that axle's term is the line's one-sided limit.
    fn static_limit_of(
        &self,
        pd: &PointData,
        load: &MovingLoad,
        line: &[(f64, bool)],
        x: f64,
        left: bool,
        supports: Option<&SupportRedundants>,
    ) -> f64 {
        let snap = SAME_BREAK * (self.sys.total + load.length());
        // Every axle's term: at a break of the line its one-sided limit, elsewhere the
        // line's value.
        let axles = |limit: &dyn Fn(f64) -> f64, value: &dyn Fn(usize, f64) -> f64| {
            let mut s = 0.0;
            for a in &load.axles {
                let at = x - a.offset;
                if let Some(&(b, _)) = line.iter().find(|b| (b.0 - at).abs() <= snap) {
                    s += a.force * limit(b);
                } else if let Some((sp, xi)) = self.sys.locate(at) {
                    s += a.force * value(sp, xi * self.sys.span_length[sp]);
                }
            }
            s
        };
        // A section's line where an axle stands on a support: its own span's closed form per
        // axle, and the redundants' terms once, from their sums over the axles.
        if let (Line::Section(sl, i), Some(sr)) = (&pd.il, supports)
            && Arc::ptr_eq(sl, &sr.lines)
            && let Some(u) = sr.at(x, left)
        {
            let own_limit =
                |b| self.break_limit(pd, b, left, |sp, x, l| sl.own_limit(*i, sp, x, l));
            let own = axles(&own_limit, &|sp, x| sl.own(*i, sp, x));
            return own + sl.of_redundants(*i, u);
        }
        axles(&|b| self.line_limit(pd, b, left), &|sp, x| {
            pd.il.value(sp, x)
        })
    }

    /// The exact static maximum `(position, value)` of `sign` times an output's curve, sampled
    /// as `ys` at the positions `xs`, refined on the closed form to `tol`. Under point forces
    /// the curve is smooth between known breaks (an axle on a support or on the line's own
    /// point, [`Prepared::line_breaks`]), which [`broken_max`] takes as pieces' ends (with
    /// their one-sided limits) instead of refining every sampled peak near them; where the
    /// breaks are too dense for that (long trains) and for patch loads (whose curves are the
    /// line's integrals, kinked only where the line jumps), [`true_max`].
    #[allow(clippy::too_many_arguments)]
    fn exact_max(
        &self,
        pd: &PointData,
        sign: f64,
        load: &MovingLoad,
        xs: &[f64],
        ys: &[f64],
        tol: f64,
        supports: Option<&SupportRedundants>,
    ) -> (f64, f64) {
        let mut f = |x: f64| sign * self.static_exact_of(pd, load, x);
        if load.patch.is_none() && !xs.is_empty() {
            let line = self.line_breaks(pd);
            let (x0, x1) = (xs[0], xs[xs.len() - 1]);
            let same = SAME_BREAK * (self.sys.total + load.length());
            // `(position, the curve may jump there)`, sorted, merged where they coincide.
            let mut breaks: Vec<(f64, bool)> = Vec::new();
            for a in &load.axles {
                for &(b, jump) in &line {
                    let x = b + a.offset;
                    if x >= x0 - same && x <= x1 + same {
                        breaks.push((x.clamp(x0, x1), jump));
                    }
                }
            }
            breaks.sort_by(|a, b| a.0.total_cmp(&b.0));
            breaks.dedup_by(|b, a| {
                let same_place = (b.0 - a.0).abs() <= same;
                if same_place {
                    a.1 |= b.1;
                }
                same_place
            });
            let at: Vec<f64> = breaks.iter().map(|b| b.0).collect();
            // Where the curve cannot jump both limits are its value: one evaluation.
            let mut known: Vec<[Option<f64>; 2]> = vec![[None; 2]; breaks.len()];
            let mut limit = |k: usize, left: bool| {
                let side = usize::from(left && breaks[k].1);
                if let Some(v) = known[k][side] {
                    return v;
                }
                let v = sign * self.static_limit_of(pd, load, &line, breaks[k].0, left, supports);
                known[k][side] = Some(v);
                v
            };
            if breaks.len() <= xs.len() / SAMPLES_PER_BREAK
                && let Some(m) = broken_max(xs, ys, &at, &mut f, &mut limit, tol)
            {
                return m;
            }
            return true_max_with_breaks(xs, ys, &mut f, tol, (&at, &mut limit));
        }
        true_max(xs, ys, &mut f, tol)
    }

    /// `int_x0^x1 eta_p(s) ds`, the integral of point `p`'s influence line over `[x0, x1]`
    /// (zero off the bridge), by Gauss-Legendre on each piece between the line's kinks (the
    /// supports and the point itself). The line is analytic between them and varies over
    /// metres, so on a patch (a metre or two) the rule is exact to rounding.
    fn influence_integral(&self, pd: &PointData, x0: f64, x1: f64) -> f64 {
        let sys = &self.sys;
        let (a, b) = (x0.max(0.0), x1.min(sys.total));
        if b <= a {
            return 0.0;
        }
        // A deflection line's kink at its point (a cable force's line has none inside a span).
        let at = match pd.il {
            Line::Deflection(_) | Line::Section(..) => {
                Some(sys.span_start[pd.point.span] + pd.point.x)
            }
            Line::Cable(..) | Line::Tower(..) | Line::Sections(..) => None,
        };
        let mut cuts: Vec<f64> = sys
            .span_start
            .iter()
            .copied()
            .chain(at)
            .filter(|&c| c > a && c < b)
            .collect();
        cuts.sort_unstable_by(f64::total_cmp);
        let mut sum = 0.0;
        let mut lo = a;
        for hi in cuts.into_iter().chain([b]) {
            // The piece's span, from its middle (the ends may be supports).
            let mid = 0.5 * (lo + hi);
            let sp = (sys.span_start.partition_point(|&st| st <= mid))
                .saturating_sub(1)
                .min(sys.span_length.len() - 1);
            let (start, l) = (sys.span_start[sp], sys.span_length[sp]);
            let w = hi - lo;
            for &(t, g) in crate::engine::quadrature::rule() {
                let x = (lo + t * w - start).clamp(0.0, l);
                sum += g * w * pd.il.value(sp, x);
            }
            lo = hi;
        }
        sum
    }

    /// The exact static curves of the outputs `outs` (each with its sign) under the load at the positions `j step` of the
    /// aligned grid `g` (`j step` up to the first at or past `xmax`): each point's influence
    /// line evaluated once per offset class and grid position, the curve a sum of lookups
    /// (the axles of a class stand at whole steps from each other). For a patch load the
    /// classes are its edges' (see [`MovingLoad::marched`]) and the table holds the line's
    /// running integral from the bridge's left end, accumulated from one position to the next
    /// ([`Prepared::influence_integral`]): a patch's value is the difference at its edges.
    /// `(positions, curves)`.
    fn exact_curves(
        &self,
        outs: &[(&PointData, f64)],
        load: &MovingLoad,
        g: &StaticGrid,
        xmax: f64,
    ) -> (Vec<f64>, Vec<Vec<f64>>) {
        let sys = &self.sys;
        let n = (xmax / g.step).ceil() as usize + 1;
        let xs: Vec<f64> = (0..n).map(|j| j as f64 * g.step).collect();
        // Influence-line positions `i step - remainder` that fall on the bridge.
        let len = (sys.total / g.step).ceil() as usize + 2;
        let forces = load.marched();
        // The section lines of one `SectionLines` for point forces: every line at every table
        // position at once (`[class][position][line]`, one solve of the redundants each).
        let shared = match load.patch {
            None => outs.iter().find_map(|(pd, _)| match &pd.il {
                Line::Section(sl, _) => Some(sl.clone()),
                _ => None,
            }),
            Some(_) => None,
        };
        let shared_tables: Vec<Vec<Vec<f64>>> = match &shared {
            Some(sl) => g
                .remainder
                .iter()
                .map(|&r| {
                    (0..len)
                        .map(|i| {
                            let mut v = vec![0.0; sl.len()];
                            if let Some((sp, xi)) = sys.locate(i as f64 * g.step - r) {
                                sl.values(sp, xi * sys.span_length[sp], &mut v);
                            }
                            v
                        })
                        .collect()
                })
                .collect(),
            None => Vec::new(),
        };
        let mut curves: Vec<Vec<f64>> = Vec::with_capacity(outs.len());
        for (p, &(pd, sign)) in outs.iter().enumerate() {
            // An output and its negative share their curve.
            if p > 0 && std::ptr::eq(outs[p - 1].0, pd) {
                let f = sign * outs[p - 1].1;
                let c = curves[p - 1].iter().map(|v| f * v).collect();
                curves.push(c);
                continue;
            }
            let line = match (&pd.il, &shared) {
                (Line::Section(sl, i), Some(s)) if Arc::ptr_eq(sl, s) => Some(*i),
                _ => None,
            };
            curves.push({
                let table: Vec<Vec<f64>> = g
                    .remainder
                    .iter()
                    .enumerate()
                    .map(|(class, &r)| {
                        let x = |i: usize| i as f64 * g.step - r;
                        match (load.patch, line) {
                            (None, Some(li)) => {
                                shared_tables[class].iter().map(|v| v[li]).collect()
                            }
                            (None, None) => (0..len)
                                .map(|i| match sys.locate(x(i)) {
                                    Some((sp, xi)) => pd.il.value(sp, xi * sys.span_length[sp]),
                                    None => 0.0,
                                })
                                .collect(),
                            (Some(_), _) => {
                                let mut acc = 0.0;
                                (0..len)
                                    .map(|i| {
                                        let from =
                                            if i == 0 { f64::NEG_INFINITY } else { x(i - 1) };
                                        acc += self.influence_integral(pd, from, x(i));
                                        acc
                                    })
                                    .collect()
                            }
                        }
                    })
                    .collect();
                // Past the table (the bridge), an edge's value stays the line's whole integral.
                let beyond = match load.patch {
                    None => 0.0,
                    Some(_) => self.influence_integral(pd, 0.0, sys.total),
                };
                let mut curve = vec![0.0; n];
                for (a, &(_, force)) in forces.iter().enumerate() {
                    let (t, k) = (&table[g.class[a]], g.shift[a]);
                    for (j, c) in curve.iter_mut().enumerate().skip(k) {
                        *c += sign * force * t.get(j - k).copied().unwrap_or(beyond);
                    }
                }
                curve
            });
        }
        (xs, curves)
    }

    /// The exact static values of the outputs `outs` (each with its sign) under the load with
    /// its front at `x`, into `out`, as `plan` gathers them ([`ExactPlan`]): for point forces
    /// the lines of each [`SectionLines`] (the sections', the support rotations') all at once
    /// (one solve of the redundants per axle, [`SectionLines::values`]), every other line
    /// once however many outputs share it (an output and its negative).
    fn static_exact_all(
        &self,
        plan: &mut ExactPlan,
        outs: &[(&PointData, f64)],
        load: &MovingLoad,
        x: f64,
        out: &mut [f64],
    ) {
        for (sl, sums) in &mut plan.shared {
            sums.iter_mut().for_each(|s| *s = 0.0);
            plan.buf.resize(sl.len(), 0.0);
            for a in &load.axles {
                if let Some((sp, xi)) = self.sys.locate(x - a.offset) {
                    sl.values(sp, xi * self.sys.span_length[sp], &mut plan.buf);
                    for (s, v) in sums.iter_mut().zip(plan.buf.iter()) {
                        *s += a.force * v;
                    }
                }
            }
        }
        for (p, source) in plan.sources.iter().enumerate() {
            let (pd, sign) = outs[p];
            out[p] = match source {
                ExactSource::Line(k, i) => sign * plan.shared[*k].1[*i],
                ExactSource::Lines(terms) => {
                    sign * terms
                        .iter()
                        .map(|&(w, k, i)| w * plan.shared[k].1[i])
                        .sum::<f64>()
                }
                ExactSource::Before => out[p - 1] * outs[p - 1].1 * sign,
                ExactSource::Own => sign * self.static_exact_of(pd, load, x),
            };
        }
    }

    /// `sign V_m(x_r) / omega_m^2` of an output (with `ModalShape::Moment`, `sign M_m(x_r) /
    /// omega_m^2`): its static modal curve is `sign sum_m c_m F_m`.
    pub(super) fn weights_of(&self, pd: &PointData, sign: f64, shape: ModalShape) -> Vec<f64> {
        let per_mode = match shape {
            ModalShape::Deflection => &pd.v,
            ModalShape::Moment => &pd.m,
        };
        (0..self.sys.n())
            .map(|m| sign * per_mode[m] / (self.sys.omega[m] * self.sys.omega[m]))
            .collect()
    }

    /// Maxima of the static modal and exact curves over the leading axle's position, each
    /// `(position, value)`, on `n` samples, refined on the closed form (the modal curve by
    /// Newton on its derivative, the exact one by Brent). Independent of the speed.
    /// With `moments`, each point's static modal moment extreme too
    /// ([`PointStatics::moment`]).
    pub(crate) fn static_maxima(
        &self,
        load: &MovingLoad,
        n: usize,
        moments: bool,
    ) -> Vec<PointStatics> {
        let outs: Vec<(&PointData, f64)> = self.points.iter().map(|pd| (pd, 1.0)).collect();
        let deflection = self.static_extrema(&outs, Carried::Deflection, load, n);
        let moment = if moments {
            self.static_moment_extremes(load, n)
        } else {
            vec![0.0; self.points.len()]
        };
        deflection
            .into_iter()
            .zip(moment)
            .map(|(deflection, moment)| PointStatics { deflection, moment })
            .collect()
    }

    /// Each point's static modal moment (`sum_m M_m(x_r) F_m(x) / omega_m^2`, same modes) of
    /// the larger magnitude over the leading axle's position, signed: its maximum and its
    /// minimum each refined on the closed form, as the deflection's modal static maximum is.
    fn static_moment_extremes(&self, load: &MovingLoad, n: usize) -> Vec<f64> {
        let outs: Vec<(&PointData, f64)> = self
            .points
            .iter()
            .flat_map(|pd| [(pd, 1.0), (pd, -1.0)])
            .collect();
        let carried = Carried::DeflectionAndMoment;
        let at = self.static_positions_of(load, carried, n);
        let maxima = self.modal_static_maxima(&outs, ModalShape::Moment, carried, load, &at);
        // The first of equal magnitudes is the maximum's.
        maxima
            .chunks(2)
            .map(|c| if c[0].1 >= c[1].1 { c[0].1 } else { -c[1].1 })
            .collect()
    }

    /// The positions of the leading axle the static curves under `load` are sampled at (`n`
    /// asked, at least [`static_positions`]' floor).
    fn static_positions_of(
        &self,
        load: &MovingLoad,
        carried: Carried,
        n: usize,
    ) -> StaticPositions {
        let (sys, _) = self.marched(load, carried);
        let xmax = sys.total + load.length();
        // The bridge's spans (the marched system of a patch has the track beyond too).
        let n = static_positions(n, load.axles.len(), &self.sys.span_length, xmax);
        let dx = xmax / (n - 1) as f64;
        let xs: Vec<f64> = (0..n)
            .map(|k| if k + 1 == n { xmax } else { dx * k as f64 })
            .collect();
        StaticPositions {
            xs,
            dx,
            tol: MAXIMUM_TIME_TOLERANCE * xmax,
        }
    }

    /// The static maxima and minima of every cable force ([`Prepared::with_cable_force`]),
    /// as [`Prepared::static_maxima`] (every mode carried: a mode's `H_p,m` does not vanish
    /// where its deflection does at the points).
    pub(crate) fn cable_statics(&self, load: &MovingLoad, n: usize) -> Vec<CableStatics> {
        if self.cables.is_empty() {
            return Vec::new();
        }
        let outs = self.cable_outputs();
        signed_rows(&self.static_extrema(&outs, Carried::All, load, n))
    }

    /// [`Prepared::cable_statics`] of each of an envelope's loads, whose exact extremes count
    /// only above the other loads': an extreme that provably stays below another load's
    /// (its samples' upper bound below that load's best sample or refined extreme), and below
    /// the opposite extreme's samples (so that the side of the larger magnitude is known
    /// without it), keeps its best sample unrefined. The envelope never takes it.
    ///
    /// The loads are sampled together, a few at a time (as many as [`STATIC_SAMPLES_HELD`]
    /// bytes of samples hold, the heaviest first), so that every load's samples set the floors
    /// before any is refined, and the refinements of all of them run in parallel.
    pub(crate) fn cable_statics_of_loads(
        &self,
        loads: &[MovingLoad],
        n: usize,
    ) -> Vec<Vec<CableStatics>> {
        if self.cables.is_empty() {
            return vec![Vec::new(); loads.len()];
        }
        let outs = self.cable_outputs();
        let weight = |t: usize| -> f64 { loads[t].axles.iter().map(|a| a.force.abs()).sum() };
        let mut order: Vec<usize> = (0..loads.len()).collect();
        order.sort_by(|&a, &b| weight(b).total_cmp(&weight(a)));
        // Each load holds one curve per row (the minima are the maxima's negatives).
        let held = (self.cables.len() * (n + 2) * std::mem::size_of::<f64>()).max(1);
        let chunk = (STATIC_SAMPLES_HELD / held).clamp(1, loads.len());
        let floors = StaticFloors::new(self);
        let mut found: Vec<Vec<StaticMaxima>> = vec![Vec::new(); loads.len()];
        for group in order.chunks(chunk) {
            let samples: Vec<StaticSamples> = group
                .par_iter()
                .map(|&t| self.static_samples_of(&outs, Carried::All, &loads[t], n))
                .collect();
            // Every output of every load: its samples' bounds, the floors from every sample.
            let bounds: Vec<Vec<SampleBounds>> =
                samples.par_iter().map(|s| s.bounds(&outs)).collect();
            for b in &bounds {
                for (p, b) in b.iter().enumerate() {
                    floors.raise(p, b.best.1);
                }
            }
            // The refinements, the likeliest extremes first (so that they raise the floors
            // the others are held to).
            let mut tasks: Vec<(usize, usize)> = (0..group.len())
                .flat_map(|g| (0..outs.len()).map(move |p| (g, p)))
                .collect();
            tasks.sort_by(|a, b| bounds[b.0][b.1].upper.total_cmp(&bounds[a.0][a.1].upper));
            let done: Vec<((usize, usize), (f64, f64))> = tasks
                .into_par_iter()
                .map(|(g, p)| {
                    let (s, b) = (&samples[g], &bounds[g][p]);
                    let exact = match b.below(floors.get(p)) {
                        Some(best) => best,
                        None => {
                            let e = s.refine(self, &outs, p, &loads[group[g]]);
                            floors.raise(p, e.1);
                            e
                        }
                    };
                    ((g, p), exact)
                })
                .collect();
            let mut exact = vec![vec![(0.0, 0.0); outs.len()]; group.len()];
            for ((g, p), e) in done {
                exact[g][p] = e;
            }
            for ((&t, s), e) in group.iter().zip(samples).zip(exact) {
                found[t] = s.modal.into_iter().zip(e).collect();
            }
        }
        found.into_iter().map(|e| signed_rows(&e)).collect()
    }

    /// The cable-like rows' outputs: each row's maximum, then its minimum (the maximum of
    /// its negative).
    fn cable_outputs(&self) -> Vec<(&PointData, f64)> {
        self.cables
            .iter()
            .flat_map(|pd| [(pd, 1.0), (pd, -1.0)])
            .collect()
    }

    /// The maxima of `sign` times the static curves of the outputs `outs`.
    fn static_extrema(
        &self,
        outs: &[(&PointData, f64)],
        carried: Carried,
        load: &MovingLoad,
        n: usize,
    ) -> Vec<StaticMaxima> {
        let s = self.static_samples_of(outs, carried, load, n);
        // Each output's refinement is its own: in parallel.
        let exact: Vec<(f64, f64)> = (0..outs.len())
            .into_par_iter()
            .map(|p| s.refine(self, outs, p, load))
            .collect();
        s.modal.into_iter().zip(exact).collect()
    }

    /// The static curves of `outs` under `load` sampled (`n` positions by default): their
    /// modal maxima beside their exact samples (one worker each).
    fn static_samples_of(
        &self,
        outs: &[(&PointData, f64)],
        carried: Carried,
        load: &MovingLoad,
        n: usize,
    ) -> StaticSamples {
        let (sys, _) = self.marched(load, carried);
        let at = self.static_positions_of(load, carried, n);
        let (modal, (xs, exact)) = rayon::join(
            || self.modal_static_maxima(outs, ModalShape::Deflection, carried, load, &at),
            || self.exact_curve_samples(outs, load, &at, sys.total),
        );
        StaticSamples {
            modal,
            xs,
            exact,
            tol: at.tol,
            supports: self.support_redundants(outs, load),
        }
    }

    /// [`SupportRedundants`] of `load` for the section lines among `outs` (none under a patch
    /// load, or without section lines).
    fn support_redundants(
        &self,
        outs: &[(&PointData, f64)],
        load: &MovingLoad,
    ) -> Option<SupportRedundants> {
        if load.patch.is_some() {
            return None;
        }
        let lines = outs.iter().find_map(|(pd, _)| match &pd.il {
            Line::Section(sl, _) => Some(sl.clone()),
            _ => None,
        })?;
        let sys = &self.sys;
        let n = sys.span_length.len();
        let snap = SAME_BREAK * (sys.total + load.length());
        let mut at: Vec<f64> = (0..=n)
            .flat_map(|j| {
                load.axles
                    .iter()
                    .map(move |a| support_position(sys, j) + a.offset)
            })
            .collect();
        at.sort_by(f64::total_cmp);
        at.dedup();
        let sums = at
            .iter()
            .map(|&x| {
                [true, false].map(|left| {
                    let mut u = vec![0.0; lines.redundants_len()];
                    for a in &load.axles {
                        let here = x - a.offset;
                        // As `line_limit` at a support: the span on the load's side, at its end.
                        let end = match self.support_at(here, snap) {
                            Some(j) => self.support_end(j, left),
                            None => sys
                                .locate(here)
                                .map(|(sp, xi)| (sp, xi * sys.span_length[sp])),
                        };
                        if let Some((span, xi)) = end {
                            lines.add_redundants(span, xi, a.force, &mut u);
                        }
                    }
                    u
                })
            })
            .collect();
        Some(SupportRedundants { lines, at, sums })
    }

    /// The exact static curves of `outs` under `load` and their positions: on a grid aligned
    /// to the train when that is cheaper (see `exact_curves`), else at the positions `at`
    /// (the front's travel over the marched system `total` long).
    fn exact_curve_samples(
        &self,
        outs: &[(&PointData, f64)],
        load: &MovingLoad,
        at: &StaticPositions,
        total: f64,
    ) -> (Vec<f64>, Vec<Vec<f64>>) {
        let (xs, n) = (&at.xs, at.xs.len());
        let xmax = xs[n - 1];
        let aligned = load_static_grid(load, at.dx, xmax, total, n);
        match &aligned {
            Some(g) => self.exact_curves(outs, load, g, xmax),
            None => {
                // An output that is the negative of the one before it (a row's minimum) takes
                // that one's curve negated, below: only the others' samples are kept.
                let own: Vec<usize> = (0..outs.len())
                    .filter(|&p| negative_of(outs, p).is_none())
                    .collect();
                let mut exact = vec![Vec::new(); outs.len()];
                for &p in &own {
                    exact[p] = vec![0.0; n];
                }
                let mut plan = ExactPlan::new(outs, load);
                let mut exact_here = vec![0.0; outs.len()];
                for (j, &x) in xs.iter().enumerate() {
                    self.static_exact_all(&mut plan, outs, load, x, &mut exact_here);
                    for &p in &own {
                        exact[p][j] = exact_here[p];
                    }
                }
                (xs.to_vec(), exact)
            }
        }
    }

    /// Position samples the static maxima use by default.
    pub(crate) fn static_samples(&self) -> usize {
        let waves: f64 = self.max_omega.sqrt() / self.omega1.sqrt();
        ((64.0 * self.sys.span_length.len() as f64) + 16.0 * waves).min(20_000.0) as usize
    }
}

/// Where [`Prepared::static_exact_all`] takes an output's exact static value from.
enum ExactSource {
    /// Line `i` of shared [`SectionLines`] `k`.
    Line(usize, usize),
    /// A weighted sum of shared lines, `(weight, k, i)`.
    Lines(Vec<(f64, usize, usize)>),
    /// The output before it (the same line), with its own sign.
    Before,
    /// Its own line, evaluated alone.
    Own,
}

/// The [`SectionLines`] of some outputs under a load, each with its lines' sums at the current
/// position, and where each output's value comes from: gathered once per set of outputs, not
/// once per position.
struct ExactPlan {
    shared: Vec<(Arc<SectionLines>, Vec<f64>)>,
    sources: Vec<ExactSource>,
    buf: Vec<f64>,
}

impl ExactPlan {
    fn new(outs: &[(&PointData, f64)], load: &MovingLoad) -> ExactPlan {
        let mut shared: Vec<(Arc<SectionLines>, Vec<f64>)> = Vec::new();
        let mut index = |sl: &Arc<SectionLines>| -> usize {
            match shared.iter().position(|(s, _)| Arc::ptr_eq(s, sl)) {
                Some(k) => k,
                None => {
                    shared.push((sl.clone(), vec![0.0; sl.len()]));
                    shared.len() - 1
                }
            }
        };
        let sources = outs
            .iter()
            .enumerate()
            .map(|(p, (pd, _))| match (&pd.il, load.patch) {
                (Line::Section(sl, i), None) => ExactSource::Line(index(sl), *i),
                (Line::Sections(terms), None) => {
                    ExactSource::Lines(terms.iter().map(|(w, sl, i)| (*w, index(sl), *i)).collect())
                }
                _ if p > 0 && std::ptr::eq(outs[p - 1].0, *pd) => ExactSource::Before,
                _ => ExactSource::Own,
            })
            .collect();
        ExactPlan {
            shared,
            sources,
            buf: Vec::new(),
        }
    }
}

/// The output before `p` when `p` is its negative (the same output, the opposite sign: a
/// row's minimum after its maximum, as [`Prepared::cable_statics`] lists them).
fn negative_of(outs: &[(&PointData, f64)], p: usize) -> Option<usize> {
    let q = p.checked_sub(1)?;
    (std::ptr::eq(outs[q].0, outs[p].0) && outs[q].1 == -outs[p].1).then_some(q)
}

/// The bytes of static samples an envelope's loads hold at once
/// ([`Prepared::cable_statics_of_loads`]).
const STATIC_SAMPLES_HELD: usize = 64 << 20;

/// [`Prepared::cable_outputs`]' maxima back to rows: each row's maximum and minimum in the
/// curve's own sign (`0 - v`: a zero minimum is +0, not -0).
fn signed_rows(e: &[StaticMaxima]) -> Vec<CableStatics> {
    let neg = |((xs, vs), (xe, ve)): StaticMaxima| ((xs, 0.0 - vs), (xe, 0.0 - ve));
    e.chunks(2).map(|c| [c[0], neg(c[1])]).collect()
}

/// One load's static curves sampled ([`Prepared::static_samples_of`]): each output's modal
/// maximum, and its exact curve at the positions `xs` (none of its own for an output that is
/// the negative of the one before it: that one's is read negated).
struct StaticSamples {
    modal: Vec<(f64, f64)>,
    xs: Vec<f64>,
    exact: Vec<Vec<f64>>,
    /// The tolerance of the maxima's positions.
    tol: f64,
    /// The section lines' redundants where an axle stands on a support.
    supports: Option<SupportRedundants>,
}

/// The redundants of a load under point forces, summed over its axles, at each position of
/// its front where an axle stands on a support (`support + offset`), for each side the load
/// approaches from: the same for every section line of the [`SectionLines`] `lines` (they
/// differ only in their own span's closed form), so that a break's limit of every section's
/// line takes them from here instead of solving them axle by axle
/// ([`Prepared::static_limit_of`]).
struct SupportRedundants {
    lines: Arc<SectionLines>,
    /// The positions, sorted, and per position the sums `[from the left, from the right]`.
    at: Vec<f64>,
    sums: Vec<[Vec<f64>; 2]>,
}

impl SupportRedundants {
    /// The sums at `x` from the side `left`, when `x` is one of the positions.
    fn at(&self, x: f64, left: bool) -> Option<&[f64]> {
        let k = self.at.partition_point(|&a| a < x);
        (self.at.get(k) == Some(&x)).then(|| &self.sums[k][usize::from(!left)][..])
    }
}

impl StaticSamples {
    /// Output `p`'s exact samples: its own, or the negatives of the output's before it.
    fn curve<'a>(&'a self, outs: &[(&PointData, f64)], p: usize) -> std::borrow::Cow<'a, [f64]> {
        match (self.exact[p].is_empty(), negative_of(outs, p)) {
            (true, Some(q)) => self.exact[q].iter().map(|v| -v).collect(),
            _ => std::borrow::Cow::Borrowed(&self.exact[p]),
        }
    }

    /// What every output's samples bound (an output that is the negative of the one before
    /// it from that one's, without its curve negated).
    fn bounds(&self, outs: &[(&PointData, f64)]) -> Vec<SampleBounds> {
        let mut out: Vec<SampleBounds> = Vec::with_capacity(outs.len());
        for p in 0..outs.len() {
            let b = match (self.exact[p].is_empty(), negative_of(outs, p)) {
                (true, Some(q)) => out[q].negated(),
                _ => sample_bounds(&self.xs, &self.exact[p]),
            };
            out.push(b);
        }
        out
    }

    /// Output `p`'s exact maximum `(x, value)`, refined on its influence line from the samples.
    fn refine(
        &self,
        prep: &Prepared,
        outs: &[(&PointData, f64)],
        p: usize,
        load: &MovingLoad,
    ) -> (f64, f64) {
        let (pd, sign) = outs[p];
        let supports = self.supports.as_ref();
        prep.exact_max(
            pd,
            sign,
            load,
            &self.xs,
            &self.curve(outs, p),
            self.tol,
            supports,
        )
    }
}

/// The positions of the leading axle a load's static curves are sampled at
/// ([`Prepared::static_positions_of`]).
pub(super) struct StaticPositions {
    /// The positions, `dx` apart but the last (the end of the travel).
    pub(super) xs: Vec<f64>,
    pub(super) dx: f64,
    /// The tolerance of the maxima's positions.
    pub(super) tol: f64,
}

/// The quantity of a point's static modal curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ModalShape {
    /// The deflection (a cable force's `H_p`), from [`PointData::v`].
    Deflection,
    /// The sagging moment, from [`PointData::m`].
    Moment,
}

/// Per point: `(position, value)` of the static modal maximum and of the exact static maximum.
pub(crate) type StaticMaxima = ((f64, f64), (f64, f64));

/// A point's statics under a load (speed-independent), from [`Prepared::static_maxima`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PointStatics {
    /// The deflection's static maxima, modal and exact.
    pub(crate) deflection: StaticMaxima,
    /// The static modal moment of the larger magnitude, signed ([`MomentExtrema::static_extreme`];
    /// 0 when moments were not asked for).
    ///
    /// [`MomentExtrema::static_extreme`]: super::MomentExtrema::static_extreme
    pub(crate) moment: f64,
}

#[cfg(test)]
mod tests {
    use super::super::maxima::brent_min;
    use super::*;
    use crate::model::Tower;

    /// A section line's limits where an axle stands on a support, from the redundants summed
    /// over the axles once ([`SupportRedundants`]), are the axle-by-axle sums
    /// ([`Prepared::static_limit_of`] without them) to 1e-13 of the sums' magnitudes: every
    /// deflection, moment and shear line at six sections per span, both sides, at every such
    /// position of HSLM-A1 (49 axles), on the paper's hinged girder with hinged saddles and on
    /// a continuous girder (whose support moments are redundants too).
    #[test]
    fn support_limits_from_summed_redundants_are_the_axles_sums() {
        use crate::engine::trains::builtin_for;
        use crate::engine::{ModeLimit, natural_modes};
        use crate::model::{Connection, Girder};
        for girder in [Girder::Hinged, Girder::Continuous] {
            let b = crate::examples::innoshima_kn(girder, Connection::Hinged, 0.0);
            let th = Theory::default();
            let limit = ModeLimit {
                max_modes: Some(4),
                max_omega: None,
            };
            let modes = natural_modes(&b, th, limit).unwrap().modes;
            let sections =
                super::super::section_points(&b, super::super::SectionSpacing::PerSpan(6)).unwrap();
            let prep = Prepared::new(&b, &th, &modes, &[], &Damping::None)
                .unwrap()
                .with_sections(&b, &th, &modes, &sections)
                .unwrap();
            let load = builtin_for(&b, "HSLM-A1").unwrap().at(50.0);
            let outs = prep.cable_outputs();
            let sr = prep
                .support_redundants(&outs, &load)
                .expect("section lines");
            let total: f64 = load.axles.iter().map(|a| a.force.abs()).sum();
            let mut compared = 0;
            for pd in &prep.cables {
                let line = prep.line_breaks(pd);
                let scale = (0..=40)
                    .map(|k| prep.static_exact_of(pd, &load, k as f64 * 50.0).abs())
                    .fold(total * 1e-6, f64::max);
                for &x in &sr.at {
                    for left in [true, false] {
                        assert!(sr.at(x, left).is_some());
                        let fast = prep.static_limit_of(pd, &load, &line, x, left, Some(&sr));
                        let slow = prep.static_limit_of(pd, &load, &line, x, left, None);
                        assert!(
                            (fast - slow).abs() <= 1e-13 * scale.max(slow.abs()),
                            "{girder:?} {:?} at {x} ({left}): {fast} against {slow}",
                            pd.point
                        );
                        compared += 1;
                    }
                }
            }
            assert!(compared > 10_000, "{compared}");
        }
    }

    /// The exact static extremes of real section lines (deflection, moment and shear at a
    /// few sections, one at a support) of a continuous three-span girder with hinged saddles
    /// (moment, cable and no bearing unknowns) under one force are those of an exhaustive
    /// search: the curve on 40001 positions, its five highest sampled peaks refined by Brent's
    /// method, and every break's one-sided limits extrapolated (a quadratic through the
    /// curve 1, 2 and 3 mm from it: no limit code of the search's own). Values to 1e-12 of
    /// the line's largest magnitude; positions to the tolerance where the extreme is at a
    /// break, else to what the values resolve near a smooth peak (1e-6 of the bridge's
    /// length: the curve is flat to rounding over about that).
    #[test]
    fn exact_static_extremes_are_an_exhaustive_searchs() {
        use crate::engine::{ModeLimit, natural_modes};
        use crate::model::{Connection, Girder};
        let b = crate::examples::innoshima(Girder::Continuous, Connection::Hinged, 0.0);
        let th = Theory::default();
        let limit = ModeLimit {
            max_modes: Some(4),
            max_omega: None,
        };
        let modes = natural_modes(&b, th, limit).unwrap().modes;
        let sections = [
            MeasuringPoint { span: 0, x: 100.0 },
            MeasuringPoint { span: 1, x: 0.0 },
            MeasuringPoint { span: 1, x: 290.0 },
            MeasuringPoint { span: 2, x: 250.0 },
        ];
        let prep = Prepared::new(&b, &th, &modes, &[], &Damping::None)
            .unwrap()
            .with_sections(&b, &th, &modes, &sections)
            .unwrap();
        let load = MovingLoad::single(1.0, 20.0);
        let got = prep.cable_statics(&load, prep.static_samples());
        let xmax = prep.sys.total + load.length();
        let tol = MAXIMUM_TIME_TOLERANCE * xmax;
        let n = 40_001;
        let xs: Vec<f64> = (0..n).map(|k| xmax * k as f64 / (n - 1) as f64).collect();
        for (row, pd) in prep.cables.iter().enumerate() {
            let f = |x: f64| prep.static_exact_of(pd, &load, x);
            let ys: Vec<f64> = xs.iter().map(|&x| f(x)).collect();
            let scale = ys.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
            let breaks: Vec<f64> = prep.line_breaks(pd).iter().map(|b| b.0).collect();
            for (side, sign) in [(0, 1.0), (1, -1.0)] {
                // The dense search: its five highest sampled peaks, refined.
                let g = |x: f64| sign * f(x);
                let mut peaks: Vec<usize> = (1..n - 1)
                    .filter(|&j| {
                        sign * ys[j] >= sign * ys[j - 1] && sign * ys[j] >= sign * ys[j + 1]
                    })
                    .collect();
                peaks.sort_by(|&a, &c| (sign * ys[c]).total_cmp(&(sign * ys[a])));
                let mut want = (xs[0], sign * ys[0]);
                for &j in peaks.iter().take(5) {
                    let (x, v) = brent_min(&mut |x| -g(x), xs[j - 1], xs[j + 1], tol);
                    if -v > want.1 {
                        want = (x, -v);
                    }
                }
                let mut at_break = false;
                for &br in &breaks {
                    for d in [-1e-3, 1e-3] {
                        let x = |k: f64| br + k * d;
                        if x(3.0) < 0.0 || x(3.0) > xmax {
                            continue;
                        }
                        let v = 3.0 * g(x(1.0)) - 3.0 * g(x(2.0)) + g(x(3.0));
                        if v > want.1 {
                            want = (br, v);
                            at_break = true;
                        }
                    }
                }
                let (x, v) = got[row][side].1;
                let v = sign * v;
                assert!(
                    (v - want.1).abs() <= 1e-12 * scale,
                    "row {row} side {side}: {v} at {x}, dense {} at {}",
                    want.1,
                    want.0
                );
                let dx = if at_break { 2.0 * tol } else { 1e-6 * xmax };
                assert!(
                    (x - want.0).abs() <= dx,
                    "row {row} side {side}: at {x}, dense at {} (a break: {at_break})",
                    want.0
                );
            }
        }
    }

    /// A tower's force is the right side's `H_p` less the left side's, an absent side pulling
    /// with nothing: a backstay tower at the left girder end (backstay 0, segment 1), an
    /// interior one (segments 1 and 2), one where the cable ends on the tower (no right side).
    #[test]
    fn tower_force_is_right_less_left() {
        let tower = Tower {
            height: 100.0,
            youngs_modulus: 2.1e7,
            moment_of_inertia: 5.0,
            axial_force: 0.0,
        };
        let t = |left, right| SaddleTower {
            support: 0,
            tower,
            left,
            right,
        };
        let h = [3.0, 7.5, -2.0];
        let of = |c: usize| h[c];
        assert_eq!(tower_force(&t(Some(0), Some(1)), of), 4.5);
        assert_eq!(tower_force(&t(Some(1), Some(2)), of), -9.5);
        assert_eq!(tower_force(&t(Some(2), None), of), 2.0);
        assert_eq!(tower_force(&t(None, Some(1)), of), 7.5);
    }
}
