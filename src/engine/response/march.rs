//! The march by aggregates: the exact modal state of a train of axles, sample by sample, at a
//! cost that does not depend on the number of axles.
//!
//! Every axle follows the same path at the same speed `v`. While axle `a` is on span `s` its
//! force on mode `m` is `P_a V_ms(xi_a(t))`, a sum of terms `Re[c exp(z xi)]` (plus a
//! polynomial), and `xi_a(t)` grows at the same rate `r = v / L_s` for every axle. So the sum
//! over the axles on the span of each term, the *aggregate* `sum_a P_a c exp(z (xi_a - xi_ref))`,
//! is itself one exponential in time: over a step `h` it is multiplied by `exp(z r h)`, like a
//! single axle's, and the zero-state response of the mode to it over the step is the single-axle
//! kernel applied to the aggregate (Eq. 32 is linear). The aggregate changes only when an axle
//! enters or leaves the span (an *event*): the axle's own closed-form piece over the part of the
//! step it spends on either side is added exactly, and the aggregate gains or loses its term.
//!
//! Per step the work is one pass over the terms of the occupied spans, whatever the number of
//! axles; per event, one pass over the terms of the two spans concerned. No value is
//! interpolated: every state is the closed form at its time. A step may be of any length (the
//! refinement of maxima evaluates inside a step with kernels made for that length); the march
//! keeps every step no longer than half the time an axle takes to cross the shortest span, so an
//! axle meets at most one support per step.
//!
//! Layout for speed: a span's terms are stored slot by slot across the modes (slot `k` holds
//! every mode's `k`-th term, real and imaginary parts apart), so a step is a few contiguous,
//! vectorised passes; the steps between two events are marched a chunk of modes at a time
//! through all of them, writing the output columns in the same pass. The single-step path
//! (events, and the per-axle reference of the tests) gives the same states.

// The term loops index several parallel lists (amplitudes, kernels, rates, gaps) at once.
#![allow(clippy::needless_range_loop)]

use super::kernels::{Gap, free_transition, poly_kernel};
use super::modal::{ExpTerm, ModalSystem, POLY_MAX, poly3, re_mul, taylor_shift};
use num_complex::Complex64 as C64;
use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

/// One mode's part of a span's packed term list: how many complex exponential terms and real
/// ones (real amplitude and exponent: one real multiplication per step) it has, and the
/// constant of its polynomial part. Its terms sit at `k * na + i` of the span's lists (`i` its
/// index among the plan's modes, `k < nc` or `k < nr`).
#[derive(Debug, Clone, Copy)]
pub(super) struct Group {
    pub(super) mode: usize,
    nc: usize,
    nr: usize,
    pub(super) constant: f64,
    /// Whether the mode has any force on the span (else its events there are no work).
    moves: bool,
}

/// The packed term list of one span for a set of modes, slot by slot: slot `k` holds the
/// `k`-th term of every mode, so that a step is one pass over contiguous lists across the
/// modes (vectorised; a mode with fewer terms has zero padding). With each term's value where
/// an axle enters (`xi = 0`) and leaves (`xi = 1`). Modes whose polynomial part is not a
/// constant (`generic`: near-degenerate bases, rare) add it per axle.
#[derive(Debug, Clone)]
pub(super) struct SpanLayout {
    /// One per plan mode, in the plan's order.
    pub(super) groups: Vec<Group>,
    /// Number of modes (`groups.len()`): the stride between slots.
    na: usize,
    /// Complex and real slots.
    slots_c: usize,
    slots_r: usize,
    /// Per slot: the plan modes `lo..hi` that may have a term in it (outside, padding only;
    /// the modes are in frequency order, and the real terms belong to the low ones).
    complex_range: Vec<(usize, usize)>,
    real_range: Vec<(usize, usize)>,
    /// The plan modes `lo..hi` that may have any force on the span (the others: no work).
    moving: (usize, usize),
    complex: Vec<ExpTerm>,
    real: Vec<ExpTerm>,
    complex_ends: Vec<[C64; 2]>,
    real_ends: Vec<[f64; 2]>,
    /// Per group: the constant of its polynomial part.
    constant: Vec<f64>,
    pub(super) generic: Vec<usize>,
    /// The group (plan index) of each generic mode.
    generic_group: Vec<usize>,
}

/// A term of nothing: the padding of the slots.
const NO_TERM: ExpTerm = ExpTerm {
    a: C64::new(0.0, 0.0),
    z: C64::new(0.0, 0.0),
    xi_ref: 0.0,
};

/// The modes a march carries and their layouts on every span (independent of the speed).
#[derive(Debug, Clone)]
pub(super) struct Plan {
    /// The modes, in the order of the output rows.
    pub(super) active: Vec<usize>,
    pub(super) layouts: Vec<SpanLayout>,
    /// Per plan mode: `omega^2` and `2 zeta omega` (Eq. 32).
    omega2: Vec<f64>,
    damp: Vec<f64>,
    /// The modes with polynomial terms on some span (generic), sorted.
    generic: Vec<usize>,
}

impl Plan {
    /// The plan of the modes `active` of `sys`, reordered by the spans they move (stable:
    /// frequency order within): first span, last span, then how many. Each span's slots then
    /// cover one contiguous range of modes where the others leave it at rest (on a
    /// three-span bridge: side-span modes, modes of all spans, main-span modes).
    pub(super) fn new(sys: &ModalSystem, mut active: Vec<usize>) -> Plan {
        let n = sys.n();
        let na = active.len();
        let spans = sys.span_length.len();
        let moves = |s: usize, m: usize| {
            let (b0, b1) = sys.block[s * n + m];
            b1 > b0 || sys.poly_const[s * n + m] != Some(0.0)
        };
        active.sort_by_key(|&m| {
            let on: Vec<usize> = (0..spans).filter(|&s| moves(s, m)).collect();
            match (on.first(), on.last()) {
                (Some(&lo), Some(&hi)) => (lo, hi, on.len()),
                _ => (spans, spans, 0),
            }
        });
        let layouts: Vec<SpanLayout> = (0..sys.span_length.len())
            .map(|s| {
                let split: Vec<(Vec<ExpTerm>, Vec<ExpTerm>)> = active
                    .iter()
                    .map(|&m| {
                        let (b0, b1) = sys.block[s * n + m];
                        sys.term[b0..b1]
                            .iter()
                            .partition(|e| !(e.z.im == 0.0 && e.a.im == 0.0))
                    })
                    .collect();
                let slots_c = split.iter().map(|t| t.0.len()).max().unwrap_or(0);
                let slots_r = split.iter().map(|t| t.1.len()).max().unwrap_or(0);
                let mut lay = SpanLayout {
                    groups: Vec::with_capacity(na),
                    na,
                    slots_c,
                    slots_r,
                    complex_range: (0..slots_c)
                        .map(|k| occupied_range(&split, k, true))
                        .collect(),
                    real_range: (0..slots_r)
                        .map(|k| occupied_range(&split, k, false))
                        .collect(),
                    moving: {
                        let lo = active.iter().position(|&m| moves(s, m)).unwrap_or(0);
                        let hi = active
                            .iter()
                            .rposition(|&m| moves(s, m))
                            .map_or(0, |i| i + 1);
                        (lo, hi.max(lo))
                    },
                    complex: vec![NO_TERM; slots_c * na],
                    real: vec![NO_TERM; slots_r * na],
                    complex_ends: vec![[C64::new(0.0, 0.0); 2]; slots_c * na],
                    real_ends: vec![[0.0; 2]; slots_r * na],
                    constant: vec![0.0; na],
                    generic: Vec::new(),
                    generic_group: Vec::new(),
                };
                for (i, (&m, (complex, real))) in active.iter().zip(split).enumerate() {
                    for (k, e) in complex.iter().enumerate() {
                        lay.complex[k * na + i] = *e;
                        lay.complex_ends[k * na + i] = [e.amplitude(0.0), e.amplitude(1.0)];
                    }
                    for (k, e) in real.iter().enumerate() {
                        lay.real[k * na + i] = *e;
                        lay.real_ends[k * na + i] = [e.amplitude(0.0).re, e.amplitude(1.0).re];
                    }
                    let constant = match sys.poly_const[s * n + m] {
                        Some(c) => c,
                        None => {
                            lay.generic.push(m);
                            lay.generic_group.push(i);
                            0.0
                        }
                    };
                    lay.constant[i] = constant;
                    lay.groups.push(Group {
                        mode: m,
                        nc: complex.len(),
                        nr: real.len(),
                        constant,
                        moves: moves(s, m),
                    });
                }
                lay
            })
            .collect();
        let omega2 = active
            .iter()
            .map(|&m| sys.omega[m] * sys.omega[m])
            .collect();
        let damp = active
            .iter()
            .map(|&m| 2.0 * sys.zeta[m] * sys.omega[m])
            .collect();
        let mut generic: Vec<usize> = layouts
            .iter()
            .flat_map(|l| l.generic.iter().copied())
            .collect();
        generic.sort_unstable();
        generic.dedup();
        Plan {
            active,
            layouts,
            omega2,
            damp,
            generic,
        }
    }
}

/// The first and one past the last mode with a `k`-th complex (or real) term.
fn occupied_range(
    split: &[(Vec<ExpTerm>, Vec<ExpTerm>)],
    k: usize,
    complex: bool,
) -> (usize, usize) {
    let has = |t: &(Vec<ExpTerm>, Vec<ExpTerm>)| {
        if complex {
            t.0.len() > k
        } else {
            t.1.len() > k
        }
    };
    let lo = split.iter().position(has).unwrap_or(0);
    let hi = split.iter().rposition(has).map_or(0, |i| i + 1);
    (lo, hi.max(lo))
}

impl SpanLayout {
    /// Whether any of the plan modes `c0..c0 + n` has a force on the span.
    #[inline]
    fn moves_any(&self, c0: usize, n: usize) -> bool {
        self.moving.0 < c0 + n && c0 < self.moving.1
    }

    /// The indices of group `i`'s complex terms.
    #[inline]
    fn complex_of(&self, i: usize) -> impl Iterator<Item = usize> + use<> {
        let (na, nc) = (self.na, self.groups[i].nc);
        (0..nc).map(move |k| k * na + i)
    }

