//! Predicting the pose covariance along an action plan (the paper's Sec. IV-B-1).
//!
//! A small pose graph: node 0 at the current estimate with a prior of the current marginal
//! covariance; plan nodes every `node_step` metres along the path (heading along the path),
//! chained by odometry edges whose information is the odometry noise model's for that
//! motion; and **potential loop closures**: each existing SLAM node that is structure-rich
//! (at least `min_structure_cells` occupied cells within `structure_radius`), not among the
//! `exclude_recent` newest nodes (those the SLAM would not try to close against), and within
//! `closure_radius` of a plan node, is added with a prior at its pose and marginal covariance,
//! joined to its nearest plan node by an edge with covariance
//! `diag(closure_stddev.0^2, closure_stddev.0^2, closure_stddev.1^2)` (5 cm / 0.02 rad: the
//! SLAM's loop-closure floor). At most `max_closures` such edges, to the most structured
//! nodes. The plan is its own linearisation point, so the marginals are read without
//! optimising (multibot-slam's `PoseGraph`).

use multibot_slam::se2::pose;
use multibot_slam::{EdgeKind, NodeId, OdometryNoiseModel, PoseGraph, Se2};
use nalgebra::{DMatrix, Matrix3, Vector3};

use crate::error::{check, positive, ExploreError, Result};

/// Settings of the covariance prediction.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PredictionConfig {
    /// Spacing of plan nodes along the path (m); 0.5 (a few SLAM nodes' worth: the SLAM
    /// adds one every 0.3 m, and the odometry variance is linear in distance anyway).
    pub node_step: f64,
    /// Odometry noise (5 cm per metre, 1 degree per 45 degrees: the spec's); not read from
    /// parameter files (multibot-slam's type has no serde), set it in code.
    #[serde(skip)]
    pub noise: OdometryNoiseModel,
    /// Distance from a plan node within which an old node may close a loop (m); 1.5 (the
    /// SLAM's candidate gate works at ~2 m overlap).
    pub closure_radius: f64,
    /// Radius over which a node's structure is counted (m); 3.0.
    pub structure_radius: f64,
    /// Occupied cells needed within `structure_radius` for a node to count as a closure
    /// candidate; 60 (3 m of wall at 5 cm cells).
    pub min_structure_cells: usize,
    /// Newest SLAM nodes skipped (the SLAM closes only against nodes >= 20 back); 20.
    pub exclude_recent: usize,
    /// Most closure edges per plan; 5.
    pub max_closures: usize,
    /// Closure standard deviations (m, rad); (0.05, 0.02).
    pub closure_stddev: (f64, f64),
}

impl Default for PredictionConfig {
    fn default() -> Self {
        PredictionConfig {
            node_step: 0.5,
            noise: OdometryNoiseModel::default(),
            closure_radius: 1.5,
            structure_radius: 3.0,
            min_structure_cells: 60,
            exclude_recent: 20,
            max_closures: 5,
            closure_stddev: (0.05, 0.02),
        }
    }
}

impl PredictionConfig {
    /// Rejects non-positive distances and deviations, naming the field.
    pub fn validate(&self) -> Result<()> {
        positive("node_step", self.node_step)?;
        positive("closure_radius", self.closure_radius)?;
        positive("structure_radius", self.structure_radius)?;
        positive("closure_stddev.0", self.closure_stddev.0)?;
        positive("closure_stddev.1", self.closure_stddev.1)?;
        self.noise
            .validate()
            .map_err(|e| ExploreError::BadParameter {
                name: "noise".into(),
                reason: e.to_string(),
            })
    }
}

/// An existing SLAM node offered to the prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlamNode {
    /// Its optimised pose (`map_from_node`).
    pub pose: Se2,
    /// Its marginal covariance (x, y, theta).
    pub covariance: Matrix3<f64>,
    /// Occupied cells within the structure radius (see [`PredictionConfig`]).
    pub structure: usize,
}

/// The prediction of one plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Plan node poses (node 0 = the current pose).
    pub poses: Vec<Se2>,
    /// Marginal covariance of each plan node.
    pub marginals: Vec<Matrix3<f64>>,
    /// Joint covariance of all plan nodes (3N x 3N, node order).
    pub joint: DMatrix<f64>,
    /// Number of potential loop-closure edges added.
    pub closures: usize,
}

