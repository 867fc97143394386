//! `POST /modes`: the natural modes of a bridge. Its handler, its own checks, the job (solve,
//! then sample and scale the shapes) and its CSV and SVG.

use super::checks::check_points;
use crate::engine::progress::ProgressHandle;
use crate::engine::{self, ModeLimit, ModesError};
use crate::http::answer::Rendered;
use crate::http::cutoff::{self, expected_modes, modes_error, omega_of};
use crate::http::dto::common::{FormatParam, SymmetryDto};
use crate::http::dto::modes::*;
use crate::http::dto::problem::{FieldProblem, ProblemDto};
use crate::http::pipeline::{Endpoint, Format, compute};
use crate::http::problem::Problem;
use crate::http::render::csv::Csv;
use crate::http::render::svg;
use crate::http::state::{AppState, Config};
use crate::model::{Bridge, Theory};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{RawQuery, State};
use axum::http::HeaderMap;
use axum::response::Response;
use serde_json::Value;
use std::sync::Arc;

fn finite_or(detail: &str, values: impl IntoIterator<Item = f64>) -> Result<(), Problem> {
    if values.into_iter().all(f64::is_finite) {
        Ok(())
    } else {
        Err(Problem::unsolvable(format!(
            "the engine produced a non-finite value ({detail}) for this input; the bridge is \
             probably outside the range the method handles"
        )))
    }
}

/// Natural modes of a bridge.
///
/// Every mode in the range, with shapes, cable forces, modal masses, symmetry and groups of
/// equal frequency, and the count that proves the list complete. What the schema cannot state
/// (towers, cable segments and supports counted against the spans, a null cable segment over a
/// suspended span, a cable in two pieces or suspending no span, a backstay tower with roller
/// saddles or none with hinged ones, a null tower where cable segments meet, a buckling tower,
/// a mode count over the server's limit) is a 422 naming each field.
#[utoipa::path(post, path = "/modes", tag = "analysis", operation_id = "computeModes",
    params(("format" = Option<FormatParam>, Query,
        description = "`json` (default), `svg` (mode shape plot) or `csv` (one row per mode); overrides Accept")),
    request_body(content = ModesRequest, content_type = "application/json",
        description = "The bridge, the theory and the limits"),
    responses(
        (status = 200, description = "The modes", content(
            (ModesResponse = "application/json"),
            (String = "image/svg+xml"),
            (String = "text/csv"))),
        (status = 400, description = "Not JSON, or a bad query", body = ProblemDto, content_type = "application/problem+json"),
        (status = 406, description = "No acceptable representation", body = ProblemDto, content_type = "application/problem+json"),
        (status = 413, description = "Body over the size limit", body = ProblemDto, content_type = "application/problem+json"),
        (status = 415, description = "Not application/json", body = ProblemDto, content_type = "application/problem+json"),
        (status = 422, description = "Invalid fields (all listed) or over a server limit", body = ProblemDto, content_type = "application/problem+json"),
        (status = 503, description = "Busy: retry after `Retry-After` seconds", body = ProblemDto, content_type = "application/problem+json"),
        (status = 504, description = "Past the deadline", body = ProblemDto, content_type = "application/problem+json")))]