    /// The indices of group `i`'s real terms.
    #[inline]
    fn real_of(&self, i: usize) -> impl Iterator<Item = usize> + use<> {
        let (na, nr) = (self.na, self.groups[i].nr);
        (0..nr).map(move |k| k * na + i)
    }
}

/// An axle entering span `boundary` (its left end) and leaving span `boundary - 1` at time `t`
/// (`boundary` 0: the bridge's left end; the number of spans: its right end).
#[derive(Debug, Clone, Copy)]
struct Event {
    t: f64,
    axle: usize,
    boundary: usize,
}

/// The axles on one span and the aggregates of their terms.
#[derive(Debug, Clone)]
struct Occupancy {
    /// The complex aggregates, real and imaginary parts apart (the layout's slots).
    cre: Vec<f64>,
    cim: Vec<f64>,
    real: Vec<f64>,
    /// `sum_a P_a` of the axles on the span (the constant terms' aggregate).
    weight: f64,
    /// The axles on the span are `first..last` (axles sorted by delay keep their order).
    first: usize,
    last: usize,
    /// Per generic mode of the span: `Q(x) = sum_a P_a p(x - d_a)`, the polynomial parts of
    /// the axles on the span as one polynomial of the front axle's `xi` (`d_a` its distance
    /// behind the front axle, in span lengths; constant between events).
    poly: Vec<[f64; POLY_MAX]>,
    /// Per generic mode: its step increments as polynomials of the front axle's `xi` for one
    /// set of kernels ([`step_polynomials`]).
    poly_steps: Vec<PolySteps>,
}

/// The zero-state increments `(dq, dv)` of a step under a span's polynomial forces, as
/// polynomials of the front axle's `xi` at the step's start, for the kernels `kernels`.
#[derive(Debug, Clone, Copy, Default)]
struct PolySteps {
    kernels: u64,
    q: [f64; POLY_MAX],
    v: [f64; POLY_MAX],
}

/// `1 / (n + 1)`, for the Taylor coefficients of [`Course::force_series`] (a multiplication
/// per term instead of a division).
const RECIPROCALS: [f64; 64] = {
    let mut r = [0.0; 64];
    let mut n = 0;
    while n < 64 {
        r[n] = 1.0 / (n + 1) as f64;
        n += 1;
    }
    r
};

/// Step kernels are numbered (from 1) so that what is derived from them can be cached.
static KERNELS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

/// With `Q(x)` the span's polynomial force (`q`, ascending) of the front axle's `xi = x0 + u`
/// over a step, `u` advancing at rate `r` per unit time, and `P_j` the zero-state factors of
/// `u^j` (`pq`, `pv`): the increment `sum_j d_j(x0) r^j P_j` with `d_j(x0) = sum_i C(i, j)
/// Q_i x0^(i - j)` (Taylor coefficients at `x0`) as the polynomial
/// `sum_l x0^l sum_j C(j + l, j) r^j P_j Q_(j + l)`: one Horner evaluation per step.
fn step_polynomials(q: &[f64], r: f64, pq: &[f64], pv: &[f64], out: &mut PolySteps) {
    let len = q.len();
    out.q = [0.0; POLY_MAX];
    out.v = [0.0; POLY_MAX];
    for l in 0..len {
        let (mut sq, mut sv, mut rj, mut binom) = (0.0, 0.0, 1.0, 1.0);
        for j in 0..len - l {
            let t = binom * rj * q[j + l];
            sq += t * pq[j];
            sv += t * pv[j];
            rj *= r;
            // C(j + 1 + l, j + 1) from C(j + l, j).
            binom *= (j + l + 1) as f64 / (j + 1) as f64;
        }
        out.q[l] = sq;
        out.v[l] = sv;
    }
}

impl Occupancy {
    /// Complex aggregate `i`.
    #[inline]
    fn complex(&self, i: usize) -> C64 {
        C64::new(self.cre[i], self.cim[i])
    }

    /// Adds `z` to complex aggregate `i`.
    #[inline]
    fn add_complex(&mut self, i: usize, z: C64) {
        self.cre[i] += z.re;
        self.cim[i] += z.im;
    }

    /// No axle, no aggregate (and no rounding residue).
    fn clear(&mut self) {
        self.cre.iter_mut().for_each(|a| *a = 0.0);
        self.cim.iter_mut().for_each(|a| *a = 0.0);
        self.real.iter_mut().for_each(|a| *a = 0.0);
        self.weight = 0.0;
    }
}

/// The state of a march at one time: the modal state of every mode and the aggregates.
#[derive(Debug, Clone)]
pub(super) struct MarchState {
    /// The time.
    pub(super) t: f64,
    /// `(q, q')` per mode (all modes of the system; only the plan's are marched).
    pub(super) st: Vec<[f64; 2]>,
    spans: Vec<Occupancy>,
    next_event: usize,
}

/// The kernels of one span's layout for one step length, slot by slot as the layout's terms
/// (real and imaginary parts apart, for the vectorised pass).
#[derive(Debug, Clone, Default)]
struct SpanKernels {
    /// Complex terms: zero-state factors of `q` and `q'`, and the factor `exp(z r h)` that
    /// advances the aggregate.
    kq_re: Vec<f64>,
    kq_im: Vec<f64>,
    kv_re: Vec<f64>,
    kv_im: Vec<f64>,
    mult_re: Vec<f64>,
    mult_im: Vec<f64>,
    /// Real terms: the same.
    rkq: Vec<f64>,
    rkv: Vec<f64>,
    rmult: Vec<f64>,
    /// Per group: the zero-state increments of its constant under a unit force.
    cq: Vec<f64>,
    cv: Vec<f64>,
}

/// Everything a step of one length needs, computed once per length and speed.
#[derive(Debug, Clone)]
pub(super) struct StepKernels {
    /// Its number ([`KERNELS`]).
    id: u64,
    dynamic: bool,
    /// Whether the events of its steps share their pieces ([`EventCache`]): the kernels of
    /// a grid whose steps start where the train's events recur at the same offsets.
    shared_events: bool,
    /// Per mode: free transition `[[a, b], [c, d]]`.
    free: Vec<[f64; 4]>,
    /// Per mode: `exp(p1 h)`.
    ep: Vec<C64>,
    span: Vec<SpanKernels>,
    /// `[mode * poly_len + k]`: zero-state factors of `u^k` (generic modes).
    poly_q: Vec<f64>,
    poly_v: Vec<f64>,
}

/// The course of one load over the bridge at one speed: its axles, their events and the rates
/// of every term.
pub(super) struct Course<'a> {
    sys: &'a ModalSystem,
    plan: &'a Plan,
    v: f64,
    /// `(delay, force)` per axle, sorted by delay.
    axles: Vec<(f64, f64)>,
    events: Vec<Event>,
    /// Per span: `z v / L` of its complex and real terms (the time rates).
    complex_rate: Vec<Vec<C64>>,
    real_rate: Vec<Vec<f64>>,
    /// The complex rates' real and imaginary parts apart (the vectorised pass).
    rate_re: Vec<Vec<f64>>,
    rate_im: Vec<Vec<f64>>,
    /// Whether the CPU runs the pass with 256-bit vectors (AVX2).
    avx2: bool,
    /// Per span and term: the gaps between the rate and the poles of its mode.
    complex_gap: Vec<Vec<[Gap; 2]>>,
    real_gap: Vec<Vec<Gap>>,
    /// Per mode: the gap of a constant force (`0 - p1`).
    const_gap: Vec<Gap>,
    /// Per span and real term: for a growing term (`z > 0`), the factors
    /// `exp(-z (o_(a+1) - o_a) / L)` between consecutive axles (else empty). Such a term's
    /// aggregate is dominated by the front axle, so it is not updated by subtraction when that
    /// axle leaves (the rounding residue would then grow with the term) but summed anew, from
    /// the new front axle backwards (Horner: bounded terms only).
    growing: Vec<Vec<Vec<f64>>>,
    /// The event pieces met so far (of kernels that share them).
    cache: RefCell<EventCache>,
    /// The piece of an event of kernels that do not share them.
    scratch: RefCell<EventPiece>,
}

/// The kinks of some curves of a course ([`Course::kinks`]): the events' times, sorted, and
/// per curve the jump of its slope at each.
pub(super) struct Kinks {
    times: Vec<f64>,
    jumps: Vec<Vec<f64>>,
}

impl Kinks {
    /// The kinks the step from `a` to `b` meets, as the march does: from its start on,
    /// before its end.
    pub(super) fn in_step(&self, a: f64, b: f64) -> std::ops::Range<usize> {
        self.times.partition_point(|&k| k < a)..self.times.partition_point(|&k| k < b)
    }

    /// The times and curve `p`'s jumps of the kinks `r`.
    pub(super) fn of(&self, p: usize, r: std::ops::Range<usize>) -> (&[f64], &[f64]) {
        (&self.times[r.clone()], &self.jumps[p][r])
    }
}

/// Which side of an event: an axle leaving a span or entering it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Side {
    Leave,
    Enter,
}

/// What one axle of unit force adds at an event on one span, exactly (the closed form of its
/// own piece of the step): per term slot, the change of the span's aggregate; per group (plan
/// mode), the modal state's increment at the step's end `[dq, dv]` and, entering, the modal
/// force and its rate there `[.., f, f1]`. Linear in the force, and a function of the offset of
/// the event in its step alone: axles a whole number of steps apart share it.
#[derive(Debug, Default)]
struct EventPiece {
    sigma: f64,
    complex: Vec<C64>,
    real: Vec<f64>,
    state: Vec<[f64; 4]>,
}

