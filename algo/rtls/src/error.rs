//! The library's error type.

/// Errors of the RTLS, ULV, Kalman and RLS estimators.
///
/// Every fallible call validates its input before touching the state, so an `Err` always
/// leaves the estimator exactly as it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RtlsError {
    /// A row or vector has the wrong number of entries.
    #[error("input has {got} entries, expected {expected}")]
    WrongLength {
        /// Entries the estimator needs.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A matrix has the wrong shape.
    #[error("matrix `{name}` is {rows}x{cols}, expected {expected_rows}x{expected_cols}")]
    WrongShape {
        /// Which argument.
        name: &'static str,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
        /// Rows expected.
        expected_rows: usize,
        /// Columns expected.
        expected_cols: usize,
    },
    /// An input value is NaN or infinite.
    #[error("input value at index {index} is not finite ({value})")]
    NonFinite {
        /// Position of the value (row-major for matrices).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A configuration or constructor parameter is out of range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Name of the parameter, as spelled in the config struct.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// No row has been added yet.
    #[error("no data has been added yet")]
    NoData,
    /// `|gamma|` stayed below the gap tolerance even with the whole basis as noise subspace.
    #[error(
        "no bounded TLS solution: |gamma| = {gamma:e} is below the gap tolerance at every rank"
    )]
    NoSolution {
        /// The largest `|gamma|` found.
        gamma: f64,
    },
    /// Too few (effective) rows to estimate the noise level, and no prior noise level is set.
    #[error(
        "not enough data to estimate the noise: {effective_rows:.2} effective rows for {unknowns} unknowns"
    )]
    NotEnoughData {
        /// Forgetting-weighted row count.
        effective_rows: f64,
        /// Number of unknowns.
        unknowns: usize,
    },
    /// A matrix that must be positive definite is not (e.g. an initial covariance).
    #[error("matrix `{name}` is not symmetric positive (semi)definite")]
    NotPositiveDefinite {
        /// Which argument.
        name: &'static str,
    },
}

/// Checks that `values` has `expected` entries, all finite.
pub(crate) fn check_finite_len(values: &[f64], expected: usize) -> Result<(), RtlsError> {
    if values.len() != expected {
        return Err(RtlsError::WrongLength {
            expected,
            got: values.len(),
        });
    }
    check_finite(values)
}

/// Checks that every entry is finite.
pub(crate) fn check_finite(values: &[f64]) -> Result<(), RtlsError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(RtlsError::NonFinite {
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// Checks a matrix's shape and that every entry is finite.
pub(crate) fn check_matrix(
    name: &'static str,
    m: &nalgebra::DMatrix<f64>,
    expected_rows: usize,
    expected_cols: usize,
) -> Result<(), RtlsError> {
    if m.nrows() != expected_rows || m.ncols() != expected_cols {
        return Err(RtlsError::WrongShape {
            name,
            rows: m.nrows(),
            cols: m.ncols(),
            expected_rows,
            expected_cols,
        });
    }
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            let value = m[(i, j)];
            if !value.is_finite() {
                return Err(RtlsError::NonFinite {
                    index: i * m.ncols() + j,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// Error for a parameter that is out of range.
pub(crate) fn invalid(name: &'static str, reason: impl Into<String>) -> RtlsError {
    RtlsError::InvalidParameter {
        name,
        reason: reason.into(),
    }
}
