//! One small function per route: parse -> validate -> run on the pool -> render.

use crate::http::AppState;
use crate::http::answer::{Encoded, Rendered};
use crate::http::dto::bridge::*;
use crate::http::jobs::Ticket;
use crate::http::problem::{Problem, bounded};
use crate::http::render::csv::Csv;
use crate::http::render::svg;
use crate::http::validate;
use crate::engine::progress::ProgressHandle;
use crate::engine::{self, ModeLimit, ModesError};
use crate::model::{Bridge, Theory};
use axum::body::{Body, Bytes};
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, RawQuery, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::de::DeserializeOwned;
use serde_json::Value;
use std::sync::Arc;

// ---------------------------------------------------------------------------------------------
// Parsing and negotiation
// ---------------------------------------------------------------------------------------------

/// A representation of a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `application/json`.
    Json,
    /// `image/svg+xml`.
    Svg,
    /// `text/csv`.
    Csv,
    /// `application/x-ndjson`: progress lines, then the JSON result (`Accept` only).
    Ndjson,
}

impl Format {
    fn media(self) -> &'static str {
        match self {
            Format::Json => "application/json",
            Format::Svg => "image/svg+xml",
            Format::Csv => "text/csv; charset=utf-8",
            Format::Ndjson => crate::http::stream::NDJSON,
        }
    }
    fn name(self) -> &'static str {
        match self {
            Format::Json => "json",
            Format::Svg => "svg",
            Format::Csv => "csv",
            Format::Ndjson => "ndjson",
        }
    }
}

/// Picks the representation from `?format=` (wins) or `Accept`.
pub fn negotiate(
    query: Option<&str>,
    headers: &HeaderMap,
    allowed: &[Format],
) -> Result<Format, Problem> {
    // The stream is asked for with `Accept` only, never with `?format=`.
    let queryable = || allowed.iter().filter(|f| **f != Format::Ndjson);
    let names = || queryable().map(|f| f.name()).collect::<Vec<_>>().join(", ");
    if let Some(q) = query {
        let mut chosen = None;
        for pair in q.split('&').filter(|p| !p.is_empty()) {
            let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
            if k != "format" {
                return Err(Problem::new(
                    StatusCode::BAD_REQUEST,
                    "bad-query",
                    "Bad query",
                    format!(
                        "unknown query parameter `{}`; the only one is `format` ({})",
                        bounded(k),
                        names()
                    ),
                ));
            }
            let f = queryable()
                .find(|f| f.name() == v)
                .copied()
                .ok_or_else(|| {
                    Problem::new(
                        StatusCode::BAD_REQUEST,
                        "bad-query",
                        "Bad query",
                        format!("format must be one of {}, got `{}`", names(), bounded(v)),
                    )
                })?;
            chosen = Some(f);
        }
        if let Some(f) = chosen {
            return Ok(f);
        }
    }
    let accept = headers
        .get_all(header::ACCEPT)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .collect::<Vec<_>>()
        .join(",");
    if accept.trim().is_empty() {
        return Ok(Format::Json);
    }
    let mut items: Vec<(f64, usize, String)> = Vec::new();
    for (i, item) in accept.split(',').enumerate() {
        let mut parts = item.split(';');
        let media = parts.next().unwrap_or("").trim().to_ascii_lowercase();
        let mut q = 1.0;
        for p in parts {
            if let Some(v) = p.trim().strip_prefix("q=") {
                q = v.trim().parse().unwrap_or(0.0);
            }
        }
        if !media.is_empty() && q > 0.0 {
            items.push((q, i, media));
        }
    }
    items.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    for (_, _, media) in &items {
        let f = match media.as_str() {
            "application/json" | "application/problem+json" | "application/*" | "*/*" => {
                Some(Format::Json)
            }
            "image/svg+xml" | "image/*" => Some(Format::Svg),
            "text/csv" | "text/*" => Some(Format::Csv),
            crate::http::stream::NDJSON => Some(Format::Ndjson),
            _ => None,
        };
        if let Some(f) = f
            && allowed.contains(&f)
        {
            return Ok(f);
        }
    }
    Err(Problem::not_acceptable(format!(
        "this route offers {}; Accept was `{}`",
        allowed
            .iter()
            .map(|f| f.media())
            .collect::<Vec<_>>()
            .join(", "),
        bounded(&accept)
    )))
}

