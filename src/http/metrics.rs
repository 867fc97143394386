//! Prometheus text exposition, hand-rolled: request counts by route and status, request latency
//! histograms by route, job durations by route, shed and timed-out requests, cancelled jobs,
//! pool gauges.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// Why a job was cancelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CancelReason {
    /// Its request went away (the client disconnected, streaming or not).
    ClientGone,
    /// It passed its deadline.
    Deadline,
}

impl CancelReason {
    /// The metric label value.
    pub fn label(self) -> &'static str {
        match self {
            CancelReason::ClientGone => "client_gone",
            CancelReason::Deadline => "deadline",
        }
    }
}

/// Histogram bucket bounds in seconds.
const BUCKETS: [f64; 14] = [
    0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0,
];

#[derive(Debug, Default, Clone)]
struct Histogram {
    counts: [u64; BUCKETS.len()],
    sum: f64,
    count: u64,
}

impl Histogram {
    fn observe(&mut self, v: f64) {
        for (i, b) in BUCKETS.iter().enumerate() {
            if v <= *b {
                self.counts[i] += 1;
            }
        }
        self.sum += v;
        self.count += 1;
    }
    fn render(&self, out: &mut String, name: &str, labels: &str) {
        for (i, b) in BUCKETS.iter().enumerate() {
            let _ = writeln!(
                out,
                "{name}_bucket{{{labels},le=\"{b}\"}} {}",
                self.counts[i]
            );
        }
        let _ = writeln!(out, "{name}_bucket{{{labels},le=\"+Inf\"}} {}", self.count);
        let _ = writeln!(out, "{name}_sum{{{labels}}} {}", self.sum);
        let _ = writeln!(out, "{name}_count{{{labels}}} {}", self.count);
    }
}

#[derive(Debug, Default)]
struct Inner {
    requests: BTreeMap<(String, String, u16), u64>,
    latency: BTreeMap<String, Histogram>,
    jobs: BTreeMap<String, Histogram>,
    shed: BTreeMap<String, u64>,
    deadline: BTreeMap<String, u64>,
}

/// The method label of a request: one of the standard methods, or `other` (a client chooses
/// the method, so recording it verbatim would let it add series without bound).
pub fn method_label(m: &axum::http::Method) -> &'static str {
    use axum::http::Method;
    const KNOWN: [(Method, &str); 9] = [
        (Method::GET, "GET"),
        (Method::HEAD, "HEAD"),
        (Method::POST, "POST"),
        (Method::PUT, "PUT"),
        (Method::DELETE, "DELETE"),
        (Method::OPTIONS, "OPTIONS"),
        (Method::PATCH, "PATCH"),
        (Method::TRACE, "TRACE"),
        (Method::CONNECT, "CONNECT"),
    ];
    KNOWN
        .iter()
        .find(|(k, _)| k == m)
        .map_or("other", |(_, name)| name)
}

/// The service's metrics.
#[derive(Debug, Default)]
pub struct Metrics {
    inner: Mutex<Inner>,
    cancelled_client_gone: AtomicU64,
    cancelled_deadline: AtomicU64,
    connections: Connections,
}

/// Connection counters (atomics: touched on every accept and close).
#[derive(Debug, Default)]
struct Connections {
    open: AtomicU64,
    refused: AtomicU64,
    timed_out: AtomicU64,
}

