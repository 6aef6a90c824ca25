//! Rank-revealing ULV decomposition with O(p^2) row updating (Stewart 1993).
//!
//! The data matrix `A` (n x p, rows arriving one at a time, older rows down-weighted by the
//! forgetting factor `beta`) is kept as `A = U L V^T` with `V` orthogonal and
//! `L = [[C, 0], [E, F]]` lower triangular, `C` r x r. `U` is never stored: the state is the
//! triple `[L, V, r]`. The rank `r` is the number of singular values judged above the
//! tolerance; `[E F]` holds the rest and the last `p - r` columns of `V` span the
//! approximate noise subspace.
//!
//! One update with the row `x^T` (see [`Ulv::update`]):
//! 1. `z^T = x^T V`, `L <- beta L`.
//! 2. If `r < p`: right rotations on columns `r..p` (applied to `L` and `V`) reduce the noise
//!    part `z[r..p]` to a multiple of `e_r`; each fill-in above `F`'s diagonal is removed by a
//!    left rotation.
//! 3. Fold the row in with left rotations, from its last non-zero column backwards (row `k`
//!    of `L` paired with `z` zeroes `z_k`). If the noise part was non-zero the new row now
//!    lives in row `r` and `r` tentatively becomes `r + 1` — also when the noise part is below
//!    the tolerance, because folding it through row `r` without raising `r` would mix the
//!    large signal part `z[0..r]` into `E`. Step 4 lowers `r` again when the new singular
//!    value is small, so the rule is: a noise component above the tolerance keeps the rank
//!    increase, a small one is undone by deflation.
//!
//!    3b. Rank increase by accumulation: many rows, each with a noise part below the
//!    tolerance, can together push the largest singular value of `F` above it. When
//!    `||F||_F` exceeds the tolerance, `F`'s largest left singular vector is estimated
//!    (power iteration) and rotated into `F`'s first row (left rotations, fill-ins removed
//!    by right rotations); if that row's norm exceeds the tolerance, `r <- r + 1`.
//! 4. Deflation: estimate the smallest left singular vector `u` of `C` (LINPACK start plus
//!    inverse iteration); left rotations reduce `u` to `e_{r-1}` (each fill-in removed by a
//!    right rotation, applied to `V`), so the last row of `C` has norm ~ `sigma_min(C)`; if
//!    that norm is at most the tolerance, `r <- r - 1` and repeat. When `r = p` this still
//!    moves `sigma_min` to the last row, so `V`'s last column tracks the smallest singular
//!    vector (what TLS needs with a zero tolerance).
//! 5. Refinement sweeps at the boundary `k = min(r, p - 1)` shrink `||E||`.
//!
//! Cost per update: O(p^2) for steps 1-4 (each repeat of 3b or 4 another O(p^2)) and for
//! each sweep when `p - k = 1`; a sweep costs O((p-k) k p) when the noise subspace has
//! several dimensions.

mod condest;
mod refine;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::error::{check_finite_len, check_matrix, invalid, RtlsError};
use crate::givens::{rotate_cols, rotate_rows, Rot};

/// Parameters of the ULV decomposition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UlvConfig {
    /// Rank (zero) tolerance, in the units of the data's singular values: a singular value at
    /// or below it counts as noise. Default `0.0`: every direction with any energy counts as
    /// signal, as in the paper's RTLS (TLS then uses the last column of `V`).
    pub tolerance: f64,
    /// Forgetting factor `beta` in `(0, 1]`, applied to `L` before each new row (row weights
    /// `beta^(age)`). Default `1.0`: no forgetting, the decomposition equals the batch one.
    pub forgetting: f64,
    /// Refinement sweeps per update. Default `1`: each sweep reduces `||E||` by about
    /// `(||F|| / sigma_min(C))^2`, and sweeps compound over updates, so one keeps `E` at
    /// round-off level for well separated singular values at the least cost.
    pub refine_sweeps: usize,
    /// Inverse-iteration steps after the LINPACK start in the condition estimator. Default
    /// `2`: enough for the deflation to find `sigma_min(C)` to a few digits when it is well
    /// separated (convergence factor `(sigma_min / sigma_next)^2` per step).
    pub inverse_iterations: usize,
}

impl Default for UlvConfig {
    fn default() -> Self {
        Self {
            tolerance: 0.0,
            forgetting: 1.0,
            refine_sweeps: 1,
            inverse_iterations: 2,
        }
    }
}

