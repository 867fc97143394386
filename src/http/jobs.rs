//! The bounded blocking pool: every engine job runs on `spawn_blocking`, at most `workers` at a
//! time (one global semaphore for all routes), with at most `queue` more waiting. When both are
//! full a job is refused at once (503 with `Retry-After`), never queued without bound. A job past
//! its deadline is abandoned (504); it keeps its worker slot until it really finishes, so an
//! abandoned job can never make the pool run more than `workers` computations at once.

use super::metrics::Metrics;
use super::problem::Problem;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};
use tokio::sync::Semaphore;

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

    /// Runs `f` on the pool within the deadline.
    pub async fn run<T, F>(&self, route: &'static str, f: F) -> Result<T, Problem>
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
        let start = Instant::now();
        self.waiting.fetch_add(1, Ordering::SeqCst);
        let permit =
            tokio::time::timeout(self.deadline, self.semaphore.clone().acquire_owned()).await;
        self.waiting.fetch_sub(1, Ordering::SeqCst);
        let permit = match permit {
            Ok(Ok(p)) => p,
            Ok(Err(_)) => return Err(Problem::overloaded("the pool is closed", 1)),
            Err(_) => {
                self.metrics.deadline(route);
                return Err(Problem::deadline(self.deadline.as_secs_f64()));
            }
        };
        let remaining = self.deadline.saturating_sub(start.elapsed());
        let running = self.running.clone();
        let metrics = self.metrics.clone();
        running.fetch_add(1, Ordering::SeqCst);
        let handle = tokio::task::spawn_blocking(move || {
            let t0 = Instant::now();
            let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
            metrics.job_done(route, t0.elapsed().as_secs_f64());
            running.fetch_sub(1, Ordering::SeqCst);
            drop(permit);
            out
        });
        let result = tokio::time::timeout(remaining, handle).await;
        drop(admission);
        match result {
            Ok(Ok(Ok(r))) => r,
            Ok(Ok(Err(_panic))) => {
                tracing::error!(route, "engine job panicked");
                Err(Problem::internal("the computation failed unexpectedly"))
            }
            Ok(Err(e)) => {
                tracing::error!(route, error = %e, "engine job was lost");
                Err(Problem::internal("the computation failed unexpectedly"))
            }
            Err(_) => {
                self.metrics.deadline(route);
                Err(Problem::deadline(self.deadline.as_secs_f64()))
            }
        }
    }
}
