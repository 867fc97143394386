//! The memory bound of a request: its answer's size estimated before anything is computed.
//!
//! The unit is the **output value**: one number of the answer (one cell of a CSV, one array
//! entry of the JSON, one point of an SVG curve). While an answer is built, each value is held
//! a few times at once: in the engine's result (8 bytes), in the response DTO (8), as a
//! `serde_json::Value` for the finiteness check (about 32 with its array), as JSON text (up to
//! 24) and, gzip'd, once more in part. That is about 80 bytes per value at the peak, so the
//! default limit of [`DEFAULT_MAX_OUTPUT_VALUES`](super::state::DEFAULT_MAX_OUTPUT_VALUES) (2 million values, a JSON answer of at most
//! about 45 MB) keeps one request's peak under about 170 MB above the idle process, inside a
//! 256 MiB budget per request. `/modes` is bounded apart by `max_shape_values` (modes x shape
//! samples, 3 series each).

use super::dto::response::ResponseRequest;
use super::dto::sweep::SweepRequest;
use super::pipeline::Format;
use super::problem::Problem;
use super::state::Config;
use crate::engine::response::{DEFAULT_FREE_SAMPLES, DEFAULT_SAMPLES};
use crate::engine::trains;

/// Scalars per point that do not grow with the samples (maxima, their times and positions,
/// moments, accelerations), counted generously.
const PER_POINT_SCALARS: u64 = 32;

/// Tower tops count as three cable forces per tower (displacement, force, base moment); at most
/// one tower per support, the backstays' towers at the girder ends included.
fn tower_series(asked: Option<bool>, bridge: &crate::http::dto::bridge::BridgeDto) -> u64 {
    if asked.unwrap_or(false) {
        3 * (bridge.spans.len() as u64 + 1)
    } else {
        0
    }
}

/// The cable forces: one per cable unknown, at most one per span and per backstay (hinged
/// saddles), each like a point's deflection.
fn cable_series(asked: Option<bool>, bridge: &crate::http::dto::bridge::BridgeDto) -> u64 {
    if asked.unwrap_or(false) {
        bridge.spans.len() as u64 + 2
    } else {
        0
    }
}

/// Support rotations count as one cable force per row of the engine (per support and side and
/// the kink, the slope and the rotation).
fn support_series(asked: Option<bool>, bridge: &crate::http::dto::bridge::BridgeDto) -> u64 {
    if asked.unwrap_or(false) {
        crate::engine::response::support_row_count(bridge.spans.len()) as u64
    } else {
        0
    }
}

/// The output values of a `/response` answer in this representation.
pub fn response_values(req: &ResponseRequest, format: Format) -> u64 {
    let points = req.points.len() as u64;
    let cables = cable_series(req.cable_force, &req.bridge)
        + tower_series(req.tower_tops, &req.bridge)
        + support_series(req.support_rotations, &req.bridge);
    let scalars =
        16 + (points + cables) * PER_POINT_SCALARS + section_values(&req.bridge, &req.sections);
    // The histories are what grows; CSV and SVG are drawn from them, so they always come.
    let histories = req.histories.unwrap_or(true) || format != Format::Json;
    if !histories {
        return scalars;
    }
    let samples = req.samples.unwrap_or(DEFAULT_SAMPLES) as u64
        + req.free_samples.unwrap_or(DEFAULT_FREE_SAMPLES) as u64;
    let per_point =
        3 + u64::from(req.moments.unwrap_or(false)) + u64::from(req.accelerations.unwrap_or(false));
    // time and position (and the CSV's phase column), then the series of every point and
    // the three of every cable force.
    samples.saturating_mul(
        3 + points
            .saturating_mul(per_point)
            .saturating_add(cables.saturating_mul(3)),
    ) + scalars
}

