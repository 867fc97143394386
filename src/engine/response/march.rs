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

// The term loops index several parallel lists (amplitudes, kernels, rates, gaps) at once.
#![allow(clippy::needless_range_loop)]

use super::kernels::{Gap, free_step, poly_kernel};
use super::modal::{ExpTerm, ModalSystem, POLY_MAX, poly3, re_mul, taylor_shift};
use num_complex::Complex64 as C64;

/// One mode's part of a span's packed term list: its complex exponential terms, its real ones
/// (real amplitude and exponent: one real multiplication per step) and the constant of its
/// polynomial part.
#[derive(Debug, Clone, Copy)]
pub(super) struct Group {
    pub(super) mode: usize,
    pub(super) complex: (usize, usize),
    pub(super) real: (usize, usize),
    pub(super) constant: f64,
}

/// The packed term list of one span for a set of modes, mode by mode, so that a step is one
/// pass over flat lists; with each term's value where an axle enters (`xi = 0`) and leaves
/// (`xi = 1`). Modes whose polynomial part is not a constant (`generic`: near-degenerate bases,
/// rare) add it per axle.
#[derive(Debug, Clone)]
pub(super) struct SpanLayout {
    pub(super) groups: Vec<Group>,
    complex: Vec<ExpTerm>,
    real: Vec<ExpTerm>,
    complex_ends: Vec<[C64; 2]>,
    real_ends: Vec<[f64; 2]>,
    pub(super) generic: Vec<usize>,
}

/// The modes a march carries and their layouts on every span (independent of the speed).
#[derive(Debug, Clone)]
pub(super) struct Plan {
    /// The modes, in the order of the output rows.
    pub(super) active: Vec<usize>,
    pub(super) layouts: Vec<SpanLayout>,
}