/// Event pieces by side, span and offset, for one set of kernels. On a grid whose step divides
/// the train's axle pitch (see `grid`), the events of the axles of every coach fall at the same
/// few offsets, and each piece is computed once per crossing instead of once per axle: the
/// transcendentals of an event (an exponential per mode and per term) are its whole cost.
/// Offsets that agree within [`EventCache::tolerance`] (16 ulps of the crossing's duration:
/// the event times themselves are rounded to a few ulps) are the same offset.
#[derive(Debug)]
struct EventCache {
    tolerance: f64,
    /// The kernels whose pieces these are (another set starts the cache afresh).
    kernels: u64,
    /// Per `(side, span)`: the pieces in increasing offset.
    pieces: HashMap<(Side, usize), Vec<Rc<EventPiece>>>,
    count: usize,
}

/// At most this many pieces are kept per course (a bound on its memory: a train with no
/// repeated spacing has one piece per event).
const MAX_PIECES: usize = 4096;

impl EventCache {
    fn new(t_end: f64) -> EventCache {
        EventCache {
            tolerance: 16.0 * f64::EPSILON * t_end.max(f64::MIN_POSITIVE),
            kernels: 0,
            pieces: HashMap::new(),
            count: 0,
        }
    }

    /// A piece at an offset within the tolerance of `sigma` (the nearest).
    fn find(&self, id: u64, side: Side, s: usize, sigma: f64) -> Option<Rc<EventPiece>> {
        if id != self.kernels {
            return None;
        }
        let list = self.pieces.get(&(side, s))?;
        let i = list.partition_point(|p| p.sigma < sigma);
        [i.checked_sub(1), Some(i)]
            .into_iter()
            .flatten()
            .filter_map(|j| list.get(j))
            .filter(|p| (p.sigma - sigma).abs() <= self.tolerance)
            .min_by(|a, b| (a.sigma - sigma).abs().total_cmp(&(b.sigma - sigma).abs()))
            .cloned()
    }

    fn insert(&mut self, id: u64, side: Side, s: usize, piece: Rc<EventPiece>) {
        if id != self.kernels {
            self.pieces.clear();
            self.count = 0;
            self.kernels = id;
        }
        if self.count < MAX_PIECES {
            let list = self.pieces.entry((side, s)).or_default();
            let i = list.partition_point(|p| p.sigma < piece.sigma);
            list.insert(i, piece);
            self.count += 1;
        }
    }
}

impl StepKernels {
    /// These kernels, their events' pieces shared (kernels of a grid aligned to the axles).
    pub(super) fn sharing_events(mut self) -> StepKernels {
        self.shared_events = true;
        self
    }
}

