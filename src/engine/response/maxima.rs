//! Maxima of sampled closed-form curves: candidates from the samples and their derivatives,
//! refined on the closed form itself (safeguarded Newton, or Brent without derivatives).

/// At most this many candidate local maxima are refined per curve by [`true_max`].
const MAX_CANDIDATES: usize = 8;
/// A [`Tracker`] drops the candidates that can no longer hold the maximum when it holds this
/// many (and then again at twice what is left).
const PRUNE_AT: usize = 32;
/// A [`Tracker`] keeps at most this many candidates whatever their estimates (a curve with
/// thousands of peaks within the Hermite slack of each other): the lowest are dropped.
const MOST_CANDIDATES: usize = 1024;
/// The longest block [`Tracker::push_block`] takes at once (longer ones sample by sample).
const BLOCK_MOST: usize = 64;

/// The peak of the cubic Hermite interpolant of `(y0, d0)`, `(y1, d1)` on `[0, h]`: `(u, value)`
/// with `u` in `[0, 1]`.
pub(super) fn hermite_peak(y0: f64, d0: f64, y1: f64, d1: f64, h: f64) -> (f64, f64) {
    cubic_peak(hermite_cubic(y0, d0, y1, d1, h), 0.0, 0.0, 1.0)
}

/// The coefficients in `u = t / h` of the cubic Hermite interpolant of `(y0, d0)`, `(y1, d1)`
/// on `[0, h]`.
fn hermite_cubic(y0: f64, d0: f64, y1: f64, d1: f64, h: f64) -> [f64; 4] {
    let dy = y1 - y0;
    [
        y0,
        d0 * h,
        3.0 * dy - (2.0 * d0 + d1) * h,
        (d0 + d1) * h - 2.0 * dy,
    ]
}

/// The largest value of `c0 + (c1 + beta) u + c2 u^2 + c3 u^3` on `[lo, hi]`: `(u, value)`.
fn cubic_peak([c0, c1, c2, c3]: [f64; 4], beta: f64, lo: f64, hi: f64) -> (f64, f64) {
    let c1 = c1 + beta;
    let p = |u: f64| c0 + u * (c1 + u * (c2 + u * c3));
    let (plo, phi) = (p(lo), p(hi));
    let mut best = if plo >= phi { (lo, plo) } else { (hi, phi) };
    let mut try_u = |u: f64| {
        if (lo..=hi).contains(&u) {
            let v = p(u);
            if v > best.1 {
                best = (u, v);
            }
        }
    };
    // p'(u) = c1 + 2 c2 u + 3 c3 u^2.
    let (a, b, c) = (3.0 * c3, 2.0 * c2, c1);
    if a.abs() <= 1e-14 * (b.abs() + c.abs()) {
        if b != 0.0 {
            try_u(-c / b);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let q = -0.5 * (b + disc.sqrt().copysign(b));
            try_u(q / a);
            if q != 0.0 {
                try_u(c / q);
            }
        }
    }
    best
}

/// The peak on `[t0, t1]` of a curve whose derivative jumps by `jumps[k]` at `kinks[k]`
/// (sorted, in `[t0, t1)`): the cubic Hermite interpolant of its smooth part (the curve less
/// its kinks' ramps `jump (t - kink)+`) with the ramps added back, a cubic on each piece
/// between kinks. Its error is the smooth part's Hermite error. `(t, value)`.
fn kinked_peak(
    (t0, y0, d0): (f64, f64, f64),
    (t1, y1, d1): (f64, f64, f64),
    kinks: &[f64],
    jumps: &[f64],
    sign: f64,
) -> (f64, f64) {
    kinked_pieces((t0, y0, d0), (t1, y1, d1), kinks, jumps, sign, |_, _, _| {})
}

/// An upper bound of [`kinked_peak`]: the smooth part's Hermite cubic bound (see
/// [`Tracker::push_across`]) plus the largest rise of the kinks' ramps.
fn kinked_bound(
    (t0, y0, d0): (f64, f64, f64),
    (t1, y1, d1): (f64, f64, f64),
    kinks: &[f64],
    jumps: &[f64],
    sign: f64,
) -> f64 {
    let (mut ramps, mut total, mut rise) = (0.0, 0.0, 0.0);
    for (&k, &j) in kinks.iter().zip(jumps) {
        let j = sign * j;
        ramps += j * (t1 - k);
        total += j;
        rise += j.max(0.0) * (t1 - k);
    }
    let (s1, e1) = (y1 - ramps, d1 - total);
    y0.max(s1) + 4.0 / 27.0 * (t1 - t0) * (d0.max(0.0) - e1.min(0.0)) + rise
}

/// [`kinked_peak`], and each piece's own peak: `piece(k, t, value)` for the piece after
/// `k` kinks.
fn kinked_pieces(
    (t0, y0, d0): (f64, f64, f64),
    (t1, y1, d1): (f64, f64, f64),
    kinks: &[f64],
    jumps: &[f64],
    sign: f64,
    mut piece: impl FnMut(usize, f64, f64),
) -> (f64, f64) {
    let h = t1 - t0;
    let ramps: f64 = kinks
        .iter()
        .zip(jumps)
        .map(|(&k, &j)| sign * j * (t1 - k))
        .sum();
    let total: f64 = sign * jumps.iter().sum::<f64>();
    let cubic = hermite_cubic(y0, d0, y1 - ramps, d1 - total, h);
    // On the piece after kinks `..k`, the ramps add `beta u + alpha`.
    let (mut beta, mut alpha) = (0.0, 0.0);
    let mut lo = 0.0;
    let mut best = (t0, f64::NEG_INFINITY);
    for k in 0..=kinks.len() {
        let hi = kinks.get(k).map_or(1.0, |&t| ((t - t0) / h).clamp(lo, 1.0));
        let (u, v) = cubic_peak(cubic, beta, lo, hi);
        piece(k, t0 + u * h, v + alpha);
        if v + alpha > best.1 {
            best = (t0 + u * h, v + alpha);
        }
        if let (Some(&t), Some(&j)) = (kinks.get(k), jumps.get(k)) {
            beta += sign * j * h;
            alpha -= sign * j * (t - t0);
        }
        lo = hi;
    }
    best
}

/// `(y, y', y'')` at `t` from a candidate's context (what the caller needs to evaluate the
/// closed form inside the candidate's interval): `eval(context, t0, t)`.
pub(super) type ExactEval<'a, C> = dyn FnMut(&C, f64, f64) -> (f64, f64, f64) + 'a;

/// How far a maximum is refined: its time to `time`, and the last Newton step, once shorter
/// than `radius`, taken on the curve's local quadratic (the exact value, slope and curvature
/// at the last evaluation) instead of evaluating the closed form again.
///
/// With `radius = r / omega` (`omega` the fastest mode), the quadratic's error at the step's
/// end is below `|y'''| radius^3 / 6`, about `r^3 / 6` of the fastest component's amplitude
/// ([`Tolerance::new`] takes `r` = 1e-4: 2e-13), and the step's own error below
/// `r radius / 2`, far within `time`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Tolerance {
    pub(super) time: f64,
    pub(super) radius: f64,
}

impl Tolerance {
    /// Times to `time`, quadratic last steps within `1e-4 / omega`.
    pub(super) fn new(time: f64, omega: f64) -> Tolerance {
        let radius = if omega > 0.0 { 1e-4 / omega } else { 0.0 };
        Tolerance { time, radius }
    }

    /// Times to `time`, every step on the closed form.
    pub(super) fn exact(time: f64) -> Tolerance {
        Tolerance { time, radius: 0.0 }
    }
}

/// A sampled interval that holds a local maximum (the derivative changes sign from + to -),
/// with the caller's context for exact evaluations inside it.
struct Candidate<C> {
    estimate: f64,
    t0: f64,
    t1: f64,
    guess: f64,
    ctx: C,
    /// The kinks of the interval (times where the derivative jumps by `jumps`, in the
    /// curve's own sign), sorted, and the interval's end samples `(t, y, y')` (in the
    /// tracker's sign).
    kinks: Vec<f64>,
    jumps: Vec<f64>,
    ends: [(f64, f64, f64); 2],
}

/// No kinks in any sample's interval.
pub(super) const NO_KINKS: fn(usize) -> (&'static [f64], &'static [f64]) = |_| (&[], &[]);

/// A pair of trackers (a row's maximum and minimum) that passed over blocks on bounds alone
/// ([`Tracker::pair_below`]) and has not taken them yet: its passes are deferred until it
/// next takes samples ([`Tracker::resume_pair`]), so that a row far below its floors costs
/// nothing per block. `samples` the samples passed over, `kink` the first of the row's kinks
/// ([`super::march::Kinks`]) not yet in its ramps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Deferred {
    pub(super) samples: usize,
    pub(super) kink: usize,
}

/// Whether a maximum (sign 1) and a minimum (sign -1) tracker have taken the same samples so
/// far (their differences and ramps then negated exactly), so that a block's differences
/// serve both.
fn in_step<C>(max: &Tracker<C>, min: &Tracker<C>) -> bool {
    max.sign == 1.0
        && min.sign == -1.0
        && min.nring == max.nring
        && min.margin == max.margin
        && min.ramp_rate == -max.ramp_rate
        && min.ramp_offset == -max.ramp_offset
        && min.prev.map(|p| p.0) == max.prev.map(|p| p.0)
}

/// Whether the steps between samples `t` are each as long as the one before (within 1e-6 of
/// it): the block's part of [`Tracker::continues`].
pub(super) fn steady(t: &[f64]) -> bool {
    t.windows(3).all(|w| !off_step(w[2] - w[1], w[1] - w[0]))
}

/// Whether a step `a` differs from the one before, `b`, by more than 1e-6 of itself (not
/// when `b` is NaN: no step before).
fn off_step(a: f64, b: f64) -> bool {
    (a - b).abs() > 1e-6 * a
}

/// A stretch of a block's samples: a run without kinks (taken at once), or one sample whose
/// interval holds kinks (taken alone).
enum Stretch {
    Smooth(std::ops::Range<usize>),
    Kinked(usize),
}

/// The stretches of samples `0..n` in order, `kinked(k)` whether sample `k`'s interval holds
/// kinks.
fn stretches(n: usize, kinked: impl Fn(usize) -> bool) -> impl Iterator<Item = Stretch> {
    let (mut k, mut pending) = (0, None);
    std::iter::from_fn(move || {
        if let Some(i) = pending.take() {
            return Some(Stretch::Kinked(i));
        }
        if k >= n {
            return None;
        }
        let (start, end) = (k, (k..n).find(|&i| kinked(i)).unwrap_or(n));
        k = end + 1;
        if end < n {
            pending = Some(end);
        }
        if end > start {
            Some(Stretch::Smooth(start..end))
        } else {
            pending.take().map(Stretch::Kinked)
        }
    })
}

/// The largest of `sign * v` over `v` (minus infinity for none), four lanes at a time; NaN
/// is passed over, as by [`f64::max`].
fn block_max(v: &[f64], sign: f64) -> f64 {
    let mut lanes = [f64::NEG_INFINITY; 4];
    let mut chunks = v.chunks_exact(4);
    for c in &mut chunks {
        for (l, &x) in lanes.iter_mut().zip(c) {
            *l = l.max(sign * x);
        }
    }
    let rest = chunks
        .remainder()
        .iter()
        .fold(f64::NEG_INFINITY, |m, &x| m.max(sign * x));
    lanes.into_iter().fold(rest, f64::max)
}

/// `(block_max(v, 1.0), block_max(v, -1.0))` in one pass (the same lanes, the same values).
fn block_extremes(v: &[f64]) -> (f64, f64) {
    let (mut hi, mut lo) = ([f64::NEG_INFINITY; 4], [f64::NEG_INFINITY; 4]);
    let mut chunks = v.chunks_exact(4);
    for c in &mut chunks {
        for ((h, l), &x) in hi.iter_mut().zip(lo.iter_mut()).zip(c) {
            *h = h.max(x);
            *l = l.max(-x);
        }
    }
    let rest = chunks.remainder();
    let rest_hi = rest.iter().fold(f64::NEG_INFINITY, |m, &x| m.max(x));
    let rest_lo = rest.iter().fold(f64::NEG_INFINITY, |m, &x| m.max(-x));
    (
        hi.into_iter().fold(rest_hi, f64::max),
        lo.into_iter().fold(rest_lo, f64::max),
    )
}

