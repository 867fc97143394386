//! Natural modes: every root of the frequency equation in the requested range, each once, with a
//! count that proves none is missing, and their shapes, cable forces, modal masses and symmetry.
//!
//! For a mirror-symmetric bridge the unknowns split into symmetric and antisymmetric families,
//! each with its own count; otherwise one family holds every mode. In each family the roots are
//! isolated by bisection on the count `N(omega)` (see [`super::frequency`]) between the known
//! poles, and refined by Brent's method on `det Phi`. Modes at a pole (a span vibrating alone,
//! simply supported, without cable force: the example's double side-span roots) show up as a
//! jump of the count across the pole and are returned with their multiplicity.

pub mod cost;

use super::frequency::{Symmetry, Unknowns, flexibility_matrix_of, simply_supported_frequencies};
use super::global::{GlobalSystem, ModeVector, SpanShape, mass_product, mirror_product};
use super::progress::{Cancelled, ProgressHandle};
use crate::model::{Bridge, GirderModel, Theory};
use nalgebra::{DMatrix, Schur, SymmetricEigen};

/// Two frequencies closer than this (relative) form a group of equal frequencies.
pub const GROUP_TOLERANCE: f64 = 1e-8;

/// The largest singular value ratio of the boundary system at a mode that still counts as
/// singular (a genuine mode's is 1e-15 .. 1e-9).
pub const SHAPE_RESIDUAL_LIMIT: f64 = 1e-6;
/// Relative distance from a pole at which the count is read on either side of it. Closer than
/// about this, the span solution loses the digits the flexibility matrix needs; roots inside the
/// window are found on the pole-free boundary system instead.
const POLE_OFFSET: f64 = 1e-7;
/// Relative tolerance of the refined roots.
const ROOT_TOLERANCE: f64 = 1e-14;
pub use super::frequency::MAX_POLES;
/// The work one solve may do, in span solutions (each evaluation of the frequency function costs
/// one per span, each pole listed one): about 3 s on one core. It bounds every input, however
/// extreme, without reference to a clock; a 2000-mode request on 100 spans needs a fifth of it.
pub const WORK_LIMIT: usize = 20_000_000;

/// How many modes to find.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeLimit {
    /// At most this many modes (groups of equal frequencies are never split).
    pub max_modes: Option<usize>,
    /// Only circular frequencies up to this (rad/s).
    pub max_omega: Option<f64>,
}

/// Why the engine could not answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModesError {
    /// Neither limit was given.
    #[error("give max_modes or max_frequency")]
    NoLimit,
    /// The range holds more span frequencies than the engine will scan.
    #[error(
        "the range holds more than {limit} span frequencies (about {estimate}); lower the limit"
    )]
    TooLarge {
        /// The engine's limit.
        limit: usize,
        /// What the range would need.
        estimate: usize,
    },
    /// A span's section puts the model outside its validity (see [`super::span::check_regimes`]).
    #[error("span {} (index {span}): {detail}", span + 1)]
    Unphysical {
        /// 0-based span index.
        span: usize,
        /// Why.
        detail: String,
    },
    /// The solve would take more work than [`WORK_LIMIT`] (an extreme or degenerate input).
    #[error(
        "the computation needs more than {limit} span solutions; the input is too extreme or the range too large"
    )]
    WorkLimit {
        /// The engine's limit.
        limit: usize,
    },
    /// The count contradicted itself (a numerical failure the engine will not hide).
    #[error("the mode count is inconsistent near omega = {omega} rad/s ({detail})")]
    Inconsistent {
        /// Where.
        omega: f64,
        /// What.
        detail: String,
    },
    /// The solve's estimated work ([`cost::modes_seconds`]) exceeds the caller's limit.
    #[error(
        "estimated work of {cost:.3} core-seconds exceeds the limit of {limit:.3} core-seconds"
    )]
    TooExpensive {
        /// Estimated work in core-seconds.
        cost: f64,
        /// The limit in core-seconds.
        limit: f64,
    },
    /// The caller cancelled the solve ([`super::progress::Progress::cancel`]).
    #[error("the computation was cancelled")]
    Cancelled,
}

impl From<Cancelled> for ModesError {
    fn from(_: Cancelled) -> Self {
        ModesError::Cancelled
    }
}

/// One natural mode.
#[derive(Debug, Clone)]
pub struct Mode {
    /// 1-based order over all modes.
    pub order: usize,
    /// Circular frequency (rad/s).
    pub omega: f64,
    /// Symmetry family.
    pub symmetry: Symmetry,
    /// 1-based order within its family.
    pub family_order: usize,
    /// Modes of equal frequency share a group id (1-based); `None` when single.
    pub group: Option<usize>,
    /// `H_p` per cable unknown, for this (mass-normalised) shape.
    pub cable_force: Vec<f64>,
    /// The shape per span, mass-normalised: `M_m = 1`.
    pub spans: Vec<SpanShape>,
    /// Smallest singular value of the boundary system at the mode, relative to the largest.
    pub residual: f64,
}

