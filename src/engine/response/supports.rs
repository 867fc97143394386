//! Support rotations (issue 10 items 5-6): the girder's slope on either side of every support.
//!
//! Support `j` (0-based: 0 the left abutment, `n` the right one, `j` between spans `j - 1` and
//! `j`) has the girder just left of it (span `j - 1` at `x = L`) and just right of it (span `j`
//! at `x = 0`), none beyond the abutments. On each side two quantities:
//!
//! * `slope`, the track's slope `eta'` (positive where the deflection, positive downward, grows
//!   with `x`): what EN 1990 A2.4.4.2.3 limits;
//! * `theta`, the bending rotation `Theta = eta' - Q / (k A G)` (Eq. 11); with shear
//!   deformation the two differ by the shear strain of the support's reaction.
//!
//! and the `kink` of each, the right side's value less the left side's (a missing side counts
//! as 0: at the abutments the track beyond is fixed): the angle through which the track turns
//! over the support, positive where the track falls away on both sides (a crest over the
//! support: both spans sagging): the sum of the two deck-end rotations between two decks
//! (hinged girder) that EN 1991-2 6.5.4.5.2 limits with EN 1990's end rotations. Its extremes
//! are those of the sum at each instant, not the sum of the sides' extremes. A continuous girder's `Theta` is continuous (its kink is
//! 0), its `eta'` jumps by the reaction's shear strain. At an elastic bearing (issue 11) both
//! include the support's own motion: a span whose ends deflect by `d_0`, `d_L` turns as a rigid
//! body by `(d_L - d_0) / L` besides its bending (the exact lines carry the bearings'
//! deflections among their redundants, [`crate::engine::statics`]); at a clamped end `Theta`
//! is 0 and `eta'` the shear strain.
//!
//! Every one is linear in the modal state: a row of the dense product with the cable forces
//! ([`super::Prepared::with_support_rotations`]): modal values the shapes'
//! [`track_slope`](crate::engine::global::SpanShape::track_slope) or
//! [`slope`](crate::engine::global::SpanShape::slope) at the span end, the exact line the
//! [`SectionInfluence`](crate::engine::statics::SectionInfluence) of
//! [`GirderQuantity::Slope`] or [`GirderQuantity::Rotation`] at it (a kink: the right line less
//! the left). The exact lines jump where the load crosses the support itself (with shear
//! deformation the reaction's shear strain appears on the loaded side only): the exact static
//! extremes are then the one-sided limits there.

use super::TowerQuantity;
use crate::engine::statics::GirderQuantity;

/// One side (or the kink) of a support: its track slope and bending rotation, each a `Q`: along
/// a crossing in the shape of a tower-top quantity ([`TowerQuantity`]: extremes, modal and
/// exact statics, Eq. 33, histories), along a sweep a
/// [`SweepCable`](crate::engine::sweep::SweepCable).
#[derive(Debug, Clone, PartialEq)]
pub struct SupportSide<Q = TowerQuantity> {
    /// The track's slope `eta'` (dimensionless, radians).
    pub slope: Q,
    /// The bending rotation `Theta` (radians).
    pub theta: Q,
}

/// One support along a crossing.
pub type SupportRotationResponse = Support<TowerQuantity>;

/// One support: its sides and kink, each quantity a `Q` (see [`SupportSide`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Support<Q = TowerQuantity> {
    /// The support, 0-based: 0 the left abutment, `n` (the number of spans) the right one.
    pub support: usize,
    /// The girder just left of the support (span `support - 1` at its right end); `None` at the
    /// left abutment.
    pub left: Option<SupportSide<Q>>,
    /// The girder just right of the support (span `support` at its left end); `None` at the
    /// right abutment.
    pub right: Option<SupportSide<Q>>,
    /// `right - left` of each quantity (a missing side 0): the angle the track turns over the
    /// support.
    pub kink: SupportSide<Q>,
}

/// Which curve a row of the support rotations is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Where {
    Left,
    Right,
    Kink,
}

/// One row of the support rotations in the dense product.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct SupportRow {
    pub(crate) support: usize,
    pub(crate) side: Where,
    pub(crate) quantity: GirderQuantity,
}

impl SupportRow {
    /// The row's terms: `(weight, span, at the span's right end)`, summed.
    pub(crate) fn terms(&self, spans: usize) -> Vec<(f64, usize, bool)> {
        let j = self.support;
        let left = (j > 0).then(|| (-1.0, j - 1, true));
        let right = (j < spans).then_some((1.0, j, false));
        match self.side {
            Where::Left => left.map(|(_, s, e)| vec![(1.0, s, e)]).unwrap_or_default(),
            Where::Right => right.into_iter().collect(),
            Where::Kink => right.into_iter().chain(left).collect(),
        }
    }
}

/// The rows of a bridge of `spans` spans, in the order of the dense product: per support, its
/// left side (slope, theta), its right side, its kink.
pub(crate) fn support_rows(spans: usize) -> Vec<SupportRow> {
    let mut out = Vec::new();
    for support in 0..=spans {
        let mut sides = Vec::with_capacity(3);
        if support > 0 {
            sides.push(Where::Left);
        }
        if support < spans {
            sides.push(Where::Right);
        }
        sides.push(Where::Kink);
        for side in sides {
            for quantity in [GirderQuantity::Slope, GirderQuantity::Rotation] {
                out.push(SupportRow {
                    support,
                    side,
                    quantity,
                });
            }
        }
    }
    out
}

/// The number of rows of a bridge of `spans` spans (see [`support_rows`]).
pub fn support_row_count(spans: usize) -> usize {
    // 2 sides at the n - 1 inner supports, 1 at each abutment, a kink at each support; x 2.
    2 * (2 * spans + spans + 1)
}

/// The supports from their rows' results (in [`support_rows`]' order).
pub(crate) fn support_rotations<Q: Clone>(spans: usize, rows: Vec<Q>) -> Vec<Support<Q>> {
    let layout = support_rows(spans);
    assert_eq!(layout.len(), rows.len(), "one result per support row");
    let mut out: Vec<Support<Q>> = Vec::with_capacity(spans + 1);
    let mut it = layout.into_iter().zip(rows);
    while let Some((row, slope)) = it.next() {
        let (row2, theta) = it.next().expect("slope and theta in pairs");
        debug_assert_eq!((row.support, row.side), (row2.support, row2.side));
        let side = SupportSide { slope, theta };
        match row.side {
            Where::Left => out.push(Support {
                support: row.support,
                left: Some(side.clone()),
                right: None,
                kink: side,
            }),
            Where::Right if row.support == 0 => out.push(Support {
                support: 0,
                left: None,
                right: Some(side.clone()),
                kink: side,
            }),
            Where::Right => out.last_mut().expect("left side first").right = Some(side),
            Where::Kink => out.last_mut().expect("a side first").kink = side,
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_per_support() {
        for n in 1..5 {
            let rows = support_rows(n);
            assert_eq!(rows.len(), support_row_count(n));
            // Abutments: one side and the kink; inner supports: two sides and the kink.
            for j in 0..=n {
                let k = rows.iter().filter(|r| r.support == j).count();
                assert_eq!(k, if j == 0 || j == n { 4 } else { 6 });
            }
            let kink0 = SupportRow {
                support: 0,
                side: Where::Kink,
                quantity: GirderQuantity::Slope,
            };
            assert_eq!(kink0.terms(n), vec![(1.0, 0, false)]);
            let kink_n = SupportRow {
                support: n,
                ..kink0
            };
            assert_eq!(kink_n.terms(n), vec![(-1.0, n - 1, true)]);
        }
    }
}