/// The maximum of a sampled curve `sign * y(t)` whose derivative is known at the samples: every
/// interval where the derivative changes sign from + to - is a candidate, its peak estimated by
/// cubic Hermite interpolation (error `h^4 max|y''''| / 384`, bounded here by the largest fourth
/// difference of the samples); the candidates that could beat the best are then located by a
/// safeguarded Newton iteration on the closed form, to the time tolerance.
pub(super) struct Tracker<C> {
    sign: f64,
    prev: Option<(f64, f64, f64)>,
    best: (f64, f64),
    /// The largest Hermite estimate or sample so far (within the slack of a value the curve
    /// takes: `top - slack` is a lower bound of the maximum).
    top: f64,
    /// The kinks' ramps so far, `sum_k jump_k (t - t_k)` = `ramp_rate t - ramp_offset`: the
    /// fourth differences are those of the curve less its ramps (its smooth part).
    ramp_rate: f64,
    ramp_offset: f64,
    /// The candidate count at which the next pruning happens.
    prune_at: usize,
    ring: [f64; 5],
    nring: usize,
    /// The last interval between samples (NaN before two samples of a phase).
    dt: f64,
    margin: f64,
    candidates: Vec<Candidate<C>>,
}

impl<C: Clone> Tracker<C> {
    /// A tracker of the maximum of `sign * y`.
    pub(super) fn new(sign: f64) -> Self {
        Tracker {
            sign,
            prev: None,
            best: (0.0, f64::NEG_INFINITY),
            top: f64::NEG_INFINITY,
            ramp_rate: 0.0,
            ramp_offset: 0.0,
            prune_at: PRUNE_AT,
            ring: [0.0; 5],
            nring: 0,
            dt: f64::NAN,
            margin: 0.0,
            candidates: Vec::new(),
        }
    }

    /// A change of step length: the fourth differences restart.
    pub(super) fn new_phase(&mut self) {
        self.nring = 0;
        self.dt = f64::NAN;
    }

    /// The Hermite error bound: 16 times the estimate `h^4 |y''''| / 384` from the largest
    /// fourth difference so far.
    fn slack(&self) -> f64 {
        self.margin / 24.0 + 1e-14 * self.top.abs()
    }

    /// An upper estimate of the maximum (of `sign * y`): the largest candidate
    /// estimate or sample, with the same Hermite slack as [`Tracker::finish`] (which refines
    /// no candidate below it).
    pub(super) fn upper(&self) -> f64 {
        self.top + self.slack()
    }

    /// The largest sample so far, `(t, y)` with `y` in the curve's own sign.
    pub(super) fn best(&self) -> (f64, f64) {
        (self.best.0, self.sign * self.best.1)
    }

    /// The largest sample so far (in the curve's own sign): a lower bound of the maximum.
    pub(super) fn best_sample(&self) -> f64 {
        self.best.1
    }

    /// The next sample; `ctx` lets the caller evaluate the curve exactly between the previous
    /// sample and this one.
    pub(super) fn push(&mut self, t: f64, y: f64, dy: f64, ctx: impl FnOnce() -> C) {
        self.push_across(t, y, dy, &[], &[], ctx);
    }

