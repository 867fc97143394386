//! Shared model helpers of the cross-check, property and closed-form tests: bridges, theories and
//! the engine's modes and counts (not every test module uses every helper).

use super::fe::Section;
use bridge_dynamics::engine::global::SpanShape;
use bridge_dynamics::engine::modes::Solver;
use bridge_dynamics::engine::{Mode, ModeLimit, natural_modes};
use bridge_dynamics::examples::innoshima_input;
use bridge_dynamics::model::{
    Backstay, Bridge, BridgeInput, CableInput, CableSegmentInput, Connection, Ends, Girder,
    GirderModel, Span, SupportInput, Theory, Tower,
};

/// The exact (self-adjoint) model with the given switches.
pub fn exact(shear: bool, rotary: bool) -> Theory {
    Theory {
        shear_deformation: shear,
        rotary_inertia: rotary,
        model: GirderModel::Exact,
    }
}

/// The paper's model (Eq. 16) with the given switches.
pub fn paper(shear: bool, rotary: bool) -> Theory {
    Theory {
        shear_deformation: shear,
        rotary_inertia: rotary,
        model: GirderModel::Paper,
    }
}

/// The first `k` engine modes.
pub fn engine_modes(bridge: &Bridge, theory: Theory, k: usize) -> Vec<Mode> {
    natural_modes(
        bridge,
        theory,
        ModeLimit {
            max_modes: Some(k),
            max_omega: None,
        },
    )
    .expect("engine solves")
    .modes
}

/// The engine's count of natural circular frequencies below `omega`.
pub fn engine_count(bridge: &Bridge, theory: Theory, omega: f64) -> usize {
    Solver::new(bridge, theory)
        .count_below(omega)
        .expect("engine counts")
}

/// Largest real wavenumber `k` (rad/m) of a span section at `omega` in the exact model: the
/// largest positive root `u = k^2` of the dispersion relation of `V = sin(k x)`,
/// `((kAG + H) u - rho w^2)(EI u + kAG - J w^2) - (kAG)^2 u = 0`
/// (shear off: `EI u^2 + (H - J w^2) u - rho w^2 = 0`).
pub fn max_wavenumber(sec: &Section, omega: f64) -> f64 {
    let w2 = omega * omega;
    let (a, b, c) = match sec.kag {
        Some(kag) => (
            (kag + sec.tension) * sec.ei,
            sec.tension * kag - (kag + sec.tension) * sec.j * w2 - sec.rho * w2 * sec.ei,
            -sec.rho * w2 * (kag - sec.j * w2),
        ),
        None => (sec.ei, sec.tension - sec.j * w2, -sec.rho * w2),
    };
    let disc = (b * b - 4.0 * a * c).max(0.0).sqrt();
    let roots = [(-b + disc) / (2.0 * a), (-b - disc) / (2.0 * a)];
    roots.iter().copied().fold(0.0f64, f64::max).sqrt()
}

/// Simply supported span frequencies `omega^2` for half-wave number `n` in the exact model
/// (both branches; the second is infinite without rotary inertia or without shear):
/// the 2x2 problem of `V = sin(k x)`, `Theta = t cos(k x)`, `k = n pi / L`,
/// `rho J W^2 - [rho (EI u + kAG) + J (kAG + H) u] W + (kAG + H) EI u^2 + H kAG u = 0`, `u = k^2`.
pub fn ss_exact(sec: &Section, length: f64, n: usize) -> (f64, f64) {
    let u = (n as f64 * std::f64::consts::PI / length).powi(2);
    let (rho, j, ei, h) = (sec.rho, sec.j, sec.ei, sec.tension);
    match sec.kag {
        None => ((ei * u * u + h * u) / (rho + j * u), f64::INFINITY),
        Some(kag) => {
            let a = rho * j;
            let b = rho * (ei * u + kag) + j * (kag + h) * u;
            let c = (kag + h) * ei * u * u + h * kag * u;
            if a == 0.0 {
                (c / b, f64::INFINITY)
            } else {
                let d = (b * b - 4.0 * a * c).max(0.0).sqrt();
                (2.0 * c / (b + d), (b + d) / (2.0 * a))
            }
        }
    }
}

