//! The wire form of a problem (RFC 9457), and the registry of problem types: the spec lists it
//! as the `enum` of `type`, and `GET /problems/{type}` describes each.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// Base of the problem type URIs: relative references (RFC 9457 3.1.1), resolved against the
/// service's own address, where `GET /problems/{type}` describes each.
pub const TYPE_BASE: &str = "/problems/";

/// A problem type of the registry: its slug (the last segment of its URI), title, the statuses
/// it comes with and what it means.
#[derive(Debug, Clone, Copy)]
pub struct ProblemType {
    /// The last segment of the type URI (`validation` in `/problems/validation`).
    pub slug: &'static str,
    /// The title every problem of the type carries.
    pub title: &'static str,
    /// The HTTP statuses it comes with.
    pub statuses: &'static [u16],
    /// What it means and what a client can do.
    pub description: &'static str,
}

/// Every problem type the service uses. `Problem::new` refuses (in debug builds, so in every
/// test) a type that is not listed, and the spec's `enum` of `type` is this list.
pub const PROBLEM_TYPES: &[ProblemType] = &[
    ProblemType {
        slug: "validation",
        title: "The request is not valid",
        statuses: &[422],
        description: "One or more fields are not valid: `errors` lists each with its JSON \
                      Pointer. Besides what the schema states, this covers the physics a schema \
                      cannot: towers, cable segments and supports counted against the spans, \
                      a cable segment over every suspended span, a cable in one piece that \
                      suspends some span, a backstay only where the cable reaches the girder's \
                      end and its tower with hinged saddles only, a tower where hinged cable \
                      segments meet and none where no cable runs, a buckling tower, a point \
                      beyond its span's end, `from <= to`.",
    },
    ProblemType {
        slug: "limit-exceeded",
        title: "The request exceeds a limit of the server",
        statuses: &[422],
        description: "The request is valid but over a limit of the server (modes, speeds, \
                      answer values, estimated work): `limit` and `value` state the limit and \
                      what the request needs; lower the request.",
    },
    ProblemType {
        slug: "unsolvable",
        title: "The engine cannot solve this bridge",
        statuses: &[422],
        description: "The request is valid but the method cannot answer for it (frequencies \
                      in a regime it cannot represent).",
    },
    ProblemType {
        slug: "malformed-json",
        title: "The body is not valid JSON",
        statuses: &[400],
        description: "The body could not be parsed as JSON; `detail` gives the position.",
    },
    ProblemType {
        slug: "bad-query",
        title: "Bad query",
        statuses: &[400],
        description: "An unknown query parameter or an unknown `format`.",
    },
    ProblemType {
        slug: "unsupported-media-type",
        title: "The body must be application/json",
        statuses: &[415],
        description: "The body was not sent as `application/json`.",
    },
    ProblemType {
        slug: "unsupported-content-encoding",
        title: "The request body must not be content-encoded",
        statuses: &[415],
        description: "Request bodies are never decompressed: send the JSON uncompressed \
                      (answers are still gzip'd when asked).",
    },
    ProblemType {
        slug: "body-too-large",
        title: "The body is too large",
        statuses: &[413],
        description: "The body is over the server's body limit (`limit`, in bytes).",
    },
    ProblemType {
        slug: "not-acceptable",
        title: "No acceptable representation",
        statuses: &[406],
        description: "No representation of the route matches `Accept`.",
    },
    ProblemType {
        slug: "not-found",
        title: "No such resource",
        statuses: &[404],
        description: "No route, example or problem type by that name.",
    },
    ProblemType {
        slug: "method-not-allowed",
        title: "Method not allowed",
        statuses: &[405],
        description: "The route exists but not with this method; `Allow` lists the methods.",
    },
    ProblemType {
        slug: "request-timeout",
        title: "The request took too long",
        statuses: &[408],
        description: "The request was not received and answered within the deadline plus \
                      10 s; send the body promptly.",
    },
    ProblemType {
        slug: "overloaded",
        title: "The server is busy",
        statuses: &[503],
        description: "The compute pool and its queue are full, the answer budget has no room, \
                      too many connections are open, or the server is shutting down: retry \
                      after `Retry-After` seconds.",
    },
    ProblemType {
        slug: "deadline-exceeded",
        title: "The request ran past its deadline",
        statuses: &[504],
        description: "The computation did not finish within the deadline; lower the request's \
                      limits (modes, speeds, samples).",
    },
    ProblemType {
        slug: "http",
        title: "HTTP error",
        statuses: &[
            400, 401, 403, 409, 410, 411, 412, 414, 416, 417, 421, 426, 428, 429, 431, 500, 501,
            502,
        ],
        description: "Any other HTTP error, with its status's reason phrase as `detail`.",
    },
    ProblemType {
        slug: "internal",
        title: "Internal error",
        statuses: &[500],
        description: "A bug of the server; the detail is one sentence and leaks nothing.",
    },
];

/// The problem type of `slug`, if registered.
pub fn problem_type(slug: &str) -> Option<&'static ProblemType> {
    PROBLEM_TYPES.iter().find(|t| t.slug == slug)
}

/// One offending field.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct FieldProblem {
    /// JSON Pointer (RFC 6901) into the request body; array indices 0-based.
    #[schema(example = "/bridge/spans/0/length")]
    pub pointer: String,
    /// What is wrong, with the offending value.
    #[schema(example = "must be > 0, got -250")]
    pub detail: String,
}

/// The schema of a problem's `type`: the registry's URIs as an `enum`, each described.
fn problem_type_schema() -> utoipa::openapi::schema::Object {
    use utoipa::openapi::schema::{ObjectBuilder, SchemaType, Type};
    let mut description = String::from(
        "URI reference (relative to the service) naming the problem type; `GET` it for a \
         description. The types:",
    );
    for t in PROBLEM_TYPES {
        description.push_str(&format!("\n- `{TYPE_BASE}{}`: {}", t.slug, t.description));
    }
    ObjectBuilder::new()
        .schema_type(SchemaType::Type(Type::String))
        .enum_values(Some(
            PROBLEM_TYPES
                .iter()
                .map(|t| format!("{TYPE_BASE}{}", t.slug)),
        ))
        .description(Some(description))
        .examples([serde_json::json!(format!("{TYPE_BASE}validation"))])
        .build()
}

/// A problem type of the registry, as `GET /problems/{type}` describes it.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct ProblemTypeDoc {
    /// Its URI reference, as problems carry it in `type`.
    #[serde(rename = "type")]
    #[schema(example = "/problems/validation")]
    pub type_: String,
    /// The title every problem of the type carries.
    pub title: String,
    /// The HTTP statuses it comes with.
    pub statuses: Vec<u16>,
    /// What it means and what a client can do.
    pub description: String,
}

/// An RFC 9457 problem (media type `application/problem+json`).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[schema(as = Problem)]
pub struct ProblemDto {
    /// URI reference naming the problem type, one of the registry (`GET /problems/{type}`
    /// describes each).
    #[serde(rename = "type")]
    #[schema(schema_with = problem_type_schema)]
    pub type_: String,
    /// Short summary of the problem type.
    #[schema(example = "The request is not valid")]
    pub title: String,
    /// The HTTP status code.
    #[schema(example = 422)]
    pub status: u16,
    /// Explanation specific to this occurrence.
    pub detail: String,
    /// For validation problems: every offending field.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub errors: Option<Vec<FieldProblem>>,
    /// For limit problems: the limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit: Option<f64>,
    /// For limit problems: the value the request would need.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
}