    /// The next sample, the curve's derivative jumping by `jumps[k]` (in the curve's own sign)
    /// at `kinks[k]` (sorted, from the previous sample on, before this one). A kink can make a
    /// peak of an interval whatever the derivative's signs at its ends (at the kink, or on
    /// either side of a dip at one): a kinked interval's peak is estimated from its smooth
    /// part ([`kinked_peak`]), and a candidate is refined piece by piece between its kinks.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn push_across(
        &mut self,
        t: f64,
        y: f64,
        dy: f64,
        kinks: &[f64],
        jumps: &[f64],
        ctx: impl FnOnce() -> C,
    ) {
        let (y, dy) = self.advance(t, y, dy, kinks, jumps);
        // `(estimate, start, guess)`.
        let candidate = match self.prev {
            Some((t0, y0, d0))
                if !kinks.is_empty()
                    && kinked_bound((t0, y0, d0), (t, y, dy), kinks, jumps, self.sign)
                        >= self.top - self.slack() =>
            {
                let ends = ((t0, y0, d0), (t, y, dy));
                let (guess, est) = kinked_peak(ends.0, ends.1, kinks, jumps, self.sign);
                Some((est, t0, guess))
            }
            Some(_) if !kinks.is_empty() => None,
            // The Hermite cubic is at most `max(y0, y1) + 4/27 h (y0' - y1')` (its slope
            // basis functions peak at 4/27): most peaks are dismissed without solving it.
            Some((t0, y0, d0))
                if d0 > 0.0
                    && dy <= 0.0
                    && y0.max(y) + 4.0 / 27.0 * (t - t0) * (d0 - dy) >= self.top - self.slack() =>
            {
                let (u, est) = hermite_peak(y0, d0, y, dy, t - t0);
                Some((est, t0, t0 + u * (t - t0)))
            }
            _ => None,
        };
        if let Some((est, t0, guess)) = candidate {
            let start = self.prev.expect("a candidate has a previous sample");
            self.admit(est, t0, guess, start, (t, y, dy), kinks, jumps, ctx);
        }
        self.prev = Some((t, y, dy));
    }

    /// A candidate of estimate `est` on `[start, end]` (samples `(t, y, y')` in the tracker's
    /// sign), kept if it can hold the maximum: a candidate below the best estimate by more
    /// than the slack cannot, as its peak is at most `est + slack`, the best one's at least
    /// `top - slack`, and the slack only grows.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn admit(
        &mut self,
        est: f64,
        t0: f64,
        guess: f64,
        start: (f64, f64, f64),
        end: (f64, f64, f64),
        kinks: &[f64],
        jumps: &[f64],
        ctx: impl FnOnce() -> C,
    ) {
        if est < self.top - self.slack() {
            return;
        }
        self.top = self.top.max(est);
        self.candidates.push(Candidate {
            estimate: est,
            t0,
            t1: end.0,
            guess,
            ctx: ctx(),
            kinks: kinks.to_vec(),
            jumps: jumps.to_vec(),
            ends: [start, end],
        });
        if self.candidates.len() >= self.prune_at {
            self.prune();
        }
    }

    /// The smooth interval `[start, end]` (no kinks; samples in the tracker's sign): a
    /// candidate where the slope changes sign from + to - and the Hermite cubic's bound
    /// reaches the floor (see [`Tracker::push_across`]).
    #[inline]
    fn consider(&mut self, start: (f64, f64, f64), end: (f64, f64, f64), ctx: impl FnOnce() -> C) {
        let ((t0, y0, d0), (t, y, dy)) = (start, end);
        if d0 > 0.0
            && dy <= 0.0
            && y0.max(y) + 4.0 / 27.0 * (t - t0) * (d0 - dy) >= self.top - self.slack()
        {
            let (u, est) = hermite_peak(y0, d0, y, dy, t - t0);
            self.admit(est, t0, t0 + u * (t - t0), start, end, &[], &[], ctx);
        }
    }

    /// The part of a sample that every sample does, candidate or not: the best sample, the
    /// interval, the kinks' ramps and the fourth differences. Returns `(y, y')` in the
    /// tracker's sign.
    #[inline]
    fn advance(&mut self, t: f64, y: f64, dy: f64, kinks: &[f64], jumps: &[f64]) -> (f64, f64) {
        let (y, dy) = (self.sign * y, self.sign * dy);
        if y > self.best.1 {
            self.best = (t, y);
            self.top = self.top.max(y);
        }
        if let Some((t0, _, _)) = self.prev {
            // Fourth differences need equal intervals (a shorter last step restarts them).
            let dt = t - t0;
            if (dt - self.dt).abs() > 1e-6 * dt {
                self.nring = 0;
            }
            self.dt = dt;
        }
        for (&k, &j) in kinks.iter().zip(jumps) {
            self.ramp_rate += self.sign * j;
            self.ramp_offset += self.sign * j * k;
        }
        let r = &mut self.ring;
        let smooth = y - (self.ramp_rate * t - self.ramp_offset);
        (r[0], r[1], r[2], r[3], r[4]) = (r[1], r[2], r[3], r[4], smooth);
        self.nring += 1;
        if self.nring >= 5 {
            let r = &self.ring;
            let d4 = r[4] - 4.0 * r[3] + 6.0 * r[2] - 4.0 * r[1] + r[0];
            self.margin = self.margin.max(d4.abs());
        }
        (y, dy)
    }

    /// The samples `(t[k], y[k], dy[k])` in order, as [`Tracker::push`] one by one (the same
    /// state after them), `ctx(k)` the context of sample `k`: the fourth differences over
    /// the block first, then the best sample and the candidates (only where the slope
    /// changes sign), so that the common work of a block is a few tight passes.
    pub(super) fn push_block(
        &mut self,
        t: &[f64],
        y: &[f64],
        dy: &[f64],
        ctx: impl Fn(usize) -> C,
    ) {
        let mut d4 = [0.0; BLOCK_MOST];
        let mut ring = [0.0; BLOCK_MOST + 4];
        if self
            .differences(t, y, &NO_KINKS, &mut ring, &mut d4)
            .is_none()
        {
            for k in 0..t.len() {
                self.push_across(t[k], y[k], dy[k], &[], &[], || ctx(k));
            }
            return;
        }
        let d4max = block_max(&d4[..t.len()], 1.0);
        let top = block_max(y, self.sign);
        self.scan_block(t, y, dy, &ring, d4max, top, &ctx);
    }

    /// The maximum (`max`, of sign 1) and the minimum (`min`, of sign -1) of one curve, both
    /// fed the same samples: [`Tracker::push_block`] on each, their fourth differences (those
    /// of `-y` are those of `y` negated, exactly) computed once.
    pub(super) fn push_pair_block(
        max: &mut Tracker<C>,
        min: &mut Tracker<C>,
        t: &[f64],
        y: &[f64],
        dy: &[f64],
        ctx: impl Fn(usize) -> C,
    ) {
        let synced = in_step(max, min);
        let mut d4 = [0.0; BLOCK_MOST];
        let mut ring = [0.0; BLOCK_MOST + 4];
        if !(synced
            && max
                .differences(t, y, &NO_KINKS, &mut ring, &mut d4)
                .is_some())
        {
            max.push_block(t, y, dy, &ctx);
            min.push_block(t, y, dy, &ctx);
            return;
        }
        // The fourth differences' largest and the block's extremes, once for both sides.
        let d4max = block_max(&d4[..t.len()], 1.0);
        let (top, bottom) = block_extremes(y);
        max.scan_block(t, y, dy, &ring, d4max, top, &ctx);
        min.scan_block(t, y, dy, &ring, d4max, bottom, &ctx);
    }

    /// [`Tracker::push_pair_block`] with the kinks of each sample's interval, as
    /// [`Tracker::push_block_across`].
    pub(super) fn push_pair_block_across<'k>(
        max: &mut Tracker<C>,
        min: &mut Tracker<C>,
        t: &[f64],
        y: &[f64],
        dy: &[f64],
        kinks: impl Fn(usize) -> (&'k [f64], &'k [f64]),
        ctx: impl Fn(usize) -> C,
    ) {
        for stretch in stretches(t.len(), |i| !kinks(i).0.is_empty()) {
            match stretch {
                Stretch::Smooth(r) => {
                    let k = r.start;
                    let c = |i: usize| ctx(k + i);
                    Tracker::push_pair_block(max, min, &t[r.clone()], &y[r.clone()], &dy[r], c);
                }
                Stretch::Kinked(k) => {
                    let (at, jumps) = kinks(k);
                    for tr in [&mut *max, &mut *min] {
                        tr.push_across(t[k], y[k], dy[k], at, jumps, || ctx(k));
                    }
                }
            }
        }
    }

    /// The smooth part's values in the curve's own sign (the ring's last four first: the
    /// samples less the kinks' ramps as they accumulate, `kinks(k)` as
    /// [`Tracker::push_across`]'s) and the magnitude of each sample's fourth difference (0
    /// where the samples one by one would not take one: the first four of a phase), with the
    /// ramps after the block, `(rate, offset)` in the curve's own sign; `None` (nothing
    /// computed) where the differences would restart (a first sample, a change of interval)
    /// or the block is longer than [`BLOCK_MOST`].
    fn differences<'k>(
        &self,
        t: &[f64],
        y: &[f64],
        kinks: &impl Fn(usize) -> (&'k [f64], &'k [f64]),
        ring: &mut [f64; BLOCK_MOST + 4],
        d4: &mut [f64; BLOCK_MOST],
    ) -> Option<(f64, f64)> {
        if !self.continues(t) {
            return None;
        }
        let n = t.len();
        // The tracker's own values are `sign` times these (`sign` = +-1: exactly).
        let s = self.sign;
        for (r, &own) in ring.iter_mut().zip(&self.ring[1..]) {
            *r = s * own;
        }
        let (mut rate, mut offset) = (self.ramp_rate, self.ramp_offset);
        for k in 0..n {
            let (at, jumps) = kinks(k);
            for (&kt, &j) in at.iter().zip(jumps) {
                rate += s * j;
                offset += s * j * kt;
            }
            ring[k + 4] = s * (s * y[k] - (rate * t[k] - offset));
        }
        for k in 0..n {
            let r = &ring[k..k + 5];
            d4[k] = (r[4] - 4.0 * r[3] + 6.0 * r[2] - 4.0 * r[1] + r[0]).abs();
        }
        for v in d4.iter_mut().take(4usize.saturating_sub(self.nring)) {
            *v = 0.0;
        }
        Some((s * rate, s * offset))
    }

    /// Whether a block at times `t` continues the fourth differences (see
    /// [`Tracker::differences`]): a sample before it, at most [`BLOCK_MOST`] samples, and
    /// steps as long as the last one.
    fn continues(&self, t: &[f64]) -> bool {
        self.continues_steady(t, steady(t))
    }

    /// [`Tracker::continues`] where `steady` is [`steady`]`(t)`, known for the block.
    fn continues_steady(&self, t: &[f64], steady: bool) -> bool {
        self.continues_after(t, steady, None)
    }

    /// [`Tracker::continues_steady`] after the sample at time `after.0`, the step `after.1`
    /// before it (a [`Deferred`] pair's last sample passed over), or the tracker's own.
    fn continues_after(&self, t: &[f64], steady: bool, after: Option<(f64, f64)>) -> bool {
        let Some((tp, dt)) = after.or(self.prev.map(|p| (p.0, self.dt))) else {
            return false;
        };
        if t.is_empty() || t.len() > BLOCK_MOST {
            return false;
        }
        let step = t[0] - tp;
        let next = t.get(1).map_or(step, |t1| t1 - t[0]);
        steady && !off_step(step, dt) && !off_step(next, step)
    }

    /// Whether both sides of a row may pass over a block at times `t` on a bound alone,
    /// before its samples are computed: `bound` the bounds of `y` and of `-y` over the
    /// block's intervals (the previous sample's included), below each side's floor (in that
    /// side's sign) with the slack that
    /// [`Tracker::push_pair_block_above`] adds. Such a block is then taken by
    /// [`Tracker::skip_pair_block`].
    /// `steady` is [`steady`]`(t)`, the same for every row of the block.
    /// A pair that may be [`Deferred`] continues `after` the time of the last sample it passed
    /// over, the step before it (without, from its own last sample and step).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn pair_below(
        max: &Self,
        min: &Self,
        t: &[f64],
        steady: bool,
        bound: [f64; 2],
        floors: [f64; 2],
        after: Option<(f64, f64)>,
    ) -> bool {
        in_step(max, min)
            && max.continues_after(t, steady, after)
            && [(max, bound[0], floors[0]), (min, bound[1], floors[1])]
                .iter()
                .all(|(tr, bound, floor)| {
                    bound + tr.margin / 24.0 + 1e-14 * tr.top.abs().max(bound.abs()) < *floor
                })
    }

    /// A pair [`Deferred`] over `passed` samples brought up to date, as
    /// [`Tracker::skip_pair_block`] of each block it passed over would have left it: `t` and
    /// `y` the times and values of the last `min(5, passed)` of those samples, `dy_last` the
    /// last one's slope, `dt` the step before it; `before` the kinks of the samples passed over
    /// before these (times and jumps, from the pair's last own sample on), `kinks(k)` those of
    /// sample `k`'s interval. The ramps take the same kinks in the same order, and the ring
    /// the same values, as the blocks' passes one by one (bit for bit).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn resume_pair<'k>(
        max: &mut Self,
        min: &mut Self,
        passed: usize,
        t: &[f64],
        y: &[f64],
        dy_last: f64,
        dt: f64,
        (at, jumps): (&'k [f64], &'k [f64]),
        kinks: impl Fn(usize) -> (&'k [f64], &'k [f64]),
    ) {
        for tr in [max, min] {
            let before = at.iter().copied().zip(jumps.iter().copied());
            tr.pass_over(passed, t, y, dy_last, dt, before, &kinks);
        }
    }

    /// The state of a side that passed over `passed` samples (apart from the margin, the
    /// best sample and the candidates, which only samples taken change): the ramps after the
    /// kinks `before` (in order, in the curve's own sign), then the ring's smooth values of the
    /// last `min(5, passed)` samples, times `t` and values `y` (each after the kinks
    /// `kinks(k)` of its interval, as `differences` and `close_block` keep them), the count,
    /// the step `dt` before the last sample and the last sample (slope `dy_last`).
    #[allow(clippy::too_many_arguments)]
    fn pass_over<'k>(
        &mut self,
        passed: usize,
        t: &[f64],
        y: &[f64],
        dy_last: f64,
        dt: f64,
        before: impl Iterator<Item = (f64, f64)>,
        kinks: &impl Fn(usize) -> (&'k [f64], &'k [f64]),
    ) {
        let (w, s) = (t.len(), self.sign);
        debug_assert!(w == passed.min(5) && w > 0 && y.len() == w);
        let (mut rate, mut offset) = (self.ramp_rate, self.ramp_offset);
        for (kt, j) in before {
            rate += s * j;
            offset += s * j * kt;
        }
        // The ring's last four, then the window's smooth values: entry `w - 1 + i` of the
        // whole sequence is the ring's `i`.
        let mut seq = [0.0; 9];
        seq[..4].copy_from_slice(&self.ring[1..]);
        for k in 0..w {
            let (at, jumps) = kinks(k);
            for (&kt, &j) in at.iter().zip(jumps) {
                rate += s * j;
                offset += s * j * kt;
            }
            seq[4 + k] = s * y[k] - (rate * t[k] - offset);
        }
        (self.ramp_rate, self.ramp_offset) = (rate, offset);
        for i in 0..5 {
            self.ring[i] = seq[w - 1 + i];
        }
        self.nring += passed;
        self.dt = dt;
        self.prev = Some((t[w - 1], s * y[w - 1], s * dy_last));
    }

    /// A block that both sides pass over ([`Tracker::pair_below`]), from its last samples
    /// only: `tail` the values of the last `min(5, n)` samples, `dy_last` the last slope (in
    /// the curve's own sign) and `kinks(k)` the kinks before sample `k` (as
    /// [`Tracker::push_pair_block_above`] takes them). The state after it is that of a side
    /// passed over in [`Tracker::push_pair_block_above`] (the ring of smooth values, the
    /// kinks' ramps, the last sample), except the margin: the block's fourth differences are
    /// not known, and only the blocks that may hold an extreme bound the error of its
    /// candidates.
    pub(super) fn skip_pair_block<'k>(
        max: &mut Self,
        min: &mut Self,
        t: &[f64],
        tail: &[f64],
        dy_last: f64,
        kinks: impl Fn(usize) -> (&'k [f64], &'k [f64]),
    ) {
        // Without kinks in the block the ramps stay, and only the tail is read.
        let kinked = (0..t.len()).any(|k| !kinks(k).0.is_empty());
        let (n, w) = (t.len(), tail.len());
        debug_assert_eq!(w, n.min(5));
        let from = n - w;
        let window = |k: usize| if kinked { kinks(from + k) } else { NO_KINKS(k) };
        for tr in [max, min] {
            let dt = tr.last_interval(t);
            let before = (0..if kinked { from } else { 0 }).flat_map(|k| {
                let (at, jumps) = kinks(k);
                at.iter().copied().zip(jumps.iter().copied())
            });
            tr.pass_over(n, &t[from..], tail, dy_last, dt, before, &window);
        }
    }

    /// The count, the last interval and the last sample after a block at times `t` whose
    /// last value and slope are `y_last`, `dy_last` (in the curve's own sign).
    fn finish_block(&mut self, t: &[f64], y_last: f64, dy_last: f64) {
        let (n, s) = (t.len(), self.sign);
        self.nring += n;
        self.dt = self.last_interval(t);
        self.prev = Some((t[n - 1], s * y_last, s * dy_last));
    }

    /// The interval before the last of a block's samples at times `t` (from the previous
    /// sample for a block of one).
    fn last_interval(&self, t: &[f64]) -> f64 {
        match t {
            [.., a, b] => b - a,
            _ => t[0] - self.prev.expect("a block continues a sample").0,
        }
    }

    /// The state after a block whose [`Tracker::differences`] are `ring` (in the curve's own
    /// sign), apart from the best sample, the candidates, the margin and the ramps: the last
    /// five smooth values, the count, the last interval and the last sample.
    fn close_block(&mut self, t: &[f64], y: &[f64], dy: &[f64], ring: &[f64; BLOCK_MOST + 4]) {
        let (n, s) = (t.len(), self.sign);
        for i in 0..5 {
            self.ring[i] = s * ring[n - 1 + i];
        }
        self.finish_block(t, y[n - 1], dy[n - 1]);
    }

    /// The maximum (`max`, sign 1) and minimum (`min`, sign -1) of a row whose extremes
    /// count only above `floors` (in each tracker's sign; see
    /// [`super::sections::Bounds::floor`]: an envelope's extremes so far): as
    /// [`Tracker::push_pair_block_across`], but a side whose block provably stays below its
    /// floor (every sample, and every interval's Hermite bound with its slack and the kinks'
    /// rise) takes neither candidates nor a best sample, only the block's differences and
    /// its last sample. That side's extreme is then not the crossing's own, which only an
    /// envelope that never takes it may ask for.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn push_pair_block_above<'k>(
        max: &mut Tracker<C>,
        min: &mut Tracker<C>,
        t: &[f64],
        y: &[f64],
        dy: &[f64],
        kinks: impl Fn(usize) -> (&'k [f64], &'k [f64]),
        floors: [f64; 2],
        ctx: impl Fn(usize) -> C,
    ) {
        // Without floors (a single crossing's) every side takes the block (before any
        // scratch is set up: its zeros are a thousand bytes).
        if !(in_step(max, min) && floors.iter().any(|f| *f > f64::NEG_INFINITY)) {
            return Tracker::push_pair_block_across(max, min, t, y, dy, kinks, ctx);
        }
        let mut d4 = [0.0; BLOCK_MOST];
        let mut ring = [0.0; BLOCK_MOST + 4];
        let ramps = max.differences(t, y, &kinks, &mut ring, &mut d4);
        let (Some((rate, offset)), Some((tp, yp, dp))) = (ramps, max.prev) else {
            return Tracker::push_pair_block_across(max, min, t, y, dy, kinks, ctx);
        };
        let n = t.len();
        let margin = max.margin.max(block_max(&d4[..n], 1.0));
        // The block's extremes with the previous sample (the first interval's start), its
        // slopes' and its longest interval; the kinks' largest rise.
        let (mut ymax, mut ymin, mut dmax, mut dmin, mut h, mut jumps) =
            (yp, yp, dp, dp, t[0] - tp, 0.0);
        for k in 0..n {
            ymax = ymax.max(y[k]);
            ymin = ymin.min(y[k]);
            dmax = dmax.max(dy[k]);
            dmin = dmin.min(dy[k]);
            if k > 0 {
                h = h.max(t[k] - t[k - 1]);
            }
            jumps += kinks(k).1.iter().map(|j| j.abs()).sum::<f64>();
        }
        let rise = 4.0 / 27.0 * h * (dmax.max(0.0) - dmin.min(0.0)) + h * jumps;
        for (tr, top, floor) in [(&mut *max, ymax, floors[0]), (&mut *min, -ymin, floors[1])] {
            let slack = margin / 24.0 + 1e-14 * tr.top.abs().max(top.abs());
            if top + rise + slack < floor {
                tr.close_block(t, y, dy, &ring);
                tr.margin = margin;
                (tr.ramp_rate, tr.ramp_offset) = (tr.sign * rate, tr.sign * offset);
            } else {
                tr.push_block_across(t, y, dy, &kinks, &ctx);
            }
        }
    }

    /// A block whose [`Tracker::differences`] are `ring` (in the curve's own sign), the
    /// largest of their fourth differences `d4max` and its largest sample in the tracker's sign
    /// `top` ([`block_max`], computed once for a pair's two sides): the candidates in order (only where the slope changes sign from + to -), then the
    /// block's best sample and largest difference at once, and the state after the block.
    /// Each candidate meets the block's lowest floor (the top before the block, the slack
    /// after it): every candidate the samples one by one would keep is kept, and a few more
    /// that [`Tracker::finish`] then passes over (it refines against the final floor).
    #[allow(clippy::too_many_arguments)]
    fn scan_block(
        &mut self,
        t: &[f64],
        y: &[f64],
        dy: &[f64],
        ring: &[f64; BLOCK_MOST + 4],
        d4max: f64,
        top: f64,
        ctx: &impl Fn(usize) -> C,
    ) {
        let n = t.len();
        let s = self.sign;
        let first = self.prev.expect("a block continues a sample");
        // The intervals that may hold a candidate (`BLOCK_MOST` <= 64 bits).
        let mut changes = 0u64;
        let mut d0 = first.2;
        for (k, &d) in dy.iter().enumerate() {
            let dk = s * d;
            changes |= u64::from(d0 > 0.0 && dk <= 0.0) << k;
            d0 = dk;
        }
        self.margin = self.margin.max(d4max);
        while changes != 0 {
            let k = changes.trailing_zeros() as usize;
            changes &= changes - 1;
            let start = if k == 0 {
                first
            } else {
                (t[k - 1], s * y[k - 1], s * dy[k - 1])
            };
            self.consider(start, (t[k], s * y[k], s * dy[k]), || ctx(k));
        }
        // The block's largest sample (`top`: its first occurrence, as one by one).
        if top > self.best.1 {
            let i = (0..n).position(|i| s * y[i] == top).unwrap_or(0);
            self.best = (t[i], top);
            self.top = self.top.max(top);
        }
        self.close_block(t, y, dy, ring);
    }

    /// [`Tracker::push_block`] with the kinks of each sample's interval, `kinks(k)` as
    /// [`Tracker::push_across`]'s (a sample with kinks is taken alone).
    pub(super) fn push_block_across<'k>(
        &mut self,
        t: &[f64],
        y: &[f64],
        dy: &[f64],
        kinks: impl Fn(usize) -> (&'k [f64], &'k [f64]),
        ctx: impl Fn(usize) -> C,
    ) {
        for stretch in stretches(t.len(), |i| !kinks(i).0.is_empty()) {
            match stretch {
                Stretch::Smooth(r) => {
                    let k = r.start;
                    self.push_block(&t[r.clone()], &y[r.clone()], &dy[r], |i| ctx(k + i));
                }
                Stretch::Kinked(k) => {
                    let (at, jumps) = kinks(k);
                    self.push_across(t[k], y[k], dy[k], at, jumps, || ctx(k));
                }
            }
        }
    }

    /// Drops the candidates that can no longer hold the maximum, and the lowest beyond
    /// [`MOST_CANDIDATES`].
    fn prune(&mut self) {
        let floor = self.top - self.slack();
        self.candidates.retain(|c| c.estimate >= floor);
        if self.candidates.len() > MOST_CANDIDATES {
            self.candidates
                .sort_unstable_by(|a, b| b.estimate.total_cmp(&a.estimate));
            self.candidates.truncate(MOST_CANDIDATES);
        }
        self.prune_at = (2 * self.candidates.len()).max(PRUNE_AT);
    }

    /// The maximum `(t, y)` (in the curve's own sign), with `eval(ctx, t0, t)` returning
    /// `(y, y', y'')` at `t` from the context of the candidate starting at `t0`.
    pub(super) fn finish(mut self, eval: &mut ExactEval<'_, C>, tol: Tolerance) -> (f64, f64) {
        let top = self.top;
        let slack = self.slack();
        self.candidates
            .sort_by(|a, b| b.estimate.total_cmp(&a.estimate));
        let mut best = self.best;
        for c in &self.candidates {
            if c.estimate < top - slack || c.estimate < best.1 - slack {
                continue;
            }
            let r = if c.kinks.is_empty() {
                refine(c, c.t0, c.t1, c.guess, self.sign, eval, tol)
            } else {
                refine_kinked(c, self.sign, eval, tol, best.1 - slack)
            };
            if r.1 > best.1 {
                best = r;
            }
        }
        (best.0, self.sign * best.1)
    }
}