impl<'a> Course<'a> {
    /// The course of the axles `(offset, force)` at speed `v`.
    pub(super) fn new(sys: &'a ModalSystem, plan: &'a Plan, v: f64, axles: &[(f64, f64)]) -> Self {
        let mut ax: Vec<(f64, f64)> = axles.iter().map(|&(o, f)| (o / v, f)).collect();
        ax.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ns = sys.span_length.len();
        let mut events = Vec::with_capacity(ax.len() * (ns + 1));
        // The track beyond the bridge (a uniform load's edges) is never left.
        let last = if sys.beyond { ns - 1 } else { ns };
        for (a, &(delay, _)) in ax.iter().enumerate() {
            for b in 0..=last {
                let x = if b == ns {
                    sys.total
                } else {
                    sys.span_start[b]
                };
                events.push(Event {
                    t: delay + x / v,
                    axle: a,
                    boundary: b,
                });
            }
        }
        events.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.axle.cmp(&b.axle)));
        let t_end = events.last().map_or(0.0, |e| e.t);
        let complex_rate: Vec<Vec<C64>> = plan
            .layouts
            .iter()
            .enumerate()
            .map(|(s, l)| {
                let r = v / sys.span_length[s];
                l.complex.iter().map(|e| e.z * r).collect()
            })
            .collect();
        let real_rate = plan
            .layouts
            .iter()
            .enumerate()
            .map(|(s, l)| {
                let r = v / sys.span_length[s];
                l.real.iter().map(|e| e.z.re * r).collect()
            })
            .collect();
        // Per term slot `i`: its mode's pole (padding included: never used).
        let pole = |l: &SpanLayout, i: usize| sys.p1[l.groups[i % l.na.max(1)].mode];
        let complex_gap = plan
            .layouts
            .iter()
            .zip(&complex_rate)
            .map(|(l, r): (&SpanLayout, &Vec<C64>)| {
                (0..r.len())
                    .map(|i| {
                        let p = pole(l, i);
                        [Gap::new(r[i], p), Gap::new(r[i], p.conj())]
                    })
                    .collect()
            })
            .collect();
        let real_gap = plan
            .layouts
            .iter()
            .zip(&real_rate)
            .map(|(l, r): (&SpanLayout, &Vec<f64>)| {
                (0..r.len())
                    .map(|i| Gap::new(C64::new(r[i], 0.0), pole(l, i)))
                    .collect()
            })
            .collect();
        let rate_re = complex_rate
            .iter()
            .map(|r: &Vec<C64>| r.iter().map(|z| z.re).collect())
            .collect();
        let rate_im = complex_rate
            .iter()
            .map(|r: &Vec<C64>| r.iter().map(|z| z.im).collect())
            .collect();
        let const_gap = sys
            .p1
            .iter()
            .map(|&p| Gap::new(C64::new(0.0, 0.0), p))
            .collect();
        let growing = plan
            .layouts
            .iter()
            .enumerate()
            .map(|(s, l)| {
                let per_offset = v / sys.span_length[s];
                l.real
                    .iter()
                    .map(|e| {
                        if e.z.re > 0.0 {
                            ax.windows(2)
                                .map(|w| (-e.z.re * per_offset * (w[1].0 - w[0].0)).exp())
                                .collect()
                        } else {
                            Vec::new()
                        }
                    })
                    .collect()
            })
            .collect();
        Course {
            sys,
            plan,
            v,
            axles: ax,
            events,
            complex_rate,
            real_rate,
            rate_re,
            rate_im,
            avx2: simd_avx2(),
            complex_gap,
            real_gap,
            const_gap,
            growing,
            cache: RefCell::new(EventCache::new(t_end)),
            scratch: RefCell::new(EventPiece::default()),
        }
    }

    /// The bridge at rest at `t = 0`, no axle on it yet.
    pub(super) fn start(&self) -> MarchState {
        MarchState {
            t: 0.0,
            st: vec![[0.0; 2]; self.sys.n()],
            spans: self
                .plan
                .layouts
                .iter()
                .map(|l| Occupancy {
                    cre: vec![0.0; l.complex.len()],
                    cim: vec![0.0; l.complex.len()],
                    real: vec![0.0; l.real.len()],
                    weight: 0.0,
                    first: 0,
                    last: 0,
                    poly: vec![[0.0; POLY_MAX]; l.generic.len()],
                    poly_steps: vec![PolySteps::default(); l.generic.len()],
                })
                .collect(),
            next_event: 0,
        }
    }

    /// The kernels of a step of length `h` (`dynamic`: with the zero-state kernels; otherwise
    /// only the factors that advance the aggregates, for the modal forces alone). With
    /// `only_occupied`, only the spans occupied in `state` get kernels (a step inside a step).
    pub(super) fn kernels(&self, h: f64, dynamic: bool, only: Option<&MarchState>) -> StepKernels {
        let sys = self.sys;
        let n = sys.n();
        let mut ep = vec![C64::new(0.0, 0.0); n];
        let mut free = vec![[0.0; 4]; n];
        if dynamic {
            for &m in &self.plan.active {
                (free[m], ep[m]) = free_transition(sys.omega[m], sys.zeta[m], sys.wd[m], h);
            }
        }
        let mut k = StepKernels {
            id: KERNELS.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            dynamic,
            shared_events: false,
            free,
            ep,
            span: Vec::with_capacity(self.plan.layouts.len()),
            poly_q: Vec::new(),
            poly_v: Vec::new(),
        };
        let ep = &k.ep;
        if dynamic && !self.plan.generic.is_empty() {
            k.poly_q = vec![0.0; n * sys.poly_len];
            k.poly_v = vec![0.0; n * sys.poly_len];
            for &m in &self.plan.generic {
                let (p1, wd) = (sys.p1[m], sys.wd[m]);
                let len = sys.mode_poly_len[m];
                let ph = poly_kernel::<POLY_MAX>(p1, h, len);
                for (j, ph) in ph[..len].iter().enumerate() {
                    k.poly_q[m * sys.poly_len + j] = ph.im / wd;
                    k.poly_v[m * sys.poly_len + j] = (p1 * ph).im / wd;
                }
            }
        }
        let mut spans = Vec::with_capacity(self.plan.layouts.len());
        for (s, lay) in self.plan.layouts.iter().enumerate() {
            if only.is_some_and(|st| st.spans[s].first == st.spans[s].last) {
                spans.push(SpanKernels::default());
                continue;
            }
            let (nc, nr, na) = (lay.complex.len(), lay.real.len(), lay.na);
            let zero = |n: usize| if dynamic { vec![0.0; n] } else { Vec::new() };
            let mut sk = SpanKernels {
                kq_re: zero(nc),
                kq_im: zero(nc),
                kv_re: zero(nc),
                kv_im: zero(nc),
                mult_re: vec![0.0; nc],
                mult_im: vec![0.0; nc],
                rkq: zero(nr),
                rkv: zero(nr),
                rmult: vec![0.0; nr],
                cq: zero(na),
                cv: zero(na),
            };
            for (gi, g) in lay.groups.iter().enumerate() {
                let m = g.mode;
                let poles = sys.poles(m);
                for i in lay.complex_of(gi) {
                    let mult = (self.complex_rate[s][i] * h).exp();
                    sk.mult_re[i] = mult.re;
                    sk.mult_im[i] = mult.im;
                    if dynamic {
                        let (kq, kv) =
                            poles.complex_kernel_gaps(self.complex_gap[s][i], h, mult, ep[m]);
                        sk.kq_re[i] = kq.re;
                        sk.kq_im[i] = kq.im;
                        sk.kv_re[i] = kv.re;
                        sk.kv_im[i] = kv.im;
                    }
                }
                for i in lay.real_of(gi) {
                    let mult = (self.real_rate[s][i] * h).exp();
                    sk.rmult[i] = mult;
                    if dynamic {
                        let (kq, kv) = poles.real_kernel_gap(self.real_gap[s][i], h, mult, ep[m]);
                        sk.rkq[i] = kq;
                        sk.rkv[i] = kv;
                    }
                }
                if dynamic && g.constant != 0.0 {
                    let (q, v) = poles.real_kernel_gap(self.const_gap[m], h, 1.0, ep[m]);
                    sk.cq[gi] = g.constant * q;
                    sk.cv[gi] = g.constant * v;
                }
            }
            spans.push(sk);
        }
        k.span = spans;
        k
    }

    /// `xi` of axle `a` on span `s` at time `t` (clamped to the span).
    #[inline]
    fn xi(&self, a: usize, s: usize, t: f64) -> f64 {
        let x = self.v * (t - self.axles[a].0) - self.sys.span_start[s];
        (x / self.sys.span_length[s]).clamp(0.0, 1.0)
    }

    /// Advances `state` by one step of the kernels' length, to `t1` (the samples' own times
    /// are kept exact). With `forces`, also the modal forces `F_m`, `F_m'` at `t1` (`F_m''` is
    /// left 0) of the plan's modes.
    pub(super) fn step(
        &self,
        k: &StepKernels,
        state: &mut MarchState,
        t1: f64,
        mut forces: Option<&mut [[f64; 3]]>,
    ) {
        let sys = self.sys;
        let t = state.t;
        let e0 = state.next_event;
        let mut e1 = e0;
        while e1 < self.events.len() && self.events[e1].t < t1 {
            e1 += 1;
        }
        if k.dynamic {
            for &m in &self.plan.active {
                let f = k.free[m];
                let [q, qd] = state.st[m];
                state.st[m] = [f[0] * q + f[1] * qd, f[2] * q + f[3] * qd];
            }
        }
        if let Some(f) = forces.as_deref_mut() {
            for &m in &self.plan.active {
                f[m] = [0.0; 3];
            }
        }
        // Axles leaving a span within the step: out of its aggregate at `t`, their own piece
        // up to the event added exactly.
        for ev in &self.events[e0..e1] {
            if ev.boundary > 0 {
                self.leave(k, state, ev.boundary - 1, ev.axle, t, ev.t);
            }
        }
        // The aggregates of the axles that stay.
        for (s, occ) in state.spans.iter_mut().enumerate() {
            if occ.first == occ.last {
                continue;
            }
            let (lay, sk) = (&self.plan.layouts[s], &k.span[s]);
            if !k.dynamic {
                advance_aggregates(sk, occ);
                continue;
            }
            let pass = SpanPass {
                lay,
                sk,
                rate_re: &self.rate_re[s],
                rate_im: &self.rate_im[s],
                real_rate: &self.real_rate[s],
            };
            pass.step(self.avx2, occ, &mut state.st, forces.as_deref_mut());
            // Polynomial parts of the generic modes: one polynomial per mode and span.
            for (gi, &m) in lay.generic.iter().enumerate() {
                let (dq, dv) = self.poly_step(k, occ, s, gi, t);
                state.st[m][0] += dq;
                state.st[m][1] += dv;
            }
        }
        // Axles entering a span within the step: their piece from the event, then into the
        // span's aggregate at `t1`.
        for ev in &self.events[e0..e1] {
            if ev.boundary < sys.span_length.len() {
                self.enter(
                    k,
                    state,
                    ev.boundary,
                    ev.axle,
                    ev.t,
                    t1,
                    forces.as_deref_mut(),
                );
            }
        }
        state.next_event = e1;
        state.t = t1;
        if let Some(fo) = forces {
            self.poly_forces(state, fo);
        }
    }

    /// `xi` of the front axle of a non-empty span at `t` (not clamped).
    #[inline]
    fn front_xi(&self, occ: &Occupancy, s: usize, t: f64) -> f64 {
        (self.v * (t - self.axles[occ.first].0) - self.sys.span_start[s]) / self.sys.span_length[s]
    }

    /// The zero-state increments over a step from `t` of generic mode `gi` of span `s` under
    /// the polynomial parts of the axles on the span.
    fn poly_step(
        &self,
        k: &StepKernels,
        occ: &mut Occupancy,
        s: usize,
        gi: usize,
        t: f64,
    ) -> (f64, f64) {
        let sys = self.sys;
        let m = self.plan.layouts[s].generic[gi];
        let len = sys.force[m][s].poly.len();
        let xi0 = self.front_xi(occ, s, t);
        let cache = &mut occ.poly_steps[gi];
        if cache.kernels != k.id {
            let base = m * sys.poly_len;
            let r = self.v / sys.span_length[s];
            let (pq, pv) = (&k.poly_q[base..base + len], &k.poly_v[base..base + len]);
            step_polynomials(&occ.poly[gi][..len], r, pq, pv, cache);
            cache.kernels = k.id;
        }
        let (mut dq, mut dv) = (0.0, 0.0);
        for l in (0..len).rev() {
            dq = dq * xi0 + cache.q[l];
            dv = dv * xi0 + cache.v[l];
        }
        (dq, dv)
    }

    /// The polynomial part of generic mode `gi`'s force on span `s` at `t`, and its rate.
    fn poly_force(&self, occ: &Occupancy, s: usize, gi: usize, t: f64) -> (f64, f64) {
        let sys = self.sys;
        let m = self.plan.layouts[s].generic[gi];
        let r = self.v / sys.span_length[s];
        let xi = self.front_xi(occ, s, t);
        let len = sys.force[m][s].poly.len();
        let (p, p1, _) = poly3(&occ.poly[gi][..len], xi);
        (p, p1 * r)
    }

    /// Adds the generic modes' polynomial parts of the modal forces (and their first two
    /// derivatives) at the state's time.
    fn poly_forces(&self, state: &MarchState, fo: &mut [[f64; 3]]) {
        let sys = self.sys;
        for (s, occ) in state.spans.iter().enumerate() {
            let lay = &self.plan.layouts[s];
            if lay.generic.is_empty() || occ.first == occ.last {
                continue;
            }
            let r = self.v / sys.span_length[s];
            let xi = self.front_xi(occ, s, state.t);
            for (gi, &m) in lay.generic.iter().enumerate() {
                let len = sys.force[m][s].poly.len();
                let (p, p1, p2) = poly3(&occ.poly[gi][..len], xi);
                fo[m][0] += p;
                fo[m][1] += p1 * r;
                fo[m][2] += p2 * r * r;
            }
        }
    }

    /// The polynomial parts of the axles on span `s` after axle `a` entered (`entered`) or
    /// left it, each generic mode's sum kept as a polynomial in the front axle's `xi`: an
    /// entering axle adds its own, shifted back by its distance behind the front; when the
    /// front axle leaves, its own is taken out and the sum re-centred on the new front (one
    /// Taylor shift of the sum, whatever the number of axles).
    fn update_poly(&self, s: usize, occ: &mut Occupancy, a: usize, entered: bool) {
        let lay = &self.plan.layouts[s];
        for c in &mut occ.poly_steps {
            c.kernels = 0;
        }
        let empty = occ.first == occ.last;
        let front = self.axles[occ.first.min(self.axles.len() - 1)].0;
        let behind = |b: usize, of: f64| self.v * (self.axles[b].0 - of) / self.sys.span_length[s];
        let force = self.axles[a].1;
        for (gi, &m) in lay.generic.iter().enumerate() {
            let p = &self.sys.force[m][s].poly;
            let q = &mut occ.poly[gi];
            if empty {
                *q = [0.0; POLY_MAX];
                continue;
            }
            let mut d = [0.0; POLY_MAX];
            if entered {
                taylor_shift(p, -behind(a, front), &mut d);
                for (qj, dj) in q.iter_mut().zip(&d[..p.len()]) {
                    *qj += force * dj;
                }
            } else {
                // The leaving axle was the front: at `xi = 0` relative to itself.
                for (qj, pj) in q.iter_mut().zip(p) {
                    *qj -= force * pj;
                }
                taylor_shift(&q[..p.len()], behind(occ.first, self.axles[a].0), &mut d);
                q[..p.len()].copy_from_slice(&d[..p.len()]);
            }
        }
    }

    /// Axle `a` leaves span `s` at `te` within the step from `t` (its end `t + h`).
    fn leave(&self, k: &StepKernels, state: &mut MarchState, s: usize, a: usize, t: f64, te: f64) {
        let lay = &self.plan.layouts[s];
        let (xi, force) = (self.xi(a, s, t), self.axles[a].1);
        let sigma = (te - t).max(0.0);
        if k.dynamic {
            self.with_piece(k, Side::Leave, s, sigma, xi, |piece| {
                let occ = &mut state.spans[s];
                for (gi, g) in lay.groups.iter().enumerate() {
                    if !g.moves {
                        continue;
                    }
                    for i in lay.complex_of(gi) {
                        occ.add_complex(i, piece.complex[i] * force);
                    }
                    for i in lay.real_of(gi) {
                        if self.growing[s][i].is_empty() {
                            occ.real[i] += piece.real[i] * force;
                        }
                    }
                    let [dq, dv, _, _] = piece.state[gi];
                    let st = &mut state.st[g.mode];
                    st[0] += dq * force;
                    st[1] += dv * force;
                }
            });
        } else {
            let occ = &mut state.spans[s];
            for gi in 0..lay.groups.len() {
                for i in lay.complex_of(gi) {
                    occ.add_complex(i, -(lay.complex[i].amplitude(xi) * force));
                }
                for i in lay.real_of(gi) {
                    if self.growing[s][i].is_empty() {
                        occ.real[i] -= lay.real[i].amplitude(xi).re * force;
                    }
                }
            }
        }
        let occ = &mut state.spans[s];
        occ.first += 1;
        occ.weight -= force;
        if !lay.generic.is_empty() {
            self.update_poly(s, occ, a, false);
        }
        if occ.first >= occ.last {
            // No rounding residue in an empty span.
            occ.clear();
        } else {
            // The growing terms of the axles that stay, summed anew at `t`.
            let front = self.xi(occ.first, s, t);
            for (i, factors) in self.growing[s].iter().enumerate() {
                if factors.is_empty() {
                    continue;
                }
                let mut sum = self.axles[occ.last - 1].1;
                for b in (occ.first..occ.last - 1).rev() {
                    sum = self.axles[b].1 + factors[b] * sum;
                }
                occ.real[i] = lay.real[i].amplitude(front).re * sum;
            }
        }
    }

    /// Axle `a` enters span `s` at `te` within the step ending at `t1`.
    #[allow(clippy::too_many_arguments)]
    fn enter(
        &self,
        k: &StepKernels,
        state: &mut MarchState,
        s: usize,
        a: usize,
        te: f64,
        t1: f64,
        mut forces: Option<&mut [[f64; 3]]>,
    ) {
        let lay = &self.plan.layouts[s];
        let force = self.axles[a].1;
        let delta = (t1 - te).max(0.0);
        let occ = &mut state.spans[s];
        occ.last += 1;
        occ.weight += force;
        if k.dynamic {
            self.with_piece(k, Side::Enter, s, delta, 0.0, |piece| {
                for (gi, g) in lay.groups.iter().enumerate() {
                    if !g.moves {
                        continue;
                    }
                    for i in lay.complex_of(gi) {
                        occ.add_complex(i, piece.complex[i] * force);
                    }
                    for i in lay.real_of(gi) {
                        occ.real[i] += piece.real[i] * force;
                    }
                    let [dq, dv, f, f1] = piece.state[gi];
                    let st = &mut state.st[g.mode];
                    st[0] += dq * force;
                    st[1] += dv * force;
                    if let Some(fo) = forces.as_deref_mut() {
                        fo[g.mode][0] += f * force;
                        fo[g.mode][1] += f1 * force;
                    }
                }
            });
        } else {
            let (cr, rr) = (&self.complex_rate[s], &self.real_rate[s]);
            for (gi, g) in lay.groups.iter().enumerate() {
                if !g.moves {
                    continue;
                }
                let (mut f, mut f1) = (force * g.constant, 0.0);
                for i in lay.complex_of(gi) {
                    let now = lay.complex_ends[i][0] * force * (cr[i] * delta).exp();
                    occ.add_complex(i, now);
                    f += now.re;
                    f1 += re_mul(now, cr[i]);
                }
                for i in lay.real_of(gi) {
                    let now = lay.real_ends[i][0] * force * (rr[i] * delta).exp();
                    occ.real[i] += now;
                    f += now;
                    f1 += now * rr[i];
                }
                if let Some(fo) = forces.as_deref_mut() {
                    fo[g.mode][0] += f;
                    fo[g.mode][1] += f1;
                }
            }
        }
        if !lay.generic.is_empty() {
            self.update_poly(s, &mut state.spans[s], a, true);
        }
    }

    /// `apply` given the exact piece of a unit axle's event on span `s` at offset `sigma` in
    /// a step of the kernels `k` (see [`EventPiece`]): from the cache when the kernels share
    /// their events and an event at the same offset (within [`EventCache::tolerance`]) was
    /// met before, else computed (into a scratch piece when not shared).
    #[allow(clippy::too_many_arguments)]
    fn with_piece<R>(
        &self,
        k: &StepKernels,
        side: Side,
        s: usize,
        sigma: f64,
        xi: f64,
        apply: impl FnOnce(&EventPiece) -> R,
    ) -> R {
        if !k.shared_events {
            let mut scratch = self.scratch.borrow_mut();
            self.event_piece(k, side, s, sigma, xi, &mut scratch);
            return apply(&scratch);
        }
        let found = self.cache.borrow().find(k.id, side, s, sigma);
        let piece = found.unwrap_or_else(|| {
            let mut p = EventPiece::default();
            self.event_piece(k, side, s, sigma, xi, &mut p);
            let p = Rc::new(p);
            self.cache.borrow_mut().insert(k.id, side, s, p.clone());
            p
        });
        apply(&piece)
    }

    /// The piece of a unit axle leaving span `s` (`sigma` after the step's start, at `xi` on
    /// the span then) or entering it (`sigma` before the step's end), computed into `piece`.
    fn event_piece(
        &self,
        k: &StepKernels,
        side: Side,
        s: usize,
        sigma: f64,
        xi: f64,
        piece: &mut EventPiece,
    ) {
        let sys = self.sys;
        let lay = &self.plan.layouts[s];
        let (cr, rr) = (&self.complex_rate[s], &self.real_rate[s]);
        piece.sigma = sigma;
        piece.complex.clear();
        piece.complex.resize(lay.complex.len(), C64::new(0.0, 0.0));
        piece.real.clear();
        piece.real.resize(lay.real.len(), 0.0);
        piece.state.clear();
        piece.state.resize(lay.groups.len(), [0.0; 4]);
        for (gi, g) in lay.groups.iter().enumerate() {
            if !g.moves {
                continue;
            }
            let m = g.mode;
            let poles = sys.poles(m);
            let ep = poles.exp(sigma);
            let (mut dq, mut dv) = (0.0, 0.0);
            let (mut f, mut f1) = (g.constant, 0.0);
            for i in lay.complex_of(gi) {
                let es = (cr[i] * sigma).exp();
                let (kq, kv) = poles.complex_kernel_gaps(self.complex_gap[s][i], sigma, es, ep);
                let amp = match side {
                    // At the event the axle is at the span's end: its term there is known,
                    // and it was `exp(-s sigma)` times that at the step's start.
                    Side::Leave => {
                        let amp = lay.complex_ends[i][1] / es;
                        piece.complex[i] = -amp;
                        amp
                    }
                    Side::Enter => {
                        let amp = lay.complex_ends[i][0];
                        let now = amp * es;
                        piece.complex[i] = now;
                        f += now.re;
                        f1 += re_mul(now, cr[i]);
                        amp
                    }
                };
                dq += re_mul(amp, kq);
                dv += re_mul(amp, kv);
            }
            for i in lay.real_of(gi) {
                let es = (rr[i] * sigma).exp();
                let (kq, kv) = poles.real_kernel_gap(self.real_gap[s][i], sigma, es, ep);
                let amp = match side {
                    Side::Leave => {
                        let amp = lay.real[i].amplitude(xi).re;
                        piece.real[i] = -amp;
                        amp
                    }
                    Side::Enter => {
                        let amp = lay.real_ends[i][0];
                        piece.real[i] = amp * es;
                        f += amp * es;
                        f1 += amp * es * rr[i];
                        amp
                    }
                };
                dq += amp * kq;
                dv += amp * kv;
            }
            if g.constant != 0.0 {
                let (kq, kv) = poles.real_kernel_gap(self.const_gap[m], sigma, 1.0, ep);
                dq += g.constant * kq;
                dv += g.constant * kv;
            }
            if sys.poly_const[s * sys.n() + m].is_none() {
                let (pq, pv) = sys.poly_zero_state(m, s, self.v, xi, sigma);
                dq += pq;
                dv += pv;
            }
            piece.state[gi] = match side {
                // Free vibration from the event to the step's end: exp(p1 (h - sigma)).
                Side::Leave => {
                    let (q, v) = poles.free(k.ep[m] / ep, dq, dv);
                    [q, v, 0.0, 0.0]
                }
                Side::Enter => [dq, dv, f, f1],
            };
        }
    }

    /// The modal forces `F_m`, `F_m'`, `F_m''` of the plan's modes at the state's time (zero for
    /// the other modes).
    pub(super) fn forces(&self, state: &MarchState, out: &mut [[f64; 3]]) {
        for &m in &self.plan.active {
            out[m] = [0.0; 3];
        }
        for (s, occ) in state.spans.iter().enumerate() {
            if occ.first == occ.last {
                continue;
            }
            let lay = &self.plan.layouts[s];
            let (cr, rr) = (&self.complex_rate[s], &self.real_rate[s]);
            for (gi, g) in lay.groups.iter().enumerate() {
                let (mut f, mut f1, mut f2) = (g.constant * occ.weight, 0.0, 0.0);
                for k in lay.complex_of(gi) {
                    let a = occ.complex(k);
                    let a1 = a * cr[k];
                    f += a.re;
                    f1 += a1.re;
                    f2 += re_mul(a1, cr[k]);
                }
                for k in lay.real_of(gi) {
                    let a = occ.real[k];
                    f += a;
                    f1 += a * rr[k];
                    f2 += a * rr[k] * rr[k];
                }
                let o = &mut out[g.mode];
                o[0] += f;
                o[1] += f1;
                o[2] += f2;
            }
        }
        self.poly_forces(state, out);
    }

    /// The largest rate `|z|` of the terms with an aggregate on the occupied spans (the
    /// forces' fastest exponential until the next event).
    pub(super) fn largest_rate(&self, state: &MarchState) -> f64 {
        let mut rate = 0.0f64;
        for (s, occ) in state.spans.iter().enumerate() {
            if occ.first == occ.last {
                continue;
            }
            let lay = &self.plan.layouts[s];
            for gi in 0..lay.groups.len() {
                for k in lay.complex_of(gi) {
                    if occ.complex(k) != C64::new(0.0, 0.0) {
                        rate = rate.max(self.complex_rate[s][k].norm());
                    }
                }
                for k in lay.real_of(gi) {
                    if occ.real[k] != 0.0 {
                        rate = rate.max(self.real_rate[s][k].abs());
                    }
                }
            }
        }
        rate
    }

    /// The Taylor coefficients of every plan mode's force at the state's time,
    /// `out[m][n] = F_m^(n) / n!` for `n < len` (`out[m]` resized): until the next
    /// event each force is one sum of
    /// exponentials `Re[a exp(z t)]` (and constants), whose series converges like
    /// `(rate tau)^n / n!` ([`Course::largest_rate`]). `false` where the series does not hold
    /// until `state.t + reach`:
    /// an event before then (an axle entering or leaving a span changes the sum), or modes
    /// with polynomial parts per axle (generic modes, rare).
    pub(super) fn force_series(
        &self,
        state: &MarchState,
        reach: f64,
        len: usize,
        out: &mut [Vec<f64>],
    ) -> bool {
        let next = self
            .events
            .get(state.next_event)
            .map_or(f64::INFINITY, |e| e.t);
        if !self.plan.generic.is_empty() || next <= state.t + reach {
            return false;
        }
        for &m in &self.plan.active {
            out[m].clear();
            out[m].resize(len, 0.0);
        }
        for (s, occ) in state.spans.iter().enumerate() {
            if occ.first == occ.last {
                continue;
            }
            let lay = &self.plan.layouts[s];
            let (cr, rr) = (&self.complex_rate[s], &self.real_rate[s]);
            for (gi, g) in lay.groups.iter().enumerate() {
                let o = &mut out[g.mode];
                o[0] += g.constant * occ.weight;
                for k in lay.complex_of(gi) {
                    let mut a = occ.complex(k);
                    if a == C64::new(0.0, 0.0) {
                        continue;
                    }
                    for (c, inv) in o.iter_mut().zip(RECIPROCALS) {
                        *c += a.re;
                        a = a * cr[k] * inv;
                    }
                }
                for k in lay.real_of(gi) {
                    let mut a = occ.real[k];
                    if a == 0.0 {
                        continue;
                    }
                    for (c, inv) in o.iter_mut().zip(RECIPROCALS) {
                        *c += a;
                        a *= rr[k] * inv;
                    }
                }
            }
        }
        true
    }

    /// The plan's modes.
    pub(super) fn active(&self) -> &[usize] {
        &self.plan.active
    }

    /// The modal system.
    /// The kinks of the curves `sum_m w_m F_m^(k)` (a modal force's `k`-th rate weighted by
    /// `weights[p]`, one curve per entry, indexed by mode): at each axle event (an axle of force
    /// `P` crossing a span boundary) the modal forces' rates jump by `P v [dV_m/dx]`
    /// ([`ModalSystem::slope_jump`]), so the curve's slope jumps by `P v sum_m w_m [dV_m/dx]`.
    pub(super) fn kinks(&self, weights: &[&[f64]]) -> Kinks {
        let sys = self.sys;
        let active = &self.plan.active;
        let slope: Vec<Vec<f64>> = (0..=sys.span_length.len())
            .map(|b| active.iter().map(|&m| sys.slope_jump(m, b)).collect())
            .collect();
        let jumps = weights
            .iter()
            .map(|w| {
                let at: Vec<f64> = slope
                    .iter()
                    .map(|sl| active.iter().zip(sl).map(|(&m, s)| w[m] * s).sum())
                    .collect();
                self.events
                    .iter()
                    .map(|e| self.axles[e.axle].1 * self.v * at[e.boundary])
                    .collect()
            })
            .collect();
        Kinks {
            times: self.events.iter().map(|e| e.t).collect(),
            jumps,
        }
    }

    /// The modal system.
    pub(super) fn sys(&self) -> &ModalSystem {
        self.sys
    }

    /// Ends the forced phase: every axle has left (an event at the phase's last instant leaves
    /// nothing behind), the free vibration has no force.
    pub(super) fn leave_all(&self, state: &mut MarchState) {
        for occ in &mut state.spans {
            occ.clear();
            occ.first = self.axles.len();
            occ.last = self.axles.len();
        }
        state.next_event = self.events.len();
    }
}