/// Simply supported span frequencies `omega^2` for half-wave number `n` in the paper's model:
/// Eq. (16) with `lambda^2 = -(n pi)^2`, a quadratic in `B = b^2`:
/// `r^2 s^2 B^2 - ((n pi)^2 (r^2 + s^2) + 1) B + (n pi)^4 + c^2 (n pi)^2 = 0`.
pub fn ss_paper(span: &Span, gravity: f64, tension: f64, theory: &Theory, n: usize) -> (f64, f64) {
    let l2 = span.length * span.length;
    let ei = span.bending_stiffness();
    let r2 = if theory.rotary_inertia {
        span.moment_of_inertia / (span.area * l2)
    } else {
        0.0
    };
    let s2 = if theory.shear_deformation {
        ei / (span.shear_stiffness() * l2)
    } else {
        0.0
    };
    let c2 = tension * l2 / ei;
    let k2 = (n as f64 * std::f64::consts::PI).powi(2);
    let a = r2 * s2;
    let b = k2 * (r2 + s2) + 1.0;
    let c = k2 * k2 + c2 * k2;
    let to_w2 = gravity * ei / (span.dead_load * l2 * l2);
    if a == 0.0 {
        (c / b * to_w2, f64::INFINITY)
    } else {
        let d = (b * b - 4.0 * a * c).max(0.0).sqrt();
        (2.0 * c / (b + d) * to_w2, (b + d) / (2.0 * a) * to_w2)
    }
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on `P_n`).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// Composite Gauss-Legendre (8 points per panel) of `f(xi)` over `[0, 1]`.
pub fn integrate01(panels: usize, mut f: impl FnMut(f64) -> f64) -> f64 {
    let rule = gauss_legendre(8);
    let h = 1.0 / panels as f64;
    let mut s = 0.0;
    for p in 0..panels {
        let a = p as f64 * h;
        for &(x, w) in &rule {
            s += 0.5 * h * w * f(a + 0.5 * h * (x + 1.0));
        }
    }
    s
}

/// Panels per span that resolve the waves of a mode of circular frequency `omega`.
pub fn panels(bridge: &Bridge, theory: &Theory, i: usize, omega: f64) -> usize {
    let sec = Section::of(bridge, i, theory);
    let half_waves = max_wavenumber(&sec, omega) * bridge.spans()[i].length / std::f64::consts::PI;
    (2.0 * half_waves).ceil() as usize + 8
}

/// The mass inner product `sum_i (w_i/g) int (V_a V_b + (I_i/A_i) Theta_a Theta_b) dx` by this
/// crate's own quadrature (independent of the engine's `mass_product`).
pub fn mass_inner(
    bridge: &Bridge,
    theory: &Theory,
    omega: f64,
    a: &[SpanShape],
    b: &[SpanShape],
) -> f64 {
    let mut total = 0.0;
    for (i, s) in bridge.spans().iter().enumerate() {
        let rot = if theory.rotary_inertia {
            s.moment_of_inertia / s.area
        } else {
            0.0
        };
        let p = panels(bridge, theory, i, omega);
        let integral = integrate01(p, |xi| {
            a[i].deflection(xi) * b[i].deflection(xi) + rot * a[i].slope(xi) * b[i].slope(xi)
        });
        total += bridge.mass_per_length(i) * s.length * integral;
    }
    total
}

/// `int_0^L V dx` of one span of a mode.
pub fn span_integral(bridge: &Bridge, theory: &Theory, omega: f64, i: usize, s: &SpanShape) -> f64 {
    let p = panels(bridge, theory, i, omega);
    bridge.spans()[i].length * integrate01(p, |xi| s.deflection(xi))
}

/// Midpoints between consecutive distinct values whose half gap exceeds `rel_gap` (relative),
/// with the number of values below each.
pub fn midpoints(sorted: &[f64], rel_gap: f64) -> Vec<(f64, usize)> {
    let mut out = Vec::new();
    for k in 0..sorted.len().saturating_sub(1) {
        let (a, b) = (sorted[k], sorted[k + 1]);
        if (b - a) > 2.0 * rel_gap * a {
            out.push((0.5 * (a + b), k + 1));
        }
    }
    out
}

/// A plain span.
pub fn span(length: f64, dead_load: f64, ei: f64, i_over_a: f64, kag: f64) -> Span {
    // E = 2.1e7, G = 8.1e6; I from EI, A from I/A, k from kAG.
    let e = 2.1e7;
    let g = 8.1e6;
    let i = ei / e;
    let a = i / i_over_a;
    Span {
        length,
        dead_load,
        youngs_modulus: e,
        shear_modulus: g,
        moment_of_inertia: i,
        area: a,
        shear_coefficient: kag / (a * g),
    }
}

/// A bridge without cable.
pub fn beam(girder: Girder, spans: Vec<Span>, gravity: f64) -> Bridge {
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity,
        girder,
        spans,
        cable: None,
        towers: None,
        suspended: None,
        supports: None,
        ends: Default::default(),
    })
    .expect("valid bridge")
}

/// A suspension bridge with explicit cable data.
pub fn suspension(
    girder: Girder,
    spans: Vec<Span>,
    tension: f64,
    eca: f64,
    connection: Connection,
    virtual_lengths: Option<Vec<f64>>,
    towers: Option<Vec<Tower>>,
) -> Bridge {
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder,
        spans,
        cable: Some(CableInput {
            horizontal_tension: tension,
            youngs_modulus: 2.0e7,
            area: eca / 2.0e7,
            connection,
            segments: virtual_lengths.map(|v| {
                v.into_iter()
                    .map(|lc| {
                        Some(CableSegmentInput {
                            sag: None,
                            chord_slope: None,
                            virtual_length: Some(lc),
                        })
                    })
                    .collect()
            }),
            backstays: [None, None],
        }),
        towers: towers.map(|ts| ts.into_iter().map(Some).collect()),
        suspended: None,
        supports: None,
        ends: Default::default(),
    })
    .expect("valid bridge")
}

