//! `POST /response`: the response to one moving load. Its handler, its own checks, the job and
//! its CSV and SVG.

use super::checks::{check_common, check_damping, check_load, check_points, check_tower_tops, fp};
use super::moving::{distributed_load_of, modes_for, non_finite};
use crate::engine::progress::ProgressHandle;
use crate::engine::response::{self as resp, ResponseOptions};
use crate::http::answer::{self, Rendered};
use crate::http::dto::common::{FormatParam, points_of};
use crate::http::dto::load::damping_of;
use crate::http::dto::problem::{FieldProblem, ProblemDto};
use crate::http::dto::response::*;
use crate::http::dto::sections::{sections_csv, sections_dto, sections_error, sections_of};
use crate::http::dto::supports;
use crate::http::pipeline::{Endpoint, Format, compute};
use crate::http::problem::Problem;
use crate::http::render::csv;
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

/// The response to one moving load.
///
/// Eqs. 29-33: maxima, amplification, free vibration, histories; trains, damping, moments and
/// accelerations optional. What the schema cannot state (a point beyond its span's end, a
/// buckling tower, a built-in train on a bridge without a `force_unit`, work over the server's
/// limit) is a 422 naming the field.
#[utoipa::path(post, path = "/response", tag = "analysis", operation_id = "computeResponse",
    params(("format" = Option<FormatParam>, Query,
        description = "`json` (default), `csv` (histories) or `svg` (history curves with the static line, as Fig. 8; the cable forces and tower-top displacements beside them when asked for); overrides Accept")),
    request_body(content = ResponseRequest, content_type = "application/json",
        description = "The bridge, the load, the points"),
    responses(
        (status = 200, description = "The response. With `Accept: application/x-ndjson`: a stream of \
newline-delimited JSON, one `ResponseStreamLine` per line: `progress` lines (the first within 0.5 s, then every \
0.25 s), then one `result` line (exactly the application/json body) or one `error` line (a problem after the \
stream started, the deadline included). Problems found before the stream starts are ordinary problem responses.", content(
            (ResponseResponse = "application/json"),
            (String = "text/csv"),
            (String = "image/svg+xml"),
            (stream::ResponseStreamLine = "application/x-ndjson"))),
        (status = 400, description = "Not JSON, or a bad query", body = ProblemDto, content_type = "application/problem+json"),
        (status = 406, description = "No acceptable representation", body = ProblemDto, content_type = "application/problem+json"),
        (status = 413, description = "Body over the size limit", body = ProblemDto, content_type = "application/problem+json"),
        (status = 415, description = "Not application/json", body = ProblemDto, content_type = "application/problem+json"),
        (status = 422, description = "Invalid fields (all listed) or over a server limit", body = ProblemDto, content_type = "application/problem+json"),
        (status = 503, description = "Busy: retry after `Retry-After` seconds", body = ProblemDto, content_type = "application/problem+json"),
        (status = 504, description = "Past the deadline", body = ProblemDto, content_type = "application/problem+json")))]