/// The output values of a `/sweep` answer over `speeds` grid speeds in this representation.
pub fn sweep_values(req: &SweepRequest, speeds: u64, format: Format) -> u64 {
    let points = req.points.as_ref().map_or(0, Vec::len) as u64;
    let scalars = 16 + points * PER_POINT_SCALARS + section_values(&req.bridge, &req.sections);
    let cables = cable_series(req.cable_force, &req.bridge)
        + tower_series(req.tower_tops, &req.bridge)
        + support_series(req.support_rotations, &req.bridge);
    if let Some(e) = &req.envelope {
        let trains = match (&e.trains, &e.custom_trains) {
            (Some(t), c) => t.len() + c.as_ref().map_or(0, Vec::len),
            (None, Some(c)) => c.len(),
            (None, None) => trains::builtin_names().len(),
        } as u64;
        let tables = 1 + u64::from(e.accelerations.unwrap_or(true));
        let rows = points.saturating_mul(trains).saturating_mul(speeds);
        // JSON: one table per criterion and point; CSV: a row of 7 cells per point, train, speed.
        let cells = if format == Format::Csv { 7 } else { tables };
        // Per cable force, tower quantity or support quantity: its extremes over the trains
        // and speeds, their occurrences and crossings (no series).
        return rows.saturating_mul(cells)
            + speeds
            + scalars
            + cables.saturating_mul(PER_POINT_SCALARS);
    }
    // Per point: speed, alpha, amplification, dynamic_max and free_max at every speed (CSV:
    // a row of 10 cells per point and speed). Per cable force (one per cable unknown): max, min
    // and amplification at every speed, and its scalars.
    let per = if format == Format::Csv { 10 } else { 5 };
    points.saturating_mul(speeds).saturating_mul(per)
        + cables.saturating_mul(speeds.saturating_mul(3) + PER_POINT_SCALARS)
        + scalars
}

/// Values per section (its 12 extremes, 8 occurrences, 6 statics, 2 amplifications, span
/// and x, and in a sweep the crossings of its extremes), counted generously.
const PER_SECTION_VALUES: u64 = 48;

/// The output values of a request's `sections`.
fn section_values(
    bridge: &crate::http::dto::bridge::BridgeDto,
    sections: &Option<crate::http::dto::sections::SectionsDto>,
) -> u64 {
    crate::http::dto::sections::section_count(bridge, sections).saturating_mul(PER_SECTION_VALUES)
}

/// Refuses an answer estimated over the server's output limit: 422 naming the limit and the
/// estimate.
pub fn check_output(estimate: u64, what: &str, limits: &Config) -> Result<(), Problem> {
    check_output_at(estimate, what, limits, None)
}

/// [`check_output`], the problem at `pointer` when given.
fn check_output_at(
    estimate: u64,
    what: &str,
    limits: &Config,
    pointer: Option<&str>,
) -> Result<(), Problem> {
    let limit = limits.max_output_values;
    if estimate <= limit {
        return Ok(());
    }
    Err(Problem::over_limit(
        format!(
            "the answer would hold about {estimate} values ({what}), over the server's output limit \
             of {limit} values; ask for fewer points, samples, speeds, trains or series"
        ),
        pointer,
        limit as f64,
        estimate as f64,
    ))
}

/// Where an over-limit answer is blamed: `/sections` when they hold most of it.
fn blame(estimate: u64, sections: u64) -> Option<&'static str> {
    (sections.saturating_mul(2) > estimate).then_some("/sections")
}

/// The number of speeds of a `from..=to` grid with `step` (as the sweep checks count them).
pub fn grid_count(from: f64, to: f64, step: f64) -> u64 {
    if !(step > 0.0 && to >= from) {
        return 1;
    }
    let n = ((to - from) / step + 1e-9).floor() + 1.0;
    if n.is_finite() {
        n.max(1.0) as u64
    } else {
        u64::MAX
    }
}

/// `/response`: the output check before the job computes anything.
pub fn check_response(
    req: &ResponseRequest,
    format: Format,
    limits: &Config,
) -> Result<(), Problem> {
    let estimate = response_values(req, format);
    check_output_at(
        estimate,
        "points x (samples + free_samples) x series, and sections",
        limits,
        blame(estimate, section_values(&req.bridge, &req.sections)),
    )
}

/// `/sweep`: the output check before the job computes anything (the section study's answer is
/// small: r values x curves).
pub fn check_sweep(req: &SweepRequest, format: Format, limits: &Config) -> Result<(), Problem> {
    if req.study.is_some() {
        return Ok(());
    }
    let speeds = match (&req.speeds, &req.alpha) {
        (Some(r), _) | (None, Some(r)) => grid_count(r.from, r.to, r.step),
        (None, None) => 1,
    };
    let what = if req.envelope.is_some() {
        "points x trains x speeds x tables"
    } else {
        "points x speeds x series"
    };
    let estimate = sweep_values(req, speeds, format);
    check_output_at(
        estimate,
        what,
        limits,
        blame(estimate, section_values(&req.bridge, &req.sections)),
    )
}
