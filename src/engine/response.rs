//! Moving-load response by modal superposition, in closed form (paper, section 5, Eqs. 29-33).
//!
//! A force `P` moves at constant speed `v` over the bridge, entering span 1 at `t = 0` with the
//! bridge at rest (assumption 5). With the mass-normalised modes of [`super::modes`] (`M_m = 1`,
//! see the paper notes on Eqs. 25-28 and 31) the modal equations are
//!
//! `q_m'' + 2 zeta_m omega_m q_m' + omega_m^2 q_m = P V_ms(v t_s)`  (Eqs. 30-31, damping added),
//!
//! and the deflection at a measuring point is `eta(x_r, t) = sum_m V_mr(x_r) q_m(t)` (Eq. 29).
//! While the load is on span `s` the force is a sum of the shape's terms
//! ([`super::span::ShapeTerm`]): constants, `cos/sin` or `cosh/sinh` of `sqrt(|kappa|) x / L`,
//! and decaying exponentials. The Duhamel integral (Eq. 32) of each against the damped kernel
//! `exp(-zeta omega u) sin(omega_d u) / omega_d` is elementary; it is written with the entire
//! function `phi_1(z) = (exp(z) - 1) / z`, so the resonant case (a forcing frequency equal to
//! `omega_m`, e.g. Frýba's `alpha = 1`) is its limit without any special branch, and no
//! exponential ever grows. Terms with `|kappa|` near zero are expanded as polynomials in `x / L`
//! and integrated with the functions `phi_k`. The state `(q, q')` is carried exactly from one
//! span to the next and, after the load has left, the motion is free (damped) vibration.
//!
//! Trains are sums of such forces with delays (each axle enters at its own time); the engine
//! propagates the exact modal state from one sample time to the next, so every value it reports
//! is the closed form evaluated at that time (no time-stepping error). On uniform steps the
//! kernels of a step are computed once per speed and each term's amplitude
//! `a exp(z (xi - xi_ref))` advances by one complex multiplication (re-evaluated from the closed
//! form every few hundred steps and whenever an axle crosses a support), so a sample costs no
//! transcendental function. Maxima are located from the samples and their derivatives (every
//! sign change of the derivative from plus to minus, the peak estimated by Hermite interpolation)
//! and then refined by a safeguarded Newton iteration on the closed form itself.

use super::modes::Mode;
use super::statics::InfluenceLine;
use crate::model::{Bridge, Theory};

/// Largest work a single call (response, sweep or envelope) accepts, in units of
/// [`response_cost`] (mode x axle x sample evaluations, ~10-30 ns each): several seconds.
pub const DEFAULT_COST_LIMIT: u64 = 1_000_000_000;

/// Default number of history samples over the forced phase (load on the bridge).
pub const DEFAULT_SAMPLES: usize = 401;

/// Default number of history samples over the free-vibration window.
pub const DEFAULT_FREE_SAMPLES: usize = 101;

/// Relative time tolerance of every refined maximum: the time of a maximum is located to
/// `MAXIMUM_TIME_TOLERANCE` times the duration of its phase. The curve is smooth there, so the
/// value is exact to rounding (its error is `|eta''| dt^2 / 2`).
pub const MAXIMUM_TIME_TOLERANCE: f64 = 1e-10;

/// A measuring point: span index (0-based, `bridge.spans()[span]`) and `x` from its left end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuringPoint {
    /// Span index, 0-based.
    pub span: usize,
    /// Distance from the span's left end, `0 <= x <= L`.
    pub x: f64,
}

/// One axle of a moving load: its distance behind the first axle and its force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axle {
    /// Distance behind the leading axle (>= 0); the axle enters span 1 at `offset / v`.
    pub offset: f64,
    /// Force, positive downward, in the bridge's force unit.
    pub force: f64,
}

/// A moving load: one or more axles at a constant speed.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingLoad {
    /// The axles (at least one). The leading axle should have offset 0.
    pub axles: Vec<Axle>,
    /// Speed `v > 0`.
    pub speed: f64,
}

impl MovingLoad {
    /// The paper's load: one force `P` at speed `v`.
    pub fn single(force: f64, speed: f64) -> Self {
        MovingLoad {
            axles: vec![Axle { offset: 0.0, force }],
            speed,
        }
    }

    /// The same axles at another speed.
    pub fn at_speed(&self, speed: f64) -> Self {
        MovingLoad {
            axles: self.axles.clone(),
            speed,
        }
    }

    /// Distance from the first to the last axle.
    pub fn length(&self) -> f64 {
        self.axles.iter().map(|a| a.offset).fold(0.0, f64::max)
    }
}

/// Bridge types of EN 1991-2 Table 6.6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BridgeType {
    /// Steel and composite: `zeta = 0.5 + 0.125 (20 - L)` % below 20 m, 0.5 % above.
    SteelComposite,
    /// Prestressed concrete: `1.0 + 0.07 (20 - L)` % below 20 m, 1.0 % above.
    PrestressedConcrete,
    /// Filler beam and reinforced concrete: `1.5 + 0.07 (20 - L)` % below 20 m, 1.5 % above.
    FillerBeamReinforcedConcrete,
}

/// Viscous modal damping (the paper has none: assumption 4).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Damping {
    /// Undamped, as in the paper.
    #[default]
    None,
    /// One ratio `zeta` (fraction of critical, `0 <= zeta < 1`) for every mode.
    Ratio(f64),
    /// One ratio per mode, in the order of the modes given (as many as modes).
    PerMode(Vec<f64>),
    /// EN 1991-2 Table 6.6 lower bound by span length in metres (requires a bridge that states
    /// its units, see [`super::trains::ForceUnit`]); `span_length` defaults to the longest span.
    En1991 {
        /// The bridge type of Table 6.6.
        bridge_type: BridgeType,
        /// Span length `L` in m; `None`: the bridge's longest span.
        span_length: Option<f64>,
    },
}

/// The free-vibration window after the last axle has left the bridge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FreeWindow {
    /// A number of fundamental periods `2 pi / omega_1` of the modes given (default 3).
    Periods(f64),
    /// A duration in seconds.
    Seconds(f64),
}

impl Default for FreeWindow {
    fn default() -> Self {
        FreeWindow::Periods(3.0)
    }
}

/// What to compute besides the deflection maxima.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseOptions {
    /// Modal damping.
    pub damping: Damping,
    /// History samples over the forced phase, uniform in time (so in load position), both ends
    /// included (>= 2). The maxima never depend on it: they use their own, finer grid.
    pub samples: usize,
    /// History samples over the free window, both ends included (>= 2).
    pub free_samples: usize,
    /// The free-vibration window.
    pub free_window: FreeWindow,
    /// Return the histories (otherwise only the maxima).
    pub histories: bool,
    /// Bending moments `E I Theta'` at the points (histories and extrema).
    pub moments: bool,
    /// Vertical accelerations at the points (histories and extrema).
    pub accelerations: bool,
    /// Largest [`response_cost`] accepted.
    pub cost_limit: u64,
    /// Progress counting (crossings) and cooperative cancellation.
    pub progress: super::progress::ProgressHandle,
}

impl Default for ResponseOptions {
    fn default() -> Self {
        ResponseOptions {
            damping: Damping::None,
            samples: DEFAULT_SAMPLES,
            free_samples: DEFAULT_FREE_SAMPLES,
            free_window: FreeWindow::default(),
            histories: true,
            moments: false,
            accelerations: false,
            cost_limit: DEFAULT_COST_LIMIT,
            progress: Default::default(),
        }
    }
}

/// An extreme value and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Extremum {
    /// The value (signed).
    pub value: f64,
    /// Time since the first axle entered span 1 (s).
    pub time: f64,
    /// Position of the first axle from the bridge's left end at that time (`v t`).
    pub position: f64,
}

/// Histories at one point, on the sample times of [`Response::time`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointHistory {
    /// Dynamic deflection, positive downward (Eq. 29).
    pub dynamic: Vec<f64>,
    /// Static deflection with the same modes (`v -> 0`): `sum_m V_m(x_r) F_m(t) / omega_m^2`,
    /// the paper's broken line (zero once the load has left).
    pub static_modal: Vec<f64>,
    /// Exact static deflection (influence line, no modal truncation).
    pub static_exact: Vec<f64>,
    /// Bending moment `E I Theta'` (paper's sign), when asked for.
    pub moment: Option<Vec<f64>>,
    /// Vertical acceleration, positive downward, when asked for.
    pub acceleration: Option<Vec<f64>>,
}

/// Bending-moment extrema at a point (dynamic, over the forced phase and the free window).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MomentExtrema {
    /// Largest moment.
    pub max: Extremum,
    /// Smallest moment.
    pub min: Extremum,
    /// Largest magnitude of the static modal moment (`v -> 0`, same modes), signed.
    pub static_extreme: f64,
}

/// Acceleration extrema at a point (over the forced phase and the free window).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AccelerationExtrema {
    /// Largest downward acceleration.
    pub max: Extremum,
    /// Largest upward acceleration (most negative value).
    pub min: Extremum,
    /// Largest magnitude, `max(|max|, |min|)`.
    pub peak: f64,
}

/// The response at one measuring point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResponse {
    /// The point.
    pub point: MeasuringPoint,
    /// Maximum deflection while the load is on the bridge (forced phase), positive downward:
    /// `eta_d,max` of Eq. (33).
    pub dynamic_max: Extremum,
    /// Maximum of the static modal curve (same modes): `eta_s,max` of Eq. (33).
    pub static_max: Extremum,
    /// Maximum of the exact static curve (influence line, no truncation).
    pub static_exact_max: Extremum,
    /// Eq. (33): `100 (dynamic_max - static_max) / static_max`, in percent (0 when
    /// `static_max` is 0).
    pub amplification: f64,
    /// Maximum deflection over the free window after the last axle has left.
    pub free_max: Extremum,
    /// Bending-moment extrema, when asked for.
    pub moment: Option<MomentExtrema>,
    /// Acceleration extrema, when asked for.
    pub acceleration: Option<AccelerationExtrema>,
    /// Histories, when asked for.
    pub history: Option<PointHistory>,
}

