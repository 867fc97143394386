//! Built-in example requests: the Innoshima bridge of the paper in Table 3's six variants, each a
//! ready `POST /modes` body, and moving-load requests. The base is `examples/innoshima.json` (a
//! copy of the shared reference: hinged-span girder, hinged connection, N != 0);
//! `examples/innoshima-hslm-envelope.json` is the same bridge in kN (`innoshima-hslm-envelope`).
//! Three bridges as built (issue 11) are made from it too: its main span alone with backstays
//! (`single-span-backstays`), one side span unsuspended (`three-span-one-side-unsuspended`),
//! and approach spans on piers (`five-span-with-approaches`).

use serde_json::{Value, json};
use std::sync::OnceLock;

/// The reference file, as committed.
pub const INNOSHIMA_JSON: &str = include_str!("examples/innoshima.json");

/// The HSLM envelope of the paper's bridge in kN (`innoshima-hslm-envelope`), as committed.
pub const INNOSHIMA_HSLM_ENVELOPE_JSON: &str =
    include_str!("examples/innoshima-hslm-envelope.json");

/// One example.
#[derive(Debug, Clone)]
pub struct Example {
    /// Its name in `/examples/{name}`.
    pub name: &'static str,
    /// What it is.
    pub description: &'static str,
    /// The route the body is for.
    pub route: &'static str,
    /// The body.
    pub body: Value,
}

fn base() -> Value {
    let v: Value = serde_json::from_str(INNOSHIMA_JSON).expect("the committed example is JSON");
    v["request"].clone()
}

/// The default `/modes` request (hinged-span girder, hinged connection, N != 0).
pub fn default_request() -> Value {
    base()
}

fn variant(girder: &str, connection: &str, axial: Option<f64>, label: &str) -> Value {
    let mut r = base();
    let b = &mut r["bridge"];
    b["name"] = json!(format!(
        "Innoshima bridge, Table 3 of Hayashikawa (1983): r = 0.01, pi = 0.2, {label}"
    ));
    b["girder"] = json!(girder);
    b["cable"]["connection"] = json!(connection);
    match axial {
        Some(n) => {
            for t in b["towers"].as_array_mut().into_iter().flatten() {
                t["axial_force"] = json!(n);
            }
        }
        None => {
            if let Some(o) = b.as_object_mut() {
                o.remove("towers");
            }
        }
    }
    r
}

