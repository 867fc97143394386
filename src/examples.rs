//! The paper's example bridge (Innoshima, Table 3) as a ready model, in tonne-force, metre, second.
//!
//! The readings of the paper notes: girder area `A = I_2 / (r^2 L_2^2)` in every span with
//! `r = 0.01`, `k = pi E / G` with `pi = 0.2`, side-span cable chords inclined at 0.32398, tower
//! height 135.9491 m, `N = (w_1 L_1 + w_2 L_2) / 2 = 10455.6 t`.

use crate::model::*;

/// Axial force of the towers in Table 3's `N != 0` column.
pub const INNOSHIMA_TOWER_FORCE: f64 = 10455.6;

/// The Innoshima bridge with the given girder, cable connection and tower axial force.
pub fn innoshima(girder: Girder, connection: Connection, axial: f64) -> Bridge {
    Bridge::new(innoshima_input(girder, connection, axial)).expect("the paper's example is valid")
}

/// The Innoshima bridge as an unvalidated model input (tonne-force, metre, second).
pub fn innoshima_input(girder: Girder, connection: Connection, axial: f64) -> BridgeInput {
    let side = Span {
        length: 250.0,
        dead_load: 21.09,
        youngs_modulus: 2.1e7,
        shear_modulus: 8.1e6,
        moment_of_inertia: 4.216,
        area: 0.0827121,
        shear_coefficient: 0.518519,
    };
    let main = Span {
        length: 770.0,
        dead_load: 20.31,
        moment_of_inertia: 4.904,
        ..side
    };
    let tower = Tower {
        height: 135.9491,
        youngs_modulus: 2.1e7,
        moment_of_inertia: 6.640,
        axial_force: axial,
    };
    let seg = |sag, chord_slope| CableSegmentInput {
        sag: Some(sag),
        chord_slope: Some(chord_slope),
        virtual_length: None,
    };
    BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder,
        spans: vec![side, main, side],
        cable: Some(CableInput {
            horizontal_tension: 19806.0,
            youngs_modulus: 2.0e7,
            area: 0.4562,
            connection,
            segments: Some(vec![
                Some(seg(8.319, 0.32398)),
                Some(seg(76.0, 0.0)),
                Some(seg(8.319, -0.32398)),
            ]),
            backstays: [None, None],
        }),
        towers: Some(vec![Some(tower), Some(tower)]),
        suspended: None,
        supports: None,
        ends: Default::default(),
    }
}

/// The Innoshima bridge in kN, m and s (`force_unit: "kN"`): every force and every modulus of
/// the tonne-force model times 9.81, so that built-in railway data (HSLM trains in kN, EN 1991-2
/// damping) can be combined with it. Its frequencies are those of [`innoshima`].
pub fn innoshima_kn(girder: Girder, connection: Connection, axial: f64) -> Bridge {
    const KN: f64 = 9.81;
    let mut input = innoshima_input(girder, connection, axial * KN);
    input.force_unit = Some("kN".into());
    input.units = Some("kN, m, s".into());
    for s in &mut input.spans {
        s.dead_load *= KN;
        s.youngs_modulus *= KN;
        s.shear_modulus *= KN;
    }
    if let Some(c) = &mut input.cable {
        c.horizontal_tension *= KN;
        c.youngs_modulus *= KN;
    }
    if let Some(towers) = &mut input.towers {
        for tw in towers.iter_mut().flatten() {
            tw.youngs_modulus *= KN;
        }
    }
    Bridge::new(input).expect("the kN model is the tonne-force one rescaled")
}

/// The measuring points of the `innoshima-hslm-envelope` example: 1/8 .. 7/8 of the main span
/// (span index 1), then mid-span of the side spans (indices 0 and 2).
pub fn innoshima_hslm_points() -> Vec<crate::engine::response::MeasuringPoint> {
    use crate::engine::response::MeasuringPoint;
    let mut pts: Vec<MeasuringPoint> = (1..8)
        .map(|k| MeasuringPoint {
            span: 1,
            x: 770.0 * k as f64 / 8.0,
        })
        .collect();
    pts.push(MeasuringPoint { span: 0, x: 125.0 });
    pts.push(MeasuringPoint { span: 2, x: 125.0 });
    pts
}

/// A chain of `n` spans (>= 1) in the proportions of the paper's bridge (tonne-force, m, s):
/// 250 m side spans at both ends, 770 m spans between, the paper's cable (`cable`: its
/// connection, or none) and one of its towers per pier with a hinged cable. The cases of the
/// mode solve's work estimate (`examples/calibrate_modes.rs`), up to the server's 100 spans.
pub fn chain(n: usize, girder: Girder, cable: Option<Connection>) -> Bridge {
    let side = Span {
        length: 250.0,
        dead_load: 21.09,
        youngs_modulus: 2.1e7,
        shear_modulus: 8.1e6,
        moment_of_inertia: 4.216,
        area: 0.0827121,
        shear_coefficient: 0.518519,
    };
    let main = Span {
        length: 770.0,
        dead_load: 20.31,
        moment_of_inertia: 4.904,
        ..side
    };
    let spans: Vec<Span> = (0..n)
        .map(|i| {
            if n > 2 && i > 0 && i + 1 < n {
                main
            } else {
                side
            }
        })
        .collect();
    let seg = |i: usize| {
        let (sag, slope) = if n > 2 && i > 0 && i + 1 < n {
            (76.0, 0.0)
        } else if i == 0 {
            (8.319, 0.32398)
        } else {
            (8.319, -0.32398)
        };
        CableSegmentInput {
            sag: Some(sag),
            chord_slope: Some(slope),
            virtual_length: None,
        }
    };
    let tower = Tower {
        height: 135.9491,
        youngs_modulus: 2.1e7,
        moment_of_inertia: 6.640,
        axial_force: 10455.6,
    };
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder,
        spans,
        cable: cable.map(|connection| CableInput {
            horizontal_tension: 19806.0,
            youngs_modulus: 2.0e7,
            area: 0.4562,
            connection,
            segments: Some((0..n).map(|i| Some(seg(i))).collect()),
            backstays: [None, None],
        }),
        towers: (cable == Some(Connection::Hinged)).then(|| vec![Some(tower); n - 1]),
        suspended: None,
        supports: None,
        ends: Default::default(),
    })
    .expect("a valid chain")
}
