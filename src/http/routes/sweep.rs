//! `POST /sweep`: a speed sweep, the envelope over trains or the section study. Its handler, its
//! own checks, the three jobs and their CSV and SVG.

use super::checks::{check_common, check_damping, check_load, check_points, check_tower_tops, fp};
use super::moving::{
    check_distribution, distributed_load_of, distribution_error, modes_for, non_finite,
    response_error,
};
use crate::engine::progress::ProgressHandle;
use crate::engine::response::{self as resp, ResponseError, ResponseOptions};
use crate::engine::{self, study, sweep, trains};
use crate::http::answer::{self, Rendered};
use crate::http::cutoff::modes_error;
use crate::http::dto::common::{FormatParam, PointDto, SymmetryDto, points_of};
use crate::http::dto::cutoff::ModeCutoffDto;
use crate::http::dto::envelope::*;
use crate::http::dto::load::{damping_of, distribution_of};
use crate::http::dto::problem::{FieldProblem, ProblemDto};
use crate::http::dto::sections::{sections_csv, sections_dto, sections_error, sections_of};
use crate::http::dto::study::*;
use crate::http::dto::supports;
use crate::http::dto::sweep::*;
use crate::http::pipeline::{Endpoint, Format, compute};
use crate::http::problem::{Problem, bounded};
use crate::http::render::csv::Csv;
use crate::http::render::sections_svg::sections_svg;
use crate::http::render::svg;
use crate::http::state::{AppState, Config};
use crate::http::{finite, limits, stream};
use crate::model::{Bridge, Connection, Theory};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{RawQuery, State};
use axum::http::HeaderMap;
use axum::response::Response;
use std::sync::Arc;

/// A speed sweep, a train envelope or the section study.
///
/// Eq. (33) against speed or alpha (Figs. 9-12), the envelope over trains and speeds (EN 1991-2
/// 6.4.6), or the section study of Figs. 5-7. What the schema cannot state (a point beyond its
/// span's end, `from <= to`, a buckling tower, work over the server's limit) is a 422 naming
/// the field.
#[utoipa::path(post, path = "/sweep", tag = "analysis", operation_id = "computeSweep",
    params(("format" = Option<FormatParam>, Query,
        description = "`json` (default), `csv` (the delta-alpha table) or `svg` (the delta-alpha diagram); overrides Accept")),
    request_body(content = SweepRequestUnion, content_type = "application/json",
        description = "One of three jobs, told apart by the property each requires: a speed sweep (`load`, \
`points`, and `speeds` or `alpha`), the envelope over trains (`envelope`, `points`, and `speeds` or `alpha`) or the \
section study (`study`)"),
    responses(
        (status = 200, description = "The sweep. With `Accept: application/x-ndjson`: a stream of \
newline-delimited JSON, one `SweepStreamLine` per line: `progress` lines (the first within 0.5 s, then every \
0.25 s; crossings of every speed and train, refinements included; the section study counts none), then one \
`result` line (exactly the application/json body) or one `error` line (a problem after the stream started, the \
deadline included). Problems found before the stream starts are ordinary problem responses.", content(
            (SweepResultUnion = "application/json"),
            (String = "text/csv"),
            (String = "image/svg+xml"),
            (stream::SweepStreamLine = "application/x-ndjson"))),
        (status = 400, description = "Not JSON, or a bad query", body = ProblemDto, content_type = "application/problem+json"),
        (status = 406, description = "No acceptable representation", body = ProblemDto, content_type = "application/problem+json"),
        (status = 413, description = "Body over the size limit", body = ProblemDto, content_type = "application/problem+json"),
        (status = 415, description = "Not application/json", body = ProblemDto, content_type = "application/problem+json"),
        (status = 422, description = "Invalid fields (all listed) or over a server limit", body = ProblemDto, content_type = "application/problem+json"),
        (status = 503, description = "Busy: retry after `Retry-After` seconds", body = ProblemDto, content_type = "application/problem+json"),
        (status = 504, description = "Past the deadline", body = ProblemDto, content_type = "application/problem+json")))]
