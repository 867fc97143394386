//! Gauss-Legendre quadrature on [0, 1], composite over equal panels.

use std::sync::OnceLock;

/// Points per panel.
pub const POINTS: usize = 16;

/// Nodes and weights of the `POINTS`-point rule on [0, 1].
pub fn rule() -> &'static [(f64, f64); POINTS] {
    static RULE: OnceLock<[(f64, f64); POINTS]> = OnceLock::new();
    RULE.get_or_init(|| {
        let n = POINTS;
        let mut out = [(0.0, 0.0); POINTS];
        for (i, slot) in out.iter_mut().enumerate() {
            // Newton on P_n from the Tricomi initial guess.
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            *slot = (0.5 * (1.0 - x), 0.5 * w);
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    })
}

/// `int_0^1 f(xi) dxi` over `panels` equal panels.
pub fn integrate(panels: usize, mut f: impl FnMut(f64) -> f64) -> f64 {
    let panels = panels.max(1);
    let h = 1.0 / panels as f64;
    let mut sum = 0.0;
    for p in 0..panels {
        let a = p as f64 * h;
        for &(x, w) in rule() {
            sum += w * h * f(a + x * h);
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_and_oscillations() {
        let s: f64 = rule().iter().map(|r| r.1).sum();
        assert!((s - 1.0).abs() < 1e-15);
        let p = integrate(1, |x| x.powi(31));
        assert!((p - 1.0 / 32.0).abs() < 1e-15);
        let k = 40.0 * std::f64::consts::PI;
        let q = integrate(20, |x| (k * x).sin().powi(2));
        assert!((q - 0.5).abs() < 1e-14);
    }
}
