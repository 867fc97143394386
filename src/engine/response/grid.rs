//! The forced phase's grid of samples, aligned to the train.
//!
//! A train repeats itself: the axles of every coach stand at the same offsets modulo the
//! coach length, and most of them modulo the bogie's axle spacing. If the step `h` divides the
//! time `P / v` the train takes to advance by such a pitch `P`, the axles `P` apart cross every
//! support at the same offset within their steps, so the exact piece of an event (the costly
//! part of the march by aggregates: an exponential per mode and per term) is the same for all
//! of them and is computed once per offset ([`super::march`]'s event cache). Every sample
//! stays the closed form at its time; only where the samples fall changes, never more than
//! the uniform step would allow.

/// A pitch is worth aligning to when it leaves at most this fraction of the axles as distinct
/// offsets.
const MOST_CLASSES: f64 = 0.5;
/// Offsets (m) that agree to this fraction of the pitch are the same offset.
const SAME_OFFSET: f64 = 1e-9;
/// The weight of an offset class (its events are computed) against the samples: an event piece
/// costs about as much as a few tenths of a percent of a crossing's samples.
const CLASS_WEIGHT: f64 = 0.3;
/// The aligned step is at least this fraction of the step asked for (a pitch much shorter than
/// a step would need many more samples).
const SMALLEST_FRACTION: f64 = 0.75;

/// The forced phase's steps: `n` steps of `h` from 0, the last one `last` long (`0 < last <= h`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ForcedGrid {
    pub(super) n: usize,
    pub(super) h: f64,
    pub(super) last: f64,
}

/// The number of distinct offsets of `offsets` modulo `pitch`.
fn offset_classes(offsets: &[f64], pitch: f64) -> usize {
    let tol = SAME_OFFSET * pitch;
    let mut r: Vec<f64> = offsets
        .iter()
        .map(|&o| {
            let r = o - pitch * (o / pitch).floor();
            if r > pitch - tol { 0.0 } else { r }
        })
        .collect();
    r.sort_unstable_by(f64::total_cmp);
    1 + r.windows(2).filter(|w| w[1] - w[0] > tol).count()
}

impl ForcedGrid {
    /// `n` equal steps over `tf`.
    pub(super) fn uniform(tf: f64, n: usize) -> ForcedGrid {
        let h = tf / n.max(1) as f64;
        ForcedGrid {
            n: n.max(1),
            h,
            last: h,
        }
    }
}

/// The pitches worth aligning to, with their numbers of distinct offsets: the spacings of
/// neighbouring axles (and of every other axle) and their multiples up to 12, those that leave
/// at most [`MOST_CLASSES`] of the axles as distinct offsets. Independent of the speed.
fn pitches(offsets: &[f64]) -> Vec<(f64, usize)> {
    let mut bases: Vec<f64> = (1..=2)
        .flat_map(|gap| offsets.windows(gap + 1).map(move |w| (w[gap] - w[0]).abs()))
        .filter(|&b| b > 0.0)
        .collect();
    bases.sort_unstable_by(f64::total_cmp);
    bases.dedup_by(|a, b| (*a - *b).abs() <= SAME_OFFSET * *b);
    let mut out: Vec<(f64, usize)> = bases
        .iter()
        .flat_map(|&b| (1..=12).map(move |k| b * k as f64))
        .map(|p| (p, offset_classes(offsets, p)))
        .filter(|&(_, c)| c as f64 <= MOST_CLASSES * offsets.len() as f64)
        .collect();
    out.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    out.dedup_by(|a, b| (a.0 - b.0).abs() <= SAME_OFFSET * b.0);
    out
}

/// [`pitches`], kept per thread for the last few trains (a sweep or an envelope asks for the
/// same train at every speed).
pub(super) fn pitch_table(offsets: &[f64]) -> std::rc::Rc<Vec<(f64, usize)>> {
    type Table = Vec<(Vec<u64>, std::rc::Rc<Vec<(f64, usize)>>)>;
    thread_local! {
        static TABLES: std::cell::RefCell<Table> = const { std::cell::RefCell::new(Vec::new()) };
    }
    let key: Vec<u64> = offsets.iter().map(|o| o.to_bits()).collect();
    TABLES.with(|t| {
        let mut t = t.borrow_mut();
        if let Some((_, table)) = t.iter().find(|(k, _)| *k == key) {
            return table.clone();
        }
        let table = std::rc::Rc::new(pitches(offsets));
        if t.len() >= 16 {
            t.remove(0);
        }
        t.push((key, table.clone()));
        table
    })
}

