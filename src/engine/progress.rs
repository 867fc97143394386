//! Progress and cooperative cancellation of long engine jobs.
//!
//! A caller (the HTTP layer, a batch run) creates a [`Progress`], hands a [`ProgressHandle`] to
//! the engine through its options and keeps a clone: the engine counts finished units of work
//! (crossings: one load over the bridge at one speed) and checks for cancellation between
//! units and inside long loops, so a cancelled job returns [`Cancelled`] promptly and gives its
//! worker back.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

/// The job was cancelled by its caller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the computation was cancelled")]
pub struct Cancelled;

/// Shared counters of one job.
#[derive(Debug)]
pub struct Progress {
    done: AtomicU64,
    total: AtomicU64,
    cancelled: AtomicBool,
    /// Cancellation checks made so far.
    checks: AtomicU64,
    /// Cancel at this check (1-based); 0: never.
    cancel_at: AtomicU64,
    started: Instant,
}

impl Default for Progress {
    fn default() -> Self {
        Progress {
            done: AtomicU64::new(0),
            total: AtomicU64::new(0),
            cancelled: AtomicBool::new(false),
            checks: AtomicU64::new(0),
            cancel_at: AtomicU64::new(0),
            started: Instant::now(),
        }
    }
}

impl Progress {
    /// A fresh counter (nothing done, nothing planned), its clock started now.
    pub fn new() -> Self {
        Self::default()
    }
    /// Adds `n` planned units (crossings).
    pub fn plan(&self, n: u64) {
        self.total.fetch_add(n, Ordering::Relaxed);
    }
    /// Marks `n` units done.
    pub fn advance(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
    }
    /// Units done so far.
    pub fn done(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }
    /// Units planned so far (grows when a job plans a further stage, e.g. refinement).
    pub fn total(&self) -> u64 {
        self.total.load(Ordering::Relaxed)
    }
    /// Seconds since the counter was created.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }
    /// Estimated seconds to go, from the rate so far (`None` before the first unit is done).
    pub fn eta_s(&self) -> Option<f64> {
        let (d, t) = (self.done(), self.total());
        (d > 0).then(|| self.elapsed_s() * (t.saturating_sub(d)) as f64 / d as f64)
    }
    /// Asks the job to stop at its next check.
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }
    /// Whether cancellation was asked for.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }
    /// Cancellation checks the job has made so far (through [`ProgressHandle::check`]): how
    /// finely it can be interrupted, counted rather than timed.
    pub fn checks(&self) -> u64 {
        self.checks.load(Ordering::Relaxed)
    }
    /// Cancels the job at its `n`-th check (1-based), as if its caller had cancelled it just
    /// before: a cancellation at a chosen point of the computation, reproducible where one
    /// from another thread would race (for tests, and for reproducing a report).
    pub fn cancel_at_check(&self, n: u64) {
        self.cancel_at.store(n, Ordering::Relaxed);
    }
    /// Counts one check; `true` if the job is to stop.
    fn checked(&self) -> bool {
        let n = self.checks.fetch_add(1, Ordering::Relaxed) + 1;
        let at = self.cancel_at.load(Ordering::Relaxed);
        if at != 0 && n >= at {
            self.cancel();
        }
        self.is_cancelled()
    }
}

/// An optional shared [`Progress`], carried in engine options. Two handles always compare
/// equal: progress is not part of what a computation means.
#[derive(Debug, Clone, Default)]
pub struct ProgressHandle(Option<Arc<Progress>>);

impl PartialEq for ProgressHandle {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl ProgressHandle {
    /// A handle on `p`.
    pub fn new(p: Arc<Progress>) -> Self {
        ProgressHandle(Some(p))
    }
    /// `Err(Cancelled)` once cancellation was asked for.
    pub fn check(&self) -> Result<(), Cancelled> {
        match &self.0 {
            Some(p) if p.checked() => Err(Cancelled),
            _ => Ok(()),
        }
    }
    /// Adds `n` planned units.
    pub fn plan(&self, n: u64) {
        if let Some(p) = &self.0 {
            p.plan(n);
        }
    }
    /// Marks `n` units done.
    pub fn advance(&self, n: u64) {
        if let Some(p) = &self.0 {
            p.advance(n);
        }
    }
}