impl Metrics {
    fn with<R>(&self, f: impl FnOnce(&mut Inner) -> R) -> R {
        let mut g = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut g)
    }
    /// A connection accepted and served.
    pub fn connection_opened(&self) {
        self.connections.open.fetch_add(1, Ordering::Relaxed);
    }
    /// A served connection closed.
    pub fn connection_closed(&self) {
        self.connections.open.fetch_sub(1, Ordering::Relaxed);
    }
    /// A connection refused because the connection cap was reached.
    pub fn connection_refused(&self) {
        self.connections.refused.fetch_add(1, Ordering::Relaxed);
    }
    /// A connection closed by a header-read, idle or write timeout.
    pub fn connection_timed_out(&self) {
        self.connections.timed_out.fetch_add(1, Ordering::Relaxed);
    }

    /// One answered request.
    pub fn request(&self, method: &str, route: &str, status: u16, seconds: f64) {
        self.with(|m| {
            *m.requests
                .entry((method.to_string(), route.to_string(), status))
                .or_default() += 1;
            m.latency
                .entry(route.to_string())
                .or_default()
                .observe(seconds);
        });
    }
    /// One finished engine job.
    pub fn job_done(&self, route: &str, seconds: f64) {
        self.with(|m| {
            m.jobs
                .entry(route.to_string())
                .or_default()
                .observe(seconds)
        });
    }
    /// One request refused because the pool was full (or shutting down).
    pub fn shed(&self, route: &str) {
        self.with(|m| *m.shed.entry(route.to_string()).or_default() += 1);
    }
    /// One request past its deadline.
    pub fn deadline(&self, route: &str) {
        self.with(|m| *m.deadline.entry(route.to_string()).or_default() += 1);
    }

    /// One job cancelled before it finished (waiting or running).
    pub fn cancelled(&self, reason: CancelReason) {
        match reason {
            CancelReason::ClientGone => &self.cancelled_client_gone,
            CancelReason::Deadline => &self.cancelled_deadline,
        }
        .fetch_add(1, Ordering::Relaxed);
    }
    /// Jobs cancelled so far for `reason`.
    pub fn cancelled_count(&self, reason: CancelReason) -> u64 {
        match reason {
            CancelReason::ClientGone => &self.cancelled_client_gone,
            CancelReason::Deadline => &self.cancelled_deadline,
        }
        .load(Ordering::Relaxed)
    }

    /// The exposition text, with the pool gauges given.
    pub fn render(
        &self,
        workers: usize,
        running: usize,
        waiting: usize,
        queue_limit: usize,
        ready: bool,
    ) -> String {
        let mut out = String::new();
        self.with(|m| {
            out.push_str("# HELP bridge_http_requests_total Requests answered, by method, route and status.\n");
            out.push_str("# TYPE bridge_http_requests_total counter\n");
            for ((method, route, status), n) in &m.requests {
                let _ = writeln!(
                    out,
                    "bridge_http_requests_total{{method=\"{method}\",route=\"{route}\",status=\"{status}\"}} {n}"
                );
            }
            out.push_str("# HELP bridge_http_request_duration_seconds Request latency, by route.\n");
            out.push_str("# TYPE bridge_http_request_duration_seconds histogram\n");
            for (route, h) in &m.latency {
                h.render(&mut out, "bridge_http_request_duration_seconds", &format!("route=\"{route}\""));
            }
            out.push_str("# HELP bridge_job_duration_seconds Engine job duration on the pool, by route.\n");
            out.push_str("# TYPE bridge_job_duration_seconds histogram\n");
            for (route, h) in &m.jobs {
                h.render(&mut out, "bridge_job_duration_seconds", &format!("route=\"{route}\""));
            }
            out.push_str("# HELP bridge_shed_requests_total Requests refused with 503 because the pool was full.\n");
            out.push_str("# TYPE bridge_shed_requests_total counter\n");
            for (route, n) in &m.shed {
                let _ = writeln!(out, "bridge_shed_requests_total{{route=\"{route}\"}} {n}");
            }
            out.push_str("# HELP bridge_deadline_exceeded_total Requests answered 504 past their deadline.\n");
            out.push_str("# TYPE bridge_deadline_exceeded_total counter\n");
            for (route, n) in &m.deadline {
                let _ = writeln!(out, "bridge_deadline_exceeded_total{{route=\"{route}\"}} {n}");
            }
        });
        let gauges = [
            ("bridge_pool_workers", "Size of the compute pool.", workers),
            ("bridge_pool_running", "Jobs computing now.", running),
            (
                "bridge_pool_queue_depth",
                "Jobs waiting for a worker.",
                waiting,
            ),
            (
                "bridge_pool_queue_limit",
                "Bound of the wait queue.",
                queue_limit,
            ),
            (
                "bridge_ready",
                "1 when ready to take work.",
                usize::from(ready),
            ),
        ];
        for (name, help, v) in gauges {
            let _ = writeln!(out, "# HELP {name} {help}\n# TYPE {name} gauge\n{name} {v}");
        }
        out.push_str(
            "# HELP bridge_jobs_cancelled_total Engine jobs cancelled before they finished (waiting or \
             running), by reason: the client went away, or the deadline passed.\n",
        );
        out.push_str("# TYPE bridge_jobs_cancelled_total counter\n");
        for reason in [CancelReason::ClientGone, CancelReason::Deadline] {
            let _ = writeln!(
                out,
                "bridge_jobs_cancelled_total{{reason=\"{}\"}} {}",
                reason.label(),
                self.cancelled_count(reason)
            );
        }
        let c = &self.connections;
        let conns = [
            (
                "bridge_connections_open",
                "gauge",
                "Connections open now.",
                c.open.load(Ordering::Relaxed),
            ),
            (
                "bridge_connections_refused_total",
                "counter",
                "Connections refused at the connection cap.",
                c.refused.load(Ordering::Relaxed),
            ),
            (
                "bridge_connections_timed_out_total",
                "counter",
                "Connections closed by the header-read, idle or write timeout.",
                c.timed_out.load(Ordering::Relaxed),
            ),
        ];
        for (name, kind, help, v) in conns {
            let _ = writeln!(
                out,
                "# HELP {name} {help}\n# TYPE {name} {kind}\n{name} {v}"
            );
        }
        out
    }
}