/// The grid of a crossing of duration `tf` at speed `v` by axles at `offsets` (m), with steps
/// no longer than `tf / n`: aligned to the pitch that costs least (more samples against fewer
/// distinct events), or the `n` uniform steps when no pitch is worth it (a single force,
/// irregular axles).
pub(super) fn forced_grid(tf: f64, n: usize, v: f64, offsets: &[f64]) -> ForcedGrid {
    let uniform = ForcedGrid::uniform(tf, n);
    let h_max = uniform.h;
    let na = offsets.len();
    if na < 4 || !(tf > 0.0 && h_max > 0.0 && v > 0.0) {
        return uniform;
    }
    let mut best: Option<(f64, f64)> = None;
    for &(pitch, classes) in pitch_table(offsets).iter() {
        // The step that divides the pitch's time.
        let per_pitch = pitch / v;
        let p = (per_pitch / h_max).ceil();
        let h = per_pitch / p;
        if h < SMALLEST_FRACTION * uniform.h || p > 1e9 {
            continue;
        }
        let score = uniform.h / h + CLASS_WEIGHT * classes as f64 / na as f64;
        if best.is_none_or(|(s, _)| score < s) {
            best = Some((score, h));
        }
    }
    let Some((score, h)) = best else {
        return uniform;
    };
    if score >= 1.0 + CLASS_WEIGHT {
        return uniform;
    }
    let n = ((tf / h) * (1.0 - 1e-12)).ceil().max(1.0) as usize;
    let last = tf - (n - 1) as f64 * h;
    ForcedGrid { n, h, last }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// HSLM-A1 (EN 1991-2 Table E.1): 50 axles.
    fn hslm_a1() -> Vec<f64> {
        let t = crate::engine::trains::builtin_kn("HSLM-A1").expect("built in");
        t.axles.iter().map(|a| a.offset).collect()
    }

    #[test]
    fn classes_of_a_train() {
        let o = hslm_a1();
        assert_eq!(o.len(), 50);
        // The power cars, end coaches and the 18 m coaches' bogies: 5 offsets modulo the
        // bogie spacing, 12 modulo the coach length (as Table E.1 gives them).
        assert_eq!(offset_classes(&o, 2.0), 5);
        assert_eq!(offset_classes(&o, 18.0), 12);
        assert_eq!(offset_classes(&[0.0, 1.0], 1.0), 1);
    }

    #[test]
    fn grid_is_aligned_covers_the_crossing_and_never_coarser() {
        let o = hslm_a1();
        for v in [40.0_f64, 61.0, 95.0, 100.0] {
            let tf: f64 = (1270.0 + 400.0) / v;
            let n = (tf * 240.0).ceil() as usize;
            let g = forced_grid(tf, n, v, &o);
            let h_max = tf / n as f64;
            assert!(g.h <= h_max && g.h >= SMALLEST_FRACTION * h_max, "{g:?}");
            assert!(g.n >= n);
            assert!(g.last > 0.0 && g.last <= g.h * (1.0 + 1e-12), "{g:?}");
            assert!(((g.n - 1) as f64 * g.h + g.last - tf).abs() <= 1e-12 * tf);
            // Some pitch of the train is a whole number of steps.
            let steps = |p: f64| p / v / g.h;
            assert!(
                (1..=12)
                    .flat_map(|k| [2.0, 3.0, 18.0].map(|b| b * k as f64))
                    .any(|p| (steps(p) - steps(p).round()).abs() < 1e-9),
                "{v}: {g:?}"
            );
        }
    }

    #[test]
    fn a_single_force_keeps_the_uniform_grid() {
        assert_eq!(
            forced_grid(10.0, 34, 50.0, &[0.0]),
            ForcedGrid::uniform(10.0, 34)
        );
        // Irregular axles: no pitch leaves fewer than half of them as distinct offsets.
        let o = [0.0, 1.1, 3.7, 4.2, 9.9, 13.3];
        assert_eq!(
            forced_grid(10.0, 34, 50.0, &o),
            ForcedGrid::uniform(10.0, 34)
        );
    }
}

/// Offsets (m) that agree to this fraction of the pitch stand at the same place on a position
/// grid that divides the pitch ([`static_grid`]): far below a length that matters, above the
/// rounding of decimal offsets.
const SAME_PLACE: f64 = 1e-12;