impl UlvConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<(), RtlsError> {
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(invalid(
                "tolerance",
                format!("must be finite and >= 0, got {}", self.tolerance),
            ));
        }
        if !(self.forgetting > 0.0 && self.forgetting <= 1.0) {
            return Err(invalid(
                "forgetting",
                format!("must be in (0, 1], got {}", self.forgetting),
            ));
        }
        if self.refine_sweeps > 16 {
            return Err(invalid(
                "refine_sweeps",
                format!("must be at most 16, got {}", self.refine_sweeps),
            ));
        }
        if self.inverse_iterations > 16 {
            return Err(invalid(
                "inverse_iterations",
                format!("must be at most 16, got {}", self.inverse_iterations),
            ));
        }
        Ok(())
    }
}

/// The ULV decomposition state `[L, V, r]` of a (forgetting-weighted) n x p data matrix.
#[derive(Debug, Clone)]
pub struct Ulv {
    l: DMatrix<f64>,
    v: DMatrix<f64>,
    rank: usize,
    rows: u64,
    effective_rows: f64,
    config: UlvConfig,
    z: Vec<f64>,
    u: Vec<f64>,
    work: Vec<f64>,
}

impl Ulv {
    /// An empty decomposition of p columns (`L = 0`, `V = I`, `r = 0`).
    pub fn new(p: usize, config: UlvConfig) -> Result<Self, RtlsError> {
        config.validate()?;
        if p == 0 {
            return Err(invalid("p", "the data must have at least one column"));
        }
        Ok(Self {
            l: DMatrix::zeros(p, p),
            v: DMatrix::identity(p, p),
            rank: 0,
            rows: 0,
            effective_rows: 0.0,
            config,
            z: vec![0.0; p],
            u: vec![0.0; p],
            work: vec![0.0; p],
        })
    }

    /// The decomposition of a batch of rows (`data` is n x p, rows equally weighted), from
    /// the SVD of `data`: `L = diag(sigma)` (descending), `V` the right singular vectors,
    /// `r = #{sigma_i > tolerance}`. Later rows are added with [`Ulv::update`].
    pub fn from_rows(data: &DMatrix<f64>, config: UlvConfig) -> Result<Self, RtlsError> {
        let p = data.ncols();
        let mut ulv = Self::new(p, config)?;
        check_matrix("data", data, data.nrows(), p)?;
        let n = data.nrows();
        if n == 0 {
            return Ok(ulv);
        }
        let (sigma, v) = crate::batch::sorted_svd(data);
        for (k, &s) in sigma.iter().enumerate() {
            ulv.l[(k, k)] = s;
            if s > config.tolerance {
                ulv.rank = k + 1;
            }
        }
        ulv.v = v;
        ulv.rows = n as u64;
        ulv.effective_rows = n as f64;
        Ok(ulv)
    }

    /// Adds the row `x^T` (length p); see the module documentation for the steps. A row of
    /// the wrong length or with a non-finite entry is an error and leaves the state as it was.
    pub fn update(&mut self, row: &[f64]) -> Result<(), RtlsError> {
        let p = self.dim();
        check_finite_len(row, p)?;
        let Self { l, v, z, .. } = self;
        // z = V^T x (column j of V dotted with x).
        for (j, zj) in z.iter_mut().enumerate() {
            *zj = v.column(j).iter().zip(row).map(|(a, b)| a * b).sum();
        }
        let beta = self.config.forgetting;
        if beta != 1.0 {
            *l *= beta;
        }
        self.rows += 1;
        self.effective_rows = beta * beta * self.effective_rows + 1.0;
        let r = self.rank;
        let mut last = p; // last non-zero column of z to fold (p = none)
        if r < p {
            self.gather_noise();
            if self.z[r] != 0.0 {
                last = r;
                self.rank = r + 1;
            } else if r > 0 {
                last = r - 1;
            }
        } else {
            last = p - 1;
        }
        if last < p {
            self.fold(last);
        }
        self.raise_rank();
        self.deflate();
        let k = self.rank.min(p - 1);
        if k > 0 {
            for _ in 0..self.config.refine_sweeps {
                refine::refine_sweep(&mut self.l, &mut self.v, k);
            }
        }
        Ok(())
    }

