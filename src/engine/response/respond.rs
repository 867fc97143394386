//! The response at one speed: the march by aggregates over the forced phase and the free window,
//! every output at every point as one dense product per block of samples, maxima located from
//! the samples and refined on the closed form.
//!
//! Outputs are linear in the modal state: with the march writing, per sample, a column of
//! `q_m`, `q_m'` (and `q_m''`, `q_m'''`, `F_m / omega_m^2` when asked for) over the marched
//! modes, the deflections and their rates at all points are `V X` with `V` the (points x modes)
//! matrix of `V_m(x_r)` (Eq. 29), the accelerations the same product of the second and third
//! derivatives, the moments `M X` with `M` the modal moments: nalgebra's GEMM (matrixmultiply)
//! per block of [`BLOCK`] samples. The block's march state before its first step is kept
//! (shared) by the candidates of maxima found in the block, so a candidate is refined by
//! marching from there to its interval and evaluating inside it with kernels of any length.

use super::cost::{least_samples, phase_samples};
use super::dense::{gemm_transposed, gemm_transposed_slices};
use super::free_bound::{FreeBound, amplitude as free_amplitude};
use super::grid::{ForcedGrid, forced_grid};
use super::march::{Columns, Course, Kinks, MarchState};
use super::maxima::{Deferred, NO_KINKS, Tolerance, Tracker};
use super::prepared::{CableStatics, Carried, PointStatics, Prepared};
use super::refine::{
    Ctx, Evaluator, Phase, Quantity, RefinedPair, RowRefinement, refine_pair, refine_rows,
};
use super::screen::{ModalBlock, Screen};
use super::{
    AccelerationExtrema, CableForceResponse, Extremum, MAXIMUM_TIME_TOLERANCE, MomentExtrema,
    MovingLoad, PointHistory, PointResponse, Response, ResponseError, ResponseOptions,
};
use nalgebra::DMatrix;
use std::sync::Arc;

/// Samples per dense product (and per checkpoint of the march).
pub(super) const BLOCK: usize = 32;
/// Largest number of samples of one phase of the maximum search.
pub(super) const MAX_SEARCH_SAMPLES: usize = 200_000;
/// Cancellation is checked every this many blocks inside a march.
const CANCEL_EVERY: usize = 16;

fn extremum(v: f64, t: f64, speed: f64) -> Extremum {
    Extremum {
        value: v,
        time: t,
        position: speed * t,
    }
}

/// The trackers of one point.
struct PointTrackers {
    forced: Tracker<Ctx>,
    free: Tracker<Ctx>,
    moment: Option<[Tracker<Ctx>; 2]>,
    acceleration: Option<[Tracker<Ctx>; 2]>,
}

/// Column offsets of the quantities in a block (each [`BLOCK`] columns wide).
#[derive(Clone, Copy)]
struct Layout {
    /// `F_m / omega_m^2` (static modal curves), when needed.
    fs: Option<usize>,
    /// `q''` and `q'''`, when accelerations are asked for.
    acc: Option<usize>,
    /// Number of quantities.
    nq: usize,
}

impl Layout {
    fn new(static_curves: bool, accelerations: bool) -> Layout {
        let mut nq = 2;
        let fs = static_curves.then(|| {
            nq += 1;
            2
        });
        let acc = accelerations.then(|| {
            nq += 2;
            nq - 2
        });
        Layout { fs, acc, nq }
    }
}

/// The statics of a load (speed-independent) for [`respond`]: given (a sweep's or an
/// envelope's, computed once per load), or to compute beside the march from `n` positions
/// (a single crossing).
#[derive(Clone, Copy)]
pub(super) enum LoadStatics<'a> {
    /// From [`Prepared::static_maxima`] and [`Prepared::cable_statics`].
    Given(&'a [PointStatics], &'a [CableStatics]),
    /// Computed by `respond` itself, concurrently with its march.
    Beside(usize),
}

/// A block's sample times; the envelope's floors of the sections' rows (deflection, moment,
/// shear per section) and accelerations, read once per block; and which of those the screen
/// passed over: they take no products, and pass over the block when they next take samples
/// ([`Deferrals`]), or at once from its last samples in a short block
/// ([`Tracker::skip_pair_block`]).
struct Screened {
    times: Vec<f64>,
    floors: Vec<[f64; 2]>,
    acc_floors: Vec<[f64; 2]>,
    rows: Vec<bool>,
    accelerations: Vec<bool>,
}

/// The section rows' and accelerations' pairs whose passes are [`Deferred`], and the times of
/// the last block taken (the sample before it first), which the passes resume from.
struct Deferrals {
    rows: Vec<Option<Deferred>>,
    accelerations: Vec<Option<Deferred>>,
    passed: Vec<f64>,
}

impl Deferrals {
    /// The time of the last sample taken and the step before it (a deferred pair's own, had
    /// it taken them).
    fn after(&self) -> (f64, f64) {
        last_step(&self.passed)
    }

    fn any(&self) -> bool {
        self.rows
            .iter()
            .chain(&self.accelerations)
            .any(Option::is_some)
    }

    /// `d` passed over `cnt` more samples (from the block at sample `j`, whose first kink not in
    /// the pair's ramps is `kink` when it was not deferred before).
    fn extended(d: Option<Deferred>, cnt: usize, kink: usize) -> Option<Deferred> {
        Some(match d {
            Some(d) => Deferred {
                samples: d.samples + cnt,
                ..d
            },
            None => Deferred { samples: cnt, kink },
        })
    }
}

/// The last of the times `t` and the step before it.
fn last_step(t: &[f64]) -> (f64, f64) {
    let n = t.len();
    (t[n - 1], t[n - 1] - t[n - 2])
}

/// Blocks shorter than this take their screened rows' passes at once (a pair resumes from
/// the last five samples it passed over, which a deferring block holds).
const LEAST_DEFERRING: usize = 5;

/// A deferred pair brought up to date ([`Tracker::resume_pair`]) from the last block's
/// `tail` (its last values and last slope, [`Screen::tail`]) and times `passed` (the sample
/// before it first), with the row's `kinks` in the forced phase (`(kinks, row)`).
fn resume(
    pair: &mut [Tracker<Ctx>; 2],
    d: Deferred,
    (values, dy): (&[f64], f64),
    passed: &[f64],
    kinks: Option<(&Kinks, usize)>,
) {
    let (w, n) = (d.samples.min(5), passed.len());
    debug_assert!(values.len() >= w && n > w);
    let (y, t) = (&values[values.len() - w..], &passed[n - w..]);
    let (_, dt) = last_step(passed);
    let [mx, mn] = pair;
    match kinks {
        Some((k, s)) => {
            let start = k.in_step(passed[n - w - 1], passed[n - w - 1]).start;
            let inside = |c: usize| k.of(s, k.in_step(passed[n - w - 1 + c], t[c]));
            let before = k.of(s, d.kink..start);
            Tracker::resume_pair(mx, mn, d.samples, t, y, dy, dt, before, inside);
        }
        None => Tracker::resume_pair(mx, mn, d.samples, t, y, dy, dt, (&[], &[]), NO_KINKS),
    }
}

