//! Linear features of (state, action) pairs and the Gibbs (softmax) policy over them.
//!
//! `pi_theta(s, a) = exp(theta . phi_sa) / sum_b exp(theta . phi_sb)` with binary sparse
//! features: `theta . phi_sa` is the sum of `theta` over the active indices of `(s, a)`.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::error::{LearningError, Result};

/// The active binary features of one state with each of its actions: `actions` blocks of
/// `per_action` indices into a weight vector. An index may repeat (within a block it then
/// counts twice; across blocks it is a feature two actions share).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FeatureSet {
    actions: usize,
    per_action: usize,
    indices: Vec<u32>,
}

impl FeatureSet {
    /// A feature set; `indices.len()` must equal `actions * per_action`, both non-zero.
    pub fn new(actions: usize, per_action: usize, indices: Vec<u32>) -> Result<Self> {
        if actions == 0 || per_action == 0 {
            return Err(LearningError::SizeMismatch {
                what: "feature set actions x per_action",
                expected: 1,
                got: 0,
            });
        }
        if indices.len() != actions * per_action {
            return Err(LearningError::SizeMismatch {
                what: "feature set indices",
                expected: actions * per_action,
                got: indices.len(),
            });
        }
        Ok(Self::from_parts(actions, per_action, indices))
    }

    /// Unchecked constructor for callers that build consistent sizes.
    pub(crate) fn from_parts(actions: usize, per_action: usize, indices: Vec<u32>) -> Self {
        debug_assert_eq!(indices.len(), actions * per_action);
        FeatureSet {
            actions,
            per_action,
            indices,
        }
    }

    /// Number of actions.
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// Active features per action.
    pub fn per_action(&self) -> usize {
        self.per_action
    }

    /// The active indices of action `a` (panics on a bad `a`: callers index with
    /// `0..actions()`).
    pub fn action(&self, a: usize) -> &[u32] {
        &self.indices[a * self.per_action..(a + 1) * self.per_action]
    }

    /// All indices, action by action.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// The largest index plus one (the weight vector must be at least this long).
    pub fn min_table_size(&self) -> usize {
        self.indices
            .iter()
            .map(|&i| i as usize + 1)
            .max()
            .unwrap_or(0)
    }
}

/// `params . phi_sa` for action `a`.
pub fn score(params: &[f64], features: &FeatureSet, a: usize) -> f64 {
    features.action(a).iter().map(|&i| params[i as usize]).sum()
}

/// The Gibbs distribution over the actions of `features` under `params`, written to `out`
/// (resized). Scores are shifted by their maximum, so large parameters do not overflow.
pub fn gibbs_into(params: &[f64], features: &FeatureSet, out: &mut Vec<f64>) {
    out.clear();
    out.extend((0..features.actions()).map(|a| score(params, features, a)));
    let max = out.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let mut sum = 0.0;
    for p in out.iter_mut() {
        *p = (*p - max).exp();
        sum += *p;
    }
    for p in out.iter_mut() {
        *p /= sum;
    }
}

/// The Gibbs distribution (allocating form of [`gibbs_into`]).
pub fn gibbs(params: &[f64], features: &FeatureSet) -> Vec<f64> {
    let mut out = Vec::with_capacity(features.actions());
    gibbs_into(params, features, &mut out);
    out
}

/// The gradient of `pi(s, a)` with respect to `params`, dense (length `params.len()`):
/// `d pi(s,a) / d theta = pi(s,a) (phi_sa - sum_b pi(s,b) phi_sb)`. For tests and analysis;
/// the learner applies the same rule sparsely.
pub fn gibbs_gradient(params: &[f64], features: &FeatureSet, a: usize) -> Result<Vec<f64>> {
    if a >= features.actions() {
        return Err(LearningError::BadAction {
            action: a,
            actions: features.actions(),
        });
    }
    if features.min_table_size() > params.len() {
        return Err(LearningError::SizeMismatch {
            what: "parameter vector",
            expected: features.min_table_size(),
            got: params.len(),
        });
    }
    let pi = gibbs(params, features);
    let mut g = vec![0.0; params.len()];
    for &i in features.action(a) {
        g[i as usize] += pi[a];
    }
    for (b, pb) in pi.iter().enumerate() {
        for &i in features.action(b) {
            g[i as usize] -= pi[a] * pb;
        }
    }
    Ok(g)
}

/// Samples an action from a distribution (inverse CDF on one uniform draw).
pub fn sample(probabilities: &[f64], rng: &mut ChaCha8Rng) -> usize {
    let u: f64 = rng.random::<f64>();
    let mut acc = 0.0;
    for (a, p) in probabilities.iter().enumerate() {
        acc += p;
        if u < acc {
            return a;
        }
    }
    probabilities.len().saturating_sub(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn features() -> FeatureSet {
        // 3 actions, 2 features each, index 1 shared by actions 0 and 1.
        FeatureSet::new(3, 2, vec![0, 1, 1, 2, 3, 4]).unwrap()
    }

    #[test]
    fn gradient_matches_finite_difference() {
        let fs = features();
        let theta = vec![0.3, -0.7, 0.2, 1.1, -0.4];
        for a in 0..3 {
            let g = gibbs_gradient(&theta, &fs, a).unwrap();
            for i in 0..theta.len() {
                let h = 1e-6;
                let mut up = theta.clone();
                up[i] += h;
                let mut dn = theta.clone();
                dn[i] -= h;
                let fd = (gibbs(&up, &fs)[a] - gibbs(&dn, &fs)[a]) / (2.0 * h);
                assert!((fd - g[i]).abs() < 1e-8, "a={a} i={i}: {fd} vs {}", g[i]);
            }
        }
    }

    #[test]
    fn distribution_sums_to_one_and_survives_huge_parameters() {
        let fs = features();
        let p = gibbs(&[800.0, 0.0, 0.0, -900.0, 0.0], &fs);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(p.iter().all(|x| x.is_finite()));
        assert!(p[0] > 0.999);
    }

    #[test]
    fn sampling_follows_the_distribution() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let p = [0.2, 0.5, 0.3];
        let mut n = [0usize; 3];
        for _ in 0..20000 {
            n[sample(&p, &mut rng)] += 1;
        }
        for a in 0..3 {
            let f = n[a] as f64 / 20000.0;
            assert!((f - p[a]).abs() < 0.015, "{a}: {f}");
        }
    }

    #[test]
    fn bad_sizes_are_errors() {
        assert!(FeatureSet::new(3, 2, vec![0; 5]).is_err());
        assert!(gibbs_gradient(&[0.0; 3], &features(), 0).is_err());
        assert!(gibbs_gradient(&[0.0; 5], &features(), 3).is_err());
    }
}
