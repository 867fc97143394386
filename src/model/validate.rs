//! Every rule a bridge must satisfy. Errors carry the field's JSON Pointer relative to the
//! bridge object (`/spans/0/length`), so a caller can prefix its own location (`/bridge`).

use super::*;
use std::fmt;

/// One offending field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldError {
    /// JSON Pointer (RFC 6901) of the field, relative to the bridge; array indices 0-based.
    pub pointer: String,
    /// Why it is rejected, with the offending value.
    pub detail: String,
}

/// All the offending fields of one description (never empty).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ValidationErrors(pub Vec<FieldError>);

impl fmt::Display for ValidationErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, e) in self.0.iter().enumerate() {
            if k > 0 {
                write!(f, "; ")?;
            }
            write!(f, "{}: {}", e.pointer, e.detail)?;
        }
        Ok(())
    }
}

impl std::error::Error for ValidationErrors {}

impl ValidationErrors {
    /// Prefixes every pointer, e.g. with `/bridge`.
    pub fn prefixed(self, prefix: &str) -> ValidationErrors {
        ValidationErrors(
            self.0
                .into_iter()
                .map(|e| FieldError {
                    pointer: format!("{prefix}{}", e.pointer),
                    detail: e.detail,
                })
                .collect(),
        )
    }
}

#[derive(Default)]
struct Collector(Vec<FieldError>);

impl Collector {
    fn push(&mut self, pointer: String, detail: String) {
        self.0.push(FieldError { pointer, detail });
    }
    /// Finite, > 0 and within [`MAGNITUDE`].
    fn positive(&mut self, pointer: String, v: f64) -> bool {
        let (lo, hi) = MAGNITUDE;
        if !v.is_finite() {
            self.push(pointer, format!("must be a finite number, got {v}"));
            false
        } else if v <= 0.0 {
            self.push(pointer, format!("must be > 0, got {v}"));
            false
        } else if !(lo..=hi).contains(&v) {
            self.push(
                pointer,
                format!(
                    "must lie in [{lo:e}, {hi:e}] (double-precision range of the method), got {v:e}"
                ),
            );
            false
        } else {
            true
        }
    }
    fn finite(&mut self, pointer: String, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.push(pointer, format!("must be a finite number, got {v}"));
            false
        }
    }
}