pub async fn response(
    State(st): State<Arc<AppState>>,
    RawQuery(query): RawQuery,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, Problem> {
    let ep = Endpoint {
        route: "/response",
        schema: "ResponseRequest",
        formats: &[Format::Json, Format::Csv, Format::Svg, Format::Ndjson],
        bridge: |r: &ResponseRequest| &r.bridge,
        checks: check_response,
        job: response_job,
    };
    compute(&st, ep, query.as_deref(), &headers, body).await
}

/// `/response`'s own checks: modes within the limit, one load with its speed, damping, the free
/// window, points on the bridge.
fn check_response(
    req: &ResponseRequest,
    bridge: Option<&Bridge>,
    _: &serde_json::Value,
    limits: &Config,
    errs: &mut Vec<FieldProblem>,
) {
    check_common(req.max_modes, limits.max_response_modes, errs);
    check_load(&req.load, "/load", true, errs);
    check_damping(&req.damping, errs);
    if let Some(w) = &req.free_window
        && w.periods.is_some() == w.seconds.is_some()
    {
        errs.push(fp(
            "/free_window",
            "give exactly one of `periods` and `seconds`",
        ));
    }
    if let Some(b) = bridge {
        errs.extend(check_points(b, &req.points, "/points"));
        if req.cable_force == Some(true) && b.cable().is_none() {
            errs.push(fp(
                "/cable_force",
                "the bridge has no cable: there is no cable force to report",
            ));
        }
        check_tower_tops(req.tower_tops, b, errs);
        if let Err(e) = sections_of(b, &req.sections) {
            errs.extend(e);
        }
    }
}

/// The answer's `tower_tops`: none when not computed.
fn tower_tops_dto(towers: &[resp::TowerTopResponse]) -> Option<Vec<TowerTopDto>> {
    let values = |q: &resp::TowerQuantity| TowerValuesDto {
        max: q.max.value,
        max_at: q.max.into(),
        min: q.min.value,
        min_at: q.min.into(),
        static_max: q.static_max.value,
        static_min: q.static_min.value,
        static_exact_max: q.static_exact_max.value,
        static_exact_min: q.static_exact_min.value,
        amplification: q.amplification,
        history: q.history.as_ref().map(|h| TowerHistoryDto {
            dynamic: h.dynamic.clone(),
            static_: h.static_modal.clone(),
            static_exact: h.static_exact.clone(),
        }),
    };
    (!towers.is_empty()).then(|| {
        towers
            .iter()
            .map(|t| TowerTopDto {
                tower: t.tower + 1,
                support: t.support,
                flexibility: t.flexibility,
                moment_arm: t.moment_arm,
                displacement: values(&t.displacement),
                force: values(&t.force),
                base_moment: values(&t.base_moment),
            })
            .collect()
    })
}

/// The answer's `cable_force`: none when not computed, one set of values for roller saddles,
/// `spans` for hinged ones.
fn cable_force_dto(bridge: &Bridge, cables: &[resp::CableForceResponse]) -> Option<CableForceDto> {
    let values = |c: &resp::CableForceResponse| CableForceValuesDto {
        max: c.max.value,
        max_at: c.max.into(),
        min: c.min.value,
        min_at: c.min.into(),
        static_max: c.static_max.value,
        static_min: c.static_min.value,
        static_exact_max: c.static_exact_max.value,
        static_exact_min: c.static_exact_min.value,
        amplification: c.amplification,
        history: c.history.as_ref().map(|h| CableHistoryDto {
            dynamic: h.dynamic.clone(),
            static_: h.static_modal.clone(),
            static_exact: h.static_exact.clone(),
        }),
    };
    let connection = bridge.cable()?.connection;
    if cables.is_empty() {
        return None;
    }
    Some(match connection {
        Connection::Roller => CableForceDto::Roller(values(&cables[0])),
        Connection::Hinged => CableForceDto::Hinged {
            spans: cables.iter().map(values).collect(),
        },
    })
}

fn response_job(
    req: &ResponseRequest,
    bridge: &Bridge,
    limits: &Config,
    format: Format,
    progress: &ProgressHandle,
) -> Result<Rendered, Problem> {
    limits::check_response(req, format, limits)?;
    let theory: Theory = req.theory.into();
    let (modes, mode_cutoff) = modes_for(
        bridge,
        theory,
        req.max_modes,
        req.max_frequency,
        limits,
        progress,
    )?;
    let speed = req.load.speed.unwrap_or(0.0);
    let load = distributed_load_of(bridge, &req.load, &req.load_distribution, speed)?;
    let points = points_of(&req.points);
    // (Checked before: `check_response`.)
    let sections = sections_of(bridge, &req.sections).unwrap_or_default();
    // With sections, the CSV and the SVG are the sections' (no histories needed).
    let by_sections = req.sections.is_some() && matches!(format, Format::Csv | Format::Svg);
    let options = ResponseOptions {
        damping: damping_of(&req.damping),
        samples: req.samples.unwrap_or(resp::DEFAULT_SAMPLES),
        free_samples: req.free_samples.unwrap_or(resp::DEFAULT_FREE_SAMPLES),
        free_window: match req.free_window {
            Some(FreeWindowDto {
                seconds: Some(s), ..
            }) => resp::FreeWindow::Seconds(s),
            Some(FreeWindowDto {
                periods: Some(p), ..
            }) => resp::FreeWindow::Periods(p),
            _ => resp::FreeWindow::default(),
        },
        histories: req.histories.unwrap_or(true) || (format != Format::Json && !by_sections),
        moments: req.moments.unwrap_or(false),
        accelerations: req.accelerations.unwrap_or(false),
        cable_force: req.cable_force.unwrap_or(false),
        tower_tops: req.tower_tops.unwrap_or(false),
        sections,
        support_rotations: req.support_rotations.unwrap_or(false),
        cost_limit: limits.work_limit(),
        progress: progress.clone(),
        free_extremes: true,
        ..Default::default()
    };
    let r = resp::moving_load_response(bridge, &theory, &modes, &load, &points, &options)
        .map_err(|e| sections_error(e, req.sections.is_some()))?;
    let omega_1 = modes.iter().map(|m| m.omega).fold(f64::INFINITY, f64::min);
    let dto = ResponseResponse {
        modes_used: modes.len(),
        mode_cutoff,
        omega_1,
        speed: load.speed,
        forced_duration: r.forced_duration,
        free_window: r.free_window,
        forced_samples: r.forced_samples,
        damping_ratios: r.damping_ratios.clone(),
        maximum_time_tolerance: r.maximum_time_tolerance,
        time: r.time.clone(),
        position: r.position.clone(),
        points: r
            .points
            .iter()
            .map(|p| PointResponseDto {
                span: p.point.span + 1,
                x: p.point.x,
                dynamic_max: p.dynamic_max.value,
                dynamic_max_at: p.dynamic_max.into(),
                static_max: p.static_max.value,
                static_max_at: p.static_max.into(),
                static_exact_max: p.static_exact_max.value,
                static_exact_max_at: p.static_exact_max.into(),
                amplification: p.amplification,
                free_max: p.free_max.value,
                free_max_at: p.free_max.into(),
                moment: p.moment.map(|m| MomentDto {
                    max: m.max.into(),
                    min: m.min.into(),
                    static_extreme: m.static_extreme,
                }),
                acceleration: p.acceleration.map(|a| AccelerationDto {
                    max: a.max.into(),
                    min: a.min.into(),
                    peak: a.peak,
                }),
                history: p.history.as_ref().map(|h| HistoryDto {
                    dynamic: h.dynamic.clone(),
                    static_: h.static_modal.clone(),
                    static_exact: h.static_exact.clone(),
                    moment: h.moment.clone(),
                    acceleration: h.acceleration.clone(),
                }),
            })
            .collect(),
        cable_force: cable_force_dto(bridge, &r.cable_force),
        tower_tops: tower_tops_dto(&r.tower_tops),
        sections: req.sections.map(|_| sections_dto(&r.sections, None)),
        support_rotations: supports::support_rotations_dto(&r.support_rotations),
        warnings: bridge.warnings().to_vec(),
    };
    // Never a NaN: serde_json would write null.
    let n = finite::scalars(&dto).map_err(|_| non_finite())?;
    if !omega_1.is_finite() {
        return Err(non_finite());
    }
    match format {
        Format::Json | Format::Ndjson => Rendered::text(n, answer::json_writer(dto)),
        Format::Csv if by_sections => {
            let starts = span_starts(bridge);
            Rendered::text(
                n,
                Box::new(move |w| sections_csv(dto.sections.as_deref().unwrap_or(&[]), &starts, w)),
            )
        }
        Format::Csv => Rendered::text(n, Box::new(move |w| response_csv(&dto, w))),
        Format::Svg if by_sections => Ok(Rendered::Whole(
            sections_svg(
                bridge,
                dto.sections.as_deref().unwrap_or(&[]),
                req.bridge.force_unit.as_deref(),
                None,
                &format!(
                    "{}: envelopes along the girder at v = {} ({} modes)",
                    bridge.name().unwrap_or("Bridge"),
                    dto.speed,
                    dto.modes_used
                ),
            )
            .into_bytes(),
        )),
        Format::Svg => Ok(Rendered::Whole(response_svg(bridge, &dto).into_bytes())),
    }
}

/// The columns of `/response`'s CSV, as the spec describes them (written by `response_csv`).
pub const RESPONSE_CSV: &str = "As `text/csv` (`format=csv`): the histories, a header row, then \
one row per sample time (forced phase, then free window; no rows with `histories: false`). \
Columns: `time_s` (time since the leading axle entered span 1 [s]), `position` (leading-axle \
position from the bridge's left end [length]), `phase` (`forced` or `free`), then per \
requested point k (1-based, in order) at span s, x: `p{k}_span{s}_x{x}_dynamic` (dynamic \
deflection, positive downward [length]), `p{k}_span{s}_x{x}_static` (static deflection with \
the same modes [length]), `p{k}_span{s}_x{x}_static_exact` (exact static deflection \
[length]), `p{k}_span{s}_x{x}_moment` (bending moment, sagging positive [force length], with `moments`), \
`p{k}_span{s}_x{x}_acceleration` (acceleration [length/s^2], with `accelerations`); then, with \
`tower_tops`, per tower t (1-based), every value positive towards span t + 1: \
`tower{t}_displacement_dynamic`, `tower{t}_displacement_static`, `tower{t}_displacement_static_exact` \
(horizontal top displacement: dynamic, static with the same modes, exact static [length]), \
`tower{t}_force_dynamic`, `tower{t}_force_static`, `tower{t}_force_static_exact` (horizontal \
force on the top, H_p,t+1 - H_p,t [force]), `tower{t}_base_moment_dynamic`, \
`tower{t}_base_moment_static`, `tower{t}_base_moment_static_exact` (tower-base moment [force \
length]); then, with `support_rotations`, per support j (0 the left \
abutment ... n the right one) and side (`left` and `right`, the girder just left and just right \
of it, none beyond the abutments, then `kink`, right - left): `support{j}_{side}_slope_dynamic`, \
`support{j}_{side}_slope_static`, `support{j}_{side}_slope_static_exact` (the track's slope \
eta': dynamic, static with the same modes, exact static [rad]), `support{j}_{side}_theta_dynamic`, \
`support{j}_{side}_theta_static`, `support{j}_{side}_theta_static_exact` (the bending rotation \
Theta [rad]); positive where the deflection (down) grows with x.";

/// Where each span starts along the bridge [length].
pub(crate) fn span_starts(bridge: &Bridge) -> Vec<f64> {
    let mut starts = Vec::with_capacity(bridge.spans().len());
    let mut at = 0.0;
    for s in bridge.spans() {
        starts.push(at);
        at += s.length;
    }
    starts
}

/// CSV series: `(column suffix, values)`.
type Series<'a> = Vec<(String, &'a [f64])>;

