//! Smallest-singular-vector estimate for a lower-triangular block (condition estimation).
//!
//! LINPACK-style start (solve `C a = e` choosing `e_i = ±1` to make `|a_i|` grow), then
//! inverse iteration `u <- (C C^T)^{-1} u` with triangular solves, O(r^2) per step. The
//! result is the left singular vector `u` of `C` for `sigma_min`, i.e. `||C^T u||` is
//! (approximately) minimal, which is what the deflation step rotates into the last row.

use nalgebra::DMatrix;

/// Estimates the unit left singular vector of `C = l[0..r, 0..r]` (lower triangular) for its
/// smallest singular value, writing it into `u[0..r]`; `work[0..r]` is scratch.
pub(crate) fn smallest_left_singular_vector(
    l: &DMatrix<f64>,
    r: usize,
    iterations: usize,
    u: &mut [f64],
    work: &mut [f64],
) {
    let u = &mut u[..r];
    let a = &mut work[..r];
    let mut cmax = 0.0_f64;
    for j in 0..r {
        for i in j..r {
            cmax = cmax.max(l[(i, j)].abs());
        }
    }
    if cmax == 0.0 || !cmax.is_finite() {
        u.fill(0.0);
        u[r - 1] = 1.0;
        return;
    }
    // Pivots below this are treated as this (the block is then numerically singular and the
    // estimate points along its null direction, which is what deflation needs).
    let tiny = cmax * f64::EPSILON;
    let pivot = |i: usize| {
        let d = l[(i, i)];
        if d.abs() < tiny {
            if d < 0.0 {
                -tiny
            } else {
                tiny
            }
        } else {
            d
        }
    };
    // LINPACK start: C a = e, e_i = ±1 chosen greedily.
    for i in 0..r {
        let mut s = 0.0;
        for j in 0..i {
            s += l[(i, j)] * a[j];
        }
        let e = if s > 0.0 { -1.0 } else { 1.0 };
        a[i] = (e - s) / pivot(i);
    }
    normalize(a);
    back_solve(l, r, a, u, &pivot);
    normalize(u);
    for _ in 0..iterations {
        forward_solve(l, r, u, a, &pivot);
        normalize(a);
        back_solve(l, r, a, u, &pivot);
        normalize(u);
    }
}

/// Estimates the unit left singular vector of the trailing block `F = l[r..p, r..p]` (lower
/// triangular) for its largest singular value by power iteration on `F F^T`, started from the
/// row norms; writes it into `u[0..p-r]` and returns `||F^T u||` (a lower bound on
/// `sigma_max(F)` that is what rotating `u` into the first row of `F` achieves).
pub(crate) fn largest_left_singular_vector(
    l: &DMatrix<f64>,
    r: usize,
    iterations: usize,
    u: &mut [f64],
    work: &mut [f64],
) -> f64 {
    let p = l.nrows();
    let m = p - r;
    let u = &mut u[..m];
    let w = &mut work[..m];
    for (i, ui) in u.iter_mut().enumerate() {
        *ui = (r..=r + i)
            .map(|j| l[(r + i, j)].powi(2))
            .sum::<f64>()
            .sqrt();
    }
    normalize(u);
    let mut norm = 0.0;
    for it in 0..=iterations {
        // w = F^T u
        for j in 0..m {
            w[j] = (j..m).map(|i| l[(r + i, r + j)] * u[i]).sum();
        }
        norm = w.iter().map(|v| v * v).sum::<f64>().sqrt();
        if it == iterations || norm == 0.0 {
            break;
        }
        // u = F w
        for i in 0..m {
            u[i] = (0..=i).map(|j| l[(r + i, r + j)] * w[j]).sum();
        }
        normalize(u);
    }
    norm
}

/// Solves `C x = rhs` (C lower triangular).
fn forward_solve(
    l: &DMatrix<f64>,
    r: usize,
    rhs: &[f64],
    x: &mut [f64],
    pivot: &impl Fn(usize) -> f64,
) {
    for i in 0..r {
        let mut s = rhs[i];
        for j in 0..i {
            s -= l[(i, j)] * x[j];
        }
        x[i] = s / pivot(i);
    }
}

/// Solves `C^T x = rhs` (C^T upper triangular).
fn back_solve(
    l: &DMatrix<f64>,
    r: usize,
    rhs: &[f64],
    x: &mut [f64],
    pivot: &impl Fn(usize) -> f64,
) {
    for i in (0..r).rev() {
        let mut s = rhs[i];
        for j in i + 1..r {
            s -= l[(j, i)] * x[j];
        }
        x[i] = s / pivot(i);
    }
}

/// Scales `x` to unit norm (leaves a zero vector alone).
fn normalize(x: &mut [f64]) {
    let n = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    if n > 0.0 && n.is_finite() {
        x.iter_mut().for_each(|v| *v /= n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_smallest_left_singular_vector() {
        // Lower-triangular C with singular values spread out.
        let c = DMatrix::from_row_slice(
            4,
            4,
            &[
                5.0, 0.0, 0.0, 0.0, //
                1.0, 3.0, 0.0, 0.0, //
                0.5, -2.0, 0.01, 0.0, //
                0.3, 0.7, 1.0, 2.0,
            ],
        );
        let svd = c.clone().svd(true, false);
        let (imin, smin) =
            svd.singular_values
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |acc, (i, &s)| if s < acc.1 { (i, s) } else { acc },
                );
        let mut u = vec![0.0; 4];
        let mut w = vec![0.0; 4];
        smallest_left_singular_vector(&c, 4, 2, &mut u, &mut w);
        let uv = nalgebra::DVector::from_column_slice(&u);
        let est = (c.transpose() * &uv).norm();
        assert!(
            (est - smin).abs() <= 1e-10 * smin.max(1e-300),
            "{est} vs {smin}"
        );
        let exact = svd.u.unwrap().column(imin).into_owned();
        assert!((exact.dot(&uv).abs() - 1.0).abs() < 1e-10);
    }

    #[test]
    fn singular_block_points_along_its_null_direction() {
        let c = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 2.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
        let mut u = vec![0.0; 3];
        let mut w = vec![0.0; 3];
        smallest_left_singular_vector(&c, 3, 2, &mut u, &mut w);
        let uv = nalgebra::DVector::from_column_slice(&u);
        assert!((c.transpose() * uv).norm() < 1e-12);
    }
}