/// Checks the content type, parses JSON, checks every field against the schema `schema` and
/// deserialises. Returns the typed value and the field problems found beyond serde (if any).
pub fn parse_body<T: DeserializeOwned>(
    schema: &str,
    headers: &HeaderMap,
    body: Result<Bytes, BytesRejection>,
    limit: usize,
) -> Result<(Option<T>, Value, Vec<FieldProblem>), Problem> {
    let ct = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok());
    let is_json = ct.is_some_and(|ct| {
        let m = ct
            .split(';')
            .next()
            .unwrap_or("")
            .trim()
            .to_ascii_lowercase();
        m == "application/json" || (m.starts_with("application/") && m.ends_with("+json"))
    });
    if !is_json {
        return Err(Problem::unsupported_media(format!(
            "send the body as application/json; got {}",
            ct.map_or("no Content-Type".to_string(), |c| format!(
                "Content-Type `{}`",
                bounded(c)
            ))
        )));
    }
    let bytes = body.map_err(|e| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            Problem::too_large(limit)
        } else {
            Problem::malformed(format!("the body could not be read: {}", e.body_text()))
        }
    })?;
    if bytes.len() > limit {
        return Err(Problem::too_large(limit));
    }
    let mut value: Value = serde_json::from_slice(&bytes).map_err(|e| {
        // serde_json's text already ends with the position: "... at line 1 column 9".
        Problem::malformed(e.to_string())
    })?;
    // Also rewrites `2.0` as `2` where the schema asks for an integer.
    let errs = validate::check(schema, &mut value);
    let typed = match serde_json::from_value::<T>(value.clone()) {
        Ok(t) => Some(t),
        Err(e) if errs.is_empty() => {
            return Err(Problem::validation(vec![FieldProblem {
                pointer: String::new(),
                detail: e.to_string(),
            }]));
        }
        Err(_) => None,
    };
    Ok((typed, value, errs))
}

/// Builds and validates the bridge at `/bridge` of a request (merging with earlier problems).
pub fn bridge_of(
    value: &Value,
    typed: Option<&BridgeDto>,
    errs: &mut Vec<FieldProblem>,
) -> Option<Bridge> {
    let dto = match typed {
        Some(b) => Some(b.clone()),
        None => value
            .get("bridge")
            .and_then(|b| serde_json::from_value::<BridgeDto>(b.clone()).ok()),
    }?;
    match Bridge::new((&dto).into()) {
        Ok(b) => Some(b),
        Err(e) => {
            let more: Vec<FieldProblem> = e
                .prefixed("/bridge")
                .0
                .into_iter()
                .map(|f| FieldProblem {
                    pointer: f.pointer,
                    detail: f.detail,
                })
                .collect();
            *errs = validate::merge(std::mem::take(errs), more);
            None
        }
    }
}

/// A compute route for the common pipeline: where it is, what it accepts and what it runs.
pub struct Endpoint<R> {
    /// Its path, for the pool's metrics.
    pub route: &'static str,
    /// The OpenAPI schema its body is checked against.
    pub schema: &'static str,
    /// The representations it offers, the default first.
    pub formats: &'static [Format],
    /// The bridge of a request.
    pub bridge: fn(&R) -> &BridgeDto,
    /// Its own cross-field checks.
    pub checks: Checks<R>,
    /// Its computation.
    pub job: Job<R>,
}

/// The route's own cross-field checks: the typed request, its bridge if valid, the raw body,
/// the limits; problems are appended.
pub type Checks<R> = fn(&R, Option<&Bridge>, &Value, &crate::http::Config, &mut Vec<FieldProblem>);

/// The route's computation on the pool: the request, its validated bridge, the limits, the
/// representation (never `Ndjson`: a stream runs the job for `Json`) and the job's progress
/// handle (for the engine's options: counts crossings, carries cancellation); the body, whole
/// or to be streamed (see [`crate::http::answer`]).
pub type Job<R> = fn(
    &R,
    &Bridge,
    &crate::http::Config,
    Format,
    &ProgressHandle,
) -> Result<crate::http::answer::Rendered, Problem>;

