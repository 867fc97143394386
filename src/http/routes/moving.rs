//! What `/response` and `/sweep` share: the modes of a moving-load request, its load as the
//! track spreads it, and the engine's errors as problems.

use super::checks::fp;
use crate::engine::progress::ProgressHandle;
use crate::engine::response::{self as resp, MovingLoad, ResponseError};
use crate::engine::{self, ModeLimit, trains};
use crate::http::cutoff::{self, expected_modes, modes_error};
use crate::http::dto::cutoff::{MaxFrequencyDto, ModeCutoffDto};
use crate::http::dto::load::{LoadDistributionDto, LoadDto, distribution_of};
use crate::http::problem::Problem;
use crate::http::state::Config;
use crate::model::{Bridge, Theory};

/// Default number of modes in a superposition when no limit is given.
pub const DEFAULT_RESPONSE_MODES: usize = 12;

/// Maps an engine error of a moving-load computation to a problem.
pub fn response_error(e: ResponseError) -> Problem {
    let v = |p: &str, d: String| Problem::validation(vec![fp(p, d)]);
    match e {
        ResponseError::TooExpensive { cost, limit } => Problem::over_limit(
            format!(
                "the request's estimated work of {cost:.3} core-seconds exceeds the server's limit of \
                 {limit:.3} core-seconds (its deadline times the cores one job may use); use fewer \
                 modes, speeds, trains, points or samples, or higher speeds"
            ),
            None,
            limit,
            cost,
        ),
        ResponseError::InvalidSpeed(s) => v(
            "/load/speed",
            format!("speed must be finite and > 0, got {s}"),
        ),
        ResponseError::InvalidPoint { index, detail } => v(&format!("/points/{index}"), detail),
        ResponseError::InvalidLoad(d) => v("/load", d),
        ResponseError::InvalidDamping(d) => v("/damping", d),
        ResponseError::Units(d) => v("/bridge/force_unit", d),
        ResponseError::InvalidOptions(d) => Problem::unsolvable(d),
        ResponseError::NoModes => Problem::unsolvable(e.to_string()),
        ResponseError::Statics(d) => Problem::unsolvable(format!("static solution: {d}")),
        // Only the server cancels (a client gone, a deadline passed): nobody reads this.
        ResponseError::Cancelled => Problem::internal("the computation was cancelled"),
    }
}

/// The modes of a moving-load request and the cut-off that bounded them.
pub fn modes_for(
    bridge: &Bridge,
    theory: Theory,
    max_modes: Option<usize>,
    max_frequency: Option<MaxFrequencyDto>,
    limits: &Config,
    progress: &ProgressHandle,
) -> Result<(Vec<engine::Mode>, ModeCutoffDto), Problem> {
    let limit = limits.max_response_modes;
    let solver = engine::modes::Solver::new(bridge, theory).with_progress(progress.clone());
    let max_modes = match (max_modes, max_frequency) {
        (None, None) => Some(DEFAULT_RESPONSE_MODES),
        (m, _) => m,
    };
    let frequency = cutoff::resolve(&solver, max_frequency, limits.serial_work_limit())?;
    let hz = frequency.map(|f| f.hz);
    let expected = expected_modes(bridge, &solver, max_modes, hz, limit)?;
    // The mode solve is serial: it must fit the deadline on one core by itself (its estimate
    // is not part of the moving-load estimate, which prices the superposition only).
    let max_omega = hz.map(|f| 2.0 * std::f64::consts::PI * f);
    let estimate = engine::modes::cost::modes_seconds(
        bridge,
        theory,
        ModeLimit {
            max_modes: (expected != usize::MAX).then_some(expected),
            max_omega,
        },
        0,
    )
    .map_err(modes_error)?;
    engine::modes::cost::check(estimate, limits.serial_work_limit()).map_err(modes_error)?;
    let spectrum = solver
        .solve(ModeLimit {
            max_modes,
            max_omega,
        })
        .map_err(modes_error)?;
    if spectrum.modes.is_empty() {
        return Err(Problem::validation(vec![fp(
            "/max_frequency",
            "no mode lies below max_frequency: the superposition needs at least one",
        )]));
    }
    let used = cutoff::report(frequency, max_modes, &spectrum.modes);
    Ok((spectrum.modes, used))
}

/// A distribution's error, at its field.
pub fn distribution_error(e: ResponseError) -> Problem {
    Problem::validation(vec![fp("/load_distribution", e.to_string())])
}

/// A distribution the bridge can take: the engine's check of its patch (not too short for
/// the bridge, [`resp::LEAST_PATCH`]), reported at the patch's field.
pub fn check_distribution(bridge: &Bridge, d: &trains::Distribution) -> Result<(), Problem> {
    resp::check_patch_on(bridge, d.patch_length).map_err(|e| {
        Problem::validation(vec![fp("/load_distribution/patch_length", e.to_string())])
    })
}

/// The load of a request as the track spreads it along the girder.
pub fn distributed_load_of(
    bridge: &Bridge,
    load: &LoadDto,
    distribution: &Option<LoadDistributionDto>,
    speed: f64,
) -> Result<MovingLoad, Problem> {
    let bare = load_of(bridge, load, speed)?;
    let d = distribution_of(distribution);
    check_distribution(bridge, &d)?;
    d.load(&bare.axles, bare.speed).map_err(distribution_error)
}

fn load_of(bridge: &Bridge, load: &LoadDto, speed: f64) -> Result<MovingLoad, Problem> {
    if let Some(f) = load.force {
        return Ok(MovingLoad::single(f, speed));
    }
    if let Some(axles) = &load.axles {
        return Ok(MovingLoad {
            patch: None,
            axles: axles
                .iter()
                .map(|a| resp::Axle {
                    offset: a.offset,
                    force: a.force,
                })
                .collect(),
            speed,
        });
    }
    let name = load.train.as_deref().unwrap_or("");
    let t = trains::builtin_for(bridge, name).map_err(|e| match e {
        ResponseError::Units(d) => Problem::validation(vec![
            fp("/bridge/force_unit", d.clone()),
            fp(
                "/load/train",
                format!("the built-in train is in kN and m: {d}"),
            ),
        ]),
        other => response_error(other),
    })?;
    Ok(MovingLoad {
        patch: None,
        axles: t.axles,
        speed,
    })
}

/// The problem of a result that is not finite.
pub fn non_finite() -> Problem {
    Problem::unsolvable(
        "the engine produced a non-finite value for this input; the bridge or load is probably \
         outside the range the method handles",
    )
}
