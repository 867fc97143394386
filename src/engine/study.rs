//! The section study of Figs. 5-7: the ratio `omega* / omega` of the Timoshenko frequency (shear
//! deformation and rotary inertia on) to the Bernoulli-Euler frequency of the same mode, against
//! the slenderness `r`, for a given `pi = k G / E`.
//!
//! The paper's reading (paper notes): `r` and `pi` are defined on a reference span (the main span,
//! span 2, in the paper); every span gets the area `A = I_ref / (r^2 L_ref^2)` and the shear
//! coefficient `k_i = pi E_i / G_i`. Modes are paired by their order within a symmetry family.

use super::frequency::Symmetry;
use super::modes::{ModeLimit, ModesError, Solver};
use super::progress::ProgressHandle;
use crate::model::{Bridge, GirderModel, Span, Theory, ValidationErrors};
use rayon::prelude::*;

/// What to study.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionStudy {
    /// Values of `r = sqrt(I_ref / (A L_ref^2))` (the paper: 0.002 to 0.05).
    pub r_values: Vec<f64>,
    /// `pi = k G / E` (the paper: 0.1, 0.2, 0.4).
    pub pi: f64,
    /// 0-based index of the span on which `r` is defined.
    pub reference_span: usize,
    /// Modes per symmetry family (the paper: 5).
    pub modes_per_family: usize,
    /// Girder model of the Timoshenko frequencies.
    pub model: GirderModel,
}

/// One curve of the study: one mode of one family.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyCurve {
    /// The family.
    pub symmetry: Symmetry,
    /// 1-based order within the family.
    pub family_order: usize,
    /// Bernoulli-Euler circular frequency `omega` (independent of `r`).
    pub omega_bernoulli_euler: f64,
    /// Timoshenko circular frequency `omega*` per value of `r`.
    pub omega_timoshenko: Vec<f64>,
    /// `omega* / omega` per value of `r`.
    pub ratio: Vec<f64>,
}

/// Why a study could not be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// A section derived from `r` and `pi` is not a valid bridge.
    #[error("r = {r}: {errors}")]
    InvalidSection {
        /// The offending `r`.
        r: f64,
        /// What the model rejected.
        errors: ValidationErrors,
    },
    /// The engine failed.
    #[error(transparent)]
    Modes(#[from] ModesError),
    /// The reference span does not exist.
    #[error("reference span {0} does not exist")]
    NoSuchSpan(usize),
}

/// The bridge with the sections of `r` and `pi` (paper's reading).
pub fn section_for(
    bridge: &Bridge,
    r: f64,
    pi: f64,
    reference_span: usize,
) -> Result<Bridge, StudyError> {
    let reference = bridge
        .spans()
        .get(reference_span)
        .ok_or(StudyError::NoSuchSpan(reference_span))?;
    let area = reference.moment_of_inertia / (r * r * reference.length * reference.length);
    let spans: Vec<Span> = bridge
        .spans()
        .iter()
        .map(|s| Span {
            area,
            shear_coefficient: pi * s.youngs_modulus / s.shear_modulus,
            ..*s
        })
        .collect();
    bridge
        .with_spans(spans)
        .map_err(|errors| StudyError::InvalidSection { r, errors })
}

/// The symmetry families of a bridge's modes.
fn families_of(bridge: &Bridge) -> Vec<Symmetry> {
    if bridge.is_symmetric() {
        vec![Symmetry::Symmetric, Symmetry::Antisymmetric]
    } else {
        vec![Symmetry::None]
    }
}

/// Lowest `k` frequencies of each family, ascending.
fn per_family(
    bridge: &Bridge,
    theory: Theory,
    k: usize,
    progress: &ProgressHandle,
) -> Result<Vec<(Symmetry, Vec<f64>)>, ModesError> {
    let families = families_of(bridge);
    // Enough modes overall that each family has k of its own.
    let mut total = k * families.len();
    loop {
        let solver = Solver::new(bridge, theory).with_progress(progress.clone());
        let roots = solver.frequencies(ModeLimit {
            max_modes: Some(total),
            max_omega: None,
        })?;
        let lists: Vec<(Symmetry, Vec<f64>)> = families
            .iter()
            .map(|&f| {
                (
                    f,
                    roots
                        .iter()
                        .filter(|r| r.1 == f)
                        .map(|r| r.0)
                        .take(k)
                        .collect(),
                )
            })
            .collect();
        if lists.iter().all(|l| l.1.len() >= k) || total > 64 * k + 64 {
            return Ok(lists);
        }
        total *= 2;
    }
}