impl Mode {
    /// Frequency in Hz.
    pub fn frequency(&self) -> f64 {
        self.omega / (2.0 * std::f64::consts::PI)
    }
    /// Period in s.
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega
    }
    /// Deflection at `x` of span `span` (0-based).
    pub fn deflection(&self, span: usize, x: f64) -> f64 {
        let s = &self.spans[span];
        s.deflection(x / s.basis.length)
    }
}

/// The count that proves one family complete.
#[derive(Debug, Clone, PartialEq)]
pub struct FamilyCount {
    /// The family.
    pub symmetry: Symmetry,
    /// Circular frequency up to which it was counted.
    pub omega: f64,
    /// Modes below `omega` by the independent count.
    pub count: usize,
}

/// The result of a free-vibration analysis.
#[derive(Debug, Clone)]
pub struct Spectrum {
    /// Modes, ascending in frequency.
    pub modes: Vec<Mode>,
    /// Per family, the independent count at the top of the searched range, which equals the
    /// number of roots found there.
    pub counts: Vec<FamilyCount>,
    /// Counting method, for the record.
    pub count_method: &'static str,
}

/// The span frequencies (poles of `Phi`) of a family, ascending, merged with their
/// multiplicity, and their cumulative count, so that `J(omega)` is a binary search (a request
/// may involve up to [`MAX_POLES`] of them, and the count is taken at every bisection step).
struct Poles {
    list: Vec<(f64, usize)>,
    /// `cumulative[i]`: the multiplicities of `list[..i]` summed.
    cumulative: Vec<usize>,
}

impl Poles {
    fn new(list: Vec<(f64, usize)>) -> Poles {
        let mut cumulative = Vec::with_capacity(list.len() + 1);
        let mut acc = 0;
        cumulative.push(0);
        for p in &list {
            acc += p.1;
            cumulative.push(acc);
        }
        Poles { list, cumulative }
    }

    /// `J(omega)`: the span frequencies strictly below `omega`, with multiplicity.
    fn below(&self, omega: f64) -> usize {
        self.cumulative[self.list.partition_point(|p| p.0 < omega)]
    }
}

impl std::ops::Deref for Poles {
    type Target = [(f64, usize)];
    fn deref(&self) -> &Self::Target {
        &self.list
    }
}

/// A window `(low, high)` around a cluster of poles `(omega, multiplicity)`.
type PoleWindow = (f64, f64, Vec<(f64, usize)>);

/// Roots with their family index, and the family counts that prove them complete.
type RootList = (Vec<(f64, usize)>, Vec<FamilyCount>);

struct Family {
    symmetry: Symmetry,
    /// Columns: orthonormal basis of the family's subspace of the unknowns.
    basis: DMatrix<f64>,
    /// How many of those columns are bearing deflections (displacement-type unknowns).
    bearings: usize,
}

/// The frequency-equation solver for one bridge and theory.
pub struct Solver<'a> {
    bridge: &'a Bridge,
    theory: Theory,
    /// The flexibility form's unknowns, derived once.
    unknowns: Unknowns,
    families: Vec<Family>,
    work: std::cell::Cell<usize>,
    progress: ProgressHandle,
}

impl<'a> Solver<'a> {
    /// Prepares the families of a bridge.
    pub fn new(bridge: &'a Bridge, theory: Theory) -> Self {
        let unknowns = Unknowns::of(bridge);
        let nx = unknowns.len();
        let first_bearing = nx - unknowns.bearings.len();
        let families = if bridge.is_symmetric() {
            let mut sym = Vec::new();
            let mut anti = Vec::new();
            let (mut sym_bearings, mut anti_bearings) = (0, 0);
            for k in 0..nx {
                let m = unknowns.mirror(k);
                let mut v = vec![0.0; nx];
                let bearing = usize::from(k >= first_bearing);
                if m == k {
                    v[k] = 1.0;
                    sym.push(v);
                    sym_bearings += bearing;
                } else if k < m {
                    let h = std::f64::consts::FRAC_1_SQRT_2;
                    v[k] = h;
                    v[m] = h;
                    sym.push(v.clone());
                    v[m] = -h;
                    anti.push(v);
                    sym_bearings += bearing;
                    anti_bearings += bearing;
                }
            }
            let to_matrix =
                |cols: Vec<Vec<f64>>| DMatrix::from_fn(nx, cols.len(), |r, c| cols[c][r]);
            vec![
                Family {
                    symmetry: Symmetry::Symmetric,
                    basis: to_matrix(sym),
                    bearings: sym_bearings,
                },
                Family {
                    symmetry: Symmetry::Antisymmetric,
                    basis: to_matrix(anti),
                    bearings: anti_bearings,
                },
            ]
        } else {
            vec![Family {
                symmetry: Symmetry::None,
                basis: DMatrix::identity(nx, nx),
                bearings: unknowns.bearings.len(),
            }]
        };
        Solver {
            bridge,
            theory,
            unknowns,
            families,
            work: std::cell::Cell::new(0),
            progress: ProgressHandle::default(),
        }
    }

