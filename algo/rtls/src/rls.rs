//! Recursive least squares with a forgetting factor, on the same equations `a^T x = b`.
//!
//! Cost minimised after n rows: `sum_i beta^(2 (n - i)) (b_i - a_i^T x)^2`, i.e. the
//! forgetting factor `beta` has the ULV's meaning (accumulated rows scaled by `beta` per new
//! row), so the classical RLS factor is `lambda = beta^2`. Recursion:
//! `K = P a / (lambda + a^T P a)`, `x <- x + K (b - a^T x)`, `P <- (P - K a^T P) / lambda`.
//!
//! Started with [`Rls::new`], the filter has no prior: it accumulates the information
//! `H = sum w_i a_i a_i^T`, `g = sum w_i a_i b_i` until `H` is well conditioned, then
//! switches to the recursion with `P = H^{-1}`, `x = P g`, so it equals batch (weighted)
//! least squares exactly. [`Rls::with_prior`] starts the recursion from a prior instead.

use nalgebra::{DMatrix, DVector};

use crate::error::{check_finite, check_finite_len, check_matrix, invalid, RtlsError};

/// Reciprocal condition (min/max eigenvalue of `H`) needed to leave the accumulation phase.
const START_RCOND: f64 = 1e-10;

#[derive(Debug, Clone)]
enum Phase {
    Accumulating { h: DMatrix<f64>, g: DVector<f64> },
    Running { x: DVector<f64>, p: DMatrix<f64> },
}

/// Recursive least squares estimator.
#[derive(Debug, Clone)]
pub struct Rls {
    n: usize,
    lambda: f64,
    rows: u64,
    phase: Phase,
}

impl Rls {
    /// An estimator for `n` unknowns with forgetting factor `beta` in `(0, 1]`, no prior.
    pub fn new(n: usize, beta: f64) -> Result<Self, RtlsError> {
        check_beta(beta)?;
        if n == 0 {
            return Err(invalid("n", "need at least one unknown"));
        }
        Ok(Self {
            n,
            lambda: beta * beta,
            rows: 0,
            phase: Phase::Accumulating {
                h: DMatrix::zeros(n, n),
                g: DVector::zeros(n),
            },
        })
    }

    /// An estimator starting the recursion at `x0` with covariance-like `p0` (symmetric
    /// positive definite; large `p0` = weak prior).
    pub fn with_prior(x0: DVector<f64>, p0: DMatrix<f64>, beta: f64) -> Result<Self, RtlsError> {
        check_beta(beta)?;
        let n = x0.len();
        if n == 0 {
            return Err(invalid("x0", "need at least one unknown"));
        }
        check_finite(x0.as_slice())?;
        check_matrix("p0", &p0, n, n)?;
        if p0.clone().cholesky().is_none() {
            return Err(RtlsError::NotPositiveDefinite { name: "p0" });
        }
        Ok(Self {
            n,
            lambda: beta * beta,
            rows: 0,
            phase: Phase::Running { x: x0, p: p0 },
        })
    }

    /// Adds the equation `a^T x = b`. A wrong length or a non-finite value is an error and
    /// leaves the state unchanged.
    pub fn update(&mut self, a: &[f64], b: f64) -> Result<(), RtlsError> {
        check_finite_len(a, self.n)?;
        check_finite(&[b])?;
        let a = DVector::from_column_slice(a);
        self.rows += 1;
        let lambda = self.lambda;
        match &mut self.phase {
            Phase::Accumulating { h, g } => {
                *h *= lambda;
                *g *= lambda;
                *h += &a * a.transpose();
                *g += &a * b;
                if self.rows >= self.n as u64 {
                    let eig = h.clone().symmetric_eigen();
                    let (lo, hi) = (eig.eigenvalues.min(), eig.eigenvalues.max());
                    if hi > 0.0 && lo > START_RCOND * hi {
                        if let Some(chol) = h.clone().cholesky() {
                            let p = chol.inverse();
                            let x = &p * &*g;
                            self.phase = Phase::Running { x, p };
                        }
                    }
                }
            }
            Phase::Running { x, p } => {
                let pa = &*p * &a;
                let k = &pa / (lambda + a.dot(&pa));
                let e = b - a.dot(x);
                *x += &k * e;
                let new_p = (&*p - &k * pa.transpose()) / lambda;
                *p = (&new_p + new_p.transpose()) * 0.5;
            }
        }
        Ok(())
    }

    /// The estimate, once the equations determine it (`None` while accumulating).
    pub fn solution(&self) -> Option<&DVector<f64>> {
        match &self.phase {
            Phase::Running { x, .. } => Some(x),
            Phase::Accumulating { .. } => None,
        }
    }

    /// `P` (the inverse weighted information matrix; times the noise variance it is the
    /// covariance), once running.
    pub fn covariance(&self) -> Option<&DMatrix<f64>> {
        match &self.phase {
            Phase::Running { p, .. } => Some(p),
            Phase::Accumulating { .. } => None,
        }
    }

    /// Rows added so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }
}

fn check_beta(beta: f64) -> Result<(), RtlsError> {
    if !(beta > 0.0 && beta <= 1.0) {
        return Err(invalid("beta", format!("must be in (0, 1], got {beta}")));
    }
    Ok(())
}
