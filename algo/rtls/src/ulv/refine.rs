//! Refinement sweep: shrinks `||E||` in `L = [[C, 0], [E, F]]` (Stewart 1993; the block
//! QR refinement of Mathias and Stewart, written with plane rotations).
//!
//! 1. Left rotations zero `E` (E rows top to bottom; in each row from the last column of `C`
//!    to the first), each pairing a row of `C` with the `E` row. The angles are
//!    `~ ||E|| / sigma_min(C)`, so the fill that moves into the block above `F` is small:
//!    `Q L = [[C', G], [0, F']]` with `||G|| ~ ||E|| ||F|| / sigma_min(C)`.
//! 2. Right rotations zero `G` (rows of `C` top to bottom; in each row from the last column
//!    of `F` to the first), each pairing a column of `C` with a column of `F`, applied to
//!    `V` too. The result is lower triangular again, `[[C'', 0], [E'', F'']]` with
//!    `||E''|| ~ ||E|| (||F|| / sigma_min(C))^2`.
//!
//! (Zeroing `E` with right rotations instead would rotate by angles `~ ||E|| / ||F||`,
//! which are large whenever `E` and `F` are of the same size, and would throw signal into
//! the noise block.) Each sweep costs O((p-k) k p) flops: O(p^2) when the noise block has
//! one row, as in the TLS use. `U` (the left rotations) is not stored.

use nalgebra::DMatrix;

use crate::givens::{rotate_cols, rotate_rows, Rot};

/// One refinement sweep at the block boundary `k` (`0 < k < p`).
pub(crate) fn refine_sweep(l: &mut DMatrix<f64>, v: &mut DMatrix<f64>, k: usize) {
    let p = l.nrows();
    debug_assert!(k > 0 && k < p);
    // Phase 1: zero E with left rotations (row j of C, row i of E).
    for i in k..p {
        for j in (0..k).rev() {
            let e = l[(i, j)];
            if e == 0.0 {
                continue;
            }
            let (rot, rho) = Rot::zeroing(l[(j, j)], e);
            // Row j: columns 0..=j and fill k..i; row i: 0..=j (rest zeroed) and k..=i.
            rotate_rows(l, j, i, rot, 0..j);
            rotate_rows(l, j, i, rot, k..i + 1);
            l[(j, j)] = rho;
            l[(i, j)] = 0.0;
        }
    }
    // Phase 2: zero G = l[0..k, k..p] with right rotations (column a of C, column q of F).
    for a in 0..k {
        for q in (k..p).rev() {
            let g = l[(a, q)];
            if g == 0.0 {
                continue;
            }
            let (rot, rho) = Rot::zeroing(l[(a, a)], g);
            rotate_cols(l, a, q, rot, a + 1..p);
            rotate_cols(v, a, q, rot, 0..p);
            l[(a, a)] = rho;
            l[(a, q)] = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lower_with_blocks(p: usize, k: usize, small: f64) -> DMatrix<f64> {
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut l = DMatrix::zeros(p, p);
        for i in 0..p {
            for j in 0..=i {
                let scale = if i >= k { small } else { 1.0 };
                l[(i, j)] = scale * next() + if i == j && i < k { 3.0 } else { 0.0 };
            }
        }
        l
    }

    #[test]
    fn sweep_shrinks_e_and_keeps_shape() {
        for (p, k) in [(5, 4), (6, 3), (4, 1), (7, 5)] {
            let l0 = lower_with_blocks(p, k, 1e-2);
            let mut l = l0.clone();
            let mut v = DMatrix::identity(p, p);
            let e0 = l.view((k, 0), (p - k, k)).norm();
            refine_sweep(&mut l, &mut v, k);
            for i in 0..p {
                for j in i + 1..p {
                    assert_eq!(l[(i, j)], 0.0, "({i},{j}) p={p} k={k}\n{l}");
                }
            }
            // A = L0 = U L V^T for some orthogonal U: L0^T L0 = V L^T L V^T.
            let g0 = l0.transpose() * &l0;
            let g = &v * l.transpose() * &l * v.transpose();
            assert!((g0 - g).norm() < 1e-12, "p={p} k={k}");
            let e1 = l.view((k, 0), (p - k, k)).norm();
            assert!(e1 < 1e-2 * e0, "p={p} k={k}: {e0} -> {e1}\n{l}");
        }
    }
}
