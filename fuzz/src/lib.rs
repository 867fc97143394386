//! Helpers of the fuzz targets: the oracle (shared with `tests/it/fuzz_regressions.rs`), edits of
//! the built-in examples driven by `arbitrary`, and arbitrary bridges.

pub mod oracle;

pub use oracle::*;

use arbitrary::{Result, Unstructured};
use bridge_dynamics::model::{
    BridgeInput, CableInput, CableSegmentInput, Connection, Girder, GirderModel, Span, Theory,
    Tower,
};
use serde_json::{Map, Value, json};

/// The examples a patch starts from, per route (small limits, so that they run in milliseconds).
pub fn bases(route: Route) -> Vec<Value> {
    let ex = |name: &str| {
        bridge_dynamics::http::examples::get(name)
            .expect("a built-in example")
            .body
            .clone()
    };
    match route {
        Route::Modes => [
            "innoshima-hinged-hinged-n",
            "innoshima-continuous-roller",
            "innoshima-hinged-roller",
            "innoshima-continuous-hinged-n0",
        ]
        .iter()
        .map(|n| {
            let mut b = ex(n);
            b["max_modes"] = json!(6);
            b["points_per_span"] = json!(5);
            b
        })
        .collect(),
        Route::Response => {
            let mut b = ex("innoshima-response");
            b["max_modes"] = json!(6);
            b["samples"] = json!(64);
            let mut c = b.clone();
            c["bridge"] = ex("innoshima-continuous-roller")["bridge"].clone();
            c["damping"] = json!({"ratio": 0.02});
            c["moments"] = json!(true);
            c["accelerations"] = json!(true);
            vec![b, c]
        }
        Route::Sweep => {
            let mut b = ex("innoshima-sweep-alpha");
            b["max_modes"] = json!(4);
            b["alpha"] = json!({"from": 0.0, "to": 0.4, "step": 0.1});
            let mut s = b.clone();
            if let Some(o) = s.as_object_mut() {
                o.remove("alpha");
            }
            s["speeds"] = json!({"from": 10.0, "to": 100.0, "step": 30.0});
            let mut st = ex("innoshima-section-study");
            st["study"]["r_values"] = json!([0.005, 0.02]);
            st["study"]["modes_per_family"] = json!(2);
            vec![b, s, st]
        }
    }
}

#[derive(Debug, Clone)]
enum Seg {
    Key(String),
    Index(usize),
}