/// Largest product buffer a thread keeps for its next crossing (doubles: 8 MB).
const KEPT_PRODUCTS: usize = 1 << 20;

thread_local! {
    /// The product buffer of the thread's last crossing. A fresh one (half a megabyte with 123
    /// sections) has its pages zeroed by the kernel at first touch, about a tenth of an
    /// envelope's time; a reused one is only overwritten.
    static PRODUCTS: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// A product buffer of `len` zeros, the thread's kept one when there is one.
fn reused_products(len: usize) -> Vec<f64> {
    let mut v = PRODUCTS.take();
    v.clear();
    v.resize(len, 0.0);
    v
}

impl Drop for Outputs {
    fn drop(&mut self) {
        let yv = std::mem::replace(&mut self.yv, DMatrix::zeros(0, 0));
        let v: Vec<f64> = yv.data.into();
        if v.capacity() <= KEPT_PRODUCTS {
            PRODUCTS.set(v);
        }
    }
}

/// The block buffers and the dense products.
struct Outputs {
    layout: Layout,
    /// (modes x nq BLOCK), column-major: the march writes one column per quantity and sample.
    x: DMatrix<f64>,
    /// (nq BLOCK x (points + cable forces)): deflection-weighted products (the cable forces'
    /// rows, `H_p,m` weighted, after the points'), one column per output so that an output's
    /// samples of a quantity are contiguous.
    yv: DMatrix<f64>,
    /// (2 BLOCK x points): moment-weighted products, the moment and its rate (its static is
    /// [`PointStatics::moment`], refined on its own positions).
    ym: Option<DMatrix<f64>>,
    v: DMatrix<f64>,
    m: Option<DMatrix<f64>>,
    /// Scratch of [`Outputs::multiply_rows`]: the rows' weights and their products.
    picked: Vec<f64>,
    products: Vec<f64>,
}

impl Outputs {
    fn new(prep: &Prepared, active: &[usize], layout: Layout, moments: bool) -> Outputs {
        let (np, na) = (prep.points.len(), active.len());
        let rows = np + prep.cables.len();
        let v = DMatrix::from_fn(rows, na, |p, i| match prep.points.get(p) {
            Some(pd) => pd.v[active[i]],
            None => prep.cables[p - np].v[active[i]],
        });
        Outputs {
            layout,
            x: DMatrix::zeros(na, layout.nq * BLOCK),
            yv: DMatrix::from_vec(
                layout.nq * BLOCK,
                rows,
                reused_products(layout.nq * BLOCK * rows),
            ),
            ym: moments.then(|| DMatrix::zeros(2 * BLOCK, np)),
            m: moments.then(|| DMatrix::from_fn(np, na, |p, i| prep.points[p].m[active[i]])),
            v,
            picked: Vec::new(),
            products: Vec::new(),
        }
    }

    /// The products of outputs `rows` only, of their first `quantities` quantities (the
    /// other outputs' columns of `yv` keep stale values, which nobody reads).
    fn multiply_rows(&mut self, rows: &[usize], quantities: usize) {
        let (na, r, n) = (self.x.nrows(), rows.len(), quantities * BLOCK);
        self.picked.resize(r * na, 0.0);
        for m in 0..na {
            for (i, &row) in rows.iter().enumerate() {
                self.picked[i + m * r] = self.v[(row, m)];
            }
        }
        if self.products.len() < n * r {
            self.products.resize(n * r, 0.0);
        }
        gemm_transposed_slices(
            r,
            na,
            n,
            &self.picked,
            self.x.as_slice(),
            &mut self.products,
        );
        let ld = self.yv.nrows();
        let yv = self.yv.as_mut_slice();
        for (i, &row) in rows.iter().enumerate() {
            yv[row * ld..row * ld + n].copy_from_slice(&self.products[i * n..(i + 1) * n]);
        }
    }

    /// The moments' products ([`Outputs::multiply`]'s second).
    fn multiply_moments(&mut self) {
        if let (Some(ym), Some(m)) = (&mut self.ym, &self.m) {
            gemm_transposed(m, &self.x, ym);
        }
    }

    /// The block's columns as the screen reads them.
    fn modal_block(&self) -> ModalBlock<'_> {
        ModalBlock {
            x: self.x.as_slice(),
            block: BLOCK,
            acc: self.layout.acc.expect("sections march the accelerations"),
        }
    }

    /// Where the march writes the block's samples.
    fn columns(&mut self) -> Columns<'_> {
        Columns {
            x: self.x.as_mut_slice(),
            block: BLOCK,
            fs: self.layout.fs,
            acc: self.layout.acc,
        }
    }

    /// The dense products of the block.
    fn multiply(&mut self) {
        gemm_transposed(&self.v, &self.x, &mut self.yv);
        if let (Some(ym), Some(m)) = (&mut self.ym, &self.m) {
            gemm_transposed(m, &self.x, ym);
        }
    }

    /// Output `p`'s value of quantity `o` at column `c`.
    #[inline]
    fn at(y: &DMatrix<f64>, p: usize, o: usize, c: usize) -> f64 {
        y[(o * BLOCK + c, p)]
    }

    /// `(y, y')` of output `p` at column `c` of quantity `o`.
    #[inline]
    fn pair(y: &DMatrix<f64>, p: usize, o: usize, c: usize) -> (f64, f64) {
        (Self::at(y, p, o, c), Self::at(y, p, o + 1, c))
    }

    /// Output `p`'s [`BLOCK`] values of quantity `o`.
    #[inline]
    fn row(y: &DMatrix<f64>, p: usize, o: usize) -> &[f64] {
        let start = p * y.nrows() + o * BLOCK;
        &y.as_slice()[start..start + BLOCK]
    }
}

/// Whether the rest of the free vibration provably stays within the extremes found so far at
/// every point: its deflection and acceleration bounds ([`FreeBound`]) against the largest
/// samples so far (lower bounds of the maxima). Checked before every block of the free window:
/// the high modes, which carry the accelerations, decay within seconds.
fn free_window_bounded(
    bound: &FreeBound,
    prep: &Prepared,
    active: &[usize],
    state: &MarchState,
    tr: &[PointTrackers],
) -> bool {
    tr.iter().enumerate().all(|(p, pt)| {
        let [deflection, acceleration] = bound.at(prep, active, state.t, &state.st, p);
        let fits = deflection <= pt.forced.best_sample().max(pt.free.best_sample());
        fits && pt
            .acceleration
            .as_ref()
            .is_none_or(|[mx, mn]| acceleration <= mx.best_sample().max(mn.best_sample()))
    })
}

