//! The extremes of one quantity over several crossings (the speeds of a sweep, the trains and
//! speeds of an envelope): every value the extreme over them, with the crossing of each.
//!
//! A section's quantity, a cable force and a tower's or a support's quantity have the same
//! extremes ([`Extremes`]: dynamic `max` and `min`, modal and exact statics, Eq. 33); one merge
//! ([`merge`]) folds any of them, [`Enveloped`] keeps one with its [`QuantityCritical`], and
//! [`TowerTop`] and [`Support`] of `Enveloped` quantities are the envelopes of the tower tops
//! and of the support rotations.

use super::supports::{Support, SupportSide};
use super::towers::{TowerQuantity, TowerTop};
use super::{CableForceResponse, Extremum};

/// Where an extreme of an envelope occurs: the speed and the train (an index into the
/// caller's list; 0 in a speed sweep of one load).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Crossing {
    /// The speed.
    pub speed: f64,
    /// The train (0-based).
    pub train: usize,
}

/// The crossings of one quantity's extremes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct QuantityCritical {
    /// Of the largest value.
    pub max: Crossing,
    /// Of the smallest value.
    pub min: Crossing,
    /// Of the largest amplification (Eq. 33).
    pub amplification: Crossing,
}

/// The extremes of a quantity along one crossing, or over several.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExtremeValues {
    /// Largest dynamic value.
    pub max: Extremum,
    /// Smallest dynamic value.
    pub min: Extremum,
    /// Largest static value with the same modes.
    pub static_max: Extremum,
    /// Smallest static value with the same modes.
    pub static_min: Extremum,
    /// Largest exact static value.
    pub static_exact_max: Extremum,
    /// Smallest exact static value.
    pub static_exact_min: Extremum,
    /// Eq. (33), percent; `None` where its static extreme is 0.
    pub amplification: Option<f64>,
}

/// A quantity with [`ExtremeValues`] (a cable force, a section's quantity, a tower's or a
/// support's quantity).
pub trait Extremes {
    /// Its extremes.
    fn extremes(&self) -> ExtremeValues;
    /// Replaces its extremes.
    fn set_extremes(&mut self, e: ExtremeValues);
}

macro_rules! extremes_of {
    ($ty:ty) => {
        impl Extremes for $ty {
            fn extremes(&self) -> ExtremeValues {
                ExtremeValues {
                    max: self.max,
                    min: self.min,
                    static_max: self.static_max,
                    static_min: self.static_min,
                    static_exact_max: self.static_exact_max,
                    static_exact_min: self.static_exact_min,
                    amplification: self.amplification,
                }
            }

            fn set_extremes(&mut self, e: ExtremeValues) {
                self.max = e.max;
                self.min = e.min;
                self.static_max = e.static_max;
                self.static_min = e.static_min;
                self.static_exact_max = e.static_exact_max;
                self.static_exact_min = e.static_exact_min;
                self.amplification = e.amplification;
            }
        }
    };
}

extremes_of!(CableForceResponse);
extremes_of!(TowerQuantity);

/// Folds crossing `at`'s quantity `b` into the envelope `a` whose extremes occur at `c`: the
/// larger maximum and the smaller minimum with their crossing, the statics' extremes (over the
/// trains: they do not depend on the speed), the larger amplification with its crossing.
pub(crate) fn merge<Q: Extremes>(a: &mut Q, c: &mut QuantityCritical, b: &Q, at: Crossing) {
    let (mut x, y) = (a.extremes(), b.extremes());
    if y.max.value > x.max.value {
        x.max = y.max;
        c.max = at;
    }
    if y.min.value < x.min.value {
        x.min = y.min;
        c.min = at;
    }
    if y.static_max.value > x.static_max.value {
        x.static_max = y.static_max;
    }
    if y.static_min.value < x.static_min.value {
        x.static_min = y.static_min;
    }
    if y.static_exact_max.value > x.static_exact_max.value {
        x.static_exact_max = y.static_exact_max;
    }
    if y.static_exact_min.value < x.static_exact_min.value {
        x.static_exact_min = y.static_exact_min;
    }
    match (x.amplification, y.amplification) {
        (Some(p), Some(q)) if q > p => {
            x.amplification = Some(q);
            c.amplification = at;
        }
        (None, Some(q)) => {
            x.amplification = Some(q);
            c.amplification = at;
        }
        _ => {}
    }
    a.set_extremes(x);
}

