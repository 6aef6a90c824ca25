//! Effective sample size and systematic (low-variance) resampling.

use rand::Rng;

/// Effective sample size `1 / sum w_i^2` of normalised weights.
pub fn effective_sample_size(weights: &[f64]) -> f64 {
    let s: f64 = weights.iter().map(|w| w * w).sum();
    if s > 0.0 {
        1.0 / s
    } else {
        0.0
    }
}

/// Normalises log-weights in place into weights that sum to one (log-sum-exp). Returns the
/// log of the sum of `exp(log_w)`, or `None` when no weight is finite (then the weights
/// are left uniform).
pub fn normalise_log_weights(log_w: &[f64], out: &mut Vec<f64>) -> Option<f64> {
    out.clear();
    let max = log_w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        out.resize(log_w.len(), 1.0 / log_w.len().max(1) as f64);
        return None;
    }
    out.extend(log_w.iter().map(|l| (l - max).exp()));
    let sum: f64 = out.iter().sum();
    for w in out.iter_mut() {
        *w /= sum;
    }
    Some(max + sum.ln())
}

/// Systematic resampling: `count` indices into `weights` (normalised), one uniform offset
/// and `count` evenly spaced pointers. Each index `i` appears `count w_i` times rounded up
/// or down, so the resampled set is unbiased with the least added variance.
pub fn systematic<R: Rng + ?Sized>(weights: &[f64], count: usize, rng: &mut R) -> Vec<usize> {
    let mut out = Vec::with_capacity(count);
    if weights.is_empty() || count == 0 {
        return out;
    }
    let step = 1.0 / count as f64;
    let mut u = rng.random::<f64>() * step;
    let mut cum = weights[0];
    let mut i = 0;
    for _ in 0..count {
        while u > cum && i + 1 < weights.len() {
            i += 1;
            cum += weights[i];
        }
        out.push(i);
        u += step;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn ess_known_answers() {
        assert!((effective_sample_size(&[0.25; 4]) - 4.0).abs() < 1e-12);
        assert!((effective_sample_size(&[1.0, 0.0, 0.0]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn log_weights_normalise_without_overflow() {
        let mut w = Vec::new();
        let l = normalise_log_weights(&[-1000.0, -1000.0 + 2f64.ln()], &mut w).unwrap();
        assert!((w[0] - 1.0 / 3.0).abs() < 1e-12 && (w[1] - 2.0 / 3.0).abs() < 1e-12);
        assert!((l - (-1000.0 + 3f64.ln())).abs() < 1e-9);
        assert!(normalise_log_weights(&[f64::NEG_INFINITY; 2], &mut w).is_none());
        assert_eq!(w, vec![0.5, 0.5]);
    }

    #[test]
    fn systematic_keeps_the_count_and_is_unbiased() {
        let weights = [0.5, 0.3, 0.15, 0.05];
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let trials = 5000;
        let count = 10;
        let mut hits = [0usize; 4];
        for _ in 0..trials {
            let idx = systematic(&weights, count, &mut rng);
            assert_eq!(idx.len(), count);
            for (k, w) in weights.iter().enumerate() {
                let c = idx.iter().filter(|&&i| i == k).count() as f64;
                // Low variance: every count is floor or ceil of count * w.
                assert!((c - count as f64 * w).abs() < 1.0 + 1e-9, "{c} {w}");
                hits[k] += c as usize;
            }
        }
        for (k, w) in weights.iter().enumerate() {
            let freq = hits[k] as f64 / (trials * count) as f64;
            // Per-trial count varies by at most 1, so the mean's sd < 1/(count sqrt(trials)).
            assert!((freq - w).abs() < 0.005, "index {k}: {freq} vs {w}");
        }
    }
}