pub async fn sweep(
    State(st): State<Arc<AppState>>,
    RawQuery(query): RawQuery,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, Problem> {
    let ep = Endpoint {
        route: "/sweep",
        schema: "SweepRequest",
        formats: &[Format::Json, Format::Csv, Format::Svg, Format::Ndjson],
        bridge: |r: &SweepRequest| &r.bridge,
        checks: check_sweep,
        job: sweep_job,
    };
    compute(&st, ep, query.as_deref(), &headers, body).await
}

/// `/sweep`'s own checks: exactly one of a speed sweep (a load), an envelope (trains) or the
/// section study, each with what it needs.
fn check_sweep(
    req: &SweepRequest,
    bridge: Option<&Bridge>,
    value: &serde_json::Value,
    limits: &Config,
    errs: &mut Vec<FieldProblem>,
) {
    check_common(req.max_modes, limits.max_response_modes, errs);
    check_damping(&req.damping, errs);
    let jobs = [
        ("/load", req.load.is_some()),
        ("/envelope", req.envelope.is_some()),
        ("/study", req.study.is_some()),
    ];
    if jobs.iter().filter(|(_, given)| *given).count() > 1 {
        // The schema's rule (a sweep is one of three jobs), at each job's field; the checks of
        // a job do not apply to a body of two.
        for (at, _) in jobs.iter().filter(|(_, given)| *given) {
            errs.push(fp(
                *at,
                "give exactly one of `load`, `envelope` and `study`",
            ));
        }
        return;
    }
    match &req.study {
        Some(s) => {
            for k in [
                "load",
                "load_distribution",
                "envelope",
                "points",
                "speeds",
                "alpha",
                "alpha_span",
                "cable_force",
                "tower_tops",
                "sections",
                "support_rotations",
            ] {
                if value.get(k).is_some_and(|v| !v.is_null()) {
                    errs.push(fp(format!("/{k}"), "not allowed together with `study`"));
                }
            }
            for (i, r) in s.r_values.iter().enumerate() {
                if !(r.is_finite() && *r > 0.0) {
                    errs.push(fp(
                        format!("/study/r_values/{i}"),
                        format!("must be > 0, got {r}"),
                    ));
                }
            }
            if let (Some(b), Some(rs)) = (bridge, s.reference_span)
                && (rs < 1 || rs > b.spans().len())
            {
                errs.push(fp(
                    "/study/reference_span",
                    format!("must be a span number 1..={}, got {rs}", b.spans().len()),
                ));
            }
        }
        None => {
            match (&req.load, &req.envelope) {
                (Some(l), _) => check_load(l, "/load", false, errs),
                (None, Some(e)) => check_envelope(e, bridge, &req.alpha, errs),
                (None, None) => {
                    errs.push(fp("/load", "is required (or give `envelope` or `study`)"))
                }
            }
            match &req.points {
                Some(p) => {
                    if let Some(b) = bridge {
                        errs.extend(check_points(b, p, "/points"));
                    }
                }
                None => errs.push(fp("/points", "is required (or give `study`)")),
            }
            match (&req.speeds, &req.alpha) {
                (Some(_), Some(_)) | (None, None) => {
                    errs.push(fp("/speeds", "give exactly one of `speeds` and `alpha`"))
                }
                (Some(r), None) => check_range(r, "/speeds", true, limits.max_speeds, errs),
                (None, Some(r)) => check_range(r, "/alpha", false, limits.max_speeds, errs),
            }
            if let (Some(b), Some(s)) = (bridge, req.alpha_span)
                && (s < 1 || s > b.spans().len())
            {
                errs.push(fp(
                    "/alpha_span",
                    format!("must be a span number 1..={}, got {s}", b.spans().len()),
                ));
            }
            // A speed sweep's and an envelope's alike.
            if let Some(b) = bridge
                && req.cable_force == Some(true)
                && b.cable().is_none()
            {
                errs.push(fp(
                    "/cable_force",
                    "the bridge has no cable: there is no cable force to report",
                ));
            }
            if let Some(b) = bridge {
                check_tower_tops(req.tower_tops, b, errs);
            }
            if let Some(b) = bridge
                && let Err(e) = sections_of(b, &req.sections)
            {
                errs.extend(e);
            }
        }
    }
}

/// Checks an envelope request: known built-in trains (with a stated force unit), well-formed
/// and uniquely named user trains, a positive acceleration limit, no zero speed.
fn check_envelope(
    e: &EnvelopeDto,
    bridge: Option<&Bridge>,
    alpha: &Option<RangeDto>,
    errs: &mut Vec<FieldProblem>,
) {
    let mut names: Vec<String> = Vec::new();
    // At least one train is the schema's rule (`trains_rule`), repeated here and below.
    if let Some(ts) = &e.trains {
        if ts.is_empty() && e.custom_trains.as_ref().is_none_or(Vec::is_empty) {
            errs.push(fp("/envelope/trains", "must name at least one train"));
        }
        for (i, t) in ts.iter().enumerate() {
            if trains::builtin_kn(t).is_none() {
                errs.push(fp(
                    format!("/envelope/trains/{i}"),
                    format!(
                        "unknown train `{}`; built in: {}",
                        bounded(t),
                        trains::builtin_names().join(", ")
                    ),
                ));
            } else if names.contains(t) {
                errs.push(fp(
                    format!("/envelope/trains/{i}"),
                    format!("`{}` is listed twice", bounded(t)),
                ));
            } else {
                names.push(t.clone());
            }
        }
    }
    if e.trains.is_none() && e.custom_trains.as_ref().is_some_and(Vec::is_empty) {
        errs.push(fp(
            "/envelope/custom_trains",
            "must hold at least one train (or name built-in `trains`)",
        ));
    }
    let builtin_used = e
        .trains
        .as_ref()
        .map_or(e.custom_trains.is_none(), |t| !t.is_empty());
    if builtin_used
        && let Some(b) = bridge
        && let Err(ResponseError::Units(d)) = trains::ForceUnit::of_bridge(b)
    {
        errs.push(fp(
            "/bridge/force_unit",
            format!("the built-in trains are in kN and m: {d}"),
        ));
    }
    for (i, c) in e.custom_trains.iter().flatten().enumerate() {
        let at = format!("/envelope/custom_trains/{i}");
        if c.name.trim().is_empty() {
            errs.push(fp(format!("{at}/name"), "must not be empty"));
        } else if trains::builtin_kn(&c.name).is_some() || names.contains(&c.name) {
            errs.push(fp(
                format!("{at}/name"),
                format!("`{}` is already a train of this envelope", bounded(&c.name)),
            ));
        } else {
            names.push(c.name.clone());
        }
        if c.axles.is_empty() {
            errs.push(fp(format!("{at}/axles"), "must hold at least one axle"));
        }
        for (j, a) in c.axles.iter().enumerate() {
            if !(a.offset.is_finite() && a.offset >= 0.0) {
                errs.push(fp(
                    format!("{at}/axles/{j}/offset"),
                    format!("must be >= 0, got {}", a.offset),
                ));
            }
            if !a.force.is_finite() {
                errs.push(fp(
                    format!("{at}/axles/{j}/force"),
                    "must be a finite number",
                ));
            }
        }
    }
    // `acceleration_limit > 0` is the schema's (exclusive minimum), checked before.
    if let Some(a) = alpha
        && a.from <= 0.0
    {
        errs.push(fp(
            "/alpha/from",
            "must be > 0 for an envelope (alpha = 0 is the static case, no train runs)",
        ));
    }
}

/// The trains of an envelope request: the named built-in ones (all ten by default), then the
/// user's.
fn trains_of(bridge: &Bridge, e: &EnvelopeDto) -> Result<Vec<trains::Train>, Problem> {
    let names = match (&e.trains, &e.custom_trains) {
        (Some(n), _) => n.clone(),
        (None, Some(_)) => Vec::new(),
        (None, None) => trains::builtin_names(),
    };
    let mut out = Vec::with_capacity(names.len());
    for n in &names {
        out.push(trains::builtin_for(bridge, n).map_err(response_error)?);
    }
    for c in e.custom_trains.iter().flatten() {
        out.push(trains::Train {
            name: c.name.clone(),
            axles: c
                .axles
                .iter()
                .map(|a| resp::Axle {
                    offset: a.offset,
                    force: a.force,
                })
                .collect(),
            patch: None,
        });
    }
    Ok(out)
}

fn check_range(r: &RangeDto, at: &str, speeds: bool, max: usize, errs: &mut Vec<FieldProblem>) {
    if speeds && r.from <= 0.0 {
        errs.push(fp(
            format!("{at}/from"),
            format!("every speed must be > 0, got {}", r.from),
        ));
    }
    if r.to < r.from {
        errs.push(fp(
            format!("{at}/to"),
            format!("must be >= from = {}, got {}", r.from, r.to),
        ));
    }
    if r.step > 0.0 && r.to >= r.from {
        let n = ((r.to - r.from) / r.step + 1e-9).floor() + 1.0;
        if n > max as f64 {
            errs.push(fp(
                format!("{at}/step"),
                format!("gives {n:.0} values, over the server's limit of {max}; use a larger step"),
            ));
        }
    }
}

fn sweep_job(
    req: &SweepRequest,
    bridge: &Bridge,
    limits: &Config,
    format: Format,
    progress: &ProgressHandle,
) -> Result<Rendered, Problem> {
    limits::check_sweep(req, format, limits)?;
    let theory: Theory = req.theory.into();
    if let Some(s) = &req.study {
        return study_job(s, bridge, theory, format, limits, progress);
    }
    let Some(points) = &req.points else {
        return Err(Problem::internal("sweep without points"));
    };
    let (modes, mode_cutoff) = modes_for(
        bridge,
        theory,
        req.max_modes,
        req.max_frequency,
        limits,
        progress,
    )?;
    let grid = grid_of(req, points)?;
    if let Some(e) = &req.envelope {
        let run = (limits, format, progress);
        return envelope_job(req, e, bridge, (&modes, mode_cutoff), &grid, run);
    }
    let Some(load) = &req.load else {
        return Err(Problem::internal("sweep without load"));
    };
    let moving = distributed_load_of(bridge, load, &req.load_distribution, 1.0)?;
    let mpoints = points_of(points);
    let options = ResponseOptions {
        damping: damping_of(&req.damping),
        histories: false,
        cable_force: req.cable_force.unwrap_or(false),
        tower_tops: req.tower_tops.unwrap_or(false),
        sections: sections_of(bridge, &req.sections).unwrap_or_default(),
        support_rotations: req.support_rotations.unwrap_or(false),
        cost_limit: limits.work_limit(),
        progress: progress.clone(),
        ..ResponseOptions::default()
    };
    let s = sweep::sweep(bridge, &theory, &modes, &grid, &moving, &mpoints, &options)
        .map_err(|e| sections_error(e, req.sections.is_some()))?;
    let omega_1 = modes.iter().map(|m| m.omega).fold(f64::INFINITY, f64::min);
    let dto = SweepResponse {
        kind: SweepKind::SpeedSweep,
        modes_used: Some(modes.len()),
        mode_cutoff: Some(mode_cutoff),
        omega_1: Some(omega_1),
        alpha_span: Some(s.alpha_span + 1),
        alpha_per_speed: Some(s.alpha_per_speed),
        alpha_definition: Some(s.alpha_definition.to_string()),
        points: s
            .points
            .iter()
            .map(|p| SweepPointDto {
                span: p.point.span + 1,
                x: p.point.x,
                speed: s.speed.clone(),
                alpha: s.alpha.clone(),
                amplification: p.amplification.clone(),
                dynamic_max: p.dynamic_max.clone(),
                free_max: p.free_max.clone(),
                static_max: p.static_max,
                static_exact_max: p.static_exact_max,
            })
            .collect(),
        cable_force: sweep_cable_force_dto(bridge, &s.cable_force),
        tower_tops: sweep_tower_tops_dto(&s.tower_tops),
        sections: req
            .sections
            .map(|_| sections_dto(&s.sections.sections, Some((&s.sections.critical, None)))),
        support_rotations: supports::sweep_support_rotations_dto(&s.support_rotations),
        study: None,
        envelope: None,
        warnings: bridge.warnings().to_vec(),
    };
    finish_sweep(dto, bridge, format)
}

/// A speed sweep's `cable_force`: none when not computed, one set of values for roller
/// saddles, `spans` for hinged ones.
fn sweep_cable_force_dto(
    bridge: &Bridge,
    cables: &[sweep::SweepCable],
) -> Option<SweepCableForceDto> {
    let values = |c: &sweep::SweepCable| SweepCableValuesDto {
        max: c.max.clone(),
        min: c.min.clone(),
        static_max: c.static_max,
        static_min: c.static_min,
        static_exact_max: c.static_exact_max,
        static_exact_min: c.static_exact_min,
        amplification: c.amplification.clone(),
    };
    let connection = bridge.cable()?.connection;
    if cables.is_empty() {
        return None;
    }
    Some(match connection {
        Connection::Roller => SweepCableForceDto::Roller(values(&cables[0])),
        Connection::Hinged => SweepCableForceDto::Hinged {
            spans: cables.iter().map(values).collect(),
        },
    })
}

/// A speed sweep's `tower_tops`: none when not computed.
fn sweep_tower_tops_dto(towers: &[sweep::SweepTower]) -> Option<Vec<SweepTowerTopDto>> {
    let values = |c: &sweep::SweepCable| SweepTowerValuesDto {
        max: c.max.clone(),
        min: c.min.clone(),
        static_max: c.static_max,
        static_min: c.static_min,
        static_exact_max: c.static_exact_max,
        static_exact_min: c.static_exact_min,
        amplification: c.amplification.clone(),
    };
    (!towers.is_empty()).then(|| {
        towers
            .iter()
            .map(|t| SweepTowerTopDto {
                tower: t.tower + 1,
                support: t.support,
                displacement: values(&t.displacement),
                force: values(&t.force),
                base_moment: values(&t.base_moment),
            })
            .collect()
    })
}

/// The speed grid of a sweep request (alpha in `alpha_span`, by default the first point's span).
fn grid_of(req: &SweepRequest, points: &[PointDto]) -> Result<sweep::SpeedGrid, Problem> {
    let alpha_span = req.alpha_span.unwrap_or(points[0].span) - 1;
    match (&req.speeds, &req.alpha) {
        (Some(r), _) => Ok(sweep::SpeedGrid::Speeds {
            from: r.from,
            to: r.to,
            step: r.step,
        }),
        (None, Some(r)) => Ok(sweep::SpeedGrid::Alpha {
            from: r.from,
            to: r.to,
            step: r.step,
            span: alpha_span,
        }),
        (None, None) => Err(Problem::internal("sweep without a grid")),
    }
}

fn envelope_job(
    req: &SweepRequest,
    env: &EnvelopeDto,
    bridge: &Bridge,
    (modes, mode_cutoff): (&[engine::Mode], ModeCutoffDto),
    grid: &sweep::SpeedGrid,
    (limits, format, progress): (&Config, Format, &ProgressHandle),
) -> Result<Rendered, Problem> {
    let theory: Theory = req.theory.into();
    let points = req.points.as_deref().unwrap_or_default();
    let mpoints = points_of(points);
    let distribution = distribution_of(&req.load_distribution);
    check_distribution(bridge, &distribution)?;
    let trains = trains_of(bridge, env)?
        .iter()
        .map(|t| distribution.train(t))
        .collect::<Result<Vec<_>, _>>()
        .map_err(distribution_error)?;
    let accelerations = env.accelerations.unwrap_or(true);
    let (speeds, _, _, _) =
        sweep::grid_speeds(bridge, &theory, modes, grid).map_err(response_error)?;
    let speeds: Vec<f64> = speeds.into_iter().filter(|v| *v > 0.0).collect();
    if speeds.is_empty() {
        return Err(Problem::unsolvable("the speed grid holds no speed above 0"));
    }
    let options = ResponseOptions {
        damping: damping_of(&req.damping),
        histories: false,
        accelerations,
        cable_force: req.cable_force.unwrap_or(false),
        tower_tops: req.tower_tops.unwrap_or(false),
        sections: sections_of(bridge, &req.sections).unwrap_or_default(),
        support_rotations: req.support_rotations.unwrap_or(false),
        cost_limit: limits.work_limit(),
        progress: progress.clone(),
        ..ResponseOptions::default()
    };
    let e = trains::envelope(bridge, &theory, modes, &trains, &speeds, &mpoints, &options)
        .map_err(|e| sections_error(e, req.sections.is_some()))?;
    let critical = |c: &trains::Critical, grid_value: f64, grid_speed: f64| CriticalDto {
        train: c.train.clone(),
        value: c.value,
        speed: c.speed,
        grid_value,
        grid_speed,
        bracket: [c.bracket.0, c.bracket.1],
        evaluations: c.evaluations,
    };
    let limit = env.acceleration_limit;
    let table = |data: &Vec<Vec<Vec<f64>>>, p: usize| -> Vec<Vec<f64>> {
        data.iter()
            .map(|row| row.iter().map(|v| v[p]).collect())
            .collect()
    };
    let result = EnvelopeResultDto {
        speeds: e.speeds.clone(),
        trains: e.trains.clone(),
        acceleration_limit: limit,
        speed_tolerance: trains::CRITICAL_SPEED_TOLERANCE,
        refinement: RefinementDto {
            candidates: e.refinement.brackets,
            crossings: e.refinement.evaluations,
        },
        points: e
            .points
            .iter()
            .enumerate()
            .map(|(p, ep)| EnvelopePointDto {
                span: ep.point.span + 1,
                x: ep.point.x,
                deflection: critical(
                    &ep.critical_deflection,
                    ep.max_deflection,
                    ep.deflection_speed,
                ),
                amplification: critical(
                    &ep.critical_amplification,
                    ep.max_amplification,
                    ep.amplification_speed,
                ),
                acceleration: accelerations.then(|| {
                    critical(
                        &ep.critical_acceleration,
                        ep.max_acceleration,
                        ep.acceleration_speed,
                    )
                }),
                acceleration_exceeds_limit: limit
                    .filter(|_| accelerations)
                    .map(|l| ep.critical_acceleration.value > l),
                deflection_table: table(&e.deflection, p),
                acceleration_table: accelerations.then(|| table(&e.acceleration, p)),
            })
            .collect(),
        cable_force: envelope_cable_force_dto(bridge, &e.cable_force, &e.trains),
        tower_tops: envelope_tower_tops_dto(&e.tower_tops, &e.trains),
        support_rotations: envelope_support_rotations_dto(&e.support_rotations, &e.trains),
    };
    let omega_1 = modes.iter().map(|m| m.omega).fold(f64::INFINITY, f64::min);
    let dto = SweepResponse {
        kind: SweepKind::Envelope,
        modes_used: Some(modes.len()),
        mode_cutoff: Some(mode_cutoff),
        omega_1: Some(omega_1),
        alpha_span: None,
        alpha_per_speed: None,
        alpha_definition: None,
        points: Vec::new(),
        cable_force: None,
        tower_tops: None,
        sections: req.sections.map(|_| {
            sections_dto(
                &e.sections.sections,
                Some((&e.sections.critical, Some(&e.trains[..]))),
            )
        }),
        support_rotations: None,
        study: None,
        envelope: Some(result),
        warnings: bridge.warnings().to_vec(),
    };
    finish_sweep(dto, bridge, format)
}

fn study_job(
    s: &StudyDto,
    bridge: &Bridge,
    theory: Theory,
    format: Format,
    limits: &Config,
    progress: &ProgressHandle,
) -> Result<Rendered, Problem> {
    let reference_span = match s.reference_span {
        Some(r) => r - 1,
        None => {
            let mut best = 0;
            for (i, sp) in bridge.spans().iter().enumerate() {
                if sp.length > bridge.spans()[best].length {
                    best = i;
                }
            }
            best
        }
    };
    let spec = study::SectionStudy {
        r_values: s.r_values.clone(),
        pi: s.pi,
        reference_span,
        modes_per_family: s.modes_per_family.unwrap_or(5),
        model: theory.model,
    };
    let study_error = |e: study::StudyError| match e {
        study::StudyError::InvalidSection { r, errors } => Problem::validation(
            errors
                .prefixed("/bridge")
                .0
                .into_iter()
                .map(|f| fp(f.pointer, format!("with r = {r}: {}", f.detail)))
                .chain(std::iter::once(fp(
                    "/study/r_values",
                    format!("r = {r} gives a section the model rejects"),
                )))
                .collect(),
        ),
        study::StudyError::Modes(m) => modes_error(m),
        study::StudyError::NoSuchSpan(i) => Problem::validation(vec![fp(
            "/study/reference_span",
            format!("span {} does not exist", i + 1),
        )]),
    };
    // Its solves run in parallel over `r` (each on one core): the parallel limit.
    let estimate = study::study_seconds(bridge, &spec).map_err(study_error)?;
    let limit = limits.work_limit();
    if estimate > limit {
        return Err(Problem::over_limit(
            format!(
                "the section study's estimated work of {estimate:.3} core-seconds exceeds the                  server's limit of {limit:.3} core-seconds (its deadline times the cores one job                  may use: the solves run in parallel over r); use fewer r_values, a smaller                  modes_per_family, or fewer spans"
            ),
            Some("/study"),
            limit,
            estimate,
        ));
    }
    let curves = study::frequency_ratio_study(bridge, &spec, progress).map_err(study_error)?;
    let dto = SweepResponse {
        kind: SweepKind::Study,
        modes_used: None,
        mode_cutoff: None,
        omega_1: None,
        alpha_span: None,
        alpha_per_speed: None,
        alpha_definition: None,
        points: vec![],
        cable_force: None,
        tower_tops: None,
        sections: None,
        support_rotations: None,
        envelope: None,
        study: Some(StudyResultDto {
            r_values: s.r_values.clone(),
            pi: s.pi,
            reference_span: reference_span + 1,
            curves: curves
                .iter()
                .map(|c| StudyCurveDto {
                    symmetry: SymmetryDto::from(c.symmetry),
                    family_order: c.family_order,
                    omega_bernoulli_euler: c.omega_bernoulli_euler,
                    omega_timoshenko: c.omega_timoshenko.clone(),
                    ratio: c.ratio.clone(),
                })
                .collect(),
        }),
        warnings: bridge.warnings().to_vec(),
    };
    finish_sweep(dto, bridge, format)
}

/// A sweep's answer in `format` (never a NaN: serde_json would write null).
fn finish_sweep(dto: SweepResponse, bridge: &Bridge, format: Format) -> Result<Rendered, Problem> {
    let n = finite::scalars(&dto).map_err(|_| non_finite())?;
    // With sections, the CSV and the SVG are the envelopes along the girder.
    if let (Some(_), Format::Csv | Format::Svg) = (&dto.sections, format) {
        let sections = dto.sections.unwrap_or_default();
        if format == Format::Csv {
            let starts = super::response::span_starts(bridge);
            return Rendered::text(n, Box::new(move |w| sections_csv(&sections, &starts, w)));
        }
        let limit = dto.envelope.as_ref().and_then(|e| e.acceleration_limit);
        let what = match dto.kind {
            SweepKind::Envelope => "over the trains and speeds",
            _ => "over the speeds",
        };
        return Ok(Rendered::Whole(
            sections_svg(
                bridge,
                &sections,
                bridge.force_unit(),
                limit,
                &format!(
                    "{}: envelopes along the girder {what} ({} modes)",
                    bridge.name().unwrap_or("Bridge"),
                    dto.modes_used.unwrap_or(0)
                ),
            )
            .into_bytes(),
        ));
    }
    match format {
        Format::Json | Format::Ndjson => Rendered::text(n, answer::json_writer(dto)),
        Format::Csv => Rendered::text(
            n,
            Box::new(move |w| w.write_all(sweep_csv(&dto).as_bytes())),
        ),
        Format::Svg => Ok(Rendered::Whole(sweep_svg(bridge, &dto).into_bytes())),
    }
}

fn sym_name(s: SymmetryDto) -> &'static str {
    match s {
        SymmetryDto::Symmetric => "symmetric",
        SymmetryDto::Antisymmetric => "antisymmetric",
        SymmetryDto::None => "none",
    }
}

