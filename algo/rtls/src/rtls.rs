//! Recursive total least squares on top of the ULV decomposition (Boley, Steinmetz and
//! Sutherland).
//!
//! Rows `[a^T, b]` of the system `a^T x = b` (both sides noisy) are folded into a ULV
//! decomposition of `[A | b]`. The solution comes from the approximate noise subspace, the
//! columns `k..p` of `V` with `k = min(r, p - 1)`: with `V22` the last row of those columns
//! and `V12` the first `p - 1` rows, plane rotations `Q` give `V22 Q = (0, ..., 0, gamma)`,
//! `v` is the last column of `V12 Q` and `x = -v / gamma` (the minimum-norm TLS solution
//! when the noise subspace has several dimensions). While `|gamma|` is below the gap
//! tolerance, `k` is lowered (one more column joins the noise subspace) for a bounded
//! approximate solution.
//!
//! Uncertainty (see [`Rtls::estimate`]): the first-order errors-in-variables covariance
//! `Cov(x) = s2 (1 + ||x||^2) (A^T A - sigma2 I)^{-1}` (Van Huffel and Vandewalle, ch. 8;
//! Gleser), with `sigma2` the mean squared singular value of the noise block `[E F]`
//! (`sigma_p^2` for a one-dimensional noise subspace), `s2 = max(sigma2 / (n_eff - (p - 1)),
//! prior_noise_std^2)` the per-entry noise variance and `A^T A` read from `V L^T L V^T`. It
//! grows when data are scarce (small `A^T A`, few degrees of freedom) and when the geometry
//! is degenerate (`A^T A - sigma2 I` near singular: its eigenvalues are floored at
//! `1e-12 * max eigenvalue`, so the variance along a degenerate direction becomes huge).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{invalid, RtlsError};
use crate::givens::Rot;
use crate::ulv::{Ulv, UlvConfig};

/// Refinement sweeps applied at a lowered TLS boundary (see [`Rtls::solution`]): that
/// boundary starts unrefined, and each sweep shrinks its `E` by about
/// `(sigma_k / sigma_{k-1})^2`, so four bring well separated cases to round-off.
pub const REVEAL_SWEEPS: usize = 4;

/// Default gap tolerance on `|gamma|`: solutions up to norm ~1e6 are accepted.
pub const DEFAULT_GAP_TOLERANCE: f64 = 1e-6;

/// Parameters of the RTLS solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RtlsConfig {
    /// Zero (rank) tolerance of the ULV decomposition, in the units of the singular values of
    /// `[A | b]`. Default `0.0`, as in the paper: the noise subspace is the last column of `V`
    /// unless the gap tolerance lowers the rank.
    pub zero_tolerance: f64,
    /// Gap tolerance on `|gamma| = ||V22||` (dimensionless, in `[0, 1]`); `||x|| <~ 1 / gap`.
    /// Default `1e-6` ([`DEFAULT_GAP_TOLERANCE`]): the paper's value is lost in the
    /// transcription; this one only rejects solutions of norm above ~1e6.
    pub gap_tolerance: f64,
    /// Forgetting factor `beta` in `(0, 1]` (row weights `beta^age`). Default `1.0`.
    pub forgetting: f64,
    /// ULV refinement sweeps per update. Default `1` (see [`UlvConfig::refine_sweeps`]).
    pub refine_sweeps: usize,
    /// Inverse-iteration steps of the condition estimator. Default `2`.
    pub inverse_iterations: usize,
    /// Lower bound on the per-entry noise standard deviation used by [`Rtls::estimate`], in
    /// the units of the data. Default `0.0` (no prior: the noise is estimated from the fit,
    /// and an estimate with no degrees of freedom left is an error).
    pub prior_noise_std: f64,
}

impl Default for RtlsConfig {
    fn default() -> Self {
        let ulv = UlvConfig::default();
        Self {
            zero_tolerance: ulv.tolerance,
            gap_tolerance: DEFAULT_GAP_TOLERANCE,
            forgetting: ulv.forgetting,
            refine_sweeps: ulv.refine_sweeps,
            inverse_iterations: ulv.inverse_iterations,
            prior_noise_std: 0.0,
        }
    }
}

impl RtlsConfig {
    /// The ULV part of the configuration.
    pub fn ulv(&self) -> UlvConfig {
        UlvConfig {
            tolerance: self.zero_tolerance,
            forgetting: self.forgetting,
            refine_sweeps: self.refine_sweeps,
            inverse_iterations: self.inverse_iterations,
        }
    }

    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<(), RtlsError> {
        if !(self.zero_tolerance.is_finite() && self.zero_tolerance >= 0.0) {
            return Err(invalid(
                "zero_tolerance",
                format!("must be finite and >= 0, got {}", self.zero_tolerance),
            ));
        }
        if !(self.gap_tolerance >= 0.0 && self.gap_tolerance < 1.0) {
            return Err(invalid(
                "gap_tolerance",
                format!("must be in [0, 1), got {}", self.gap_tolerance),
            ));
        }
        if !(self.prior_noise_std.is_finite() && self.prior_noise_std >= 0.0) {
            return Err(invalid(
                "prior_noise_std",
                format!("must be finite and >= 0, got {}", self.prior_noise_std),
            ));
        }
        self.ulv().validate()
    }
}

