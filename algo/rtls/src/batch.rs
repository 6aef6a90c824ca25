//! Batch references: TLS from the SVD of `[A | b]` (the O(p^3) oracle the recursive solver
//! approximates) and ordinary least squares.

use nalgebra::{DMatrix, DVector};

use crate::error::{check_matrix, invalid, RtlsError};
use crate::rtls::{tls_from_basis, TlsSolution, DEFAULT_GAP_TOLERANCE};

/// Batch TLS of `data = [A | b]` (n x p, p - 1 unknowns) with zero tolerance 0 and the
/// default gap tolerance; see [`batch_tls_with`].
pub fn batch_tls(data: &DMatrix<f64>) -> Result<TlsSolution, RtlsError> {
    batch_tls_with(data, 0.0, DEFAULT_GAP_TOLERANCE)
}

/// Batch TLS via the SVD of `data = [A | b]`.
///
/// `r = min(#{sigma_i > zero_tol}, p - 1)`; the noise subspace is spanned by the right
/// singular vectors `N = V[:, r..p]`, and the solution is the minimum-norm one
/// `x = -N_top N_bot^T / ||N_bot||^2` (the plain `x = -v[0..p-1] / v[p-1]` when `r = p - 1`).
/// While `||N_bot|| < gap_tol`, `r` is lowered (next-smallest singular vectors join).
pub fn batch_tls_with(
    data: &DMatrix<f64>,
    zero_tol: f64,
    gap_tol: f64,
) -> Result<TlsSolution, RtlsError> {
    let p = data.ncols();
    if p < 2 {
        return Err(invalid("data", "need at least one unknown column plus b"));
    }
    if !(zero_tol.is_finite() && zero_tol >= 0.0) {
        return Err(invalid(
            "zero_tol",
            format!("must be finite and >= 0, got {zero_tol}"),
        ));
    }
    if !(0.0..1.0).contains(&gap_tol) {
        return Err(invalid(
            "gap_tol",
            format!("must be in [0, 1), got {gap_tol}"),
        ));
    }
    check_matrix("data", data, data.nrows(), p)?;
    if data.nrows() == 0 {
        return Err(RtlsError::NoData);
    }
    let (sigma, v) = sorted_svd(data);
    let rank = sigma.iter().filter(|&&s| s > zero_tol).count().min(p - 1);
    let sv2: Vec<f64> = sigma.iter().map(|s| s * s).collect();
    tls_from_basis(&v, rank, gap_tol, &sv2)
}

/// Singular values (descending, p of them: zero-padded when n < p) and the complete p x p
/// matrix of right singular vectors of `data`.
///
/// nalgebra's SVD, checked (`V` orthogonal, `||data v_j|| = sigma_j` to 1e-10 relative);
/// when the check fails (nalgebra issue #1172), a one-sided Jacobi SVD of the QR factor.
pub fn sorted_svd(data: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let (n, p) = data.shape();
    let padded = if n < p {
        let mut m = DMatrix::zeros(p, p);
        m.rows_mut(0, n).copy_from(data);
        m
    } else {
        data.clone()
    };
    let svd = padded.clone().svd(false, true);
    let (sigma, v) = match svd.v_t {
        Some(v_t) if v_t.shape() == (p, p) => (
            svd.singular_values.iter().copied().collect(),
            v_t.transpose(),
        ),
        _ => (vec![f64::NAN; p], DMatrix::zeros(p, p)),
    };
    let (sigma, v) = if svd_is_consistent(&padded, &sigma, &v) {
        (sigma, v)
    } else {
        let r = padded.qr().r();
        crate::jacobi::jacobi_svd(r)
    };
    let mut order: Vec<usize> = (0..p).collect();
    order.sort_by(|&a, &b| sigma[b].total_cmp(&sigma[a]));
    let sorted = order.iter().map(|&i| sigma[i]).collect();
    let v = DMatrix::from_fn(p, p, |i, j| v[(i, order[j])]);
    (sorted, v)
}

/// `V` orthogonal and `||data v_j|| = sigma_j`, both to 1e-10 relative.
fn svd_is_consistent(data: &DMatrix<f64>, sigma: &[f64], v: &DMatrix<f64>) -> bool {
    let p = v.ncols();
    if sigma.iter().any(|s| !s.is_finite()) {
        return false;
    }
    let smax = sigma
        .iter()
        .fold(0.0_f64, |a, &b| a.max(b))
        .max(f64::MIN_POSITIVE);
    let orth = (v.transpose() * v - DMatrix::<f64>::identity(p, p)).amax();
    let av = data * v;
    orth <= 1e-10 && (0..p).all(|j| (av.column(j).norm() - sigma[j]).abs() <= 1e-10 * smax)
}

/// Weighted least squares `argmin sum w_i (b_i - a_i^T x)^2` for `data = [A | b]`
/// (`weights = None`: all ones), via the SVD of the scaled `A`. Errors when `A` is rank
/// deficient (relative tolerance 1e-12).
pub fn batch_least_squares(
    data: &DMatrix<f64>,
    weights: Option<&[f64]>,
) -> Result<DVector<f64>, RtlsError> {
    let (n, p) = data.shape();
    if p < 2 {
        return Err(invalid("data", "need at least one unknown column plus b"));
    }
    check_matrix("data", data, n, p)?;
    if let Some(w) = weights {
        crate::error::check_finite_len(w, n)?;
        if w.iter().any(|&x| x < 0.0) {
            return Err(invalid("weights", "must be non-negative"));
        }
    }
    let mut a = data.columns(0, p - 1).into_owned();
    let mut b = data.column(p - 1).into_owned();
    if let Some(w) = weights {
        for i in 0..n {
            let s = w[i].sqrt();
            a.row_mut(i).scale_mut(s);
            b[i] *= s;
        }
    }
    let svd = a.svd(true, true);
    let smax = svd.singular_values.max();
    if svd.singular_values.min() <= 1e-12 * smax || n < p - 1 {
        return Err(invalid(
            "data",
            "A is rank deficient: least squares is not unique",
        ));
    }
    svd.solve(&b, 0.0).map_err(|e| invalid("data", e))
}