/// The response of the bridge to one moving load.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Sample times (s): `samples` over the forced phase `[0, forced_duration]`, then
    /// `free_samples - 1` over the free window (its first time is the end of the forced phase).
    /// Empty without histories.
    pub time: Vec<f64>,
    /// Position of the leading axle from the bridge's left end at each sample time, `v t`.
    pub position: Vec<f64>,
    /// Number of the samples in `time` that belong to the forced phase.
    pub forced_samples: usize,
    /// Duration of the forced phase: `(total length + train length) / v`.
    pub forced_duration: f64,
    /// Duration of the free window after it (s).
    pub free_window: f64,
    /// The damping ratio used for each mode.
    pub damping_ratios: Vec<f64>,
    /// `(q_m, q_m')` of every mode when the last axle leaves the bridge (the free vibration's
    /// initial state; zero in every mode at Frýba's `alpha = 1/3` or `1/5`).
    pub exit_state: Vec<[f64; 2]>,
    /// Relative time tolerance of the maxima ([`MAXIMUM_TIME_TOLERANCE`]).
    pub maximum_time_tolerance: f64,
    /// One entry per measuring point, in order.
    pub points: Vec<PointResponse>,
}

/// Why a response cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResponseError {
    /// No modes were given.
    #[error("no modes: the modal superposition needs at least one mode")]
    NoModes,
    /// The speed is not a finite number > 0.
    #[error("speed must be finite and > 0, got {0}")]
    InvalidSpeed(f64),
    /// A measuring point is off the bridge.
    #[error("measuring point {index}: {detail}")]
    InvalidPoint {
        /// Index in the list of points.
        index: usize,
        /// What is wrong.
        detail: String,
    },
    /// The load (axles) is invalid.
    #[error("load: {0}")]
    InvalidLoad(String),
    /// The damping is invalid.
    #[error("damping: {0}")]
    InvalidDamping(String),
    /// Sampling or window options are invalid.
    #[error("options: {0}")]
    InvalidOptions(String),
    /// Built-in data with units of their own need a bridge that states its units.
    #[error("units: {0}")]
    Units(String),
    /// The request would cost more than the limit.
    #[error("estimated cost {cost} exceeds the limit {limit} (modes x axles x speeds x samples)")]
    TooExpensive {
        /// Estimated cost.
        cost: u64,
        /// The limit.
        limit: u64,
    },
    /// The static solution failed (a singular structure).
    #[error("static solution: {0}")]
    Statics(String),
    /// The caller cancelled the job ([`super::progress::Progress::cancel`]).
    #[error("the computation was cancelled")]
    Cancelled,
}

impl From<super::progress::Cancelled> for ResponseError {
    fn from(_: super::progress::Cancelled) -> Self {
        ResponseError::Cancelled
    }
}

/// Work estimate of a response or sweep, in mode x axle x sample evaluations, for checking a
/// request against a limit before running it. `samples` is the number of history samples asked
/// for per speed; the maximum search uses at least [`search_samples`] of its own.
pub fn response_cost(
    modes: usize,
    axles: usize,
    speeds: usize,
    points: usize,
    samples: usize,
) -> u64 {
    let per_eval = (modes.max(1) as u64) * (axles.max(1) as u64);
    let grid = samples.max(DEFAULT_SAMPLES) as u64 * 4;
    per_eval * grid * speeds.max(1) as u64 + (points.max(1) as u64) * grid * speeds.max(1) as u64
}

/// The number of samples the maximum search uses for one phase of duration `duration` with the
/// given modes: enough to resolve every mode that matters (12 samples per period), at least
/// `minimum`, at most 200 000.
pub fn search_samples(modes: &[Mode], duration: f64, minimum: usize) -> usize {
    let omega_max = modes.iter().map(|m| m.omega).fold(0.0, f64::max);
    let per_period = 12.0;
    let n = (duration * omega_max / (2.0 * std::f64::consts::PI) * per_period).ceil();
    (n.min(200_000.0) as usize).max(minimum).max(2)
}

// ---------------------------------------------------------------------------------------------
// Closed-form kernels.
// ---------------------------------------------------------------------------------------------

use super::span::ShapeTerm;
use num_complex::Complex64 as C64;

/// Below this `|kappa|` an `Entire` term is expanded as a polynomial in `xi` (degree
/// `2 TAYLOR_ORDER + 1`): the neglected term is `|kappa|^6 / 12! < 3e-21` relative, while the
/// exponential form would lose `eps / sqrt|kappa|` to cancellation.
const KAPPA_POLY: f64 = 1e-2;
const TAYLOR_ORDER: usize = 6;
/// Largest number of samples of one phase of the maximum search.
const MAX_SEARCH_SAMPLES: usize = 200_000;
/// Modes whose static weight at a point is below this fraction of the total do not set the
/// resolution of the maximum search (they still enter every value exactly).
const SIGNIFICANCE: f64 = 1e-6;
/// Samples per period of the fastest significant mode in the maximum search: the derivative is
/// known at every sample, so each interval (an eighth of the shortest period) holds at most one
/// sign change of the fastest component, and each candidate is refined on the exact solution.
const SAMPLES_PER_PERIOD: f64 = 8.0;
/// At most this many candidate local maxima are refined per curve.
const MAX_CANDIDATES: usize = 8;

/// `exp(z) - 1` without cancellation.
fn expm1c(z: C64) -> C64 {
    let em1 = z.re.exp_m1();
    let s = (0.5 * z.im).sin();
    C64::new(em1 * z.im.cos() - 2.0 * s * s, (em1 + 1.0) * z.im.sin())
}

/// `phi_1(z) = (exp(z) - 1) / z`, entire (1 at 0).
fn phi1(z: C64) -> C64 {
    if z.norm_sqr() < 1e-10 {
        C64::new(1.0, 0.0) + z * (0.5 + z / 6.0)
    } else {
        expm1c(z) / z
    }
}

/// `out[k - 1] = phi_k(z) = sum_j z^j / (j + k)!` for `k = 1..=out.len()`.
fn phis(z: C64, out: &mut [C64]) {
    if z.norm_sqr() <= 4.0 {
        let mut inv_fact = 1.0; // 1 / k!
        for (i, o) in out.iter_mut().enumerate() {
            let k = i + 1;
            inv_fact /= k as f64;
            let mut term = C64::new(inv_fact, 0.0);
            let mut sum = term;
            for j in 1..60 {
                term = term * z / (j + k) as f64;
                sum += term;
                // |term| < 1e-18 |sum|, without square roots.
                if term.norm_sqr() < 1e-36 * sum.norm_sqr() {
                    break;
                }
            }
            *o = sum;
        }
    } else {
        // Upward recurrence phi_k = (phi_{k-1} - 1/(k-1)!) / z, stable for |z| > 2.
        let mut prev = z.exp();
        let mut inv_fact = 1.0;
        for (i, o) in out.iter_mut().enumerate() {
            let k = i + 1;
            let cur = (prev - inv_fact) / z;
            inv_fact /= k as f64;
            *o = cur;
            prev = cur;
        }
    }
}

/// Zero-state response at the end of a step of length `h` to the force `Re[A exp(s u)]`,
/// `0 <= u <= h`, with `A` the amplitude at `u = 0` (or at `u = h` when `end_ref`, used when
/// `Re s > 0` so no exponential grows): `(q, q') = (Re[A kq], Re[A kv])`.
///
/// Duhamel with `h(t) = (exp(p1 t) - exp(p2 t)) / (p1 - p2)`, `p1,2 = -zeta omega +- i omega_d`:
/// `J(p) = int_0^h exp(p (h - u)) exp(s u) du = h exp(p h) phi_1((s - p) h) = h exp(s h) phi_1((p - s) h)`,
/// whichever has the bounded exponential; resonance `s = p` is `phi_1(0) = 1`.
fn exp_kernel(p1: C64, wd: f64, s: C64, h: f64, end_ref: bool) -> (C64, C64) {
    let p2 = p1.conj();
    let jt = |p: C64| -> C64 {
        if end_ref {
            h * phi1((p - s) * h)
        } else if s.re >= p.re {
            (s * h).exp() * h * phi1((p - s) * h)
        } else {
            (p * h).exp() * h * phi1((s - p) * h)
        }
    };
    let j1 = jt(p1);
    // For a real exponent J(conj p) = conj J(p): half the transcendental work.
    let j2 = if s.im == 0.0 { j1.conj() } else { jt(p2) };
    let d = C64::new(0.0, 2.0 * wd);
    ((j1 - j2) / d, (p1 * j1 - p2 * j2) / d)
}

/// `ph[k] = k! h^(k+1) phi_(k+1)(p h)`: the zero-state integrals `int_0^h exp(p (h - u)) u^k du`.
fn poly_kernel(p1: C64, h: f64, n: usize) -> Vec<C64> {
    let mut ph = vec![C64::new(0.0, 0.0); n];
    phis(p1 * h, &mut ph);
    let mut f = h; // k! h^(k+1)
    for (k, v) in ph.iter_mut().enumerate() {
        *v *= f;
        f *= (k + 1) as f64 * h;
    }
    ph
}

/// Free (damped) vibration over `t` from `(q, v)`.
fn free_step(omega: f64, zeta: f64, wd: f64, t: f64, q: f64, v: f64) -> (f64, f64) {
    let e = (-zeta * omega * t).exp();
    let (sn, cs) = (wd * t).sin_cos();
    (
        e * (q * cs + (v + zeta * omega * q) / wd * sn),
        e * (v * cs - (omega * omega * q + zeta * omega * v) / wd * sn),
    )
}