/// Poses every `step` metres along `path` (m), heading along the path; the first is
/// `start` itself, the last the path's end.
pub fn interpolate(start: &Se2, path: &[(f64, f64)], step: f64) -> Vec<Se2> {
    let mut out = vec![*start];
    let mut pts: Vec<(f64, f64)> = vec![(start.translation.x, start.translation.y)];
    pts.extend_from_slice(path);
    let mut heading = start.rotation.angle();
    let mut carried = 0.0;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        if len < 1e-9 {
            continue;
        }
        heading = (b.1 - a.1).atan2(b.0 - a.0);
        let mut s = step - carried;
        while s <= len {
            let f = s / len;
            out.push(pose(a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1), heading));
            s += step;
        }
        carried = len - (s - step);
    }
    if let Some(&(x, y)) = pts.last() {
        let last = out.last().copied().unwrap_or(*start);
        if (last.translation.x - x).hypot(last.translation.y - y) > 1e-6 {
            out.push(pose(x, y, heading));
        }
    }
    out
}

/// Predicts the covariance along `path` from the current `start` with `covariance`.
pub fn predict(
    start: &Se2,
    covariance: &Matrix3<f64>,
    path: &[(f64, f64)],
    slam_nodes: &[SlamNode],
    config: &PredictionConfig,
) -> Result<Prediction> {
    check(
        path.iter().all(|p| p.0.is_finite() && p.1.is_finite()),
        "path",
        || "must be finite".into(),
    )?;
    check(
        covariance.iter().all(|v| v.is_finite()),
        "covariance",
        || "must be finite".into(),
    )?;
    let info = covariance
        .try_inverse()
        .filter(|_| covariance.cholesky().is_some())
        .ok_or(ExploreError::BadCovariance { what: "robot pose" })?;
    let poses = interpolate(start, path, config.node_step);
    let mut g = PoseGraph::new();
    let mut ids: Vec<NodeId> = Vec::with_capacity(poses.len());
    for (k, p) in poses.iter().enumerate() {
        let id = g.add_node(*p)?;
        if k == 0 {
            g.add_prior(id, *p, sym(&info))?;
        } else {
            let delta = poses[k - 1].inverse() * p;
            g.add_edge(
                ids[k - 1],
                id,
                delta,
                config.noise.information(&delta),
                EdgeKind::Odometry,
            )?;
        }
        ids.push(id);
    }
    // Potential closures: (structure, old node index, nearest plan node).
    let usable = slam_nodes.len().saturating_sub(config.exclude_recent);
    let mut offers = vec![];
    for (j, n) in slam_nodes[..usable].iter().enumerate() {
        if n.structure < config.min_structure_cells || n.covariance.cholesky().is_none() {
            continue;
        }
        let near = poses
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, p)| (k, (p.translation.vector - n.pose.translation.vector).norm()))
            .filter(|&(_, d)| d <= config.closure_radius)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((k, _)) = near {
            offers.push((n.structure, j, k));
        }
    }
    offers.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    offers.truncate(config.max_closures);
    let closure_info = Matrix3::from_diagonal(&Vector3::new(
        config.closure_stddev.0.powi(-2),
        config.closure_stddev.0.powi(-2),
        config.closure_stddev.1.powi(-2),
    ));
    for &(_, j, k) in &offers {
        let n = &slam_nodes[j];
        let Some(node_info) = n.covariance.try_inverse() else {
            continue;
        };
        let id = g.add_node(n.pose)?;
        g.add_prior(id, n.pose, sym(&node_info))?;
        let z = poses[k].inverse() * n.pose;
        g.add_edge(ids[k], id, z, closure_info, EdgeKind::Odometry)?;
    }
    let joint = g.joint_marginal(&ids)?;
    let marginals = (0..ids.len())
        .map(|k| joint.fixed_view::<3, 3>(3 * k, 3 * k).into_owned())
        .collect();
    Ok(Prediction {
        poses,
        marginals,
        joint,
        closures: offers.len(),
    })
}

