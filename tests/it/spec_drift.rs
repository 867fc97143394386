//! The committed `openapi/openapi.json` must equal what the code generates, and `GET
//! /openapi.json` serves exactly the committed file. To regenerate after changing the API:
//!
//! ```text
//! UPDATE_OPENAPI=1 cargo test --test it spec_drift
//! ```

use bridge_dynamics::http::openapi;

const PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json");

#[test]
fn committed_spec_matches_the_code() {
    let generated = openapi::spec_pretty();
    if std::env::var_os("UPDATE_OPENAPI").is_some() {
        std::fs::write(PATH, &generated).expect("write openapi/openapi.json");
        return;
    }
    let committed = std::fs::read_to_string(PATH).expect("read openapi/openapi.json");
    if committed != generated {
        let line = committed
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .map_or(
                committed.lines().count().min(generated.lines().count()) + 1,
                |i| i + 1,
            );
        panic!(
            "openapi/openapi.json differs from the generated spec (first difference at line {line}).\n\
             Regenerate it with:\n\n    UPDATE_OPENAPI=1 cargo test --test it spec_drift\n\n\
             and commit the result."
        );
    }
}

#[test]
fn served_spec_is_the_committed_file() {
    if std::env::var_os("UPDATE_OPENAPI").is_some() {
        return;
    }
    let committed = std::fs::read_to_string(PATH).expect("read openapi/openapi.json");
    assert!(
        openapi::COMMITTED == committed,
        "the binary embeds an older openapi/openapi.json: rebuild"
    );
}

#[test]
fn spec_is_openapi_3_1_and_documents_every_field() {
    let spec = openapi::spec_value();
    assert_eq!(spec["openapi"], "3.1.0");
    for route in [
        "/modes",
        "/response",
        "/sweep",
        "/examples",
        "/examples/{name}",
        "/problems/{type}",
        "/openapi.json",
        "/healthz",
        "/readyz",
        "/metrics",
    ] {
        assert!(
            spec["paths"].get(route).is_some(),
            "{route} missing from the spec"
        );
    }
    // Every property of every request schema carries a description.
    let schemas = spec["components"]["schemas"].as_object().unwrap();
    let mut missing = Vec::new();
    for (name, s) in schemas {
        if let Some(props) = s.get("properties").and_then(|p| p.as_object()) {
            for (field, p) in props {
                let described = p.get("description").is_some()
                    || p.get("oneOf")
                        .and_then(|o| o.as_array())
                        .is_some_and(|alts| alts.iter().any(|a| a.get("description").is_some()));
                if !described {
                    missing.push(format!("{name}.{field}"));
                }
            }
        }
    }
    assert!(missing.is_empty(), "undocumented fields: {missing:?}");
}