/// Relative difference.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Brent-free robust root of a continuous function with a sign change on `[a, b]` (bisection
/// to the last bit, then a secant polish).
pub fn bisect(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let mut fa = f(a);
    let fb = f(b);
    assert!(fa * fb <= 0.0, "no sign change on [{a}, {b}]: {fa} {fb}");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if fa * fm < 0.0 {
            b = m;
        } else {
            a = m;
            fa = fm;
        }
    }
    0.5 * (a + b)
}

/// The span length of [`simple_beam`] [m].
pub const BEAM_LENGTH: f64 = 20.0;

/// A 20 m simply supported span without a cable (statically determinate): the textbook beam
/// of the static and moving-load checks.
pub fn simple_beam() -> Bridge {
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder: Girder::Hinged,
        spans: vec![Span {
            length: BEAM_LENGTH,
            dead_load: 98.1,
            youngs_modulus: 2.0e8,
            shear_modulus: 8.0e7,
            moment_of_inertia: 0.01,
            area: 0.5,
            shear_coefficient: 0.8,
        }],
        cable: None,
        towers: None,
        suspended: None,
        supports: None,
        ends: Default::default(),
    })
    .unwrap()
}

/// The paper's bridge in four forms: hinged and continuous girders, roller and hinged saddles.
pub fn paper_forms() -> Vec<(&'static str, Bridge)> {
    use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
    vec![
        (
            "hinged girder, roller",
            innoshima(Girder::Hinged, Connection::Roller, 0.0),
        ),
        (
            "hinged girder, hinged N!=0",
            innoshima(Girder::Hinged, Connection::Hinged, INNOSHIMA_TOWER_FORCE),
        ),
        (
            "continuous girder, roller",
            innoshima(Girder::Continuous, Connection::Roller, 0.0),
        ),
        (
            "continuous girder, hinged N=0",
            innoshima(Girder::Continuous, Connection::Hinged, 0.0),
        ),
    ]
}

/// A bridge without cable, with interior supports and ends as given (issue 11).
pub fn beam_as_built(
    girder: Girder,
    spans: Vec<Span>,
    supports: Option<Vec<SupportInput>>,
    ends: Ends,
) -> Bridge {
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder,
        spans,
        cable: None,
        towers: None,
        suspended: None,
        supports,
        ends,
    })
    .expect("valid beam")
}

/// The paper's side span (250 m) and main span (770 m), tonne-force, metre, second.
pub fn paper_spans() -> (Span, Span) {
    let input = innoshima_input(Girder::Hinged, Connection::Roller, 0.0);
    (input.spans[0], input.spans[1])
}

/// The paper's tower with axial force `axial`.
pub fn paper_tower(axial: f64) -> Tower {
    let input = innoshima_input(Girder::Hinged, Connection::Hinged, axial);
    input.towers.expect("hinged saddles have towers")[0].expect("a tower")
}

/// A cable segment with the given sag and chord slope.
pub fn seg(sag: f64, chord_slope: f64) -> Option<CableSegmentInput> {
    Some(CableSegmentInput {
        sag: Some(sag),
        chord_slope: Some(chord_slope),
        virtual_length: None,
    })
}

/// A cable segment given by its virtual length (a free segment over an unsuspended span).
pub fn free_seg(virtual_length: f64) -> Option<CableSegmentInput> {
    Some(CableSegmentInput {
        sag: None,
        chord_slope: None,
        virtual_length: Some(virtual_length),
    })
}

/// The side spans' virtual length of the paper's cable (paper notes: 292.93 m).
pub const PAPER_SIDE_VIRTUAL_LENGTH: f64 = 292.93;

/// A bridge as built with the paper's cable (`H_w`, `E_c`, `A_c`) over the given segments.
#[allow(clippy::too_many_arguments)]
pub fn as_built(
    girder: Girder,
    spans: Vec<Span>,
    suspended: Option<Vec<bool>>,
    connection: Connection,
    segments: Vec<Option<CableSegmentInput>>,
    backstays: [Option<Backstay>; 2],
    towers: Option<Vec<Option<Tower>>>,
    supports: Option<Vec<SupportInput>>,
    ends: Ends,
) -> Bridge {
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder,
        spans,
        cable: Some(CableInput {
            horizontal_tension: 19806.0,
            youngs_modulus: 2.0e7,
            area: 0.4562,
            connection,
            segments: Some(segments),
            backstays,
        }),
        towers,
        suspended,
        supports,
        ends,
    })
    .expect("valid bridge")
}