/// A TLS solution and how it was obtained.
#[derive(Debug, Clone, PartialEq)]
pub struct TlsSolution {
    /// The solution `x` (p - 1 unknowns).
    pub x: DVector<f64>,
    /// `gamma = ||V22||` for the noise subspace used.
    pub gamma: f64,
    /// Dimension of the noise subspace used (1 for the plain TLS solution).
    pub noise_dim: usize,
    /// How many times the rank was lowered because `|gamma|` was below the gap tolerance.
    pub rank_lowered: usize,
    /// RMS of the singular values in the noise subspace used (`sigma_p` when 1-dimensional).
    pub noise_sigma: f64,
}

/// A TLS solution with its covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct TlsEstimate {
    /// The solution.
    pub solution: TlsSolution,
    /// Covariance of `x` (p-1 x p-1), in the units of `x` squared.
    pub covariance: DMatrix<f64>,
    /// Per-entry noise standard deviation used (`sqrt(s2)`), in the units of the data.
    pub noise_std: f64,
}

/// TLS solution from an orthogonal basis `v` whose columns `start..p` span the noise
/// subspace; lowers `start` while `|gamma| < gap_tol`. `sv2[j]` is the squared singular value
/// (energy) attached to column `j`, for [`TlsSolution::noise_sigma`].
pub(crate) fn tls_from_basis(
    v: &DMatrix<f64>,
    mut start: usize,
    gap_tol: f64,
    sv2: &[f64],
) -> Result<TlsSolution, RtlsError> {
    let p = v.nrows();
    let mut best = 0.0_f64;
    let mut lowered = 0;
    loop {
        let m = p - start;
        // N = [V12; V22] restricted to the noise columns; rotate V22 into its last entry.
        let mut n = v.columns(start, m).into_owned();
        for j in 0..m - 1 {
            let (rot, rho) = Rot::zeroing(n[(p - 1, j + 1)], n[(p - 1, j)]);
            for i in 0..p - 1 {
                let (a, b) = rot.apply(n[(i, j + 1)], n[(i, j)]);
                n[(i, j + 1)] = a;
                n[(i, j)] = b;
            }
            n[(p - 1, j + 1)] = rho;
            n[(p - 1, j)] = 0.0;
        }
        let gamma = n[(p - 1, m - 1)];
        best = best.max(gamma.abs());
        if gamma.abs() >= gap_tol && gamma != 0.0 {
            let x = DVector::from_fn(p - 1, |i, _| -n[(i, m - 1)] / gamma);
            let energy: f64 = sv2[start..].iter().sum();
            return Ok(TlsSolution {
                x,
                gamma: gamma.abs(),
                noise_dim: m,
                rank_lowered: lowered,
                noise_sigma: (energy / m as f64).sqrt(),
            });
        }
        if start == 0 {
            return Err(RtlsError::NoSolution { gamma: best });
        }
        start -= 1;
        lowered += 1;
    }
}

/// First-order TLS covariance `s2 (1 + ||x||^2) (H - sigma2 I)^{-1}` (see the module docs).
pub(crate) fn tls_covariance(
    gram: &DMatrix<f64>,
    solution: &TlsSolution,
    effective_rows: f64,
    prior_noise_std: f64,
) -> Result<TlsEstimate, RtlsError> {
    let p = gram.nrows();
    let unknowns = p - 1;
    let sigma2 = solution.noise_sigma.powi(2);
    let dof = effective_rows - unknowns as f64;
    let prior2 = prior_noise_std * prior_noise_std;
    let s2 = if dof > 0.5 {
        (sigma2 / dof).max(prior2)
    } else if prior_noise_std > 0.0 {
        prior2
    } else {
        return Err(RtlsError::NotEnoughData {
            effective_rows,
            unknowns,
        });
    };
    let mut h = gram.view((0, 0), (unknowns, unknowns)).into_owned();
    h = (&h + h.transpose()) * 0.5;
    for i in 0..unknowns {
        h[(i, i)] -= sigma2;
    }
    let eig = h.symmetric_eigen();
    let lmax = eig.eigenvalues.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
    let floor = (lmax * 1e-12).max(f64::MIN_POSITIVE);
    let inv = DVector::from_fn(unknowns, |i, _| 1.0 / eig.eigenvalues[i].max(floor));
    let q = &eig.eigenvectors;
    let hinv = q * DMatrix::from_diagonal(&inv) * q.transpose();
    let scale = s2 * (1.0 + solution.x.norm_squared());
    Ok(TlsEstimate {
        solution: solution.clone(),
        covariance: hinv * scale,
        noise_std: s2.sqrt(),
    })
}

