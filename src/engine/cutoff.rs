//! The mode cut-off of EN 1990 Annex A2, A2.4.4.2.1(4)P, for the dynamic analysis of railway
//! bridges: every mode up to `max(30 Hz, 1.5 f1, f3)` is to be included, with `f1` and `f3` the
//! first and third natural frequencies of the structure.
//!
//! `f1` and `f3` are the first and third entries of the ascending list of natural frequencies
//! with multiplicity: the members of a group of equal frequencies (a double root) count one by
//! one, so a double first root makes `f1 = f2`, and `f3` the next frequency above them.

use super::modes::Solver;
use super::{ModeLimit, ModesError};

/// The floor of the EN 1990 cut-off [Hz].
pub const EN1990_FLOOR_HZ: f64 = 30.0;

/// The EN 1990 cut-off of one bridge and the frequencies it follows from, in Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct En1990Cutoff {
    /// `max(30 Hz, 1.5 f1, f3)` [Hz].
    pub frequency: f64,
    /// The first natural frequency `f1` [Hz].
    pub f1: f64,
    /// The third natural frequency `f3` [Hz] (members of a group counted one by one).
    pub f3: f64,
}

/// `max(30 Hz, 1.5 f1, f3)` from natural frequencies in Hz, ascending, with multiplicity
/// (`None` with fewer than three).
pub fn en1990_rule(frequencies_hz: &[f64]) -> Option<En1990Cutoff> {
    let (&f1, &f3) = (frequencies_hz.first()?, frequencies_hz.get(2)?);
    Some(En1990Cutoff {
        frequency: EN1990_FLOOR_HZ.max(1.5 * f1).max(f3),
        f1,
        f3,
    })
}

/// The solve of the rule: the first three natural frequencies.
const FIRST_THREE: ModeLimit = ModeLimit {
    max_modes: Some(3),
    max_omega: None,
};

/// Core-seconds of [`en1990_cutoff`]'s solve ([`super::modes::cost::frequencies_seconds`]).
pub fn en1990_seconds(solver: &Solver<'_>) -> Result<f64, ModesError> {
    super::modes::cost::frequencies_seconds(solver.bridge(), solver.theory(), FIRST_THREE)
}

