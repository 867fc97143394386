//! The service's configuration (its limits and pool) and its shared state.

use super::answer::OutputBudget;
use super::jobs::Jobs;
use super::metrics::Metrics;
use super::validate::Validator;
use std::sync::Arc;
use std::time::Duration;

/// Output values one answer may hold by default (see [`limits`](super::limits), which
/// estimates an answer's values before it is computed).
pub const DEFAULT_MAX_OUTPUT_VALUES: u64 = 2_000_000;

/// Server limits and pool configuration.
#[derive(Debug, Clone)]
pub struct Config {
    /// Compute workers (concurrent engine jobs).
    pub workers: usize,
    /// Jobs that may wait for a worker; beyond, 503 at once.
    pub queue: usize,
    /// Per-request deadline of a job (waiting included).
    pub deadline: Duration,
    /// Largest accepted request body in bytes.
    pub body_limit: usize,
    /// Largest number of modes one request may ask for (directly or through max_frequency).
    pub max_modes: usize,
    /// Largest number of shape values (modes x samples) one /modes response may carry.
    pub max_shape_values: usize,
    /// Largest number of modes in a moving-load superposition (/response, /sweep).
    pub max_response_modes: usize,
    /// Largest number of speeds in one sweep.
    pub max_speeds: usize,
    /// Largest estimated work of one moving-load request in core-seconds (the engine's
    /// estimate, `engine::response::cost`); `None`: the deadline times the cores one job may
    /// use (a job runs on one worker and uses rayon's pool, one thread per core, inside it).
    pub work_limit: Option<f64>,
    /// Largest answer, in output values (numbers), one request may produce (see [`limits`](super::limits)).
    pub max_output_values: u64,
    /// Bytes of answers built and not yet taken by their clients, at most (all requests).
    pub output_budget_bytes: u64,
    /// Origins allowed to call the service from a browser (CORS); empty: none.
    pub cors_allow_origins: Vec<String>,
}

impl Config {
    /// The work limit in core-seconds.
    pub fn work_limit(&self) -> f64 {
        self.work_limit.unwrap_or_else(|| {
            let cores = rayon::current_num_threads().max(1);
            self.deadline.as_secs_f64() * cores as f64
        })
    }

    /// The work limit of a computation that runs on one core (the mode solve, which is
    /// serial), in core-seconds: [`Self::work_limit`] over the cores a job may use, the
    /// deadline by default, so that what is accepted alone finishes within the deadline.
    pub fn serial_work_limit(&self) -> f64 {
        self.work_limit() / rayon::current_num_threads().max(1) as f64
    }
}

impl Default for Config {
    fn default() -> Self {
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        Config {
            workers: cores,
            queue: 2 * cores,
            deadline: Duration::from_secs(30),
            body_limit: 1 << 20,
            max_modes: 2000,
            max_shape_values: 200_000,
            max_response_modes: 500,
            max_speeds: 2001,
            work_limit: None,
            max_output_values: DEFAULT_MAX_OUTPUT_VALUES,
            output_budget_bytes: 256 << 20,
            cors_allow_origins: Vec::new(),
        }
    }
}

/// Shared state of the service.
#[derive(Debug)]
pub struct AppState {
    /// The limits.
    pub config: Config,
    /// The compute pool.
    pub jobs: Jobs,
    /// The metrics.
    pub metrics: Arc<Metrics>,
    /// Answer bytes in flight.
    pub output: OutputBudget,
    /// The checks of request bodies against the service's own OpenAPI document.
    pub validator: &'static Validator,
}

impl AppState {
    /// State for a configuration, its bodies checked by `validator` (see [`AppState::new`] for
    /// the service's own document).
    pub fn with_validator(config: Config, validator: &'static Validator) -> Arc<Self> {
        let metrics = Arc::new(Metrics::default());
        let jobs = Jobs::new(
            config.workers,
            config.queue,
            config.deadline,
            metrics.clone(),
        );
        let output = OutputBudget::new(config.output_budget_bytes, Duration::from_secs(5));
        Arc::new(AppState {
            config,
            jobs,
            metrics,
            output,
            validator,
        })
    }
}