/// Recursive TLS solver for `a^T x = b` with noise in both `a` and `b`.
#[derive(Debug, Clone)]
pub struct Rtls {
    ulv: Ulv,
    config: RtlsConfig,
    row: Vec<f64>,
}

impl Rtls {
    /// A solver for `unknowns` unknowns (rows have `unknowns + 1` entries).
    pub fn new(unknowns: usize, config: RtlsConfig) -> Result<Self, RtlsError> {
        config.validate()?;
        if unknowns == 0 {
            return Err(invalid("unknowns", "need at least one unknown"));
        }
        Ok(Self {
            ulv: Ulv::new(unknowns + 1, config.ulv())?,
            config,
            row: vec![0.0; unknowns + 1],
        })
    }

    /// Starts from a batch `[A | b]` (n x (unknowns + 1)), see [`Ulv::from_rows`].
    pub fn from_rows(data: &DMatrix<f64>, config: RtlsConfig) -> Result<Self, RtlsError> {
        config.validate()?;
        if data.ncols() < 2 {
            return Err(invalid("data", "need at least one unknown column plus b"));
        }
        Ok(Self {
            ulv: Ulv::from_rows(data, config.ulv())?,
            config,
            row: vec![0.0; data.ncols()],
        })
    }

    /// Number of unknowns.
    pub fn unknowns(&self) -> usize {
        self.ulv.dim() - 1
    }

    /// Adds the equation `a^T x = b`. Wrong length or a non-finite value is an error and
    /// leaves the state unchanged.
    pub fn push(&mut self, a: &[f64], b: f64) -> Result<(), RtlsError> {
        let n = self.unknowns();
        if a.len() != n {
            return Err(RtlsError::WrongLength {
                expected: n,
                got: a.len(),
            });
        }
        self.row[..n].copy_from_slice(a);
        self.row[n] = b;
        self.ulv.update(&self.row)
    }

    /// Adds the row `[a^T, b]` (length unknowns + 1).
    pub fn push_row(&mut self, row: &[f64]) -> Result<(), RtlsError> {
        self.ulv.update(row)
    }

    /// The current approximate TLS solution. When `|gamma|` is below the gap tolerance, the
    /// rank is lowered on a copy of the decomposition whose new boundary is first made rank
    /// revealing ([`Ulv::reveal_boundary`], [`REVEAL_SWEEPS`] sweeps), so that the larger
    /// noise subspace is as accurate as the maintained one.
    pub fn solution(&self) -> Result<TlsSolution, RtlsError> {
        if self.ulv.rows() == 0 {
            return Err(RtlsError::NoData);
        }
        let p = self.ulv.dim();
        let mut start = self.ulv.rank().min(p - 1);
        let mut lowered_copy: Option<Ulv> = None;
        let mut best = 0.0_f64;
        let mut lowered = 0;
        loop {
            let ulv = lowered_copy.as_ref().unwrap_or(&self.ulv);
            let l = ulv.l();
            let sv2: Vec<f64> = (0..p)
                .map(|i| (0..=i).map(|j| l[(i, j)].powi(2)).sum())
                .collect();
            // Gap tolerance 0 inside: accept any non-zero gamma here, test it below.
            match tls_from_basis(ulv.v(), start, 0.0, &sv2) {
                Ok(mut sol) if sol.gamma >= self.config.gap_tolerance && sol.rank_lowered == 0 => {
                    sol.rank_lowered = lowered;
                    return Ok(sol);
                }
                Ok(sol) => best = best.max(sol.gamma),
                Err(_) => {}
            }
            if start == 0 {
                return Err(RtlsError::NoSolution { gamma: best });
            }
            start -= 1;
            lowered += 1;
            let mut copy = lowered_copy.take().unwrap_or_else(|| self.ulv.clone());
            copy.reveal_boundary(start, REVEAL_SWEEPS);
            lowered_copy = Some(copy);
        }
    }

    /// The solution with its first-order covariance (module docs); O(p^3), on demand.
    pub fn estimate(&self) -> Result<TlsEstimate, RtlsError> {
        let solution = self.solution()?;
        tls_covariance(
            &self.ulv.gram(),
            &solution,
            self.ulv.effective_rows(),
            self.config.prior_noise_std,
        )
    }

    /// The underlying ULV decomposition.
    pub fn ulv(&self) -> &Ulv {
        &self.ulv
    }

    /// The configuration.
    pub fn config(&self) -> &RtlsConfig {
        &self.config
    }

    /// Forgets all equations.
    pub fn reset(&mut self) {
        self.ulv.reset();
    }
}
