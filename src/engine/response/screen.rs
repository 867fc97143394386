//! The sections' screen in a sweep or an envelope: bounds of each section row over a block of
//! samples from the marched modal columns and a few exact values, so that a row that provably
//! stays below the envelope found so far takes no dense product and no tracker pass there.
//!
//! A row is `y(t) = sum_m V_rm q_m(t)`. The block is cut into stretches of [`STRETCH`]
//! samples, each with an anchor sample `a` where `y(a)` is computed exactly; over the
//! stretch, `|y(t)| <= |y(a)| + sum_m |V_rm| sup |q_m(t) - q_m(a)|`. Each mode's supremum is
//! its samples' largest departure from the anchor plus what a smooth curve can add between
//! two samples `h` apart: `h^2 / 8 sup |q''|` over its chord, taken as `h^2 / 4` times the
//! samples' largest `|q''|` (with eight samples per period of the fastest mode, `|q''|`
//! between samples exceeds its samples' by under 8 %). Without anchors, `|y(t)| <=
//! sum_m |V_rm| sup |q_m|` bounds the whole block the same way, and the smaller bound is
//! taken. A section's acceleration, `sum_m V_rm q_m''`, is bounded alike with `h / 2 sup
//! |q'''|` between samples, taken as `h` times the samples' largest `|q'''|`. Where an axle
//! crosses a support, `q'''` jumps (the modal force's rate does) but `q''` stays continuous,
//! and on either side of the jump `q'''` is as smooth as elsewhere, so the same allowance
//! holds (a test with such jumps). The bounds are of `y` and of `-y` apart (each side's
//! largest over the stretches), so that a side far from its own floor is not held to the
//! other's. The bounds and the exact values are dense products of a few columns.

use super::dense::gemm_transposed_slices;

/// A block's modal columns: `x` (marched modes x quantities, column-major; quantity `o` of
/// sample `c` is column `o * block + c`), the accelerations `q''`, `q'''` at quantities `acc`
/// and `acc + 1` (as [`super::march::Columns`] writes them).
pub(super) struct ModalBlock<'a> {
    pub(super) x: &'a [f64],
    pub(super) block: usize,
    pub(super) acc: usize,
}

impl ModalBlock<'_> {
    #[inline]
    fn column(&self, modes: usize, o: usize, c: usize) -> &[f64] {
        &self.x[(o * self.block + c) * modes..][..modes]
    }
}

/// Samples per stretch of a block (each with one exact value per row).
const STRETCH: usize = 4;

/// The rounding of a row's products relative to the sum of its terms' magnitudes (a dozen
/// modes' sums, with a hundredfold margin).
const ROUNDING: f64 = 1e-13;

/// Weights of some rows, column-major (rows x marched modes), and their magnitudes.
struct Weights {
    v: Vec<f64>,
    abs_v: Vec<f64>,
    rows: usize,
}

impl Weights {
    fn new(rows: usize, modes: usize, v: impl Fn(usize, usize) -> f64) -> Weights {
        let v: Vec<f64> = (0..rows * modes).map(|i| v(i % rows, i / rows)).collect();
        let abs_v = v.iter().map(|w| w.abs()).collect();
        Weights { v, abs_v, rows }
    }
}

/// One kind of bound (a value or an acceleration): per mode, its stretches' anchors and
/// departures, and the products per row.
#[derive(Default)]
struct Kind {
    /// (modes x stretches): the anchors' modal values.
    anchors: Vec<f64>,
    /// (modes x (stretches + 1)): the departures, then the whole block's magnitudes.
    spreads: Vec<f64>,
    /// (stretches x rows) and ((stretches + 1) x rows): their products.
    exact: Vec<f64>,
    spread: Vec<f64>,
    /// ((tail + 1) x rows): the last values and the last slope of every row.
    tails: Vec<f64>,
    /// Scratch of [`Kind::tails`]: the block's last columns.
    columns: Vec<f64>,
    tail: usize,
}