/// The maximum over a kinked candidate, on the pieces between its ends and its kinks whose
/// estimated peaks ([`kinked_pieces`]) reach `floor`: the larger end of the piece (the curve is
/// continuous, so a kink's value is the limit of both sides), or the peak inside when the
/// derivative changes sign from + to - over the piece.
fn refine_kinked<C>(
    c: &Candidate<C>,
    sign: f64,
    eval: &mut ExactEval<'_, C>,
    tol: Tolerance,
    floor: f64,
) -> (f64, f64) {
    let mut worth = vec![false; c.kinks.len() + 1];
    kinked_pieces(c.ends[0], c.ends[1], &c.kinks, &c.jumps, sign, |k, _, v| {
        worth[k] = v >= floor;
    });
    let mut best = (c.t0, f64::NEG_INFINITY);
    for (k, _) in worth.iter().enumerate().filter(|w| *w.1) {
        let a = if k == 0 { c.t0 } else { c.kinks[k - 1] };
        let b = c.kinks.get(k).copied().unwrap_or(c.t1);
        if b <= a {
            continue;
        }
        // Just inside the piece, so that each side's derivative is its own.
        let eps = tol.time.min(0.25 * (b - a));
        let (ya, da, _) = eval(&c.ctx, c.t0, a + eps);
        let (yb, db, _) = eval(&c.ctx, c.t0, b - eps);
        let (ya, da, yb, db) = (sign * ya, sign * da, sign * yb, sign * db);
        for (t, y) in [(a, ya), (b, yb)] {
            if y > best.1 {
                best = (t, y);
            }
        }
        if da > 0.0 && db <= 0.0 {
            let (u, _) = hermite_peak(ya, da, yb, db, b - a - 2.0 * eps);
            let guess = a + eps + u * (b - a - 2.0 * eps);
            let r = refine(c, a + eps, b - eps, guess, sign, eval, tol);
            if r.1 > best.1 {
                best = r;
            }
        }
    }
    best
}

/// Safeguarded Newton on `y'` in `[lo, hi]` (`y'(lo) > 0 >= y'(hi)`), from `guess` (the
/// Hermite peak).
fn refine<C>(
    c: &Candidate<C>,
    mut lo: f64,
    mut hi: f64,
    guess: f64,
    sign: f64,
    eval: &mut ExactEval<'_, C>,
    tol: Tolerance,
) -> (f64, f64) {
    let mut t = guess;
    let mut best = (t, f64::NEG_INFINITY);
    for _ in 0..100 {
        let (y, d1, d2) = eval(&c.ctx, c.t0, t);
        let (y, d1, d2) = (sign * y, sign * d1, sign * d2);
        if y > best.1 {
            best = (t, y);
        }
        if d1 > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let newton = t - d1 / d2;
        let inside = d2 < 0.0 && newton > lo && newton < hi;
        if inside && (newton - t).abs() <= tol.radius {
            // The last step on the local quadratic (see `Tolerance`).
            let peak = y - 0.5 * d1 * d1 / d2;
            if peak > best.1 {
                best = (newton, peak);
            }
            break;
        }
        let next = if inside { newton } else { 0.5 * (lo + hi) };
        if (next - t).abs() <= tol.time || hi - lo <= tol.time {
            break;
        }
        t = next;
    }
    best
}

