//! The one compute pipeline of `/modes`, `/response` and `/sweep`: negotiate the
//! representation, parse the body and check it against the schema, validate the bridge, the
//! route's own checks, and only then the job on the bounded pool, its answer whole or streamed.

use super::answer::{self, Encoded};
use super::dto::bridge::BridgeDto;
use super::dto::problem::FieldProblem;
use super::jobs::Ticket;
use super::problem::{Problem, bounded};
use super::state::{AppState, Config};
use super::stream;
use super::validate::{self, Validator};
use crate::engine::progress::ProgressHandle;
use crate::model::Bridge;
use axum::body::{Body, Bytes};
use axum::extract::rejection::BytesRejection;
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
            Format::Ndjson => stream::NDJSON,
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
            stream::NDJSON => Some(Format::Ndjson),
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

/// Checks the content type, parses JSON, checks every field against the schema `schema` (of
/// `validator`'s document) and deserialises. Returns the typed value and the field problems found beyond serde (if any).
pub fn parse_body<T: DeserializeOwned>(
    validator: &Validator,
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
    let errs = validator.check(schema, &mut value);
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
pub type Checks<R> = fn(&R, Option<&Bridge>, &Value, &Config, &mut Vec<FieldProblem>);

/// The route's computation on the pool: the request, its validated bridge, the limits, the
/// representation (never `Ndjson`: a stream runs the job for `Json`) and the job's progress
/// handle (for the engine's options: counts crossings, carries cancellation); the body, whole
/// or to be streamed (see [`crate::http::answer`]).
pub type Job<R> =
    fn(&R, &Bridge, &Config, Format, &ProgressHandle) -> Result<answer::Rendered, Problem>;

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
    let (typed, value, mut errs) =
        parse_body::<R>(st.validator, schema, headers, body, st.config.body_limit)?;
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
        return stream::respond(ticket, run).await;
    }
    // Serialised and, when asked, gzip'd on the pool within the deadline, or streamed when
    // large (see `answer`).
    let gzip = answer::wants_gzip(headers);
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
                answer::mark_gzip(&mut resp);
            }
            Ok(answer::hold(resp, room))
        }
        Encoded::Stream { held, write, gzip } => {
            let need = held.saturating_add(answer::STREAM_BUFFERS);
            let room = st.output.reserve(need, left, deadline).await?;
            let body = answer::stream_body(write, gzip, start + deadline);
            let mut resp = respond_body(format, Body::new(body));
            if gzip {
                answer::mark_gzip(&mut resp);
            }
            Ok(answer::hold(resp, room))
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