/// The EN 1990 cut-off of the bridge and theory of `solver`: the first three natural
/// frequencies (frequencies only, no shapes), then [`en1990_rule`].
pub fn en1990_cutoff(solver: &Solver<'_>) -> Result<En1990Cutoff, ModesError> {
    let roots = solver.frequencies(FIRST_THREE)?;
    let hz: Vec<f64> = roots
        .iter()
        .map(|(omega, _)| omega / (2.0 * std::f64::consts::PI))
        .collect();
    en1990_rule(&hz).ok_or_else(|| ModesError::Inconsistent {
        omega: roots.last().map_or(0.0, |r| r.0),
        detail: format!(
            "found {} natural frequencies where the EN 1990 cut-off needs 3",
            hz.len()
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Bridge, BridgeInput, Girder, GirderModel, Span, Theory};

    const BE: Theory = Theory {
        shear_deformation: false,
        rotary_inertia: false,
        model: GirderModel::Exact,
    };

    /// A girder of `n` equal simply supported spans (hinged at the piers, no cable): every span
    /// frequency is an n-fold root. Steel-like, kN and m.
    fn girder(n: usize, length: f64) -> Bridge {
        let span = Span {
            length,
            dead_load: 150.0,
            youngs_modulus: 2.1e8,
            shear_modulus: 8.1e7,
            moment_of_inertia: 0.05,
            area: 1.0,
            shear_coefficient: 0.5,
        };
        Bridge::new(BridgeInput {
            name: None,
            units: None,
            force_unit: Some("kN".into()),
            gravity: 9.81,
            girder: Girder::Hinged,
            spans: vec![span; n],
            cable: None,
            towers: None,
            suspended: None,
            supports: None,
            ends: Default::default(),
        })
        .expect("valid girder")
    }

    /// `f_j = (j^2 pi / (2 L^2)) sqrt(E I g / w)` of a simply supported Bernoulli-Euler span.
    fn simply_supported_hz(j: f64, length: f64) -> f64 {
        j * j * std::f64::consts::PI / (2.0 * length * length)
            * (2.1e8 * 0.05 * 9.81 / 150.0f64).sqrt()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * b.abs()
    }

    #[test]
    fn the_rule_is_the_largest_of_its_three_terms() {
        let r = en1990_rule(&[1.0, 2.0, 3.0, 40.0]).unwrap();
        assert_eq!((r.frequency, r.f1, r.f3), (30.0, 1.0, 3.0));
        assert_eq!(en1990_rule(&[25.0, 26.0, 27.0]).unwrap().frequency, 37.5);
        assert_eq!(en1990_rule(&[10.0, 20.0, 45.0]).unwrap().frequency, 45.0);
        // A group counts member by member: a double first root makes f3 the next frequency.
        assert_eq!(en1990_rule(&[10.0, 10.0, 40.0, 40.0]).unwrap().f3, 40.0);
        assert!(en1990_rule(&[1.0, 2.0]).is_none());
    }

    #[test]
    fn a_short_stiff_span_follows_f3() {
        // 10 m: f1 = 13.0 Hz, f3 = 9 f1 = 117 Hz > 30 Hz.
        let b = girder(1, 10.0);
        let c = en1990_cutoff(&Solver::new(&b, BE)).unwrap();
        assert!(close(c.f1, simply_supported_hz(1.0, 10.0)), "{c:?}");
        assert!(close(c.f3, simply_supported_hz(3.0, 10.0)), "{c:?}");
        assert!(c.f3 > EN1990_FLOOR_HZ);
        assert_eq!(c.frequency, c.f3);
    }

    #[test]
    fn a_double_root_counts_twice() {
        // Two equal 20 m spans: every span frequency is a double root (one symmetric, one
        // antisymmetric mode), so f1 = f2 and f3 = f4 is the spans' second frequency, 4 f1
        // (= 13.0 Hz), not their third (29.3 Hz); the floor of 30 Hz wins.
        let b = girder(2, 20.0);
        let c = en1990_cutoff(&Solver::new(&b, BE)).unwrap();
        assert!(close(c.f1, simply_supported_hz(1.0, 20.0)), "{c:?}");
        assert!(close(c.f3, simply_supported_hz(2.0, 20.0)), "{c:?}");
        assert_eq!(c.frequency, EN1990_FLOOR_HZ);
        // At 10 m, f3 = 4 f1 = 52.1 Hz is the cut-off.
        let c = en1990_cutoff(&Solver::new(&girder(2, 10.0), BE)).unwrap();
        assert!(close(c.f3, simply_supported_hz(2.0, 10.0)), "{c:?}");
        assert_eq!(c.frequency, c.f3);
    }

    #[test]
    fn a_triple_root_makes_f3_equal_f1_and_1_5_f1_wins() {
        // Three equal 7 m spans: f1 = f2 = f3 = 26.6 Hz, and 1.5 f1 = 39.9 Hz is the largest
        // of max(30, 1.5 f1, f3).
        let b = girder(3, 7.0);
        let c = en1990_cutoff(&Solver::new(&b, BE)).unwrap();
        let f1 = simply_supported_hz(1.0, 7.0);
        assert!(close(c.f1, f1) && close(c.f3, f1), "{c:?}");
        assert!(close(c.frequency, 1.5 * f1), "{c:?}");
        assert!(c.frequency > EN1990_FLOOR_HZ);
    }

    #[test]
    fn the_innoshima_bridge_in_kn_cuts_at_30_hz() {
        use crate::model::{Connection, Girder};
        let b = crate::examples::innoshima_kn(
            Girder::Hinged,
            Connection::Hinged,
            crate::examples::INNOSHIMA_TOWER_FORCE,
        );
        let c = en1990_cutoff(&Solver::new(&b, Theory::default())).unwrap();
        // T1 = 6.8640 s (Table 3): f1 = 0.146 Hz, f3 well below 1 Hz.
        assert!((c.f1 - 1.0 / 6.864).abs() < 1e-3, "{c:?}");
        assert!(c.f3 < 1.0 && c.f3 >= c.f1, "{c:?}");
        assert_eq!(c.frequency, EN1990_FLOOR_HZ);
    }
}
