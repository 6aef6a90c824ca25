//! Shared helpers for the integration tests.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Seeded generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Standard normal sample.
pub fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    Normal::new(0.0, 1.0).unwrap().sample(rng)
}

/// Errors-in-variables data `[A | b]`: true `a ~ N(0, I)`, `b = a^T x`, then iid noise of
/// standard deviation `sigma` on every entry.
pub fn eiv_data(rng: &mut ChaCha8Rng, n: usize, x: &DVector<f64>, sigma: f64) -> DMatrix<f64> {
    let m = x.len();
    let mut data = DMatrix::zeros(n, m + 1);
    for i in 0..n {
        let mut b = 0.0;
        for j in 0..m {
            let a = gauss(rng);
            b += a * x[j];
            data[(i, j)] = a + sigma * gauss(rng);
        }
        data[(i, m)] = b + sigma * gauss(rng);
    }
    data
}

/// Row `i` of a matrix as a Vec.
pub fn row(data: &DMatrix<f64>, i: usize) -> Vec<f64> {
    data.row(i).iter().copied().collect()
}

/// True if every entry above the diagonal is exactly zero.
pub fn is_exactly_lower(l: &DMatrix<f64>) -> bool {
    (0..l.nrows()).all(|i| (i + 1..l.ncols()).all(|j| l[(i, j)] == 0.0))
}

/// `||V^T V - I||_F`.
pub fn orthogonality_error(v: &DMatrix<f64>) -> f64 {
    (v.transpose() * v - DMatrix::identity(v.ncols(), v.ncols())).norm()
}

/// Relative difference `||a - b|| / ||b||`.
pub fn rel(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).norm() / b.norm()
}
