//! Loop-closure candidates and their verification.
//!
//! Candidates for a new node `i` are earlier nodes `j` (at least `min_separation` nodes
//! back) whose predicted relative position could be within `search_radius` of node `i`
//! given the joint marginal covariance of the two: with `d` the predicted position of `i` in
//! `j`'s frame and `Sigma` its covariance (first-order from the joint marginal), the gate is
//! `d_s^T Sigma^-1 d_s < gate_chi2` where `d_s = d * max(0, 1 - search_radius / |d|)`.
//!
//! A candidate is verified by matching node `i`'s scan against a submap of `j`'s
//! neighbours (in `j`'s frame) from the predicted pose, without any prior, and accepted
//! only if all hold: inlier ratio >= `min_inlier_ratio`, inlier RMS <= `max_rms`,
//! translation well constrained (degeneracy >= `min_degeneracy`: corridors are refused),
//! and the match consistent with the prediction: `e^T (Sigma_pred + Sigma_match +
//! Sigma_floor)^-1 e <= max_consistency_chi2` (e = match minus prediction).

use nalgebra::{Matrix3, Point2, Vector3};

use crate::error::{check, positive, Result};
use crate::icp::{match_scan, IcpConfig, MatchResult, Reference};
use crate::se2::{relative_error, Se2};

/// Loop-closure settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopClosureConfig {
    /// Whether to search for closures; true.
    pub enabled: bool,
    /// Fewest nodes between the new node and a candidate; 20 (6 m at 0.3 m spacing).
    pub min_separation: usize,
    /// Positions closer than this may overlap (m); 2.0.
    pub search_radius: f64,
    /// Mahalanobis gate on the shrunk position difference (2 dof); 9.21 (99 %).
    pub gate_chi2: f64,
    /// Candidates verified per new node (nearest first); 3.
    pub max_candidates: usize,
    /// Neighbours on each side of the candidate in its submap; 2.
    pub submap_half_width: usize,
    /// Least inlier ratio; 0.75.
    pub min_inlier_ratio: f64,
    /// Largest inlier RMS residual (m); 0.02 (twice the laser noise).
    pub max_rms: f64,
    /// Least translation degeneracy (eigenvalue ratio); 0.05.
    pub min_degeneracy: f64,
    /// Consistency gate with the prediction (3 dof); 16.27 (99.9 %).
    pub max_consistency_chi2: f64,
    /// Standard deviations added to the prediction (m, rad) for unmodelled drift; (0.05, 0.02).
    pub consistency_floor: (f64, f64),
    /// ICP settings for verification (wider initial gate than odometry: 1.0 m).
    pub icp: IcpConfig,
}

impl Default for LoopClosureConfig {
    fn default() -> Self {
        LoopClosureConfig {
            enabled: true,
            min_separation: 20,
            search_radius: 2.0,
            gate_chi2: 9.21,
            max_candidates: 3,
            submap_half_width: 2,
            min_inlier_ratio: 0.75,
            max_rms: 0.02,
            min_degeneracy: 0.05,
            max_consistency_chi2: 16.27,
            consistency_floor: (0.05, 0.02),
            icp: IcpConfig {
                max_correspondence: 1.0,
                ..IcpConfig::default()
            },
        }
    }
}

impl LoopClosureConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        check(self.min_separation >= 1, "min_separation", || {
            "must be >= 1".into()
        })?;
        positive("search_radius", self.search_radius)?;
        positive("gate_chi2", self.gate_chi2)?;
        check(self.max_candidates >= 1, "max_candidates", || {
            "must be >= 1".into()
        })?;
        check(
            (0.0..=1.0).contains(&self.min_inlier_ratio),
            "min_inlier_ratio",
            || "must be in [0, 1]".into(),
        )?;
        positive("max_rms", self.max_rms)?;
        check(
            (0.0..=1.0).contains(&self.min_degeneracy),
            "min_degeneracy",
            || "must be in [0, 1]".into(),
        )?;
        positive("max_consistency_chi2", self.max_consistency_chi2)?;
        positive("consistency_floor.0", self.consistency_floor.0)?;
        positive("consistency_floor.1", self.consistency_floor.1)?;
        self.icp.validate()
    }
}

