//! The bounded blocking pool: every engine job runs on `spawn_blocking`, at most `workers` at a
//! time (one global semaphore for all routes), with at most `queue` more waiting. When both are
//! full a job is refused at once (503 with `Retry-After`), never queued without bound.
//!
//! Every job carries a [`Ticket`]: its [`Progress`] (crossings done and planned, read by the
//! NDJSON stream) and its cancellation. A job whose request is dropped (the client went away,
//! streaming or not) or passes its deadline (504) is cancelled: the engine stops at its next
//! check and gives its worker back. Until it really returns it keeps its worker slot, so an
//! abandoned job can never make the pool run more than `workers` computations at once.

use super::metrics::{CancelReason, Metrics};
use super::problem::Problem;
use crate::engine::progress::{Progress, ProgressHandle};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};
use tokio::sync::Semaphore;

/// One job's shared state: its progress counters and whether it finished or was cancelled.
#[derive(Debug, Default)]
pub struct Ticket {
    progress: Arc<Progress>,
    finished: AtomicBool,
    cancelled: AtomicBool,
}

impl Ticket {
    /// A fresh ticket, its clock started now.
    pub fn new() -> Arc<Self> {
        Arc::new(Ticket::default())
    }
    /// The job's progress counters.
    pub fn progress(&self) -> &Progress {
        &self.progress
    }
    /// A handle on the counters for the engine's options.
    pub fn handle(&self) -> ProgressHandle {
        ProgressHandle::new(self.progress.clone())
    }
    /// Whether the job was cancelled.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::SeqCst)
    }
    /// Cancels the job unless it has finished (once; counted in the metrics).
    fn cancel(&self, reason: CancelReason, metrics: &Metrics) {
        if self.finished.load(Ordering::SeqCst) || self.cancelled.swap(true, Ordering::SeqCst) {
            return;
        }
        self.progress.cancel();
        metrics.cancelled(reason);
        tracing::info!(reason = reason.label(), "job cancelled");
    }
}

/// Cancels its job when dropped before being disarmed: the request's future was dropped.
struct CancelOnDrop<'a> {
    ticket: &'a Ticket,
    metrics: &'a Metrics,
    armed: bool,
}

impl CancelOnDrop<'_> {
    fn disarm(&mut self, then: Option<CancelReason>) {
        if let Some(r) = then {
            self.ticket.cancel(r, self.metrics);
        }
        self.armed = false;
    }
}

impl Drop for CancelOnDrop<'_> {
    fn drop(&mut self) {
        if self.armed {
            self.ticket.cancel(CancelReason::ClientGone, self.metrics);
        }
    }
}

/// The pool.
#[derive(Debug)]
pub struct Jobs {
    workers: usize,
    queue: usize,
    semaphore: Arc<Semaphore>,
    /// Jobs admitted (waiting or running).
    admitted: AtomicUsize,
    /// Jobs waiting for a worker.
    waiting: AtomicUsize,
    /// Jobs running (including abandoned ones still computing).
    running: Arc<AtomicUsize>,
    shutting_down: AtomicBool,
    deadline: Duration,
    metrics: Arc<Metrics>,
}

struct Admission<'a>(&'a Jobs);

impl Drop for Admission<'_> {
    fn drop(&mut self) {
        self.0.admitted.fetch_sub(1, Ordering::SeqCst);
    }
}

impl Jobs {
    /// A pool of `workers` (>= 1) with a wait queue of `queue` and a per-job deadline.
    pub fn new(workers: usize, queue: usize, deadline: Duration, metrics: Arc<Metrics>) -> Self {
        let workers = workers.max(1);
        Jobs {
            workers,
            queue,
            semaphore: Arc::new(Semaphore::new(workers)),
            admitted: AtomicUsize::new(0),
            waiting: AtomicUsize::new(0),
            running: Arc::new(AtomicUsize::new(0)),
            shutting_down: AtomicBool::new(false),
            deadline,
            metrics,
        }
    }
    /// Worker count.
    pub fn workers(&self) -> usize {
        self.workers
    }
    /// Queue bound.
    pub fn queue_limit(&self) -> usize {
        self.queue
    }
    /// The per-job deadline.
    pub fn deadline(&self) -> Duration {
        self.deadline
    }
    /// Jobs waiting for a worker.
    pub fn waiting(&self) -> usize {
        self.waiting.load(Ordering::SeqCst)
    }
    /// Jobs computing.
    pub fn running(&self) -> usize {
        self.running.load(Ordering::SeqCst)
    }
    /// Whether a new job would be refused now.
    pub fn saturated(&self) -> bool {
        self.admitted.load(Ordering::SeqCst) >= self.workers + self.queue
    }
    /// Refuse new jobs from now on.
    pub fn begin_shutdown(&self) {
        self.shutting_down.store(true, Ordering::SeqCst);
    }
    /// Whether shutdown has begun.
    pub fn is_shutting_down(&self) -> bool {
        self.shutting_down.load(Ordering::SeqCst)
    }

