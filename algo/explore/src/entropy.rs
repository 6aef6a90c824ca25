//! Entropies of Bernoulli cells and Gaussian poses, the Renyi information gain (eq. 11) and
//! the optimality criteria that turn a covariance into the scalar sigma (eqs. 13-16).

use nalgebra::{DMatrix, SymmetricEigen};

/// Shannon entropy of a Bernoulli variable in bits: `-p log2 p - (1-p) log2 (1-p)`;
/// 0 at p = 0 or 1, 1 at p = 0.5. Values outside [0, 1] are clamped; NaN gives 0.
pub fn shannon(p: f64) -> f64 {
    if p.is_nan() {
        return 0.0;
    }
    let p = p.clamp(0.0, 1.0);
    let term = |q: f64| if q <= 0.0 { 0.0 } else { -q * q.log2() };
    term(p) + term(1.0 - p)
}

/// Renyi entropy of order `alpha` (> 1) of a Bernoulli variable, in bits:
/// `1/(1-alpha) log2(p^alpha + (1-p)^alpha)`, computed without underflow for large alpha
/// (`alpha log2 q_max + log2(1 + (q_min/q_max)^alpha)`). `alpha` within 1e-9 of 1 (or
/// below) gives the Shannon entropy (the limit); infinite alpha the min-entropy
/// `-log2 max(p, 1-p)`.
pub fn renyi(p: f64, alpha: f64) -> f64 {
    if p.is_nan() || alpha.is_nan() {
        return 0.0;
    }
    if alpha <= 1.0 + 1e-9 {
        return shannon(p);
    }
    let p = p.clamp(0.0, 1.0);
    let (hi, lo) = if p >= 0.5 { (p, 1.0 - p) } else { (1.0 - p, p) };
    if alpha.is_infinite() {
        return -hi.log2();
    }
    let ratio = (lo / hi).powf(alpha);
    let log_sum = alpha * hi.log2() + ratio.ln_1p() / std::f64::consts::LN_2;
    (log_sum / (1.0 - alpha)).max(0.0)
}

/// The per-cell gain of the proposed utility (eq. 11): `H(p) - H_alpha(p)`, clamped at 0
/// against rounding. Non-negative, at most `H(p)`, decreasing as alpha falls towards 1.
pub fn renyi_gain(p: f64, alpha: f64) -> f64 {
    (shannon(p) - renyi(p, alpha)).max(0.0)
}

/// `alpha = 1 + 1/sigma` (eq. 13); sigma <= 0 gives infinity (perfect localisation),
/// an infinite or NaN sigma gives 1 (lost: no gain).
pub fn alpha_from_sigma(sigma: f64) -> f64 {
    if sigma.is_nan() || sigma.is_infinite() {
        1.0
    } else if sigma <= 0.0 {
        f64::INFINITY
    } else {
        1.0 + 1.0 / sigma
    }
}

/// Differential entropy of an n-dimensional Gaussian (eq. 3, nats):
/// `n/2 (1 + ln 2 pi) + 1/2 ln det Sigma`; `None` if Sigma is not positive definite or
/// not square.
pub fn pose_entropy(covariance: &DMatrix<f64>) -> Option<f64> {
    let n = covariance.nrows();
    if n == 0 || covariance.ncols() != n || covariance.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let chol = covariance.clone().cholesky()?;
    let log_det: f64 = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
    Some(n as f64 / 2.0 * (1.0 + (2.0 * std::f64::consts::PI).ln()) + 0.5 * log_det)
}

/// A criterion of the Theory of Optimal Experimental Design mapping a covariance to a scalar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Optimality {
    /// A-optimality: `trace(Sigma) / n` (eq. 14).
    A,
    /// D-optimality: `det(Sigma)^(1/n) = exp(mean log eigenvalue)` (eq. 15).
    D,
    /// E-optimality: the largest eigenvalue (eq. 16).
    E,
}

impl Optimality {
    /// The scalar of a symmetric covariance; `None` if not square, empty, non-finite or (for
    /// D) not positive definite.
    pub fn sigma(self, covariance: &DMatrix<f64>) -> Option<f64> {
        let n = covariance.nrows();
        if n == 0 || covariance.ncols() != n || covariance.iter().any(|v| !v.is_finite()) {
            return None;
        }
        match self {
            Optimality::A => Some(covariance.trace() / n as f64),
            Optimality::D => {
                let chol = covariance.clone().cholesky()?;
                let mean_log =
                    2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>() / n as f64;
                Some(mean_log.exp())
            }
            Optimality::E => {
                let sym = (covariance + covariance.transpose()) * 0.5;
                let eig = SymmetricEigen::new(sym);
                eig.eigenvalues.iter().cloned().reduce(f64::max)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        assert!((shannon(0.5) - 1.0).abs() < 1e-15);
        assert_eq!(shannon(0.0), 0.0);
        assert_eq!(shannon(1.0), 0.0);
        // alpha = 2: collision entropy -log2(p^2 + q^2).
        let p: f64 = 0.2;
        let h2 = -(p * p + 0.64).log2();
        assert!((renyi(p, 2.0) - h2).abs() < 1e-12);
        assert!((renyi(0.3, f64::INFINITY) + 0.7f64.log2()).abs() < 1e-12);
        // Huge alpha stays finite and approaches the min-entropy.
        assert!((renyi(0.3, 1e9) + 0.7f64.log2()).abs() < 1e-6);
        assert!((renyi(0.5, 1e6) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn criteria_known_answers() {
        let c = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 4.0, 16.0]));
        assert!((Optimality::A.sigma(&c).unwrap() - 7.0).abs() < 1e-12);
        assert!((Optimality::D.sigma(&c).unwrap() - 4.0).abs() < 1e-12);
        assert!((Optimality::E.sigma(&c).unwrap() - 16.0).abs() < 1e-9);
        let bad = DMatrix::from_element(2, 2, f64::NAN);
        assert!(Optimality::A.sigma(&bad).is_none());
        let h = pose_entropy(&DMatrix::identity(3, 3)).unwrap();
        assert!((h - 1.5 * (1.0 + (2.0 * std::f64::consts::PI).ln())).abs() < 1e-12);
        assert!(pose_entropy(&DMatrix::zeros(3, 3)).is_none());
    }
}
