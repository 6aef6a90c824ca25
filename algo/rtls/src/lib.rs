//! Recursive total least squares (ULV updating) beside a Kalman filter and RLS (ROS-free).
//!
//! Implements Boley, Steinmetz and Sutherland, "Recursive Total Least Squares: An
//! Alternative to Using the Discrete Kalman Filter in Robot Navigation", on top of
//! Stewart's rank-revealing ULV updating ("Updating a rank-revealing ULV decomposition",
//! SIAM J. Matrix Anal. Appl. 14(2), 1993):
//!
//! - [`Ulv`]: the decomposition `[L, V, r]` with O(p^2) row updates and forgetting;
//! - [`Rtls`]: the recursive TLS solver for `a^T x = b` with noise in `a` and `b`, and a
//!   first-order covariance ([`Rtls::estimate`]);
//! - [`batch_tls`] / [`batch_tls_with`]: the SVD oracle, [`batch_least_squares`];
//! - [`KalmanFilter`] and [`Rls`] on the same measurement equations;
//! - [`experiments`]: the paper's three experiments, used by the `rtls_bench` binary.
//!
//! All randomness is passed in (seeded `rand_chacha::ChaCha8Rng`); nothing reads a clock.

#![warn(missing_docs)]

mod batch;
mod error;
pub mod experiments;
mod givens;
mod jacobi;
mod kalman;
mod rls;
mod rtls;
mod ulv;

pub use batch::{batch_least_squares, batch_tls, batch_tls_with, sorted_svd};
pub use error::RtlsError;
pub use kalman::{KalmanConfig, KalmanFilter};
pub use rls::Rls;
pub use rtls::{Rtls, RtlsConfig, TlsEstimate, TlsSolution, DEFAULT_GAP_TOLERANCE, REVEAL_SWEEPS};
pub use ulv::{Ulv, UlvConfig};