/// One term `Re[a exp(z (xi - xi_ref))]` of a mode's deflection on a span.
#[derive(Debug, Clone, Copy)]
struct ExpTerm {
    a: C64,
    z: C64,
    xi_ref: f64,
}

impl ExpTerm {
    fn amplitude(&self, xi: f64) -> C64 {
        if self.z.im == 0.0 {
            self.a * (self.z.re * (xi - self.xi_ref)).exp()
        } else {
            self.a * (self.z * (xi - self.xi_ref)).exp()
        }
    }
}

/// Largest length of the polynomial part of a span force (`2 TAYLOR_ORDER + 2`).
const POLY_MAX: usize = 2 * TAYLOR_ORDER + 2;

/// A mode's deflection on one span as exponentials plus a polynomial in `xi = x / L`.
#[derive(Debug, Clone, Default)]
struct SpanForce {
    exps: Vec<ExpTerm>,
    poly: Vec<f64>,
}

/// Value and first two derivatives of a polynomial (coefficients ascending) at `x`.
fn poly3(c: &[f64], x: f64) -> (f64, f64, f64) {
    let (mut p, mut d1, mut d2) = (0.0, 0.0, 0.0);
    for &ck in c.iter().rev() {
        d2 = d2 * x + 2.0 * d1;
        d1 = d1 * x + p;
        p = p * x + ck;
    }
    (p, d1, d2)
}

/// Taylor coefficients at `x0` of the polynomial `c` (ascending), into `out[..c.len()]`.
fn taylor_shift(c: &[f64], x0: f64, out: &mut [f64; POLY_MAX]) {
    let n = c.len();
    out[..n].copy_from_slice(c);
    for i in 0..n {
        for j in (i..n - 1).rev() {
            out[j] += x0 * out[j + 1];
        }
    }
}

impl SpanForce {
    fn from_terms(terms: &[ShapeTerm]) -> SpanForce {
        let mut f = SpanForce::default();
        let mut poly = [0.0; POLY_MAX];
        let mut used = 0usize;
        for t in terms {
            match *t {
                ShapeTerm::Constant(c) => {
                    poly[0] += c;
                    used = used.max(1);
                }
                ShapeTerm::Entire { kappa, c, s } => {
                    if kappa.abs() < KAPPA_POLY {
                        // C = sum kappa^j xi^2j / (2j)!, S = sum kappa^j xi^(2j+1) / (2j+1)!.
                        let mut kj = 1.0;
                        let mut fact = 1.0; // (2j)!
                        for j in 0..=TAYLOR_ORDER {
                            poly[2 * j] += c * kj / fact;
                            poly[2 * j + 1] += s * kj / (fact * (2 * j + 1) as f64);
                            fact *= ((2 * j + 1) * (2 * j + 2)) as f64;
                            kj *= kappa;
                        }
                        used = poly.len();
                    } else if kappa < 0.0 {
                        let mu = (-kappa).sqrt();
                        f.exps.push(ExpTerm {
                            a: C64::new(c, -s / mu),
                            z: C64::new(0.0, mu),
                            xi_ref: 0.0,
                        });
                    } else {
                        let nu = kappa.sqrt();
                        for (a, z) in [(0.5 * (c + s / nu), nu), (0.5 * (c - s / nu), -nu)] {
                            f.exps.push(ExpTerm {
                                a: C64::new(a, 0.0),
                                z: C64::new(z, 0.0),
                                xi_ref: 0.0,
                            });
                        }
                    }
                }
                ShapeTerm::Exponential {
                    lambda,
                    left,
                    right,
                } => {
                    f.exps.push(ExpTerm {
                        a: C64::new(left, 0.0),
                        z: C64::new(-lambda, 0.0),
                        xi_ref: 0.0,
                    });
                    f.exps.push(ExpTerm {
                        a: C64::new(right, 0.0),
                        z: C64::new(lambda, 0.0),
                        xi_ref: 1.0,
                    });
                }
            }
        }
        f.exps.retain(|e| e.a.norm() > 0.0);
        f.poly = poly[..used].to_vec();
        while f.poly.last() == Some(&0.0) {
            f.poly.pop();
        }
        f
    }

    /// Value and first two derivatives with respect to `xi`.
    fn value3(&self, xi: f64) -> (f64, f64, f64) {
        let (mut f, mut f1, mut f2) = poly3(&self.poly, xi);
        for e in &self.exps {
            let a = e.amplitude(xi);
            let az = a * e.z;
            f += a.re;
            f1 += az.re;
            f2 += (az * e.z).re;
        }
        (f, f1, f2)
    }
}

/// `Re[a b]`.
#[inline(always)]
fn re_mul(a: C64, b: C64) -> f64 {
    a.re * b.re - a.im * b.im
}

/// The speed-independent part of the modal model.
#[derive(Debug, Clone)]
struct ModalSystem {
    omega: Vec<f64>,
    zeta: Vec<f64>,
    wd: Vec<f64>,
    p1: Vec<C64>,
    /// `[mode][span]`.
    force: Vec<Vec<SpanForce>>,
    span_start: Vec<f64>,
    span_length: Vec<f64>,
    total: f64,
    poly_len: usize,
    /// The exponential terms of every span force, flattened span by span and, within a span,
    /// mode by mode: `block[s * n + m]` is the range of mode `m` on span `s`.
    term: Vec<ExpTerm>,
    block: Vec<(usize, usize)>,
    /// `[s * n + m]`: the polynomial part when it is a constant (or nothing: 0), else `None`.
    poly_const: Vec<Option<f64>>,
}

impl ModalSystem {
    fn new(bridge: &Bridge, modes: &[Mode], zeta: &[f64]) -> Self {
        let mut span_start = Vec::new();
        let mut acc = 0.0;
        let span_length: Vec<f64> = bridge.spans().iter().map(|s| s.length).collect();
        for l in &span_length {
            span_start.push(acc);
            acc += l;
        }
        let force: Vec<Vec<SpanForce>> = modes
            .iter()
            .map(|m| {
                m.spans
                    .iter()
                    .map(|s| SpanForce::from_terms(&s.deflection_terms()))
                    .collect()
            })
            .collect();
        let poly_len = force
            .iter()
            .flatten()
            .map(|f| f.poly.len())
            .max()
            .unwrap_or(0);
        let wd: Vec<f64> = modes
            .iter()
            .zip(zeta)
            .map(|(m, z)| m.omega * (1.0 - z * z).sqrt())
            .collect();
        let n = modes.len();
        let mut term = Vec::new();
        let mut block = vec![(0, 0); n * span_length.len()];
        for s in 0..span_length.len() {
            for m in 0..n {
                let b0 = term.len();
                term.extend(force[m][s].exps.iter());
                block[s * n + m] = (b0, term.len());
            }
        }
        let mut poly_const = vec![None; n * span_length.len()];
        for s in 0..span_length.len() {
            for m in 0..n {
                poly_const[s * n + m] = match force[m][s].poly.len() {
                    0 => Some(0.0),
                    1 => Some(force[m][s].poly[0]),
                    _ => None,
                };
            }
        }
        ModalSystem {
            omega: modes.iter().map(|m| m.omega).collect(),
            zeta: zeta.to_vec(),
            p1: modes
                .iter()
                .zip(zeta)
                .zip(&wd)
                .map(|((m, z), w)| C64::new(-z * m.omega, *w))
                .collect(),
            wd,
            force,
            span_start,
            span_length,
            total: acc,
            poly_len,
            term,
            block,
            poly_const,
        }
    }

    fn n(&self) -> usize {
        self.omega.len()
    }

    fn span_end(&self, s: usize) -> f64 {
        self.span_start[s] + self.span_length[s]
    }

    /// Span index and `xi` of a position `x` on the bridge (`None` off the bridge).
    fn locate(&self, x: f64) -> Option<(usize, f64)> {
        if !(x > 0.0 && x < self.total) {
            return None;
        }
        let mut s = self
            .span_start
            .partition_point(|&st| st <= x)
            .saturating_sub(1);
        s = s.min(self.span_length.len() - 1);
        Some((
            s,
            ((x - self.span_start[s]) / self.span_length[s]).clamp(0.0, 1.0),
        ))
    }

    /// Zero-state `(q, q')` of mode `m` at the end of an interval of length `delta` during which a
    /// unit force moves at speed `v` on span `s` from `xi0` (closed form, any `delta`).
    fn zero_state(&self, m: usize, s: usize, v: f64, xi0: f64, delta: f64) -> (f64, f64) {
        let f = &self.force[m][s];
        let r = v / self.span_length[s];
        let (p1, wd) = (self.p1[m], self.wd[m]);
        let (mut q, mut qd) = (0.0, 0.0);
        for e in &f.exps {
            let rate = e.z * r;
            let end_ref = rate.re > 0.0;
            let amp = e.amplitude(if end_ref { xi0 + r * delta } else { xi0 });
            let (kq, kv) = exp_kernel(p1, wd, rate, delta, end_ref);
            q += re_mul(amp, kq);
            qd += re_mul(amp, kv);
        }
        if !f.poly.is_empty() {
            // Taylor coefficients at xi0, then in u: b_k = d_k r^k.
            let mut d = [0.0; POLY_MAX];
            taylor_shift(&f.poly, xi0, &mut d);
            let ph = poly_kernel(p1, delta, f.poly.len());
            let mut rk = 1.0;
            for (k, phk) in ph.iter().enumerate() {
                let b = d[k] * rk;
                q += b * phk.im / wd;
                qd += b * (p1 * phk).im / wd;
                rk *= r;
            }
        }
        (q, qd)
    }