    /// Extra refinement sweeps at the TLS boundary `min(r, p - 1)` (e.g. before reading a
    /// solution after many updates with `refine_sweeps = 0`).
    pub fn refine(&mut self, sweeps: usize) {
        let k = self.rank.min(self.dim() - 1);
        if k > 0 {
            for _ in 0..sweeps {
                refine::refine_sweep(&mut self.l, &mut self.v, k);
            }
        }
    }

    /// Step 2: rotate `z[r..p]` into `z[r]` with right rotations, restoring `F` with left ones.
    fn gather_noise(&mut self) {
        let p = self.dim();
        let r = self.rank;
        let Self { l, v, z, .. } = self;
        for k in (r + 1..p).rev() {
            if z[k] == 0.0 {
                continue;
            }
            let (rot, rho) = Rot::zeroing(z[k - 1], z[k]);
            z[k - 1] = rho;
            z[k] = 0.0;
            rotate_cols(v, k - 1, k, rot, 0..p);
            // Column k-1 has non-zeros in rows k-1..p, column k in rows k..p.
            rotate_cols(l, k - 1, k, rot, k - 1..p);
            // Fill-in at (k-1, k): left rotation of rows k and k-1 (both within columns 0..=k).
            let (rot2, rho2) = Rot::zeroing(l[(k, k)], l[(k - 1, k)]);
            rotate_rows(l, k, k - 1, rot2, 0..k);
            l[(k, k)] = rho2;
            l[(k - 1, k)] = 0.0;
        }
    }

    /// Step 3: fold `z` (non-zero in `0..=last`) into `L` with left rotations.
    fn fold(&mut self, last: usize) {
        let Self { l, z, .. } = self;
        let n = l.nrows();
        let data = l.as_mut_slice();
        for k in (0..=last).rev() {
            if z[k] == 0.0 {
                continue;
            }
            let (rot, rho) = Rot::zeroing(data[k * n + k], z[k]);
            for (j, zj) in z.iter_mut().enumerate().take(k) {
                let (a, b) = rot.apply(data[j * n + k], *zj);
                data[j * n + k] = a;
                *zj = b;
            }
            data[k * n + k] = rho;
            z[k] = 0.0;
        }
    }

    /// Step 3b: energy accumulated in `F` over many rows (each with a small noise part) can
    /// push `sigma_max(F)` above the tolerance without any single row doing so. When
    /// `||F||_F` exceeds the tolerance, estimate `F`'s largest left singular vector `u` (power
    /// iteration), rotate it into `F`'s first row (left rotations, fill-ins removed by right
    /// rotations applied to `V`), and if that row is above the tolerance, `r <- r + 1`.
    fn raise_rank(&mut self) {
        let p = self.dim();
        let tol = self.config.tolerance;
        while self.rank < p {
            let r = self.rank;
            let m = p - r;
            let f_norm2: f64 = (r..p)
                .map(|i| (r..=i).map(|j| self.l[(i, j)].powi(2)).sum::<f64>())
                .sum();
            if f_norm2.sqrt() <= tol || f_norm2 == 0.0 {
                return;
            }
            let Self { l, v, u, work, .. } = self;
            let iterations = 2 * self.config.inverse_iterations + 2;
            let est = condest::largest_left_singular_vector(l, r, iterations, u, work);
            if est <= tol {
                return;
            }
            for k in (1..m).rev() {
                if u[k] == 0.0 {
                    continue;
                }
                let (rot, rho) = Rot::zeroing(u[k - 1], u[k]);
                u[k - 1] = rho;
                u[k] = 0.0;
                let (i, j) = (r + k - 1, r + k);
                rotate_rows(l, i, j, rot, 0..j + 1);
                // Fill-in at (i, j): right rotation of columns i and j, rows i..p.
                let (rot2, rho2) = Rot::zeroing(l[(i, i)], l[(i, j)]);
                rotate_cols(l, i, j, rot2, j..p);
                rotate_cols(v, i, j, rot2, 0..p);
                l[(i, i)] = rho2;
                l[(i, j)] = 0.0;
            }
            self.rank += 1;
        }
    }

    /// Step 4: move `sigma_min(C)` into the last row of `C`; lower `r` while that row is small.
    fn deflate(&mut self) {
        while self.rank > 0 {
            let r = self.rank;
            self.move_smallest_to_row(r);
            let last_row = (0..r)
                .map(|j| self.l[(r - 1, j)].powi(2))
                .sum::<f64>()
                .sqrt();
            if last_row <= self.config.tolerance {
                self.rank -= 1;
            } else {
                break;
            }
        }
    }