/// Validates and resolves a description.
pub(super) fn build(input: BridgeInput) -> Result<Bridge, ValidationErrors> {
    let mut c = Collector::default();
    c.positive("/gravity".into(), input.gravity);
    let n = input.spans.len();
    if n == 0 {
        c.push("/spans".into(), "must hold at least one span".into());
    }
    for (i, s) in input.spans.iter().enumerate() {
        let p = |f: &str| format!("/spans/{i}/{f}");
        c.positive(p("length"), s.length);
        c.positive(p("dead_load"), s.dead_load);
        c.positive(p("youngs_modulus"), s.youngs_modulus);
        c.positive(p("shear_modulus"), s.shear_modulus);
        c.positive(p("moment_of_inertia"), s.moment_of_inertia);
        c.positive(p("area"), s.area);
        c.positive(p("shear_coefficient"), s.shear_coefficient);
    }

    let mut warnings = Vec::new();
    let mut cable = None;
    let mut towers = Vec::new();
    if let Some(ci) = &input.cable {
        c.positive("/cable/horizontal_tension".into(), ci.horizontal_tension);
        c.positive("/cable/youngs_modulus".into(), ci.youngs_modulus);
        c.positive("/cable/area".into(), ci.area);
        let mut segments = Vec::with_capacity(n);
        match &ci.segments {
            Some(segs) if segs.len() != n => c.push(
                "/cable/segments".into(),
                format!(
                    "must hold exactly one segment per span ({n}), got {}",
                    segs.len()
                ),
            ),
            _ => {}
        }
        for i in 0..n {
            let given = ci
                .segments
                .as_ref()
                .and_then(|s| s.get(i).copied())
                .unwrap_or_default();
            let p = |f: &str| format!("/cable/segments/{i}/{f}");
            let span = input.spans[i];
            let sag = match given.sag {
                Some(v) => {
                    c.positive(p("sag"), v);
                    v
                }
                None => span.dead_load * span.length * span.length / (8.0 * ci.horizontal_tension),
            };
            let chord_slope = given.chord_slope.unwrap_or(0.0);
            c.finite(p("chord_slope"), chord_slope);
            let lc = match given.virtual_length {
                Some(v) => {
                    c.positive(p("virtual_length"), v);
                    v
                }
                None => virtual_length(span.length, sag, chord_slope),
            };
            segments.push(CableSegment {
                sag,
                chord_slope,
                virtual_length: lc,
            });
        }
        match (ci.connection, &input.towers) {
            (Connection::Hinged, Some(ts)) => {
                if ts.len() + 1 != n {
                    c.push(
                        "/towers".into(),
                        format!(
                            "must hold exactly n - 1 = {} towers for {n} spans, got {}",
                            n.saturating_sub(1),
                            ts.len()
                        ),
                    );
                }
                for (j, t) in ts.iter().enumerate() {
                    if validate_tower(&mut c, j, t) {
                        towers.push(*t);
                    }
                }
            }
            (Connection::Hinged, None) if n > 1 => c.push(
                "/towers".into(),
                format!(
                    "is required with a hinged cable connection: {} towers",
                    n - 1
                ),
            ),
            (Connection::Roller, Some(ts)) => {
                for (j, t) in ts.iter().enumerate() {
                    validate_tower(&mut c, j, t);
                }
                warnings.push(
                    "towers are ignored with the roller connection (saddles move freely)"
                        .to_string(),
                );
            }
            _ => {}
        }
        cable = Some(Cable {
            horizontal_tension: ci.horizontal_tension,
            youngs_modulus: ci.youngs_modulus,
            area: ci.area,
            connection: ci.connection,
            segments,
        });
    } else if let Some(ts) = &input.towers {
        for (j, t) in ts.iter().enumerate() {
            validate_tower(&mut c, j, t);
        }
        warnings.push("towers are ignored without a cable".to_string());
    }

    if !c.0.is_empty() {
        return Err(ValidationErrors(c.0));
    }
    let mut bridge = Bridge {
        name: input.name,
        units: input.units,
        force_unit: input.force_unit,
        gravity: input.gravity,
        girder: input.girder,
        spans: input.spans,
        cable,
        towers,
        warnings,
        symmetric: false,
        flexibility: Vec::new(),
    };
    bridge.symmetric = is_mirror_symmetric(&bridge);
    bridge.flexibility = bridge.compute_cable_flexibility();
    let derived = conditioning(&bridge);
    if !derived.is_empty() {
        return Err(ValidationErrors(derived));
    }
    Ok(bridge)
}

/// Magnitudes the method handles in double precision: every positive input, and the derived
/// products of [`conditioning`], lie in `[1e-30, 1e30]` (the method multiplies stiffnesses,
/// lengths and frequencies; outside this range its products leave `f64`).
pub const MAGNITUDE: (f64, f64) = (1e-30, 1e30);

/// Derived quantities of a valid bridge that would leave the range the engine can evaluate
/// (products of stiffnesses, the cable geometry): field problems, pointing at the inputs.
fn conditioning(b: &Bridge) -> Vec<FieldError> {
    let (lo, hi) = MAGNITUDE;
    let mut errs = Vec::new();
    let mut check = |pointer: String, what: &str, v: f64| {
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            errs.push(FieldError {
                pointer,
                detail: format!("gives {what} = {v:e}, outside [{lo:e}, {hi:e}]"),
            });
        }
    };
    for (i, s) in b.spans().iter().enumerate() {
        check(
            format!("/spans/{i}/moment_of_inertia"),
            "E I",
            s.bending_stiffness(),
        );
        check(format!("/spans/{i}/area"), "k A G", s.shear_stiffness());
        check(
            format!("/spans/{i}/youngs_modulus"),
            "E A",
            s.youngs_modulus * s.area,
        );
        check(
            format!("/spans/{i}/dead_load"),
            "the mass per length w / g",
            b.mass_per_length(i),
        );
    }
    if let Some(c) = b.cable() {
        check("/cable/area".into(), "E_c A_c", c.youngs_modulus * c.area);
        for (i, seg) in c.segments.iter().enumerate() {
            let l = b.spans()[i].length;
            if seg.sag.is_nan() || seg.sag > l {
                errs.push(FieldError {
                    pointer: format!("/cable/segments/{i}/sag"),
                    detail: format!(
                        "the sag {:e} (given, or w L^2 / (8 H_w) by default) must not exceed the span length {l}",
                        seg.sag
                    ),
                });
            }
            if seg.virtual_length.is_nan() || seg.virtual_length > 100.0 * l {
                errs.push(FieldError {
                    pointer: format!("/cable/segments/{i}/virtual_length"),
                    detail: format!(
                        "the virtual length {:e} must not exceed 100 span lengths ({})",
                        seg.virtual_length,
                        100.0 * l
                    ),
                });
            }
        }
        if let Some(f) = b.cable_flexibility().iter().find(|f| !f.is_finite()) {
            errs.push(FieldError {
                pointer: "/cable".into(),
                detail: format!("the cable flexibility is not finite ({f})"),
            });
        }
    }
    for (j, t) in b.towers().iter().enumerate() {
        let ei = t.youngs_modulus * t.moment_of_inertia;
        if !(ei.is_finite() && (lo..=hi).contains(&ei)) {
            errs.push(FieldError {
                pointer: format!("/towers/{j}/moment_of_inertia"),
                detail: format!("gives E_t I_t = {ei:e}, outside [{lo:e}, {hi:e}]"),
            });
        }
        if !t.flexibility().is_finite() {
            errs.push(FieldError {
                pointer: format!("/towers/{j}/height"),
                detail: "the tower flexibility is not finite".into(),
            });
        }
    }
    errs
}