/// The one pipeline of every compute route: negotiate the representation, parse the body and
/// check it against the schema, validate the bridge (every model rule), the route's own checks,
/// and only then the job on the bounded pool. Every problem of a request is listed at once.
/// With `Accept: application/x-ndjson` the job's result comes as a stream (see
/// [`crate::http::stream`]). Dropping this future (the client went away) cancels the job.
pub async fn compute<R: DeserializeOwned + Send + 'static>(
    st: &Arc<AppState>,
    ep: Endpoint<R>,
    query: Option<&str>,
    headers: &HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, Problem> {
    let Endpoint {
        route,
        schema,
        formats,
        bridge: bridge_dto,
        checks,
        job,
    } = ep;
    let start = std::time::Instant::now();
    let format = negotiate(query, headers, formats)?;
    let (typed, value, mut errs) = parse_body::<R>(schema, headers, body, st.config.body_limit)?;
    let bridge = bridge_of(&value, typed.as_ref().map(bridge_dto), &mut errs);
    let limits = st.config.clone();
    if let Some(req) = &typed {
        // The route's checks repeat some rules the schema states (a load's kind, a sweep's
        // job): one problem per field, the schema's first.
        let mut more = Vec::new();
        checks(req, bridge.as_ref(), &value, &limits, &mut more);
        let found = errs.len();
        for e in more {
            if !errs[..found].iter().any(|x| x.pointer == e.pointer) {
                errs.push(e);
            }
        }
    }
    if !errs.is_empty() {
        return Err(Problem::validation(errs));
    }
    let (Some(req), Some(bridge)) = (typed, bridge) else {
        return Err(Problem::internal("validation passed without a request"));
    };
    let ticket = Ticket::new();
    let progress = ticket.handle();
    if format == Format::Ndjson {
        let st = st.clone();
        let t = ticket.clone();
        let run = async move {
            st.jobs
                .run_with(route, t, move || {
                    job(&req, &bridge, &limits, Format::Json, &progress)?
                        .into_bytes()
                        .map_err(|e| Problem::internal(e.to_string()))
                })
                .await
        };
        return crate::http::stream::respond(ticket, run).await;
    }
    // Serialised and, when asked, gzip'd on the pool within the deadline, or streamed when
    // large (see `answer`).
    let gzip = crate::http::answer::wants_gzip(headers);
    let encoded = st
        .jobs
        .run_with(route, ticket, move || {
            job(&req, &bridge, &limits, format, &progress).map(|r| r.encode(gzip))
        })
        .await?;
    let deadline = st.jobs.deadline();
    let left = deadline.saturating_sub(start.elapsed());
    match encoded {
        Encoded::Whole { body, gzipped } => {
            let room = st.output.reserve(body.len(), left, deadline).await?;
            let mut resp = respond(format, body);
            if gzipped {
                crate::http::answer::mark_gzip(&mut resp);
            }
            Ok(crate::http::answer::hold(resp, room))
        }
        Encoded::Stream { held, write, gzip } => {
            let need = held.saturating_add(crate::http::answer::STREAM_BUFFERS);
            let room = st.output.reserve(need, left, deadline).await?;
            let body = crate::http::answer::stream_body(write, gzip, start + deadline);
            let mut resp = respond_body(format, Body::new(body));
            if gzip {
                crate::http::answer::mark_gzip(&mut resp);
            }
            Ok(crate::http::answer::hold(resp, room))
        }
    }
}

/// A 200 in the negotiated representation.
pub fn respond(format: Format, body: Vec<u8>) -> Response {
    respond_body(format, Body::from(body))
}

/// A 200 in the negotiated representation, of any body.
pub fn respond_body(format: Format, body: Body) -> Response {
    let mut r = (StatusCode::OK, body).into_response();
    r.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static(format.media()),
    );
    r
}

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

// ---------------------------------------------------------------------------------------------
// Health, readiness, metrics
// ---------------------------------------------------------------------------------------------

/// Liveness.
///
/// The process answers: 200 as long as it runs, in milliseconds even while the compute pool is
/// full (a liveness probe; readiness is `/readyz`).
#[utoipa::path(get, path = "/healthz", tag = "operations", operation_id = "getHealth",
    responses((status = 200, description = "Alive", body = Health)))]
pub async fn healthz() -> axum::Json<Health> {
    axum::Json(Health {
        status: "ok".to_string(),
    })
}

/// Readiness.
///
/// 200 when a new job would be taken; 503 (a problem, with `Retry-After`) while shutting down
/// or while the compute pool and its queue are full.
#[utoipa::path(get, path = "/readyz", tag = "operations", operation_id = "getReadiness",
    responses(
        (status = 200, description = "Ready", body = Health),
        (status = 503, description = "Shutting down or saturated", body = ProblemDto,
            content_type = "application/problem+json")))]
