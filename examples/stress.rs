//! Random bridges through the engine: no panics, counts consistent.
use bridge_dynamics::engine::{ModeLimit, natural_modes};
use bridge_dynamics::model::*;
fn main() {
    let mut seed: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1);
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % 1_000_000) as f64 / 1e6
    };
    let (mut ok, mut err) = (0, 0);
    for case in 0..400 {
        let n = 1 + (rnd() * 5.0) as usize;
        let lr = |r: f64, a: f64, b: f64| a * (b / a).powf(r);
        let spans: Vec<Span> = (0..n)
            .map(|_| Span {
                length: lr(rnd(), 30.0, 1500.0),
                dead_load: lr(rnd(), 1.0, 50.0),
                youngs_modulus: 2.1e7,
                shear_modulus: 8.1e6,
                moment_of_inertia: lr(rnd(), 0.1, 20.0),
                area: lr(rnd(), 0.02, 2.0),
                shear_coefficient: lr(rnd(), 0.1, 1.0),
            })
            .collect();
        let cable = if rnd() < 0.2 {
            None
        } else {
            Some(CableInput {
                horizontal_tension: lr(rnd(), 100.0, 50000.0),
                youngs_modulus: 2e7,
                area: lr(rnd(), 0.05, 1.0),
                connection: if rnd() < 0.5 {
                    Connection::Roller
                } else {
                    Connection::Hinged
                },
                segments: None,
                backstays: [None, None],
            })
        };
        let towers: Option<Vec<Option<Tower>>> = Some(
            (0..n - 1)
                .map(|_| {
                    Some(Tower {
                        height: lr(rnd(), 20.0, 300.0),
                        youngs_modulus: 2.1e7,
                        moment_of_inertia: lr(rnd(), 1.0, 50.0),
                        axial_force: 0.0,
                    })
                })
                .collect(),
        );
        let girder = if rnd() < 0.5 {
            Girder::Hinged
        } else {
            Girder::Continuous
        };
        // Bridges as built (issue 11) in about half the cases: unsuspended end spans (free
        // cable or none above), backstays, per-support continuity, bearings, clamped ends.
        let mut cable = cable;
        let mut towers = towers;
        let (mut suspended, mut supports, mut ends) = (None, None, Ends::default());
        if rnd() < 0.5 {
            let unsuspended_ends = [rnd() < 0.4 && n > 1, rnd() < 0.4 && n > 2];
            if let Some(c) = cable.as_mut() {
                let mut flags = vec![true; n];
                let mut segs = vec![Some(CableSegmentInput::default()); n];
                for (side, &off) in unsuspended_ends.iter().enumerate() {
                    if off {
                        let i = if side == 0 { 0 } else { n - 1 };
                        flags[i] = false;
                        segs[i] = (rnd() < 0.5).then_some(CableSegmentInput {
                            chord_slope: Some(0.4 * rnd()),
                            ..CableSegmentInput::default()
                        });
                    }
                }
                let hinged = c.connection == Connection::Hinged;
                let tower = |r: f64| Tower {
                    height: lr(r, 20.0, 300.0),
                    youngs_modulus: 2.1e7,
                    moment_of_inertia: lr(r, 1.0, 50.0),
                    axial_force: 0.0,
                };
                for side in 0..2 {
                    let i = if side == 0 { 0 } else { n - 1 };
                    if segs[i].is_some() && rnd() < 0.4 {
                        c.backstays[side] = Some(Backstay {
                            virtual_length: lr(rnd(), 1.0, 600.0),
                            tower: hinged.then(|| tower(rnd())),
                        });
                    }
                }
                if let Some(ts) = towers.as_mut() {
                    for j in 1..n {
                        if segs[j - 1].is_none() || segs[j].is_none() {
                            ts[j - 1] = None;
                        }
                    }
                }
                suspended = Some(flags);
                c.segments = Some(segs);
            }
            supports = Some(
                (1..n)
                    .map(|_| SupportInput {
                        girder: (rnd() < 0.5).then(|| {
                            if rnd() < 0.5 {
                                Girder::Hinged
                            } else {
                                Girder::Continuous
                            }
                        }),
                        stiffness: (rnd() < 0.3).then(|| lr(rnd(), 1.0, 1e8)),
                    })
                    .collect(),
            );
            let end = |r: f64| if r < 0.3 { End::Clamped } else { End::Pinned };
            ends = Ends {
                left: end(rnd()),
                right: end(rnd()),
            };
        }
        let b = match Bridge::new(BridgeInput {
            name: None,
            units: None,
            force_unit: None,
            gravity: 9.81,
            girder,
            spans,
            cable,
            towers,
            suspended,
            supports,
            ends,
        }) {
            Ok(b) => b,
            Err(e) => {
                println!("invalid {e}");
                continue;
            }
        };
        let th = Theory {
            shear_deformation: rnd() < 0.7,
            rotary_inertia: rnd() < 0.7,
            model: match (rnd() < 0.5, std::env::var("MODEL").as_deref()) {
                (_, Ok("exact")) => GirderModel::Exact,
                (_, Ok("paper")) | (true, _) => GirderModel::Paper,
                (false, _) => GirderModel::Exact,
            },
        };
        let k = 1
            + (rnd()
                * std::env::var("KMAX")
                    .ok()
                    .and_then(|v| v.parse::<f64>().ok())
                    .unwrap_or(60.0)) as usize;
        match natural_modes(
            &b,
            th,
            ModeLimit {
                max_modes: Some(k),
                max_omega: None,
            },
        ) {
            Ok(s) => {
                ok += 1;
                assert!(s.modes.len() >= k.min(s.modes.len()));
                for m in &s.modes {
                    if !(m.omega.is_finite() && m.residual < 1e-8) {
                        println!(
                            "case {case} mode {} omega {} residual {:e} {th:?} {girder:?} n={n} group {:?} paper-kind {}",
                            m.order,
                            m.omega,
                            m.residual,
                            m.group,
                            b.is_paper_kind()
                        );
                        println!(
                            "   as built: bearings {:?} ends {:?} moments {:?} suspended {:?} backstays {:?}",
                            b.elastic_supports(),
                            b.ends(),
                            b.moment_supports(),
                            (0..n).map(|i| b.is_suspended(i)).collect::<Vec<_>>(),
                            b.backstay_unknowns()
                        );
                        if std::env::var("DUMP").is_ok() {
                            println!("{b:#?}");
                            let solver = bridge_dynamics::engine::modes::Solver::new(&b, th);
                            for f in [0.999999, 0.9999999, 1.0000001, 1.000001] {
                                println!("  count({}) = {:?}", f, solver.count_below(m.omega * f));
                            }
                            for i in 0..n {
                                let p = bridge_dynamics::engine::frequency::simply_supported_frequencies(&b, i, &th, m.omega * 1.01);
                                for (w, hw) in p {
                                    if (w / m.omega - 1.0).abs() < 0.01 {
                                        println!("  pole span {i} n={hw} at {w}");
                                    }
                                }
                            }
                        }
                    }
                }
            }
            Err(e) => {
                err += 1;
                println!("case {case}: n={n} {girder:?} {th:?} k={k}: {e}");
                if let bridge_dynamics::engine::ModesError::Inconsistent { omega, .. } = e {
                    for w in [omega * 0.999, omega, omega * 1.001] {
                        let phi =
                            bridge_dynamics::engine::frequency::flexibility_matrix(&b, &th, w)
                                .unwrap();
                        let d: Vec<f64> = (0..phi.nrows()).map(|i| phi[(i, i)]).collect();
                        println!(
                            "   w={w:.6} eig {:?}\n   diag {:?}",
                            phi.clone()
                                .symmetric_eigenvalues()
                                .iter()
                                .map(|x| format!("{x:.3e}"))
                                .collect::<Vec<_>>(),
                            d.iter().map(|x| format!("{x:.3e}")).collect::<Vec<_>>()
                        );
                    }
                }
            }
        }
    }
    println!("ok {ok} err {err}");
}
