//! Work estimates of moving-load computations, for refusing a request before it runs.

use super::DEFAULT_SAMPLES;
use crate::engine::modes::Mode;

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

/// Work of one march over `samples` samples with `modes` marched modes and `points` points,
/// `nq` quantities per sample (plus the moments' products): in the units of [`response_cost`].
pub(super) fn march_work(
    samples: usize,
    modes: usize,
    points: usize,
    nq: usize,
    moments: bool,
) -> u64 {
    let per_mode = 24 + 2 * points * (nq + if moments { 3 } else { 0 });
    samples as u64 * modes as u64 * per_mode as u64 / 64
}