/// All examples, in a stable order.
pub fn all() -> &'static [Example] {
    static ALL: OnceLock<Vec<Example>> = OnceLock::new();
    ALL.get_or_init(|| {
        let n = crate::examples::INNOSHIMA_TOWER_FORCE;
        let mk = |name, description, girder, conn, axial, label| Example {
            name,
            description,
            route: "/modes",
            body: variant(girder, conn, axial, label),
        };
        vec![
            mk(
                "innoshima-hinged-roller",
                "Hinged-span girder, roller connection (Table 3, hinged-span column 1; no towers)",
                "hinged",
                "roller",
                None,
                "hinged-span girder, roller connection",
            ),
            mk(
                "innoshima-hinged-hinged-n0",
                "Hinged-span girder, hinged connection, N = 0 (Table 3, hinged-span column 2)",
                "hinged",
                "hinged",
                Some(0.0),
                "hinged-span girder, hinged connection, N = 0",
            ),
            mk(
                "innoshima-hinged-hinged-n",
                "Hinged-span girder, hinged connection, N = 10455.6 t (Table 3, hinged-span column 3)",
                "hinged",
                "hinged",
                Some(n),
                "hinged-span girder, hinged connection, N != 0",
            ),
            mk(
                "innoshima-continuous-roller",
                "Continuous girder, roller connection (Table 3, continuous column 1; no towers)",
                "continuous",
                "roller",
                None,
                "continuous girder, roller connection",
            ),
            mk(
                "innoshima-continuous-hinged-n0",
                "Continuous girder, hinged connection, N = 0 (Table 3, continuous column 2)",
                "continuous",
                "hinged",
                Some(0.0),
                "continuous girder, hinged connection, N = 0",
            ),
            mk(
                "innoshima-continuous-hinged-n",
                "Continuous girder, hinged connection, N = 10455.6 t (Table 3, continuous column 3)",
                "continuous",
                "hinged",
                Some(n),
                "continuous girder, hinged connection, N != 0",
            ),
            Example {
                name: "single-span-backstays",
                description: "A single-span suspension bridge: the paper's 770 m main span alone, its cable running \
                              on as free backstays (virtual length 292.93 m, the side spans' of Eq. 5) to the \
                              anchorages, saddles hinged to the paper's towers (N = 10455.6 t) at both girder ends",
                route: "/modes",
                body: single_span_backstays(),
            },
            Example {
                name: "three-span-one-side-unsuspended",
                description: "The paper's bridge with the right side span unsuspended (no hangers; the girder there \
                              is the paper's side span), a free straight cable above it at the side span's chord \
                              slope, hinged saddles, N = 10455.6 t",
                route: "/modes",
                body: three_span_one_side_unsuspended(),
            },
            Example {
                name: "five-span-with-approaches",
                description: "The paper's three suspended spans between two 60 m approach spans on piers, no cable \
                              above them; the girder continuous over the piers and hinged at the towers; the \
                              approach spans' girder is an assumed steel box (18 tf/m, I = 2.5 m^4, A = 0.9 m^2, \
                              k = 0.4), not the paper's; hinged saddles, N = 10455.6 t",
                route: "/modes",
                body: five_span_with_approaches(),
            },
            Example {
                name: "innoshima-response",
                description: "A unit load crossing at 20 m/s; deflection at mid main span (12 modes; as Fig. 8)",
                route: "/response",
                body: motion_body(json!({
                    "max_modes": 12,
                    "load": {"force": 1.0, "speed": 20.0},
                    "points": [{"span": 2, "x": 385.0}, {"span": 1, "x": 125.0}]
                })),
            },
            Example {
                name: "innoshima-sweep-alpha",
                description: "Amplification against alpha, 0 to 0.4 in steps of 0.0025 (as Figs. 9-12)",
                route: "/sweep",
                body: motion_body(json!({
                    "max_modes": 12,
                    "load": {"force": 1.0},
                    "points": [{"span": 2, "x": 385.0}],
                    "alpha": {"from": 0.0, "to": 0.4, "step": 0.0025}
                })),
            },
            Example {
                name: "railway-span-hslm-envelope",
                description: "A 25 m simply supported railway span (kN, m): all ten HSLM-A trains from 40 to 100 m/s \
                              (EN 1991-2 6.4.6), 2 % damping, mid-span deflection and acceleration against the 3.5 m/s^2 \
                              ballasted-track limit",
                route: "/sweep",
                body: json!({
                    "bridge": {
                        "name": "25 m railway span",
                        "units": "kN, m, s",
                        "force_unit": "kN",
                        "gravity": 9.81,
                        "girder": "hinged",
                        "spans": [{"length": 25.0, "dead_load": 150.0, "youngs_modulus": 2.1e8,
                                   "shear_modulus": 8.1e7, "moment_of_inertia": 0.047619047619047616,
                                   "area": 1.0, "shear_coefficient": 0.5}]
                    },
                    "theory": {"model": "exact", "shear_deformation": false, "rotary_inertia": false},
                    "max_modes": 3,
                    "points": [{"span": 1, "x": 12.5}],
                    "speeds": {"from": 40.0, "to": 100.0, "step": 2.0},
                    "damping": {"ratio": 0.02},
                    "envelope": {"acceleration_limit": 3.5}
                }),
            },
            Example {
                name: "innoshima-hslm-envelope",
                description: "The paper's bridge (hinged-span girder, hinged cable, N != 0) in kN, m, s: all ten HSLM-A \
                              trains from 40 to 100 m/s in 1 m/s steps (EN 1991-2 6.4.6), every mode up to \
                              max(30 Hz, 1.5 f1, f3) (EN 1990), 0.5 % damping (EN 1991-2 Table 6.6, steel, L >= 20 m), \
                              deflection and acceleration at 1/8..7/8 of the main span and mid side spans against the \
                              3.5 m/s^2 ballasted-track limit: 610 crossings",
                route: "/sweep",
                body: {
                    let v: Value = serde_json::from_str(INNOSHIMA_HSLM_ENVELOPE_JSON)
                        .expect("the committed example is JSON");
                    v["request"].clone()
                },
            },
            Example {
                name: "innoshima-section-study",
                description: "omega*/omega against r for pi = 0.2 on the main span (as Figs. 5-7)",
                route: "/sweep",
                body: motion_body(json!({
                    "study": {"r_values": [0.002, 0.005, 0.01, 0.02, 0.03, 0.04, 0.05], "pi": 0.2,
                              "reference_span": 2, "modes_per_family": 5}
                })),
            },
        ]
    })
}