pub async fn readyz(State(st): State<Arc<AppState>>) -> Result<axum::Json<Health>, Problem> {
    if st.jobs.is_shutting_down() {
        return Err(Problem::overloaded(
            "shutting_down: the server is shutting down",
            1,
        ));
    }
    if st.jobs.saturated() {
        return Err(Problem::overloaded(
            "saturated: the compute pool and its queue are full",
            1,
        ));
    }
    Ok(axum::Json(Health {
        status: "ok".to_string(),
    }))
}

/// Prometheus metrics.
///
/// The Prometheus text exposition format 0.0.4: requests by route and status, latency and job
/// histograms, the pool's queue and workers, shed and cancelled jobs, connections, answer bytes
/// in flight.
#[utoipa::path(get, path = "/metrics", tag = "operations", operation_id = "getMetrics",
    responses((status = 200, description = "Prometheus text", body = String,
        content_type = "text/plain; version=0.0.4; charset=utf-8")))]
pub async fn metrics(State(st): State<Arc<AppState>>) -> Response {
    let j = &st.jobs;
    let ready = !j.is_shutting_down() && !j.saturated();
    let mut text = st.metrics.render(
        j.workers(),
        j.running(),
        j.waiting(),
        j.queue_limit(),
        ready,
    );
    text.push_str(&st.output.exposition());
    let mut r = text.into_response();
    r.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/plain; version=0.0.4; charset=utf-8"),
    );
    r
}

// ---------------------------------------------------------------------------------------------
// OpenAPI and examples
// ---------------------------------------------------------------------------------------------

/// This OpenAPI document.
///
/// The committed OpenAPI 3.1 document (`openapi/openapi.json`), byte for byte: the one the
/// code generates (a test fails when they differ).
#[utoipa::path(get, path = "/openapi.json", tag = "documentation", operation_id = "getOpenApi",
    responses((status = 200, description = "The OpenAPI document", body = Object)))]
pub async fn openapi_json() -> Response {
    let mut r = crate::http::openapi::COMMITTED.into_response();
    r.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    r
}

/// The built-in examples.
///
/// Ready request bodies: the Innoshima bridge in Table 3's six variants for `/modes`, a
/// moving load for `/response`, and the delta-alpha sweep, the section study and two HSLM
/// envelopes for `/sweep`. Each names its route.
#[utoipa::path(get, path = "/examples", tag = "examples", operation_id = "listExamples",
    responses((status = 200, description = "The examples", body = ExampleList)))]
pub async fn examples_list() -> axum::Json<ExampleList> {
    axum::Json(ExampleList {
        examples: crate::http::examples::all()
            .iter()
            .map(|e| ExampleSummary {
                name: e.name.to_string(),
                description: e.description.to_string(),
                route: e.route.to_string(),
            })
            .collect(),
    })
}

/// One problem type.
///
/// What a problem's `type` (`/problems/{type}`) means: its title, statuses and description.
#[utoipa::path(get, path = "/problems/{type}", tag = "documentation", operation_id = "getProblemType",
    params(("type" = String, Path, description = "The last segment of a problem's `type`, e.g. `validation`")),
    responses(
        (status = 200, description = "The problem type", body = ProblemTypeDoc),
        (status = 404, description = "No such problem type", body = ProblemDto,
            content_type = "application/problem+json")))]
pub async fn problem_type_get(
    Path(slug): Path<String>,
) -> Result<axum::Json<ProblemTypeDoc>, Problem> {
    use crate::http::problem::{PROBLEM_TYPES, TYPE_BASE, problem_type};
    problem_type(&slug)
        .map(|t| {
            axum::Json(ProblemTypeDoc {
                type_: format!("{TYPE_BASE}{}", t.slug),
                title: t.title.to_string(),
                statuses: t.statuses.to_vec(),
                description: t.description.to_string(),
            })
        })
        .ok_or_else(|| {
            let names: Vec<&str> = PROBLEM_TYPES.iter().map(|t| t.slug).collect();
            Problem::not_found(format!(
                "no problem type `{}`; there are: {}",
                bounded(&slug),
                names.join(", ")
            ))
        })
}

