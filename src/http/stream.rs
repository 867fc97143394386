//! `Accept: application/x-ndjson` on `POST /response` and `POST /sweep`: the job's progress as
//! newline-delimited JSON, one object per line:
//!
//! * `{"progress": {"done", "total", "unit": "crossings", "elapsed_s", "eta_s"}}`, the first when
//!   the stream starts and then every [`TICK`] (a timer: also when nothing changed), and once more
//!   when the job has finished;
//! * then exactly one of `{"result": <the body the JSON response would have, byte for byte>}`
//!   and `{"error": <the problem object>}`, and the stream ends.
//!
//! The stream starts [`START_AFTER`] after the job was handed to the pool, or when the job ends,
//! whichever comes first. A job that fails before (validation, limits, 406/415, a full pool's
//! 503, and every check a job makes in its first [`START_AFTER`]) gets its ordinary problem
//! response with its status; a failure after the start, the deadline included, is an `error`
//! line. The job's future runs as a task of its own, so that its deadline fires even while the
//! client reads slowly; dropping the stream (the client went away) aborts that task, which
//! drops the job's future, which cancels the job.

use super::dto::problem::ProblemDto;
use super::dto::response::ResponseResponse;
use super::dto::sweep::{SweepResponse, SweepResultUnion};
use super::jobs::Ticket;
use super::problem::Problem;
use axum::body::{Body, Bytes};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use std::convert::Infallible;
use std::future::Future;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;
use utoipa::ToSchema;

/// The media type of the stream.
pub const NDJSON: &str = "application/x-ndjson";
/// When the stream starts at the latest (the first progress line), after the job was queued.
pub const START_AFTER: Duration = Duration::from_millis(250);
/// The interval of progress lines.
pub const TICK: Duration = Duration::from_millis(250);

/// What the counters count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ProgressUnit {
    /// Crossings: one load (a force, axles or a train) over the bridge at one speed.
    Crossings,
}

/// A job's progress.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(as = Progress)]
pub struct ProgressDto {
    /// Crossings done [-].
    pub done: u64,
    /// Crossings planned so far [-]: 0 while the job waits for a worker or computes its modes;
    /// it can grow (an envelope plans its refinements as it goes). The section study counts no
    /// crossings: its lines stay at 0 of 0 until its result.
    pub total: u64,
    /// What `done` and `total` count: `crossings`.
    pub unit: ProgressUnit,
    /// Seconds since the request was handed to the pool [s].
    pub elapsed_s: f64,
    /// Estimated seconds to go, from the rate so far [s]; absent until a crossing is done.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eta_s: Option<f64>,
}

/// A progress line.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ProgressLine {
    /// The counters now.
    pub progress: ProgressDto,
}

/// The last line of a failed stream.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ErrorLine {
    /// The problem (RFC 9457), as the ordinary error response would carry it; its `status` is
    /// the status that response would have had.
    pub error: ProblemDto,
}

/// The last line of a successful `/response` stream.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ResponseResultLine {
    /// Exactly the body of the `application/json` response.
    pub result: ResponseResponse,
}

/// The last line of a successful `/sweep` stream.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct SweepResultLine {
    /// Exactly the body of the `application/json` response.
    #[schema(value_type = SweepResultUnion)]
    pub result: SweepResponse,
}

/// One line of a `/response` stream (`application/x-ndjson`): progress lines, then one result
/// or error line.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum ResponseStreamLine {
    /// Progress.
    Progress(ProgressLine),
    /// The result.
    Result(Box<ResponseResultLine>),
    /// A failure after the stream started.
    Error(ErrorLine),
}

/// One line of a `/sweep` stream (`application/x-ndjson`): progress lines, then one result or
/// error line.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum SweepStreamLine {
    /// Progress.
    Progress(ProgressLine),
    /// The result.
    Result(Box<SweepResultLine>),
    /// A failure after the stream started.
    Error(ErrorLine),
}

/// The job's future spawned as a task, aborted when dropped.
struct Spawned(tokio::task::JoinHandle<Result<Vec<u8>, Problem>>);

