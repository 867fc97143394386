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
    let suspended: Vec<bool> = match (&input.suspended, &input.cable) {
        (Some(given), _) if given.len() != n => {
            c.push(
                "/spans".into(),
                format!(
                    "suspended: one flag per span ({n}) expected, got {}",
                    given.len()
                ),
            );
            vec![false; n]
        }
        (Some(given), Some(_)) => given.clone(),
        (None, Some(_)) => vec![true; n],
        (Some(_), None) => {
            warnings.push("spans' suspended flags are ignored without a cable".to_string());
            vec![false; n]
        }
        (None, None) => vec![false; n],
    };
    let mut cable = None;
    let mut towers = Vec::new();
    let mut unknowns = CableUnknowns {
        loading: vec![None; n],
        segment: vec![None; n],
        ..CableUnknowns::default()
    };
    if let Some(ci) = &input.cable {
        c.positive("/cable/horizontal_tension".into(), ci.horizontal_tension);
        c.positive("/cable/youngs_modulus".into(), ci.youngs_modulus);
        c.positive("/cable/area".into(), ci.area);
        let segments = cable_segments(&mut c, &input.spans, &suspended, ci);
        let backstays = backstays(&mut c, ci, &segments);
        unknowns = cable_unknowns(ci.connection, &suspended, &segments, &backstays);
        match ci.connection {
            Connection::Hinged => {
                towers = saddle_towers(&mut c, &input.towers, &segments, &backstays, &unknowns);
            }
            Connection::Roller => {
                if let Some(ts) = &input.towers {
                    for (j, t) in ts.iter().enumerate() {
                        if let Some(t) = t {
                            validate_tower(&mut c, &format!("/towers/{j}"), t);
                        }
                    }
                    warnings.push(
                        "towers are ignored with the roller connection (saddles move freely)"
                            .to_string(),
                    );
                }
            }
        }
        cable = Some(Cable {
            horizontal_tension: ci.horizontal_tension,
            youngs_modulus: ci.youngs_modulus,
            area: ci.area,
            connection: ci.connection,
            segments,
            backstays,
        });
    } else if let Some(ts) = &input.towers {
        for (j, t) in ts.iter().enumerate() {
            if let Some(t) = t {
                validate_tower(&mut c, &format!("/towers/{j}"), t);
            }
        }
        warnings.push("towers are ignored without a cable".to_string());
    }
    let supports = supports(&mut c, &input);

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
        suspended,
        cable,
        towers,
        supports,
        ends: input.ends,
        warnings,
        symmetric: false,
        unknowns,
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