/// Brent's minimisation of `f` on `[a, b]` to the absolute tolerance `tol` in the abscissa.
pub(crate) fn brent_min(f: &mut dyn FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, f64) {
    const CGOLD: f64 = 0.381_966_011_250_105_1;
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x = a + CGOLD * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e): (f64, f64) = (0.0, 0.0);
    for _ in 0..200 {
        let xm = 0.5 * (a + b);
        let tol1 = tol + 1e-15 * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let etemp = e;
            e = d;
            if !(p.abs() >= (0.5 * q * etemp).abs() || p <= q * (a - x) || p >= q * (b - x)) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

/// The true maximum of a smooth curve sampled at `ts` (values `ys`), `f` evaluating it anywhere:
/// every sampled local maximum that could exceed the best sample (by the largest second
/// difference of the samples, an upper bound of the rise between samples of a curve resolved
/// by the grid) is refined by Brent's method between its neighbours, and the endpoints are
/// candidates too.
pub(super) fn true_max(
    ts: &[f64],
    ys: &[f64],
    f: &mut dyn FnMut(f64) -> f64,
    tol: f64,
) -> (f64, f64) {
    search_max(ts, ys, f, tol, None)
}

/// The breaks of a curve (sorted positions) with its one-sided limits there, `limit(k, left)`
/// as [`broken_max`] takes them.
pub(super) type Breaks<'a> = (&'a [f64], &'a mut dyn FnMut(usize, bool) -> f64);

/// [`true_max`] of a curve whose breaks (an axle over a kink or a jump of the line) are too
/// dense for [`broken_max`], as a train's are. A candidate's bracket then holds several
/// breaks, so several peaks, and Brent's method would converge to one of them, not always the
/// highest (on the paper's bridge an HSLM train's sagging moment came out 0.2 % low). So every
/// break in every candidate's bracket is evaluated, both its limits (a peak at a break is
/// then found exactly wherever it falls), and in the best candidates' brackets each smooth
/// piece between two breaks is searched for a peak of its own above its ends
/// ([`piece_peak`]: a smooth peak between breaks, which Brent's method once missed by 8e-5
/// on the same bridge); Brent's method refines only the brackets without a break inside. The
/// largest of all is the maximum.
pub(super) fn true_max_with_breaks(
    ts: &[f64],
    ys: &[f64],
    f: &mut dyn FnMut(f64) -> f64,
    tol: f64,
    breaks: Breaks<'_>,
) -> (f64, f64) {
    search_max(ts, ys, f, tol, Some(breaks))
}

fn search_max(
    ts: &[f64],
    ys: &[f64],
    f: &mut dyn FnMut(f64) -> f64,
    tol: f64,
    mut breaks: Option<Breaks<'_>>,
) -> (f64, f64) {
    let n = ys.len();
    let mut bj = 0;
    for j in 1..n {
        if ys[j] > ys[bj] {
            bj = j;
        }
    }
    let mut best = (ts[bj], ys[bj]);
    if n < 2 {
        return best;
    }
    let mut margin: f64 = 0.0;
    for j in 1..n - 1 {
        margin = margin.max((ys[j + 1] - 2.0 * ys[j] + ys[j - 1]).abs());
    }
    let mut cands: Vec<(f64, usize)> = Vec::new();
    for j in 0..n {
        let left = j == 0 || ys[j] >= ys[j - 1];
        let right = j == n - 1 || ys[j] >= ys[j + 1];
        if left && right && ys[j] >= best.1 - margin {
            // Parabolic estimate of the peak, for ordering.
            let est = if j > 0 && j < n - 1 {
                let d2 = 2.0 * ys[j] - ys[j - 1] - ys[j + 1];
                let d1 = ys[j + 1] - ys[j - 1];
                if d2 > 0.0 {
                    ys[j] + d1 * d1 / (8.0 * d2)
                } else {
                    ys[j]
                }
            } else {
                ys[j]
            };
            cands.push((est, j));
        }
    }
    cands.sort_by(|a, b| b.0.total_cmp(&a.0));
    let bracket = |j: usize| (ts[j.saturating_sub(1)], ts[(j + 1).min(n - 1)]);
    // With breaks, a candidate below the best so far by more than twice the largest second
    // difference about it (the samples `j - 2 ..= j + 2`, which see every kink and jump of
    // its bracket: a kink's rise above the samples is at most half its second difference, a
    // jump's limit above them at most its second difference) holds nothing above it.
    let d2 = |k: usize| {
        if k >= 1 && k + 1 < n {
            (ys[k + 1] - 2.0 * ys[k] + ys[k - 1]).abs()
        } else {
            0.0
        }
    };
    let below = |j: usize, best: f64| {
        let local = d2(j.saturating_sub(1)).max(d2(j)).max(d2(j + 1));
        ys[j] + 2.0 * local < best
    };
    // With breaks, every candidate's breaks (a periodic train's curve has many peaks of
    // nearly the same height, more than Brent's method refines).
    if let Some((at, limit)) = &mut breaks {
        for &(_, j) in &cands {
            if below(j, best.1) {
                continue;
            }
            let (a, b) = bracket(j);
            let (lo, hi) = (
                at.partition_point(|&x| x < a),
                at.partition_point(|&x| x <= b),
            );
            for k in lo..hi {
                for left in [true, false] {
                    let v = limit(k, left);
                    if v > best.1 {
                        best = (at[k], v);
                    }
                }
            }
        }
    }
    cands.truncate(MAX_CANDIDATES);
    for &(_, j) in &cands {
        let (a, b) = bracket(j);
        let inner = match &breaks {
            Some((at, _)) => at.partition_point(|&x| x <= a)..at.partition_point(|&x| x < b),
            None => 0..0,
        };
        if breaks.is_some() && below(j, best.1) {
            continue;
        }
        let Some((at, limit)) = breaks.as_mut().filter(|_| !inner.is_empty()) else {
            // A smooth bracket: Brent's method.
            let (t, negv) = brent_min(&mut |t| -f(t), a, b, tol);
            if -negv > best.1 {
                best = (t, -negv);
            }
            continue;
        };
        // A bracket with breaks inside: its peaks at the breaks are their limits (taken
        // above); each smooth piece between them holds at most a smooth peak of its own
        // ([`piece_peak`], from the bracket's sample there, else the piece's middle). Brent's
        // method would converge on one kinked peak, in some 35 evaluations.
        let mut c = (a, ys[j.saturating_sub(1)]);
        for k in inner.map(Some).chain([None]) {
            let d = match k {
                Some(k) => (at[k], limit(k, true)),
                None => (b, ys[(j + 1).min(n - 1)]),
            };
            if d.0 - c.0 > 4.0 * tol {
                let seed = if ts[j] > c.0 && ts[j] < d.0 {
                    (ts[j], ys[j])
                } else {
                    let m = 0.5 * (c.0 + d.0);
                    (m, f(m))
                };
                if let Some((t, y)) = piece_peak(f, c, seed, d, tol)
                    && y > best.1
                {
                    best = (t, y);
                }
            }
            if let Some(k) = k {
                c = (at[k], limit(k, false));
            }
        }
    }
    best
}

/// The highest smooth peak inside a piece `[c, d]` of a curve between two of its breaks
/// that rises above the piece's ends, if any, from the ends and a point `s` inside (each
/// `(abscissa, value)`, evaluated): where `s` is above both ends, [`parabolic_max`] from the
/// three; otherwise, from each end not below `s`, a probe a ten-thousandth of the piece
/// inside: where the curve rises there, [`parabolic_max`] between that end and `s` from the
/// probe (a peak within the probe's distance of an end is above it by less than the
/// curvature times that distance squared). The piece's ends are not evaluated again (they
/// may be limits).
fn piece_peak(
    f: &mut dyn FnMut(f64) -> f64,
    c: (f64, f64),
    s: (f64, f64),
    d: (f64, f64),
    tol: f64,
) -> Option<(f64, f64)> {
    if s.1 > c.1.max(d.1) {
        return Some(parabolic_max(f, c, s, d, tol));
    }
    let delta = (1e-4 * (d.0 - c.0)).max(tol);
    let mut best: Option<(f64, f64)> = None;
    for (e, inward) in [(c, 1.0), (d, -1.0)] {
        let x = e.0 + inward * delta;
        // Not below `s`, and the probe strictly between the end and `s`.
        if e.1 < s.1 || (x - e.0) * (s.0 - x) <= 0.0 {
            continue;
        }
        let p = (x, f(x));
        if p.1 > e.1 {
            let m = if inward > 0.0 {
                parabolic_max(f, e, p, s, tol)
            } else {
                parabolic_max(f, s, p, e, tol)
            };
            if best.is_none_or(|b| m.1 > b.1) {
                best = Some(m);
            }
        }
    }
    best
}

/// The maximum of a smooth `f` bracketed by three points already evaluated, `a < x < b`
/// with `f(x) >= f(a), f(b)` (`(abscissa, value)` each): successive parabolic interpolation
/// within the bracket, the vertex moved at least `tol` from the best point (a step within
/// the values' rounding otherwise changes nothing), bisecting the larger side of the bracket
/// when two steps have not halved it, until the bracket is `4 tol` long: its best point is
/// then within `2 tol` of a local maximum of the values. The bracket's ends are not
/// evaluated again (they may be a piece's ends, evaluated as limits).
fn parabolic_max(
    f: &mut dyn FnMut(f64) -> f64,
    (mut a, mut fa): (f64, f64),
    (mut x, mut fx): (f64, f64),
    (mut b, mut fb): (f64, f64),
    tol: f64,
) -> (f64, f64) {
    let mut lengths = [f64::INFINITY; 2];
    let mut step = b - a;
    for _ in 0..100 {
        let len = b - a;
        // Done when the bracket is that short, or when its ends are within the rounding of
        // the values of the best point: no value can then place the peak any closer.
        let flat = 8.0 * f64::EPSILON * fx.abs();
        if len <= 4.0 * tol || (fx - fa <= flat && fx - fb <= flat) {
            break;
        }
        let stalled = len > 0.5 * lengths[0];
        lengths = [lengths[1], len];
        let (da, db) = (x - a, b - x);
        let far = da.max(db);
        let toward = |d: f64| if db > da { x + d } else { x - d };
        let mut u = if stalled {
            // The steps have converged on one side: probe the far side just beyond the last
            // step (the peak is within about it of the best point), or halve it.
            toward((2.0 * step).max(tol).min(0.5 * far))
        } else {
            // The vertex of the parabola through the bracket and its best point.
            let (p, q) = ((fx - fb) * da, (fx - fa) * db);
            let den = p + q;
            if den > 0.0 {
                x - 0.5 * (p * da - q * db) / den
            } else {
                toward(0.5 * far)
            }
        };
        // At least `tol` from the best point and within the bracket.
        if (u - x).abs() < tol {
            u = toward(tol);
        }
        u = u.clamp(a + 0.5 * tol, b - 0.5 * tol);
        step = (u - x).abs();
        let fu = f(u);
        if fu > fx {
            if u > x {
                (a, fa) = (x, fx);
            } else {
                (b, fb) = (x, fx);
            }
            (x, fx) = (u, fu);
        } else if u > x {
            (b, fb) = (u, fu);
        } else {
            (a, fa) = (u, fu);
        }
    }
    (x, fx)
}

/// The largest of `v` (minus infinity if none), on four running maxima (one would be a
/// chain of dependent comparisons: the samples' passes are most of [`broken_max`]'s own cost).
fn largest(v: &[f64]) -> f64 {
    let mut m = [f64::NEG_INFINITY; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for i in 0..4 {
            m[i] = if c[i] > m[i] { c[i] } else { m[i] };
        }
    }
    for &y in rest {
        m[0] = if y > m[0] { y } else { m[0] };
    }
    m[0].max(m[1]).max(m[2].max(m[3]))
}

/// The largest `|y[k + 1] - 2 y[k] + y[k - 1]|` of `y` (0 if fewer than three), as
/// [`largest`].
pub(super) fn largest_second_difference(y: &[f64]) -> f64 {
    let n = y.len();
    if n < 3 {
        return 0.0;
    }
    let (a, b, c) = (&y[..n - 2], &y[1..n - 1], &y[2..]);
    let mut m = [0.0_f64; 4];
    let (ca, cb, cc) = (a.chunks_exact(4), b.chunks_exact(4), c.chunks_exact(4));
    let rest = (ca.remainder(), cb.remainder(), cc.remainder());
    for ((a, b), c) in ca.zip(cb).zip(cc) {
        for i in 0..4 {
            let d = (c[i] - 2.0 * b[i] + a[i]).abs();
            m[i] = if d > m[i] { d } else { m[i] };
        }
    }
    for ((a, b), c) in rest.0.iter().zip(rest.1).zip(rest.2) {
        let d = (c - 2.0 * b + a).abs();
        m[0] = if d > m[0] { d } else { m[0] };
    }
    m[0].max(m[1]).max(m[2].max(m[3]))
}

/// A point of a smooth piece of a sampled curve: a sample, or an end of the piece (a break's
/// one-sided limit, or the curve's own end).
#[derive(Debug, Clone, Copy)]
struct PiecePoint {
    t: f64,
    y: f64,
    /// Whether the curve's value here is known to be its value at the piece's end (a break's
    /// limit, or the curve's end) rather than a sample inside.
    end: bool,
}

/// A maximum to refine: `[a, b]` holds it, `seed` its best point between its two neighbours
/// (`[a, x, b]`, for [`parabolic_max`]), or none (Brent's method).
struct Refinement {
    estimate: f64,
    a: f64,
    b: f64,
    seed: Option<[(f64, f64); 3]>,
}

/// [`true_max`] of a curve smooth between known breaks (sorted, within `[ts[0], ts[n - 1]]`,
/// distinct), where its slope may kink or its value jump: the search of [`true_max`] on each
/// smooth piece between breaks, the pieces' ends their one-sided limits, `limit(k, left)` the
/// curve's limit at break `k` from the left (`left`) or the right. The curve's end samples
/// `ts[0]`, `ts[n - 1]` are pieces' ends too, the curve's own values there unless a break
/// stands on them.
///
/// The samples' second differences across a break do not bound the curve's rise between
/// samples (a kink's is its slope's jump times the step), so the margin below the best sample
/// within which a local maximum may still hold the maximum is the largest second difference
/// within a piece: `margin = h^2 max |y''|` (as in [`true_max`], eight times the rise of a
/// smooth curve between samples, `h^2 |y''| / 8`). A break's limit is evaluated only where the
/// piece's last two samples before it, extrapolated with that curvature (`8 margin / h^2`,
/// its slope's error included), can reach the best sample; a piece's end whose limit is a
/// local maximum is the maximum of its subinterval unless the parabola through it and the
/// next two points of the piece leaves the curve less steep there than that curvature allows
/// over the subinterval, when the subinterval is refined too.
///
/// `None` where no three consecutive samples lie within one piece (the breaks as dense as
/// the samples): [`true_max`] is the search there.
pub(super) fn broken_max(
    ts: &[f64],
    ys: &[f64],
    breaks: &[f64],
    f: &mut dyn FnMut(f64) -> f64,
    limit: &mut dyn FnMut(usize, bool) -> f64,
    tol: f64,
) -> Option<(f64, f64)> {
    let n = ys.len();
    if n < 3 {
        return None;
    }
    let h = (ts[n - 1] - ts[0]) / (n - 1) as f64;
    // A sample this close to a break stands on it (its value is one side's, or neither's).
    let near = 1e-9 * h;
    // The pieces' ends: `(position, break)`, the curve's end samples first and last.
    let mut ends: Vec<(f64, Option<usize>)> = Vec::with_capacity(breaks.len() + 2);
    let on = |t: f64| breaks.iter().position(|&b| (b - t).abs() <= near);
    ends.push((ts[0], on(ts[0])));
    for (k, &b) in breaks.iter().enumerate() {
        if b > ts[0] + near && b < ts[n - 1] - near {
            ends.push((b, Some(k)));
        }
    }
    ends.push((ts[n - 1], on(ts[n - 1])));
    // Each piece's samples strictly inside it, `ts[lo..hi]`, and its sampled local maxima
    // (the samples next to its ends too, whose neighbours there are not known yet).
    let mut pieces: Vec<(usize, usize)> = Vec::with_capacity(ends.len() - 1);
    let mut peaks: Vec<usize> = Vec::new();
    let mut peaks_from: Vec<usize> = Vec::with_capacity(ends.len());
    // Every sample is a value of the curve (at a break, one side's or the line's own).
    let top = largest(ys);
    let mut best = match ys.iter().position(|&y| y == top) {
        Some(j) => (ts[j], top),
        None => (ts[0], ys[0]),
    };
    let mut margin: f64 = 0.0;
    let mut smooth = false;
    for w in ends.windows(2) {
        let (l, r) = (w[0].0, w[1].0);
        let lo = ts.partition_point(|&t| t <= l + near);
        let hi = ts.partition_point(|&t| t < r - near).max(lo);
        pieces.push((lo, hi));
        if hi >= lo + 3 {
            smooth = true;
            margin = margin.max(largest_second_difference(&ys[lo..hi]));
        }
    }
    if !smooth {
        return None;
    }
    // No sample below this can be a candidate (the best only grows).
    let low = best.1 - margin;
    for &(lo, hi) in &pieces {
        peaks_from.push(peaks.len());
        if hi > lo {
            peaks.push(lo);
        }
        for k in lo + 1..hi.saturating_sub(1) {
            if ys[k] >= low && ys[k] >= ys[k - 1] && ys[k] >= ys[k + 1] {
                peaks.push(k);
            }
        }
        if hi >= lo + 2 {
            peaks.push(hi - 1);
        }
    }
    peaks_from.push(peaks.len());
    let floor = best.1;
    // The curvature bound the rise and slope tests take: `8 margin / h^2`.
    let curvature = 8.0 * margin / (h * h);
    let mut refine: Vec<Refinement> = Vec::new();
    for (p, &(lo, hi)) in pieces.iter().enumerate() {
        let (l, r) = (ends[p], ends[p + 1]);
        // A piece end's value: the curve's own at an end sample not on a break, the break's
        // limit from inside the piece where it may reach the best sample, else none.
        let mut end_value = |(t, brk): (f64, Option<usize>), left: bool, j1: usize, j2: usize| {
            let Some(k) = brk else {
                // The curve's own end sample.
                return Some(if left { ys[n - 1] } else { ys[0] });
            };
            if hi >= lo + 2 {
                // The extrapolation of the two samples nearest the end (`j1` the nearer)
                // with the curvature bound `c` (the slope's error `c h / 2` included).
                let d = (t - ts[j1]).abs();
                let rise = (ys[j1] - ys[j2]) / (ts[j1] - ts[j2]).abs();
                let c = curvature;
                let bound = ys[j1].max(ys[j1] + rise * d + 0.5 * c * (h * d + d * d));
                if bound < floor {
                    return None;
                }
            }
            Some(limit(k, left))
        };
        let yl = end_value(l, false, lo, lo + 1);
        let yr = end_value(r, true, hi.saturating_sub(1), hi.saturating_sub(2));
        // The piece's points: its left end (if known), its samples, its right end (if known).
        let off = usize::from(yl.is_some());
        let m = off + (hi - lo) + usize::from(yr.is_some());
        let point = |i: usize| -> PiecePoint {
            match (i, yl) {
                (0, Some(y)) => PiecePoint {
                    t: l.0,
                    y,
                    end: true,
                },
                _ if i - off < hi - lo => PiecePoint {
                    t: ts[lo + i - off],
                    y: ys[lo + i - off],
                    end: false,
                },
                _ => PiecePoint {
                    t: r.0,
                    y: yr.unwrap_or(f64::NEG_INFINITY),
                    end: true,
                },
            }
        };
        if let Some(y) = yl
            && y > best.1
        {
            best = (l.0, y);
        }
        if let Some(y) = yr
            && y > best.1
        {
            best = (r.0, y);
        }
        let thr = best.1 - margin;
        // A piece's end whose limit is known: the value is the curve's; the subinterval to
        // the next point holds a higher peak only if the curve is not steep at the end.
        for (i, known) in [(0, yl.is_some()), (m.wrapping_sub(1), yr.is_some())] {
            if !known || m < 2 || (i == 0 && m == 1) {
                continue;
            }
            let q = point(i);
            let (inner, far) = if i == 0 {
                (point(1), (m > 2).then(|| point(2)))
            } else {
                (point(m - 2), (m > 2).then(|| point(m - 3)))
            };
            if q.y < thr || inner.y > q.y {
                continue;
            }
            let d = (inner.t - q.t).abs();
            if let Some(far) = far {
                // The parabola's slope at the end, rising towards it.
                let s1 = (q.y - inner.y) / (q.t - inner.t);
                let s2 = (inner.y - far.y) / (inner.t - far.t);
                let slope = s1 + (s1 - s2) / (q.t - far.t) * (q.t - inner.t);
                let rise = if i == 0 { -slope } else { slope };
                if rise > 0.5 * curvature * d {
                    continue;
                }
            }
            if q.y.max(inner.y) + margin * (d / h) * (d / h) < best.1 {
                continue;
            }
            refine.push(Refinement {
                estimate: q.y,
                a: q.t.min(inner.t),
                b: q.t.max(inner.t),
                seed: None,
            });
        }
        // Sampled local maxima: between their neighbours (a piece's end whose limit was not
        // needed, as it cannot reach the best sample, bounds the interval instead).
        for &j in &peaks[peaks_from[p]..peaks_from[p + 1]] {
            if ys[j] < thr {
                continue;
            }
            let i = off + j - lo;
            let q = point(i);
            let prev = (i > 0).then(|| point(i - 1));
            let next = (i + 1 < m).then(|| point(i + 1));
            if prev.is_some_and(|o| o.y > q.y) || next.is_some_and(|o| o.y > q.y) {
                continue;
            }
            let a = prev.map_or(l.0, |o| o.t);
            let b = next.map_or(r.0, |o| o.t);
            let (seed, estimate) = match (prev, next) {
                (Some(o), Some(u)) => {
                    let d2 = 2.0 * q.y - o.y - u.y;
                    let d1 = u.y - o.y;
                    // Parabolic estimate of the peak on equal steps, for ordering.
                    let estimate = if !o.end && !u.end && d2 > 0.0 {
                        q.y + d1 * d1 / (8.0 * d2)
                    } else {
                        q.y
                    };
                    (Some([(o.t, o.y), (q.t, q.y), (u.t, u.y)]), estimate)
                }
                _ => (None, q.y),
            };
            refine.push(Refinement {
                estimate,
                a,
                b,
                seed,
            });
        }
    }
    refine.sort_by(|a, b| b.estimate.total_cmp(&a.estimate));
    refine.truncate(MAX_CANDIDATES);
    for c in &refine {
        if c.estimate < best.1 - margin {
            continue;
        }
        let (t, v) = match c.seed {
            Some([a, x, b]) => parabolic_max(f, a, x, b, tol),
            None => {
                let (t, negv) = brent_min(&mut |t| -f(t), c.a, c.b, tol);
                (t, -negv)
            }
        };
        if v > best.1 {
            best = (t, v);
        }
    }
    Some(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f(t) = -10 (t - 1)^2 + 3 |t - 1| + 0.1 t`: a dip at the kink t = 1 (the slope jumps by
    /// +6) between two peaks, at 1 - 0.145 and 1 + 0.155, the right one higher; `(f, f', f'')`.
    fn dip(t: f64) -> (f64, f64, f64) {
        let s = if t < 1.0 { -1.0 } else { 1.0 };
        (
            -10.0 * (t - 1.0).powi(2) + 3.0 * (t - 1.0).abs() + 0.1 * t,
            -20.0 * (t - 1.0) + 3.0 * s + 0.1,
            -20.0,
        )
    }

    /// The exact maximum of `dip`: `t = 1 + 3.1 / 20`.
    fn dip_max() -> (f64, f64) {
        let t = 1.0 + 3.1 / 20.0;
        (t, dip(t).0)
    }

    #[test]
    fn the_kinked_estimate_is_exact_for_a_quadratic_with_a_ramp() {
        // The interval [0.8, 1.2] holds both peaks and the kink; the smooth part is a
        // quadratic, which the Hermite cubic reproduces.
        let (t0, t1) = (0.8, 1.2);
        let (y0, d0, _) = dip(t0);
        let (y1, d1, _) = dip(t1);
        let (t, v) = kinked_peak((t0, y0, d0), (t1, y1, d1), &[1.0], &[6.0], 1.0);
        let (tm, vm) = dip_max();
        assert!((t - tm).abs() < 1e-12 && (v - vm).abs() < 1e-12, "{t} {v}");
        // Its bound is above it.
        assert!(kinked_bound((t0, y0, d0), (t1, y1, d1), &[1.0], &[6.0], 1.0) >= v);
    }

    #[test]
    fn a_peak_beside_a_kink_is_found_whatever_the_end_slopes() {
        let (tm, vm) = dip_max();
        // Samples 0.4 apart: the interval (0.8, 1.2] holds the kink and both peaks.
        for shift in [0.0, 0.05, 0.13, 0.31] {
            let mut tr: Tracker<()> = Tracker::new(1.0);
            for k in 0..=6 {
                let t = 0.4 * k as f64 - shift;
                let t_prev = t - 0.4;
                let (y, d, _) = dip(t);
                let (kinks, jumps): (&[f64], &[f64]) = if k > 0 && t_prev <= 1.0 && 1.0 < t {
                    (&[1.0], &[6.0])
                } else {
                    (&[], &[])
                };
                tr.push_across(t, y, d, kinks, jumps, || ());
            }
            let (t, v) = tr.finish(&mut |_, _, t| dip(t), Tolerance::exact(1e-12));
            assert!(
                (t - tm).abs() < 1e-9 && (v - vm).abs() < 1e-12,
                "shift {shift}: {t} {v}"
            );
        }
    }

    /// A curve with many peaks of different heights, and a slow drift.
    fn wavy(t: f64) -> (f64, f64, f64) {
        let (a, b) = (1.3 * t, 0.37 * t);
        (
            a.sin() + 0.6 * b.cos() + 0.01 * t,
            1.3 * a.cos() - 0.6 * 0.37 * b.sin() + 0.01,
            -1.69 * a.sin() - 0.6 * 0.37 * 0.37 * b.cos(),
        )
    }

    /// Blocks (`push_block`, and `push_pair_block` for a maximum and a minimum together)
    /// leave a tracker as the same samples one by one (the same best sample, differences and
    /// maximum; every candidate of theirs kept): over uniform blocks of several lengths, a
    /// shorter last interval, and a second phase of another step.
    #[test]
    fn blocks_are_the_samples_one_by_one() {
        // Phase 1: 0..=20 by 0.05 and a shorter last step; phase 2 on by 0.08.
        let mut phase1: Vec<f64> = (0..=400).map(|j| 0.05 * j as f64).collect();
        phase1.push(20.03);
        let phase2: Vec<f64> = (1..=300).map(|j| 20.03 + 0.08 * j as f64).collect();
        for block in [1, 2, 5, 32, 64, 70] {
            let fresh = || [Tracker::new(1.0), Tracker::new(-1.0)];
            let (mut one, mut pair, mut single) = (fresh(), fresh(), fresh());
            for (p, times) in [&phase1, &phase2].into_iter().enumerate() {
                let start = if p == 0 {
                    // Sample 0 alone: a block continues a sample.
                    let (y, d, _) = wavy(times[0]);
                    for tr in one.iter_mut().chain(&mut pair).chain(&mut single) {
                        tr.push(times[0], y, d, || 0);
                    }
                    1
                } else {
                    for tr in one.iter_mut().chain(&mut pair).chain(&mut single) {
                        tr.new_phase();
                    }
                    0
                };
                let id = |j: usize| 1000 * p + j;
                for (j, &t) in times.iter().enumerate().skip(start) {
                    let (y, d, _) = wavy(t);
                    for tr in &mut one {
                        tr.push(t, y, d, || id(j));
                    }
                }
                let mut j = start;
                while j < times.len() {
                    let end = (j + block).min(times.len());
                    let t = &times[j..end];
                    let y: Vec<f64> = t.iter().map(|&t| wavy(t).0).collect();
                    let d: Vec<f64> = t.iter().map(|&t| wavy(t).1).collect();
                    let [mx, mn] = &mut pair;
                    Tracker::push_pair_block(mx, mn, t, &y, &d, |k| id(j + k));
                    for tr in &mut single {
                        tr.push_block(t, &y, &d, |k| id(j + k));
                    }
                    j = end;
                }
            }
            // The candidates are real: the curve has several peaks near its extremes.
            assert!(one.iter().all(|tr| tr.candidates.len() >= 2));
            for (k, tr) in pair.iter().chain(&single).enumerate() {
                let a = &one[k % 2];
                assert_eq!(tr.best, a.best, "block {block}");
                assert_eq!(tr.top.to_bits(), a.top.to_bits(), "block {block}");
                assert_eq!(tr.margin.to_bits(), a.margin.to_bits(), "block {block}");
                assert_eq!((tr.ring, tr.nring, tr.prev), (a.ring, a.nring, a.prev));
                let of = |tr: &Tracker<usize>| -> Vec<(f64, usize)> {
                    tr.candidates.iter().map(|c| (c.estimate, c.ctx)).collect()
                };
                // Every candidate of the samples one by one (a block may keep a few more).
                let kept = of(tr);
                assert!(of(a).iter().all(|c| kept.contains(c)), "block {block}");
            }
            let exact = &mut |_: &usize, _: f64, t: f64| wavy(t);
            for (a, b) in one.into_iter().zip(pair) {
                let tol = Tolerance::exact(1e-12);
                assert_eq!(a.finish(exact, tol), b.finish(exact, tol), "block {block}");
            }
        }
    }

    /// The same with kinks: a curve whose slope jumps at two instants, fed in blocks (the
    /// kinked samples alone, the runs between them together) and one by one.
    #[test]
    fn kinked_blocks_are_the_samples_one_by_one() {
        let kinks = [(7.013, 0.6), (13.37, -0.8)];
        let curve = |t: f64| {
            let (y, d, _) = wavy(t);
            kinks.iter().fold((y, d), |(y, d), &(k, j)| {
                let s = if t < k { -1.0 } else { 1.0 };
                (y + 0.5 * j * (t - k).abs(), d + 0.5 * j * s)
            })
        };
        let times: Vec<f64> = (0..=400).map(|j| 0.05 * j as f64).collect();
        // The kinks in the interval before sample `j` (from its start on, before its end).
        let at = |j: usize| -> (Vec<f64>, Vec<f64>) {
            kinks
                .iter()
                .filter(|&&(k, _)| j > 0 && times[j - 1] <= k && k < times[j])
                .map(|&(k, jump)| (k, jump))
                .unzip()
        };
        let all: Vec<(Vec<f64>, Vec<f64>)> = (0..times.len()).map(at).collect();
        for block in [3, 32, 64] {
            let fresh = || [Tracker::new(1.0), Tracker::new(-1.0)];
            let (mut one, mut pair, mut single) = (fresh(), fresh(), fresh());
            for (j, &t) in times.iter().enumerate() {
                let (y, d) = curve(t);
                for tr in &mut one {
                    tr.push_across(t, y, d, &all[j].0, &all[j].1, || j);
                }
                if j == 0 {
                    for tr in pair.iter_mut().chain(&mut single) {
                        tr.push(t, y, d, || 0);
                    }
                }
            }
            let mut j = 1;
            while j < times.len() {
                let end = (j + block).min(times.len());
                let t = &times[j..end];
                let (y, d): (Vec<f64>, Vec<f64>) = t.iter().map(|&t| curve(t)).unzip();
                let kinks = |k: usize| (&all[j + k].0[..], &all[j + k].1[..]);
                let [mx, mn] = &mut pair;
                Tracker::push_pair_block_across(mx, mn, t, &y, &d, kinks, |k| j + k);
                for tr in &mut single {
                    tr.push_block_across(t, &y, &d, kinks, |k| j + k);
                }
                j = end;
            }
            for (k, tr) in pair.iter().chain(&single).enumerate() {
                let a = &one[k % 2];
                assert_eq!((tr.best, tr.top.to_bits()), (a.best, a.top.to_bits()));
                assert_eq!(tr.margin.to_bits(), a.margin.to_bits(), "block {block}");
                assert_eq!((tr.ring, tr.nring, tr.prev), (a.ring, a.nring, a.prev));
                assert_eq!((tr.ramp_rate, tr.ramp_offset), (a.ramp_rate, a.ramp_offset));
                let of = |tr: &Tracker<usize>| -> Vec<(f64, usize, usize)> {
                    tr.candidates
                        .iter()
                        .map(|c| (c.estimate, c.ctx, c.kinks.len()))
                        .collect()
                };
                let kept = of(tr);
                assert!(of(a).iter().all(|c| kept.contains(c)), "block {block}");
            }
            let exact = &mut |_: &usize, _: f64, t: f64| {
                let (y, d) = curve(t);
                (y, d, 0.0)
            };
            assert!(
                one.iter()
                    .any(|tr| tr.candidates.iter().any(|c| !c.kinks.is_empty()))
            );
            let tol = Tolerance::exact(1e-9);
            for (a, b) in one.into_iter().zip(pair) {
                assert_eq!(a.finish(exact, tol), b.finish(exact, tol), "block {block}");
            }
        }
    }

    /// With floors (an envelope's extremes so far), a tracker passes over the blocks that
    /// stay below its floor but finds every extreme above it exactly as one by one, and
    /// keeps the same fourth differences; with no floor it is the plain pair.
    #[test]
    fn floors_pass_over_blocks_below_them() {
        let times: Vec<f64> = (0..=800).map(|j| 0.05 * j as f64).collect();
        let samples = |r: std::ops::Range<usize>| -> (Vec<f64>, Vec<f64>) {
            times[r].iter().map(|&t| (wavy(t).0, wavy(t).1)).unzip()
        };
        let run = |floors: [f64; 2]| {
            let mut pair = [Tracker::new(1.0), Tracker::new(-1.0)];
            let (y, d) = samples(0..1);
            for tr in &mut pair {
                tr.push(times[0], y[0], d[0], || 0);
            }
            let mut j = 1;
            while j < times.len() {
                let end = (j + 32).min(times.len());
                let (y, d) = samples(j..end);
                let [mx, mn] = &mut pair;
                let none = |_: usize| (&[][..], &[][..]);
                Tracker::push_pair_block_above(mx, mn, &times[j..end], &y, &d, none, floors, |k| {
                    j + k
                });
                j = end;
            }
            pair
        };
        let exact = &mut |_: &usize, _: f64, t: f64| wavy(t);
        let tol = Tolerance::exact(1e-12);
        let [mx, mn] = run([f64::NEG_INFINITY; 2]);
        let (top, bottom) = (mx.finish(exact, tol), mn.finish(exact, tol));
        // Floors a little below each true extreme (in the trackers' signs), and far above.
        let [fx, fn_] = run([0.97 * top.1, -0.97 * bottom.1]);
        assert_eq!(fx.margin.to_bits(), fn_.margin.to_bits());
        let passed = fx.candidates.len();
        assert_eq!(fx.finish(exact, tol), top);
        assert_eq!(fn_.finish(exact, tol), bottom);
        let [hx, hn] = run([10.0 * top.1.abs(), 10.0 * bottom.1.abs()]);
        assert!(hx.candidates.is_empty() && hn.candidates.is_empty() && passed > 0);
        // Only sample 0 (taken one by one) was ever the best.
        assert_eq!(hx.best.0, times[0]);
        let [px, _] = run([f64::NEG_INFINITY; 2]);
        assert_eq!((hx.ring, hx.nring, hx.prev), (px.ring, px.nring, px.prev));
        assert_eq!(hx.margin.to_bits(), px.margin.to_bits());
    }

    /// A block skipped on a bound alone ([`Tracker::pair_below`], [`Tracker::skip_pair_block`]
    /// from its last samples) leaves both trackers as a block passed over after its samples
    /// (`push_pair_block_above` below its floors), apart from the margin: the same ring,
    /// count, last interval, last sample, ramps, best and candidates, over blocks of 1-40
    /// samples and a floor that lets most but not all blocks go. And `pair_below` never
    /// passes a block whose samples reach a floor. A pair whose passes are [`Deferred`]
    /// (blocks of five samples or more) takes the same verdicts and, resumed
    /// ([`Tracker::resume_pair`]) before it next takes samples, is in the same state.
    #[test]
    fn skipped_blocks_are_blocks_passed_over() {
        skips_are_passes(&[], &[], [1.2, 0.9]);
    }

    /// And across kinks (the slope jumps of a section's acceleration where axles cross
    /// supports): the ramps too, over ramps of alternating signs every 0.97 s.
    #[test]
    fn skipped_kinked_blocks_are_blocks_passed_over() {
        let at: Vec<f64> = (0..40).map(|k| 0.523 + 0.97 * k as f64).collect();
        let jumps: Vec<f64> = (0..40)
            .map(|k| if k % 2 == 0 { 0.3 } else { -0.3 })
            .collect();
        skips_are_passes(&at, &jumps, [1.5, 1.3]);
    }

    /// [`skipped_blocks_are_blocks_passed_over`] for `wavy` plus the ramps `jumps (t -
    /// at)+`, below `floors`.
    fn skips_are_passes(at: &[f64], jumps: &[f64], floors: [f64; 2]) {
        let times: Vec<f64> = (0..=800).map(|j| 0.05 * j as f64).collect();
        let curve = |t: f64| -> (f64, f64) {
            let (mut y, mut d, _) = wavy(t);
            for (&k, &j) in at.iter().zip(jumps).filter(|(k, _)| t > **k) {
                y += j * (t - k);
                d += j;
            }
            (y, d)
        };
        let samples = |r: std::ops::Range<usize>| -> (Vec<f64>, Vec<f64>) {
            times[r].iter().map(|&t| curve(t)).unzip()
        };
        // The kinks before sample `i` (from the previous sample on, as the march meets them).
        let before = |i: usize| -> (&[f64], &[f64]) {
            let (a, b) = (times[i - 1], times[i]);
            let r = at.partition_point(|&k| k < a)..at.partition_point(|&k| k < b);
            (&at[r.clone()], &jumps[r])
        };
        for block in [1, 2, 4, 5, 6, 32, 40] {
            let fresh = || {
                let mut pair = [Tracker::new(1.0), Tracker::new(-1.0)];
                let (y, d) = samples(0..1);
                for tr in &mut pair {
                    tr.push(times[0], y[0], d[0], || 0);
                }
                pair
            };
            let (mut passed, mut skipped, mut later) = (fresh(), fresh(), fresh());
            let (mut j, mut skips, mut kept) = (1, 0, 0);
            // The third pair defers its passes (over blocks of five samples or more) and
            // resumes from the last five samples passed over, as `respond` does.
            let mut deferred: Option<Deferred> = None;
            let resume = |pair: &mut [Tracker<usize>; 2], d: Deferred, last: usize| {
                let first = last + 1 - d.samples.min(5);
                let (y, dy) = samples(first..last + 1);
                let start = at.partition_point(|&k| k < times[first - 1]);
                let [mx, mn] = pair;
                Tracker::resume_pair(
                    mx,
                    mn,
                    d.samples,
                    &times[first..=last],
                    &y,
                    dy[dy.len() - 1],
                    times[last] - times[last - 1],
                    (&at[d.kink..start], &jumps[d.kink..start]),
                    |k| before(first + k),
                );
            };
            while j < times.len() {
                let end = (j + block).min(times.len());
                let (t, (y, d)) = (&times[j..end], samples(j..end));
                let defer = t.len() >= 5;
                if let Some(dd) = deferred.filter(|_| !defer) {
                    resume(&mut later, dd, j - 1);
                    deferred = None;
                }
                // Bounds of y and -y over the block's intervals: its samples' and the
                // previous sample's largest either way, with room for the curve between them
                // (the Hermite rise and the kinks' that `push_pair_block_above` allows, so
                // that a block skipped is one it passes over).
                let (tp, yp, dp) = passed[0].prev.unwrap();
                let bound = y
                    .iter()
                    .chain([&yp])
                    .fold([f64::NEG_INFINITY; 2], |[up, down], v| {
                        [up.max(*v), down.max(-v)]
                    });
                let (dmax, dmin) = d.iter().fold((dp, dp), |(a, b), v| (a.max(*v), b.min(*v)));
                let h = t.windows(2).fold(t[0] - tp, |h, w| h.max(w[1] - w[0]));
                let kinked: f64 = (0..t.len())
                    .map(|k| before(j + k).1.iter().map(|v| v.abs()).sum::<f64>())
                    .sum();
                let rise = 4.0 / 27.0 * h * (dmax.max(0.0) - dmin.min(0.0)) + h * kinked;
                let bound = bound.map(|b| b + rise + 0.01);
                let [mx, mn] = &mut passed;
                let below = Tracker::pair_below(mx, mn, t, steady(t), bound, floors, None);
                let kinks = |k: usize| before(j + k);
                Tracker::push_pair_block_above(mx, mn, t, &y, &d, kinks, floors, |k| j + k);
                let [sx, sn] = &mut skipped;
                if below {
                    assert!(y.iter().all(|v| *v < floors[0] && -v < floors[1]));
                    let k = t.len().min(5);
                    Tracker::skip_pair_block(sx, sn, t, &y[t.len() - k..], d[t.len() - 1], kinks);
                    skips += 1;
                } else {
                    Tracker::push_pair_block_above(sx, sn, t, &y, &d, kinks, floors, |k| j + k);
                    kept += 1;
                }
                // The deferred pair's verdict, from its last sample passed over.
                let [lx, ln] = &mut later;
                let after = deferred.map(|_| (times[j - 1], times[j - 1] - times[j - 2]));
                let verdict = Tracker::pair_below(lx, ln, t, steady(t), bound, floors, after);
                assert_eq!(verdict, below, "block {block} at {j}");
                match (below && defer, deferred) {
                    (true, Some(dd)) => {
                        deferred = Some(Deferred {
                            samples: dd.samples + t.len(),
                            ..dd
                        })
                    }
                    (true, None) => {
                        let kink = at.partition_point(|&k| k < times[j - 1]);
                        deferred = Some(Deferred {
                            samples: t.len(),
                            kink,
                        })
                    }
                    (false, d0) => {
                        if let Some(dd) = d0 {
                            resume(&mut later, dd, j - 1);
                            deferred = None;
                        }
                        let [lx, ln] = &mut later;
                        if below {
                            let k = t.len().min(5);
                            let tail = &y[t.len() - k..];
                            Tracker::skip_pair_block(lx, ln, t, tail, d[t.len() - 1], kinks);
                        } else {
                            let c = |k| j + k;
                            Tracker::push_pair_block_above(lx, ln, t, &y, &d, kinks, floors, c);
                        }
                    }
                }
                if deferred.is_none() {
                    same_state(&skipped, &later, block);
                }
                same_state(&passed, &skipped, block);
                j = end;
            }
            if let Some(dd) = deferred {
                resume(&mut later, dd, times.len() - 1);
                same_state(&skipped, &later, block);
            }
            assert!(
                skips > 0 && kept > 0,
                "block {block}: {skips} skipped, {kept} kept"
            );
        }
    }

    /// Two pairs of trackers that took the same samples (or passed over them) alike: the
    /// same ring, count, last interval, last sample, ramps, best and candidates.
    fn same_state(a: &[Tracker<usize>; 2], b: &[Tracker<usize>; 2], block: usize) {
        for (a, b) in a.iter().zip(b) {
            assert_eq!((a.ring, a.nring, a.prev), (b.ring, b.nring, b.prev));
            assert_eq!((a.ramp_rate, a.ramp_offset), (b.ramp_rate, b.ramp_offset));
            assert_eq!((a.best, a.top.to_bits()), (b.best, b.top.to_bits()));
            assert_eq!(a.dt.to_bits(), b.dt.to_bits(), "block {block}");
            let of = |tr: &Tracker<usize>| -> Vec<usize> {
                tr.candidates.iter().map(|c| c.ctx).collect()
            };
            assert_eq!(of(a), of(b), "block {block}");
        }
    }

    /// [`broken_max`] of `f` sampled at `n` equal steps on `[0, 1]` with the breaks `breaks`
    /// (one-sided limits from `lim(t, left)`): the maximum and the evaluations it took.
    fn broken(
        f: &dyn Fn(f64) -> f64,
        lim: &dyn Fn(f64, bool) -> f64,
        breaks: &[f64],
        n: usize,
    ) -> ((f64, f64), usize) {
        let ts: Vec<f64> = (0..n).map(|k| k as f64 / (n - 1) as f64).collect();
        let ys: Vec<f64> = ts.iter().map(|&t| f(t)).collect();
        let mut evals = 0;
        let m = broken_max(
            &ts,
            &ys,
            breaks,
            &mut |t| {
                evals += 1;
                f(t)
            },
            &mut |k, left| lim(breaks[k], left),
            1e-10,
        )
        .expect("pieces of many samples");
        (m, evals)
    }

    /// A maximum at a kink (the slope falls from +2 to -3 at 0.37, between samples) is the
    /// kink itself, its value evaluated there, nothing refined around it.
    #[test]
    fn a_maximum_at_a_kink_is_the_kink() {
        let f = |t: f64| if t < 0.37 { 2.0 * t } else { 0.74 - 3.0 * (t - 0.37) } + 0.1 * t * t;
        let ((t, v), evals) = broken(&f, &|t, _| f(t), &[0.37], 41);
        assert_eq!((t, v), (0.37, f(0.37)));
        assert_eq!(evals, 0);
    }

    /// At a jump the maximum is a one-sided limit, never attained (the value drops by 1 at
    /// 0.5 after rising to it): the limit from the left, at the jump.
    #[test]
    fn a_maximum_at_a_jump_is_its_one_sided_limit() {
        let f = |t: f64| if t < 0.5 { t } else { t - 1.0 };
        let lim = |t: f64, left: bool| if left { t } else { t - 1.0 };
        let ((t, v), _) = broken(&f, &lim, &[0.5], 41);
        assert_eq!((t, v), (0.5, 0.5));
        // Mirrored: rising to 0.5 from the right side's limit.
        let g = |t: f64| if t <= 0.5 { -t } else { 1.0 - t };
        let lim = |t: f64, left: bool| if left { -t } else { 1.0 - t };
        let ((t, v), _) = broken(&g, &lim, &[0.5], 41);
        assert_eq!((t, v), (0.5, 0.5));
    }

    /// A smooth peak inside a piece, between a kink and the first sample after it (the curve
    /// rises into the kink at 0.5 and on to its peak at 0.52; samples 0.025 apart): refined on
    /// the piece, to the tolerance.
    #[test]
    fn a_peak_next_to_a_kink_is_refined() {
        let f = |t: f64| {
            if t >= 0.5 {
                1.0 - 10.0 * (t - 0.52).powi(2)
            } else {
                1.0 - 10.0 * 0.02_f64.powi(2) + 2.0 * (t - 0.5)
            }
        };
        let ((t, v), _) = broken(&f, &|t, _| f(t), &[0.5], 41);
        assert!(
            (t - 0.52).abs() < 1e-7 && (v - 1.0).abs() < 1e-14,
            "{t} {v}"
        );
        // The same past the samples' grid: the kink between two samples.
        let g = |t: f64| f(t - 0.013);
        let ((t, v), _) = broken(&g, &|t, _| g(t), &[0.513], 41);
        assert!(
            (t - 0.533).abs() < 1e-7 && (v - 1.0).abs() < 1e-14,
            "{t} {v}"
        );
    }

    /// A maximum at the curve's end (rising all the way) or at a break at the curve's start
    /// (a limit, not the sample there) takes no refinement.
    #[test]
    fn a_maximum_at_an_end_takes_no_refinement() {
        let f = |t: f64| t + 0.2 * t * t;
        let ((t, v), evals) = broken(&f, &|t, _| f(t), &[0.3], 41);
        assert_eq!(((t, v), evals), ((1.0, 1.2), 0));
        // The sample at 0 is 0 (off the bridge), the limit from the right 1.
        let g = |t: f64| if t > 0.0 { 1.0 - t } else { 0.0 };
        let ((t, v), evals) = broken(&g, &|t, _| 1.0 - t, &[0.0, 0.6], 41);
        assert_eq!(((t, v), evals), ((0.0, 1.0), 0));
    }

    /// A smooth peak is refined by a few parabolic steps from its samples, not a restart.
    #[test]
    fn a_smooth_peak_takes_few_evaluations() {
        let f = |t: f64| (3.0 * t).sin();
        let ((t, v), evals) = broken(&f, &|t, _| f(t), &[0.9], 41);
        let tm = std::f64::consts::PI / 6.0;
        assert!((t - tm).abs() < 1e-7 && (v - 1.0).abs() < 1e-15, "{t} {v}");
        assert!(evals <= 12, "{evals}");
    }

    #[test]
    fn the_hermite_bound_holds() {
        for &(y0, d0, y1, d1, h) in &[
            (0.0, 1.0, 0.0, -1.0, 1.0),
            (1.0, 5.0, 0.2, -0.1, 0.3),
            (-2.0, 0.1, -1.0, -7.0, 2.0),
        ] {
            let (_, v) = hermite_peak(y0, d0, y1, d1, h);
            let bound = f64::max(y0, y1) + 4.0 / 27.0 * h * (d0 - d1);
            assert!(v <= bound + 1e-15, "{v} > {bound}");
        }
    }

    /// A piece's smooth peak near one end, with the piece's middle below that end (the
    /// parabola `-(x - 0.9)^2` on `[0, 1]`: ends -0.81 and -0.01, middle -0.16): found from the
    /// probe inside the higher end, to the tolerance. A piece that only rises has none.
    #[test]
    fn a_pieces_peak_next_to_its_end_is_found() {
        let mut f = |x: f64| -(x - 0.9) * (x - 0.9);
        let (c, s, d) = ((0.0, f(0.0)), (0.5, f(0.5)), (1.0, f(1.0)));
        let (x, y) = piece_peak(&mut f, c, s, d, 1e-10).expect("a peak");
        assert!((x - 0.9).abs() < 1e-7 && y.abs() < 1e-14, "{x} {y}");
        let mut g = |x: f64| x * x;
        let (c, s, d) = ((0.0, g(0.0)), (0.5, g(0.5)), (1.0, g(1.0)));
        assert_eq!(piece_peak(&mut g, c, s, d, 1e-10), None);
    }

    /// With breaks too dense for [`broken_max`] (a kink every 0.013, the curve's slope
    /// falling by 0.5 at each, on `sin(2 t)`), the maximum is a dense search's: 3000
    /// samples, each kink both sides, and a golden-section polish of the best.
    #[test]
    fn dense_breaks_take_the_highest_peak() {
        let breaks: Vec<f64> = (1..77).map(|k| 0.013 * k as f64).collect();
        let kinks = |t: f64| -> f64 {
            breaks
                .iter()
                .map(|&b| if t > b { -0.5 * (t - b) } else { 0.0 })
                .sum()
        };
        let f = |t: f64| (2.0 * t).sin() + 0.4 * t + kinks(t);
        let ts: Vec<f64> = (0..=40).map(|k| k as f64 / 40.0).collect();
        let ys: Vec<f64> = ts.iter().map(|&t| f(t)).collect();
        let mut evals = |t: f64| f(t);
        let mut limit = |k: usize, _left: bool| f(breaks[k]);
        let (t, v) = true_max_with_breaks(&ts, &ys, &mut evals, 1e-10, (&breaks, &mut limit));
        let mut dense = (0..=3000)
            .map(|k| k as f64 / 3000.0)
            .chain(breaks.iter().copied())
            .map(|t| (t, f(t)))
            .fold(
                (0.0, f64::NEG_INFINITY),
                |b, p| if p.1 > b.1 { p } else { b },
            );
        let (mut lo, mut hi) = (dense.0 - 1.0 / 3000.0, dense.0 + 1.0 / 3000.0);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if f(x1) > f(x2) {
                hi = x2;
            } else {
                lo = x1;
            }
        }
        let m = 0.5 * (lo + hi);
        if f(m) > dense.1 {
            dense = (m, f(m));
        }
        assert!(v >= dense.1 - 1e-13, "{t} {v} against {dense:?}");
        assert!(v <= dense.1 + 1e-13, "{t} {v} against {dense:?}");
    }
}