impl Drop for Spawned {
    fn drop(&mut self) {
        self.0.abort();
    }
}

impl Future for Spawned {
    type Output = Result<Vec<u8>, Problem>;
    fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        Pin::new(&mut self.0).poll(cx).map(|r| {
            r.unwrap_or_else(|e| {
                tracing::error!(error = %e, "stream job was lost");
                Err(Problem::internal("the computation failed unexpectedly"))
            })
        })
    }
}

/// Runs `job` (the pool's future of a JSON body) and answers with its stream, or with its
/// problem if it fails before the stream starts.
pub async fn respond<F>(ticket: Arc<Ticket>, job: F) -> Result<Response, Problem>
where
    F: Future<Output = Result<Vec<u8>, Problem>> + Send + 'static,
{
    let mut job = Spawned(tokio::spawn(job));
    let outcome = match tokio::time::timeout(START_AFTER, &mut job).await {
        Ok(Err(p)) => return Err(p),
        Ok(Ok(body)) => Some(Ok(body)),
        Err(_) => None,
    };
    let lines = Lines {
        ticket,
        job: if outcome.is_some() { None } else { Some(job) },
        outcome,
        timer: None,
        over: false,
    };
    let stream = futures_util::stream::unfold(lines, |mut l| async move {
        let line = l.next().await?;
        Some((Ok::<Bytes, Infallible>(line), l))
    });
    let mut r = (StatusCode::OK, Body::from_stream(stream)).into_response();
    r.headers_mut()
        .insert(header::CONTENT_TYPE, HeaderValue::from_static(NDJSON));
    Ok(r)
}

/// The state of one stream.
struct Lines {
    ticket: Arc<Ticket>,
    /// The job, while it runs (dropped with the stream: that cancels it).
    job: Option<Spawned>,
    /// The job's outcome, once known and not yet written.
    outcome: Option<Result<Vec<u8>, Problem>>,
    /// The progress timer, from the first line on.
    timer: Option<tokio::time::Interval>,
    /// The last line was written.
    over: bool,
}

impl Lines {
    async fn next(&mut self) -> Option<Bytes> {
        if self.over {
            return None;
        }
        let Some(mut timer) = self.timer.take() else {
            let mut t = tokio::time::interval_at(tokio::time::Instant::now() + TICK, TICK);
            t.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
            self.timer = Some(t);
            return Some(self.progress());
        };
        if let Some(outcome) = self.outcome.take() {
            self.over = true;
            return Some(last_line(outcome));
        }
        let mut job = self.job.take()?;
        tokio::select! {
            out = &mut job => {
                // The final counts first, then the outcome.
                self.outcome = Some(out);
            }
            _ = timer.tick() => {
                self.job = Some(job);
            }
        }
        self.timer = Some(timer);
        Some(self.progress())
    }

    fn progress(&self) -> Bytes {
        let p = self.ticket.progress();
        let line = ProgressLine {
            progress: ProgressDto {
                done: p.done(),
                total: p.total(),
                unit: ProgressUnit::Crossings,
                elapsed_s: p.elapsed_s(),
                eta_s: p.eta_s().filter(|e| e.is_finite()),
            },
        };
        let mut v = serde_json::to_vec(&line).unwrap_or_else(|_| b"{}".to_vec());
        v.push(b'\n');
        Bytes::from(v)
    }
}

/// `{"result": <body>}` or `{"error": <problem>}`, with its newline.
fn last_line(outcome: Result<Vec<u8>, Problem>) -> Bytes {
    let mut v = Vec::new();
    match outcome {
        Ok(body) => {
            v.extend_from_slice(b"{\"result\":");
            v.extend_from_slice(&body);
            v.push(b'}');
        }
        Err(p) => {
            tracing::info!(status = p.status.as_u16(), detail = %p.detail, "stream ended with an error");
            let line = serde_json::json!({ "error": p.dto() });
            v = serde_json::to_vec(&line).unwrap_or_else(|_| b"{\"error\":{}}".to_vec());
        }
    }
    v.push(b'\n');
    Bytes::from(v)
}