impl Plan {
    /// The plan of the modes `active` of `sys`.
    pub(super) fn new(sys: &ModalSystem, active: Vec<usize>) -> Plan {
        let n = sys.n();
        let layouts = (0..sys.span_length.len())
            .map(|s| {
                let mut lay = SpanLayout {
                    groups: Vec::new(),
                    complex: Vec::new(),
                    real: Vec::new(),
                    complex_ends: Vec::new(),
                    real_ends: Vec::new(),
                    generic: Vec::new(),
                };
                for &m in &active {
                    let (b0, b1) = sys.block[s * n + m];
                    let (c0, r0) = (lay.complex.len(), lay.real.len());
                    for e in &sys.term[b0..b1] {
                        if e.z.im == 0.0 && e.a.im == 0.0 {
                            lay.real.push(*e);
                            lay.real_ends
                                .push([e.amplitude(0.0).re, e.amplitude(1.0).re]);
                        } else {
                            lay.complex.push(*e);
                            lay.complex_ends.push([e.amplitude(0.0), e.amplitude(1.0)]);
                        }
                    }
                    let constant = match sys.poly_const[s * n + m] {
                        Some(c) => c,
                        None => {
                            lay.generic.push(m);
                            0.0
                        }
                    };
                    lay.groups.push(Group {
                        mode: m,
                        complex: (c0, lay.complex.len()),
                        real: (r0, lay.real.len()),
                        constant,
                    });
                }
                lay
            })
            .collect();
        Plan { active, layouts }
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
    complex: Vec<C64>,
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

/// One complex term's kernels for one step length.
#[derive(Debug, Clone, Copy, Default)]
struct TermKernel {
    kq: C64,
    kv: C64,
    mult: C64,
}

/// One real term's kernels.
#[derive(Debug, Clone, Copy, Default)]
struct RealKernel {
    kq: f64,
    kv: f64,
    mult: f64,
}

/// The kernels of one span's layout for one step length.
#[derive(Debug, Clone, Default)]
struct SpanKernels {
    complex: Vec<TermKernel>,
    real: Vec<RealKernel>,
    /// Per group: the zero-state increments of its constant under a unit force.
    constant: Vec<(f64, f64)>,
}

/// Everything a step of one length needs, computed once per length and speed.
#[derive(Debug, Clone)]
pub(super) struct StepKernels {
    dynamic: bool,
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
}

impl<'a> Course<'a> {
    /// The course of the axles `(offset, force)` at speed `v`.
    pub(super) fn new(sys: &'a ModalSystem, plan: &'a Plan, v: f64, axles: &[(f64, f64)]) -> Self {
        let mut ax: Vec<(f64, f64)> = axles.iter().map(|&(o, f)| (o / v, f)).collect();
        ax.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ns = sys.span_length.len();
        let mut events = Vec::with_capacity(ax.len() * (ns + 1));
        for (a, &(delay, _)) in ax.iter().enumerate() {
            for b in 0..=ns {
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
        let complex_rate = plan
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
        let gaps = |rates: &Vec<Vec<C64>>| -> Vec<Vec<[Gap; 2]>> {
            plan.layouts
                .iter()
                .zip(rates)
                .map(|(l, r)| {
                    l.groups
                        .iter()
                        .flat_map(|g| {
                            let p = sys.p1[g.mode];
                            r[g.complex.0..g.complex.1]
                                .iter()
                                .map(move |&s| [Gap::new(s, p), Gap::new(s, p.conj())])
                        })
                        .collect()
                })
                .collect()
        };
        let complex_gap = gaps(&complex_rate);
        let real_gap = plan
            .layouts
            .iter()
            .zip(&real_rate)
            .map(|(l, r): (&SpanLayout, &Vec<f64>)| {
                l.groups
                    .iter()
                    .flat_map(|g| {
                        let p = sys.p1[g.mode];
                        r[g.real.0..g.real.1]
                            .iter()
                            .map(move |&s| Gap::new(C64::new(s, 0.0), p))
                    })
                    .collect()
            })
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
            complex_gap,
            real_gap,
            const_gap,
            growing,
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
                    complex: vec![C64::new(0.0, 0.0); l.complex.len()],
                    real: vec![0.0; l.real.len()],
                    weight: 0.0,
                    first: 0,
                    last: 0,
                    poly: vec![[0.0; POLY_MAX]; l.generic.len()],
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
                let (w, z, wd) = (sys.omega[m], sys.zeta[m], sys.wd[m]);
                let (a, c) = free_step(w, z, wd, h, 1.0, 0.0);
                let (b, d) = free_step(w, z, wd, h, 0.0, 1.0);
                free[m] = [a, b, c, d];
                ep[m] = sys.poles(m).exp(h);
            }
        }
        let mut k = StepKernels {
            dynamic,
            free,
            ep,
            span: Vec::with_capacity(self.plan.layouts.len()),
            poly_q: Vec::new(),
            poly_v: Vec::new(),
        };
        let ep = &k.ep;
        if dynamic {
            k.poly_q = vec![0.0; n * sys.poly_len];
            k.poly_v = vec![0.0; n * sys.poly_len];
            let generic: Vec<usize> = {
                let mut g: Vec<usize> = self
                    .plan
                    .layouts
                    .iter()
                    .flat_map(|l| l.generic.iter().copied())
                    .collect();
                g.sort_unstable();
                g.dedup();
                g
            };
            for m in generic {
                let (p1, wd) = (sys.p1[m], sys.wd[m]);
                for (j, ph) in poly_kernel(p1, h, sys.poly_len).iter().enumerate() {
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
            let mut sk = SpanKernels {
                complex: Vec::with_capacity(lay.complex.len()),
                real: Vec::with_capacity(lay.real.len()),
                constant: Vec::with_capacity(lay.groups.len()),
            };
            for g in &lay.groups {
                let m = g.mode;
                let poles = sys.poles(m);
                for i in g.complex.0..g.complex.1 {
                    let mult = (self.complex_rate[s][i] * h).exp();
                    let (kq, kv) = if dynamic {
                        poles.complex_kernel_gaps(self.complex_gap[s][i], h, mult, ep[m])
                    } else {
                        Default::default()
                    };
                    sk.complex.push(TermKernel { kq, kv, mult });
                }
                for i in g.real.0..g.real.1 {
                    let mult = (self.real_rate[s][i] * h).exp();
                    let (kq, kv) = if dynamic {
                        poles.real_kernel_gap(self.real_gap[s][i], h, mult, ep[m])
                    } else {
                        (0.0, 0.0)
                    };
                    sk.real.push(RealKernel { kq, kv, mult });
                }
                sk.constant.push(if dynamic && g.constant != 0.0 {
                    let (q, v) = poles.real_kernel_gap(self.const_gap[m], h, 1.0, ep[m]);
                    (g.constant * q, g.constant * v)
                } else {
                    (0.0, 0.0)
                });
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
                for (a, tk) in occ.complex.iter_mut().zip(&sk.complex) {
                    *a *= tk.mult;
                }
                for (a, tk) in occ.real.iter_mut().zip(&sk.real) {
                    *a *= tk.mult;
                }
                continue;
            }
            let w = occ.weight;
            let (cr, rr) = (&self.complex_rate[s], &self.real_rate[s]);
            // The hot loop: flat passes over the span's terms, summed per mode in registers.
            for (g, &(cq, cv)) in lay.groups.iter().zip(&sk.constant) {
                let (mut dq, mut dv) = (w * cq, w * cv);
                let (mut f, mut f1) = (w * g.constant, 0.0);
                let (c0, c1) = g.complex;
                for ((amp, tk), r) in occ.complex[c0..c1]
                    .iter_mut()
                    .zip(&sk.complex[c0..c1])
                    .zip(&cr[c0..c1])
                {
                    dq += re_mul(*amp, tk.kq);
                    dv += re_mul(*amp, tk.kv);
                    *amp *= tk.mult;
                    f += amp.re;
                    f1 += re_mul(*amp, *r);
                }
                let (r0, r1) = g.real;
                for ((amp, tk), r) in occ.real[r0..r1]
                    .iter_mut()
                    .zip(&sk.real[r0..r1])
                    .zip(&rr[r0..r1])
                {
                    dq += *amp * tk.kq;
                    dv += *amp * tk.kv;
                    *amp *= tk.mult;
                    f += *amp;
                    f1 += *amp * r;
                }
                let q = &mut state.st[g.mode];
                q[0] += dq;
                q[1] += dv;
                if let Some(fo) = forces.as_deref_mut() {
                    fo[g.mode][0] += f;
                    fo[g.mode][1] += f1;
                }
            }
            // Polynomial parts of the generic modes: one polynomial per mode and span.
            if !lay.generic.is_empty() {
                let r = self.v / sys.span_length[s];
                let xi0 = self.front_xi(occ, s, t);
                for (gi, &m) in lay.generic.iter().enumerate() {
                    let base = m * sys.poly_len;
                    let len = sys.force[m][s].poly.len();
                    let mut d = [0.0; POLY_MAX];
                    taylor_shift(&occ.poly[gi][..len], xi0, &mut d);
                    let (mut dq, mut dv, mut rk) = (0.0, 0.0, 1.0);
                    for (j, dj) in d[..len].iter().enumerate() {
                        dq += dj * rk * k.poly_q[base + j];
                        dv += dj * rk * k.poly_v[base + j];
                        rk *= r;
                    }
                    state.st[m][0] += dq;
                    state.st[m][1] += dv;
                }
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

    /// Sums the polynomial parts of the axles on span `s` anew (after an event).
    fn rebuild_poly(&self, s: usize, occ: &mut Occupancy) {
        let lay = &self.plan.layouts[s];
        for (gi, &m) in lay.generic.iter().enumerate() {
            let p = &self.sys.force[m][s].poly;
            let q = &mut occ.poly[gi];
            *q = [0.0; POLY_MAX];
            if occ.first == occ.last {
                continue;
            }
            let front = self.axles[occ.first].0;
            for a in occ.first..occ.last {
                let behind = self.v * (self.axles[a].0 - front) / self.sys.span_length[s];
                let mut d = [0.0; POLY_MAX];
                taylor_shift(p, -behind, &mut d);
                for (qj, dj) in q.iter_mut().zip(&d[..p.len()]) {
                    *qj += self.axles[a].1 * dj;
                }
            }
        }
    }

    /// Axle `a` leaves span `s` at `te` within the step from `t` (its end `t + h`).
    fn leave(&self, k: &StepKernels, state: &mut MarchState, s: usize, a: usize, t: f64, te: f64) {
        let sys = self.sys;
        let lay = &self.plan.layouts[s];
        let (xi, force) = (self.xi(a, s, t), self.axles[a].1);
        let sigma = (te - t).max(0.0);
        let occ = &mut state.spans[s];
        occ.first += 1;
        occ.weight -= force;
        let empty = occ.first >= occ.last;
        let (cr, rr) = (&self.complex_rate[s], &self.real_rate[s]);
        for g in &lay.groups {
            if !k.dynamic {
                for i in g.complex.0..g.complex.1 {
                    occ.complex[i] -= lay.complex[i].amplitude(xi) * force;
                }
                for i in g.real.0..g.real.1 {
                    if self.growing[s][i].is_empty() {
                        occ.real[i] -= lay.real[i].amplitude(xi).re * force;
                    }
                }
                continue;
            }
            let (mut dq, mut dv) = (0.0, 0.0);
            let m = g.mode;
            let poles = sys.poles(m);
            let ep = poles.exp(sigma);
            for i in g.complex.0..g.complex.1 {
                // At `te` the axle is at the span's end: its term there is known, and it was
                // `exp(-s sigma)` times that at `t` (|exp(s sigma)| = 1 for these terms).
                let es = (cr[i] * sigma).exp();
                let amp = lay.complex_ends[i][1] * force / es;
                occ.complex[i] -= amp;
                let (kq, kv) = poles.complex_kernel_gaps(self.complex_gap[s][i], sigma, es, ep);
                dq += re_mul(amp, kq);
                dv += re_mul(amp, kv);
            }
            for i in g.real.0..g.real.1 {
                let es = (rr[i] * sigma).exp();
                let amp = lay.real[i].amplitude(xi).re * force;
                if self.growing[s][i].is_empty() {
                    occ.real[i] -= amp;
                }
                let (kq, kv) = poles.real_kernel_gap(self.real_gap[s][i], sigma, es, ep);
                dq += amp * kq;
                dv += amp * kv;
            }
            if g.constant != 0.0 {
                let (kq, kv) = poles.real_kernel_gap(self.const_gap[m], sigma, 1.0, ep);
                dq += force * g.constant * kq;
                dv += force * g.constant * kv;
            }
            if sys.poly_const[s * sys.n() + m].is_none() {
                let (pq, pv) = sys.poly_zero_state(m, s, self.v, xi, sigma);
                dq += force * pq;
                dv += force * pv;
            }
            // Free vibration from `te` to the step's end: exp(p1 (h - sigma)).
            let (q, v) = poles.free(k.ep[m] / ep, dq, dv);
            let st = &mut state.st[m];
            st[0] += q;
            st[1] += v;
        }
        if !lay.generic.is_empty() {
            self.rebuild_poly(s, occ);
        }
        if empty {
            // No rounding residue in an empty span.
            occ.complex.iter_mut().for_each(|a| *a = C64::new(0.0, 0.0));
            occ.real.iter_mut().for_each(|a| *a = 0.0);
            occ.weight = 0.0;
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
        let sys = self.sys;
        let lay = &self.plan.layouts[s];
        let force = self.axles[a].1;
        let delta = (t1 - te).max(0.0);
        let occ = &mut state.spans[s];
        occ.last += 1;
        occ.weight += force;
        let (cr, rr) = (&self.complex_rate[s], &self.real_rate[s]);
        for g in &lay.groups {
            let m = g.mode;
            let poles = sys.poles(m);
            let ep = if k.dynamic {
                poles.exp(delta)
            } else {
                C64::new(0.0, 0.0)
            };
            let (mut dq, mut dv) = (0.0, 0.0);
            let (mut f, mut f1) = (force * g.constant, 0.0);
            for i in g.complex.0..g.complex.1 {
                let amp = lay.complex_ends[i][0] * force;
                let es = (cr[i] * delta).exp();
                let now = amp * es;
                occ.complex[i] += now;
                f += now.re;
                f1 += re_mul(now, cr[i]);
                if k.dynamic {
                    let (kq, kv) = poles.complex_kernel_gaps(self.complex_gap[s][i], delta, es, ep);
                    dq += re_mul(amp, kq);
                    dv += re_mul(amp, kv);
                }
            }
            for i in g.real.0..g.real.1 {
                let amp = lay.real_ends[i][0] * force;
                let es = (rr[i] * delta).exp();
                let now = amp * es;
                occ.real[i] += now;
                f += now;
                f1 += now * rr[i];
                if k.dynamic {
                    let (kq, kv) = poles.real_kernel_gap(self.real_gap[s][i], delta, es, ep);
                    dq += amp * kq;
                    dv += amp * kv;
                }
            }
            if let Some(fo) = forces.as_deref_mut() {
                fo[m][0] += f;
                fo[m][1] += f1;
            }
            if !k.dynamic {
                continue;
            }
            if g.constant != 0.0 {
                let (kq, kv) = poles.real_kernel_gap(self.const_gap[m], delta, 1.0, ep);
                dq += force * g.constant * kq;
                dv += force * g.constant * kv;
            }
            if sys.poly_const[s * sys.n() + m].is_none() {
                let (pq, pv) = sys.poly_zero_state(m, s, self.v, 0.0, delta);
                dq += force * pq;
                dv += force * pv;
            }
            let st = &mut state.st[m];
            st[0] += dq;
            st[1] += dv;
        }
        if !lay.generic.is_empty() {
            self.rebuild_poly(s, &mut state.spans[s]);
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
            for g in &lay.groups {
                let (mut f, mut f1, mut f2) = (g.constant * occ.weight, 0.0, 0.0);
                for k in g.complex.0..g.complex.1 {
                    let a = occ.complex[k];
                    let a1 = a * cr[k];
                    f += a.re;
                    f1 += a1.re;
                    f2 += re_mul(a1, cr[k]);
                }
                for k in g.real.0..g.real.1 {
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

    /// The plan's modes.
    pub(super) fn active(&self) -> &[usize] {
        &self.plan.active
    }

    /// The modal system.
    pub(super) fn sys(&self) -> &ModalSystem {
        self.sys
    }

    /// Ends the forced phase: every axle has left (an event at the phase's last instant leaves
    /// nothing behind), the free vibration has no force.
    pub(super) fn leave_all(&self, state: &mut MarchState) {
        for occ in &mut state.spans {
            occ.complex.iter_mut().for_each(|a| *a = C64::new(0.0, 0.0));
            occ.real.iter_mut().for_each(|a| *a = 0.0);
            occ.weight = 0.0;
            occ.first = self.axles.len();
            occ.last = self.axles.len();
        }
        state.next_event = self.events.len();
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
        check_aggregates(Some(24), None, 900, false);
        check_aggregates(None, Some(58.0), 300, true);
    }

    fn check_aggregates(
        max_modes: Option<usize>,
        max_omega: Option<f64>,
        steps: usize,
        generic: bool,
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
        let sys = ModalSystem::new(&b, &modes, &zeta);
        let plan = Plan::new(&sys, (0..modes.len()).collect());
        assert_eq!(
            plan.layouts.iter().any(|l| !l.generic.is_empty()),
            generic,
            "generic modes expected: {generic}"
        );
        let axles = [
            (0.0, 1.0),
            (2.5, 0.7),
            (17.3, 1.2),
            (18.1, 1.2),
            (95.7, 0.4),
            (240.2, 2.0),
            (251.9, 1.1),
        ];
        let v = 33.3;
        let course = Course::new(&sys, &plan, v, &axles);
        let tf = (sys.total + 251.9) / v;
        let h = tf / steps as f64;
        let k = course.kernels(h, true, None);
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
            course.step(&k, &mut st, t1, Some(&mut f));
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