/// The two theories of the study: Bernoulli-Euler (the reference) and Timoshenko.
fn theories(study: &SectionStudy) -> (Theory, Theory) {
    let timoshenko = Theory {
        shear_deformation: true,
        rotary_inertia: true,
        model: study.model,
    };
    let bernoulli = Theory {
        shear_deformation: false,
        rotary_inertia: false,
        model: study.model,
    };
    (bernoulli, timoshenko)
}

/// The study's estimated work in core-seconds ([`super::modes::cost::frequencies_seconds`] of
/// each of its solves, which find frequencies only: the Bernoulli-Euler reference and one Timoshenko solve per `r`, each for `k` modes
/// per family). The solves per `r` run in parallel, each on one core.
pub fn study_seconds(bridge: &Bridge, study: &SectionStudy) -> Result<f64, StudyError> {
    let (bernoulli, timoshenko) = theories(study);
    let k = study.modes_per_family;
    let first = study.r_values.first().copied().unwrap_or(0.01);
    let solve = |b: &Bridge, theory: Theory| -> Result<f64, StudyError> {
        let limit = ModeLimit {
            max_modes: Some(k * families_of(b).len()),
            max_omega: None,
        };
        Ok(super::modes::cost::frequencies_seconds(b, theory, limit)?)
    };
    let mut total = solve(
        &section_for(bridge, first, study.pi, study.reference_span)?,
        bernoulli,
    )?;
    for &r in &study.r_values {
        total += solve(
            &section_for(bridge, r, study.pi, study.reference_span)?,
            timoshenko,
        )?;
    }
    Ok(total)
}

/// Runs the study (in parallel over `r`), cancellable through `progress` (the solves stop at
/// their next check with [`ModesError::Cancelled`]).
pub fn frequency_ratio_study(
    bridge: &Bridge,
    study: &SectionStudy,
    progress: &ProgressHandle,
) -> Result<Vec<StudyCurve>, StudyError> {
    let k = study.modes_per_family;
    let (bernoulli, timoshenko) = theories(study);
    let reference = section_for(
        bridge,
        study.r_values.first().copied().unwrap_or(0.01),
        study.pi,
        study.reference_span,
    )?;
    let base = per_family(&reference, bernoulli, k, progress)?;
    let rows: Vec<Vec<(Symmetry, Vec<f64>)>> = study
        .r_values
        .par_iter()
        .map(|&r| {
            let b = section_for(bridge, r, study.pi, study.reference_span)?;
            Ok(per_family(&b, timoshenko, k, progress)?)
        })
        .collect::<Result<_, StudyError>>()?;
    let mut curves = Vec::new();
    for (f, (symmetry, omegas)) in base.iter().enumerate() {
        for (order, &omega) in omegas.iter().enumerate() {
            let star: Vec<f64> = rows
                .iter()
                .map(|row| row[f].1.get(order).copied().unwrap_or(f64::NAN))
                .collect();
            curves.push(StudyCurve {
                symmetry: *symmetry,
                family_order: order + 1,
                omega_bernoulli_euler: omega,
                ratio: star.iter().map(|w| w / omega).collect(),
                omega_timoshenko: star,
            });
        }
    }
    Ok(curves)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples::innoshima;
    use crate::model::{Connection, Girder};

    #[test]
    fn ratios_fall_with_r_and_rise_with_pi() {
        let b = innoshima(Girder::Continuous, Connection::Roller, 0.0);
        let run = |pi| {
            frequency_ratio_study(
                &b,
                &SectionStudy {
                    r_values: vec![0.002, 0.01, 0.05],
                    pi,
                    reference_span: 1,
                    modes_per_family: 5,
                    model: GirderModel::Paper,
                },
                &ProgressHandle::default(),
            )
            .unwrap()
        };
        let (low, high) = (run(0.1), run(0.4));
        assert_eq!(low.len(), 10);
        for (a, b) in low.iter().zip(&high) {
            assert!(
                a.ratio
                    .iter()
                    .all(|x| x.is_finite() && *x < 1.0 && *x > 0.0)
            );
            // Timoshenko effects grow with r (paper, conclusion 2) ...
            assert!(a.ratio[0] > a.ratio[1] && a.ratio[1] > a.ratio[2], "{a:?}");
            // ... and shrink as pi = kG/E grows.
            assert!(b.ratio[2] > a.ratio[2]);
        }
    }
}
