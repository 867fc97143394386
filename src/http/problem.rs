//! One error type for the whole HTTP layer, rendered as RFC 9457 `application/problem+json`.

use super::dto::problem::{FieldProblem, ProblemDto, TYPE_BASE, problem_type};
use crate::model::ValidationErrors;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};

/// The media type of a problem body.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// Characters of a client's value quoted in a problem, at most.
pub const QUOTE_LIMIT: usize = 64;

/// A client's value as quoted in a problem: at most [`QUOTE_LIMIT`] characters, then an
/// ellipsis and the full length, so an error never echoes a large input back.
pub fn bounded(s: &str) -> String {
    let n = s.chars().count();
    if n <= QUOTE_LIMIT {
        return s.to_string();
    }
    let head: String = s.chars().take(QUOTE_LIMIT).collect();
    format!("{head}... ({n} characters)")
}

/// An HTTP error, ready to render (boxed: errors travel in `Result`s through the handlers).
#[derive(Debug, Clone)]
pub struct Problem(Box<ProblemData>);

impl std::ops::Deref for Problem {
    type Target = ProblemData;
    fn deref(&self) -> &ProblemData {
        &self.0
    }
}

impl std::ops::DerefMut for Problem {
    fn deref_mut(&mut self) -> &mut ProblemData {
        &mut self.0
    }
}

/// The content of a [`Problem`].
#[derive(Debug, Clone)]
pub struct ProblemData {
    /// Status code.
    pub status: StatusCode,
    /// Problem type slug (appended to [`TYPE_BASE`]), one of [`PROBLEM_TYPES`].
    pub kind: &'static str,
    /// Short, type-level title.
    pub title: &'static str,
    /// Occurrence-specific explanation.
    pub detail: String,
    /// Offending fields.
    pub errors: Option<Vec<FieldProblem>>,
    /// Limit problems: the limit and the value.
    pub limit: Option<(f64, f64)>,
    /// Seconds for `Retry-After`.
    pub retry_after: Option<u64>,
}

impl Problem {
    /// A problem without field errors.
    pub fn new(
        status: StatusCode,
        kind: &'static str,
        title: &'static str,
        detail: impl Into<String>,
    ) -> Self {
        debug_assert!(
            problem_type(kind).is_some_and(|t| t.title == title),
            "problem type `{kind}` (`{title}`) is not in PROBLEM_TYPES"
        );
        Problem(Box::new(ProblemData {
            status,
            kind,
            title,
            detail: detail.into(),
            errors: None,
            limit: None,
            retry_after: None,
        }))
    }
    /// 400: the body is not JSON.
    pub fn malformed(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::BAD_REQUEST,
            "malformed-json",
            "The body is not valid JSON",
            detail,
        )
    }
    /// 415: not `application/json`.
    pub fn unsupported_media(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported-media-type",
            "The body must be application/json",
            detail,
        )
    }
    /// 413: over the body limit.
    pub fn too_large(limit: usize) -> Self {
        let mut p = Self::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            "body-too-large",
            "The body is too large",
            format!("the request body exceeds the limit of {limit} bytes"),
        );
        p.limit = Some((limit as f64, f64::NAN));
        p
    }
    /// 422 with every offending field.
    pub fn validation(errors: Vec<FieldProblem>) -> Self {
        let n = errors.len();
        let detail = if n == 1 {
            format!("{}: {}", errors[0].pointer, errors[0].detail)
        } else {
            format!("{n} fields are not valid; see `errors`")
        };
        let mut p = Self::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "validation",
            "The request is not valid",
            detail,
        );
        p.errors = Some(errors);
        p
    }
    /// 422: the request is valid but exceeds a limit of the server.
    pub fn over_limit(
        detail: impl Into<String>,
        pointer: Option<&str>,
        limit: f64,
        value: f64,
    ) -> Self {
        let detail = detail.into();
        let mut p = Self::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "limit-exceeded",
            "The request exceeds a limit of the server",
            detail.clone(),
        );
        if let Some(ptr) = pointer {
            p.errors = Some(vec![FieldProblem {
                pointer: ptr.to_string(),
                detail,
            }]);
        }
        p.limit = Some((limit, value));
        p
    }
    /// 422: the engine cannot answer for this (valid) input.
    pub fn unsolvable(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "unsolvable",
            "The engine cannot solve this bridge",
            detail,
        )
    }
    /// 503: the compute pool and its queue are full, or the server is shutting down.
    pub fn overloaded(detail: impl Into<String>, retry_after: u64) -> Self {
        let mut p = Self::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "overloaded",
            "The server is busy",
            detail,
        );
        p.retry_after = Some(retry_after);
        p
    }
    /// 504: the job ran past the request's deadline.
    pub fn deadline(seconds: f64) -> Self {
        let mut p = Self::new(
            StatusCode::GATEWAY_TIMEOUT,
            "deadline-exceeded",
            "The request ran past its deadline",
            format!(
                "the computation did not finish within the deadline of {seconds} s; lower the limits"
            ),
        );
        p.retry_after = Some(1);
        p
    }
    /// 404.
    pub fn not_found(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::NOT_FOUND,
            "not-found",
            "No such resource",
            detail,
        )
    }
    /// 405.
    pub fn method_not_allowed(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::METHOD_NOT_ALLOWED,
            "method-not-allowed",
            "Method not allowed",
            detail,
        )
    }
    /// 406.
    pub fn not_acceptable(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::NOT_ACCEPTABLE,
            "not-acceptable",
            "No acceptable representation",
            detail,
        )
    }
    /// 500: a bug; the detail never leaks internals beyond a sentence.
    pub fn internal(detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            "Internal error",
            detail,
        )
    }

    /// The body as a DTO.
    pub fn dto(&self) -> ProblemDto {
        let (limit, value) = match self.limit {
            Some((l, v)) => (
                Some(l).filter(|x| x.is_finite()),
                Some(v).filter(|x| x.is_finite()),
            ),
            None => (None, None),
        };
        ProblemDto {
            type_: format!("{TYPE_BASE}{}", self.kind),
            title: self.title.to_string(),
            status: self.status.as_u16(),
            detail: self.detail.clone(),
            errors: self.errors.clone(),
            limit,
            value,
        }
    }
}

impl From<ValidationErrors> for Problem {
    fn from(e: ValidationErrors) -> Self {
        Problem::validation(
            e.0.into_iter()
                .map(|f| FieldProblem {
                    pointer: f.pointer,
                    detail: f.detail,
                })
                .collect(),
        )
    }
}

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let body = serde_json::to_vec(&self.dto()).unwrap_or_else(|_| b"{}".to_vec());
        let mut resp = (self.status, body).into_response();
        let h = resp.headers_mut();
        h.insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        if let Some(s) = self.retry_after {
            h.insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        resp
    }
}