/// The columns of `/sweep`'s CSV, per job, as the spec describes them (written by `sweep_csv`).
pub const SWEEP_CSV: &str = "As `text/csv` (`format=csv`), a header row, then: for a speed \
sweep, one row per point and speed, columns `point` (1-based, in request order), `span` \
(1-based), `x` ([length]), `speed` ([length/s]), `alpha` (Eq. 34 [-]), \
`amplification_percent` (Eq. 33 [percent]), `dynamic_max` (forced-phase maximum deflection \
[length]), `free_max` (free-window maximum [length]), `static_max` (static maximum with the \
same modes [length]), `static_exact_max` (exact static maximum [length]); for an envelope, \
one row per point, train and grid speed, columns `point`, `span`, `x` ([length]), `train`, \
`speed` ([length/s]), `dynamic_max` (that train's dynamic maximum at that speed [length]), \
`acceleration_peak` (its acceleration peak [length/s^2]; empty without accelerations); for \
the section study, one row per r, columns `r` ([-]) and one per curve, \
`{symmetry}_{family_order}_ratio` (omega*/omega [-], e.g. `symmetric_1_ratio`).";

fn envelope_csv(e: &EnvelopeResultDto) -> String {
    let mut csv = Csv::with_header(&[
        "point",
        "span",
        "x",
        "train",
        "speed",
        "dynamic_max",
        "acceleration_peak",
    ]);
    for (k, p) in e.points.iter().enumerate() {
        for (t, name) in e.trains.iter().enumerate() {
            for (i, v) in e.speeds.iter().enumerate() {
                let acc = p
                    .acceleration_table
                    .as_ref()
                    .map_or(String::new(), |a| a[t][i].to_string());
                csv.row([
                    (k + 1).to_string(),
                    p.span.to_string(),
                    p.x.to_string(),
                    name.clone(),
                    v.to_string(),
                    p.deflection_table[t][i].to_string(),
                    acc,
                ]);
            }
        }
    }
    csv.finish()
}