/// A position grid `j step` aligned to a train: `step` divides a pitch of its axles, and axle
/// `a` stands `shift[a]` steps behind the front, in offset class `class[a]` (whose offset
/// modulo the step is `remainder[class]`).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct StaticGrid {
    pub(super) step: f64,
    pub(super) remainder: Vec<f64>,
    pub(super) class: Vec<usize>,
    pub(super) shift: Vec<usize>,
}

/// Fewest positions of the static curves of a load of several axles: a train's curve has a
/// kink wherever an axle passes a kink of the line, a few metres apart, and its peaks between
/// samples are told apart only on a grid this fine (on the paper's bridge with 12 modes, 246
/// positions left an HSLM train's deflection maximum 2e-6 low; see
/// `tests/it/sections.rs`'s train statics against a brute-force search).
const TRAIN_STATIC_POSITIONS: usize = 401;

/// The positions of the static curves of a load of `axles` axles over `xmax` of travel on
/// spans `spans` long: the `n` asked for, at least [`TRAIN_STATIC_POSITIONS`] for a train,
/// eight per span, and two steps per crossing of the shortest span (an axle meets at most one
/// support per step, see `march`).
pub(super) fn static_positions(n: usize, axles: usize, spans: &[f64], xmax: f64) -> usize {
    let shortest = spans.iter().copied().fold(f64::INFINITY, f64::min);
    let n = if axles > 1 {
        n.max(TRAIN_STATIC_POSITIONS)
    } else {
        n
    };
    n.max(8 * spans.len() + 2)
        .max((2.0 * xmax / shortest).ceil() as usize + 2)
}

/// The grid aligned to `load` ([`static_grid`]) for its exact static curve over `n` positions
/// `dx` apart, or `None`. A patch load's classes are its edges' (see
/// [`super::MovingLoad::marched`]), and evaluating a patch directly costs a Gauss rule (16
/// evaluations of the line per piece), about eight per edge.
pub(super) fn load_static_grid(
    load: &super::MovingLoad,
    dx: f64,
    xmax: f64,
    total: f64,
    n: usize,
) -> Option<StaticGrid> {
    let offsets: Vec<f64> = load.marched().iter().map(|f| f.0).collect();
    let direct = if load.patch.is_some() { 8 * n } else { n };
    static_grid(&offsets, dx, xmax, total, direct)
}

/// The grid of [`StaticGrid`] with steps no longer than `dx` over `xmax` of travel on a
/// bridge `total` long that costs least (influence-line evaluations: classes x the bridge's
/// steps, against a lookup per axle and position), or `None` when none beats evaluating
/// every axle at each of `direct` positions.
pub(super) fn static_grid(
    offsets: &[f64],
    dx: f64,
    xmax: f64,
    total: f64,
    direct: usize,
) -> Option<StaticGrid> {
    if offsets.len() < 4 || !(dx > 0.0 && xmax > 0.0) || offsets.iter().any(|&o| o < 0.0) {
        return None;
    }
    // An evaluation of an influence line costs about as much as 50 lookups.
    let direct_cost = (direct * offsets.len()) as f64;
    // `(cost, pitch, step)`.
    let mut best: Option<(f64, f64, f64)> = None;
    for &(pitch, classes) in pitch_table(offsets).iter() {
        let step = pitch / (pitch / dx).ceil();
        let cost = classes as f64 * (total / step + 2.0)
            + offsets.len() as f64 * (xmax / step + 1.0) / 50.0;
        if step > 0.0 && cost < 0.5 * direct_cost && best.is_none_or(|b| cost < b.0) {
            best = Some((cost, pitch, step));
        }
    }
    let (_, pitch, step) = best?;
    let tol = SAME_PLACE * pitch;
    let mut remainder: Vec<f64> = Vec::new();
    let mut class = Vec::with_capacity(offsets.len());
    let mut shift = Vec::with_capacity(offsets.len());
    for &o in offsets {
        let whole = (o / step).floor();
        let mut r = o - step * whole;
        let mut whole = whole;
        if r > step - tol {
            r = 0.0;
            whole += 1.0;
        }
        let c = match remainder.iter().position(|&q| (q - r).abs() <= tol) {
            Some(c) => c,
            None => {
                remainder.push(r);
                remainder.len() - 1
            }
        };
        class.push(c);
        shift.push(whole as usize);
    }
    Some(StaticGrid {
        step,
        remainder,
        class,
        shift,
    })
}