/// The tower tops' CSV series: `(column suffix, values)` per quantity and series.
fn tower_series(t: &TowerTopDto) -> Series<'_> {
    let mut out = Vec::new();
    for (name, q) in [
        ("displacement", &t.displacement),
        ("force", &t.force),
        ("base_moment", &t.base_moment),
    ] {
        if let Some(h) = &q.history {
            out.push((format!("{name}_dynamic"), &h.dynamic[..]));
            out.push((format!("{name}_static"), &h.static_[..]));
            out.push((format!("{name}_static_exact"), &h.static_exact[..]));
        }
    }
    out
}

/// The histories as CSV, row by row into `w`.
fn response_csv(r: &ResponseResponse, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let mut cols = vec![
        "time_s".to_string(),
        "position".to_string(),
        "phase".to_string(),
    ];
    for (k, p) in r.points.iter().enumerate() {
        let tag = format!("p{}_span{}_x{}", k + 1, p.span, p.x);
        cols.push(format!("{tag}_dynamic"));
        cols.push(format!("{tag}_static"));
        cols.push(format!("{tag}_static_exact"));
        if let Some(h) = &p.history {
            if h.moment.is_some() {
                cols.push(format!("{tag}_moment"));
            }
            if h.acceleration.is_some() {
                cols.push(format!("{tag}_acceleration"));
            }
        }
    }
    let towers: Vec<(usize, Series)> = r
        .tower_tops
        .iter()
        .flatten()
        .map(|t| (t.tower, tower_series(t)))
        .collect();
    for (t, series) in &towers {
        cols.extend(series.iter().map(|(name, _)| format!("tower{t}_{name}")));
    }
    let support_cols = supports::csv_series(r.support_rotations.as_deref().unwrap_or(&[]));
    cols.extend(support_cols.iter().map(|(name, _)| name.clone()));
    csv::write_row(w, cols)?;
    for i in 0..r.time.len() {
        let mut row = vec![
            r.time[i].to_string(),
            r.position.get(i).copied().unwrap_or(0.0).to_string(),
            if i < r.forced_samples {
                "forced"
            } else {
                "free"
            }
            .to_string(),
        ];
        for p in &r.points {
            if let Some(h) = &p.history {
                let at = |v: &Vec<f64>| v.get(i).copied().unwrap_or(0.0).to_string();
                row.push(at(&h.dynamic));
                row.push(at(&h.static_));
                row.push(at(&h.static_exact));
                if let Some(m) = &h.moment {
                    row.push(at(m));
                }
                if let Some(a) = &h.acceleration {
                    row.push(at(a));
                }
            }
        }
        for (_, series) in &towers {
            row.extend(
                series
                    .iter()
                    .map(|(_, v)| v.get(i).copied().unwrap_or(0.0).to_string()),
            );
        }
        row.extend(
            support_cols
                .iter()
                .map(|(_, v)| v.get(i).copied().unwrap_or(0.0).to_string()),
        );
        csv::write_row(w, row)?;
    }
    Ok(())
}