/// The cable above every span: a suspended span's segment (sag by default `w L^2 / (8 H_w)`),
/// a free segment over an unsuspended span (straight by default: `L (1 + s^2)^(3/2)`), or none.
/// Checks that suspended spans have one and that the cable is one piece suspending some span.
fn cable_segments(
    c: &mut Collector,
    spans: &[Span],
    suspended: &[bool],
    ci: &CableInput,
) -> Vec<Option<CableSegment>> {
    let n = spans.len();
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
    let mut out = Vec::with_capacity(n);
    for (i, span) in spans.iter().enumerate() {
        let given = match &ci.segments {
            Some(segs) => segs
                .get(i)
                .copied()
                .unwrap_or(Some(CableSegmentInput::default())),
            // Without segments the cable runs over the suspended spans only.
            None => suspended[i].then(CableSegmentInput::default),
        };
        let Some(given) = given else {
            if suspended[i] {
                c.push(
                    format!("/cable/segments/{i}"),
                    format!(
                        "is null (no cable above span {}), but span {} is suspended: its hangers need the cable",
                        i + 1,
                        i + 1
                    ),
                );
            }
            out.push(None);
            continue;
        };
        let p = |f: &str| format!("/cable/segments/{i}/{f}");
        let sag = match given.sag {
            Some(v) => {
                c.positive(p("sag"), v);
                v
            }
            None if suspended[i] => {
                span.dead_load * span.length * span.length / (8.0 * ci.horizontal_tension)
            }
            None => 0.0,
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
        out.push(Some(CableSegment {
            sag,
            chord_slope,
            virtual_length: lc,
        }));
    }
    let with_cable: Vec<usize> = (0..out.len()).filter(|&i| out[i].is_some()).collect();
    if let (Some(&first), Some(&last)) = (with_cable.first(), with_cable.last())
        && last - first + 1 != with_cable.len()
    {
        let gaps: Vec<String> = (first..last)
            .filter(|&i| out[i].is_none())
            .map(|i| (i + 1).to_string())
            .collect();
        c.push(
            "/cable/segments".into(),
            format!(
                "the cable must be one piece: no cable above span(s) {} between spans {} and {} that have one",
                gaps.join(", "),
                first + 1,
                last + 1
            ),
        );
    }
    if !suspended.iter().any(|&s| s) && n > 0 {
        c.push(
            "/spans".into(),
            "the cable suspends no span: at least one span must be suspended (spans[i].suspended)"
                .into(),
        );
    }
    out
}

/// The backstays, each beyond a girder end the cable reaches, with its tower under hinged
/// saddles (required) and none under rollers.
fn backstays(
    c: &mut Collector,
    ci: &CableInput,
    segments: &[Option<CableSegment>],
) -> [Option<Backstay>; 2] {
    let mut out = [None, None];
    for (k, side) in ["left", "right"].into_iter().enumerate() {
        let Some(b) = ci.backstays[k] else { continue };
        let p = format!("/cable/backstays/{side}");
        let end_segment = if k == 0 {
            segments.first()
        } else {
            segments.last()
        };
        if !matches!(end_segment, Some(Some(_))) {
            c.push(
                p.clone(),
                format!(
                    "the cable does not reach the girder's {side} end (its cable segment is null): a backstay continues the cable beyond it"
                ),
            );
        }
        // 0 is the inextensible limit: the anchorage holds the saddle in place.
        if b.virtual_length != 0.0 {
            c.positive(format!("{p}/virtual_length"), b.virtual_length);
        }
        match (ci.connection, &b.tower) {
            (Connection::Hinged, None) => c.push(
                format!("{p}/tower"),
                "is required with hinged saddles: the saddle at the girder end is hinged to its tower"
                    .into(),
            ),
            (Connection::Hinged, Some(t)) => {
                validate_tower(c, &format!("{p}/tower"), t);
            }
            (Connection::Roller, Some(_)) => c.push(
                format!("{p}/tower"),
                "a backstay tower needs hinged saddles: with roller saddles the tower takes no cable force (omit it)"
                    .into(),
            ),
            (Connection::Roller, None) => {}
        }
        out[k] = Some(b);
    }
    out
}

/// Numbers the cable unknowns: one for rollers; for hinged saddles, left to right, the left
/// backstay, every segment, the right backstay.
fn cable_unknowns(
    connection: Connection,
    suspended: &[bool],
    segments: &[Option<CableSegment>],
    backstays: &[Option<Backstay>; 2],
) -> CableUnknowns {
    // `next`: the unknowns numbered so far (rollers: all parts share unknown 0).
    let mut next = 0;
    let mut take = |present: bool| {
        present.then(|| match connection {
            Connection::Hinged => {
                next += 1;
                next - 1
            }
            Connection::Roller => {
                next = 1;
                0
            }
        })
    };
    let left = take(backstays[0].is_some());
    let segment: Vec<Option<usize>> = segments.iter().map(|s| take(s.is_some())).collect();
    let right = take(backstays[1].is_some());
    let loading = segment
        .iter()
        .zip(suspended)
        .map(|(u, &s)| if s { *u } else { None })
        .collect();
    CableUnknowns {
        count: next,
        loading,
        segment,
        backstays: [left, right],
    }
}

/// The towers of hinged saddles: one at every interior support where cable segments meet
/// (required), optional where the cable ends on a support (`null` is a rigid anchorage there),
/// none where no cable runs; and the backstays' towers at the girder ends.
fn saddle_towers(
    c: &mut Collector,
    given: &Option<Vec<Option<Tower>>>,
    segments: &[Option<CableSegment>],
    backstays: &[Option<Backstay>; 2],
    unknowns: &CableUnknowns,
) -> Vec<SaddleTower> {
    let n = segments.len();
    let mut out = Vec::new();
    if let Some(b) = backstays[0]
        && let Some(t) = b.tower
    {
        out.push(SaddleTower {
            support: 0,
            tower: t,
            left: unknowns.backstays[0],
            right: unknowns.segment[0],
        });
    }
    match given {
        Some(ts) if ts.len() + 1 != n => c.push(
            "/towers".into(),
            format!(
                "must hold exactly n - 1 = {} towers for {n} spans, got {}",
                n.saturating_sub(1),
                ts.len()
            ),
        ),
        None if (1..n).any(|j| segments[j - 1].is_some() && segments[j].is_some()) => c.push(
            "/towers".into(),
            format!(
                "is required with a hinged cable connection: {} entries, a tower where cable segments meet",
                n - 1
            ),
        ),
        _ => {}
    }
    for j in 1..n {
        let tower = given
            .as_ref()
            .and_then(|ts| ts.get(j - 1).copied().flatten());
        let (left, right) = (unknowns.segment[j - 1], unknowns.segment[j]);
        let p = format!("/towers/{}", j - 1);
        match (tower, left.is_some() && right.is_some(), left.or(right).is_some()) {
            (None, true, _) if given.as_ref().is_some_and(|ts| ts.len() + 1 == n) => c.push(
                p,
                format!(
                    "is null (a pier without a saddle), but cable segments meet at support {j}: their hinged saddle needs a tower"
                ),
            ),
            (Some(_), _, false) => c.push(
                p,
                format!(
                    "no cable runs over support {j}: a tower there carries no saddle (give null for a pier)"
                ),
            ),
            (Some(t), _, true) if validate_tower(c, &p, &t) => out.push(SaddleTower {
                support: j,
                tower: t,
                left,
                right,
            }),
            _ => {}
        }
    }
    if let Some(b) = backstays[1]
        && let Some(t) = b.tower
    {
        out.push(SaddleTower {
            support: n,
            tower: t,
            left: unknowns.segment[n - 1],
            right: unknowns.backstays[1],
        });
    }
    out
}

/// The interior supports: the bridge-level girder unless overridden, rigid unless a bearing
/// stiffness (> 0) is given.
fn supports(c: &mut Collector, input: &BridgeInput) -> Vec<Support> {
    let n = input.spans.len();
    let interior = n.saturating_sub(1);
    if let Some(s) = &input.supports
        && s.len() != interior
    {
        c.push(
            "/supports".into(),
            format!(
                "must hold exactly n - 1 = {interior} interior supports for {n} spans, got {}",
                s.len()
            ),
        );
    }
    (0..interior)
        .map(|k| {
            let given = input
                .supports
                .as_ref()
                .and_then(|s| s.get(k).copied())
                .unwrap_or_default();
            if let Some(st) = given.stiffness {
                c.positive(format!("/supports/{k}/stiffness"), st);
            }
            Support {
                girder: given.girder.unwrap_or(input.girder),
                stiffness: given.stiffness,
            }
        })
        .collect()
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
            let Some(seg) = seg else { continue };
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
    for st in b.towers() {
        let t = &st.tower;
        let p = tower_pointer(b, st);
        let ei = t.youngs_modulus * t.moment_of_inertia;
        if !(ei.is_finite() && (lo..=hi).contains(&ei)) {
            errs.push(FieldError {
                pointer: format!("{p}/moment_of_inertia"),
                detail: format!("gives E_t I_t = {ei:e}, outside [{lo:e}, {hi:e}]"),
            });
        }
        if !t.flexibility().is_finite() {
            errs.push(FieldError {
                pointer: format!("{p}/height"),
                detail: "the tower flexibility is not finite".into(),
            });
        }
    }
    errs
}

/// Where a saddle tower was given: `/towers/{j-1}` for interior support `j`, or a backstay's.
pub fn tower_pointer(b: &Bridge, t: &SaddleTower) -> String {
    if t.support == 0 {
        "/cable/backstays/left/tower".into()
    } else if t.support == b.spans().len() {
        "/cable/backstays/right/tower".into()
    } else {
        format!("/towers/{}", t.support - 1)
    }
}

fn validate_tower(c: &mut Collector, pointer: &str, t: &Tower) -> bool {
    let p = |f: &str| format!("{pointer}/{f}");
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
    let segment_mirrors = |s: &Option<CableSegment>, m: &Option<CableSegment>| match (s, m) {
        (None, None) => true,
        (Some(s), Some(m)) => {
            close(s.sag, m.sag)
                && (s.chord_slope + m.chord_slope).abs()
                    <= 1e-9 * s.chord_slope.abs().max(m.chord_slope.abs())
                && close(s.virtual_length, m.virtual_length)
        }
        _ => false,
    };
    let tower_mirrors = |t: &Tower, m: &Tower| {
        close(t.height, m.height)
            && close(t.youngs_modulus, m.youngs_modulus)
            && close(t.moment_of_inertia, m.moment_of_inertia)
            && (close(t.axial_force, m.axial_force)
                || (t.axial_force == 0.0 && m.axial_force == 0.0))
    };
    let cable_ok = b.cable.as_ref().is_none_or(|c| {
        (0..n).all(|i| segment_mirrors(&c.segments[i], &c.segments[n - 1 - i]))
            && match (&c.backstays[0], &c.backstays[1]) {
                (None, None) => true,
                (Some(l), Some(r)) => {
                    close(l.virtual_length, r.virtual_length)
                        && match (&l.tower, &r.tower) {
                            (None, None) => true,
                            (Some(a), Some(b)) => tower_mirrors(a, b),
                            _ => false,
                        }
                }
                _ => false,
            }
    });
    let suspension_ok = (0..n).all(|i| b.suspended[i] == b.suspended[n - 1 - i]);
    let nt = b.towers.len();
    let towers_ok = (0..nt).all(|j| {
        let (t, m) = (&b.towers[j], &b.towers[nt - 1 - j]);
        t.support + m.support == n && tower_mirrors(&t.tower, &m.tower)
    });
    let ns = b.supports.len();
    let supports_ok = (0..ns).all(|k| {
        let (s, m) = (&b.supports[k], &b.supports[ns - 1 - k]);
        s.girder == m.girder
            && match (s.stiffness, m.stiffness) {
                (None, None) => true,
                (Some(a), Some(b)) => close(a, b),
                _ => false,
            }
    });
    let ends_ok = b.ends.left == b.ends.right;
    spans_ok && cable_ok && suspension_ok && towers_ok && supports_ok && ends_ok
}