/// A quantity's envelope over crossings: `value` holds the extremes over them (its history,
/// if any, the first crossing's), `critical` the crossing of each.
#[derive(Debug, Clone, PartialEq)]
pub struct Enveloped<Q> {
    /// The quantity, each extreme the one over the crossings.
    pub value: Q,
    /// Where its dynamic extremes and its largest amplification occur.
    pub critical: QuantityCritical,
}

impl<Q: Extremes + Clone> Enveloped<Q> {
    /// The envelope of one crossing.
    pub fn new(q: &Q, at: Crossing) -> Self {
        Enveloped {
            value: q.clone(),
            critical: QuantityCritical {
                max: at,
                min: at,
                amplification: at,
            },
        }
    }

    /// Folds in crossing `at`'s quantity.
    pub fn add(&mut self, q: &Q, at: Crossing) {
        merge(&mut self.value, &mut self.critical, q, at);
    }
}

/// The envelopes of a list of rows (cable forces, tower tops, supports) over crossings, each
/// crossing's list in the same order; starts empty.
pub(crate) trait Envelope<R> {
    /// Folds in crossing `at`'s rows.
    fn add_rows(&mut self, rows: &[R], at: Crossing);
}

impl<Q: Extremes + Clone> Envelope<Q> for Vec<Enveloped<Q>> {
    fn add_rows(&mut self, rows: &[Q], at: Crossing) {
        if self.is_empty() {
            *self = rows.iter().map(|q| Enveloped::new(q, at)).collect();
            return;
        }
        for (a, b) in self.iter_mut().zip(rows) {
            a.add(b, at);
        }
    }
}

impl Envelope<TowerTop> for Vec<TowerTop<Enveloped<TowerQuantity>>> {
    fn add_rows(&mut self, rows: &[TowerTop], at: Crossing) {
        if self.is_empty() {
            *self = rows
                .iter()
                .map(|t| TowerTop {
                    tower: t.tower,
                    support: t.support,
                    flexibility: t.flexibility,
                    moment_arm: t.moment_arm,
                    displacement: Enveloped::new(&t.displacement, at),
                    force: Enveloped::new(&t.force, at),
                    base_moment: Enveloped::new(&t.base_moment, at),
                })
                .collect();
            return;
        }
        for (a, b) in self.iter_mut().zip(rows) {
            a.displacement.add(&b.displacement, at);
            a.force.add(&b.force, at);
            a.base_moment.add(&b.base_moment, at);
        }
    }
}

fn side_envelope(s: &SupportSide, at: Crossing) -> SupportSide<Enveloped<TowerQuantity>> {
    SupportSide {
        slope: Enveloped::new(&s.slope, at),
        theta: Enveloped::new(&s.theta, at),
    }
}

fn add_side(a: &mut SupportSide<Enveloped<TowerQuantity>>, b: &SupportSide, at: Crossing) {
    a.slope.add(&b.slope, at);
    a.theta.add(&b.theta, at);
}

impl Envelope<Support> for Vec<Support<Enveloped<TowerQuantity>>> {
    fn add_rows(&mut self, rows: &[Support], at: Crossing) {
        if self.is_empty() {
            *self = rows
                .iter()
                .map(|s| Support {
                    support: s.support,
                    left: s.left.as_ref().map(|x| side_envelope(x, at)),
                    right: s.right.as_ref().map(|x| side_envelope(x, at)),
                    kink: side_envelope(&s.kink, at),
                })
                .collect();
            return;
        }
        for (a, b) in self.iter_mut().zip(rows) {
            if let (Some(x), Some(y)) = (&mut a.left, &b.left) {
                add_side(x, y, at);
            }
            if let (Some(x), Some(y)) = (&mut a.right, &b.right) {
                add_side(x, y, at);
            }
            add_side(&mut a.kink, &b.kink, at);
        }
    }
}