fn validate_tower(c: &mut Collector, j: usize, t: &Tower) -> bool {
    let p = |f: &str| format!("/towers/{j}/{f}");
    let mut ok = c.positive(p("height"), t.height);
    ok &= c.positive(p("youngs_modulus"), t.youngs_modulus);
    ok &= c.positive(p("moment_of_inertia"), t.moment_of_inertia);
    if !t.axial_force.is_finite() {
        c.push(
            p("axial_force"),
            format!("must be a finite number, got {}", t.axial_force),
        );
        ok = false;
    } else if t.axial_force > MAGNITUDE.1 {
        c.push(
            p("axial_force"),
            format!("must be <= {:e}, got {:e}", MAGNITUDE.1, t.axial_force),
        );
        ok = false;
    } else if t.axial_force < 0.0 {
        c.push(
            p("axial_force"),
            format!("must be >= 0 (compression), got {}", t.axial_force),
        );
        ok = false;
    }
    if ok {
        let kl = t.buckling_parameter();
        // Keep a margin so the flexibility tan(KL)/(KL) - 1 stays finite and meaningful.
        if kl >= std::f64::consts::FRAC_PI_2 * (1.0 - 1e-6) {
            c.push(
                p("axial_force"),
                format!(
                    "the tower buckles: K L = sqrt(N / (E_t I_t)) L_t = {kl:.6} must be < pi/2"
                ),
            );
            ok = false;
        }
    }
    ok
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

fn is_mirror_symmetric(b: &Bridge) -> bool {
    let n = b.spans.len();
    let spans_ok = (0..n).all(|i| {
        let (s, m) = (&b.spans[i], &b.spans[n - 1 - i]);
        close(s.length, m.length)
            && close(s.dead_load, m.dead_load)
            && close(s.youngs_modulus, m.youngs_modulus)
            && close(s.shear_modulus, m.shear_modulus)
            && close(s.moment_of_inertia, m.moment_of_inertia)
            && close(s.area, m.area)
            && close(s.shear_coefficient, m.shear_coefficient)
    });
    let cable_ok = b.cable.as_ref().is_none_or(|c| {
        (0..n).all(|i| {
            let (s, m) = (&c.segments[i], &c.segments[n - 1 - i]);
            close(s.sag, m.sag)
                && (s.chord_slope + m.chord_slope).abs()
                    <= 1e-9 * s.chord_slope.abs().max(m.chord_slope.abs())
                && close(s.virtual_length, m.virtual_length)
        })
    });
    let nt = b.towers.len();
    let towers_ok = (0..nt).all(|j| {
        let (t, m) = (&b.towers[j], &b.towers[nt - 1 - j]);
        close(t.height, m.height)
            && close(t.youngs_modulus, m.youngs_modulus)
            && close(t.moment_of_inertia, m.moment_of_inertia)
            && (close(t.axial_force, m.axial_force)
                || (t.axial_force == 0.0 && m.axial_force == 0.0))
    });
    spans_ok && cable_ok && towers_ok
}