    /// Rotates the smallest singular direction of the leading `m x m` block of `L` into its
    /// row `m - 1`: left rotations reduce the estimated left singular vector `u` to `e_{m-1}`,
    /// each fill-in removed by a right rotation (applied to `V`).
    fn move_smallest_to_row(&mut self, m: usize) {
        if m < 2 {
            return;
        }
        let p = self.dim();
        let Self { l, v, u, work, .. } = self;
        condest::smallest_left_singular_vector(l, m, self.config.inverse_iterations, u, work);
        for i in 0..m - 1 {
            if u[i] == 0.0 {
                continue;
            }
            let (rot, rho) = Rot::zeroing(u[i + 1], u[i]);
            u[i + 1] = rho;
            u[i] = 0.0;
            // Rows i and i+1 of the block (non-zeros in columns 0..=i+1).
            rotate_rows(l, i + 1, i, rot, 0..i + 2);
            // Fill-in at (i, i+1): right rotation of columns i and i+1, rows i..p.
            let (rot2, rho2) = Rot::zeroing(l[(i, i)], l[(i, i + 1)]);
            rotate_cols(l, i, i + 1, rot2, i + 1..p);
            rotate_cols(v, i, i + 1, rot2, 0..p);
            l[(i, i)] = rho2;
            l[(i, i + 1)] = 0.0;
        }
    }

    /// Makes the boundary `k` rank revealing whatever `r` is: moves the smallest singular
    /// direction of the leading `(k+1) x (k+1)` block into row `k`, then `sweeps` refinement
    /// sweeps at `k`, so that the columns `k..p` of `V` approximate the trailing right
    /// singular subspace of dimension `p - k`. Used when the gap tolerance lowers the TLS
    /// rank below the maintained boundary. Does not change `r`.
    pub fn reveal_boundary(&mut self, k: usize, sweeps: usize) {
        let p = self.dim();
        if k == 0 || k >= p {
            return;
        }
        self.move_smallest_to_row(k + 1);
        for _ in 0..sweeps {
            refine::refine_sweep(&mut self.l, &mut self.v, k);
        }
    }

    /// Number of columns p.
    pub fn dim(&self) -> usize {
        self.l.nrows()
    }

    /// The lower-triangular factor `L` (p x p).
    pub fn l(&self) -> &DMatrix<f64> {
        &self.l
    }

    /// The orthogonal factor `V` (p x p).
    pub fn v(&self) -> &DMatrix<f64> {
        &self.v
    }

    /// The numerical rank `r` (size of `C`).
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Rows added so far (batch rows included).
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Forgetting-weighted row count `sum beta^(2 age)` (equals [`Ulv::rows`] for `beta = 1`).
    pub fn effective_rows(&self) -> f64 {
        self.effective_rows
    }

    /// The configuration.
    pub fn config(&self) -> &UlvConfig {
        &self.config
    }

    /// Frobenius norm of the rows `k..p` of `L` (the noise block `[E F]` for `k = r`).
    pub fn tail_norm(&self, k: usize) -> f64 {
        let p = self.dim();
        let mut s = 0.0;
        for i in k.min(p)..p {
            for j in 0..=i {
                s += self.l[(i, j)].powi(2);
            }
        }
        s.sqrt()
    }

    /// Frobenius norm of `E` at the boundary `k` (rows `k..p`, columns `0..k`).
    pub fn e_norm(&self, k: usize) -> f64 {
        let p = self.dim();
        let k = k.min(p);
        self.l.view((k, 0), (p - k, k)).norm()
    }

    /// `V L^T L V^T`, equal to the weighted Gram matrix `sum w_i x_i x_i^T` of the data.
    pub fn gram(&self) -> DMatrix<f64> {
        let lv = &self.l * self.v.transpose();
        lv.transpose() * lv
    }

    /// Forgets all rows (back to `L = 0`, `V = I`, `r = 0`).
    pub fn reset(&mut self) {
        let p = self.dim();
        self.l.fill(0.0);
        self.v = DMatrix::identity(p, p);
        self.rank = 0;
        self.rows = 0;
        self.effective_rows = 0.0;
    }
}