/// Multiplies the aggregates of a span by their factors over a step (the modal forces alone).
fn advance_aggregates(sk: &SpanKernels, occ: &mut Occupancy) {
    for ((re, im), (mr, mi)) in occ
        .cre
        .iter_mut()
        .zip(occ.cim.iter_mut())
        .zip(sk.mult_re.iter().zip(&sk.mult_im))
    {
        let (a, b) = (*re, *im);
        *re = a * mr - b * mi;
        *im = a * mi + b * mr;
    }
    for (a, m) in occ.real.iter_mut().zip(&sk.rmult) {
        *a *= m;
    }
}

/// Whether the CPU has AVX2 (for the vectorised pass; the results are the same either way:
/// the same operations in the same order, only more of them at once).
fn simd_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The chunk `c0..c0 + n`'s modes within a slot's mode range `(lo, hi)`, as `j0..j1` of the
/// chunk (none if they do not meet).
#[inline(always)]
fn chunk_share((lo, hi): (usize, usize), c0: usize, n: usize) -> Option<(usize, usize)> {
    let (j0, j1) = (lo.max(c0) - c0, hi.min(c0 + n).saturating_sub(c0));
    (j0 < j1).then_some((j0, j1))
}

/// Modes per chunk of the pass: its per-mode sums stay in the L1 cache.
const CHUNK: usize = 64;

