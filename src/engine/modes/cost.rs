//! Work estimate of the mode solve in core-seconds, for refusing a request before it runs (the
//! unit of the moving-load estimate, [`crate::engine::response::cost`]).
//!
//! The solve spends its time in dense factorisations whose sizes the bridge fixes:
//! * every evaluation of the count or of `det Phi` (the bisection steps and Brent's method)
//!   assembles `Phi` from one span solution per span, projects it onto its family and factors
//!   it (a nonsymmetric Schur form on the paper's model, a symmetric eigensolution on the exact
//!   one);
//! * every window around a cluster of span frequencies that holds a root takes the singular
//!   values of the global boundary system (`4 n + n_H` square) at each pole of the cluster;
//! * every mode's shape takes one LU factorisation of the global system (a single root), or
//!   one singular value decomposition with vectors per group of equal frequencies, whose
//!   members are then mass-orthonormalised pairwise.
//!
//! The estimate counts those factorisations from what is cheap to know before solving (the
//! span frequencies, the sizes of the matrices) and prices them per floating-point operation;
//! the constants were calibrated against the release build on the project's 2-core machine
//! (`examples/calibrate_modes.rs`, CPU time of the solving thread; estimate and measurement of
//! every case there agree within a factor of 2, figures in the README). The solve runs on one
//! core: the estimate is the time it takes.

use super::{ModeLimit, ModesError, Solver};
use crate::engine::frequency::Unknowns;
use crate::model::{Bridge, Girder, Theory};

/// Seconds per mode and span of the root finding (the span solutions of its evaluations of
/// the count and the determinant, and their bookkeeping).
const ROOT_SPAN: f64 = 8.0e-6;
/// Seconds per mode and operation of the root finding's factorisations, per `n_x^2 u + u^3`
/// (`u` the family's unknowns: the congruence onto the family, then the factorisation).
const ROOT_FLOP: f64 = 2.3e-9;
/// Evaluations of the set-up (the upper bound of the range, the first counts), in modes' worth
/// of root finding.
const SETUP_MODES: f64 = 10.0;
/// Seconds per span solution (one span's basis at one frequency).
const SPAN_SOLUTION: f64 = 2.0e-6;
/// Seconds per entry of the global system (assembly, equilibration).
const SYSTEM_ENTRY: f64 = 2.0e-9;
/// Seconds per `s^3` of the LU factorisation of the global system (`s` its size).
const LU_CUBE: f64 = 1.8e-10;
/// Seconds per `s^3` of a singular value decomposition of the global system.
const SVD_CUBE: f64 = 1.8e-9;
/// Seconds per mass product of two shapes on one span (closed form).
const MASS_PRODUCT: f64 = 0.22e-6;
/// Seconds per deflection sample of the sign convention (the largest deflection of a shape on
/// a grid of about one sample per radian of its shortest wave).
const SIGN_SAMPLE: f64 = 40e-9;
/// Seconds per value of a shape sampled by the caller (deflection, slope and moment at a
/// point, one mode).
const SHAPE_SAMPLE: f64 = 0.15e-6;

/// What one solve will do, counted before it runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveWork {
    /// Spans.
    pub spans: usize,
    /// Unknowns of the flexibility form (tower moments and cable forces).
    pub unknowns: usize,
    /// Unknowns per family (one family, or the symmetric and antisymmetric ones).
    pub family_sizes: Vec<usize>,
    /// Size of the global boundary system (`4 n + n_H`).
    pub system: usize,
    /// Modes the solve returns (at most).
    pub modes: usize,
    /// Sizes of the groups of equal frequencies expected (from the multiple span frequencies).
    pub groups: Vec<usize>,
    /// Shape values the caller samples per mode (0: none).
    pub samples_per_mode: usize,
}

impl SolveWork {
    /// The work of solving `bridge` for the modes within `limit`, with `samples_per_mode` shape
    /// values sampled per mode afterwards. Costs a few span-frequency lists, no factorisation.
    pub fn new(
        bridge: &Bridge,
        theory: Theory,
        limit: ModeLimit,
        samples_per_mode: usize,
    ) -> Result<SolveWork, ModesError> {
        let solver = Solver::new(bridge, theory);
        let unknowns = Unknowns::of(bridge).len();
        let family_sizes: Vec<usize> = solver.families.iter().map(|f| f.basis.ncols()).collect();
        let top = range_top(&solver, limit, unknowns)?;
        let mut poles_below = 0usize;
        let mut all: Vec<(f64, usize)> = Vec::new();
        for f in 0..solver.families.len() {
            let poles = solver.poles(f, top)?;
            poles_below += poles.iter().map(|p| p.1).sum::<usize>();
            all.extend(poles.iter().copied());
        }
        let mut groups = expected_groups(bridge, all);
        let modes = match limit.max_modes {
            // A limit never splits a group: the one it ends in comes whole.
            Some(k) => k + groups.iter().copied().max().unwrap_or(1) - 1,
            // At most the span frequencies below the limit and the bearings' deflections
            // (N = J + n_d - neg(Phi) <= J + n_d).
            None => poles_below + bridge.elastic_supports().len(),
        };
        // The groups in the range: the range's top is a bound, above the last mode.
        let share = if poles_below > 0 {
            (modes as f64 / poles_below as f64).min(1.0)
        } else {
            1.0
        };
        let keep = (groups.len() as f64 * share).ceil() as usize;
        groups.truncate(keep);
        Ok(SolveWork {
            spans: bridge.spans().len(),
            unknowns,
            family_sizes,
            system: 4 * bridge.spans().len()
                + bridge.cable_unknowns()
                + bridge.elastic_supports().len(),
            modes,
            groups,
            samples_per_mode,
        })
    }

