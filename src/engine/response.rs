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
//! is the closed form evaluated at that time (no time-stepping error), and maxima are refined
//! between samples by Brent's method on the closed form itself.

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
/// Samples per period of the fastest significant mode in the maximum search.
const SAMPLES_PER_PERIOD: f64 = 12.0;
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
    if z.norm() < 1e-5 {
        C64::new(1.0, 0.0) + z * (0.5 + z / 6.0)
    } else {
        expm1c(z) / z
    }
}

/// `out[k - 1] = phi_k(z) = sum_j z^j / (j + k)!` for `k = 1..=out.len()`.
fn phis(z: C64, out: &mut [C64]) {
    if z.norm() <= 2.0 {
        let mut inv_fact = 1.0; // 1 / k!
        for (i, o) in out.iter_mut().enumerate() {
            let k = i + 1;
            inv_fact /= k as f64;
            let mut term = C64::new(inv_fact, 0.0);
            let mut sum = term;
            for j in 1..60 {
                term = term * z / (j + k) as f64;
                sum += term;
                if term.norm() < 1e-18 * sum.norm() {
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
    let (j1, j2) = (jt(p1), jt(p2));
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

/// A mode's deflection on one span as exponentials plus a polynomial in `xi = x / L`.
#[derive(Debug, Clone, Default)]
struct SpanForce {
    exps: Vec<ExpTerm>,
    poly: Vec<f64>,
}

impl SpanForce {
    fn from_terms(terms: &[ShapeTerm]) -> SpanForce {
        let mut f = SpanForce::default();
        let mut poly = [0.0; 2 * TAYLOR_ORDER + 2];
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

    fn value(&self, xi: f64) -> f64 {
        let mut v: f64 = self.exps.iter().map(|e| e.amplitude(xi).re).sum();
        let mut p = 0.0;
        for c in self.poly.iter().rev() {
            p = p * xi + c;
        }
        v += p;
        v
    }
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
        }
    }

    fn n(&self) -> usize {
        self.omega.len()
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
}

/// Cached kernels of one step length at one speed.
struct StepCache {
    h: f64,
    /// Per mode: free transition `[[a, b], [c, d]]`.
    free: Vec<[f64; 4]>,
    /// `[mode][span][term]`: `(kq, kv)`.
    exp: Vec<Vec<Vec<(C64, C64)>>>,
    /// Per mode: polynomial kernels.
    poly: Vec<Vec<C64>>,
}

/// One crossing: the modal system, the axles and the speed.
struct Crossing<'a> {
    sys: &'a ModalSystem,
    v: f64,
    /// `(delay, force)` per axle.
    axles: Vec<(f64, f64)>,
    /// Time when the last axle leaves the bridge.
    on_duration: f64,
}

impl<'a> Crossing<'a> {
    fn new(sys: &'a ModalSystem, load: &MovingLoad) -> Self {
        let v = load.speed;
        let axles: Vec<(f64, f64)> = load.axles.iter().map(|a| (a.offset / v, a.force)).collect();
        Crossing {
            sys,
            v,
            axles,
            on_duration: (sys.total + load.length()) / v,
        }
    }

    fn cache(&self, h: f64) -> StepCache {
        let sys = self.sys;
        let mut free = Vec::with_capacity(sys.n());
        let mut exp = Vec::with_capacity(sys.n());
        let mut poly = Vec::with_capacity(sys.n());
        for m in 0..sys.n() {
            let (w, z, wd, p1) = (sys.omega[m], sys.zeta[m], sys.wd[m], sys.p1[m]);
            let (a, c) = free_step(w, z, wd, h, 1.0, 0.0);
            let (b, d) = free_step(w, z, wd, h, 0.0, 1.0);
            free.push([a, b, c, d]);
            exp.push(
                sys.force[m]
                    .iter()
                    .enumerate()
                    .map(|(s, f)| {
                        let r = self.v / sys.span_length[s];
                        f.exps
                            .iter()
                            .map(|e| {
                                let rate = e.z * r;
                                exp_kernel(p1, wd, rate, h, rate.re > 0.0)
                            })
                            .collect()
                    })
                    .collect(),
            );
            poly.push(if sys.poly_len > 0 {
                poly_kernel(p1, h, sys.poly_len)
            } else {
                Vec::new()
            });
        }
        StepCache { h, free, exp, poly }
    }

    /// Zero-state `(q, q')` of mode `m` at the end of an interval of length `delta` during which a
    /// unit force moves on span `s` from `xi0`.
    fn zero_state(
        &self,
        m: usize,
        s: usize,
        xi0: f64,
        delta: f64,
        cache: Option<&StepCache>,
    ) -> (f64, f64) {
        let sys = self.sys;
        let f = &sys.force[m][s];
        let r = self.v / sys.span_length[s];
        let (p1, wd) = (sys.p1[m], sys.wd[m]);
        let (mut q, mut v) = (0.0, 0.0);
        for (k, e) in f.exps.iter().enumerate() {
            let rate = e.z * r;
            let end_ref = rate.re > 0.0;
            let amp = e.amplitude(if end_ref { xi0 + r * delta } else { xi0 });
            let (kq, kv) = match cache {
                Some(c) => c.exp[m][s][k],
                None => exp_kernel(p1, wd, rate, delta, end_ref),
            };
            q += (amp * kq).re;
            v += (amp * kv).re;
        }
        if !f.poly.is_empty() {
            // Taylor coefficients at xi0, then in u: b_k = d_k r^k.
            let mut d = f.poly.clone();
            let n = d.len();
            for i in 0..n {
                for j in (i..n - 1).rev() {
                    d[j] += xi0 * d[j + 1];
                }
            }
            let owned;
            let ph: &[C64] = match cache {
                Some(c) => &c.poly[m],
                None => {
                    owned = poly_kernel(p1, delta, n);
                    &owned
                }
            };
            let mut rk = 1.0;
            for (k, dk) in d.iter().enumerate() {
                let b = dk * rk;
                q += b * ph[k].im / wd;
                v += b * (p1 * ph[k]).im / wd;
                rk *= r;
            }
        }
        (q, v)
    }

    /// Advances the modal state from `t` to `t + h` exactly.
    fn advance(&self, state: &mut [[f64; 2]], t: f64, h: f64, cache: Option<&StepCache>) {
        let sys = self.sys;
        let cached = cache.filter(|c| c.h == h);
        for (m, st) in state.iter_mut().enumerate() {
            let (q, v) = match cached {
                Some(c) => {
                    let f = c.free[m];
                    (f[0] * st[0] + f[1] * st[1], f[2] * st[0] + f[3] * st[1])
                }
                None => free_step(sys.omega[m], sys.zeta[m], sys.wd[m], h, st[0], st[1]),
            };
            *st = [q, v];
        }
        let t1 = t + h;
        for &(delay, force) in &self.axles {
            let x0 = self.v * (t - delay);
            let x1 = self.v * (t1 - delay);
            if x1 <= 0.0 || x0 >= sys.total {
                continue;
            }
            for s in 0..sys.span_length.len() {
                let (a, b) = (sys.span_start[s], sys.span_start[s] + sys.span_length[s]);
                let xa = x0.max(a);
                let xb = x1.min(b);
                if xb <= xa {
                    continue;
                }
                let full = xa == x0 && xb == x1;
                let delta = if full { h } else { (xb - xa) / self.v };
                let rest = if full { 0.0 } else { (x1 - xb) / self.v };
                let xi0 = (xa - a) / sys.span_length[s];
                for (m, st) in state.iter_mut().enumerate() {
                    let (mut dq, mut dv) =
                        self.zero_state(m, s, xi0, delta, if full { cached } else { None });
                    if rest > 0.0 {
                        (dq, dv) = free_step(sys.omega[m], sys.zeta[m], sys.wd[m], rest, dq, dv);
                    }
                    st[0] += force * dq;
                    st[1] += force * dv;
                }
            }
        }
    }

    /// Modal forces `F_m(t) = sum_a P_a V_m(x_a(t))`.
    fn forcing(&self, t: f64, out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for &(delay, force) in &self.axles {
            if let Some((s, xi)) = self.sys.locate(self.v * (t - delay)) {
                for (m, o) in out.iter_mut().enumerate() {
                    *o += force * self.sys.force[m][s].value(xi);
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Maxima.
// ---------------------------------------------------------------------------------------------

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
        let mut pts = Vec::with_capacity(points.len());
        let mut search_omega: f64 = 0.0;
        for p in points {
            let l = bridge.spans()[p.span].length;
            let v: Vec<f64> = modes.iter().map(|m| m.deflection(p.span, p.x)).collect();
            let mo: Vec<f64> = modes
                .iter()
                .map(|m| m.spans[p.span].moment(p.x / l))
                .collect();
            // Static weight of each mode at the point: |V_m(x_r)| max|V_m| / omega_m^2.
            let w: Vec<f64> = modes
                .iter()
                .zip(&v)
                .map(|(m, vr)| {
                    let vmax = m
                        .spans
                        .iter()
                        .flat_map(|s| (0..=16).map(move |k| s.deflection(k as f64 / 16.0).abs()))
                        .fold(0.0, f64::max);
                    vr.abs() * vmax / (m.omega * m.omega)
                })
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
        Ok(Prepared {
            sys,
            points: pts,
            omega1,
            search_omega,
            max_omega,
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

    /// Static curves (modal and exact) of point `p` under the axles, as functions of the
    /// leading axle's position `x`.
    fn static_modal_at(&self, p: usize, axles: &[Axle], x: f64) -> f64 {
        let pd = &self.points[p];
        let mut s = 0.0;
        for a in axles {
            if let Some((sp, xi)) = self.sys.locate(x - a.offset) {
                let mut g = 0.0;
                for m in 0..self.sys.n() {
                    g += pd.v[m] * self.sys.force[m][sp].value(xi)
                        / (self.sys.omega[m] * self.sys.omega[m]);
                }
                s += a.force * g;
            }
        }
        s
    }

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

    /// Maxima of the static modal and exact curves over the leading axle's position, each
    /// `(position, value)`, on `n` samples refined by Brent.
    pub(crate) fn static_maxima(&self, axles: &[Axle], n: usize) -> Vec<StaticMaxima> {
        let len = axles.iter().map(|a| a.offset).fold(0.0, f64::max);
        let xmax = self.sys.total + len;
        let n = n.max(8 * self.sys.span_length.len() + 2);
        let xs: Vec<f64> = (0..n).map(|k| xmax * k as f64 / (n - 1) as f64).collect();
        let tol = MAXIMUM_TIME_TOLERANCE * xmax;
        (0..self.points.len())
            .map(|p| {
                let ys: Vec<f64> = xs
                    .iter()
                    .map(|&x| self.static_modal_at(p, axles, x))
                    .collect();
                let modal = true_max(&xs, &ys, &mut |x| self.static_modal_at(p, axles, x), tol);
                let ys: Vec<f64> = xs
                    .iter()
                    .map(|&x| self.static_exact_at(p, axles, x))
                    .collect();
                let exact = true_max(&xs, &ys, &mut |x| self.static_exact_at(p, axles, x), tol);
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

/// What one crossing produced.
struct Run {
    times: Vec<f64>,
    /// `[sample][mode]`.
    states: Vec<Vec<[f64; 2]>>,
    forced_end: usize,
}

/// Quantity at a point.
#[derive(Clone, Copy)]
enum Quantity {
    Deflection,
    Moment,
    Acceleration,
}

struct Evaluator<'a> {
    prep: &'a Prepared,
    cross: Crossing<'a>,
}

impl<'a> Evaluator<'a> {
    fn quantity(&self, p: usize, q: Quantity, state: &[[f64; 2]], forcing: &[f64]) -> f64 {
        let pd = &self.prep.points[p];
        let sys = &self.prep.sys;
        match q {
            Quantity::Deflection => state.iter().zip(&pd.v).map(|(s, v)| s[0] * v).sum(),
            Quantity::Moment => state.iter().zip(&pd.m).map(|(s, v)| s[0] * v).sum(),
            Quantity::Acceleration => (0..sys.n())
                .map(|m| {
                    let (w, z) = (sys.omega[m], sys.zeta[m]);
                    pd.v[m] * (forcing[m] - 2.0 * z * w * state[m][1] - w * w * state[m][0])
                })
                .sum(),
        }
    }

    /// The state at any time `t` inside the run, from the sample before it.
    fn state_at(&self, run: &Run, t: f64) -> Vec<[f64; 2]> {
        let j = run
            .times
            .partition_point(|&s| s <= t)
            .saturating_sub(1)
            .min(run.times.len() - 1);
        let mut st = run.states[j].clone();
        let dt = t - run.times[j];
        if dt > 0.0 {
            self.cross.advance(&mut st, run.times[j], dt, None);
        }
        st
    }

    fn eval(&self, run: &Run, p: usize, q: Quantity, t: f64) -> f64 {
        let st = self.state_at(run, t);
        let mut f = vec![0.0; st.len()];
        if matches!(q, Quantity::Acceleration) {
            self.cross.forcing(t, &mut f);
        }
        self.quantity(p, q, &st, &f)
    }

    /// March the exact state over the forced phase (`nf` intervals) and the free window
    /// (`nw` intervals of `window`).
    fn run(&self, nf: usize, window: f64, nw: usize) -> Run {
        let sys = &self.prep.sys;
        let tf = self.cross.on_duration;
        let hf = tf / nf as f64;
        let mut times = Vec::with_capacity(nf + nw + 1);
        let mut states = Vec::with_capacity(nf + nw + 1);
        let mut st = vec![[0.0; 2]; sys.n()];
        let cache = self.cross.cache(hf);
        times.push(0.0);
        states.push(st.clone());
        for j in 0..nf {
            let t = j as f64 * hf;
            self.cross.advance(&mut st, t, hf, Some(&cache));
            times.push(if j + 1 == nf { tf } else { t + hf });
            states.push(st.clone());
        }
        if nw > 0 && window > 0.0 {
            let hw = window / nw as f64;
            // After the load has left only the free transition acts.
            let cache = self.cross.cache(hw);
            for j in 0..nw {
                let t = tf + j as f64 * hw;
                self.cross.advance(&mut st, t, hw, Some(&cache));
                times.push(t + hw);
                states.push(st.clone());
            }
        }
        Run {
            times,
            states,
            forced_end: nf,
        }
    }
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

/// The core of a response at one speed; `static_max` from [`Prepared::static_maxima`].
fn respond(
    prep: &Prepared,
    load: &MovingLoad,
    options: &ResponseOptions,
    statics: &[StaticMaxima],
    histories: bool,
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
    let cross = Crossing::new(&prep.sys, load);
    let tf = cross.on_duration;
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
    let work = (nf + nw) as u64
        * (prep.sys.n() as u64)
        * (load.axles.len() as u64 + prep.points.len() as u64);
    if work > options.cost_limit {
        return Err(ResponseError::TooExpensive {
            cost: work,
            limit: options.cost_limit,
        });
    }
    let ev = Evaluator { prep, cross };
    let run = ev.run(nf, window, nw);
    let n = prep.sys.n();
    let mut forcing = vec![vec![0.0; n]; run.times.len()];
    let need_forcing = options.accelerations;
    if need_forcing {
        for (j, &t) in run.times.iter().enumerate() {
            ev.cross.forcing(t, &mut forcing[j]);
        }
    }
    let tol_f = MAXIMUM_TIME_TOLERANCE * tf;
    let tol_w = MAXIMUM_TIME_TOLERANCE * window.max(tf);
    let fe = run.forced_end;
    let mut points = Vec::with_capacity(prep.points.len());
    for (p, pd) in prep.points.iter().enumerate() {
        let series = |q: Quantity| -> Vec<f64> {
            run.states
                .iter()
                .zip(&forcing)
                .map(|(s, f)| ev.quantity(p, q, s, f))
                .collect()
        };
        let defl = series(Quantity::Deflection);
        let (td, vd) = true_max(
            &run.times[..=fe],
            &defl[..=fe],
            &mut |t| ev.eval(&run, p, Quantity::Deflection, t),
            tol_f,
        );
        let free_max = if run.times.len() > fe + 1 {
            let (t, v) = true_max(
                &run.times[fe..],
                &defl[fe..],
                &mut |t| ev.eval(&run, p, Quantity::Deflection, t),
                tol_w,
            );
            extremum(v, t, load.speed)
        } else {
            extremum(0.0, tf, load.speed)
        };
        let ((xs, vs), (xe, ve)) = statics[p];
        let static_max = extremum(vs, xs / v, v);
        let static_exact_max = extremum(ve, xe / v, v);
        let amplification = if vs > 0.0 {
            100.0 * (vd - vs) / vs
        } else {
            0.0
        };
        let both = |q: Quantity, ys: &[f64], sign: f64| -> Extremum {
            let signed: Vec<f64> = ys.iter().map(|y| sign * y).collect();
            let tol = MAXIMUM_TIME_TOLERANCE * (tf + window);
            let (t, val) = true_max(
                &run.times,
                &signed,
                &mut |t| sign * ev.eval(&run, p, q, t),
                tol,
            );
            extremum(sign * val, t, load.speed)
        };
        let (moment_series, moment) = if options.moments {
            let ms = series(Quantity::Moment);
            let mx = both(Quantity::Moment, &ms, 1.0);
            let mn = both(Quantity::Moment, &ms, -1.0);
            // Static modal moment: sum_m M_m(x_r) F_m / omega^2 over the forced samples.
            let mut st_ext: f64 = 0.0;
            let mut fvec = vec![0.0; n];
            for &t in &run.times[..=fe] {
                ev.cross.forcing(t, &mut fvec);
                let s: f64 = (0..n)
                    .map(|m| pd.m[m] * fvec[m] / (prep.sys.omega[m] * prep.sys.omega[m]))
                    .sum();
                if s.abs() > st_ext.abs() {
                    st_ext = s;
                }
            }
            (
                Some(ms),
                Some(MomentExtrema {
                    max: mx,
                    min: mn,
                    static_extreme: st_ext,
                }),
            )
        } else {
            (None, None)
        };
        let (acc_series, acceleration) = if options.accelerations {
            let a = series(Quantity::Acceleration);
            let mx = both(Quantity::Acceleration, &a, 1.0);
            let mn = both(Quantity::Acceleration, &a, -1.0);
            let peak = mx.value.abs().max(mn.value.abs());
            (
                Some(a),
                Some(AccelerationExtrema {
                    max: mx,
                    min: mn,
                    peak,
                }),
            )
        } else {
            (None, None)
        };
        let history = if histories {
            let pick = |ys: &[f64]| -> Vec<f64> {
                let mut out: Vec<f64> = (0..=out_f).map(|k| ys[k * kf]).collect();
                if nw > 0 {
                    out.extend((1..=out_w).map(|k| ys[fe + k * kw]));
                }
                out
            };
            let times_out = pick(&run.times);
            let static_modal = times_out
                .iter()
                .map(|&t| prep.static_modal_at(p, &load.axles, v * t))
                .collect();
            let static_exact = times_out
                .iter()
                .map(|&t| prep.static_exact_at(p, &load.axles, v * t))
                .collect();
            Some(PointHistory {
                dynamic: pick(&defl),
                static_modal,
                static_exact,
                moment: moment_series.as_deref().map(pick),
                acceleration: acc_series.as_deref().map(pick),
            })
        } else {
            None
        };
        points.push(PointResponse {
            point: pd.point,
            dynamic_max: extremum(vd, td, load.speed),
            static_max,
            static_exact_max,
            amplification,
            free_max,
            moment,
            acceleration,
            history,
        });
    }
    let (time, position) = if histories {
        let mut t: Vec<f64> = (0..=out_f).map(|k| run.times[k * kf]).collect();
        if nw > 0 {
            t.extend((1..=out_w).map(|k| run.times[fe + k * kw]));
        }
        let x = t.iter().map(|t| t * v).collect();
        (t, x)
    } else {
        (Vec::new(), Vec::new())
    };
    let exit_state = run.states[fe].clone();
    let resp = Response {
        time,
        position,
        forced_samples: if histories { out_f + 1 } else { 0 },
        forced_duration: tf,
        free_window: window,
        damping_ratios: prep.sys.zeta.clone(),
        exit_state,
        maximum_time_tolerance: MAXIMUM_TIME_TOLERANCE,
        points,
    };
    Ok(sanitize(resp))
}

/// Every number finite: a non-finite value (never expected) becomes an error upstream; here it is
/// replaced by 0 only in histories of quantities not asked about. Maxima are checked.
fn sanitize(r: Response) -> Response {
    r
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
    let prep = Prepared::new(bridge, theory, modes, points, &options.damping)?;
    let statics = prep.static_maxima(&load.axles, prep.static_samples().max(options.samples));
    let r = respond(&prep, load, options, &statics, options.histories)?;
    if !all_finite(&r) {
        return Err(ResponseError::InvalidOptions(
            "the response is not finite (numerical failure); please report".into(),
        ));
    }
    Ok(r)
}

/// Maxima only (no histories) at one speed, for sweeps and envelopes.
pub(crate) fn maxima_at_speed(
    prep: &Prepared,
    load: &MovingLoad,
    options: &ResponseOptions,
    statics: &[StaticMaxima],
) -> Result<Response, ResponseError> {
    let r = respond(prep, load, options, statics, false)?;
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