fn sweep_csv(r: &SweepResponse) -> String {
    if let Some(e) = &r.envelope {
        return envelope_csv(e);
    }
    if let Some(st) = &r.study {
        let mut cols = vec!["r".to_string()];
        for c in &st.curves {
            cols.push(format!("{}_{}_ratio", sym_name(c.symmetry), c.family_order));
        }
        let refs: Vec<&str> = cols.iter().map(String::as_str).collect();
        let mut csv = Csv::with_header(&refs);
        for (i, rv) in st.r_values.iter().enumerate() {
            let mut row = vec![rv.to_string()];
            row.extend(
                st.curves
                    .iter()
                    .map(|c| c.ratio.get(i).copied().unwrap_or(0.0).to_string()),
            );
            csv.row(row);
        }
        return csv.finish();
    }
    let mut csv = Csv::with_header(&[
        "point",
        "span",
        "x",
        "speed",
        "alpha",
        "amplification_percent",
        "dynamic_max",
        "free_max",
        "static_max",
        "static_exact_max",
    ]);
    for (k, p) in r.points.iter().enumerate() {
        for i in 0..p.speed.len() {
            csv.row([
                (k + 1).to_string(),
                p.span.to_string(),
                p.x.to_string(),
                p.speed[i].to_string(),
                p.alpha[i].to_string(),
                p.amplification[i].to_string(),
                p.dynamic_max[i].to_string(),
                p.free_max[i].to_string(),
                p.static_max.to_string(),
                p.static_exact_max.to_string(),
            ]);
        }
    }
    csv.finish()
}

