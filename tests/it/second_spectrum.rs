//! Across the second-spectrum cut-off: in the example's spans `b^2 r^2 s^2 = 1` (Table 1's second
//! regime turning into the third, `nu -> 0` and then trigonometric) falls at 53.2 rad/s (main
//! span) and 56.3 rad/s (side spans), inside a 200-mode request. The engine (exact model) and
//! the independent finite-element model (tests/it/support/fe.rs) must count the same modes on both
//! sides of it, the shear-rotation modes at the cut-offs included.

use crate::support::fe::{FeModel, mesh_for};
use crate::support::model::*;
use bridge_dynamics::examples::{INNOSHIMA_TOWER_FORCE, innoshima};
use bridge_dynamics::model::{Connection, Girder};

#[test]
fn counts_agree_with_finite_elements_across_the_cut_off() {
    let theory = exact(true, true);
    for (girder, connection, n) in [
        (Girder::Hinged, Connection::Roller, 0.0),
        (
            Girder::Continuous,
            Connection::Hinged,
            INNOSHIMA_TOWER_FORCE,
        ),
    ] {
        let bridge = innoshima(girder, connection, n);
        let modes = engine_modes(&bridge, theory, 90);
        let omegas: Vec<f64> = modes.iter().map(|m| m.omega).collect();
        // 40 elements per half wave at 70 rad/s: the FE error (second order, ~ (pi/40)^2 / 12
        // ~ 5e-4 relative at the finest waves, less for the rest) decides every midpoint whose
        // gap exceeds 2e-3.
        let mesh = mesh_for(&bridge, &theory, 70.0, 40.0, 40);
        let fe = FeModel::new(&bridge, &theory, &mesh);
        let mut checked = 0;
        let mut across = 0;
        for k in 0..omegas.len() - 1 {
            let (lo, hi) = (omegas[k], omegas[k + 1]);
            if !(45.0..66.0).contains(&lo) || hi < lo * 1.002 {
                continue;
            }
            let mid = 0.5 * (lo + hi);
            assert_eq!(
                engine_count(&bridge, theory, mid),
                k + 1,
                "{girder:?}: engine at {mid}"
            );
            assert_eq!(fe.count_below_omega(mid), k + 1, "{girder:?}: FE at {mid}");
            checked += 1;
            if mid > 53.3 {
                across += 1;
            }
        }
        assert!(
            checked >= 8 && across >= 4,
            "{girder:?}: {checked} midpoints, {across} above the cut-off"
        );
        // The shear-rotation mode of the main span sits at omega^2 = k A G / J exactly.
        let s = &bridge.spans()[1];
        let cut =
            (s.shear_stiffness() * s.area * 9.81 / (s.dead_load * s.moment_of_inertia)).sqrt();
        if girder == Girder::Hinged {
            assert!(
                omegas.iter().any(|w| (w / cut - 1.0).abs() < 1e-12),
                "no mode at {cut}"
            );
        }
    }
}
