use bridge_dynamics::engine::frequency::flexibility_matrix;
use bridge_dynamics::engine::global::GlobalSystem;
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
            77.54607395935099,
            22.33463119546082,
            0.3088607554960048,
            0.08006855588748073,
            0.35804366994961173,
        ),
        sp(
            960.4541498817445,
            7.842018377015491,
            0.10856420944124985,
            0.02310478840953508,
            0.4414169442576644,
        ),
        sp(
            66.30635319582339,
            15.892809420457404,
            5.556273390302227,
            0.06454045096938688,
            0.10745979308630318,
        ),
    ];
    let b = Bridge::new(BridgeInput {
        name: None,
        units: None,
        force_unit: None,
        gravity: 9.81,
        girder: Girder::Continuous,
        spans,
        cable: Some(CableInput {
            horizontal_tension: 1283.5905060839823,
            youngs_modulus: 2e7,
            area: 0.10031678618137863,
            connection: Connection::Roller,
            segments: None,
        }),
        towers: None,
    })
    .unwrap();
    let th = Theory {
        shear_deformation: true,
        rotary_inertia: false,
        model: GirderModel::Exact,
    };
    let p = 0.42542986414944994;
    for e in [
        -1e-6, -1e-8, -1e-9, -3e-10, -1e-10, 1e-10, 2e-10, 4e-10, 4.06e-10, 1e-9, 1e-8, 1e-6,
    ] {
        let w = p * (1.0 + e);
        let g = GlobalSystem::new(&b, &th, w);
        let phi = flexibility_matrix(&b, &th, w).unwrap();
        println!(
            "e={e:+.2e} sigma={:.3e} det={:.3e}",
            g.singularity(),
            phi.determinant()
        );
    }
}