    /// Adds to `state` (modes `modes`) the zero-state response over `[t, t + h]` of one axle
    /// (`delay`, `force`) at speed `v`, in closed form, crossing span boundaries as needed.
    #[allow(clippy::too_many_arguments)]
    fn axle_exact(
        &self,
        modes: &[usize],
        state: &mut [[f64; 2]],
        v: f64,
        t: f64,
        h: f64,
        delay: f64,
        force: f64,
    ) {
        let x0 = v * (t - delay);
        let x1 = v * (t + h - delay);
        if x1 <= 0.0 || x0 >= self.total {
            return;
        }
        for s in 0..self.span_length.len() {
            let (a, b) = (self.span_start[s], self.span_end(s));
            let xa = x0.max(a);
            let xb = x1.min(b);
            if xb <= xa {
                continue;
            }
            let full = xa == x0 && xb == x1;
            let delta = if full { h } else { (xb - xa) / v };
            let rest = if full { 0.0 } else { (x1 - xb) / v };
            let xi0 = (xa - a) / self.span_length[s];
            for &m in modes {
                let (mut dq, mut dv) = self.zero_state(m, s, v, xi0, delta);
                if rest > 0.0 {
                    (dq, dv) = free_step(self.omega[m], self.zeta[m], self.wd[m], rest, dq, dv);
                }
                state[m][0] += force * dq;
                state[m][1] += force * dv;
            }
        }
    }

    /// The exact state at `t + h` from the state at `t` (modes `modes`), axles `(delay, force)`.
    fn advance_exact(
        &self,
        modes: &[usize],
        state: &mut [[f64; 2]],
        v: f64,
        axles: &[(f64, f64)],
        t: f64,
        h: f64,
    ) {
        for &m in modes {
            let (q, qd) = free_step(
                self.omega[m],
                self.zeta[m],
                self.wd[m],
                h,
                state[m][0],
                state[m][1],
            );
            state[m] = [q, qd];
        }
        for &(delay, force) in axles {
            self.axle_exact(modes, state, v, t, h, delay, force);
        }
    }

    /// Modal forces and their first two time derivatives at `t` (modes `modes`):
    /// `F_m(t) = sum_a P_a V_m(v (t - delay_a))`.
    fn forcing3(
        &self,
        modes: &[usize],
        v: f64,
        axles: &[(f64, f64)],
        t: f64,
        out: &mut [[f64; 3]],
    ) {
        for &m in modes {
            out[m] = [0.0; 3];
        }
        for &(delay, force) in axles {
            if let Some((s, xi)) = self.locate(v * (t - delay)) {
                let r = v / self.span_length[s];
                for &m in modes {
                    let (f, f1, f2) = self.force[m][s].value3(xi);
                    out[m][0] += force * f;
                    out[m][1] += force * f1 * r;
                    out[m][2] += force * f2 * r * r;
                }
            }
        }
    }
}

/// Time derivatives `q, q', q'', q''', q''''` of a mode from its state and its force's
/// derivatives `F, F', F''` (the modal equation and its derivatives).
#[inline(always)]
fn derivatives(omega: f64, zeta: f64, st: [f64; 2], f: [f64; 3]) -> [f64; 5] {
    let (w2, c) = (omega * omega, 2.0 * zeta * omega);
    let q2 = f[0] - c * st[1] - w2 * st[0];
    let q3 = f[1] - c * q2 - w2 * st[1];
    let q4 = f[2] - c * q3 - w2 * q2;
    [st[0], st[1], q2, q3, q4]
}

/// One mode's part of a span's packed term list: its complex exponential terms, its real ones
/// (real amplitude and exponent: one real multiplication per step) and the constant of its
/// polynomial part.
#[derive(Debug, Clone, Copy)]
struct Group {
    mode: usize,
    /// Range of the mode's complex terms in [`SpanLayout::complex`].
    complex: (usize, usize),
    /// Range of the mode's real terms in [`SpanLayout::real`].
    real: (usize, usize),
    /// The constant polynomial part (0 when there is none or it is not constant).
    constant: f64,
}

/// The packed term list of one span for a set of active modes, mode by mode, so that a march
/// step is one pass over flat lists. Modes whose polynomial part is not a constant (`generic`)
/// add it in closed form at each step.
#[derive(Debug, Clone)]
struct SpanLayout {
    groups: Vec<Group>,
    /// Indices into [`ModalSystem::term`] of the complex terms.
    complex: Vec<usize>,
    /// Indices into [`ModalSystem::term`] of the real terms.
    real: Vec<usize>,
    generic: Vec<usize>,
}

