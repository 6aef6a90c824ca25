//! Intervals for the benches' run-to-run figures: the mean over independent runs with the
//! half-width of its two-sided 95 % Student-t interval, and the same for paired differences
//! (two configurations on the same seeds and starts).

use serde::{Deserialize, Serialize};

/// Mean over runs and the half-width of its 95 % interval (`mean ± ci95`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanCi {
    /// Mean.
    pub mean: f64,
    /// Half-width of the two-sided 95 % Student-t interval of the mean; NaN below 2 runs.
    pub ci95: f64,
    /// Runs.
    pub n: usize,
}

impl MeanCi {
    /// Of `v` (NaN entries are refused: `None`); an empty sample gives NaN mean.
    pub fn of(v: &[f64]) -> Option<MeanCi> {
        if v.iter().any(|x| x.is_nan()) {
            return None;
        }
        let n = v.len();
        if n == 0 {
            return Some(MeanCi {
                mean: f64::NAN,
                ci95: f64::NAN,
                n,
            });
        }
        let mean = v.iter().sum::<f64>() / n as f64;
        let ci95 = if n < 2 {
            f64::NAN
        } else {
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            t975(n - 1) * (var / n as f64).sqrt()
        };
        Some(MeanCi { mean, ci95, n })
    }

    /// Of the paired differences `a[i] - b[i]`; `None` when the lengths differ or a value is
    /// NaN.
    pub fn paired(a: &[f64], b: &[f64]) -> Option<MeanCi> {
        if a.len() != b.len() {
            return None;
        }
        let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
        MeanCi::of(&d)
    }

    /// Whether the interval excludes zero (the difference is significant at 5 %).
    pub fn excludes_zero(&self) -> bool {
        self.ci95.is_finite() && (self.mean.abs() > self.ci95)
    }

    /// `mean ± ci95` scaled by `k` with `digits` decimals (`12.3 ± 1.4`); the mean alone
    /// when there is no interval (one run).
    pub fn text(&self, k: f64, digits: usize) -> String {
        if !self.ci95.is_finite() {
            return format!("{:.*}", digits, self.mean * k);
        }
        format!(
            "{:.*} ± {:.*}",
            digits,
            self.mean * k,
            digits,
            self.ci95 * k
        )
    }
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom (table to 30, then the
/// normal approximation corrected to order 1/df).
pub fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => T[df - 1],
        _ => {
            let z: f64 = 1.959_964;
            z + (z.powi(3) + z) / (4.0 * df as f64)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_intervals() {
        // 1..=5: mean 3, sample sd sqrt(2.5), se sqrt(0.5), t(4) = 2.776.
        let m = MeanCi::of(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert_eq!(m.mean, 3.0);
        assert!((m.ci95 - 2.776 * 0.5f64.sqrt()).abs() < 1e-12);
        assert!(m.excludes_zero());
        let one = MeanCi::of(&[2.0]).unwrap();
        assert!(one.ci95.is_nan() && !one.excludes_zero());
        assert!(MeanCi::of(&[1.0, f64::NAN]).is_none());
        assert!(MeanCi::of(&[]).unwrap().mean.is_nan());
        // Paired: a constant shift has no spread.
        let p = MeanCi::paired(&[3.0, 5.0, 9.0], &[2.0, 4.0, 8.0]).unwrap();
        assert_eq!((p.mean, p.ci95), (1.0, 0.0));
        assert!(MeanCi::paired(&[1.0], &[1.0, 2.0]).is_none());
        assert_eq!(m.text(100.0, 1), "300.0 ± 196.3");
        assert_eq!(one.text(1.0, 2), "2.00");
    }

    #[test]
    fn t_quantiles_fall_towards_the_normal() {
        assert!(t975(0).is_nan());
        assert_eq!(t975(1), 12.706);
        assert_eq!(t975(19), 2.093);
        // df 40: 2.021 (tables); df 120: 1.980.
        assert!((t975(40) - 2.021).abs() < 2e-3, "{}", t975(40));
        assert!((t975(120) - 1.980).abs() < 1e-3, "{}", t975(120));
        for df in 1..200 {
            assert!(t975(df + 1) <= t975(df) + 1e-12, "{df}");
        }
    }
}