impl Kind {
    /// The products with `w` of `stretches` stretches, and each row's bounds in `out`: of
    /// `y` and of `-y`, each the smaller of the anchored stretches' largest and the whole
    /// block's magnitude, with room for the rounding of the products.
    fn bounds(&mut self, w: &Weights, modes: usize, stretches: usize, out: &mut Vec<[f64; 2]>) {
        let (n, s1) = (w.rows, stretches + 1);
        self.exact.resize(stretches * n, 0.0);
        self.spread.resize(s1 * n, 0.0);
        gemm_transposed_slices(n, modes, stretches, &w.v, &self.anchors, &mut self.exact);
        gemm_transposed_slices(n, modes, s1, &w.abs_v, &self.spreads, &mut self.spread);
        out.clear();
        out.extend((0..n).map(|r| {
            let (e, d) = (
                &self.exact[r * stretches..][..stretches],
                &self.spread[r * s1..][..s1],
            );
            let whole = d[stretches];
            let [up, down] = e
                .iter()
                .zip(d)
                .fold([f64::NEG_INFINITY; 2], |[u, l], (e, d)| {
                    [u.max(e + d), l.max(d - e)]
                });
            // The products' rounding, relative to the largest the terms can be.
            let rounding = ROUNDING * whole;
            [up.min(whole) + rounding, down.min(whole) + rounding]
        }));
    }

    /// Every row's last `min(5, cnt)` values of quantity `o` and its last value of `o + 1`.
    fn tails(&mut self, w: &Weights, x: &ModalBlock<'_>, modes: usize, cnt: usize, o: usize) {
        let k = cnt.min(5);
        let cols = &mut self.columns;
        cols.clear();
        for c in cnt - k..cnt {
            cols.extend_from_slice(x.column(modes, o, c));
        }
        cols.extend_from_slice(x.column(modes, o + 1, cnt - 1));
        self.tails.resize((k + 1) * w.rows, 0.0);
        gemm_transposed_slices(w.rows, modes, k + 1, &w.v, cols, &mut self.tails);
        self.tail = k;
    }

    /// Row `r`'s last values and last slope (after [`Kind::tails`]).
    fn tail(&self, r: usize) -> (&[f64], f64) {
        let t = &self.tails[r * (self.tail + 1)..][..self.tail + 1];
        (&t[..self.tail], t[self.tail])
    }
}

/// The screen's state: the section rows' weights, their deflection rows' (for the
/// accelerations), and the previous sample's modal columns.
pub(super) struct Screen {
    rows: Weights,
    deflections: Weights,
    /// Per marched mode, `q, q', q'', q'''` at the previous sample.
    last: Vec<[f64; 4]>,
    values: Kind,
    accelerations: Kind,
    /// Scratch per mode: a stretch's and the block's largest `|q''|` and `|q'''|`.
    top: Vec<[f64; 2]>,
    block_top: Vec<[f64; 2]>,
}

impl Screen {
    /// The screen of `rows` rows whose weights are `v(r, m)` over `modes` marched modes, every
    /// `stride`-th row (from 0) a deflection, whose acceleration is screened too.
    pub(super) fn new(
        rows: usize,
        stride: usize,
        modes: usize,
        v: impl Fn(usize, usize) -> f64,
    ) -> Screen {
        Screen {
            rows: Weights::new(rows, modes, &v),
            deflections: Weights::new(rows.div_ceil(stride), modes, |s, m| v(stride * s, m)),
            last: vec![[0.0; 4]; modes],
            values: Kind::default(),
            accelerations: Kind::default(),
            top: Vec::new(),
            block_top: Vec::new(),
        }
    }

