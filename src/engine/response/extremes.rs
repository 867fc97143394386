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
    /// Of the static extremes, in [`ExtremeValues`]' order (`static_max`, `static_min`,
    /// `static_exact_max`, `static_exact_min`): a crossing of the train that gives each (they
    /// do not depend on the speed).
    pub statics: [Crossing; 4],
}

impl QuantityCritical {
    /// Every extreme at `at`.
    pub fn all(at: Crossing) -> Self {
        QuantityCritical {
            max: at,
            min: at,
            amplification: at,
            statics: [at; 4],
        }
    }
}

/// Which of two crossings of equal extremes an envelope names: the first in the caller's list
/// (train, then speed as listed; a sweep's static case after every speed), whatever order
/// the crossings are folded in. Crossings computed in parallel and folded as each is done
/// then give the envelope that folding them in order gives, to the bit.
#[derive(Debug, Clone)]
pub(crate) struct Precedence {
    /// The first index of every speed listed.
    speeds: std::collections::HashMap<u64, usize>,
}

impl Precedence {
    /// The precedence of the crossings of the listed speeds (speed 0, a sweep's static case,
    /// after every other).
    pub(crate) fn new(speeds: &[f64]) -> Self {
        let mut index = std::collections::HashMap::with_capacity(speeds.len());
        for (k, v) in speeds.iter().enumerate() {
            index.entry(v.to_bits()).or_insert(k);
        }
        Precedence { speeds: index }
    }

    /// The crossing's place in the list.
    fn rank(&self, c: Crossing) -> (usize, usize) {
        match self.speeds.get(&c.speed.to_bits()) {
            Some(&k) if c.speed != 0.0 => (c.train, k),
            _ => (usize::MAX, usize::MAX),
        }
    }

    /// Whether crossing `a` comes before `b`.
    pub(crate) fn precedes(&self, a: Crossing, b: Crossing) -> bool {
        self.rank(a) < self.rank(b)
    }

    /// Whether `y` of crossing `at` replaces `x` of crossing `of` as the larger (`sign` 1) or
    /// the smaller (`sign` -1): it is beyond it, or equal and `at` comes first.
    pub(crate) fn beyond(&self, sign: f64, y: f64, x: f64, at: Crossing, of: Crossing) -> bool {
        sign * y > sign * x || (y == x && self.rank(at) < self.rank(of))
    }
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
/// trains: they do not depend on the speed), the larger amplification with its crossing; of
/// equal values the one of the crossing that comes first (`order`).
pub(crate) fn merge<Q: Extremes>(
    a: &mut Q,
    c: &mut QuantityCritical,
    b: &Q,
    at: Crossing,
    order: &Precedence,
) {
    let (mut x, y) = (a.extremes(), b.extremes());
    let take = |sign: f64, x: &mut Extremum, y: Extremum, of: &mut Crossing| {
        if order.beyond(sign, y.value, x.value, at, *of) {
            *x = y;
            *of = at;
        }
    };
    take(1.0, &mut x.max, y.max, &mut c.max);
    take(-1.0, &mut x.min, y.min, &mut c.min);
    let [s0, s1, s2, s3] = &mut c.statics;
    take(1.0, &mut x.static_max, y.static_max, s0);
    take(-1.0, &mut x.static_min, y.static_min, s1);
    take(1.0, &mut x.static_exact_max, y.static_exact_max, s2);
    take(-1.0, &mut x.static_exact_min, y.static_exact_min, s3);
    match (x.amplification, y.amplification) {
        (Some(p), Some(q)) if order.beyond(1.0, q, p, at, c.amplification) => {
            x.amplification = Some(q);
            c.amplification = at;
        }
        (None, Some(q)) => {
            x.amplification = Some(q);
            c.amplification = at;
        }
        // None so far: the first crossing (as folding in order names it).
        (None, None) if order.precedes(at, c.amplification) => c.amplification = at,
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
            critical: QuantityCritical::all(at),
        }
    }

    /// Folds in crossing `at`'s quantity (of equal values, the one of the crossing that comes
    /// first in `order`).
    pub(crate) fn add(&mut self, q: &Q, at: Crossing, order: &Precedence) {
        merge(&mut self.value, &mut self.critical, q, at, order);
    }
}

/// The envelopes of a list of rows (cable forces, tower tops, supports) over crossings, each
/// crossing's list in the same order; starts empty.
pub(crate) trait Envelope<R> {
    /// Folds in crossing `at`'s rows (of equal values, the one of the crossing that comes
    /// first in `order`).
    fn add_rows(&mut self, rows: &[R], at: Crossing, order: &Precedence);
}

impl<Q: Extremes + Clone> Envelope<Q> for Vec<Enveloped<Q>> {
    fn add_rows(&mut self, rows: &[Q], at: Crossing, order: &Precedence) {
        if self.is_empty() {
            *self = rows.iter().map(|q| Enveloped::new(q, at)).collect();
            return;
        }
        for (a, b) in self.iter_mut().zip(rows) {
            a.add(b, at, order);
        }
    }
}