/// Symmetrises a matrix (inverses of symmetric matrices are symmetric only up to rounding).
fn sym(m: &Matrix3<f64>) -> Matrix3<f64> {
    (m + m.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::entropy::Optimality;

    fn cov0() -> Matrix3<f64> {
        Matrix3::from_diagonal(&Vector3::new(1e-3, 1e-3, 1e-4))
    }

    #[test]
    fn interpolation_spacing() {
        let p = interpolate(&pose(0.0, 0.0, 0.0), &[(1.0, 0.0), (1.0, 1.2)], 0.5);
        let xy: Vec<(f64, f64)> = p
            .iter()
            .map(|q| (q.translation.x, q.translation.y))
            .collect();
        let want = [
            (0.0, 0.0),
            (0.5, 0.0),
            (1.0, 0.0),
            (1.0, 0.5),
            (1.0, 1.0),
            (1.0, 1.2),
        ];
        assert_eq!(xy.len(), want.len());
        for (a, b) in xy.iter().zip(want) {
            assert!(
                (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9,
                "{a:?} {b:?}"
            );
        }
        assert!((p[4].rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    }

    #[test]
    fn covariance_grows_with_path_length() {
        let cfg = PredictionConfig::default();
        let start = pose(0.0, 0.0, 0.0);
        let mut last = [0.0; 5];
        for len in [1.0, 2.0, 4.0, 8.0] {
            let pred = predict(&start, &cov0(), &[(len, 0.0)], &[], &cfg).unwrap();
            let end = pred.marginals.last().unwrap();
            // Straight line: x variance = start + 0.05^2 * len, plus the model's 1e-6 floor
            // per edge (2 edges per metre).
            let want = 1e-3 + 0.0025 * len + 2e-6 * len;
            assert!(
                (end[(0, 0)] - want).abs() < 1e-9,
                "{} vs {want}",
                end[(0, 0)]
            );
            // A- and E-opt of the joint and every criterion of the end marginal grow. (D-opt
            // of a chain's joint is the geometric mean of the start and per-step
            // covariances' determinants, so it does not grow with length: see README.)
            let end3 = DMatrix::from_column_slice(3, 3, end.as_slice());
            let s = [
                Optimality::A.sigma(&pred.joint).unwrap(),
                Optimality::E.sigma(&pred.joint).unwrap(),
                Optimality::A.sigma(&end3).unwrap(),
                Optimality::D.sigma(&end3).unwrap(),
                Optimality::E.sigma(&end3).unwrap(),
            ];
            for (k, (a, b)) in s.iter().zip(last.iter()).enumerate() {
                assert!(a > b, "len {len} criterion {k}: {a} <= {b}");
            }
            last = s;
        }
    }

    #[test]
    fn loop_closure_shrinks_covariance() {
        let cfg = PredictionConfig::default();
        let start = pose(0.0, 0.0, 0.0);
        let path = [(8.0, 0.0)];
        let open = predict(&start, &cov0(), &path, &[], &cfg).unwrap();
        let old = SlamNode {
            pose: pose(7.5, 0.3, 0.0),
            covariance: Matrix3::from_diagonal(&Vector3::new(1e-3, 1e-3, 1e-4)),
            structure: 500,
        };
        // 20 recent nodes are excluded: pad with recent ones far away.
        let mut nodes = vec![old];
        nodes.extend(std::iter::repeat_n(
            SlamNode {
                pose: pose(100.0, 100.0, 0.0),
                ..old
            },
            cfg.exclude_recent,
        ));
        let closed = predict(&start, &cov0(), &path, &nodes, &cfg).unwrap();
        assert_eq!(closed.closures, 1);
        let (a, b) = (
            open.marginals.last().unwrap(),
            closed.marginals.last().unwrap(),
        );
        assert!(
            b[(0, 0)] < 0.5 * a[(0, 0)],
            "{} vs {}",
            b[(0, 0)],
            a[(0, 0)]
        );
        for o in [Optimality::A, Optimality::D, Optimality::E] {
            assert!(o.sigma(&closed.joint).unwrap() < o.sigma(&open.joint).unwrap());
        }
        // A structure-poor node gives no closure.
        nodes[0].structure = 0;
        let poor = predict(&start, &cov0(), &path, &nodes, &cfg).unwrap();
        assert_eq!(poor.closures, 0);
        // Bad covariance is an error, not a panic.
        assert!(predict(&start, &Matrix3::zeros(), &path, &[], &cfg).is_err());
        let nan = Matrix3::from_element(f64::NAN);
        assert!(predict(&start, &nan, &path, &[], &cfg).is_err());
    }
}
