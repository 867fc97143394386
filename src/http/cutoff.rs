//! The modes a request asks for: `max_frequency` resolved to Hz (a number as given, `"en1990"`
//! from the bridge's first natural frequencies), the expected mode count checked against the
//! server's limit before anything expensive runs, the `mode_cutoff` that every response reports,
//! and the mode solve's errors as problems.

use super::dto::cutoff::{CutoffRuleDto, FrequencyRuleDto, MaxFrequencyDto, ModeCutoffDto};
use super::dto::problem::FieldProblem;
use super::problem::Problem;
use crate::engine::cutoff::{en1990_cutoff, en1990_seconds};
use crate::engine::{self, ModesError, modes::Solver};
use crate::model::Bridge;

/// A frequency limit, resolved to Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencyLimit {
    /// The limit [Hz].
    pub hz: f64,
    /// `en1990` or `max_frequency`.
    pub rule: CutoffRuleDto,
    /// f1 and f3 [Hz] of the `en1990` rule.
    pub f1_f3: Option<(f64, f64)>,
}

/// Resolves `max_frequency` to Hz: a number as given, `"en1990"` from the bridge's first three
/// natural frequencies (computed by `solver`, frequencies only).
pub fn resolve(
    solver: &Solver<'_>,
    max_frequency: Option<MaxFrequencyDto>,
    serial_limit: f64,
) -> Result<Option<FrequencyLimit>, Problem> {
    if let Some(MaxFrequencyDto::Rule(FrequencyRuleDto::En1990)) = max_frequency {
        // The rule's own solve (the first three frequencies) is estimated like every other.
        let estimate = en1990_seconds(solver).map_err(modes_error)?;
        engine::modes::cost::check(estimate, serial_limit).map_err(modes_error)?;
    }
    match max_frequency {
        None => Ok(None),
        Some(MaxFrequencyDto::Hz(hz)) => Ok(Some(FrequencyLimit {
            hz,
            rule: CutoffRuleDto::MaxFrequency,
            f1_f3: None,
        })),
        Some(MaxFrequencyDto::Rule(FrequencyRuleDto::En1990)) => {
            let c = en1990_cutoff(solver).map_err(modes_error)?;
            Ok(Some(FrequencyLimit {
                hz: c.frequency,
                rule: CutoffRuleDto::En1990,
                f1_f3: Some((c.f1, c.f3)),
            }))
        }
    }
}

/// The cut-off to report for the modes a limit gave: the count's when `max_modes` was given and
/// reached, the frequency limit's otherwise.
pub fn report(
    limit: Option<FrequencyLimit>,
    max_modes: Option<usize>,
    modes: &[engine::Mode],
) -> ModeCutoffDto {
    let top = modes.iter().map(|m| m.frequency()).fold(0.0, f64::max);
    let count_reached = max_modes.is_some_and(|k| modes.len() >= k);
    match limit {
        Some(l) if !count_reached => ModeCutoffDto {
            rule: l.rule,
            frequency: l.hz,
            modes: modes.len(),
            f1: l.f1_f3.map(|f| f.0),
            f3: l.f1_f3.map(|f| f.1),
        },
        _ => ModeCutoffDto {
            rule: CutoffRuleDto::MaxModes,
            frequency: top,
            modes: modes.len(),
            f1: None,
            f3: None,
        },
    }
}

/// Maps an engine error to a problem.
pub fn modes_error(e: ModesError) -> Problem {
    match e {
        ModesError::NoLimit => Problem::validation(vec![FieldProblem {
            pointer: "/max_modes".into(),
            detail: e.to_string(),
        }]),
        ModesError::TooLarge { limit, estimate } => Problem::over_limit(
            format!(
                "the requested range holds about {estimate} span frequencies, over the engine's limit \
                 of {limit}; lower max_modes or max_frequency"
            ),
            None,
            limit as f64,
            estimate as f64,
        ),
        ModesError::WorkLimit { .. } => Problem::unsolvable(format!(
            "{e}; check the bridge's proportions or lower max_modes / max_frequency"
        )),
        ModesError::Unphysical { span, ref detail } => Problem::validation(vec![FieldProblem {
            pointer: format!("/bridge/spans/{span}"),
            detail: detail.clone(),
        }]),
        ModesError::Inconsistent { .. } => Problem::unsolvable(format!(
            "{e}; this happens only for extreme inputs: check the bridge's proportions"
        )),
        ModesError::TooExpensive { cost, limit } => Problem::over_limit(
            format!(
                "the request's estimated work of {cost:.3} core-seconds exceeds the server's limit of \
                 {limit:.3} core-seconds for the mode solve (its deadline on the one core the solve \
                 uses); lower max_modes or max_frequency, or use fewer spans"
            ),
            None,
            limit,
            cost,
        ),
        // Only the server cancels (a client gone, a deadline passed): nobody reads this.
        ModesError::Cancelled => Problem::internal("the computation was cancelled"),
    }
}

/// Circular frequency for a limit in Hz.
pub fn omega_of(hz: f64) -> f64 {
    2.0 * std::f64::consts::PI * hz
}

/// A cheap lower bound of the number of modes below `omega` (rad/s): per span, the simply
/// supported frequencies of a Bernoulli-Euler beam under the cable's tension,
/// `m omega_k^2 = E I k^4 + H_w k^2` with `k = j pi / L` (`H_w` 0 in an unsuspended span),
/// lie above the Timoshenko girder's, and the cable forces, tower couplings, continuity and
/// clamped ends move the count by at most one per constraint (an elastic bearing only adds
/// freedom, so raises the count).
pub fn mode_count_lower_bound(bridge: &Bridge, omega: f64) -> f64 {
    let mut total = 0.0;
    for (i, s) in bridge.spans().iter().enumerate() {
        let h = bridge.span_cable_tension(i);
        let ei = s.bending_stiffness();
        let m = bridge.mass_per_length(i);
        let w2 = m * omega * omega;
        let k2 = 2.0 * w2 / (h + (h * h + 4.0 * ei * w2).sqrt());
        let n = (s.length * k2.sqrt() / std::f64::consts::PI).floor();
        total += if n.is_finite() { n } else { f64::MAX };
    }
    let constraints = (bridge.cable_unknowns() + 2 * bridge.spans().len()) as f64;
    (total - constraints).max(0.0)
}

/// The number of modes a request will get, checked against the server's mode limit before
/// anything expensive runs (`max_modes` is assumed already checked against it).
pub fn expected_modes(
    bridge: &Bridge,
    solver: &engine::modes::Solver<'_>,
    max_modes: Option<usize>,
    max_frequency: Option<f64>,
    limit: usize,
) -> Result<usize, Problem> {
    let expected = max_modes.unwrap_or(usize::MAX);
    let (Some(hz), None) = (max_frequency, max_modes) else {
        return Ok(expected);
    };
    let w = omega_of(hz);
    let bound = mode_count_lower_bound(bridge, w).min(1e18);
    let n = if bound > limit as f64 {
        bound
    } else {
        solver.count_below(w).map_err(modes_error)? as f64
    };
    if n > limit as f64 {
        return Err(Problem::over_limit(
            format!(
                "max_frequency = {hz:e} Hz holds {}{n:.0} modes, over the server's limit of {limit} modes; \
                 lower max_frequency or give max_modes",
                if bound > limit as f64 {
                    "at least "
                } else {
                    ""
                }
            ),
            Some("/max_frequency"),
            limit as f64,
            n,
        ));
    }
    Ok(n as usize)
}