    /// Seconds of root finding per mode: the span solutions and the factorisations of its
    /// evaluations of the count and the determinant.
    fn root_seconds(&self) -> f64 {
        let nx = self.unknowns as f64;
        let families = self.family_sizes.len().max(1) as f64;
        let flops: f64 = self
            .family_sizes
            .iter()
            .map(|&u| {
                let u = u as f64;
                nx * nx * u + u * u * u
            })
            .sum::<f64>()
            / families;
        self.spans as f64 * ROOT_SPAN + flops * ROOT_FLOP
    }

    /// The estimated time on one core of the frequencies alone (the roots, no shape), in
    /// seconds.
    pub fn frequencies_core_seconds(&self) -> f64 {
        (SETUP_MODES + self.modes as f64) * self.root_seconds()
    }

    /// The estimated time on one core, in seconds.
    pub fn core_seconds(&self) -> f64 {
        let s = self.system as f64;
        let n = self.spans as f64;
        let m = self.modes as f64;
        let grouped: usize = self.groups.iter().sum();
        let singles = self.modes.saturating_sub(grouped) as f64;
        let roots = (SETUP_MODES + m) * self.root_seconds();
        // The global system per shape: its assembly, then an LU factorisation for a single
        // root; for a group, the singular values at its pole (the window), a decomposition
        // with vectors and the pairwise mass products of its members (orthonormalisation,
        // symmetry adaptation).
        let assembly = n * SPAN_SOLUTION + s * s * SYSTEM_ENTRY;
        let shapes = singles * (assembly + LU_CUBE * s * s * s)
            + self
                .groups
                .iter()
                .map(|&g| {
                    2.0 * (assembly + SVD_CUBE * s * s * s)
                        + 3.0 * (g * g) as f64 * n * MASS_PRODUCT
                })
                .sum::<f64>();
        // The sign of every shape: about pi samples per half-wave over the bridge, and the
        // k-th mode has about k half-waves, plus 8 samples a span.
        let sign = SIGN_SAMPLE * (std::f64::consts::PI * m * m / 2.0 + 8.0 * n * m);
        let sampling = m * self.samples_per_mode as f64 * SHAPE_SAMPLE + m * n * MASS_PRODUCT;
        roots + shapes + sign + sampling
    }
}

/// The groups of equal frequencies a solve will meet, from its span frequencies: a frequency
/// shared by `m` spans of a hinged girder is a root of multiplicity `m` (the spans vibrate
/// alone), `m - 1` with a cable (one combination moves it). A continuous girder couples its
/// spans, and its equal span frequencies split.
fn expected_groups(bridge: &Bridge, mut poles: Vec<(f64, usize)>) -> Vec<usize> {
    if bridge
        .supports()
        .iter()
        .any(|s| s.girder == Girder::Continuous)
    {
        return Vec::new();
    }
    poles.sort_by(|a, b| a.0.total_cmp(&b.0));
    let coupled = usize::from(bridge.cable().is_some());
    let mut groups = Vec::new();
    let mut i = 0;
    while i < poles.len() {
        let mut m = poles[i].1;
        let mut j = i + 1;
        while j < poles.len() && poles[j].0 - poles[i].0 <= 1e-13 * poles[i].0 {
            m += poles[j].1;
            j += 1;
        }
        let size = m.saturating_sub(coupled);
        if size >= 2 {
            groups.push(size);
        }
        i = j;
    }
    groups
}

/// A circular frequency above the range of `limit`: the frequency limit, or a bound of the
/// `k`-th mode from the span frequencies (the `k`-th mode lies below the `(k + n_x)`-th span
/// frequency, as `N = J - neg(Phi)` and `neg(Phi) <= n_x`).
fn range_top(solver: &Solver<'_>, limit: ModeLimit, unknowns: usize) -> Result<f64, ModesError> {
    let Some(k) = limit.max_modes else {
        return limit.max_omega.ok_or(ModesError::NoLimit);
    };
    let want = k + unknowns;
    let mut top = 1.0f64;
    loop {
        let mut all: Vec<f64> = Vec::new();
        for f in 0..solver.families.len() {
            let p = solver.poles(f, top)?;
            all.extend(p.iter().flat_map(|x| std::iter::repeat_n(x.0, x.1)));
        }
        if all.len() >= want || top > 1e12 {
            all.sort_by(f64::total_cmp);
            let bound = all.get(want.saturating_sub(1)).copied().unwrap_or(top);
            let bound = bound * (1.0 + 1e-9);
            return Ok(match limit.max_omega {
                Some(w) => bound.min(w),
                None => bound,
            });
        }
        top *= 2.0;
    }
}

/// Core-seconds of solving `bridge` for the modes within `limit` and sampling
/// `samples_per_mode` shape values of each ([`SolveWork::core_seconds`]).
pub fn modes_seconds(
    bridge: &Bridge,
    theory: Theory,
    limit: ModeLimit,
    samples_per_mode: usize,
) -> Result<f64, ModesError> {
    Ok(SolveWork::new(bridge, theory, limit, samples_per_mode)?.core_seconds())
}

/// Refuses a solve whose estimate exceeds the limit (both in core-seconds).
pub fn check(estimate: f64, limit: f64) -> Result<(), ModesError> {
    if estimate > limit {
        Err(ModesError::TooExpensive {
            cost: estimate,
            limit,
        })
    } else {
        Ok(())
    }
}

/// Core-seconds of finding the frequencies within `limit` alone, without shapes
/// ([`SolveWork::frequencies_core_seconds`]).
pub fn frequencies_seconds(
    bridge: &Bridge,
    theory: Theory,
    limit: ModeLimit,
) -> Result<f64, ModesError> {
    Ok(SolveWork::new(bridge, theory, limit, 0)?.frequencies_core_seconds())
}