    /// The bounds over the block's `cnt` samples in `x` (their intervals `h` long at most,
    /// from the previous sample on) of every row's `y` and `-y`, in `rows`, and of every
    /// deflection row's `y''` and `-y''`, in `acc`.
    pub(super) fn bounds(
        &mut self,
        x: &ModalBlock<'_>,
        cnt: usize,
        h: f64,
        rows: &mut Vec<[f64; 2]>,
        acc: &mut Vec<[f64; 2]>,
    ) {
        let (na, o2) = (self.last.len(), x.acc);
        let stretches = cnt.div_ceil(STRETCH);
        let (v, a) = (&mut self.values, &mut self.accelerations);
        v.anchors.resize(na * stretches, 0.0);
        a.anchors.resize(na * stretches, 0.0);
        v.spreads.resize(na * (stretches + 1), 0.0);
        a.spreads.resize(na * (stretches + 1), 0.0);
        // The whole block's largest |q| and |q''| (the previous sample's included), in the
        // last column of the spreads, and its largest |q''|, |q'''| (`block_top`); each
        // stretch's departures and largest |q''|, |q'''| (`top`), from the sample before it
        // (the previous block's last for the first stretch) on.
        let whole = na * stretches;
        let (top, block_top) = (&mut self.top, &mut self.block_top);
        top.resize(na, [0.0; 2]);
        block_top.clear();
        for (m, l) in self.last.iter().enumerate() {
            v.spreads[whole + m] = l[0].abs();
            a.spreads[whole + m] = l[2].abs();
            block_top.push([l[2].abs(), l[3].abs()]);
        }
        for s in 0..stretches {
            let (start, end) = (s * STRETCH, ((s + 1) * STRETCH).min(cnt));
            let at = (start + end) / 2;
            let (qa, q2a) = (x.column(na, 0, at), x.column(na, o2, at));
            v.anchors[s * na..][..na].copy_from_slice(qa);
            a.anchors[s * na..][..na].copy_from_slice(q2a);
            let (dv, wv) = v.spreads.split_at_mut(whole);
            let (da, wa) = a.spreads.split_at_mut(whole);
            let (dv, da) = (&mut dv[s * na..(s + 1) * na], &mut da[s * na..(s + 1) * na]);
            for m in 0..na {
                let l = if start == 0 {
                    self.last[m]
                } else {
                    [0, 1, o2, o2 + 1].map(|o| x.column(na, o, start - 1)[m])
                };
                dv[m] = (l[0] - qa[m]).abs();
                da[m] = (l[2] - q2a[m]).abs();
                top[m] = [l[2].abs(), l[3].abs()];
            }
            for c in start..end {
                let (q, q2, q3) = (
                    x.column(na, 0, c),
                    x.column(na, o2, c),
                    x.column(na, o2 + 1, c),
                );
                for m in 0..na {
                    dv[m] = dv[m].max((q[m] - qa[m]).abs());
                    da[m] = da[m].max((q2[m] - q2a[m]).abs());
                    top[m] = [top[m][0].max(q2[m].abs()), top[m][1].max(q3[m].abs())];
                    wv[m] = wv[m].max(q[m].abs());
                    wa[m] = wa[m].max(q2[m].abs());
                }
            }
            for m in 0..na {
                dv[m] += h * h / 4.0 * top[m][0];
                da[m] += h * top[m][1];
                block_top[m] = [
                    block_top[m][0].max(top[m][0]),
                    block_top[m][1].max(top[m][1]),
                ];
            }
        }
        for (m, t) in block_top.iter().enumerate() {
            v.spreads[whole + m] += h * h / 4.0 * t[0];
            a.spreads[whole + m] += h * t[1];
        }
        v.bounds(&self.rows, na, stretches, rows);
        a.bounds(&self.deflections, na, stretches, acc);
    }

    /// Every row's and every acceleration's last samples in the block (for the rows it
    /// screened, and those that resume after it, see [`Screen::tail`]).
    pub(super) fn tails(&mut self, x: &ModalBlock<'_>, cnt: usize) {
        let na = self.last.len();
        self.values.tails(&self.rows, x, na, cnt, 0);
        self.accelerations
            .tails(&self.deflections, x, na, cnt, x.acc);
    }

    /// Row `r`'s last `min(5, cnt)` values and its last slope (with `acceleration`, of
    /// deflection row `r`'s acceleration), after [`Screen::tails`].
    pub(super) fn tail(&self, r: usize, acceleration: bool) -> (&[f64], f64) {
        if acceleration {
            self.accelerations.tail(r)
        } else {
            self.values.tail(r)
        }
    }