    /// Runs `f` on the pool within the deadline (with a ticket of its own).
    pub async fn run<T, F>(&self, route: &'static str, f: F) -> Result<T, Problem>
    where
        T: Send + 'static,
        F: FnOnce() -> Result<T, Problem> + Send + 'static,
    {
        self.run_with(route, Ticket::new(), f).await
    }

    /// Runs `f` on the pool within the deadline; `ticket` is the job's (its progress handle is
    /// in `f`'s options). Dropping this future, or passing the deadline, cancels the job.
    pub async fn run_with<T, F>(
        &self,
        route: &'static str,
        ticket: Arc<Ticket>,
        f: F,
    ) -> Result<T, Problem>
    where
        T: Send + 'static,
        F: FnOnce() -> Result<T, Problem> + Send + 'static,
    {
        if self.is_shutting_down() {
            self.metrics.shed(route);
            return Err(Problem::overloaded("the server is shutting down", 1));
        }
        let limit = self.workers + self.queue;
        let prev = self.admitted.fetch_add(1, Ordering::SeqCst);
        let admission = Admission(self);
        if prev >= limit {
            drop(admission);
            self.metrics.shed(route);
            return Err(Problem::overloaded(
                format!(
                    "all {} workers are busy and {} requests are waiting; retry later",
                    self.workers, self.queue
                ),
                1,
            ));
        }
        let mut guard = CancelOnDrop {
            ticket: &ticket,
            metrics: &self.metrics,
            armed: true,
        };
        let start = Instant::now();
        self.waiting.fetch_add(1, Ordering::SeqCst);
        let waiting = Waiting(self);
        let permit =
            tokio::time::timeout(self.deadline, self.semaphore.clone().acquire_owned()).await;
        drop(waiting);
        let permit = match permit {
            Ok(Ok(p)) => p,
            Ok(Err(_)) => {
                guard.disarm(None);
                return Err(Problem::overloaded("the pool is closed", 1));
            }
            Err(_) => {
                guard.disarm(Some(CancelReason::Deadline));
                self.metrics.deadline(route);
                return Err(Problem::deadline(self.deadline.as_secs_f64()));
            }
        };
        let remaining = self.deadline.saturating_sub(start.elapsed());
        let running = self.running.clone();
        let metrics = self.metrics.clone();
        let job_ticket = ticket.clone();
        running.fetch_add(1, Ordering::SeqCst);
        let handle = tokio::task::spawn_blocking(move || {
            let t0 = Instant::now();
            let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
            job_ticket.finished.store(true, Ordering::SeqCst);
            metrics.job_done(route, t0.elapsed().as_secs_f64());
            running.fetch_sub(1, Ordering::SeqCst);
            drop(permit);
            out
        });
        let result = tokio::time::timeout(remaining, handle).await;
        drop(admission);
        match result {
            Ok(Ok(Ok(r))) => {
                guard.disarm(None);
                r
            }
            Ok(Ok(Err(_panic))) => {
                guard.disarm(None);
                tracing::error!(route, "engine job panicked");
                Err(Problem::internal("the computation failed unexpectedly"))
            }
            Ok(Err(e)) => {
                guard.disarm(None);
                tracing::error!(route, error = %e, "engine job was lost");
                Err(Problem::internal("the computation failed unexpectedly"))
            }
            Err(_) => {
                guard.disarm(Some(CancelReason::Deadline));
                self.metrics.deadline(route);
                Err(Problem::deadline(self.deadline.as_secs_f64()))
            }
        }
    }
}

/// Counts a job as waiting while it waits for a worker (also when its future is dropped).
struct Waiting<'a>(&'a Jobs);

impl Drop for Waiting<'_> {
    fn drop(&mut self) {
        self.0.waiting.fetch_sub(1, Ordering::SeqCst);
    }
}
