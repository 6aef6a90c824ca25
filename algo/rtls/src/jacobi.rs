//! One-sided (Hestenes) Jacobi SVD: the fallback of the batch oracle.
//!
//! nalgebra's SVD occasionally returns singular vectors that do not match its singular
//! values (dimforge/nalgebra issue #1172, still open for 0.33; we hit it on a 94 x 7 TLS
//! matrix). [`crate::sorted_svd`] therefore checks nalgebra's answer (`V` orthogonal and
//! `||data v_j|| = sigma_j`) and, when the check fails, recomputes with this slower but
//! unconditionally convergent method: orthogonalise the columns of `G = R` (the QR factor
//! of the data) by plane rotations, `G V = U Sigma`, until every pair of columns is
//! orthogonal to machine precision.

use nalgebra::DMatrix;

/// Singular values (unsorted) and right singular vectors of the square `g`.
pub(crate) fn jacobi_svd(mut g: DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let p = g.ncols();
    let mut v = DMatrix::<f64>::identity(p, p);
    for _sweep in 0..60 {
        let mut rotated = false;
        for i in 0..p {
            for j in i + 1..p {
                let alpha = g.column(i).norm_squared();
                let beta = g.column(j).norm_squared();
                let gamma = g.column(i).dot(&g.column(j));
                if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for m in [&mut g, &mut v] {
                    for k in 0..m.nrows() {
                        let (a, b) = (m[(k, i)], m[(k, j)]);
                        m[(k, i)] = c * a - s * b;
                        m[(k, j)] = s * a + c * b;
                    }
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let sigma = (0..p).map(|j| g.column(j).norm()).collect();
    (sigma, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_known_singular_values() {
        // Q1 diag(s) Q2^T with rotations by hand.
        let s = [5.0, 2.0, 1e-3];
        let (c1, s1) = (0.6_f64, 0.8_f64);
        let q1 = DMatrix::from_row_slice(3, 3, &[c1, -s1, 0.0, s1, c1, 0.0, 0.0, 0.0, 1.0]);
        let q2 = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, c1, s1, 0.0, -s1, c1]);
        let a = &q1
            * DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&s))
            * q2.transpose();
        let (mut sigma, v) = jacobi_svd(a.clone());
        for (j, s_j) in sigma.iter().enumerate() {
            assert!(((&a * v.column(j)).norm() - s_j).abs() < 1e-14);
        }
        sigma.sort_by(|x, y| y.total_cmp(x));
        for (got, want) in sigma.iter().zip(s) {
            assert!((got - want).abs() <= 1e-14 * 5.0, "{got} vs {want}");
        }
        assert!((v.transpose() * &v - DMatrix::<f64>::identity(3, 3)).norm() < 1e-14);
    }
}