impl Envelope<TowerTop> for Vec<TowerTop<Enveloped<TowerQuantity>>> {
    fn add_rows(&mut self, rows: &[TowerTop], at: Crossing, order: &Precedence) {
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
            a.displacement.add(&b.displacement, at, order);
            a.force.add(&b.force, at, order);
            a.base_moment.add(&b.base_moment, at, order);
        }
    }
}

fn side_envelope(s: &SupportSide, at: Crossing) -> SupportSide<Enveloped<TowerQuantity>> {
    SupportSide {
        slope: Enveloped::new(&s.slope, at),
        theta: Enveloped::new(&s.theta, at),
    }
}

fn add_side(
    a: &mut SupportSide<Enveloped<TowerQuantity>>,
    b: &SupportSide,
    at: Crossing,
    order: &Precedence,
) {
    a.slope.add(&b.slope, at, order);
    a.theta.add(&b.theta, at, order);
}

impl Envelope<Support> for Vec<Support<Enveloped<TowerQuantity>>> {
    fn add_rows(&mut self, rows: &[Support], at: Crossing, order: &Precedence) {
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
                add_side(x, y, at, order);
            }
            if let (Some(x), Some(y)) = (&mut a.right, &b.right) {
                add_side(x, y, at, order);
            }
            add_side(&mut a.kink, &b.kink, at, order);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A crossing's quantity whose every extreme is `level` (its time and position tell the
    /// crossings apart), its amplification `amplification`.
    fn quantity(level: f64, tag: f64, amplification: Option<f64>) -> TowerQuantity {
        let e = |value: f64| Extremum {
            value,
            time: tag,
            position: 10.0 * tag,
        };
        TowerQuantity {
            max: e(level),
            min: e(-level),
            static_max: e(0.5 * level),
            static_min: e(-0.5 * level),
            static_exact_max: e(0.6 * level),
            static_exact_min: e(-0.6 * level),
            amplification,
            history: None,
        }
    }

    /// Folded in any order, crossings give the envelope that folding them in the caller's
    /// order (train, then speed) gives: of equal extremes the first crossing's, its time and
    /// position too; a larger one wherever it comes; the static case (speed 0) after all.
    #[test]
    fn any_order_folds_into_the_envelope_in_order() {
        let speeds = [0.0, 30.0, 40.0, 50.0];
        let order = Precedence::new(&speeds);
        // (train, speed index, level, amplification): ties between trains and speeds, one
        // larger maximum, a first crossing without an amplification.
        let crossings: Vec<(Crossing, TowerQuantity)> = [
            (0, 1, 2.0, None),
            (0, 2, 3.0, Some(1.5)),
            (0, 3, 3.0, Some(1.5)),
            (1, 1, 3.0, Some(1.5)),
            (1, 2, 4.0, Some(1.2)),
            (1, 3, 4.0, Some(1.2)),
            (0, 0, 4.0, Some(1.5)),
        ]
        .iter()
        .enumerate()
        .map(|(i, &(train, k, level, a))| {
            let at = Crossing {
                speed: speeds[k],
                train,
            };
            (at, quantity(level, i as f64, a))
        })
        .collect();
        // In order: the static case last.
        let fold = |idx: &[usize]| {
            let (at, q) = &crossings[idx[0]];
            let mut e = Enveloped::new(q, *at);
            for &i in &idx[1..] {
                e.add(&crossings[i].1, crossings[i].0, &order);
            }
            e
        };
        let in_order = fold(&[0, 1, 2, 3, 4, 5, 6]);
        let at = |train, k: usize| Crossing {
            speed: speeds[k],
            train,
        };
        // The first of the largest (train 1 at 40 m/s, not 50 m/s nor the static case).
        assert_eq!(in_order.critical.max, at(1, 2));
        assert_eq!(in_order.value.max.time, 4.0);
        assert_eq!(in_order.critical.min, at(1, 2));
        // The first of the largest amplification: train 0 at 40 m/s.
        assert_eq!(in_order.critical.amplification, at(0, 2));
        assert_eq!(in_order.value.amplification, Some(1.5));
        assert_eq!(in_order.critical.statics, [at(1, 2); 4]);
        assert_eq!(in_order.value.static_exact_max.time, 4.0);
        // Every other order, the same to the bit.
        let mut idx: Vec<usize> = (0..crossings.len()).collect();
        for round in 0..200usize {
            // A permutation by a fixed pseudo-random walk of swaps.
            let (a, b) = ((round * 7 + 3) % idx.len(), (round * 13 + 5) % idx.len());
            idx.swap(a, b);
            assert_eq!(fold(&idx), in_order, "order {idx:?}");
        }
    }
}