/// One example.
///
/// A ready body for the route it names: POST it back as is.
#[utoipa::path(get, path = "/examples/{name}", tag = "examples", operation_id = "getExample",
    params(("name" = String, Path, description = "Example name, e.g. `innoshima-hinged-hinged-n`")),
    responses(
        (status = 200, description = "A ready request body for the route the example names (a ModesRequest, ResponseRequest or SweepRequest)", body = Object),
        (status = 404, description = "No such example", body = ProblemDto,
            content_type = "application/problem+json")))]
pub async fn example_get(Path(name): Path<String>) -> Result<axum::Json<Value>, Problem> {
    crate::http::examples::get(&name)
        .map(|e| axum::Json(e.body.clone()))
        .ok_or_else(|| {
            let names: Vec<&str> = crate::http::examples::all().iter().map(|e| e.name).collect();
            Problem::not_found(format!(
                "no example `{}`; there are: {}",
                bounded(&name),
                names.join(", ")
            ))
        })
}

// ---------------------------------------------------------------------------------------------
// POST /modes
// ---------------------------------------------------------------------------------------------

/// Natural modes of a bridge.
///
/// Every mode in the range, with shapes, cable forces, modal masses, symmetry and groups of
/// equal frequency, and the count that proves the list complete. What the schema cannot state
/// (towers and cable segments counted against the spans, a buckling tower, a mode count over
/// the server's limit) is a 422 naming the field.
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
    limits: &crate::http::Config,
    errs: &mut Vec<FieldProblem>,
) {
    if req.max_modes.is_none() && req.max_frequency.is_none() {
        errs.push(FieldProblem {
            pointer: "/max_modes".into(),
            detail: "give max_modes or max_frequency (or both)".into(),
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

/// Field problems of requested points.
pub fn check_points(bridge: &Bridge, points: &[PointDto], at: &str) -> Vec<FieldProblem> {
    let n = bridge.spans().len();
    let mut errs = Vec::new();
    for (i, p) in points.iter().enumerate() {
        if p.span < 1 || p.span > n {
            errs.push(FieldProblem {
                pointer: format!("{at}/{i}/span"),
                detail: format!("must be a span number 1..={n}, got {}", p.span),
            });
            continue;
        }
        let l = bridge.spans()[p.span - 1].length;
        if !(p.x >= 0.0 && p.x <= l) {
            errs.push(FieldProblem {
                pointer: format!("{at}/{i}/x"),
                detail: format!("must be within 0..={l} (span {}), got {}", p.span, p.x),
            });
        }
    }
    errs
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

/// Circular frequency for a limit in Hz.
fn omega_of(hz: f64) -> f64 {
    2.0 * std::f64::consts::PI * hz
}

/// A cheap lower bound of the number of modes below `omega` (rad/s): per span, the simply
/// supported frequencies of a Bernoulli-Euler beam under the cable's tension,
/// `m omega_k^2 = E I k^4 + H_w k^2` with `k = j pi / L`, lie above the Timoshenko girder's, and
/// the cable forces and tower couplings move the count by at most one per constraint.
pub fn mode_count_lower_bound(bridge: &Bridge, omega: f64) -> f64 {
    let h = bridge.cable_tension();
    let mut total = 0.0;
    for (i, s) in bridge.spans().iter().enumerate() {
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
    limits: &crate::http::Config,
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
    limits: &crate::http::Config,
    format: Format,
    progress: &ProgressHandle,
) -> Result<Rendered, Problem> {
    let theory: Theory = req.theory.into();
    let solver = engine::modes::Solver::new(bridge, theory).with_progress(progress.clone());
    let samples = samples_of(bridge, req);
    let frequency = crate::http::cutoff::resolve(&solver, req.max_frequency, limits.serial_work_limit())?;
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
                moment.push(c * scale);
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
        mode_cutoff: crate::http::cutoff::report(frequency, req.max_modes, &spectrum.modes),
        samples: Samples {
            span: samples.iter().map(|s| s.0 + 1).collect(),
            x: samples.iter().map(|s| s.1).collect(),
        },
        modes,
        counts,
        count_method: spectrum.count_method.to_string(),
        warnings: bridge.warnings().to_vec(),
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
shape unit squared]).";

fn modes_csv(r: &ModesResponse) -> String {
    let mut c = Csv::with_header(&[
        "order",
        "omega_rad_s",
        "frequency_hz",
        "period_s",
        "symmetry",
        "family_order",
        "group",
        "modal_mass",
    ]);
    for m in &r.modes {
        c.row([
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
        ]);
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
    svg::figure(&title, &panels, 2)
}