/// The envelope's curves at its first point: deflection and acceleration against speed, one
/// curve per train, the refined critical speed marked.
fn envelope_svg(name: &str, e: &EnvelopeResultDto) -> String {
    let Some(p) = e.points.first() else {
        return svg::figure(name, &[], 1);
    };
    let series = |table: &Vec<Vec<f64>>| -> Vec<svg::Series> {
        e.trains
            .iter()
            .zip(table)
            .enumerate()
            .map(|(t, (train, row))| svg::Series {
                label: train.clone(),
                x: e.speeds.clone(),
                y: row.clone(),
                dashed: t % 2 == 1,
            })
            .collect()
    };
    let mut panels = vec![svg::Panel {
        title: format!(
            "Dynamic deflection at span {}, x = {} (critical: {} at {:.3})",
            p.span, p.x, p.deflection.train, p.deflection.speed
        ),
        series: series(&p.deflection_table),
        vlines: vec![p.deflection.speed],
        y_down: false,
        x_label: "speed".into(),
        y_label: "max deflection".into(),
    }];
    if let (Some(a), Some(table)) = (&p.acceleration, &p.acceleration_table) {
        panels.push(svg::Panel {
            title: format!(
                "Acceleration (critical: {} at {:.3}){}",
                a.train,
                a.speed,
                e.acceleration_limit
                    .map_or(String::new(), |l| format!(", limit {l}"))
            ),
            series: series(table),
            vlines: vec![a.speed],
            y_down: false,
            x_label: "speed".into(),
            y_label: "peak acceleration".into(),
        });
    }
    svg::figure(&format!("{name}: envelope over trains"), &panels, 1)
}