/// Zero forces (the free window).
const ZEROS: [f64; CHUNK] = [0.0; CHUNK];

/// The hot loop of a step on one occupied span: for every term slot, across the modes, the
/// zero-state increment of the aggregate over the step (`Re[A k_q]`, `Re[A k_v]`), the
/// aggregate advanced (`A exp(z r h)`) and the modal force it gives at the step's end
/// (`Re A`, `Re[A z r]`); summed per mode.
#[derive(Clone, Copy)]
struct SpanPass<'a> {
    lay: &'a SpanLayout,
    sk: &'a SpanKernels,
    rate_re: &'a [f64],
    rate_im: &'a [f64],
    real_rate: &'a [f64],
}

/// Per-mode sums of one chunk of modes over one step.
struct Sums {
    dq: [f64; CHUNK],
    dv: [f64; CHUNK],
    f: [f64; CHUNK],
    f1: [f64; CHUNK],
}

impl Sums {
    fn new() -> Sums {
        Sums {
            dq: [0.0; CHUNK],
            dv: [0.0; CHUNK],
            f: [0.0; CHUNK],
            f1: [0.0; CHUNK],
        }
    }
}

impl SpanPass<'_> {
    /// The span's increments `dq`, `dv` of modes `c0..c0 + n` over one step (overwritten) and
    /// its forces at the step's end (added to `f`, `f1`); the aggregates advanced.
    #[inline(always)]
    fn chunk(&self, occ: &mut Occupancy, c0: usize, n: usize, sums: &mut Sums) {
        let (lay, sk) = (self.lay, self.sk);
        let na = lay.na;
        let w = occ.weight;
        let Occupancy { cre, cim, real, .. } = occ;
        let (dq, dv) = (&mut sums.dq[..n], &mut sums.dv[..n]);
        let (f, f1) = (&mut sums.f[..n], &mut sums.f1[..n]);
        let (cq, cv, cc) = (
            &sk.cq[c0..c0 + n],
            &sk.cv[c0..c0 + n],
            &lay.constant[c0..c0 + n],
        );
        for j in 0..n {
            dq[j] = w * cq[j];
            dv[j] = w * cv[j];
            f[j] += w * cc[j];
        }
        for k in 0..lay.slots_c {
            let Some((j0, j1)) = chunk_share(lay.complex_range[k], c0, n) else {
                continue;
            };
            let (dq, dv) = (&mut dq[j0..j1], &mut dv[j0..j1]);
            let (f, f1) = (&mut f[j0..j1], &mut f1[j0..j1]);
            let n = j1 - j0;
            let o = k * na + c0 + j0;
            let r = o..o + n;
            let (ar, ai) = (&mut cre[r.clone()], &mut cim[r.clone()]);
            let (kqr, kqi) = (&sk.kq_re[r.clone()], &sk.kq_im[r.clone()]);
            let (kvr, kvi) = (&sk.kv_re[r.clone()], &sk.kv_im[r.clone()]);
            let (mr, mi) = (&sk.mult_re[r.clone()], &sk.mult_im[r.clone()]);
            let (rr, ri) = (&self.rate_re[r.clone()], &self.rate_im[r]);
            for j in 0..n {
                let (a, b) = (ar[j], ai[j]);
                dq[j] += a * kqr[j] - b * kqi[j];
                dv[j] += a * kvr[j] - b * kvi[j];
                let (a, b) = (a * mr[j] - b * mi[j], a * mi[j] + b * mr[j]);
                ar[j] = a;
                ai[j] = b;
                f[j] += a;
                f1[j] += a * rr[j] - b * ri[j];
            }
        }
        for k in 0..lay.slots_r {
            let Some((j0, j1)) = chunk_share(lay.real_range[k], c0, n) else {
                continue;
            };
            let (dq, dv) = (&mut dq[j0..j1], &mut dv[j0..j1]);
            let (f, f1) = (&mut f[j0..j1], &mut f1[j0..j1]);
            let n = j1 - j0;
            let o = k * na + c0 + j0;
            let r = o..o + n;
            let a = &mut real[r.clone()];
            let (kq, kv, m) = (&sk.rkq[r.clone()], &sk.rkv[r.clone()], &sk.rmult[r.clone()]);
            let rr = &self.real_rate[r];
            for j in 0..n {
                dq[j] += a[j] * kq[j];
                dv[j] += a[j] * kv[j];
                a[j] *= m[j];
                f[j] += a[j];
                f1[j] += a[j] * rr[j];
            }
        }
    }

    /// One step of every mode on this span: the increments added to the states, the forces
    /// to `forces`.
    fn step(
        &self,
        avx2: bool,
        occ: &mut Occupancy,
        st: &mut [[f64; 2]],
        forces: Option<&mut [[f64; 3]]>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if avx2 {
            // SAFETY: AVX2 was detected on this CPU.
            unsafe { self.step_avx2(occ, st, forces) };
            return;
        }
        let _ = avx2;
        self.step_body(occ, st, forces);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2(&self, occ: &mut Occupancy, st: &mut [[f64; 2]], forces: Option<&mut [[f64; 3]]>) {
        self.step_body(occ, st, forces);
    }

    #[inline(always)]
    fn step_body(
        &self,
        occ: &mut Occupancy,
        st: &mut [[f64; 2]],
        mut forces: Option<&mut [[f64; 3]]>,
    ) {
        let na = self.lay.na;
        let mut sums = Sums::new();
        for c0 in (0..na).step_by(CHUNK) {
            let n = CHUNK.min(na - c0);
            if !self.lay.moves_any(c0, n) {
                continue;
            }
            sums.f[..n].fill(0.0);
            sums.f1[..n].fill(0.0);
            self.chunk(occ, c0, n, &mut sums);
            for (j, g) in self.lay.groups[c0..c0 + n].iter().enumerate() {
                let q = &mut st[g.mode];
                q[0] += sums.dq[j];
                q[1] += sums.dv[j];
                if let Some(fo) = forces.as_deref_mut() {
                    fo[g.mode][0] += sums.f[j];
                    fo[g.mode][1] += sums.f1[j];
                }
            }
        }
    }
}