/// Why a candidate was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rejection {
    /// The scan matcher found too few correspondences.
    NoMatch,
    /// Too few inliers.
    InlierRatio(f64),
    /// Residuals too large (m).
    Rms(f64),
    /// Translation not constrained (a corridor).
    Degenerate(f64),
    /// The match disagrees with the prediction (chi2).
    Inconsistent(f64),
}

/// The outcome of verifying a candidate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Accepted: the match and its consistency chi2.
    Accepted(MatchResult, f64),
    /// Refused, with the match when there was one.
    Rejected(Rejection, Option<MatchResult>),
}

/// Verifies a closure: matches `scan` (the new node's points, its own frame) against
/// `reference` (the candidate's submap, candidate frame) from `predicted`
/// (`candidate_from_new`) with covariance `predicted_covariance`.
pub fn verify_closure(
    reference: &Reference,
    scan: &[Point2<f64>],
    predicted: &Se2,
    predicted_covariance: &Matrix3<f64>,
    config: &LoopClosureConfig,
) -> Result<Verdict> {
    config.validate()?;
    let m = match match_scan(reference, scan, predicted, None, &config.icp) {
        Ok(m) => m,
        Err(crate::SlamError::BadScan(_)) => {
            return Ok(Verdict::Rejected(Rejection::NoMatch, None))
        }
        Err(e) => return Err(e),
    };
    if m.inlier_ratio < config.min_inlier_ratio {
        return Ok(Verdict::Rejected(
            Rejection::InlierRatio(m.inlier_ratio),
            Some(m),
        ));
    }
    if m.rms > config.max_rms {
        return Ok(Verdict::Rejected(Rejection::Rms(m.rms), Some(m)));
    }
    if m.degeneracy < config.min_degeneracy {
        return Ok(Verdict::Rejected(
            Rejection::Degenerate(m.degeneracy),
            Some(m),
        ));
    }
    let (e, _, _) = relative_error(&Se2::identity(), predicted, &m.reference_from_scan);
    let (ft, fr) = config.consistency_floor;
    let floor = Matrix3::from_diagonal(&Vector3::new(ft * ft, ft * ft, fr * fr));
    let s = predicted_covariance + m.covariance + floor;
    let chi2 = s
        .cholesky()
        .map(|c| e.dot(&c.solve(&e)))
        .unwrap_or(f64::INFINITY);
    if chi2 > config.max_consistency_chi2 {
        return Ok(Verdict::Rejected(Rejection::Inconsistent(chi2), Some(m)));
    }
    Ok(Verdict::Accepted(m, chi2))
}

/// The predicted `j_from_i` and its covariance from the joint marginal of (j, i) (6x6,
/// j first), to first order.
pub fn predicted_relative(
    map_from_j: &Se2,
    map_from_i: &Se2,
    joint: &nalgebra::DMatrix<f64>,
) -> (Se2, Matrix3<f64>) {
    let z = map_from_j.inverse() * map_from_i;
    let (_, ja, jb) = relative_error(map_from_j, map_from_i, &z);
    let mut j = nalgebra::Matrix3x6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&ja);
    j.fixed_view_mut::<3, 3>(0, 3).copy_from(&jb);
    let s = nalgebra::Matrix6::from_fn(|r, c| joint[(r, c)]);
    (z, j * s * j.transpose())
}

/// The gate statistic of a candidate: the shrunk position difference's squared Mahalanobis
/// distance.
pub fn gate_statistic(predicted: &Se2, covariance: &Matrix3<f64>, search_radius: f64) -> f64 {
    let d = predicted.translation.vector;
    let n = d.norm();
    if n <= search_radius {
        return 0.0;
    }
    let ds = d * (1.0 - search_radius / n);
    let s =
        covariance.fixed_view::<2, 2>(0, 0).into_owned() + nalgebra::Matrix2::identity() * 1e-12;
    s.cholesky()
        .map(|c| ds.dot(&c.solve(&ds)))
        .unwrap_or(f64::INFINITY)
}