/// The layouts of every span for the modes `active`.
fn span_layouts(sys: &ModalSystem, active: &[usize]) -> Vec<SpanLayout> {
    let n = sys.n();
    (0..sys.span_length.len())
        .map(|s| {
            let mut lay = SpanLayout {
                groups: Vec::new(),
                complex: Vec::new(),
                real: Vec::new(),
                generic: Vec::new(),
            };
            for &m in active {
                let (b0, b1) = sys.block[s * n + m];
                let (c0, r0) = (lay.complex.len(), lay.real.len());
                for k in b0..b1 {
                    let e = &sys.term[k];
                    if e.z.im == 0.0 && e.a.im == 0.0 {
                        lay.real.push(k);
                    } else {
                        lay.complex.push(k);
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
        .collect()
}

/// One complex term's kernels for one step length at one speed.
#[derive(Clone, Copy)]
struct TermKernel {
    /// Zero-state `q` per unit amplitude at the step's start.
    kq: C64,
    /// Zero-state `q'` per unit amplitude at the step's start.
    kv: C64,
    /// `exp(z r h)`: the amplitude's factor over one step.
    mult: C64,
    /// `z r`: the time derivative of the exponent.
    dz: C64,
}

/// One real term's kernels (the real parts of [`TermKernel`]'s, the rest being 0).
#[derive(Clone, Copy)]
struct RealKernel {
    kq: f64,
    kv: f64,
    mult: f64,
    dz: f64,
}

/// The kernels of one span's layout.
struct SpanKernels {
    complex: Vec<TermKernel>,
    real: Vec<RealKernel>,
    /// Per group: the constant's zero-state increments `(c kq, c kv)` over one step.
    constant: Vec<(f64, f64)>,
}

/// Per-term kernels of one step length at one speed, for the modes of a layout.
struct Kernels {
    /// Per mode: free transition `[[a, b], [c, d]]`.
    free: Vec<[f64; 4]>,
    /// Per span, in the order of its [`SpanLayout`].
    span: Vec<SpanKernels>,
    /// `[mode * poly_len + k]`: zero-state factors of `u^k` (times `b_k`).
    poly_q: Vec<f64>,
    poly_v: Vec<f64>,
}

impl Kernels {
    /// The kernels of a march with force (`dynamic`: with the zero-state kernels; otherwise only
    /// the amplitude factors, for the static curves).
    fn new(
        sys: &ModalSystem,
        active: &[usize],
        layouts: &[SpanLayout],
        v: f64,
        h: f64,
        dynamic: bool,
    ) -> Kernels {
        let mut k = if dynamic {
            Kernels::free_only(sys, active, h)
        } else {
            Kernels {
                free: vec![[0.0; 4]; sys.n()],
                span: Vec::new(),
                poly_q: Vec::new(),
                poly_v: Vec::new(),
            }
        };
        let zero = C64::new(0.0, 0.0);
        let term_kernel = |m: usize, term: usize, r: f64| {
            let rate = sys.term[term].z * r;
            let mult = (rate * h).exp();
            let (mut kq, mut kv) = (zero, zero);
            if dynamic {
                let end_ref = rate.re > 0.0;
                let (q, qd) = exp_kernel(sys.p1[m], sys.wd[m], rate, h, end_ref);
                let f = if end_ref { mult } else { C64::new(1.0, 0.0) };
                (kq, kv) = (q * f, qd * f);
            }
            TermKernel {
                kq,
                kv,
                mult,
                dz: rate,
            }
        };
        let mut spans = Vec::with_capacity(layouts.len());
        for (s, lay) in layouts.iter().enumerate() {
            let r = v / sys.span_length[s];
            let mut sk = SpanKernels {
                complex: Vec::with_capacity(lay.complex.len()),
                real: Vec::with_capacity(lay.real.len()),
                constant: Vec::with_capacity(lay.groups.len()),
            };
            for g in &lay.groups {
                let m = g.mode;
                for &term in &lay.complex[g.complex.0..g.complex.1] {
                    sk.complex.push(term_kernel(m, term, r));
                }
                for &term in &lay.real[g.real.0..g.real.1] {
                    let t = term_kernel(m, term, r);
                    sk.real.push(RealKernel {
                        kq: t.kq.re,
                        kv: t.kv.re,
                        mult: t.mult.re,
                        dz: t.dz.re,
                    });
                }
                sk.constant.push(if dynamic {
                    let base = m * sys.poly_len;
                    if g.constant == 0.0 {
                        (0.0, 0.0)
                    } else {
                        (g.constant * k.poly_q[base], g.constant * k.poly_v[base])
                    }
                } else {
                    (0.0, 0.0)
                });
            }
            spans.push(sk);
        }
        k.span = spans;
        k
    }

    /// Only the free transitions and the polynomial kernels (a phase without moving terms).
    fn free_only(sys: &ModalSystem, active: &[usize], h: f64) -> Kernels {
        let n = sys.n();
        let mut k = Kernels {
            free: vec![[0.0; 4]; n],
            span: Vec::new(),
            poly_q: vec![0.0; n * sys.poly_len],
            poly_v: vec![0.0; n * sys.poly_len],
        };
        for &m in active {
            let (w, z, wd, p1) = (sys.omega[m], sys.zeta[m], sys.wd[m], sys.p1[m]);
            let (a, c) = free_step(w, z, wd, h, 1.0, 0.0);
            let (b, d) = free_step(w, z, wd, h, 0.0, 1.0);
            k.free[m] = [a, b, c, d];
            if sys.poly_len > 0 {
                for (j, ph) in poly_kernel(p1, h, sys.poly_len).iter().enumerate() {
                    k.poly_q[m * sys.poly_len + j] = ph.im / wd;
                    k.poly_v[m * sys.poly_len + j] = (p1 * ph).im / wd;
                }
            }
        }
        k
    }

    /// One free step of the modes `active`.
    #[inline]
    fn free_step(&self, active: &[usize], st: &mut [[f64; 2]]) {
        for &m in active {
            let f = self.free[m];
            let [q, qd] = st[m];
            st[m] = [f[0] * q + f[1] * qd, f[2] * q + f[3] * qd];
        }
    }
}

/// Amplitudes are re-evaluated from the closed form after this many multiplicative steps, so
/// that their rounding drift stays at the level of 1e-13.
const REANCHOR_STEPS: u32 = 256;
const NO_SPAN: usize = usize::MAX;

/// One axle during a march: the current value `a exp(z (xi - xi_ref))` of every term of its
/// span's layout, advanced by one multiplication per step.
struct AxleState {
    delay: f64,
    force: f64,
    span: usize,
    /// Complex terms, in the order of [`SpanLayout::complex`].
    amps: Vec<C64>,
    /// Real terms, in the order of [`SpanLayout::real`].
    real: Vec<f64>,
    age: u32,
}

/// Marches the exact modal state (or only the modal forces) over uniform steps: per step and
/// term one multiplication, no transcendental function and no allocation, except when an axle
/// enters, leaves or crosses a support within the step (then the closed form of
/// [`ModalSystem::axle_exact`]).
struct March<'a> {
    sys: &'a ModalSystem,
    active: &'a [usize],
    layouts: &'a [SpanLayout],
    v: f64,
    axles: Vec<AxleState>,
}

impl<'a> March<'a> {
    fn new(
        sys: &'a ModalSystem,
        active: &'a [usize],
        layouts: &'a [SpanLayout],
        v: f64,
        axles: &[(f64, f64)],
    ) -> Self {
        let wc = layouts.iter().map(|l| l.complex.len()).max().unwrap_or(0);
        let wr = layouts.iter().map(|l| l.real.len()).max().unwrap_or(0);
        March {
            sys,
            active,
            layouts,
            v,
            axles: axles
                .iter()
                .map(|&(delay, force)| AxleState {
                    delay,
                    force,
                    span: NO_SPAN,
                    amps: vec![C64::new(0.0, 0.0); wc],
                    real: vec![0.0; wr],
                    age: 0,
                })
                .collect(),
        }
    }

    /// Sets axle `a`'s amplitudes at time `t` from the closed form.
    fn anchor(&mut self, a: usize, t: f64) {
        let sys = self.sys;
        let ax = &mut self.axles[a];
        ax.age = 0;
        match sys.locate(self.v * (t - ax.delay)) {
            None => ax.span = NO_SPAN,
            Some((s, xi)) => {
                ax.span = s;
                let lay = &self.layouts[s];
                for (amp, &k) in ax.amps.iter_mut().zip(&lay.complex) {
                    *amp = sys.term[k].amplitude(xi);
                }
                for (amp, &k) in ax.real.iter_mut().zip(&lay.real) {
                    *amp = sys.term[k].amplitude(xi).re;
                }
            }
        }
    }

    fn anchor_all(&mut self, t: f64) {
        for a in 0..self.axles.len() {
            self.anchor(a, t);
        }
    }

    /// Whether axle `a` stays strictly inside its current span over `[t, t1]` (the fast path).
    fn inside(&self, a: usize, t: f64, t1: f64) -> bool {
        let ax = &self.axles[a];
        ax.span != NO_SPAN && {
            let x0 = self.v * (t - ax.delay);
            let x1 = self.v * (t1 - ax.delay);
            x0 >= self.sys.span_start[ax.span] && x1 < self.sys.span_end(ax.span)
        }
    }

    /// Advances the modal state of the active modes from `t` to `t1 = t + h` exactly (`k` made
    /// for this `h`).
    fn step(&mut self, k: &Kernels, st: &mut [[f64; 2]], t: f64, t1: f64) {
        let sys = self.sys;
        k.free_step(self.active, st);
        for a in 0..self.axles.len() {
            let (delay, force) = (self.axles[a].delay, self.axles[a].force);
            let x0 = self.v * (t - delay);
            if self.v * (t1 - delay) <= 0.0 || x0 >= sys.total {
                continue;
            }
            if !self.inside(a, t, t1) {
                sys.axle_exact(self.active, st, self.v, t, t1 - t, delay, force);
                self.anchor(a, t1);
                continue;
            }
            let ax = &mut self.axles[a];
            let s = ax.span;
            let (lay, sk) = (&self.layouts[s], &k.span[s]);
            // The hot loop: flat passes over the span's terms, summed per mode in registers.
            for (g, &(cq, cv)) in lay.groups.iter().zip(&sk.constant) {
                let (mut dq, mut dv) = (cq, cv);
                let (c0, c1) = g.complex;
                for (amp, tk) in ax.amps[c0..c1].iter_mut().zip(&sk.complex[c0..c1]) {
                    dq += re_mul(*amp, tk.kq);
                    dv += re_mul(*amp, tk.kv);
                    *amp *= tk.mult;
                }
                let (r0, r1) = g.real;
                for (amp, tk) in ax.real[r0..r1].iter_mut().zip(&sk.real[r0..r1]) {
                    dq += *amp * tk.kq;
                    dv += *amp * tk.kv;
                    *amp *= tk.mult;
                }
                let q = &mut st[g.mode];
                q[0] += force * dq;
                q[1] += force * dv;
            }
            for &m in &lay.generic {
                let base = m * sys.poly_len;
                let l = sys.span_length[s];
                let (xi0, r) = ((x0 - sys.span_start[s]) / l, self.v / l);
                let poly = &sys.force[m][s].poly;
                let mut d = [0.0; POLY_MAX];
                taylor_shift(poly, xi0, &mut d);
                let (mut dq, mut dv, mut rk) = (0.0, 0.0, 1.0);
                for (j, dj) in d[..poly.len()].iter().enumerate() {
                    dq += dj * rk * k.poly_q[base + j];
                    dv += dj * rk * k.poly_v[base + j];
                    rk *= r;
                }
                st[m][0] += force * dq;
                st[m][1] += force * dv;
            }
            ax.age += 1;
            if ax.age >= REANCHOR_STEPS {
                self.anchor(a, t1);
            }
        }
    }

    /// Advances only the amplitudes from `t` to `t1` (for the static curves).
    fn step_forces(&mut self, k: &Kernels, t: f64, t1: f64) {
        for a in 0..self.axles.len() {
            if !self.inside(a, t, t1) {
                self.anchor(a, t1);
                continue;
            }
            let ax = &mut self.axles[a];
            let sk = &k.span[ax.span];
            for (amp, tk) in ax.amps.iter_mut().zip(&sk.complex) {
                *amp *= tk.mult;
            }
            for (amp, tk) in ax.real.iter_mut().zip(&sk.real) {
                *amp *= tk.mult;
            }
            ax.age += 1;
            if ax.age >= REANCHOR_STEPS {
                self.anchor(a, t1);
            }
        }
    }

    /// Modal forces `F_m` and `F_m'` at `t` (the amplitudes being those at `t`).
    fn forces(&self, k: &Kernels, t: f64, out: &mut [[f64; 3]]) {
        let sys = self.sys;
        for &m in self.active {
            out[m] = [0.0; 3];
        }
        for ax in &self.axles {
            if ax.span == NO_SPAN {
                continue;
            }
            let s = ax.span;
            let (lay, sk) = (&self.layouts[s], &k.span[s]);
            for g in &lay.groups {
                let (mut f, mut f1) = (g.constant, 0.0);
                let (c0, c1) = g.complex;
                for (amp, tk) in ax.amps[c0..c1].iter().zip(&sk.complex[c0..c1]) {
                    f += amp.re;
                    f1 += re_mul(*amp, tk.dz);
                }
                let (r0, r1) = g.real;
                for (amp, tk) in ax.real[r0..r1].iter().zip(&sk.real[r0..r1]) {
                    f += amp;
                    f1 += amp * tk.dz;
                }
                out[g.mode][0] += ax.force * f;
                out[g.mode][1] += ax.force * f1;
            }
            let l = sys.span_length[s];
            let xi = ((self.v * (t - ax.delay) - sys.span_start[s]) / l).clamp(0.0, 1.0);
            let r = self.v / l;
            for &m in &lay.generic {
                let (p, p1, _) = poly3(&sys.force[m][s].poly, xi);
                out[m][0] += ax.force * p;
                out[m][1] += ax.force * p1 * r;
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Maxima.
// ---------------------------------------------------------------------------------------------

/// The peak of the cubic Hermite interpolant of `(y0, d0)`, `(y1, d1)` on `[0, h]`: `(u, value)`
/// with `u` in `[0, 1]`.
fn hermite_peak(y0: f64, d0: f64, y1: f64, d1: f64, h: f64) -> (f64, f64) {
    let dy = y1 - y0;
    let c1 = d0 * h;
    let c2 = 3.0 * dy - (2.0 * d0 + d1) * h;
    let c3 = (d0 + d1) * h - 2.0 * dy;
    let p = |u: f64| y0 + u * (c1 + u * (c2 + u * c3));
    let mut best = if y0 >= y1 { (0.0, y0) } else { (1.0, y1) };
    let mut try_u = |u: f64| {
        if (0.0..=1.0).contains(&u) {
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

/// `(y, y', y'')` at `t` from the state at `t0`: `eval(state, t0, t)`.
type ExactEval<'a> = dyn FnMut(&[[f64; 2]], f64, f64) -> (f64, f64, f64) + 'a;

/// A sampled interval that holds a local maximum (the derivative changes sign from + to -),
/// with the state at its start for exact evaluations inside it.
struct Candidate {
    estimate: f64,
    t0: f64,
    t1: f64,
    guess: f64,
    state: Vec<[f64; 2]>,
}

/// The maximum of a sampled curve `sign * y(t)` whose derivative is known at the samples: every
/// interval where the derivative changes sign from + to - is a candidate, its peak estimated by
/// cubic Hermite interpolation (error `h^4 max|y''''| / 384`, bounded here by the largest fourth
/// difference of the samples); the candidates that could beat the best are then located by a
/// safeguarded Newton iteration on the closed form, to the time tolerance.
struct Tracker {
    sign: f64,
    prev: Option<(f64, f64, f64)>,
    best: (f64, f64),
    ring: [f64; 5],
    nring: usize,
    margin: f64,
    candidates: Vec<Candidate>,
}

impl Tracker {
    fn new(sign: f64) -> Self {
        Tracker {
            sign,
            prev: None,
            best: (0.0, f64::NEG_INFINITY),
            ring: [0.0; 5],
            nring: 0,
            margin: 0.0,
            candidates: Vec::new(),
        }
    }

    /// A change of step length: the fourth differences restart.
    fn new_phase(&mut self) {
        self.nring = 0;
    }

    /// The next sample; `state` is the state at the previous sample's time.
    fn push(&mut self, t: f64, y: f64, dy: f64, state: &[[f64; 2]]) {
        let (y, dy) = (self.sign * y, self.sign * dy);
        if y > self.best.1 {
            self.best = (t, y);
        }
        let r = &mut self.ring;
        (r[0], r[1], r[2], r[3], r[4]) = (r[1], r[2], r[3], r[4], y);
        self.nring += 1;
        if self.nring >= 5 {
            let r = &self.ring;
            let d4 = r[4] - 4.0 * r[3] + 6.0 * r[2] - 4.0 * r[1] + r[0];
            self.margin = self.margin.max(d4.abs());
        }
        if let Some((t0, y0, d0)) = self.prev
            && d0 > 0.0
            && dy <= 0.0
        {
            let (u, est) = hermite_peak(y0, d0, y, dy, t - t0);
            let full = self.candidates.len() >= MAX_CANDIDATES;
            let worst = self
                .candidates
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.estimate.total_cmp(&b.1.estimate))
                .map(|(i, c)| (i, c.estimate));
            if !full || worst.is_some_and(|(_, w)| est > w) {
                let guess = t0 + u * (t - t0);
                match worst {
                    Some((i, _)) if full => {
                        // Reuse the replaced candidate's state buffer: no allocation.
                        let c = &mut self.candidates[i];
                        (c.estimate, c.t0, c.t1, c.guess) = (est, t0, t, guess);
                        c.state.clear();
                        c.state.extend_from_slice(state);
                    }
                    _ => self.candidates.push(Candidate {
                        estimate: est,
                        t0,
                        t1: t,
                        guess,
                        state: state.to_vec(),
                    }),
                }
            }
        }
        self.prev = Some((t, y, dy));
    }

    /// The maximum `(t, y)` (in the curve's own sign), with `eval(state, t0, t)` returning
    /// `(y, y', y'')` at `t` from the state at `t0`.
    fn finish(mut self, eval: &mut ExactEval<'_>, tol: f64) -> (f64, f64) {
        let top = self
            .candidates
            .iter()
            .map(|c| c.estimate)
            .fold(self.best.1, f64::max);
        // Hermite error bound (16 times the estimate from the fourth differences).
        let slack = self.margin / 24.0 + 1e-14 * top.abs();
        self.candidates
            .sort_by(|a, b| b.estimate.total_cmp(&a.estimate));
        let mut best = self.best;
        for c in &self.candidates {
            if c.estimate < top - slack || c.estimate < best.1 - slack {
                continue;
            }
            let (lo, hi) = (c.t0, c.t1);
            let r = refine(c, lo, hi, self.sign, eval, tol);
            if r.1 > best.1 {
                best = r;
            }
        }
        (best.0, self.sign * best.1)
    }
}

/// Safeguarded Newton on `y'` in `[lo, hi]` (`y'(lo) > 0 >= y'(hi)`), from the Hermite guess.
fn refine(
    c: &Candidate,
    mut lo: f64,
    mut hi: f64,
    sign: f64,
    eval: &mut ExactEval<'_>,
    tol: f64,
) -> (f64, f64) {
    let mut t = c.guess;
    let mut best = (t, f64::NEG_INFINITY);
    for _ in 0..100 {
        let (y, d1, d2) = eval(&c.state, c.t0, t);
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
        let next = if d2 < 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= tol || hi - lo <= tol {
            break;
        }
        t = next;
    }
    best
}

/// Brent's minimisation of `f` on `[a, b]` to the absolute tolerance `tol` in the abscissa.
fn brent_min(f: &mut dyn FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> (f64, f64) {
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
fn true_max(ts: &[f64], ys: &[f64], f: &mut dyn FnMut(f64) -> f64, tol: f64) -> (f64, f64) {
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
    cands.truncate(MAX_CANDIDATES);
    for &(_, j) in &cands {
        let a = ts[j.saturating_sub(1)];
        let b = ts[(j + 1).min(n - 1)];
        let (t, negv) = brent_min(&mut |t| -f(t), a, b, tol);
        if -negv > best.1 {
            best = (t, -negv);
        }
    }
    best
}

// ---------------------------------------------------------------------------------------------
// The response.
// ---------------------------------------------------------------------------------------------

/// EN 1991-2 Table 6.6 lower-bound damping ratio (fraction of critical) for span length `l` (m).
pub fn en1991_damping_ratio(bridge_type: BridgeType, l: f64) -> f64 {
    let short = (20.0 - l).max(0.0);
    let percent = match bridge_type {
        BridgeType::SteelComposite => 0.5 + 0.125 * short,
        BridgeType::PrestressedConcrete => 1.0 + 0.07 * short,
        BridgeType::FillerBeamReinforcedConcrete => 1.5 + 0.07 * short,
    };
    percent / 100.0
}

impl Damping {
    /// The damping ratio of each of `n` modes; EN 1991-2 needs a bridge that states its units.
    pub fn ratios(&self, bridge: &Bridge, n: usize) -> Result<Vec<f64>, ResponseError> {
        let check = |z: f64| {
            if z.is_finite() && (0.0..1.0).contains(&z) {
                Ok(z)
            } else {
                Err(ResponseError::InvalidDamping(format!(
                    "ratio must be in [0, 1), got {z}"
                )))
            }
        };
        match self {
            Damping::None => Ok(vec![0.0; n]),
            Damping::Ratio(z) => Ok(vec![check(*z)?; n]),
            Damping::PerMode(v) => {
                if v.len() != n {
                    return Err(ResponseError::InvalidDamping(format!(
                        "{} ratios given for {n} modes",
                        v.len()
                    )));
                }
                v.iter().map(|z| check(*z)).collect()
            }
            Damping::En1991 {
                bridge_type,
                span_length,
            } => {
                super::trains::ForceUnit::of_bridge(bridge)?;
                let l = match span_length {
                    Some(l) if l.is_finite() && *l > 0.0 => *l,
                    Some(l) => {
                        return Err(ResponseError::InvalidDamping(format!(
                            "span length must be > 0, got {l}"
                        )));
                    }
                    None => bridge.spans().iter().map(|s| s.length).fold(0.0, f64::max),
                };
                Ok(vec![en1991_damping_ratio(*bridge_type, l); n])
            }
        }
    }
}

/// A mode whose value at every measuring point is below this fraction of its largest value
/// (the point is at a node of the mode, e.g. an antisymmetric mode at mid-span) contributes
/// nothing above rounding there and is not marched.
const NODE: f64 = 1e-13;

/// Per measuring point: modal values and the exact influence line.
#[derive(Debug, Clone)]
struct PointData {
    point: MeasuringPoint,
    v: Vec<f64>,
    m: Vec<f64>,
    il: InfluenceLine,
}

/// Everything that does not depend on the speed.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    sys: ModalSystem,
    points: Vec<PointData>,
    /// Lowest circular frequency.
    pub(crate) omega1: f64,
    /// Fastest mode that matters for the deflection at some point.
    search_omega: f64,
    /// Fastest mode.
    max_omega: f64,
    /// Modes with a deflection at some point ([`NODE`]).
    active_v: Vec<usize>,
    /// Modes with a deflection or a moment at some point.
    active_vm: Vec<usize>,
    /// The march layouts of `active_v` and `active_vm`.
    layout_v: Vec<SpanLayout>,
    layout_vm: Vec<SpanLayout>,
}

fn check_points(bridge: &Bridge, points: &[MeasuringPoint]) -> Result<(), ResponseError> {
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
        let sampled_max = |m: &Mode, f: &dyn Fn(&super::global::SpanShape, f64) -> f64| {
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
                .map(|m| m.spans[p.span].moment(p.x / l))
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
                il,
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
        let active_v = pick(&|i| on_v[i]);
        let active_vm = pick(&|i| on_v[i] || on_m[i]);
        Ok(Prepared {
            layout_v: span_layouts(&sys, &active_v),
            layout_vm: span_layouts(&sys, &active_vm),
            sys,
            points: pts,
            omega1,
            search_omega,
            max_omega,
            active_v,
            active_vm,
        })
    }

    fn free_window(&self, w: &FreeWindow) -> Result<f64, ResponseError> {
        let d = match *w {
            FreeWindow::Periods(n) => n * 2.0 * std::f64::consts::PI / self.omega1,
            FreeWindow::Seconds(s) => s,
        };
        if d.is_finite() && d >= 0.0 {
            Ok(d)
        } else {
            Err(ResponseError::InvalidOptions(format!(
                "free window must be >= 0, got {d}"
            )))
        }
    }

    /// The exact static curve of point `p` under the axles, as a function of the leading
    /// axle's position `x`.
    fn static_exact_at(&self, p: usize, axles: &[Axle], x: f64) -> f64 {
        let pd = &self.points[p];
        let mut s = 0.0;
        for a in axles {
            if let Some((sp, xi)) = self.sys.locate(x - a.offset) {
                s += a.force * pd.il.value(sp, xi * self.sys.span_length[sp]);
            }
        }
        s
    }

    /// `V_m(x_r) / omega_m^2` of point `p`: the static modal curve is `sum_m c_m F_m`.
    fn static_weights(&self, p: usize) -> Vec<f64> {
        let pd = &self.points[p];
        (0..self.sys.n())
            .map(|m| pd.v[m] / (self.sys.omega[m] * self.sys.omega[m]))
            .collect()
    }

    /// Maxima of the static modal and exact curves over the leading axle's position, each
    /// `(position, value)`, on `n` samples, refined on the closed form (the modal curve by
    /// Newton on its derivative, the exact one by Brent). Independent of the speed.
    pub(crate) fn static_maxima(&self, axles: &[Axle], n: usize) -> Vec<StaticMaxima> {
        let sys = &self.sys;
        let active = &self.active_v;
        let len = axles.iter().map(|a| a.offset).fold(0.0, f64::max);
        let xmax = sys.total + len;
        let n = n.max(8 * sys.span_length.len() + 2);
        let dx = xmax / (n - 1) as f64;
        let xs: Vec<f64> = (0..n)
            .map(|k| if k + 1 == n { xmax } else { dx * k as f64 })
            .collect();
        let tol = MAXIMUM_TIME_TOLERANCE * xmax;
        // With unit speed the time of the force march is the leading axle's position.
        let ax: Vec<(f64, f64)> = axles.iter().map(|a| (a.offset, a.force)).collect();
        let layouts = &self.layout_v;
        let kern = Kernels::new(sys, active, layouts, 1.0, dx, false);
        let mut march = March::new(sys, active, layouts, 1.0, &ax);
        march.anchor_all(0.0);
        let weights: Vec<Vec<f64>> = (0..self.points.len())
            .map(|p| self.static_weights(p))
            .collect();
        let mut trackers: Vec<Tracker> = self.points.iter().map(|_| Tracker::new(1.0)).collect();
        let mut exact: Vec<Vec<f64>> = vec![Vec::with_capacity(n); self.points.len()];
        let mut f = vec![[0.0; 3]; sys.n()];
        for (j, &x) in xs.iter().enumerate() {
            if j > 0 {
                march.step_forces(&kern, xs[j - 1], x);
            }
            march.forces(&kern, x, &mut f);
            for (p, c) in weights.iter().enumerate() {
                let (mut g, mut g1) = (0.0, 0.0);
                for &m in active {
                    g += c[m] * f[m][0];
                    g1 += c[m] * f[m][1];
                }
                trackers[p].push(x, g, g1, &[]);
                exact[p].push(self.static_exact_at(p, axles, x));
            }
        }
        trackers
            .into_iter()
            .enumerate()
            .map(|(p, tr)| {
                let c = &weights[p];
                let mut f3 = vec![[0.0; 3]; sys.n()];
                let modal = tr.finish(
                    &mut |_, _, x| {
                        sys.forcing3(active, 1.0, &ax, x, &mut f3);
                        active.iter().fold((0.0, 0.0, 0.0), |acc, &m| {
                            (
                                acc.0 + c[m] * f3[m][0],
                                acc.1 + c[m] * f3[m][1],
                                acc.2 + c[m] * f3[m][2],
                            )
                        })
                    },
                    tol,
                );
                let exact = true_max(
                    &xs,
                    &exact[p],
                    &mut |x| self.static_exact_at(p, axles, x),
                    tol,
                );
                (modal, exact)
            })
            .collect()
    }

    /// Position samples the static maxima use by default.
    pub(crate) fn static_samples(&self) -> usize {
        let waves: f64 = self.max_omega.sqrt() / self.omega1.sqrt();
        ((64.0 * self.sys.span_length.len() as f64) + 16.0 * waves).min(20_000.0) as usize
    }
}

/// Quantity at a point.
#[derive(Clone, Copy, PartialEq)]
enum Quantity {
    Deflection,
    Moment,
    Acceleration,
}

/// `(y, y', y'')` of a quantity with modal weights `w` from the modal state and forces.
fn quantity3(
    sys: &ModalSystem,
    active: &[usize],
    w: &[f64],
    q: Quantity,
    st: &[[f64; 2]],
    f: &[[f64; 3]],
) -> (f64, f64, f64) {
    let o = if q == Quantity::Acceleration { 2 } else { 0 };
    let mut out = (0.0, 0.0, 0.0);
    for &m in active {
        let d = derivatives(sys.omega[m], sys.zeta[m], st[m], f[m]);
        out.0 += w[m] * d[o];
        out.1 += w[m] * d[o + 1];
        out.2 += w[m] * d[o + 2];
    }
    out
}

fn extremum(v: f64, t: f64, speed: f64) -> Extremum {
    Extremum {
        value: v,
        time: t,
        position: speed * t,
    }
}

fn intervals_for(duration: f64, omega: f64, minimum: usize) -> usize {
    let n = (duration * omega / (2.0 * std::f64::consts::PI) * SAMPLES_PER_PERIOD).ceil();
    (n.min(MAX_SEARCH_SAMPLES as f64) as usize)
        .max(minimum)
        .max(1)
}

/// Exact evaluation of a quantity anywhere in a run from a stored state.
struct Exact<'a> {
    sys: &'a ModalSystem,
    active: &'a [usize],
    v: f64,
    axles: &'a [(f64, f64)],
    state: Vec<[f64; 2]>,
    forces: Vec<[f64; 3]>,
}

impl Exact<'_> {
    /// `(y, y', y'')` at `t` of the quantity with weights `w`, from the state `s0` at `t0`.
    fn eval(
        &mut self,
        w: &[f64],
        q: Quantity,
        s0: &[[f64; 2]],
        t0: f64,
        t: f64,
    ) -> (f64, f64, f64) {
        self.state.copy_from_slice(s0);
        self.sys
            .advance_exact(self.active, &mut self.state, self.v, self.axles, t0, t - t0);
        self.sys
            .forcing3(self.active, self.v, self.axles, t, &mut self.forces);
        quantity3(self.sys, self.active, w, q, &self.state, &self.forces)
    }
}

/// The trackers of one point.
struct PointTrackers {
    forced: Tracker,
    free: Tracker,
    moment: Option<[Tracker; 2]>,
    acceleration: Option<[Tracker; 2]>,
    static_moment: f64,
}

/// The core of a response at one speed; `statics` from [`Prepared::static_maxima`]. The exact
/// exit state of every mode is computed when `exit` (the march carries only the modes that
/// matter at the points).
fn respond(
    prep: &Prepared,
    load: &MovingLoad,
    options: &ResponseOptions,
    statics: &[StaticMaxima],
    histories: bool,
    exit: bool,
) -> Result<Response, ResponseError> {
    let v = load.speed;
    if !(v.is_finite() && v > 0.0) {
        return Err(ResponseError::InvalidSpeed(v));
    }
    if options.samples < 2 || options.free_samples < 2 {
        return Err(ResponseError::InvalidOptions(
            "samples and free_samples must be >= 2".into(),
        ));
    }
    let sys = &prep.sys;
    let n = sys.n();
    let axles: Vec<(f64, f64)> = load.axles.iter().map(|a| (a.offset / v, a.force)).collect();
    let tf = (sys.total + load.length()) / v;
    let window = prep.free_window(&options.free_window)?;
    let omega_q = if options.accelerations || options.moments {
        prep.max_omega
    } else {
        prep.search_omega
    };
    let out_f = options.samples - 1;
    let out_w = options.free_samples - 1;
    let kf = intervals_for(tf, omega_q, out_f).div_ceil(out_f);
    let kw = intervals_for(window, omega_q, out_w).div_ceil(out_w);
    let (nf, nw) = (out_f * kf, if window > 0.0 { out_w * kw } else { 0 });
    let work = (nf + nw) as u64 * (n as u64) * (load.axles.len() as u64 + prep.points.len() as u64);
    if work > options.cost_limit {
        return Err(ResponseError::TooExpensive {
            cost: work,
            limit: options.cost_limit,
        });
    }
    let (active, layouts): (&[usize], &[SpanLayout]) = if options.moments {
        (&prep.active_vm, &prep.layout_vm)
    } else {
        (&prep.active_v, &prep.layout_v)
    };
    let need_forces = options.accelerations || options.moments || histories;
    let np = prep.points.len();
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
            static_moment: 0.0,
        })
        .collect();
    let static_w: Vec<Vec<f64>> = (0..np).map(|p| prep.static_weights(p)).collect();
    let static_mw: Vec<Vec<f64>> = (0..np)
        .map(|p| {
            (0..n)
                .map(|m| prep.points[p].m[m] / (sys.omega[m] * sys.omega[m]))
                .collect()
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
    let mut times = Vec::new();
    let mut st = vec![[0.0; 2]; n];
    let mut prev = st.clone();
    let mut forces = vec![[0.0; 3]; n];
    // Each point's deflection weights over the active modes, aligned with `active`.
    let weights_v: Vec<Vec<f64>> = prep
        .points
        .iter()
        .map(|pd| active.iter().map(|&m| pd.v[m]).collect())
        .collect();
    // One sample: feed the trackers, record the histories.
    let sample = |t: f64,
                  forced: bool,
                  record: bool,
                  st: &[[f64; 2]],
                  prev: &[[f64; 2]],
                  forces: &[[f64; 3]],
                  tr: &mut [PointTrackers],
                  hist: &mut [[Vec<f64>; 4]]| {
        for (p, pt) in tr.iter_mut().enumerate() {
            let pd = &prep.points[p];
            let (mut y, mut dy) = (0.0, 0.0);
            for (&m, &w) in active.iter().zip(&weights_v[p]) {
                y += w * st[m][0];
                dy += w * st[m][1];
            }
            if forced {
                pt.forced.push(t, y, dy, prev);
            } else {
                pt.free.push(t, y, dy, prev);
            }
            let mut ym = 0.0;
            if let Some(mt) = &mut pt.moment {
                let mut dym = 0.0;
                for &m in active {
                    ym += pd.m[m] * st[m][0];
                    dym += pd.m[m] * st[m][1];
                }
                mt[0].push(t, ym, dym, prev);
                mt[1].push(t, ym, dym, prev);
                if forced {
                    let s: f64 = active.iter().map(|&m| static_mw[p][m] * forces[m][0]).sum();
                    if s.abs() > pt.static_moment.abs() {
                        pt.static_moment = s;
                    }
                }
            }
            let mut ya = 0.0;
            if let Some(at) = &mut pt.acceleration {
                let mut dya = 0.0;
                for &m in active {
                    let d = derivatives(sys.omega[m], sys.zeta[m], st[m], forces[m]);
                    ya += pd.v[m] * d[2];
                    dya += pd.v[m] * d[3];
                }
                at[0].push(t, ya, dya, prev);
                at[1].push(t, ya, dya, prev);
            }
            if record {
                let h = &mut hist[p];
                h[0].push(y);
                h[1].push(if forced {
                    active.iter().map(|&m| static_w[p][m] * forces[m][0]).sum()
                } else {
                    0.0
                });
                h[2].push(ym);
                h[3].push(ya);
            }
        }
    };
    // Forced phase.
    let hf = tf / nf as f64;
    let kern = Kernels::new(sys, active, layouts, v, hf, true);
    let mut march = March::new(sys, active, layouts, v, &axles);
    march.anchor_all(0.0);
    if need_forces {
        march.forces(&kern, 0.0, &mut forces);
    }
    sample(
        0.0, true, histories, &st, &prev, &forces, &mut tr, &mut hist,
    );
    if histories {
        times.push(0.0);
    }
    for j in 0..nf {
        let t = j as f64 * hf;
        let t1 = if j + 1 == nf { tf } else { t + hf };
        // Only the active modes matter (the state at the previous sample, for candidates).
        active.iter().for_each(|&m| prev[m] = st[m]);
        march.step(&kern, &mut st, t, t1);
        if need_forces {
            march.forces(&kern, t1, &mut forces);
        }
        let record = histories && (j + 1) % kf == 0;
        sample(t1, true, record, &st, &prev, &forces, &mut tr, &mut hist);
        if record {
            times.push(t1);
        }
    }
    let exit_state = if !exit {
        Vec::new()
    } else if active.len() == n {
        st.clone()
    } else {
        let all: Vec<usize> = (0..n).collect();
        let mut e = vec![[0.0; 2]; n];
        sys.advance_exact(&all, &mut e, v, &axles, 0.0, tf);
        e
    };
    // Free window: no force.
    for pt in tr.iter_mut() {
        for t in pt.moment.iter_mut().chain(pt.acceleration.iter_mut()) {
            t[0].new_phase();
            t[1].new_phase();
        }
    }
    forces.iter_mut().for_each(|f| *f = [0.0; 3]);
    if nw > 0 {
        let hw = window / nw as f64;
        let kern = Kernels::free_only(sys, active, hw);
        // The free phase's own first sample (the end of the forced phase), for its maximum only.
        for (p, pt) in tr.iter_mut().enumerate() {
            let pd = &prep.points[p];
            let (mut y, mut dy) = (0.0, 0.0);
            for &m in active {
                y += pd.v[m] * st[m][0];
                dy += pd.v[m] * st[m][1];
            }
            pt.free.push(tf, y, dy, &st);
        }
        for j in 0..nw {
            let t = tf + j as f64 * hw;
            let t1 = t + hw;
            active.iter().for_each(|&m| prev[m] = st[m]);
            kern.free_step(active, &mut st);
            let record = histories && (j + 1) % kw == 0;
            sample(t1, false, record, &st, &prev, &forces, &mut tr, &mut hist);
            if record {
                times.push(t1);
            }
        }
    }
    // Refinement on the closed form.
    let tol_f = MAXIMUM_TIME_TOLERANCE * tf;
    let tol_w = MAXIMUM_TIME_TOLERANCE * window.max(tf);
    let tol_all = MAXIMUM_TIME_TOLERANCE * (tf + window);
    let mut ev = Exact {
        sys,
        active,
        v,
        axles: &axles,
        state: vec![[0.0; 2]; n],
        forces: vec![[0.0; 3]; n],
    };
    let mut points = Vec::with_capacity(np);
    for (p, pt) in tr.into_iter().enumerate() {
        let pd = &prep.points[p];
        let (td, vd) = pt.forced.finish(
            &mut |s0, t0, t| ev.eval(&pd.v, Quantity::Deflection, s0, t0, t),
            tol_f,
        );
        let free_max = if nw > 0 {
            let (t, y) = pt.free.finish(
                &mut |s0, t0, t| ev.eval(&pd.v, Quantity::Deflection, s0, t0, t),
                tol_w,
            );
            extremum(y, t, v)
        } else {
            extremum(0.0, tf, v)
        };
        // The (max, min) trackers of one quantity, refined on the closed form.
        let mut both = |[mx, mn]: [Tracker; 2], weights: &[f64], q: Quantity| {
            let mut eval = |s0: &[[f64; 2]], t0: f64, t: f64| ev.eval(weights, q, s0, t0, t);
            (mx.finish(&mut eval, tol_all), mn.finish(&mut eval, tol_all))
        };
        let moment = pt.moment.map(|pair| {
            let ((t1, y1), (t2, y2)) = both(pair, &pd.m, Quantity::Moment);
            MomentExtrema {
                max: extremum(y1, t1, v),
                min: extremum(y2, t2, v),
                static_extreme: pt.static_moment,
            }
        });
        let acceleration = pt.acceleration.map(|pair| {
            let ((t1, y1), (t2, y2)) = both(pair, &pd.v, Quantity::Acceleration);
            AccelerationExtrema {
                max: extremum(y1, t1, v),
                min: extremum(y2, t2, v),
                peak: y1.abs().max(y2.abs()),
            }
        });
        let ((xs, vs), (xe, ve)) = statics[p];
        let amplification = if vs > 0.0 {
            100.0 * (vd - vs) / vs
        } else {
            0.0
        };
        let history = if histories {
            let [dynamic, static_modal, ms, acc] = std::mem::take(&mut hist[p]);
            let static_exact = times
                .iter()
                .map(|&t| prep.static_exact_at(p, &load.axles, v * t))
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
    let position = times.iter().map(|t| t * v).collect();
    Ok(Response {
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

fn all_finite(r: &Response) -> bool {
    let ex = |e: &Extremum| e.value.is_finite() && e.time.is_finite() && e.position.is_finite();
    r.points.iter().all(|p| {
        ex(&p.dynamic_max)
            && ex(&p.static_max)
            && ex(&p.static_exact_max)
            && ex(&p.free_max)
            && p.amplification.is_finite()
            && p.moment
                .is_none_or(|m| ex(&m.max) && ex(&m.min) && m.static_extreme.is_finite())
            && p.acceleration.is_none_or(|a| ex(&a.max) && ex(&a.min))
            && p.history.as_ref().is_none_or(|h| {
                h.dynamic
                    .iter()
                    .chain(&h.static_modal)
                    .chain(&h.static_exact)
                    .all(|x| x.is_finite())
                    && h.moment
                        .as_ref()
                        .is_none_or(|m| m.iter().all(|x| x.is_finite()))
                    && h.acceleration
                        .as_ref()
                        .is_none_or(|m| m.iter().all(|x| x.is_finite()))
            })
    }) && r
        .exit_state
        .iter()
        .all(|s| s[0].is_finite() && s[1].is_finite())
}

/// Response of the bridge to a moving load at the measuring points (Eqs. 29-33), with the modes
/// given (mass-normalised, as [`super::natural_modes`] returns them) and the theory they were
/// computed with (for the exact static influence line of [`super::statics`]).
pub fn moving_load_response(
    bridge: &Bridge,
    theory: &Theory,
    modes: &[Mode],
    load: &MovingLoad,
    points: &[MeasuringPoint],
    options: &ResponseOptions,
) -> Result<Response, ResponseError> {
    check_axles(&load.axles)?;
    if !(load.speed.is_finite() && load.speed > 0.0) {
        return Err(ResponseError::InvalidSpeed(load.speed));
    }
    options.progress.plan(1);
    options.progress.check()?;
    let prep = Prepared::new(bridge, theory, modes, points, &options.damping)?;
    let statics = prep.static_maxima(&load.axles, prep.static_samples().max(options.samples));
    let r = respond(&prep, load, options, &statics, options.histories, true)?;
    options.progress.advance(1);
    if !all_finite(&r) {
        return Err(ResponseError::InvalidOptions(
            "the response is not finite (numerical failure); please report".into(),
        ));
    }
    Ok(r)
}

/// Maxima only (no histories, no exit state) at one speed, for sweeps and envelopes.
pub(crate) fn maxima_at_speed(
    prep: &Prepared,
    load: &MovingLoad,
    options: &ResponseOptions,
    statics: &[StaticMaxima],
) -> Result<Response, ResponseError> {
    options.progress.check()?;
    let r = respond(prep, load, options, statics, false, false)?;
    options.progress.advance(1);
    if !all_finite(&r) {
        return Err(ResponseError::InvalidOptions(
            "the response is not finite (numerical failure); please report".into(),
        ));
    }
    Ok(r)
}

/// The static deflection at a point with the given modes under a unit force at `(span, x)`:
/// `sum_m V_m(x_r) V_m(x) / omega_m^2` (the `v -> 0` limit of Eq. 32).
pub fn modal_static_deflection(
    modes: &[Mode],
    point: MeasuringPoint,
    load_span: usize,
    load_x: f64,
) -> f64 {
    modes
        .iter()
        .map(|m| {
            m.deflection(point.span, point.x) * m.deflection(load_span, load_x)
                / (m.omega * m.omega)
        })
        .sum()
}

/// Per point: `(position, value)` of the static modal maximum and of the exact static maximum.
pub(crate) type StaticMaxima = ((f64, f64), (f64, f64));