/// Where a march writes its samples: columns of the block matrix `x` (plan modes x
/// quantities, column-major; quantity `o` of sample `c` is column `o * block + c`): `q`, `q'`,
/// then `F / omega^2` and `q''`, `q'''` when asked for.
pub(super) struct Columns<'a> {
    pub(super) x: &'a mut [f64],
    pub(super) block: usize,
    /// The quantity of `F / omega^2`.
    pub(super) fs: Option<usize>,
    /// The quantity of `q''` (`q'''` follows).
    pub(super) acc: Option<usize>,
}

impl Columns<'_> {
    /// Writes the quantities of modes `c0..c0 + n` of sample `c` from their states and forces
    /// (Eq. 32 solved for `q''` and, differentiated, `q'''`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn put(
        &mut self,
        plan: &Plan,
        c: usize,
        c0: usize,
        q: &[f64],
        qd: &[f64],
        f: &[f64],
        f1: &[f64],
    ) {
        let na = plan.active.len();
        let n = q.len();
        let col = |o: usize| (o * self.block + c) * na + c0;
        let (a, b) = (col(0), col(1));
        self.x[a..a + n].copy_from_slice(q);
        self.x[b..b + n].copy_from_slice(qd);
        let (w2, damp) = (&plan.omega2[c0..c0 + n], &plan.damp[c0..c0 + n]);
        let (f, f1) = (&f[..n], &f1[..n]);
        if let Some(o) = self.fs {
            let o = col(o);
            let out = &mut self.x[o..o + n];
            for j in 0..n {
                out[j] = f[j] / w2[j];
            }
        }
        if let Some(o) = self.acc {
            let (o2, o3) = (col(o), col(o + 1));
            let (x2, x3) = self.x[o2..].split_at_mut(o3 - o2);
            let (x2, x3) = (&mut x2[..n], &mut x3[..n]);
            for j in 0..n {
                let q2 = f[j] - damp[j] * qd[j] - w2[j] * q[j];
                x2[j] = q2;
                x3[j] = f1[j] - damp[j] * q2 - w2[j] * qd[j];
            }
        }
    }

    /// Writes sample `c` from the state and the forces (per mode).
    pub(super) fn write(&mut self, plan: &Plan, c: usize, st: &MarchState, forces: &[[f64; 3]]) {
        let na = plan.active.len();
        for c0 in (0..na).step_by(CHUNK) {
            let n = CHUNK.min(na - c0);
            let (mut q, mut qd, mut f, mut f1) =
                ([0.0; CHUNK], [0.0; CHUNK], [0.0; CHUNK], [0.0; CHUNK]);
            for (j, &m) in plan.active[c0..c0 + n].iter().enumerate() {
                [q[j], qd[j]] = st.st[m];
                f[j] = forces[m][0];
                f1[j] = forces[m][1];
            }
            self.put(plan, c, c0, &q[..n], &qd[..n], &f[..n], &f1[..n]);
        }
    }
}

