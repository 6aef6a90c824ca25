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

/// Below this `alpha - 1` the entropy and the gain come from their series in `alpha - 1`
/// ([`gain_series`]): the closed form divides a difference of nearly equal logarithms by
/// `alpha - 1` and loses all its digits there (about 1e-16 / (alpha - 1) bits of error).
const SERIES_BELOW: f64 = 1e-3;

/// `H(p) - H_alpha(p)` in bits for `alpha = 1 + e`, small `e`, from the cumulants of
/// `X = ln q` (q the probability of the outcome): `ln sum q^(1+e)` is the cumulant
/// generating function of X at e, so `H - H_alpha = (k2 e / 2 + k3 e^2 / 6 + k4 e^3 / 24 +
/// ...) / ln 2`, with, for the two-point X, `kn = d^n kn(Bernoulli(p))`, `d = ln(p/(1-p))`.
/// The first omitted term is below 1e-13 bits for `e < 1e-3` and any p.
fn gain_series(p: f64, e: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return 0.0;
    }
    let q = 1.0 - p;
    let pq = p * q;
    let d = (p / q).ln();
    let d2 = d * d;
    let k2 = pq * d2;
    let k3 = pq * (q - p) * d2 * d;
    let k4 = pq * (1.0 - 6.0 * pq) * d2 * d2;
    (e * (k2 / 2.0 + e * (k3 / 6.0 + e * k4 / 24.0)) / std::f64::consts::LN_2).max(0.0)
}

/// Renyi entropy of order `alpha` (> 1) of a Bernoulli variable, in bits:
/// `1/(1-alpha) log2(p^alpha + (1-p)^alpha)`, computed without underflow for large alpha
/// (`alpha log2 q_max + log2(1 + (q_min/q_max)^alpha)`) and from its series near 1
/// (`alpha - 1 < 1e-3`, see `gain_series`). `alpha` at or below 1 gives the Shannon
/// entropy (the limit); infinite alpha the min-entropy `-log2 max(p, 1-p)`. NaN inputs
/// give 0.
pub fn renyi(p: f64, alpha: f64) -> f64 {
    if p.is_nan() || alpha.is_nan() {
        return 0.0;
    }
    if alpha <= 1.0 {
        return shannon(p);
    }
    let p = p.clamp(0.0, 1.0);
    if alpha - 1.0 < SERIES_BELOW {
        return (shannon(p) - gain_series(p, alpha - 1.0)).max(0.0);
    }
    let (hi, lo) = if p >= 0.5 { (p, 1.0 - p) } else { (1.0 - p, p) };
    if alpha.is_infinite() {
        return -hi.log2();
    }
    let ratio = (lo / hi).powf(alpha);
    let log_sum = alpha * hi.log2() + ratio.ln_1p() / std::f64::consts::LN_2;
    (log_sum / (1.0 - alpha)).max(0.0)
}

/// The per-cell gain of the proposed utility (eq. 11): `H(p) - H_alpha(p)`, clamped at 0
/// against rounding (from the series near alpha = 1, where the difference would be all
/// rounding). Non-negative, at most `H(p)`, decreasing as alpha falls towards 1.
pub fn renyi_gain(p: f64, alpha: f64) -> f64 {
    if p.is_nan() || alpha.is_nan() || alpha <= 1.0 {
        return 0.0;
    }
    if alpha - 1.0 < SERIES_BELOW {
        return gain_series(p.clamp(0.0, 1.0), alpha - 1.0);
    }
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

    #[test]
    fn the_gain_near_alpha_one_keeps_its_digits() {
        // H(p) - H_alpha(p) in bits, evaluated with 60-digit decimals.
        for (p, a, exact) in [
            (0.3, 1.0002, 2.174_984_869_221_371e-5),
            (0.01, 1.0005, 7.533_859_767_936_053e-5),
            (0.9, 1.00001, 3.134_248_340_223_83e-6),
            (0.3, 1.5, 5.113_428_462_675_337e-2),
        ] {
            let g = renyi_gain(p, a);
            assert!(
                ((g - exact) / exact).abs() < 1e-9,
                "p {p} alpha {a}: {g:e} against {exact:e}"
            );
            assert!((renyi(p, a) - (shannon(p) - exact)).abs() < 1e-12);
        }
        // Continuous across the switch to the series, symmetric in p, 0 at p = 0.5.
        let below = renyi_gain(0.2, 1.0 + SERIES_BELOW * (1.0 - 1e-12));
        let above = renyi_gain(0.2, 1.0 + SERIES_BELOW * (1.0 + 1e-12));
        assert!((below - above).abs() < 1e-12, "{below:e} {above:e}");
        assert!((renyi_gain(0.2, 1.0001) - renyi_gain(0.8, 1.0001)).abs() < 1e-18);
        assert_eq!(renyi_gain(0.5, 1.0001), 0.0);
        // Monotone in alpha where the closed form's rounding used to win (a failing case
        // of the property test: p = 0.50007, sigma 5236 and 197755).
        let p = 0.500_073_540_465_229;
        assert!(
            renyi_gain(p, alpha_from_sigma(197_754.779_301_925_97))
                <= renyi_gain(p, alpha_from_sigma(5_236.015_362_560_613))
        );
    }
}