fn paths(v: &Value, at: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    out.push(at.clone());
    match v {
        Value::Object(o) => {
            for (k, x) in o {
                at.push(Seg::Key(k.clone()));
                paths(x, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(Seg::Index(i));
                paths(x, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

fn at_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    let mut cur = v;
    for s in path {
        cur = match s {
            Seg::Key(k) => cur.get_mut(k.as_str())?,
            Seg::Index(i) => cur.get_mut(*i)?,
        };
    }
    Some(cur)
}

const WORDS: &[&str] = &[
    "hinged",
    "continuous",
    "roller",
    "paper",
    "exact",
    "mass",
    "max_deflection",
    "kN",
    "tf",
    "N",
    "MN",
    "HSLM-A1",
    "HSLM-A10",
    "en1990",
    "en1991",
    "steel_composite",
    "prestressed_concrete",
    "",
    "NaN",
    "1e999",
];

const KEYS: &[&str] = &[
    "speed",
    "force",
    "axles",
    "train",
    "damping",
    "ratio",
    "per_mode",
    "en1991",
    "speeds",
    "alpha",
    "alpha_span",
    "study",
    "max_frequency",
    "max_modes",
    "points",
    "points_per_span",
    "samples",
    "free_samples",
    "free_window",
    "periods",
    "seconds",
    "histories",
    "moments",
    "accelerations",
    "normalization",
    "virtual_length",
    "force_unit",
    "towers",
    "segments",
    "cable",
    "theory",
    "model",
];

/// A number near `orig` (scaled, perturbed, sign-flipped) or a special one.
fn number(u: &mut Unstructured, orig: f64) -> Result<Value> {
    let base = if orig.is_finite() && orig != 0.0 {
        orig
    } else {
        1.0
    };
    let x = match u.int_in_range(0..=7u8)? {
        0 => base * 10f64.powf(f64::from(u.int_in_range(-100..=100i32)?) / 50.0),
        1 => base * 10f64.powi(u.int_in_range(-40..=40)?),
        2 => -base,
        3 => base * (1.0 + f64::from(u.int_in_range(-1000..=1000i32)?) * 1e-6),
        4 => *u.choose(&[
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            1e-300,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            9007199254740993.0,
        ])?,
        5 => f64::from(u.int_in_range(-3..=2000i32)?),
        6 => {
            return Ok(json!(u.arbitrary::<i64>()?));
        }
        _ => u.arbitrary::<f64>()?,
    };
    Ok(serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number))
}

fn value(u: &mut Unstructured, orig: &Value, depth: u32) -> Result<Value> {
    Ok(match u.int_in_range(0..=9u8)? {
        0..=4 => number(u, orig.as_f64().unwrap_or(1.0))?,
        5 => json!(*u.choose(WORDS)?),
        6 => json!(u.arbitrary::<String>()?),
        7 => u
            .choose(&[Value::Null, json!(true), json!(false), json!([]), json!({})])?
            .clone(),
        8 if depth < 2 => {
            let n = u.int_in_range(0..=3)?;
            let mut a = Vec::new();
            for _ in 0..n {
                a.push(value(u, orig, depth + 1)?);
            }
            Value::Array(a)
        }
        _ if depth < 2 => {
            let mut o = Map::new();
            let k = *u.choose(KEYS)?;
            o.insert(k.to_string(), value(u, orig, depth + 1)?);
            Value::Object(o)
        }
        _ => json!(1),
    })
}

/// Applies one edit at `path`.
fn edit(v: &mut Value, path: &[Seg], u: &mut Unstructured) -> Result<()> {
    let op = u.int_in_range(0..=9u8)?;
    match op {
        // Delete the member / element itself.
        0 => {
            if let Some((last, parent)) = path.split_last()
                && let Some(p) = at_mut(v, parent)
            {
                match (p, last) {
                    (Value::Object(o), Seg::Key(k)) => {
                        o.remove(k);
                    }
                    (Value::Array(a), Seg::Index(i)) if *i < a.len() => {
                        a.remove(*i);
                    }
                    _ => {}
                }
            }
        }
        // Duplicate an array element (one more span, tower, point, segment...).
        1 => {
            if let Some((Seg::Index(i), parent)) = path.split_last()
                && let Some(Value::Array(a)) = at_mut(v, parent)
                && *i < a.len()
            {
                let x = a[*i].clone();
                let n = u.int_in_range(1..=3)?;
                for _ in 0..n {
                    a.insert(*i, x.clone());
                }
            }
        }
        // Add a member (known key) to an object.
        2 => {
            if let Some(Value::Object(o)) = at_mut(v, path) {
                let k = *u.choose(KEYS)?;
                let x = value(u, &json!(1.0), 0)?;
                o.insert(k.to_string(), x);
            }
        }
        // Replace by something else.
        _ => {
            if let Some(t) = at_mut(v, path) {
                let orig = t.clone();
                *t = value(u, &orig, 0)?;
            }
        }
    }
    Ok(())
}

/// A built-in example for `route`, edited as `data` says; `None` when the data run out early.
pub fn patched_example(route: Route, data: &[u8]) -> Option<Vec<u8>> {
    let mut u = Unstructured::new(data);
    let bases = bases(route);
    let mut v = u.choose(&bases).ok()?.clone();
    let n = u.int_in_range(0..=6u8).unwrap_or(0);
    for _ in 0..n {
        let mut all = Vec::new();
        paths(&v, &mut Vec::new(), &mut all);
        let Ok(p) = u.choose(&all) else { break };
        let p = p.clone();
        if edit(&mut v, &p, &mut u).is_err() {
            break;
        }
    }
    serde_json::to_vec(&v).ok()
}

// ---------------------------------------------------------------------------------------------
// Arbitrary bridges for the structured target
// ---------------------------------------------------------------------------------------------

/// A value near `base`: mostly within a factor 10, sometimes decades away, sometimes special
/// (0, negative, NaN, inf, subnormal, huge) so that validation is exercised as well.
fn near(u: &mut Unstructured, base: f64) -> Result<f64> {
    Ok(match u.int_in_range(0..=31u8)? {
        0..=19 => base * 10f64.powf(f64::from(u.int_in_range(-64..=64i32)?) / 64.0),
        20..=25 => base * 10f64.powi(u.int_in_range(-8..=8)?),
        26..=28 => base,
        29 => *u.choose(&[
            0.0,
            -0.0,
            -base,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            5e-324,
            1e-300,
            1e300,
            f64::MAX,
        ])?,
        _ => u.arbitrary::<f64>()?,
    })
}

/// An arbitrary bridge (1 to 4 spans around the Innoshima proportions), a theory and a mode
/// count (1 to 6).
pub fn arbitrary_bridge(u: &mut Unstructured) -> Result<(BridgeInput, Theory, usize)> {
    let n = u.int_in_range(1..=4usize)?;
    let symmetric = u.ratio(1, 3)?;
    let mut spans = Vec::with_capacity(n);
    for i in 0..n {
        let main = i == n / 2;
        if symmetric && i >= n.div_ceil(2) {
            let m: Span = spans[n - 1 - i];
            spans.push(m);
            continue;
        }
        spans.push(Span {
            length: near(u, if main { 770.0 } else { 250.0 })?,
            dead_load: near(u, 21.09)?,
            youngs_modulus: near(u, 2.1e7)?,
            shear_modulus: near(u, 8.1e6)?,
            moment_of_inertia: near(u, 4.5)?,
            area: near(u, 0.0827121)?,
            shear_coefficient: near(u, 0.518519)?,
        });
    }
    let cable = if u.ratio(3, 4)? {
        let segments = if u.ratio(1, 2)? {
            let count = if u.ratio(7, 8)? {
                n
            } else {
                u.int_in_range(0..=5)?
            };
            let mut segs = Vec::with_capacity(count);
            for i in 0..count {
                segs.push(CableSegmentInput {
                    sag: if u.arbitrary()? {
                        Some(near(u, if i == n / 2 { 76.0 } else { 8.3 })?)
                    } else {
                        None
                    },
                    chord_slope: if u.arbitrary()? {
                        Some(near(u, 0.32)? * if u.arbitrary()? { -1.0 } else { 1.0 })
                    } else {
                        None
                    },
                    virtual_length: if u.ratio(1, 6)? {
                        Some(near(u, 300.0)?)
                    } else {
                        None
                    },
                });
            }
            Some(segs)
        } else {
            None
        };
        Some(CableInput {
            horizontal_tension: near(u, 19806.0)?,
            youngs_modulus: near(u, 2.0e7)?,
            area: near(u, 0.4562)?,
            connection: if u.arbitrary()? {
                Connection::Hinged
            } else {
                Connection::Roller
            },
            segments,
        })
    } else {
        None
    };
    let towers = if u.ratio(2, 3)? {
        let count = if u.ratio(7, 8)? {
            n - 1
        } else {
            u.int_in_range(0..=5)?
        };
        let mut ts = Vec::with_capacity(count);
        for _ in 0..count {
            ts.push(Tower {
                height: near(u, 135.9491)?,
                youngs_modulus: near(u, 2.1e7)?,
                moment_of_inertia: near(u, 6.64)?,
                axial_force: if u.arbitrary()? {
                    0.0
                } else {
                    near(u, 10455.6)?
                },
            });
        }
        Some(ts)
    } else {
        None
    };
    let input = BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: if u.ratio(7, 8)? { 9.81 } else { near(u, 9.81)? },
        girder: if u.arbitrary()? {
            Girder::Continuous
        } else {
            Girder::Hinged
        },
        spans,
        cable,
        towers,
    };
    let theory = Theory {
        shear_deformation: u.arbitrary()?,
        rotary_inertia: u.arbitrary()?,
        model: if u.arbitrary()? {
            GirderModel::Exact
        } else {
            GirderModel::Paper
        },
    };
    let k = u.int_in_range(1..=6usize)?;
    Ok((input, theory, k))
}

fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// The `/modes` body of an arbitrary bridge (non-finite numbers become null), for replaying a
/// finding as a regression test.
pub fn modes_body(b: &BridgeInput, theory: Theory, k: usize) -> Value {
    let spans: Vec<Value> = b
        .spans
        .iter()
        .map(|s| {
            json!({"length": num(s.length), "dead_load": num(s.dead_load),
                "youngs_modulus": num(s.youngs_modulus), "shear_modulus": num(s.shear_modulus),
                "moment_of_inertia": num(s.moment_of_inertia), "area": num(s.area),
                "shear_coefficient": num(s.shear_coefficient)})
        })
        .collect();
    let mut bridge = json!({
        "gravity": num(b.gravity),
        "girder": match b.girder { Girder::Hinged => "hinged", Girder::Continuous => "continuous" },
        "spans": spans,
    });
    if let Some(c) = &b.cable {
        let mut cj = json!({"horizontal_tension": num(c.horizontal_tension),
            "youngs_modulus": num(c.youngs_modulus), "area": num(c.area),
            "connection": match c.connection { Connection::Roller => "roller", Connection::Hinged => "hinged" }});
        if let Some(segs) = &c.segments {
            cj["segments"] = Value::Array(
                segs.iter()
                    .map(|s| {
                        let mut o = Map::new();
                        if let Some(x) = s.sag {
                            o.insert("sag".into(), num(x));
                        }
                        if let Some(x) = s.chord_slope {
                            o.insert("chord_slope".into(), num(x));
                        }
                        if let Some(x) = s.virtual_length {
                            o.insert("virtual_length".into(), num(x));
                        }
                        Value::Object(o)
                    })
                    .collect(),
            );
        }
        bridge["cable"] = cj;
    }
    if let Some(ts) = &b.towers {
        bridge["towers"] = Value::Array(
            ts.iter()
                .map(|t| {
                    json!({"height": num(t.height), "youngs_modulus": num(t.youngs_modulus),
                        "moment_of_inertia": num(t.moment_of_inertia),
                        "axial_force": num(t.axial_force)})
                })
                .collect(),
        );
    }
    json!({
        "bridge": bridge,
        "theory": {"shear_deformation": theory.shear_deformation,
            "rotary_inertia": theory.rotary_inertia,
            "model": match theory.model { GirderModel::Paper => "paper", GirderModel::Exact => "exact" }},
        "max_modes": k,
    })
}
