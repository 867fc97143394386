//! Moving-load response checks: Frýba's closed form for a simply supported Bernoulli-Euler beam
//! under a moving force (no cable), the exact statics, linearity, trains and sweeps.

use bridge_dynamics::engine::response::{
    Axle, Damping, FreeWindow, MeasuringPoint, MovingLoad, ResponseOptions,
    modal_static_deflection, moving_load_response,
};
use bridge_dynamics::engine::statics::{InfluenceLine, point_load};
use bridge_dynamics::engine::{Mode, ModeLimit, natural_modes};
use bridge_dynamics::model::{Bridge, BridgeInput, Girder, Span, Theory};

const L: f64 = 20.0;
const EI: f64 = 2.0e6;
const W: f64 = 98.1; // weight per length; m = 10 with g = 9.81

fn beam_span() -> Span {
    Span {
        length: L,
        dead_load: W,
        youngs_modulus: 2.0e8,
        shear_modulus: 8.0e7,
        moment_of_inertia: EI / 2.0e8,
        area: 0.5,
        shear_coefficient: 0.8,
    }
}

fn beam() -> Bridge {
    Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: Some("kN".into()),
        gravity: 9.81,
        girder: Girder::Hinged,
        spans: vec![beam_span()],
        cable: None,
        towers: None,
    })
    .unwrap()
}

fn modes(b: &Bridge, th: Theory, n: usize) -> Vec<Mode> {
    natural_modes(
        b,
        th,
        ModeLimit {
            max_modes: Some(n),
            max_omega: None,
        },
    )
    .unwrap()
    .modes
}

/// Frýba: alpha = v / (2 f1 L).
fn speed_of_alpha(modes: &[Mode], alpha: f64) -> f64 {
    alpha * 2.0 * modes[0].frequency() * L
}

#[test]
fn fryba_probe() {
    let b = beam();
    let th = Theory::bernoulli_euler();
    let ms = modes(&b, th, 60);
    let mid = MeasuringPoint {
        span: 0,
        x: L / 2.0,
    };
    let st = L * L * L / (48.0 * EI);
    for alpha in [0.1, 0.2, 0.25, 0.5, 0.617, 1.0, 1.5, 2.0] {
        let v = speed_of_alpha(&ms, alpha);
        let r = moving_load_response(
            &b,
            &th,
            &ms,
            &MovingLoad::single(1.0, v),
            &[mid],
            &ResponseOptions::default(),
        )
        .unwrap();
        let p = &r.points[0];
        println!(
            "alpha {alpha}: forced {:.6} free {:.6} static_modal {:.8} exact {:.8} (PL3/48EI {:.8})",
            p.dynamic_max.value / st,
            p.free_max.value / st,
            p.static_max.value / st,
            p.static_exact_max.value / st,
            1.0
        );
    }
}