pub async fn modes(
    State(st): State<Arc<AppState>>,
    RawQuery(query): RawQuery,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, Problem> {
    let ep = Endpoint {
        route: "/modes",
        schema: "ModesRequest",
        formats: &[Format::Json, Format::Svg, Format::Csv],
        bridge: |r: &ModesRequest| &r.bridge,
        checks: check_modes,
        job: modes_job,
    };
    compute(&st, ep, query.as_deref(), &headers, body).await
}

/// `/modes`'s own checks: a mode limit within the server's, points on the bridge.
fn check_modes(
    req: &ModesRequest,
    bridge: Option<&Bridge>,
    _: &Value,
    limits: &Config,
    errs: &mut Vec<FieldProblem>,
) {
    // The schema's rule (`limits_rule`), repeated.
    if req.max_modes.is_none() && req.max_frequency.is_none() {
        errs.push(FieldProblem {
            pointer: "/max_modes".into(),
            detail: "give `max_modes` or `max_frequency` (or both)".into(),
        });
    }
    if let Some(k) = req.max_modes
        && k > limits.max_modes
    {
        errs.push(FieldProblem {
            pointer: "/max_modes".into(),
            detail: format!("must be <= {} (server limit), got {k}", limits.max_modes),
        });
    }
    if let (Some(b), Some(points)) = (bridge, &req.points) {
        errs.extend(check_points(b, points, "/points"));
    }
}

/// The sample points of a request: explicit, or evenly spaced per span.
fn samples_of(bridge: &Bridge, req: &ModesRequest) -> Vec<(usize, f64)> {
    if let Some(points) = &req.points {
        return points.iter().map(|p| (p.span - 1, p.x)).collect();
    }
    let m = req.points_per_span.unwrap_or(11);
    let mut out = Vec::new();
    for (i, s) in bridge.spans().iter().enumerate() {
        match m {
            0 => {}
            1 => out.push((i, 0.5 * s.length)),
            _ => {
                for k in 0..m {
                    out.push((i, s.length * k as f64 / (m - 1) as f64));
                }
            }
        }
    }
    out
}

/// Dense sampling for the maximum deflection and plots.
fn dense(bridge: &Bridge, per_span: usize) -> Vec<(usize, f64)> {
    let mut out = Vec::new();
    for (i, s) in bridge.spans().iter().enumerate() {
        for k in 0..per_span {
            out.push((i, s.length * k as f64 / (per_span - 1) as f64));
        }
    }
    out
}

fn deflection_at(mode: &engine::Mode, span: usize, x: f64) -> f64 {
    let s = &mode.spans[span];
    s.deflection((x / s.basis.length).clamp(0.0, 1.0))
}

/// Refuses a /modes request whose estimated work (the solve and the sampling of its shapes,
/// [`engine::modes::cost`]) exceeds the server's limit for a job on one core: the mode solve
/// is serial, so it finishes within the deadline only if its core-seconds fit in the deadline.
#[allow(clippy::too_many_arguments)]
fn check_modes_work(
    bridge: &Bridge,
    theory: Theory,
    expected: usize,
    max_omega: Option<f64>,
    req: &ModesRequest,
    samples: &[(usize, f64)],
    dense_pts: &[(usize, f64)],
    limits: &Config,
) -> Result<(), Problem> {
    if expected == usize::MAX && max_omega.is_none() {
        // No limit at all: the solve refuses it (NoLimit) without working.
        return Ok(());
    }
    let per_mode = samples.len()
        + match req.normalization {
            Normalization::Mass => 0,
            Normalization::MaxDeflection => dense_pts.len() + samples.len(),
        };
    let limit = ModeLimit {
        max_modes: (expected != usize::MAX).then_some(expected),
        max_omega,
    };
    let estimate =
        engine::modes::cost::modes_seconds(bridge, theory, limit, per_mode).map_err(modes_error)?;
    engine::modes::cost::check(estimate, limits.serial_work_limit()).map_err(modes_error)
}

/// The whole /modes computation, on the pool.
fn modes_job(
    req: &ModesRequest,
    bridge: &Bridge,
    limits: &Config,
    format: Format,
    progress: &ProgressHandle,
) -> Result<Rendered, Problem> {
    let theory: Theory = req.theory.into();
    let solver = engine::modes::Solver::new(bridge, theory).with_progress(progress.clone());
    let samples = samples_of(bridge, req);
    let frequency = cutoff::resolve(&solver, req.max_frequency, limits.serial_work_limit())?;
    let max_omega = frequency.map(|f| omega_of(f.hz));
    let expected = expected_modes(
        bridge,
        &solver,
        req.max_modes,
        frequency.map(|f| f.hz),
        limits.max_modes,
    )?;
    let values = expected.saturating_mul(samples.len());
    if values > limits.max_shape_values {
        return Err(Problem::over_limit(
            format!(
                "{expected} modes x {} samples = {values} shape values, over the server's limit of {}; \
                 lower points_per_span or the mode limit",
                samples.len(),
                limits.max_shape_values
            ),
            Some(if req.points.is_some() {
                "/points"
            } else {
                "/points_per_span"
            }),
            limits.max_shape_values as f64,
            values as f64,
        ));
    }
    let dense_pts = dense(bridge, 201);
    check_modes_work(
        bridge, theory, expected, max_omega, req, &samples, &dense_pts, limits,
    )?;
    let spectrum = solver
        .solve(ModeLimit {
            max_modes: req.max_modes,
            max_omega,
        })
        .map_err(modes_error)?;

    let mut modes = Vec::with_capacity(spectrum.modes.len());
    for m in &spectrum.modes {
        // The sampling below costs up to a few ms a mode on 100 spans: a cancelled job stops.
        progress
            .check()
            .map_err(|_| modes_error(ModesError::Cancelled))?;
        let mass = engine::global::mass_product(bridge, &theory, &m.spans, &m.spans);
        let scale = match req.normalization {
            Normalization::Mass => {
                if mass > 0.0 && mass.is_finite() {
                    1.0 / mass.sqrt()
                } else {
                    1.0
                }
            }
            Normalization::MaxDeflection => {
                let (mut best, mut at) = (0.0f64, 0.0f64);
                for &(i, x) in dense_pts.iter().chain(samples.iter()) {
                    let v = deflection_at(m, i, x);
                    if v.abs() > best {
                        best = v.abs();
                        at = v;
                    }
                }
                if best > 0.0 && best.is_finite() {
                    1.0 / at
                } else {
                    1.0
                }
            }
        };
        let shape = (!samples.is_empty()).then(|| {
            let mut v = Vec::with_capacity(samples.len());
            let mut theta = Vec::with_capacity(samples.len());
            let mut moment = Vec::with_capacity(samples.len());
            for &(i, x) in &samples {
                let s = &m.spans[i];
                let (a, b, c) = s.fields((x / s.basis.length).clamp(0.0, 1.0));
                v.push(a * scale);
                theta.push(b * scale);
                // Sagging positive, `M = -E I Theta'` (the engine keeps the paper's `E I Theta'`).
                moment.push(-c * scale);
            }
            ShapeDto { v, theta, moment }
        });
        let dto = ModeDto {
            order: m.order,
            omega: m.omega,
            frequency: m.frequency(),
            period: m.period(),
            symmetry: m.symmetry.into(),
            family_order: m.family_order,
            group: m.group,
            cable_force: m.cable_force.iter().map(|h| h * scale).collect(),
            modal_mass: mass * scale * scale,
            residual: m.residual,
            shape,
        };
        let label = format!("mode {}", m.order);
        finite_or(
            &label,
            [
                dto.omega,
                dto.frequency,
                dto.period,
                dto.modal_mass,
                dto.residual,
            ],
        )?;
        finite_or(&label, dto.cable_force.iter().copied())?;
        if let Some(s) = &dto.shape {
            finite_or(&label, s.v.iter().chain(&s.theta).chain(&s.moment).copied())?;
        }
        modes.push(dto);
    }
    let counts = counts_of(&spectrum);
    finite_or("counts", counts.iter().map(|c| c.omega))?;
    let resp = ModesResponse {
        name: bridge.name().map(str::to_string),
        theory: req.theory.into(),
        symmetric: bridge.is_symmetric(),
        normalization: NormalizationDto {
            kind: req.normalization,
            description: match req.normalization {
                Normalization::Mass => {
                    "mass: M_m = sum_i (w_i/g) int (V^2 + (I_i/A_i) Theta^2) dx = 1 \
                    (rotary term only with rotary inertia on)"
                        .to_string()
                }
                Normalization::MaxDeflection => {
                    "max_deflection: max |V| over the bridge = 1, positive \
                    (downward) at the maximum; modal_mass is M_m of this shape"
                        .to_string()
                }
            },
        },
        mode_cutoff: cutoff::report(frequency, req.max_modes, &spectrum.modes),
        samples: Samples {
            span: samples.iter().map(|s| s.0 + 1).collect(),
            x: samples.iter().map(|s| s.1).collect(),
        },
        modes,
        counts,
        count_method: spectrum.count_method.to_string(),
        warnings: bridge.warnings().to_vec(),
        cable_unknowns: cable_unknowns_of(bridge),
    };
    match format {
        Format::Json | Format::Ndjson => Rendered::json(resp, || {
            Problem::unsolvable(
                "the engine produced a non-finite value for this input; the bridge is probably \
                 outside the range the method handles",
            )
        }),
        Format::Csv => Ok(Rendered::Whole(modes_csv(&resp).into_bytes())),
        Format::Svg => Ok(Rendered::Whole(
            modes_svg(bridge, &spectrum, &resp).into_bytes(),
        )),
    }
}

/// The columns of `/modes`'s CSV, as the spec describes them (written by `modes_csv`).
pub const MODES_CSV: &str = "As `text/csv` (`format=csv`): a header row, then one row per mode in \
the order of `modes`. Columns: `order` (1-based over all modes), `omega_rad_s` (circular \
frequency [rad/s]), `frequency_hz` ([Hz]), `period_s` ([s]), `symmetry` (`symmetric`, \
`antisymmetric` or `none`), `family_order` (1-based within the family), `group` (the group id \
of equal frequencies; empty when single), `modal_mass` (M_m of the returned shape [mass times \
shape unit squared]), then one column per cable unknown, in the order of `cable_unknowns` (the \
mode's `cable_force` [force]): `cable_force_cable` (roller saddles: the whole cable's H_p), or, \
with hinged saddles, `cable_force_backstay_left` (the left backstay's), `cable_force_segment{s}` \
(the cable segment above span s, 1-based, left to right) and `cable_force_backstay_right`.";

fn modes_csv(r: &ModesResponse) -> String {
    let mut header: Vec<String> = [
        "order",
        "omega_rad_s",
        "frequency_hz",
        "period_s",
        "symmetry",
        "family_order",
        "group",
        "modal_mass",
    ]
    .map(str::to_string)
    .to_vec();
    header.extend(
        r.cable_unknowns
            .iter()
            .map(|u| format!("cable_force_{}", u.name())),
    );
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut c = Csv::with_header(&header);
    for m in &r.modes {
        let mut row = vec![
            m.order.to_string(),
            m.omega.to_string(),
            m.frequency.to_string(),
            m.period.to_string(),
            serde_json::to_value(m.symmetry)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
            m.family_order.to_string(),
            m.group.map(|g| g.to_string()).unwrap_or_default(),
            m.modal_mass.to_string(),
        ];
        row.extend(m.cable_force.iter().map(f64::to_string));
        c.row(row);
    }
    c.finish()
}

/// At most this many modes are drawn in one SVG.
pub const SVG_MAX_MODES: usize = 24;

fn modes_svg(bridge: &Bridge, spectrum: &engine::Spectrum, r: &ModesResponse) -> String {
    let mut offsets = vec![0.0];
    for s in bridge.spans() {
        offsets.push(offsets.last().copied().unwrap_or(0.0) + s.length);
    }
    let towers: Vec<f64> = offsets[1..offsets.len() - 1].to_vec();
    let pts = dense(bridge, 101);
    let panels: Vec<svg::Panel> = spectrum
        .modes
        .iter()
        .zip(&r.modes)
        .take(SVG_MAX_MODES)
        .map(|(m, d)| {
            let vs: Vec<f64> = pts.iter().map(|&(i, x)| deflection_at(m, i, x)).collect();
            let peak = vs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let peak = if peak > 0.0 { peak } else { 1.0 };
            let sym = match d.symmetry {
                SymmetryDto::Symmetric => "symmetric",
                SymmetryDto::Antisymmetric => "antisymmetric",
                SymmetryDto::None => "",
            };
            svg::Panel {
                title: format!(
                    "Mode {}: T = {:.4} s, f = {:.4} Hz {}{}",
                    d.order,
                    d.period,
                    d.frequency,
                    sym,
                    d.group.map(|g| format!(" (group {g})")).unwrap_or_default()
                ),
                series: vec![svg::Series {
                    label: String::new(),
                    x: pts.iter().map(|&(i, x)| offsets[i] + x).collect(),
                    y: vs.iter().map(|v| v / peak).collect(),
                    dashed: false,
                }],
                vlines: towers.clone(),
                y_down: true,
                x_label: "x along the bridge".to_string(),
                y_label: "V / max|V| (down)".to_string(),
            }
        })
        .collect();
    let title = format!(
        "{}: {} mode{}{}",
        bridge.name().unwrap_or("Mode shapes"),
        r.modes.len(),
        if r.modes.len() == 1 { "" } else { "s" },
        if r.modes.len() > SVG_MAX_MODES {
            format!(" (first {SVG_MAX_MODES} drawn)")
        } else {
            String::new()
        }
    );
    svg::figure_with_elevation(&title, Some(&elevation_of(bridge)), &panels, 2)
}

/// The bridge as the SVG's elevation draws it: towers where a saddle sits (cable segments meet
/// over the support, a backstay runs on from a girder end, or a hinged saddle's tower where the
/// cable ends), piers elsewhere; the girder's hinges, clamped ends and elastic bearings; the
/// unsuspended spans, free cable segments and backstays.
pub fn elevation_of(bridge: &Bridge) -> svg::Elevation {
    let n = bridge.spans().len();
    let mut supports_x = vec![0.0];
    for s in bridge.spans() {
        supports_x.push(supports_x.last().copied().unwrap_or(0.0) + s.length);
    }
    let (cable_over, backstays) = match bridge.cable() {
        Some(c) => (
            c.segments.iter().map(Option::is_some).collect::<Vec<_>>(),
            [c.backstays[0].is_some(), c.backstays[1].is_some()],
        ),
        None => (vec![false; n], [false, false]),
    };
    let supports = (0..=n)
        .map(|j| {
            let left = j > 0 && cable_over[j - 1];
            let right = j < n && cable_over[j];
            let interior = j > 0 && j < n;
            svg::SupportMark {
                tower: (interior && left && right)
                    || (j == 0 && backstays[0])
                    || (j == n && backstays[1])
                    || bridge.towers().iter().any(|t| t.support == j),
                hinge: interior && !bridge.holds_moment(j),
                clamped: !interior && bridge.holds_moment(j),
                elastic: bridge.support_stiffness(j).is_some(),
            }
        })
        .collect();
    svg::Elevation {
        supports_x,
        supports,
        suspended: (0..n)
            .map(|i| bridge.cable().is_some() && bridge.is_suspended(i))
            .collect(),
        cable_over,
        backstays,
    }
}