impl Course<'_> {
    /// Marches `state` through the samples at `times` (one step of the kernels' length each),
    /// writing sample `c0 + j` of `cols` (if any) at `times[j]`. With `forces`, the modal forces enter
    /// the quantities (else they are 0: the free window) and hold those of the last sample.
    /// Steps with an event go one by one; a run of steps between events goes chunk of modes
    /// by chunk of modes through all its steps, the chunk's kernels staying in the cache.
    pub(super) fn march(
        &self,
        k: &StepKernels,
        state: &mut MarchState,
        times: &[f64],
        mut forces: Option<&mut [[f64; 3]]>,
        mut cols: Option<&mut Columns>,
        c0: usize,
    ) {
        let zero = vec![[0.0; 3]; if forces.is_some() { 0 } else { self.sys.n() }];
        let mut j = 0;
        while j < times.len() {
            let next = self
                .events
                .get(state.next_event)
                .map_or(f64::INFINITY, |e| e.t);
            // Steps `j..j + r` end before the next event.
            let r = times[j..].iter().take_while(|&&t| next >= t).count();
            if r == 0 || !k.dynamic {
                self.step(k, state, times[j], forces.as_deref_mut());
                if let Some(cols) = cols.as_deref_mut() {
                    cols.write(self.plan, c0 + j, state, forces.as_deref().unwrap_or(&zero));
                }
                j += 1;
                continue;
            }
            self.run(
                k,
                state,
                &times[j..j + r],
                forces.as_deref_mut(),
                cols.as_deref_mut(),
                c0 + j,
            );
            j += r;
        }
    }

    /// Steps without events (see [`Course::march`]).
    fn run(
        &self,
        k: &StepKernels,
        state: &mut MarchState,
        times: &[f64],
        forces: Option<&mut [[f64; 3]]>,
        cols: Option<&mut Columns>,
        c0: usize,
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: AVX2 was detected on this CPU.
            unsafe { self.run_avx2(k, state, times, forces, cols, c0) };
            return;
        }
        self.run_body(k, state, times, forces, cols, c0);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn run_avx2(
        &self,
        k: &StepKernels,
        state: &mut MarchState,
        times: &[f64],
        forces: Option<&mut [[f64; 3]]>,
        cols: Option<&mut Columns>,
        c0: usize,
    ) {
        self.run_body(k, state, times, forces, cols, c0);
    }

    #[inline(always)]
    fn run_body(
        &self,
        k: &StepKernels,
        state: &mut MarchState,
        times: &[f64],
        mut forces: Option<&mut [[f64; 3]]>,
        mut cols: Option<&mut Columns>,
        c0: usize,
    ) {
        let plan = self.plan;
        let na = plan.active.len();
        let with_forces = forces.is_some();
        let t_start = state.t;
        let occupied: Vec<usize> = (0..state.spans.len())
            .filter(|&s| state.spans[s].first != state.spans[s].last)
            .collect();
        let passes: Vec<SpanPass> = occupied
            .iter()
            .map(|&s| SpanPass {
                lay: &plan.layouts[s],
                sk: &k.span[s],
                rate_re: &self.rate_re[s],
                rate_im: &self.rate_im[s],
                real_rate: &self.real_rate[s],
            })
            .collect();
        let mut sums = Sums::new();
        for m0 in (0..na).step_by(CHUNK) {
            let n = CHUNK.min(na - m0);
            let modes = &plan.active[m0..m0 + n];
            let (mut q, mut qd) = ([0.0; CHUNK], [0.0; CHUNK]);
            let (mut fa, mut fb, mut fc, mut fd) =
                ([0.0; CHUNK], [0.0; CHUNK], [0.0; CHUNK], [0.0; CHUNK]);
            for (j, &m) in modes.iter().enumerate() {
                [q[j], qd[j]] = state.st[m];
                [fa[j], fb[j], fc[j], fd[j]] = k.free[m];
            }
            let (q, qd) = (&mut q[..n], &mut qd[..n]);
            let (fa, fb, fc, fd) = (&fa[..n], &fb[..n], &fc[..n], &fd[..n]);
            for (r, &t1) in times.iter().enumerate() {
                let t = if r == 0 { t_start } else { times[r - 1] };
                for j in 0..n {
                    let (a, b) = (q[j], qd[j]);
                    q[j] = fa[j] * a + fb[j] * b;
                    qd[j] = fc[j] * a + fd[j] * b;
                }
                sums.f[..n].fill(0.0);
                sums.f1[..n].fill(0.0);
                for (pass, &s) in passes.iter().zip(&occupied) {
                    if !pass.lay.moves_any(m0, n) {
                        continue;
                    }
                    let occ = &mut state.spans[s];
                    pass.chunk(occ, m0, n, &mut sums);
                    for j in 0..n {
                        q[j] += sums.dq[j];
                        qd[j] += sums.dv[j];
                    }
                    for (gi, &i) in pass.lay.generic_group.iter().enumerate() {
                        if i < m0 || i >= m0 + n {
                            continue;
                        }
                        let (dq, dv) = self.poly_step(k, occ, s, gi, t);
                        q[i - m0] += dq;
                        qd[i - m0] += dv;
                        if with_forces {
                            let (p, p1) = self.poly_force(occ, s, gi, t1);
                            sums.f[i - m0] += p;
                            sums.f1[i - m0] += p1;
                        }
                    }
                }
                let (f, f1) = if with_forces {
                    (&sums.f[..n], &sums.f1[..n])
                } else {
                    (&ZEROS[..n], &ZEROS[..n])
                };
                if let Some(cols) = cols.as_deref_mut() {
                    cols.put(plan, c0 + r, m0, q, qd, f, f1);
                }
            }
            for (j, &m) in modes.iter().enumerate() {
                state.st[m] = [q[j], qd[j]];
            }
            if let Some(fo) = forces.as_deref_mut() {
                for (j, &m) in modes.iter().enumerate() {
                    fo[m] = [sums.f[j], sums.f1[j], 0.0];
                }
            }
        }
        state.t = *times.last().expect("a run has steps");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{ModeLimit, natural_modes};
    use crate::examples::innoshima;
    use crate::model::{Connection, Girder, Theory};

    /// The march by aggregates against the per-axle closed form of the modal system (each
    /// axle's crossing of each support split exactly, no aggregate, no event list), for a train
    /// with offsets unrelated to the steps or the spans, on the paper's bridge with damping:
    /// state and modal forces at every step to 1e-10 of their peaks.
    #[test]
    fn aggregates_match_per_axle_closed_form() {
        // 24 modes; and every mode to 58 rad/s, past the main span's basis edge near 53 rad/s
        // (b^2 r^2 s^2 = 1), where shape terms become polynomials (generic modes).
        check_aggregates(Some(24), None, 900, false, &IRREGULAR, false, None);
        check_aggregates(None, Some(58.0), 300, true, &IRREGULAR, false, None);
    }

    /// The same for patch loads: their edges marched in the integrated system (running
    /// integrals of the modes, polynomial parts in every mode, the track beyond the bridge),
    /// against the per-axle closed form of that system.
    #[test]
    fn patch_edges_match_per_axle_closed_form() {
        check_aggregates(Some(24), None, 900, true, &IRREGULAR, false, Some(0.6));
        check_aggregates(None, Some(58.0), 300, true, &IRREGULAR, false, Some(7.5));
    }

    /// The same on a grid aligned to a train of coaches (see `grid`), the events' pieces
    /// shared between the axles that meet a support at the same offset in their steps: the
    /// per-axle closed form does not know of the grid, the cache or the pitch.
    #[test]
    fn shared_event_pieces_match_per_axle_closed_form() {
        let mut train = vec![(0.0, 1.3), (3.0, 1.3), (11.0, 0.9)];
        for c in 0..24 {
            let x = 15.4 + 18.0 * c as f64;
            train.extend([(x, 0.8), (x + 2.0, 0.8)]);
        }
        check_aggregates(Some(24), None, 900, false, &train, true, None);
        check_aggregates(None, Some(58.0), 300, true, &train, true, None);
        // A patch load's edges on the grid aligned to them.
        check_aggregates(Some(24), None, 900, true, &train, true, Some(0.6));
    }

    /// The runs between events (chunk by chunk of modes through all their steps) against
    /// steps one by one: the same states, forces and output columns, with generic modes, on
    /// the forced phase and the free window.
    #[test]
    fn runs_match_single_steps() {
        let b = innoshima(Girder::Hinged, Connection::Hinged, 10455.6);
        let limit = ModeLimit {
            max_modes: None,
            max_omega: Some(58.0),
        };
        let modes = natural_modes(&b, Theory::default(), limit).unwrap().modes;
        let zeta = vec![0.01; modes.len()];
        let sys = ModalSystem::new(&b, &modes, &zeta);
        // Every other mode, so that plan rows and mode numbers differ.
        let plan = Plan::new(&sys, (0..sys.n()).step_by(2).collect());
        assert!(plan.layouts.iter().any(|l| !l.generic.is_empty()));
        let axles = [(0.0, 1.0), (3.1, 0.8), (40.0, 1.3), (47.5, 0.6)];
        let v = 41.0;
        let course = Course::new(&sys, &plan, v, &axles);
        let steps = 700;
        let h = (sys.total + 47.5) / v / steps as f64 * 1.3;
        let k = course.kernels(h, true, None);
        let (na, block) = (plan.active.len(), 32);
        let mut x = vec![0.0; na * 4 * block];
        let mut a = course.start();
        let mut b2 = course.start();
        let (mut fa, mut fb) = (vec![[0.0; 3]; sys.n()], vec![[0.0; 3]; sys.n()]);
        let (mut worst, mut peak) = (0.0f64, 0.0f64);
        let (mut state_err, mut force_err, mut force_peak) = (0.0f64, 0.0f64, 0.0f64);
        let mut j = 0;
        while j < steps {
            let cnt = block.min(steps - j);
            let times: Vec<f64> = (1..=cnt).map(|c| (j + c) as f64 * h).collect();
            let mut cols = Columns {
                x: &mut x,
                block,
                fs: None,
                acc: Some(2),
            };
            course.march(&k, &mut a, &times, Some(&mut fa), Some(&mut cols), 0);
            for (c, &t) in times.iter().enumerate() {
                course.step(&k, &mut b2, t, Some(&mut fb));
                for (i, &m) in plan.active.iter().enumerate() {
                    let d = crate::engine::response::modal::derivatives(
                        sys.omega[m],
                        sys.zeta[m],
                        b2.st[m],
                        fb[m],
                    );
                    for o in 0..4 {
                        let got = x[(o * block + c) * na + i];
                        let scale = sys.omega[m].powi(o as i32);
                        worst = worst.max((got - d[o]).abs() / scale);
                        peak = peak.max(d[o].abs() / scale);
                    }
                }
            }
            for &m in &plan.active {
                let w = sys.omega[m];
                for c in 0..2 {
                    let scale = w.powi(c as i32);
                    state_err = state_err.max((a.st[m][c] - b2.st[m][c]).abs() / scale);
                    force_err = force_err.max((fa[m][c] - fb[m][c]).abs() / scale);
                    force_peak = force_peak.max(fb[m][c].abs() / scale);
                }
            }
            j += cnt;
        }
        assert!(peak > 0.0 && force_peak > 0.0);
        assert!(worst <= 1e-12 * peak, "columns {worst:e} of {peak:e}");
        assert!(
            state_err <= 1e-12 * peak,
            "states {state_err:e} of {peak:e}"
        );
        assert!(force_err <= 1e-12 * force_peak, "forces {force_err:e}");
    }

    /// Axles with offsets unrelated to the steps or the spans.
    const IRREGULAR: [(f64, f64); 7] = [
        (0.0, 1.0),
        (2.5, 0.7),
        (17.3, 1.2),
        (18.1, 1.2),
        (95.7, 0.4),
        (240.2, 2.0),
        (251.9, 1.1),
    ];

    fn check_aggregates(
        max_modes: Option<usize>,
        max_omega: Option<f64>,
        steps: usize,
        generic: bool,
        axles: &[(f64, f64)],
        aligned: bool,
        patch: Option<f64>,
    ) {
        let b = innoshima(Girder::Hinged, Connection::Hinged, 10455.6);
        let th = Theory::default();
        let modes = natural_modes(
            &b,
            th,
            ModeLimit {
                max_modes,
                max_omega,
            },
        )
        .unwrap()
        .modes;
        let zeta = vec![0.02; modes.len()];
        // A patch load: its edges (see `MovingLoad::marched`) in the integrated system.
        let (sys, edges);
        let axles = match patch {
            None => {
                sys = ModalSystem::new(&b, &modes, &zeta);
                axles
            }
            Some(len) => {
                sys = ModalSystem::new(&b, &modes, &zeta).integrated();
                edges = axles
                    .iter()
                    .flat_map(|&(o, p)| [(o, p / len), (o + len, -p / len)])
                    .collect::<Vec<_>>();
                &edges[..]
            }
        };
        let plan = Plan::new(&sys, (0..modes.len()).collect());
        assert_eq!(
            plan.layouts.iter().any(|l| !l.generic.is_empty()),
            generic,
            "generic modes expected: {generic}"
        );
        let v = 33.3;
        let course = Course::new(&sys, &plan, v, axles);
        let length = axles.iter().map(|a| a.0).fold(0.0, f64::max);
        let tf = (sys.total + length) / v;
        let offsets: Vec<f64> = axles.iter().map(|a| a.0).collect();
        let grid = if aligned {
            super::super::grid::forced_grid(tf, steps, v, &offsets)
        } else {
            super::super::grid::ForcedGrid::uniform(tf, steps)
        };
        assert_eq!(grid.last < grid.h, aligned, "{grid:?}");
        let (steps, h) = (grid.n, grid.h);
        let k = if aligned {
            course.kernels(h, true, None).sharing_events()
        } else {
            course.kernels(h, true, None)
        };
        let k_last = course.kernels(grid.last, true, None);
        let mut st = course.start();
        let mut f = vec![[0.0; 3]; sys.n()];
        let delays: Vec<(f64, f64)> = axles.iter().map(|&(o, p)| (o / v, p)).collect();
        let all: Vec<usize> = (0..sys.n()).collect();
        let mut exact = vec![[0.0; 2]; sys.n()];
        let mut fx = vec![[0.0; 3]; sys.n()];
        let (mut worst_q, mut peak_q, mut worst_f, mut peak_f) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for j in 1..=steps {
            let t1 = if j == steps { tf } else { j as f64 * h };
            let t0 = st.t;
            course.step(
                if j == steps { &k_last } else { &k },
                &mut st,
                t1,
                Some(&mut f),
            );
            sys.advance_exact(&all, &mut exact, v, &delays, t0, t1 - t0);
            sys.forcing3(&all, v, &delays, t1, &mut fx);
            for m in 0..sys.n() {
                for c in 0..2 {
                    worst_q = worst_q
                        .max((st.st[m][c] - exact[m][c]).abs() / sys.omega[m].powi(c as i32));
                    peak_q = peak_q.max(exact[m][c].abs() / sys.omega[m].powi(c as i32));
                    worst_f = worst_f.max((f[m][c] - fx[m][c]).abs() / sys.omega[m].powi(c as i32));
                    peak_f = peak_f.max(fx[m][c].abs() / sys.omega[m].powi(c as i32));
                }
            }
        }
        assert!(worst_q <= 1e-10 * peak_q, "state {worst_q:e} of {peak_q:e}");
        // Every event was met; shared, far fewer pieces were computed than events.
        let pieces = course.cache.borrow().count;
        if aligned {
            assert!(
                pieces > 0 && 2 * pieces < course.events.len(),
                "{pieces} pieces for {} events",
                course.events.len()
            );
        } else {
            assert_eq!(pieces, 0);
        }
        assert!(
            worst_f <= 1e-10 * peak_f,
            "forces {worst_f:e} of {peak_f:e}"
        );
        // A step inside a step: kernels of any length give the same state.
        let mut a = course.start();
        let mut b2 = course.start();
        let k1 = course.kernels(0.37 * h, true, None);
        for j in 1..=200 {
            course.step(&k, &mut a, j as f64 * h, None);
        }
        let mut t = 0.0;
        while t < 200.0 * h - 1e-9 {
            let next = (t + 0.37 * h).min(200.0 * h);
            if (next - t - 0.37 * h).abs() < 1e-12 {
                course.step(&k1, &mut b2, next, None);
            } else {
                let kr = course.kernels(next - t, true, Some(&b2));
                course.step(&kr, &mut b2, next, None);
            }
            t = next;
        }
        let scale = a.st.iter().map(|s| s[0].abs()).fold(0.0, f64::max);
        for m in 0..sys.n() {
            assert!(
                (a.st[m][0] - b2.st[m][0]).abs() <= 1e-10 * scale,
                "mode {m}"
            );
        }
    }
}