/// The paper's tower (N = 10455.6 t, Fig. 2c), as in `innoshima.json`.
fn paper_tower() -> Value {
    base()["bridge"]["towers"][0].clone()
}

/// `single-span-backstays`: the paper's main span alone (770 m, sag 76 m), hinged saddles on
/// the paper's towers (N != 0) at both girder ends, the cable running on as free backstays of
/// the side spans' virtual length (292.93 m, Eq. 5) to the anchorages.
fn single_span_backstays() -> Value {
    let mut r = base();
    let b = &mut r["bridge"];
    b["name"] = json!(
        "Single-span suspension bridge: the main span of Hayashikawa (1983)'s example with backstays"
    );
    b["spans"] = json!([b["spans"][1].clone()]);
    let backstay = json!({"virtual_length": 292.93, "tower": paper_tower()});
    b["cable"]["segments"] = json!([b["cable"]["segments"][1].clone()]);
    b["cable"]["backstays"] = json!({"left": backstay.clone(), "right": backstay});
    if let Some(o) = b.as_object_mut() {
        o.remove("towers");
    }
    r
}

/// `three-span-one-side-unsuspended`: the paper's bridge with its right side span on no
/// hangers; the cable runs on above it as a free, straight backstay at the side span's chord
/// slope (virtual length `L (1 + s^2)^(3/2)`), hinged saddles at both towers (N != 0).
fn three_span_one_side_unsuspended() -> Value {
    let mut r = base();
    let b = &mut r["bridge"];
    b["name"] = json!(
        "Hayashikawa (1983)'s example with the right side span unsuspended (a free cable above it)"
    );
    b["spans"][2]["suspended"] = json!(false);
    b["cable"]["segments"][2] = json!({"chord_slope": -0.32398});
    r
}

/// A plausible girder for a 60 m approach span on piers (steel box, tf and m): 18 tf/m (deck
/// without the main cable), I = 2.5 m^4, A = 0.9 m^2, k = 0.4 (webs' shear area); its first
/// simply supported frequency is about 2.3 Hz.
fn approach_span() -> Value {
    json!({
        "length": 60.0,
        "dead_load": 18.0,
        "youngs_modulus": 21000000.0,
        "shear_modulus": 8100000.0,
        "moment_of_inertia": 2.5,
        "area": 0.9,
        "shear_coefficient": 0.4,
        "suspended": false
    })
}

/// `five-span-with-approaches`: a 60 m approach span on a pier at each end of the paper's
/// bridge, no cable above them, the girder continuous over the piers and hinged at the towers
/// (the paper's hinged-span girder), hinged saddles on the paper's towers (N != 0); the cable
/// is anchored at the piers' supports, where it ends.
fn five_span_with_approaches() -> Value {
    let mut r = base();
    let b = &mut r["bridge"];
    b["name"] = json!(
        "Hayashikawa (1983)'s example with 60 m approach spans on piers, continuous over the piers"
    );
    let spans = b["spans"].as_array().cloned().unwrap_or_default();
    let mut all = vec![approach_span()];
    all.extend(spans);
    all.push(approach_span());
    b["spans"] = Value::Array(all);
    let segments = b["cable"]["segments"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    let mut all = vec![Value::Null];
    all.extend(segments);
    all.push(Value::Null);
    b["cable"]["segments"] = Value::Array(all);
    b["towers"] = json!([null, paper_tower(), paper_tower(), null]);
    b["supports"] = json!([{"girder": "continuous"}, {}, {}, {"girder": "continuous"}]);
    r
}

/// The Table 3 bridge (hinged-span, hinged, N != 0) with the given members added.
fn motion_body(extra: Value) -> Value {
    let base = base();
    let mut out = json!({"bridge": base["bridge"].clone(), "theory": base["theory"].clone()});
    if let (Some(o), Some(e)) = (out.as_object_mut(), extra.as_object()) {
        for (k, v) in e {
            o.insert(k.clone(), v.clone());
        }
    }
    out
}

/// One example by name.
pub fn get(name: &str) -> Option<&'static Example> {
    all().iter().find(|e| e.name == name)
}