/// Whether the cable-like rows provably stay below over the rest of the free window: a section's
/// rows and acceleration below their floors (the envelope's so far, both sides), the other
/// rows (the first `sec0`: cable forces, towers, support rotations) below their own extremes
/// so far. Every axle gone, `q_m(t0 + tau) = Re[c_m e^{p_m tau}]` with `|e^{p_m tau}| <= 1`,
/// so `|y| <= sum_m |V_m| |c_m|` and `|y''| <= sum_m |V_m| |c_m| omega_m^2` from now on (the
/// triangle inequality, which [`FreeBound`] sharpens for the points: checked for many rows at
/// once, this one costs a product of the weights with the amplitudes).
fn free_rows_bounded(
    prep: &Prepared,
    active: &[usize],
    st: &[[f64; 2]],
    sec0: usize,
    rows: &[[Tracker<Ctx>; 2]],
    accelerations: &[[Tracker<Ctx>; 2]],
    screened: &Screened,
) -> bool {
    let sys = &prep.sys;
    let amplitudes: Vec<(usize, f64)> = active
        .iter()
        .map(|&m| (m, free_amplitude(sys.p1[m], sys.wd[m], st[m]).norm()))
        .collect();
    let bound = |v: &[f64], acceleration: bool| -> f64 {
        let sum: f64 = amplitudes
            .iter()
            .map(|&(m, a)| {
                let w2 = if acceleration {
                    sys.omega[m] * sys.omega[m]
                } else {
                    1.0
                };
                v[m].abs() * a * w2
            })
            .sum();
        sum * (1.0 + FREE_ROUNDING)
    };
    let below = |b: f64, [up, down]: [f64; 2]| b < up && b < down;
    let values = rows.iter().enumerate().all(|(k, [mx, mn])| {
        let b = bound(&prep.cables[k].v, false);
        match k.checked_sub(sec0) {
            Some(i) => below(b, screened.floors[i]),
            None => b <= mx.best_sample() && b <= mn.best_sample(),
        }
    });
    values
        && (0..accelerations.len()).all(|s| {
            let row = &prep.cables[sec0 + super::sections::ROWS * s];
            below(bound(&row.v, true), screened.acc_floors[s])
        })
}

/// The rounding allowed [`free_rows_bounded`]'s sums (a dozen terms' magnitudes; far above it).
const FREE_ROUNDING: f64 = 1e-12;

/// A point's refined extremes (before its statics join them).
struct RefinedPoint {
    /// The forced phase's maximum deflection `(t, y)`.
    dynamic: (f64, f64),
    free_max: Extremum,
    moment: Option<MomentExtrema>,
    acceleration: Option<AccelerationExtrema>,
}

/// A crossing's refined extremes: the points', then every cable-like row's (cable forces,
/// towers, support rotations, sections' rows, then the sections' accelerations) `((t, max),
/// (t, min))`.
struct Refined {
    points: Vec<RefinedPoint>,
    rows: Vec<RefinedPair>,
}