fn response_svg(bridge: &Bridge, r: &ResponseResponse) -> String {
    let panels: Vec<svg::Panel> = r
        .points
        .iter()
        .filter_map(|p| {
            let h = p.history.as_ref()?;
            Some(svg::Panel {
                title: format!(
                    "Span {}, x = {}: dynamic max {:.4e}, static max {:.4e}, delta = {:.2} %",
                    p.span, p.x, p.dynamic_max, p.static_max, p.amplification
                ),
                series: vec![
                    svg::Series {
                        label: "dynamic".into(),
                        x: r.time.clone(),
                        y: h.dynamic.clone(),
                        dashed: false,
                    },
                    svg::Series {
                        label: "static (same modes)".into(),
                        x: r.time.clone(),
                        y: h.static_.clone(),
                        dashed: true,
                    },
                ],
                vlines: vec![r.forced_duration],
                y_down: true,
                x_label: "time t [s] (dotted: load leaves the bridge)".into(),
                y_label: "deflection (down)".into(),
            })
        })
        .collect();
    // Beside them, the cable forces and the tower tops (their dynamic and static histories).
    let mut panels = panels;
    let other = |title: String, dynamic: &[f64], static_: &[f64], y_label: &str| svg::Panel {
        title,
        series: vec![
            svg::Series {
                label: "dynamic".into(),
                x: r.time.clone(),
                y: dynamic.to_vec(),
                dashed: false,
            },
            svg::Series {
                label: "static (same modes)".into(),
                x: r.time.clone(),
                y: static_.to_vec(),
                dashed: true,
            },
        ],
        vlines: vec![r.forced_duration],
        y_down: false,
        x_label: "time t [s] (dotted: load leaves the bridge)".into(),
        y_label: y_label.into(),
    };
    let cables: Vec<(String, &CableForceValuesDto)> = match &r.cable_force {
        Some(CableForceDto::Roller(c)) => vec![("Cable force H_p".into(), c)],
        Some(CableForceDto::Hinged { spans }) => spans
            .iter()
            .enumerate()
            .map(|(i, c)| (format!("Cable force H_p,{}", i + 1), c))
            .collect(),
        None => Vec::new(),
    };
    for (name, c) in cables {
        if let Some(h) = &c.history {
            panels.push(other(
                format!("{name}: max {:.4e}, min {:.4e}", c.max, c.min),
                &h.dynamic,
                &h.static_,
                "H_p [force] (tension +)",
            ));
        }
    }
    for t in r.tower_tops.iter().flatten() {
        // (The force and the base moment are the displacement times constants.)
        let d = &t.displacement;
        if let Some(h) = &d.history {
            panels.push(other(
                format!(
                    "Tower {} top displacement: max {:.4e}, min {:.4e}",
                    t.tower, d.max, d.min
                ),
                &h.dynamic,
                &h.static_,
                "top displacement [length] (+ to the right)",
            ));
        }
    }
    let supports = supports::svg_series(r.support_rotations.as_deref().unwrap_or(&[]));
    for (title, dynamic, static_, y_label) in supports {
        panels.push(other(title, dynamic, static_, y_label));
    }
    svg::figure(
        &format!(
            "{}: moving load at v = {} ({} modes)",
            bridge.name().unwrap_or("Deflection histories"),
            r.speed,
            r.modes_used
        ),
        &panels,
        1,
    )
}