    /// The same solver, cancellable through `progress`: once its job is cancelled, the solve
    /// returns [`ModesError::Cancelled`] at its next check. The checks sit where the solve
    /// spends its time: every evaluation of the count (the bisection steps), every step of the
    /// determinant's root refinement, every pole window, every span's pole list and every group
    /// of shapes. None of them costs more than a few matrix factorisations, so a cancelled
    /// solve returns within milliseconds on any accepted input.
    pub fn with_progress(mut self, progress: ProgressHandle) -> Self {
        self.progress = progress;
        self
    }

    /// The bridge it solves.
    pub fn bridge(&self) -> &'a Bridge {
        self.bridge
    }

    /// The theory it solves with.
    pub fn theory(&self) -> Theory {
        self.theory
    }

    /// `Err(Cancelled)` once the caller cancelled the solve.
    fn checkpoint(&self) -> Result<(), ModesError> {
        Ok(self.progress.check()?)
    }

    /// Every span's section within the model's validity.
    pub fn check_regimes(&self) -> Result<(), ModesError> {
        for (i, span) in self.bridge.spans().iter().enumerate() {
            super::span::check_regimes(span, self.bridge.span_cable_tension(i), &self.theory)
                .map_err(|detail| ModesError::Unphysical { span: i, detail })?;
        }
        Ok(())
    }

    /// The span frequencies (poles and uncoupled modes) of family `f` below `omega_max`,
    /// merged where equal, with multiplicity.
    fn poles(&self, f: usize, omega_max: f64) -> Result<Poles, ModesError> {
        let n = self.bridge.spans().len();
        self.charge(n)?;
        let symmetry = self.families[f].symmetry;
        let mut all = Vec::new();
        for i in 0..n {
            let mirror = n - 1 - i;
            if symmetry != Symmetry::None && i > mirror {
                continue;
            }
            self.checkpoint()?;
            let freqs = simply_supported_frequencies(self.bridge, i, &self.theory, omega_max);
            self.charge(freqs.len())?;
            if freqs.len() > MAX_POLES {
                return Err(ModesError::TooLarge {
                    limit: MAX_POLES,
                    estimate: freqs.len() * n,
                });
            }
            for (omega, half_waves) in freqs {
                let belongs = match symmetry {
                    Symmetry::None => true,
                    _ if i < mirror => true,
                    // The middle span: sin(n pi xi) is symmetric for odd n.
                    Symmetry::Symmetric => half_waves % 2 == 1,
                    Symmetry::Antisymmetric => half_waves % 2 == 0,
                };
                if belongs {
                    all.push(omega);
                }
            }
            if all.len() > MAX_POLES {
                return Err(ModesError::TooLarge {
                    limit: MAX_POLES,
                    estimate: all.len(),
                });
            }
        }
        all.sort_by(f64::total_cmp);
        let mut merged: Vec<(f64, usize)> = Vec::new();
        for w in all {
            match merged.last_mut() {
                Some(last) if (w - last.0) <= 1e-13 * w => last.1 += 1,
                _ => merged.push((w, 1)),
            }
        }
        Ok(Poles::new(merged))
    }

    /// `Phi` restricted to family `f`, equilibrated by a positive diagonal congruence `D Phi D`
    /// (`D = |diag|^-1/2`), which keeps the inertia and the sign of the determinant while the
    /// entries of different unknowns (moments, cable forces, near a pole) differ by many decades.
    fn family_matrix(&self, f: usize, omega: f64) -> Option<DMatrix<f64>> {
        let phi = flexibility_matrix_of(self.bridge, &self.unknowns, &self.theory, omega)?;
        let u = &self.families[f].basis;
        let mut m = u.transpose() * phi * u;
        let d: Vec<f64> = (0..m.nrows())
            .map(|i| {
                let a = m[(i, i)].abs();
                if a > 0.0 && a.is_finite() {
                    1.0 / a.sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        for r in 0..m.nrows() {
            for c in 0..m.ncols() {
                m[(r, c)] *= d[r] * d[c];
            }
        }
        Some(m)
    }

    /// Number of eigenvalues of the family's `Phi` with negative real part.
    fn negative_count(&self, f: usize, omega: f64) -> Option<usize> {
        let m = self.family_matrix(f, omega)?;
        if m.nrows() == 0 {
            return Some(0);
        }
        // Iteration caps: nalgebra's plain calls iterate without bound, and a matrix on which the
        // nonsymmetric QR stalls must not hang the solver.
        let symmetric_count = |m: &DMatrix<f64>| {
            let s = (m + m.transpose()) * 0.5;
            SymmetricEigen::try_new(s, f64::EPSILON, 10_000)
                .map(|e| e.eigenvalues.iter().filter(|&&x| x < 0.0).count())
        };
        match self.theory.model {
            GirderModel::Exact => symmetric_count(&m),
            GirderModel::Paper => match Schur::try_new(m.clone(), f64::EPSILON, 10_000) {
                Some(schur) => Some(
                    schur
                        .complex_eigenvalues()
                        .iter()
                        .filter(|e| e.re < 0.0)
                        .count(),
                ),
                // Phi is symmetric to O(c^2 s^2): its symmetric part has the same inertia unless
                // an eigenvalue is within that of zero, which the neighbouring counts reveal.
                None => symmetric_count(&m),
            },
        }
    }

    /// Books `units` of work against [`WORK_LIMIT`].
    fn charge(&self, units: usize) -> Result<(), ModesError> {
        let total = self.work.get().saturating_add(units);
        self.work.set(total);
        if total > WORK_LIMIT {
            return Err(ModesError::WorkLimit { limit: WORK_LIMIT });
        }
        Ok(())
    }

    /// `N(omega)` for family `f`: `J(omega) + n_d - neg(Phi(omega))`, `n_d` the family's
    /// bearing deflections among the unknowns. `poles` must cover `omega`.
    ///
    /// Why `+ n_d`: with the bearings' deflections `d` freed first (Wittrick-Williams for
    /// displacement unknowns, `+ s{K}`) and the force-type unknowns `X` then released
    /// (`- neg` of their flexibility with `d` free, the Schur complement `Phi_X + B^T K^-1 B`),
    /// Haynsworth's inertia additivity on the mixed matrix `[[-K, B], [B^T, Phi_X]]` turns
    /// `J + neg(K) - neg(Phi_X + B^T K^-1 B)` into `J + n_d - neg(Phi)`.
    fn count(&self, f: usize, poles: &Poles, omega: f64) -> Result<usize, ModesError> {
        self.checkpoint()?;
        self.charge(self.bridge.spans().len())?;
        let j = poles.below(omega) + self.families[f].bearings;
        // Exactly at a pole the matrix does not exist; a relative nudge of 1e-15 avoids it.
        let neg = self
            .negative_count(f, omega)
            .or_else(|| self.negative_count(f, omega * (1.0 + 1e-15)))
            .ok_or_else(|| ModesError::Inconsistent {
                omega,
                detail: "flexibility matrix singular".into(),
            })?;
        if neg > j {
            return Err(ModesError::Inconsistent {
                omega,
                detail: format!("{neg} negative eigenvalues but only {j} span frequencies below"),
            });
        }
        Ok(j - neg)
    }

    /// `det` of the family's equilibrated `Phi`; NaN once the solve is cancelled, which stops
    /// Brent's method at once (its caller then returns [`ModesError::Cancelled`]).
    fn det(&self, f: usize, omega: f64) -> f64 {
        if self.progress.check().is_err() {
            return f64::NAN;
        }
        self.family_matrix(f, omega)
            .map(|m| if m.nrows() == 0 { 1.0 } else { m.determinant() })
            .unwrap_or(f64::NAN)
    }

    /// The number of natural frequencies below `omega`, over all families.
    pub fn count_below(&self, omega: f64) -> Result<usize, ModesError> {
        let mut total = 0;
        for f in 0..self.families.len() {
            let poles = self.poles(f, omega * 1.001)?;
            total += self.count(f, &poles, omega)?;
        }
        Ok(total)
    }

    /// All roots of family `f` below `omega_hi`, with multiplicity, ascending.
    fn family_roots(&self, f: usize, omega_hi: f64) -> Result<(Vec<f64>, usize), ModesError> {
        let poles = self.poles(f, omega_hi * (1.0 + 4.0 * POLE_OFFSET))?;
        let lowest = match poles.first() {
            Some(p) => p.0,
            None => {
                // Look further up for the first pole to anchor the scan.
                let p = self.poles(f, omega_hi * 4.0 + 1.0)?;
                p.first().map_or(omega_hi, |p| p.0)
            }
        };
        let mut start = 0.5 * lowest.min(omega_hi);
        let mut roots = Vec::new();
        let mut n0 = self.count(f, &poles, start)?;
        // Soft bearings can carry modes below every span frequency: start below them.
        let mut tries = 0;
        while n0 != 0 && self.families[f].bearings > 0 && tries < 200 {
            start *= 0.25;
            n0 = self.count(f, &poles, start)?;
            tries += 1;
        }
        if n0 != 0 {
            return Err(ModesError::Inconsistent {
                omega: start,
                detail: format!("{n0} modes below the lowest span frequency"),
            });
        }
        // Poles closer than two windows form one cluster with one window around it.
        let mut clusters: Vec<PoleWindow> = Vec::new();
        for &(p, mult) in poles
            .iter()
            .filter(|p| p.0 * (1.0 - POLE_OFFSET) < omega_hi)
        {
            let (lo, hi) = (p * (1.0 - POLE_OFFSET), p * (1.0 + POLE_OFFSET));
            match clusters.last_mut() {
                Some(c) if lo <= c.1 => {
                    c.1 = hi;
                    c.2.push((p, mult));
                }
                _ => clusters.push((lo, hi, vec![(p, mult)])),
            }
        }
        let omega_top = match clusters.last() {
            Some(c) if c.1 > omega_hi => c.1,
            _ => omega_hi,
        };
        let mut left = start;
        let mut n_left = 0;
        for (below, above, members) in &clusters {
            let mult: usize = members.iter().map(|m| m.1).sum();
            let n_below = self.count(f, &poles, *below)?;
            self.isolate(f, &poles, (left, n_left), (*below, n_below), &mut roots)?;
            let n_above = self.count(f, &poles, *above)?;
            if n_above < n_below || n_above > n_below + mult {
                return Err(ModesError::Inconsistent {
                    omega: members[0].0,
                    detail: format!(
                        "count jumps from {n_below} to {n_above} across poles of multiplicity {mult}"
                    ),
                });
            }
            self.window_roots(*below, *above, members, n_above - n_below, &mut roots)?;
            left = *above;
            n_left = n_above;
        }
        if left < omega_top {
            let n_hi = self.count(f, &poles, omega_top)?;
            self.isolate(f, &poles, (left, n_left), (omega_top, n_hi), &mut roots)?;
            n_left = n_hi;
        }
        Ok((roots, n_left))
    }

    /// The `m` roots inside the window around a cluster of poles, found on the boundary system
    /// (which has no poles): first the poles at which it is singular (a span vibrating alone,
    /// with the nullity as multiplicity), then sign changes of its determinant.
    fn window_roots(
        &self,
        lo: f64,
        hi: f64,
        members: &[(f64, usize)],
        m: usize,
        roots: &mut Vec<f64>,
    ) -> Result<(), ModesError> {
        if m == 0 {
            return Ok(());
        }
        let mut found: Vec<f64> = Vec::new();
        for &(p, mult) in members {
            self.checkpoint()?;
            let nullity = GlobalSystem::new(self.bridge, &self.theory, p).nullity(1e-9);
            found.extend(std::iter::repeat_n(
                p,
                nullity.min(mult).min(m - found.len()),
            ));
        }
        if found.len() < m {
            // NaN once cancelled, as in [`Self::det`]: Brent's method stops at it.
            let det = |w: f64| {
                if self.progress.check().is_err() {
                    return f64::NAN;
                }
                GlobalSystem::new(self.bridge, &self.theory, w).determinant()
            };
            let steps = 32;
            let mut a = lo;
            let mut fa = det(a);
            for k in 1..=steps {
                self.checkpoint()?;
                let b = lo + (hi - lo) * k as f64 / steps as f64;
                let fb = det(b);
                if fa * fb < 0.0
                    && let Some(r) = brent(det, a, b, fa, fb, ROOT_TOLERANCE)
                    && found.iter().all(|&x| (x - r).abs() > 1e-12 * r)
                    && found.len() < m
                {
                    found.push(r);
                }
                a = b;
                fa = fb;
            }
        }
        // Whatever is left lies within the window (relative width 2e-7): report the pole.
        while found.len() < m {
            found.push(members[found.len() % members.len()].0);
        }
        found.sort_by(f64::total_cmp);
        roots.extend(found);
        Ok(())
    }

    /// Finds the roots in a pole-free interval whose end counts are known.
    fn isolate(
        &self,
        f: usize,
        poles: &Poles,
        (a, na): (f64, usize),
        (b, nb): (f64, usize),
        roots: &mut Vec<f64>,
    ) -> Result<(), ModesError> {
        if nb < na {
            return Err(ModesError::Inconsistent {
                omega: b,
                detail: format!("count falls from {na} to {nb}"),
            });
        }
        let k = nb - na;
        if k == 0 {
            return Ok(());
        }
        if k == 1 {
            roots.push(self.refine(f, poles, a, b, na)?);
            return Ok(());
        }
        let mid = 0.5 * (a + b);
        if b - a <= 1e-13 * b {
            // A genuine multiple root of det Phi.
            roots.extend(std::iter::repeat_n(mid, k));
            return Ok(());
        }
        let nm = self.count(f, poles, mid)?;
        self.isolate(f, poles, (a, na), (mid, nm), roots)?;
        self.isolate(f, poles, (mid, nm), (b, nb), roots)
    }

    /// Brent's method on `det Phi` in a bracket holding exactly one simple root; falls back to
    /// bisection on the count if the determinant does not change sign.
    fn refine(
        &self,
        f: usize,
        poles: &Poles,
        a: f64,
        b: f64,
        na: usize,
    ) -> Result<f64, ModesError> {
        let (fa, fb) = (self.det(f, a), self.det(f, b));
        if fa.is_finite()
            && fb.is_finite()
            && fa * fb < 0.0
            && let Some(r) = brent(|w| self.det(f, w), a, b, fa, fb, ROOT_TOLERANCE)
        {
            return Ok(r);
        }
        // Brent's method also fails on a cancelled solve: say so rather than bisect.
        self.checkpoint()?;
        let (mut lo, mut hi) = (a, b);
        while hi - lo > 4.0 * ROOT_TOLERANCE * hi {
            let mid = 0.5 * (lo + hi);
            if self.count(f, poles, mid)? > na {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Ok(0.5 * (lo + hi))
    }

    /// Solves for the modes within `limit`: frequencies, then shapes.
    pub fn solve(&self, limit: ModeLimit) -> Result<Spectrum, ModesError> {
        let (roots, counts) = self.root_list(limit)?;
        let modes = self.shapes(&roots)?;
        Ok(Spectrum {
            modes,
            counts,
            count_method: self.count_method(),
        })
    }

    /// The natural circular frequencies within `limit` (ascending, with their symmetry), without
    /// shapes: what parameter studies need.
    pub fn frequencies(&self, limit: ModeLimit) -> Result<Vec<(f64, Symmetry)>, ModesError> {
        let (roots, _) = self.root_list(limit)?;
        Ok(roots
            .into_iter()
            .map(|(w, f)| (w, self.families[f].symmetry))
            .collect())
    }

    fn count_method(&self) -> &'static str {
        match self.theory.model {
            GirderModel::Exact => {
                "Wittrick-Williams: N = J + n_d - neg(Phi), J the simply supported span frequencies below, Phi the dynamic flexibility of the support moments and cable forces, bordered by the n_d elastic bearings' deflections"
            }
            GirderModel::Paper => {
                "Wittrick-Williams form on the paper model: N = J + n_d - #{eigenvalues of Phi with negative real part}"
            }
        }
    }

    /// Roots within the limit, with family index, and the family counts.
    fn root_list(&self, limit: ModeLimit) -> Result<RootList, ModesError> {
        let omega_hi = match (limit.max_modes, limit.max_omega) {
            (None, None) => return Err(ModesError::NoLimit),
            (None, Some(w)) => w * (1.0 + 2.0 * GROUP_TOLERANCE),
            (Some(k), cap) => {
                let guess = self.upper_bound_for(k)?;
                match cap {
                    Some(w) => guess.min(w * (1.0 + 2.0 * GROUP_TOLERANCE)),
                    None => guess,
                }
            }
        };
        let (mut roots, mut counts) = self.roots_below(omega_hi)?;
        // The cut: by count, never splitting a group; by frequency, keep groups whole.
        let mut keep = roots.len();
        if let Some(w) = limit.max_omega {
            keep = roots.iter().take_while(|r| r.0 <= w).count();
        }
        if let Some(k) = limit.max_modes {
            keep = keep.min(k);
        }
        if keep > 0 && keep < roots.len() {
            let last = roots[keep - 1].0;
            while keep < roots.len() && roots[keep].0 - last <= GROUP_TOLERANCE * last {
                keep += 1;
            }
        }
        if keep == roots.len() && limit.max_modes.is_some() && keep > 0 {
            // The group of the last root might continue above omega_hi.
            let last = roots[keep - 1].0;
            if last * (1.0 + GROUP_TOLERANCE) >= omega_hi {
                let (more, more_counts) = self.roots_below(last * (1.0 + 2.0 * GROUP_TOLERANCE))?;
                roots = more;
                counts = more_counts;
                keep = roots.len();
            }
        }
        roots.truncate(keep);
        Ok((roots, counts))
    }

    /// A circular frequency with at least `k` modes below it.
    fn upper_bound_for(&self, k: usize) -> Result<f64, ModesError> {
        // Eigenvalues lie above the span frequencies they interlace with: start at the k-th one.
        let mut guess = 1.0;
        let mut all: Vec<f64> = Vec::new();
        for f in 0..self.families.len() {
            let mut top = 1.0;
            loop {
                let p = self.poles(f, top)?;
                let total: usize = p.iter().map(|x| x.1).sum();
                if total >= k {
                    all.extend(p.iter().flat_map(|x| std::iter::repeat_n(x.0, x.1)));
                    break;
                }
                top *= 2.0;
                if top > 1e12 {
                    break;
                }
            }
        }
        all.sort_by(f64::total_cmp);
        if let Some(&w) = all.get(k.saturating_sub(1)) {
            guess = w;
        }
        guess *= 1.05;
        for _ in 0..200 {
            if self.count_below(guess)? >= k {
                return Ok(guess);
            }
            guess *= 1.25;
        }
        Err(ModesError::Inconsistent {
            omega: guess,
            detail: "no upper bound found".into(),
        })
    }

    /// Roots of every family below `omega_hi`, merged and sorted, with the family counts.
    fn roots_below(&self, omega_hi: f64) -> Result<RootList, ModesError> {
        let mut roots = Vec::new();
        let mut counts = Vec::new();
        for f in 0..self.families.len() {
            let (r, n) = self.family_roots(f, omega_hi)?;
            if r.len() != n {
                return Err(ModesError::Inconsistent {
                    omega: omega_hi,
                    detail: format!("found {} roots but the count is {n}", r.len()),
                });
            }
            counts.push(FamilyCount {
                symmetry: self.families[f].symmetry,
                omega: omega_hi,
                count: n,
            });
            roots.extend(r.into_iter().map(|w| (w, f)));
        }
        roots.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        Ok((roots, counts))
    }

    /// Shapes for the roots (ascending, with family index), group by group.
    fn shapes(&self, roots: &[(f64, usize)]) -> Result<Vec<Mode>, ModesError> {
        let mut modes: Vec<Mode> = Vec::with_capacity(roots.len());
        let mut family_orders = vec![0usize; self.families.len()];
        let mut group_id = 0;
        let mut start = 0;
        while start < roots.len() {
            let mut end = start + 1;
            while end < roots.len()
                && roots[end].0 - roots[end - 1].0 <= GROUP_TOLERANCE * roots[end - 1].0
            {
                end += 1;
            }
            self.checkpoint()?;
            let members = &roots[start..end];
            let omega = members.iter().map(|r| r.0).sum::<f64>() / members.len() as f64;
            let system = GlobalSystem::new(self.bridge, &self.theory, omega);
            let (mut vectors, residual) = system.null_space(self.bridge, members.len());
            // A root the count found where the boundary system is not singular: the count of
            // the paper model (not self-adjoint) crossed a complex pair of Phi's eigenvalues
            // there. Its "modes" would be shapes of nothing: refuse rather than report them.
            if residual > SHAPE_RESIDUAL_LIMIT {
                return Err(ModesError::Inconsistent {
                    omega,
                    detail: format!(
                        "the boundary system is not singular at the {} root(s) the count found here (residual {residual:.1e}); {}",
                        members.len(),
                        match self.theory.model {
                            GirderModel::Paper =>
                                "the paper model (Eq. 16 as printed) is not self-adjoint, and its count crossed a complex pair of eigenvalues: theory.model = \"exact\" solves this bridge",
                            GirderModel::Exact =>
                                "the bridge's magnitudes are beyond the method's precision",
                        }
                    ),
                });
            }
            let group = if members.len() > 1 {
                group_id += 1;
                Some(group_id)
            } else {
                None
            };
            // Assign each vector to a member's family.
            let labels: Vec<Symmetry> = if self.families.len() == 2 && members.len() > 1 {
                self.symmetry_adapt(&mut vectors)
            } else {
                members
                    .iter()
                    .map(|m| self.families[m.1].symmetry)
                    .collect()
            };
            let mut wanted: Vec<(f64, usize)> = members.to_vec();
            let mut assigned: Vec<(f64, usize, usize)> = Vec::new(); // (omega, family, vector)
            let mut used = vec![false; vectors.len()];
            for (vi, lab) in labels.iter().enumerate() {
                if let Some(pos) = wanted
                    .iter()
                    .position(|m| self.families[m.1].symmetry == *lab)
                {
                    let m = wanted.remove(pos);
                    assigned.push((m.0, m.1, vi));
                    used[vi] = true;
                }
            }
            // Anything unmatched (should not happen): pair the rest in order.
            for m in wanted {
                if let Some(vi) = used.iter().position(|u| !u) {
                    used[vi] = true;
                    assigned.push((m.0, m.1, vi));
                }
            }
            assigned.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            // Mass-orthonormalise within each family of the group.
            self.orthonormalise(&mut vectors, &assigned);
            for (w, f, vi) in assigned {
                family_orders[f] += 1;
                let (spans, mut h) = vectors[vi].clone();
                self.symmetrise_cable_forces(self.families[f].symmetry, &mut h);
                // Never hand out a non-finite number (extreme magnitudes can overflow a shape).
                let finite = w.is_finite()
                    && h.iter().all(|x| x.is_finite())
                    && spans.iter().all(|s| {
                        s.particular.is_finite() && s.coefficients.iter().all(|c| c.is_finite())
                    });
                if !finite {
                    return Err(ModesError::Inconsistent {
                        omega: w,
                        detail: "a mode shape or cable force is not finite (input magnitudes too extreme)".into(),
                    });
                }
                modes.push(Mode {
                    order: modes.len() + 1,
                    omega: w,
                    symmetry: self.families[f].symmetry,
                    family_order: family_orders[f],
                    group,
                    cable_force: h,
                    spans,
                    residual,
                });
            }
            start = end;
        }
        Ok(modes)
    }

    /// Projects the cable forces of a mode of a known family onto that family exactly, so that
    /// forces zero by symmetry (the single roller force of an antisymmetric mode, ...) read 0.
    fn symmetrise_cable_forces(&self, symmetry: Symmetry, h: &mut [f64]) {
        let sign = match symmetry {
            Symmetry::Symmetric => 1.0,
            Symmetry::Antisymmetric => -1.0,
            Symmetry::None => return,
        };
        let mirrored: Vec<f64> = h.iter().rev().copied().collect();
        for (x, m) in h.iter_mut().zip(mirrored) {
            *x = 0.5 * (*x + sign * m);
        }
    }

    /// Rotates the null space of a group into mirror eigenvectors; returns their labels.
    fn symmetry_adapt(&self, vectors: &mut [ModeVector]) -> Vec<Symmetry> {
        let m = vectors.len();
        let b = self.bridge;
        let th = &self.theory;
        // Mass Gram matrix and mirror matrix.
        let gram = DMatrix::from_fn(m, m, |i, j| {
            mass_product(b, th, &vectors[i].0, &vectors[j].0)
        });
        let mirror = DMatrix::from_fn(m, m, |i, j| {
            0.5 * (mirror_product(b, th, &vectors[i].0, &vectors[j].0)
                + mirror_product(b, th, &vectors[j].0, &vectors[i].0))
        });
        // Generalised symmetric eigenproblem mirror c = mu gram c via Cholesky.
        let Some(chol) = gram.clone().cholesky() else {
            return vec![Symmetry::None; m];
        };
        let l_inv = chol
            .l()
            .try_inverse()
            .unwrap_or_else(|| DMatrix::identity(m, m));
        let reduced = &l_inv * mirror * l_inv.transpose();
        let Some(eig) = SymmetricEigen::try_new(reduced, f64::EPSILON, 10_000) else {
            return vec![Symmetry::None; m];
        };
        let coeffs = l_inv.transpose() * &eig.eigenvectors;
        let old: Vec<_> = vectors.to_vec();
        let mut labels = Vec::with_capacity(m);
        for (k, vec) in vectors.iter_mut().enumerate() {
            combine(&old, coeffs.column(k).as_slice(), vec);
            labels.push(if eig.eigenvalues[k] > 0.0 {
                Symmetry::Symmetric
            } else {
                Symmetry::Antisymmetric
            });
        }
        labels
    }

    /// Mass-orthonormalises the vectors of each family in a group, and fixes their sign so the
    /// largest deflection is positive.
    fn orthonormalise(&self, vectors: &mut [ModeVector], assigned: &[(f64, usize, usize)]) {
        let b = self.bridge;
        let th = &self.theory;
        for f in 0..self.families.len() {
            let idx: Vec<usize> = assigned.iter().filter(|a| a.1 == f).map(|a| a.2).collect();
            for (pos, &vi) in idx.iter().enumerate() {
                for &vj in &idx[..pos] {
                    let p = mass_product(b, th, &vectors[vi].0, &vectors[vj].0);
                    let (src, h_src) = vectors[vj].clone();
                    let (dst, h_dst) = &mut vectors[vi];
                    for (d, s) in dst.iter_mut().zip(&src) {
                        for k in 0..4 {
                            d.coefficients[k] -= p * s.coefficients[k];
                        }
                        d.particular -= p * s.particular;
                    }
                    for (d, s) in h_dst.iter_mut().zip(&h_src) {
                        *d -= p * s;
                    }
                }
                let norm = mass_product(b, th, &vectors[vi].0, &vectors[vi].0).sqrt();
                let sign = largest_deflection_sign(&vectors[vi].0);
                let factor = sign / norm;
                let (shapes, h) = &mut vectors[vi];
                for s in shapes.iter_mut() {
                    s.scale(factor);
                }
                for x in h.iter_mut() {
                    *x *= factor;
                }
            }
        }
    }
}

fn combine(old: &[ModeVector], c: &[f64], out: &mut ModeVector) {
    for (i, span) in out.0.iter_mut().enumerate() {
        span.coefficients = [0.0; 4];
        span.particular = 0.0;
        for (o, &ck) in old.iter().zip(c) {
            for k in 0..4 {
                span.coefficients[k] += ck * o.0[i].coefficients[k];
            }
            span.particular += ck * o.0[i].particular;
        }
    }
    for (j, h) in out.1.iter_mut().enumerate() {
        *h = old.iter().zip(c).map(|(o, &ck)| ck * o.1[j]).sum();
    }
}

/// +1 or -1: the sign of the deflection of largest magnitude on a fixed grid.
fn largest_deflection_sign(spans: &[SpanShape]) -> f64 {
    let mut best = 0.0f64;
    for s in spans {
        // About one sample per radian of the shortest wave: enough to tell the largest lobe.
        let k = s.basis.wave.kappa[0].abs().max(s.basis.wave.kappa[1].abs());
        let samples = k.sqrt().ceil().min(4096.0) as usize + 8;
        for q in 0..=samples {
            let v = s.deflection(q as f64 / samples as f64);
            // Ties (exact symmetric shapes) resolve to the first point, left to right.
            if v.abs() > best.abs() * (1.0 + 1e-9) {
                best = v;
            }
        }
    }
    if best < 0.0 { -1.0 } else { 1.0 }
}

/// Brent's method (Brent 1973, `zero`) for a bracketed root; `None` if it fails to converge.
pub fn brent(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    rel_tol: f64,
) -> Option<f64> {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..200 {
        if fb * fc > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * rel_tol * b.abs();
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Some(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
        if !fb.is_finite() {
            return None;
        }
    }
    None
}

/// Convenience: the modes of a bridge.
pub fn natural_modes(
    bridge: &Bridge,
    theory: Theory,
    limit: ModeLimit,
) -> Result<Spectrum, ModesError> {
    Solver::new(bridge, theory).solve(limit)
}