/// The core of a response at one speed; `statics` from [`Prepared::static_maxima`], and
/// `cable_statics` from [`Prepared::cable_statics`] (one per cable force of `prep`). The exact
/// exit state of every mode is computed when `exit` (the march then carries every mode; else
/// only the modes that matter at the points, or every mode with cable forces).
pub(super) fn respond(
    prep: &Prepared,
    load: &MovingLoad,
    options: &ResponseOptions,
    load_statics: LoadStatics<'_>,
    histories: bool,
    exit: bool,
) -> Result<Response, ResponseError> {
    let nc = prep.cables.len();
    // The modal statics of the cable-like rows while marching (their Eq. (33) floors), when
    // known; else no ratio floors (a single crossing has none).
    let given = match load_statics {
        LoadStatics::Given(_, c) => {
            assert_eq!(c.len(), nc, "one static result per cable force");
            Some(c)
        }
        LoadStatics::Beside(_) => None,
    };
    let modal_statics = |k: usize| -> (f64, f64) {
        given.map_or((0.0, 0.0), |c| {
            let [((_, vs), _), ((_, vs2), _)] = c[k];
            (vs, vs2)
        })
    };
    super::check_crossing(load, options)?;
    let v = load.speed;
    let sys = &prep.sys;
    let n = sys.n();
    let np = prep.points.len();
    // The sections' rows end the cable-like rows (three per section, see `sections`).
    let (ns, sec0) = (prep.sections(), prep.sections_from());
    let sections_on = ns > 0;
    let tf = (sys.total + load.length()) / v;
    let window = prep.free_window(&options.free_window)?;
    let omega_q = if options.accelerations || options.moments || sections_on {
        prep.max_omega
    } else {
        prep.search_omega
    };
    let (out_f, out_w) = (options.samples - 1, options.free_samples - 1);
    let shortest = sys
        .span_length
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let (least_f, least_w) = least_samples(options, histories);
    let density = options.samples_per_period;
    let (nf, kf, nw, kw) =
        phase_samples(tf, window, omega_q, v, shortest, least_f, least_w, density);
    let carried = if exit || nc > 0 {
        Carried::All
    } else if options.moments {
        Carried::DeflectionAndMoment
    } else {
        Carried::Deflection
    };
    // The system the load is marched in: the modes' own, or a patch load's edges'.
    let (marched, plan) = prep.marched(load, carried);
    let forces_marched = load.marched();
    let active = &plan.active;
    let layout = Layout::new(
        histories || options.moments,
        options.accelerations || sections_on,
    );
    let need_forces = options.accelerations || options.moments || histories || sections_on;
    let course = Course::new(marched, plan, v, &forces_marched);
    let mut tr: Vec<PointTrackers> = (0..np)
        .map(|_| PointTrackers {
            forced: Tracker::new(1.0),
            free: Tracker::new(1.0),
            moment: options
                .moments
                .then(|| [Tracker::new(1.0), Tracker::new(-1.0)]),
            acceleration: options
                .accelerations
                .then(|| [Tracker::new(1.0), Tracker::new(-1.0)]),
        })
        .collect();
    // Histories: [point] -> (dynamic, static modal, moment, acceleration).
    let mut hist: Vec<[Vec<f64>; 4]> = if histories {
        (0..np)
            .map(|_| std::array::from_fn(|_| Vec::with_capacity(out_f + out_w + 1)))
            .collect()
    } else {
        Vec::new()
    };
    // The cable forces' (max, min) trackers over both phases, and their histories (dynamic,
    // static modal).
    let mut cable_tr: Vec<[Tracker<Ctx>; 2]> = (0..nc)
        .map(|_| [Tracker::new(1.0), Tracker::new(-1.0)])
        .collect();
    // The sections' acceleration (max, min) trackers (no histories for sections).
    let mut section_acc: Vec<[Tracker<Ctx>; 2]> = (0..ns)
        .map(|_| [Tracker::new(1.0), Tracker::new(-1.0)])
        .collect();
    let mut cable_hist: Vec<[Vec<f64>; 2]> = if histories {
        (0..sec0)
            .map(|_| std::array::from_fn(|_| Vec::with_capacity(out_f + out_w + 1)))
            .collect()
    } else {
        Vec::new()
    };
    let mut times = Vec::new();
    let mut out = Outputs::new(prep, active, layout, options.moments);
    let mut forces = vec![[0.0; 3]; n];
    let mut state = course.start();
    // Without histories (whose samples are uniform) the forced phase's grid is aligned to the
    // train, so that its events recur at the same offsets in their steps (see `grid`).
    let grid = if histories {
        ForcedGrid::uniform(tf, nf)
    } else {
        let offsets: Vec<f64> = forces_marched.iter().map(|f| f.0).collect();
        forced_grid(tf, nf, v, &offsets)
    };
    let phases = [
        Phase {
            t0: 0.0,
            t1: tf,
            n: grid.n,
            h: grid.h,
            kern: course.kernels(grid.h, true, None).sharing_events(),
            last: (grid.last != grid.h).then(|| course.kernels(grid.last, true, None)),
        },
        Phase {
            t0: tf,
            t1: tf + window,
            n: nw,
            h: if nw > 0 { window / nw as f64 } else { 0.0 },
            kern: if nw > 0 {
                course.kernels(window / nw as f64, true, Some(&course.start()))
            } else {
                course.kernels(1.0, true, Some(&course.start()))
            },
            last: None,
        },
    ];
    let mut last_y = vec![(0.0, 0.0); np];
    // The accelerations' kinks, `sum_m V_m(x_r) q_m'''` jumping with the modal forces' rates.
    let kinks = if options.accelerations {
        let v: Vec<&[f64]> = prep.points.iter().map(|pd| &pd.v[..]).collect();
        course.kinks(&v)
    } else {
        course.kinks(&[])
    };
    // The sections' accelerations' kinks (their deflection rows').
    let section_kinks = {
        let v: Vec<&[f64]> = (0..ns)
            .map(|s| &prep.cables[sec0 + super::sections::ROWS * s].v[..])
            .collect();
        course.kinks(&v)
    };
    // Feeds sample `c` of the current block (sample `j` of phase `ph`) to the trackers.
    let feed = |out: &Outputs,
                tr: &mut [PointTrackers],
                hist: &mut [[Vec<f64>; 4]],
                cable_hist: &mut [[Vec<f64>; 2]],
                last_y: &mut [(f64, f64)],
                ph: usize,
                j: usize,
                c: usize,
                ck: &Arc<MarchState>,
                steps: usize,
                record: bool| {
        let t = phases[ph].time(j);
        // The kinks of the forced phase's step before sample `j`.
        let inside = if ph == 0 && j > 0 && options.accelerations {
            kinks.in_step(phases[0].time(j - 1), t)
        } else {
            0..0
        };
        let ctx = || Ctx {
            ck: ck.clone(),
            steps,
            j0: j.saturating_sub(1),
            phase: ph,
        };
        for (p, pt) in tr.iter_mut().enumerate() {
            let (y, dy) = Outputs::pair(&out.yv, p, 0, c);
            if ph == 0 {
                pt.forced.push(t, y, dy, ctx);
                last_y[p] = (y, dy);
            } else {
                pt.free.push(t, y, dy, ctx);
            }
            let mut ym = 0.0;
            if let (Some(mt), Some(mm)) = (&mut pt.moment, &out.ym) {
                let (m, dm) = Outputs::pair(mm, p, 0, c);
                ym = m;
                mt[0].push(t, m, dm, ctx);
                mt[1].push(t, m, dm, ctx);
            }
            let mut ya = 0.0;
            if let (Some(at), Some(o)) = (&mut pt.acceleration, out.layout.acc) {
                let (a, da) = Outputs::pair(&out.yv, p, o, c);
                ya = a;
                let (k, jp) = kinks.of(p, inside.clone());
                at[0].push_across(t, a, da, k, jp, ctx);
                at[1].push_across(t, a, da, k, jp, ctx);
            }
            if record {
                let h = &mut hist[p];
                h[0].push(y);
                h[1].push(match (ph, out.layout.fs) {
                    (0, Some(o)) => Outputs::at(&out.yv, p, o, c),
                    _ => 0.0,
                });
                h[2].push(ym);
                h[3].push(ya);
            }
        }
        if record {
            for (k, h) in cable_hist.iter_mut().enumerate() {
                h[0].push(Outputs::at(&out.yv, np + k, 0, c));
                h[1].push(match (ph, out.layout.fs) {
                    (0, Some(o)) => Outputs::at(&out.yv, np + k, o, c),
                    _ => 0.0,
                });
            }
        }
    };
    // Feeds the block's `cnt` samples (samples `j..j + cnt` of phase `ph`, from the
    // checkpoint `ck`) to the cable-like rows' trackers (the cable forces, towers, support
    // rotations and sections: many rows, so each row takes its samples at once).
    // A section row (or acceleration) whose block was screened passes over it later, when it
    // next takes samples (or at once in a short block, from the block's last samples).
    let feed_rows = |out: &Outputs,
                     cable_tr: &mut [[Tracker<Ctx>; 2]],
                     section_acc: &mut [[Tracker<Ctx>; 2]],
                     deferrals: &mut Deferrals,
                     ph: usize,
                     j: usize,
                     cnt: usize,
                     ck: &Arc<MarchState>,
                     screened: &Screened,
                     screen: Option<&Screen>| {
        let ts = &screened.times[..cnt];
        let ctx = |c: usize| Ctx {
            ck: ck.clone(),
            steps: c,
            j0: (j + c).saturating_sub(1),
            phase: ph,
        };
        let defers = cnt >= LEAST_DEFERRING;
        let Deferrals {
            rows: deferred_rows,
            accelerations: deferred_acc,
            passed,
        } = deferrals;
        for (k, ct) in cable_tr.iter_mut().enumerate() {
            let y = &Outputs::row(&out.yv, np + k, 0)[..cnt];
            let dy = &Outputs::row(&out.yv, np + k, 1)[..cnt];
            if k < sec0 {
                let [mx, mn] = ct;
                Tracker::push_pair_block(mx, mn, ts, y, dy, ctx);
                continue;
            }
            let i = k - sec0;
            let passes = screened.rows[i];
            if let (Some(d), Some(sc), false) = (deferred_rows[i], screen, passes && defers) {
                resume(ct, d, sc.tail(i, false), passed, None);
                deferred_rows[i] = None;
            }
            let [mx, mn] = ct;
            match (passes, screen) {
                (true, Some(_)) if defers => {
                    deferred_rows[i] = Deferrals::extended(deferred_rows[i], cnt, 0);
                }
                (true, Some(sc)) => {
                    let (tail, dy) = sc.tail(i, false);
                    Tracker::skip_pair_block(mx, mn, ts, tail, dy, NO_KINKS);
                }
                _ => {
                    // A section's row: its extremes count only above the envelope's so far.
                    let floors = screened.floors[i];
                    Tracker::push_pair_block_above(mx, mn, ts, y, dy, NO_KINKS, floors, ctx);
                }
            }
        }
        if let (true, Some(o)) = (sections_on, out.layout.acc) {
            // The kinks of the forced phase's step before each sample.
            let inside: Vec<_> = (0..cnt)
                .map(|c| {
                    if ph == 0 && j + c > 0 {
                        section_kinks.in_step(phases[0].time(j + c - 1), ts[c])
                    } else {
                        0..0
                    }
                })
                .collect();
            // The first kink of the block (a pair deferred from it has none before in its
            // ramps).
            let first = inside.first().map_or(0, |r| r.start);
            let forced = (ph == 0).then_some(&section_kinks);
            for (s, at) in section_acc.iter_mut().enumerate() {
                let row = np + sec0 + super::sections::ROWS * s;
                let kinks = |c: usize| section_kinks.of(s, inside[c].clone());
                let passes = screened.accelerations[s];
                if let (Some(d), Some(sc), false) = (deferred_acc[s], screen, passes && defers) {
                    resume(at, d, sc.tail(s, true), passed, forced.map(|k| (k, s)));
                    deferred_acc[s] = None;
                }
                let [mx, mn] = at;
                match (passes, screen) {
                    (true, Some(_)) if defers => {
                        deferred_acc[s] = Deferrals::extended(deferred_acc[s], cnt, first);
                    }
                    (true, Some(sc)) => {
                        let (tail, da) = sc.tail(s, true);
                        Tracker::skip_pair_block(mx, mn, ts, tail, da, kinks);
                    }
                    _ => {
                        let a = &Outputs::row(&out.yv, row, o)[..cnt];
                        let da = &Outputs::row(&out.yv, row, o + 1)[..cnt];
                        let floors = screened.acc_floors[s];
                        Tracker::push_pair_block_above(mx, mn, ts, a, da, kinks, floors, ctx);
                    }
                }
            }
        }
    };
    // Every deferred pair brought up to date from the last block's tails (before a short
    // block, and at the end of the forced phase).
    let resume_all = |cable_tr: &mut [[Tracker<Ctx>; 2]],
                      section_acc: &mut [[Tracker<Ctx>; 2]],
                      deferrals: &mut Deferrals,
                      screen: Option<&Screen>,
                      ph: usize| {
        let Some(sc) = screen else {
            return;
        };
        let forced = (ph == 0).then_some(&section_kinks);
        let passed = &deferrals.passed;
        for (i, d) in deferrals.rows.iter_mut().enumerate() {
            if let Some(dd) = d.take() {
                resume(&mut cable_tr[sec0 + i], dd, sc.tail(i, false), passed, None);
            }
        }
        for (s, d) in deferrals.accelerations.iter_mut().enumerate() {
            if let Some(dd) = d.take() {
                let kinks = forced.map(|k| (k, s));
                resume(&mut section_acc[s], dd, sc.tail(s, true), passed, kinks);
            }
        }
    };
    // The sections' screen (their rows' bounds per block; see `screen`) and its verdicts.
    let rows = super::sections::ROWS;
    // (Only where floors exist: a single crossing's are minus infinity, and pass nothing.)
    let mut screen = (sections_on && given.is_some()).then(|| {
        let first = np + sec0;
        Screen::new(rows * ns, rows, active.len(), |r, m| out.v[(first + r, m)])
    });
    let mut screened = Screened {
        times: vec![0.0],
        floors: vec![[f64::NEG_INFINITY; 2]; rows * ns],
        acc_floors: vec![[f64::NEG_INFINITY; 2]; ns],
        rows: vec![false; rows * ns],
        accelerations: vec![false; ns],
    };
    let mut deferrals = Deferrals {
        rows: vec![None; rows * ns],
        accelerations: vec![None; ns],
        passed: vec![0.0],
    };
    // The floors of a block (in each tracker's sign, see `Bounds::floor`): a section row's
    // raw value and Eq. (33) ratio, an acceleration's raw value.
    let read_floors = |screened: &mut Screened| {
        let b = &prep.section_bounds;
        for (i, f) in screened.floors.iter_mut().enumerate() {
            let (vs, vs2) = modal_statics(sec0 + i);
            *f = [b.floor(2 * i, 1.0, vs), b.floor(2 * i + 1, -1.0, vs2)];
        }
        for (s, f) in screened.acc_floors.iter_mut().enumerate() {
            let r = 2 * (nc - sec0) + 2 * s;
            *f = [b.floor(r, 1.0, 0.0), b.floor(r + 1, -1.0, 0.0)];
        }
    };
    let (mut bound_rows, mut bound_acc) = (Vec::new(), Vec::new());
    // The products of a block: every output's, or with sections, the points', the other
    // cable-like rows' and the sections' rows not screened, of only the quantities they
    // take (a moment's or a shear's value and rate).
    let (mut full_rows, mut two_rows) = (Vec::new(), Vec::new());
    let mut products = |out: &mut Outputs, screened: &Screened| {
        if !sections_on {
            out.multiply();
            return;
        }
        full_rows.clear();
        two_rows.clear();
        full_rows.extend(0..np + sec0);
        for s in 0..ns {
            let r = np + sec0 + rows * s;
            if !(screened.rows[rows * s] && screened.accelerations[s]) {
                full_rows.push(r);
            }
            for i in 1..rows {
                if !screened.rows[rows * s + i] {
                    two_rows.push(r + i);
                }
            }
        }
        out.multiply_rows(&full_rows, out.layout.nq);
        out.multiply_rows(&two_rows, 2);
        out.multiply_moments();
    };
    let mut exit_state = Vec::new();
    // Where the free window was cut (its first sample not marched), if it was.
    let mut free_cut = None;
    // (The bound covers the points' deflections and accelerations; the cable-like rows' its
    // own, in a sweep or an envelope, where the sections' rows have floors.)
    let may_cut = !options.free_extremes && !options.moments && (nc == 0 || screen.is_some());
    // The march, and beside it the load's statics when they are not given (a single
    // crossing: they are needed only from the refinement on).
    let mut computed = None;
    let tol = |t: f64| Tolerance::new(MAXIMUM_TIME_TOLERANCE * t, prep.max_omega);
    let (tol_f, tol_w, tol_all) = (tol(tf), tol(window.max(tf)), tol(tf + window));
    let beside = matches!(load_statics, LoadStatics::Beside(_));
    let refined = rayon::in_place_scope(|scope| -> Result<Refined, ResponseError> {
        if let LoadStatics::Beside(n) = load_statics {
            let computed = &mut computed;
            scope.spawn(move |_| {
                *computed = Some((
                    prep.static_maxima(load, n, options.moments),
                    prep.cable_statics(load, n),
                ));
            });
        }
        // Sample 0 of the forced phase: the bridge at rest.
        let ck0 = Arc::new(state.clone());
        if need_forces {
            course.forces(&state, &mut forces);
        }
        out.columns().write(plan, 0, &state, &forces);
        read_floors(&mut screened);
        products(&mut out, &screened);
        feed(
            &out,
            &mut tr,
            &mut hist,
            &mut cable_hist,
            &mut last_y,
            0,
            0,
            0,
            &ck0,
            0,
            histories,
        );
        feed_rows(
            &out,
            &mut cable_tr,
            &mut section_acc,
            &mut deferrals,
            0,
            0,
            1,
            &ck0,
            &screened,
            None,
        );
        if let Some(sc) = &mut screen {
            sc.end_block(&out.modal_block(), 1);
        }
        if histories {
            times.push(0.0);
        }
        let mut blocks = 0usize;
        let mut free_bound: Option<FreeBound> = None;
        for (ph, phase) in phases.iter().enumerate() {
            if ph == 1 {
                course.leave_all(&mut state);
                for (p, pt) in tr.iter_mut().enumerate() {
                    // The free phase's own first sample (the end of the forced phase).
                    pt.free.push(tf, last_y[p].0, last_y[p].1, || Ctx {
                        ck: ck0.clone(),
                        steps: 0,
                        j0: 0,
                        phase: 1,
                    });
                    for t in pt.moment.iter_mut().chain(pt.acceleration.iter_mut()) {
                        t[0].new_phase();
                        t[1].new_phase();
                    }
                }
                // The pairs deferred over the forced phase's last blocks take them first.
                resume_all(
                    &mut cable_tr,
                    &mut section_acc,
                    &mut deferrals,
                    screen.as_ref(),
                    0,
                );
                for t in cable_tr.iter_mut().chain(section_acc.iter_mut()) {
                    t[0].new_phase();
                    t[1].new_phase();
                }
                forces.iter_mut().for_each(|f| *f = [0.0; 3]);
            }
            let every = if ph == 0 { kf } else { kw };
            let mut j = 1;
            while j <= phase.n {
                // The rest of the free window, when it provably cannot exceed what was found.
                // (The rows' bound first: the points' is set up only once the rows pass.)
                let (rows, acc) = (&cable_tr[..], &section_acc[..]);
                if ph == 1
                    && may_cut
                    && free_rows_bounded(prep, active, &state.st, sec0, rows, acc, &screened)
                {
                    let bound = free_bound.get_or_insert_with(|| {
                        FreeBound::new(prep, active, state.t, &state.st, tf + window)
                    });
                    if free_window_bounded(bound, prep, active, &state, &tr) {
                        free_cut = Some(j);
                        break;
                    }
                }
                blocks += 1;
                if blocks.is_multiple_of(CANCEL_EVERY) {
                    options.progress.check()?;
                }
                let ck = Arc::new(state.clone());
                let mut cnt = BLOCK.min(phase.n + 1 - j);
                // The phase's odd last step in a block of its own, so that the block before
                // it is steady (only steady blocks are screened or passed below the floors).
                if phase.last.is_some() && cnt > 1 && j + cnt > phase.n {
                    cnt -= 1;
                }
                screened.times.clear();
                screened.times.extend((0..cnt).map(|c| phase.time(j + c)));
                let at = &screened.times;
                let mut f = (need_forces && ph == 0).then_some(&mut forces[..]);
                // The last step of the phase may have kernels of its own.
                let full = match &phase.last {
                    Some(_) if j + cnt > phase.n => cnt - 1,
                    _ => cnt,
                };
                course.march(
                    &phase.kern,
                    &mut state,
                    &at[..full],
                    f.as_deref_mut(),
                    Some(&mut out.columns()),
                    0,
                );
                if let (Some(last), true) = (&phase.last, full < cnt) {
                    course.march(
                        last,
                        &mut state,
                        &at[full..],
                        f,
                        Some(&mut out.columns()),
                        full,
                    );
                }
                read_floors(&mut screened);
                let at = &screened.times;
                if let Some(sc) = &mut screen {
                    // The block's longest interval, from the previous sample on.
                    let mut t0 = phase.time(j - 1);
                    let h = at.iter().fold(0.0f64, |h, &t| {
                        let step = t - t0;
                        t0 = t;
                        h.max(step)
                    });
                    let block = out.modal_block();
                    sc.bounds(&block, cnt, h, &mut bound_rows, &mut bound_acc);
                    let steady = super::maxima::steady(at);
                    // A deferred pair continues from the last block's last sample.
                    for (i, verdict) in screened.rows.iter_mut().enumerate() {
                        let [mx, mn] = &cable_tr[sec0 + i];
                        let (bound, floors) = (bound_rows[i], screened.floors[i]);
                        let after = deferrals.rows[i].map(|_| deferrals.after());
                        *verdict = Tracker::pair_below(mx, mn, at, steady, bound, floors, after);
                    }
                    for (s, verdict) in screened.accelerations.iter_mut().enumerate() {
                        let [mx, mn] = &section_acc[s];
                        let (bound, floors) = (bound_acc[s], screened.acc_floors[s]);
                        let after = deferrals.accelerations[s].map(|_| deferrals.after());
                        *verdict = Tracker::pair_below(mx, mn, at, steady, bound, floors, after);
                    }
                }
                products(&mut out, &screened);
                for c in 0..cnt {
                    let record = histories && (j + c) % every == 0;
                    feed(
                        &out,
                        &mut tr,
                        &mut hist,
                        &mut cable_hist,
                        &mut last_y,
                        ph,
                        j + c,
                        c,
                        &ck,
                        c,
                        record,
                    );
                    if record {
                        times.push(phase.time(j + c));
                    }
                }
                // A short block takes its screened rows' passes at once, from its own tails
                // (the pairs deferred before it first resume, from the last block's); a longer
                // one defers them, and keeps its tails for the pairs' resumption.
                let short = cnt < LEAST_DEFERRING;
                let any = screened
                    .rows
                    .iter()
                    .chain(&screened.accelerations)
                    .any(|&s| s);
                if short {
                    resume_all(
                        &mut cable_tr,
                        &mut section_acc,
                        &mut deferrals,
                        screen.as_ref(),
                        ph,
                    );
                    if let (Some(sc), true) = (&mut screen, any) {
                        sc.tails(&out.modal_block(), cnt);
                    }
                }
                feed_rows(
                    &out,
                    &mut cable_tr,
                    &mut section_acc,
                    &mut deferrals,
                    ph,
                    j,
                    cnt,
                    &ck,
                    &screened,
                    screen.as_ref(),
                );
                if let (Some(sc), false, true) = (&mut screen, short, deferrals.any()) {
                    sc.tails(&out.modal_block(), cnt);
                }
                deferrals.passed.clear();
                deferrals.passed.push(phase.time(j - 1));
                deferrals.passed.extend_from_slice(&screened.times[..cnt]);
                if let Some(sc) = &mut screen {
                    sc.end_block(&out.modal_block(), cnt);
                }
                j += cnt;
            }
            if ph == 0 && exit {
                // The march carried every mode: the state when the last axle leaves.
                exit_state = state.st.clone();
            }
        }
        // Refinement on the closed form, still beside the statics of a single crossing
        // (which it does not need: its bounds refine everything).
        let mut ev = Evaluator::new(&course, &phases, n, None);
        let mut points = Vec::with_capacity(np);
        for (p, pt) in tr.into_iter().enumerate() {
            options.progress.check()?;
            let pd = &prep.points[p];
            let (td, vd) = pt.forced.finish(
                &mut |c, _, t| ev.eval(c, t, &pd.v, Quantity::Deflection),
                tol_f,
            );
            let free_max = if free_cut == Some(1) || (may_cut && nw > 0 && pt.free.upper() <= vd) {
                // The free window's own maximum is not asked for, and it cannot exceed the forced
                // one (`free_extremes`).
                extremum(vd, td, v)
            } else if nw > 0 {
                let (t, y) = pt.free.finish(
                    &mut |c, _, t| ev.eval(c, t, &pd.v, Quantity::Deflection),
                    tol_w,
                );
                if free_cut.is_some() && vd > y {
                    extremum(vd, td, v)
                } else {
                    extremum(y, t, v)
                }
            } else {
                extremum(0.0, tf, v)
            };
            let moment = pt.moment.map(|pair| {
                let mut eval = |c: &Ctx, _: f64, t: f64| ev.eval(c, t, &pd.m, Quantity::Moment);
                let ((t1, y1), (t2, y2)) = refine_pair(pair, &mut eval, tol_all, false);
                MomentExtrema {
                    max: extremum(y1, t1, v),
                    min: extremum(y2, t2, v),
                    // The statics' (below): not known yet beside a single crossing's.
                    static_extreme: 0.0,
                }
            });
            let acceleration = pt.acceleration.map(|pair| {
                let mut eval =
                    |c: &Ctx, _: f64, t: f64| ev.eval(c, t, &pd.v, Quantity::Acceleration);
                let ((t1, y1), (t2, y2)) = refine_pair(pair, &mut eval, tol_all, may_cut);
                AccelerationExtrema {
                    max: extremum(y1, t1, v),
                    min: extremum(y2, t2, v),
                    peak: y1.abs().max(y2.abs()),
                }
            });
            points.push(RefinedPoint {
                dynamic: (td, vd),
                free_max,
                moment,
                acceleration,
            });
        }
        // Every cable-like row, a section's rows beside its acceleration (which share their
        // candidates' intervals, so a chunk's evaluator marches them once), each with its
        // place among the results: the rows', then the accelerations'.
        let row = |k: usize, pair| {
            let (vs, vs2) = modal_statics(k);
            RowRefinement {
                pair,
                weights: &prep.cables[k].v,
                quantity: Quantity::Deflection,
                bounds: (k >= sec0).then(|| (2 * (k - sec0), vs, vs2)),
            }
        };
        let rows_of = super::sections::ROWS;
        let mut cables = cable_tr.into_iter().enumerate();
        let mut jobs: Vec<(usize, RowRefinement<'_>)> = Vec::with_capacity(nc + ns);
        jobs.extend(cables.by_ref().take(sec0).map(|(k, p)| (k, row(k, p))));
        for (s, pair) in section_acc.into_iter().enumerate() {
            jobs.extend(cables.by_ref().take(rows_of).map(|(k, p)| (k, row(k, p))));
            let acceleration = RowRefinement {
                pair,
                weights: &prep.cables[sec0 + rows_of * s].v,
                quantity: Quantity::Acceleration,
                bounds: Some((2 * (nc - sec0) + 2 * s, 0.0, 0.0)),
            };
            jobs.push((nc + s, acceleration));
        }
        debug_assert!(
            cables.next().is_none(),
            "the sections' rows end the cable rows"
        );
        let (places, jobs): (Vec<usize>, Vec<RowRefinement<'_>>) = jobs.into_iter().unzip();
        let b = &prep.section_bounds;
        let new_course = || Course::new(marched, plan, v, &forces_marched);
        let (progress, tol) = (&options.progress, tol_all);
        let done = refine_rows(jobs, &course, new_course, &phases, b, tol, progress, beside)?;
        let mut rows = vec![((0.0, 0.0), (0.0, 0.0)); nc + ns];
        for (&i, r) in places.iter().zip(done) {
            rows[i] = r;
        }
        Ok(Refined { points, rows })
    });
    let Refined {
        points: refined_points,
        rows: mut refined_rows,
    } = refined?;
    let (statics, cable_statics): (&[PointStatics], &[CableStatics]) =
        match (&computed, load_statics) {
            (Some((s, c)), _) => (s, c),
            (None, LoadStatics::Given(s, c)) => (s, c),
            (None, LoadStatics::Beside(_)) => unreachable!("computed beside the march"),
        };
    assert_eq!(cable_statics.len(), nc, "one static result per cable force");
    let mut points = Vec::with_capacity(np);
    for (p, rp) in refined_points.into_iter().enumerate() {
        let pd = &prep.points[p];
        let RefinedPoint {
            dynamic: (td, vd),
            free_max,
            moment,
            acceleration,
        } = rp;
        let ((xs, vs), (xe, ve)) = statics[p].deflection;
        let moment = moment.map(|m| MomentExtrema {
            static_extreme: statics[p].moment,
            ..m
        });
        let amplification = if vs > 0.0 {
            100.0 * (vd - vs) / vs
        } else {
            0.0
        };
        let history = if histories {
            let [dynamic, static_modal, ms, acc] = std::mem::take(&mut hist[p]);
            let static_exact = times
                .iter()
                .map(|&t| prep.static_exact_at(p, load, v * t))
                .collect();
            Some(PointHistory {
                dynamic,
                static_modal,
                static_exact,
                moment: options.moments.then_some(ms),
                acceleration: options.accelerations.then_some(acc),
            })
        } else {
            None
        };
        points.push(PointResponse {
            point: pd.point,
            dynamic_max: extremum(vd, td, v),
            static_max: extremum(vs, xs / v, v),
            static_exact_max: extremum(ve, xe / v, v),
            amplification,
            free_max,
            moment,
            acceleration,
            history,
        });
    }
    let mut cable_force = Vec::with_capacity(nc);
    let section_accelerations = refined_rows.split_off(nc);
    for (k, ((t1, y1), (t2, y2))) in refined_rows.into_iter().enumerate() {
        let [((xs, vs), (xe, ve)), ((xs2, vs2), (xe2, ve2))] = cable_statics[k];
        // Eq. (33) on the side of the larger static magnitude.
        let amplification = if vs.abs() >= vs2.abs() {
            (vs != 0.0).then(|| 100.0 * (y1 - vs) / vs)
        } else {
            (vs2 != 0.0).then(|| 100.0 * (y2 - vs2) / vs2)
        };
        let history = if histories && k < sec0 {
            let [dynamic, static_modal] = std::mem::take(&mut cable_hist[k]);
            let static_exact = times
                .iter()
                .map(|&t| prep.cable_static_exact_at(k, load, v * t))
                .collect();
            Some(PointHistory {
                dynamic,
                static_modal,
                static_exact,
                moment: None,
                acceleration: None,
            })
        } else {
            None
        };
        cable_force.push(CableForceResponse {
            unknown: k,
            max: extremum(y1, t1, v),
            min: extremum(y2, t2, v),
            static_max: extremum(vs, xs / v, v),
            static_min: extremum(vs2, xs2 / v, v),
            static_exact_max: extremum(ve, xe / v, v),
            static_exact_min: extremum(ve2, xe2 / v, v),
            amplification,
            history,
        });
    }
    let mut accelerations = Vec::with_capacity(ns);
    for ((t1, y1), (t2, y2)) in section_accelerations {
        accelerations.push(AccelerationExtrema {
            max: extremum(y1, t1, v),
            min: extremum(y2, t2, v),
            peak: y1.abs().max(y2.abs()),
        });
    }
    let sections = super::sections::group(prep, cable_force.split_off(sec0), accelerations);
    let position = times.iter().map(|t| t * v).collect();
    Ok(Response {
        sections,
        cable_force,
        tower_tops: Vec::new(),
        support_rotations: Vec::new(),
        forced_samples: if histories { out_f + 1 } else { 0 },
        time: times,
        position,
        forced_duration: tf,
        free_window: window,
        damping_ratios: sys.zeta.clone(),
        exit_state,
        maximum_time_tolerance: MAXIMUM_TIME_TOLERANCE,
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::response::{SectionSpacing, prepare, section_points};
    use crate::engine::{ModeLimit, natural_modes};
    use crate::examples::{INNOSHIMA_TOWER_FORCE, innoshima_kn};
    use crate::model::{Connection, Girder, Theory};

    /// [`free_rows_bounded`] lets a section's rows and acceleration pass over the rest of the
    /// free window only below their floors: against their free vibration in its textbook real
    /// form (`e^{-zeta omega t}` times `cos`/`sin` of the damped frequency, no complex
    /// amplitude), sampled 32 times per period of the fastest mode over three periods of the
    /// slowest, on the paper's bridge with 12 modes, 0.5 % damping, every mode moving and
    /// 5 sections per span. Floors just above each row's bound pass (so it proves something);
    /// floors below any row's sampled largest value, or its acceleration's, never do.
    #[test]
    fn free_rows_pass_only_below_their_floors() {
        let b = innoshima_kn(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE);
        let th = Theory::default();
        let limit = ModeLimit {
            max_modes: Some(12),
            max_omega: None,
        };
        let modes = natural_modes(&b, th, limit).unwrap().modes;
        let options = ResponseOptions {
            sections: section_points(&b, SectionSpacing::PerSpan(5)).unwrap(),
            damping: super::super::Damping::Ratio(0.005),
            ..Default::default()
        };
        let prep = prepare(&b, &th, &modes, &[], &options).unwrap();
        let (sys, n) = (&prep.sys, prep.sys.n());
        let (ns, rows) = (prep.sections(), super::super::sections::ROWS);
        assert_eq!(prep.sections_from(), 0);
        let active: Vec<usize> = (0..n).collect();
        let st: Vec<[f64; 2]> = (0..n)
            .map(|m| {
                let (w, phase) = (sys.omega[m], 0.7 + 1.3 * m as f64);
                [phase.sin() / w.powi(2), phase.cos() / w]
            })
            .collect();
        // `q` (`o` 0) or `q''` (`o` 1) of mode `m` at `tau` after the check.
        let free = |m: usize, tau: f64, o: usize| {
            super::super::free_bound::textbook_free(sys, m, st[m], tau)[2 * o]
        };
        let window = 3.0 * 2.0 * std::f64::consts::PI / prep.omega1;
        let wmax = sys.omega.iter().copied().fold(0.0, f64::max);
        let samples = (window * wmax / (2.0 * std::f64::consts::PI) * 32.0).ceil() as usize;
        // Each row's (and each acceleration's) largest sampled |value| and triangle bound.
        let largest = |v: &[f64], o: usize| -> (f64, f64) {
            let top = (0..=samples)
                .map(|j| {
                    let tau = window * j as f64 / samples as f64;
                    (0..n).map(|m| v[m] * free(m, tau, o)).sum::<f64>().abs()
                })
                .fold(0.0, f64::max);
            let bound: f64 = (0..n)
                .map(|m| {
                    let c = free_amplitude(sys.p1[m], sys.wd[m], st[m]).norm();
                    v[m].abs() * c * sys.omega[m].powi(2 * o as i32)
                })
                .sum();
            (top, bound)
        };
        let values: Vec<(f64, f64)> = (0..rows * ns)
            .map(|k| largest(&prep.cables[k].v, 0))
            .collect();
        let accelerations: Vec<(f64, f64)> = (0..ns)
            .map(|s| largest(&prep.cables[rows * s].v, 1))
            .collect();
        for &(top, bound) in values.iter().chain(&accelerations) {
            assert!(top > 0.0 && top <= bound, "{top} above its bound {bound}");
        }
        let trackers = |count: usize| -> Vec<[Tracker<Ctx>; 2]> {
            (0..count)
                .map(|_| [Tracker::new(1.0), Tracker::new(-1.0)])
                .collect()
        };
        let (row_tr, acc_tr) = (trackers(rows * ns), trackers(ns));
        let screened =
            |value_floor: &dyn Fn(usize) -> f64, acc_floor: &dyn Fn(usize) -> f64| Screened {
                times: vec![0.0],
                floors: (0..rows * ns).map(|k| [value_floor(k); 2]).collect(),
                acc_floors: (0..ns).map(|s| [acc_floor(s); 2]).collect(),
                rows: vec![false; rows * ns],
                accelerations: vec![false; ns],
            };
        let passes =
            |sc: &Screened| free_rows_bounded(&prep, &active, &st, 0, &row_tr, &acc_tr, sc);
        let above = screened(&|k| 1.001 * values[k].1, &|s| 1.001 * accelerations[s].1);
        assert!(passes(&above), "floors above every bound pass");
        for k in [0, 1, 2, rows * ns / 2, rows * ns - 1] {
            let low = screened(
                &|i| {
                    if i == k {
                        0.99 * values[k].0
                    } else {
                        1.001 * values[i].1
                    }
                },
                &|s| 1.001 * accelerations[s].1,
            );
            assert!(!passes(&low), "row {k} reaches its floor");
        }
        for s in [0, ns / 2, ns - 1] {
            let low = screened(&|k| 1.001 * values[k].1, &|i| {
                if i == s {
                    0.99 * accelerations[s].0
                } else {
                    1.001 * accelerations[i].1
                }
            });
            assert!(!passes(&low), "acceleration {s} reaches its floor");
        }
    }
}