fn sweep_svg(bridge: &Bridge, r: &SweepResponse) -> String {
    let name = bridge.name().unwrap_or("Sweep");
    if let Some(e) = &r.envelope {
        return envelope_svg(name, e);
    }
    if let Some(st) = &r.study {
        let panel = svg::Panel {
            title: format!("omega*/omega against r, pi = {}", st.pi),
            series: st
                .curves
                .iter()
                .map(|c| svg::Series {
                    label: format!("{} {}", sym_name(c.symmetry), c.family_order),
                    x: st.r_values.clone(),
                    y: c.ratio.clone(),
                    dashed: c.symmetry == SymmetryDto::Antisymmetric,
                })
                .collect(),
            vlines: vec![],
            y_down: false,
            x_label: "r = sqrt(I / (A L^2))".into(),
            y_label: "omega* / omega".into(),
        };
        return svg::figure(&format!("{name}: section study (Figs. 5-7)"), &[panel], 1);
    }
    let panel = svg::Panel {
        title: "Amplification delta (Eq. 33) against alpha (Eq. 34)".into(),
        series: r
            .points
            .iter()
            .map(|p| svg::Series {
                label: format!("span {}, x = {}", p.span, p.x),
                x: p.alpha.clone(),
                y: p.amplification.clone(),
                dashed: false,
            })
            .collect(),
        vlines: vec![],
        y_down: false,
        x_label: "alpha".into(),
        y_label: "delta [%]".into(),
    };
    svg::figure(&format!("{name}: delta-alpha diagram"), &[panel], 1)
}
