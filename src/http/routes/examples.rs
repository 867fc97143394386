//! `GET /examples` and `GET /examples/{name}`: the built-in requests.

use crate::http::dto::examples::{ExampleList, ExampleSummary};
use crate::http::dto::problem::ProblemDto;
use crate::http::problem::{Problem, bounded};
use axum::extract::Path;
use serde_json::Value;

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
            let names: Vec<&str> = crate::http::examples::all()
                .iter()
                .map(|e| e.name)
                .collect();
            Problem::not_found(format!(
                "no example `{}`; there are: {}",
                bounded(&name),
                names.join(", ")
            ))
        })
}
