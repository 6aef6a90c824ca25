//! Plane (Givens) rotations applied to rows and columns of dense column-major matrices.
//!
//! Written by hand rather than taken from nalgebra's `givens` module because the ULV
//! updates rotate only the index range that can hold non-zeros (rows `j..p` of a column of a
//! lower-triangular factor, say): that range restriction is what keeps an update O(p^2) and
//! keeps the entries above the diagonal exactly zero.

use std::ops::Range;

use nalgebra::DMatrix;

/// The plane rotation `[c s; -s c]`, acting on a pair `(x, y)` as `(c x + s y, -s x + c y)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rot {
    pub c: f64,
    pub s: f64,
}

impl Rot {
    /// The rotation that maps `(a, b)` to `(r, 0)`, and `r`.
    #[inline]
    pub fn zeroing(a: f64, b: f64) -> (Rot, f64) {
        if b == 0.0 {
            (Rot { c: 1.0, s: 0.0 }, a)
        } else if a == 0.0 {
            (Rot { c: 0.0, s: 1.0 }, b)
        } else {
            let r = a.hypot(b);
            (Rot { c: a / r, s: b / r }, r)
        }
    }

    /// `(c x + s y, -s x + c y)`.
    #[inline]
    pub fn apply(self, x: f64, y: f64) -> (f64, f64) {
        (self.c * x + self.s * y, -self.s * x + self.c * y)
    }
}

/// `row_i <- c row_i + s row_j`, `row_j <- -s row_i + c row_j` over the columns `cols`.
#[inline]
pub(crate) fn rotate_rows(m: &mut DMatrix<f64>, i: usize, j: usize, rot: Rot, cols: Range<usize>) {
    debug_assert_ne!(i, j);
    let n = m.nrows();
    let data = m.as_mut_slice();
    for col in cols {
        let (x, y) = rot.apply(data[col * n + i], data[col * n + j]);
        data[col * n + i] = x;
        data[col * n + j] = y;
    }
}

/// `col_i <- c col_i + s col_j`, `col_j <- -s col_i + c col_j` over the rows `rows`.
#[inline]
pub(crate) fn rotate_cols(m: &mut DMatrix<f64>, i: usize, j: usize, rot: Rot, rows: Range<usize>) {
    debug_assert_ne!(i, j);
    let n = m.nrows();
    let data = m.as_mut_slice();
    let (lo, hi) = if i < j { (i, j) } else { (j, i) };
    let (head, tail) = data.split_at_mut(hi * n);
    let col_lo = &mut head[lo * n + rows.start..lo * n + rows.end];
    let col_hi = &mut tail[rows.start..rows.end];
    let (col_i, col_j) = if i < j {
        (col_lo, col_hi)
    } else {
        (col_hi, col_lo)
    };
    for (x, y) in col_i.iter_mut().zip(col_j.iter_mut()) {
        let (nx, ny) = rot.apply(*x, *y);
        *x = nx;
        *y = ny;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zeroing_rotation_zeroes_and_preserves_norm() {
        for &(a, b) in &[
            (3.0, 4.0),
            (-1.0, 2.0),
            (0.0, -5.0),
            (7.0, 0.0),
            (1e-300, 1e300),
        ] {
            let (rot, r) = Rot::zeroing(a, b);
            let (x, y) = rot.apply(a, b);
            assert!((x - r).abs() <= 1e-12 * r.abs().max(1e-300), "{a} {b}");
            assert!(y.abs() <= 1e-12 * r.abs(), "{a} {b}: {y}");
            assert!((rot.c * rot.c + rot.s * rot.s - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn row_and_column_rotations_match_matrix_products() {
        let m0 = DMatrix::from_fn(4, 4, |i, j| (i * 4 + j) as f64 + 0.5);
        let (rot, _) = Rot::zeroing(0.6, 0.8);
        let mut g = DMatrix::identity(4, 4);
        // Left rotation on rows 1 and 3.
        g[(1, 1)] = rot.c;
        g[(1, 3)] = rot.s;
        g[(3, 1)] = -rot.s;
        g[(3, 3)] = rot.c;
        let mut m = m0.clone();
        rotate_rows(&mut m, 1, 3, rot, 0..4);
        assert!((&m - &g * &m0).norm() < 1e-12);
        // Right rotation on columns 3 and 0 (col_3 <- c col_3 + s col_0).
        let mut h = DMatrix::identity(4, 4);
        h[(3, 3)] = rot.c;
        h[(0, 3)] = rot.s;
        h[(3, 0)] = -rot.s;
        h[(0, 0)] = rot.c;
        let mut m = m0.clone();
        rotate_cols(&mut m, 3, 0, rot, 0..4);
        assert!((&m - &m0 * &h).norm() < 1e-12);
    }
}