    /// The previous sample for the next block: the last of this one's `cnt`.
    pub(super) fn end_block(&mut self, x: &ModalBlock<'_>, cnt: usize) {
        let (acc, na) = (x.acc, self.last.len());
        for (m, last) in self.last.iter_mut().enumerate() {
            *last = [0, 1, acc, acc + 1].map(|o| x.column(na, o, cnt - 1)[m]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mode `m`'s `q, q', q'', q'''` at `t`: a vibration and a slow drift.
    fn mode(m: usize, t: f64) -> [f64; 4] {
        let (a, w, p, c) = (
            1.0 / (1.0 + m as f64),
            0.3 + 1.1 * m as f64,
            0.7 * m as f64,
            0.02,
        );
        let (s, co) = (w * t + p).sin_cos();
        [
            a * s + c * t,
            a * w * co + c,
            -a * w * w * s,
            -a * w * w * w * co,
        ]
    }

    /// Mode `m`'s `q, q', q'', q'''` at `t` with jumps of `q'''` (an axle crossing a support:
    /// the modal force's rate jumps, `q''` does not): [`mode`] plus, after each of six
    /// times, a bump `a g((t - t_k) w)` of the mode's own amplitude and rate, `g(u) = u^3
    /// exp(-u)` (0 before `t_k`), whose `q'''` jumps by `6 a w^3`, six times [`mode`]'s.
    fn kinked_mode(m: usize, t: f64) -> [f64; 4] {
        let [q, q1, q2, q3] = mode(m, t);
        let (a, w) = (1.0 / (1.0 + m as f64), 0.3 + 1.1 * m as f64);
        let mut out = [q, q1, q2, q3];
        for k in 0..6 {
            let u = (t - (1.234 + 2.71 * k as f64)) * w;
            if u <= 0.0 {
                continue;
            }
            let e = (-u).exp();
            let g = [
                u * u * u,
                3.0 * u * u - u * u * u,
                6.0 * u - 6.0 * u * u + u * u * u,
                6.0 - 18.0 * u + 9.0 * u * u - u * u * u,
            ];
            for (i, gi) in g.iter().enumerate() {
                out[i] += a * w.powi(i as i32) * gi * e;
            }
        }
        out
    }

    /// The screen's bounds hold over every block's intervals (sampled 50 times between
    /// samples), for values and accelerations, and the tails are the rows' last values: on
    /// eight modes, eight samples per period of the fastest, eleven rows of mixed signs.
    #[test]
    fn bounds_hold_between_samples() {
        bounds_hold_for(mode);
    }

    /// And where `q'''` jumps between samples (axles crossing supports).
    #[test]
    fn bounds_hold_across_kinks() {
        bounds_hold_for(kinked_mode);
    }

    fn bounds_hold_for(mode: fn(usize, f64) -> [f64; 4]) {
        let (na, rows, block) = (8usize, 11usize, 32usize);
        let v = |r: usize, m: usize| (7.3 * r as f64 + 1.1 * m as f64).sin();
        let wmax = 0.3 + 1.1 * (na - 1) as f64;
        let h = 2.0 * std::f64::consts::PI / (8.0 * wmax);
        let mut screen = Screen::new(rows, 3, na, v);
        let (mut t0, mut tighter) = (0.0, 0);
        screen.last = (0..na).map(|m| mode(m, t0)).collect();
        let y = |t: f64, o: usize| -> Vec<f64> {
            (0..rows)
                .map(|r| (0..na).map(|m| v(r, m) * mode(m, t)[o]).sum())
                .collect()
        };
        for cnt in [32, 7, 32, 1, 32, 20, 32] {
            // Columns q, q', q'', q''' (the accelerations at quantity 2).
            let mut x = vec![0.0; na * 4 * block];
            for c in 0..cnt {
                for m in 0..na {
                    for (o, value) in mode(m, t0 + h * (c + 1) as f64).into_iter().enumerate() {
                        x[(o * block + c) * na + m] = value;
                    }
                }
            }
            let b = ModalBlock {
                x: &x,
                block,
                acc: 2,
            };
            let (mut bound, mut bound_acc) = (Vec::new(), Vec::new());
            screen.bounds(&b, cnt, h, &mut bound, &mut bound_acc);
            // Each row's largest y and -y, y'' and -y'' between the samples.
            let mut top = vec![[f64::NEG_INFINITY; 2]; rows];
            let mut top_acc = vec![[f64::NEG_INFINITY; 2]; rows];
            for k in 0..=50 * cnt {
                let t = t0 + h * k as f64 / 50.0;
                for (r, (a, b)) in y(t, 0).into_iter().zip(y(t, 2)).enumerate() {
                    top[r] = [top[r][0].max(a), top[r][1].max(-a)];
                    top_acc[r] = [top_acc[r][0].max(b), top_acc[r][1].max(-b)];
                }
            }
            for r in 0..rows {
                for side in 0..2 {
                    let (b, t) = (bound[r][side], top[r][side]);
                    assert!(b >= t, "row {r}, side {side}: {b} < {t}");
                    let magnitude = top[r][0].max(top[r][1]);
                    tighter += usize::from(b < t + magnitude);
                    if r % 3 == 0 {
                        let (b, t) = (bound_acc[r / 3][side], top_acc[r][side]);
                        assert!(b >= t, "acceleration of row {r}, side {side}: {b} < {t}");
                    }
                }
            }
            screen.tails(&b, cnt);
            let last = t0 + h * cnt as f64;
            for r in 0..rows {
                let (tail, slope) = screen.tail(r, false);
                assert_eq!(tail.len(), cnt.min(5));
                for (i, value) in tail.iter().enumerate() {
                    let t = last - h * (tail.len() - 1 - i) as f64;
                    assert!((value - y(t, 0)[r]).abs() < 1e-13);
                }
                assert!((slope - y(last, 1)[r]).abs() < 1e-12);
            }
            screen.end_block(&b, cnt);
            t0 = last;
        }
        // And they are not vacuous: most exceed their side's largest value by less than the
        // largest magnitude.
        assert!(tighter > 2 * 7 * 11 * 3 / 4, "{tighter}");
    }
}
