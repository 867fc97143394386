use bridge_dynamics::engine::frequency::flexibility_matrix;
use bridge_dynamics::model::*;
fn main() {
    let sp = |l, w, i, a, k| Span {
        length: l,
        dead_load: w,
        youngs_modulus: 2.1e7,
        shear_modulus: 8.1e6,
        moment_of_inertia: i,
        area: a,
        shear_coefficient: k,
    };
    let spans = vec![
        sp(
            1487.4773669223914,
            13.651928086920242,
            0.12299434236445345,
            1.0279642130921331,
            0.24524039107064463,
        ),
        sp(
            99.99092474597772,
            3.047948830699963,
            0.1204495745578945,
            0.36219462050175727,
            0.21020885178927295,
        ),
        sp(
            918.3929214439158,
            1.7945486659814758,
            0.1784187328830122,
            0.4969629312465495,
            0.5542976023145757,
        ),
        sp(
            32.05795286293011,
            30.762681540323083,
            2.206376193497564,
            0.022965610542753163,
            0.8355876259965888,
        ),
    ];
    for cable in [false, true] {
        let b = Bridge::new(BridgeInput {
            name: None,
            units: None,
            force_unit: None,
            gravity: 9.81,
            girder: Girder::Continuous,
            spans: spans.clone(),
            cable: cable.then(|| CableInput {
                horizontal_tension: 711.4567406787081,
                youngs_modulus: 2e7,
                area: 0.11742615866287978,
                connection: Connection::Hinged,
                segments: None,
            }),
            towers: Some(vec![
                Tower {
                    height: 218.51247600354864,
                    youngs_modulus: 2.1e7,
                    moment_of_inertia: 5.449509141693263,
                    axial_force: 0.0
                };
                3
            ]),
        })
        .unwrap();
        for model in [GirderModel::Exact, GirderModel::Paper] {
            for (sh, ro) in [(true, false), (false, false)] {
                let th = Theory {
                    shear_deformation: sh,
                    rotary_inertia: ro,
                    model,
                };
                for w in [0.001, 0.01, 0.048] {
                    let phi = flexibility_matrix(&b, &th, w).unwrap();
                    println!(
                        "cable={cable} {model:?} shear={sh} w={w}: eig {:?}  asym {:.2e}",
                        phi.clone()
                            .symmetric_eigenvalues()
                            .iter()
                            .copied()
                            .collect::<Vec<f64>>(),
                        (&phi - phi.transpose()).amax() / phi.amax()
                    );
                }
            }
        }
    }
}
