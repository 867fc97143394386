//! Table 3 of the paper, hinged-span half: 30 periods, each within 1e-4 s (paper model, Eq. 16).

use bridge_dynamics::engine::{ModeLimit, Symmetry, natural_modes};
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
use bridge_dynamics::model::{Connection, Girder, Theory};

const ROLLER: ([f64; 5], [f64; 5]) = (
    [6.8640, 4.0821, 2.6645, 1.4206, 0.8981],
    [6.0397, 4.0431, 2.8013, 1.8830, 1.1103],
);
const HINGED_N0: ([f64; 5], [f64; 5]) = (
    [6.8640, 4.0671, 2.6645, 1.4206, 0.8981],
    [6.0169, 4.0411, 2.8012, 1.8830, 1.1103],
);
const HINGED_N: ([f64; 5], [f64; 5]) = (
    [6.8640, 4.0754, 2.6645, 1.4206, 0.8981],
    [6.0295, 4.0422, 2.8013, 1.8830, 1.1103],
);

/// Table 3 omits the exactly double side-span root (1.4514 s) in each family.
fn table_periods(periods: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = periods.to_vec();
    if let Some(pos) = out.iter().position(|p| (p - 1.4514).abs() < 5e-5) {
        out.remove(pos);
    }
    out.truncate(5);
    out
}

fn check(connection: Connection, axial: f64, expected: ([f64; 5], [f64; 5])) {
    let bridge = innoshima(Girder::Hinged, connection, axial);
    let spectrum = natural_modes(
        &bridge,
        Theory::default(),
        ModeLimit {
            max_modes: Some(24),
            max_omega: None,
        },
    )
    .unwrap();
    let family = |s: Symmetry| -> Vec<f64> {
        spectrum
            .modes
            .iter()
            .filter(|m| m.symmetry == s)
            .map(|m| m.period())
            .collect()
    };
    let anti = family(Symmetry::Antisymmetric);
    let sym = family(Symmetry::Symmetric);
    eprintln!("{connection:?} N={axial}: anti {anti:.5?}\n sym {sym:.5?}");
    // The double root is there, once in each family.
    assert!(anti.iter().any(|p| (p - 1.4514).abs() < 5e-5));
    assert!(sym.iter().any(|p| (p - 1.4514).abs() < 5e-5));
    for (got, want) in table_periods(&anti).iter().zip(expected.0) {
        assert!((got - want).abs() < 1e-4, "antisymmetric {got} vs {want}");
    }
    for (got, want) in table_periods(&sym).iter().zip(expected.1) {
        assert!((got - want).abs() < 1e-4, "symmetric {got} vs {want}");
    }
}

#[test]
fn hinged_span_roller() {
    check(Connection::Roller, 0.0, ROLLER);
}

#[test]
fn hinged_span_hinged_connection_without_axial_force() {
    check(Connection::Hinged, 0.0, HINGED_N0);
}

#[test]
fn hinged_span_hinged_connection_with_axial_force() {
    check(Connection::Hinged, INNOSHIMA_TOWER_FORCE, HINGED_N);
}
