//! A 2D pose graph: SE(2) nodes, relative-pose edges (odometry, loop closures) and unary
//! priors, each with an information matrix. Solved by [`PoseGraph::optimize`]
//! (see `optimize.rs`); marginal covariances by [`PoseGraph::marginals`].
//!
//! The same type serves the SLAM back end and the exploration planner's covariance
//! prediction: start a small graph with [`PoseGraph::add_prior`] (current estimate and its
//! marginal covariance), chain plan nodes with [`PoseGraph::add_edge`] (odometry noise from
//! [`OdometryNoiseModel::information`]), add constraints to nearby structure-rich nodes, and
//! read [`PoseGraph::marginal`] / [`PoseGraph::joint_marginal`] without optimising (the plan
//! is its own linearisation point).

use nalgebra::{DMatrix, Matrix3};

use crate::error::{positive, Result, SlamError};
use crate::se2::{is_finite, is_positive_definite, to_vector, Se2};
use crate::sparse::{Factor, Pattern};

/// Index of a node in its graph (nodes are numbered 0, 1, ... in insertion order).
pub type NodeId = usize;

/// What an edge came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeKind {
    /// Between consecutive nodes (wheel and/or laser odometry).
    Odometry,
    /// A verified loop closure (robust kernel applies).
    LoopClosure,
}

/// A relative-pose constraint: `measurement` is `from_from_to` (the pose of node `to` in
/// node `from`'s frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    /// First node.
    pub from: NodeId,
    /// Second node.
    pub to: NodeId,
    /// Measured `from_from_to`.
    pub measurement: Se2,
    /// Information (inverse covariance) of the (x, y, theta) error, symmetric positive definite.
    pub information: Matrix3<f64>,
    /// Origin of the edge.
    pub kind: EdgeKind,
    /// Whether the robust kernel applies to it (by default: loop closures).
    pub robust: bool,
}

/// A unary constraint: node `node` is at `mean` (`map_from_node`) with `information`.
#[derive(Debug, Clone, PartialEq)]
pub struct Prior {
    /// The node.
    pub node: NodeId,
    /// Prior mean.
    pub mean: Se2,
    /// Information of the (x, y, theta) error, symmetric positive definite.
    pub information: Matrix3<f64>,
}

/// Index of a landmark (a 2D point) in its graph, numbered 0, 1, ... apart from the nodes.
pub type PointId = usize;

/// A landmark observation (g2o's `EDGE_SE2_XY`): `measurement` is the point's position in
/// node `pose`'s frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PointEdge {
    /// The observing node.
    pub pose: NodeId,
    /// The landmark.
    pub point: PointId,
    /// The point in the node's frame (m).
    pub measurement: nalgebra::Vector2<f64>,
    /// Information (inverse covariance) of the (x, y) error, symmetric positive definite.
    pub information: nalgebra::Matrix2<f64>,
}

/// Wheel-odometry noise (the simulator's model: variances grow linearly with the distance
/// travelled and the angle turned).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryNoiseModel {
    /// x and y standard deviation after 1 m of travel (m); 0.05 (the spec's 5 cm per metre).
    pub translation_stddev_per_m: f64,
    /// Heading standard deviation after 45 degrees of turning (rad); 1 degree (the spec's).
    pub rotation_stddev_per_45deg: f64,
    /// Variance floors (m^2, rad^2) so that a zero motion still has a finite information;
    /// (1e-6, 1e-6): 1 mm and 0.06 degrees.
    pub min_variance: (f64, f64),
}

impl Default for OdometryNoiseModel {
    fn default() -> Self {
        OdometryNoiseModel {
            translation_stddev_per_m: 0.05,
            rotation_stddev_per_45deg: 1f64.to_radians(),
            min_variance: (1e-6, 1e-6),
        }
    }
}

impl OdometryNoiseModel {
    /// Rejects non-positive values, naming the field.
    pub fn validate(&self) -> Result<()> {
        positive("translation_stddev_per_m", self.translation_stddev_per_m)?;
        positive("rotation_stddev_per_45deg", self.rotation_stddev_per_45deg)?;
        positive("min_variance.0", self.min_variance.0)?;
        positive("min_variance.1", self.min_variance.1)?;
        Ok(())
    }

    /// Covariance of the (x, y, theta) error of a body-frame motion `delta`
    /// (`before_from_after`), diagonal.
    pub fn covariance(&self, delta: &Se2) -> Matrix3<f64> {
        let d = delta.translation.vector.norm();
        let th = delta.rotation.angle().abs();
        let vt = self.translation_stddev_per_m.powi(2) * d + self.min_variance.0;
        let vr = self.rotation_stddev_per_45deg.powi(2) / std::f64::consts::FRAC_PI_4 * th
            + self.min_variance.1;
        Matrix3::from_diagonal(&nalgebra::Vector3::new(vt, vt, vr))
    }

    /// Information of the motion `delta`: the inverse of [`OdometryNoiseModel::covariance`].
    pub fn information(&self, delta: &Se2) -> Matrix3<f64> {
        let c = self.covariance(delta);
        Matrix3::from_diagonal(&c.diagonal().map(|v| 1.0 / v))
    }
}

/// The factorization of the information matrix at the current estimate, for marginals.
#[derive(Debug, Clone)]
pub(crate) struct Linearization {
    pub(crate) estimate_version: u64,
    pub(crate) structure_version: u64,
    pub(crate) factor: Factor,
}

/// A pose graph.
#[derive(Debug, Clone, Default)]
pub struct PoseGraph {
    pub(crate) poses: Vec<Se2>,
    pub(crate) fixed: Vec<bool>,
    pub(crate) edges: Vec<Edge>,
    pub(crate) priors: Vec<Prior>,
    /// Robust-kernel weights of the edges after the last optimisation (1 = fully trusted).
    pub(crate) weights: Vec<f64>,
    pub(crate) structure_version: u64,
    pub(crate) estimate_version: u64,
    pub(crate) pattern: Option<(u64, Pattern)>,
    pub(crate) linearization: Option<Linearization>,
    /// Landmark estimates (map frame).
    pub(crate) points: Vec<nalgebra::Vector2<f64>>,
    /// Landmark observations.
    pub(crate) point_edges: Vec<PointEdge>,
}

impl PoseGraph {
    /// An empty graph.
    pub fn new() -> PoseGraph {
        PoseGraph::default()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// Whether the graph has no nodes.
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    /// Adds a node at the initial estimate `map_from_node`; returns its id.
    pub fn add_node(&mut self, map_from_node: Se2) -> Result<NodeId> {
        if !is_finite(&map_from_node) {
            return Err(SlamError::NotFinite {
                what: "node pose".into(),
            });
        }
        self.poses.push(map_from_node);
        self.fixed.push(false);
        self.structure_version += 1;
        Ok(self.poses.len() - 1)
    }

    /// Holds a node fixed (or frees it) during optimisation.
    pub fn set_fixed(&mut self, node: NodeId, fixed: bool) -> Result<()> {
        self.check_node(node)?;
        if self.fixed[node] != fixed {
            self.fixed[node] = fixed;
            self.structure_version += 1;
        }
        Ok(())
    }

    /// Whether a node is held fixed.
    pub fn is_fixed(&self, node: NodeId) -> bool {
        self.fixed.get(node).copied().unwrap_or(false)
    }

    fn check_node(&self, node: NodeId) -> Result<()> {
        if node < self.poses.len() {
            Ok(())
        } else {
            Err(SlamError::UnknownNode(node))
        }
    }

    fn check_information(information: &Matrix3<f64>) -> Result<()> {
        if is_positive_definite(information) {
            Ok(())
        } else {
            Err(SlamError::BadEdge(format!(
                "information must be symmetric positive definite, got {information}"
            )))
        }
    }

    /// Adds a relative-pose edge; returns its index. Loop closures are robust by default.
    pub fn add_edge(
        &mut self,
        from: NodeId,
        to: NodeId,
        from_from_to: Se2,
        information: Matrix3<f64>,
        kind: EdgeKind,
    ) -> Result<usize> {
        self.check_node(from)?;
        self.check_node(to)?;
        if from == to {
            return Err(SlamError::BadEdge(format!(
                "edge from node {from} to itself"
            )));
        }
        if !is_finite(&from_from_to) {
            return Err(SlamError::NotFinite {
                what: "edge measurement".into(),
            });
        }
        Self::check_information(&information)?;
        self.edges.push(Edge {
            from,
            to,
            measurement: from_from_to,
            information,
            kind,
            robust: kind == EdgeKind::LoopClosure,
        });
        self.weights.push(1.0);
        self.structure_version += 1;
        Ok(self.edges.len() - 1)
    }

    /// Sets whether the robust kernel applies to edge `edge`.
    pub fn set_robust(&mut self, edge: usize, robust: bool) -> Result<()> {
        let e = self
            .edges
            .get_mut(edge)
            .ok_or_else(|| SlamError::BadEdge(format!("no edge {edge}")))?;
        e.robust = robust;
        Ok(())
    }

    /// Adds a unary prior on a node (this also fixes the gauge).
    pub fn add_prior(&mut self, node: NodeId, mean: Se2, information: Matrix3<f64>) -> Result<()> {
        self.check_node(node)?;
        if !is_finite(&mean) {
            return Err(SlamError::NotFinite {
                what: "prior mean".into(),
            });
        }
        Self::check_information(&information)?;
        self.priors.push(Prior {
            node,
            mean,
            information,
        });
        self.structure_version += 1;
        Ok(())
    }

    /// Adds a landmark at the initial estimate `xy` (map frame); returns its id.
    pub fn add_point(&mut self, xy: nalgebra::Vector2<f64>) -> Result<PointId> {
        if !(xy.x.is_finite() && xy.y.is_finite()) {
            return Err(SlamError::NotFinite {
                what: "landmark position".into(),
            });
        }
        self.points.push(xy);
        self.structure_version += 1;
        Ok(self.points.len() - 1)
    }

    /// Adds an observation of landmark `point` from node `pose`: the point at `measurement`
    /// in the node's frame, with `information` (2 x 2, symmetric positive definite).
    pub fn add_point_edge(
        &mut self,
        pose: NodeId,
        point: PointId,
        measurement: nalgebra::Vector2<f64>,
        information: nalgebra::Matrix2<f64>,
    ) -> Result<usize> {
        self.check_node(pose)?;
        if point >= self.points.len() {
            return Err(SlamError::BadEdge(format!("no landmark {point}")));
        }
        if !(measurement.x.is_finite() && measurement.y.is_finite()) {
            return Err(SlamError::NotFinite {
                what: "landmark measurement".into(),
            });
        }
        let sym = (information[(0, 1)] - information[(1, 0)]).abs()
            <= 1e-9 * information.abs().max().max(1.0);
        if !(information.iter().all(|v| v.is_finite())
            && sym
            && information[(0, 0)] > 0.0
            && information.determinant() > 0.0)
        {
            return Err(SlamError::BadEdge(format!(
                "landmark information must be symmetric positive definite, got {information}"
            )));
        }
        self.point_edges.push(PointEdge {
            pose,
            point,
            measurement,
            information,
        });
        self.structure_version += 1;
        Ok(self.point_edges.len() - 1)
    }

    /// All landmark estimates, by id.
    pub fn points(&self) -> &[nalgebra::Vector2<f64>] {
        &self.points
    }

    /// All landmark observations.
    pub fn point_edges(&self) -> &[PointEdge] {
        &self.point_edges
    }

    /// Overwrites a landmark's estimate.
    pub fn set_point(&mut self, point: PointId, xy: nalgebra::Vector2<f64>) -> Result<()> {
        if point >= self.points.len() {
            return Err(SlamError::BadEdge(format!("no landmark {point}")));
        }
        if !(xy.x.is_finite() && xy.y.is_finite()) {
            return Err(SlamError::NotFinite {
                what: "landmark position".into(),
            });
        }
        self.points[point] = xy;
        self.estimate_version += 1;
        Ok(())
    }

    /// The optimiser's slot of landmark 0 (the number of node variables in `index`):
    /// landmark `p` has slot `first + p`, 3 wide (its third entry an identity with no
    /// gradient, so that every block stays 3 x 3).
    pub(crate) fn first_point_slot(&self, index: &[usize]) -> usize {
        index.iter().filter(|&&i| i != usize::MAX).count()
    }

    /// The current estimate of a node (`map_from_node`).
    pub fn pose(&self, node: NodeId) -> Option<&Se2> {
        self.poses.get(node)
    }

    /// All node estimates, by id.
    pub fn poses(&self) -> &[Se2] {
        &self.poses
    }

    /// Overwrites a node's estimate (e.g. a better initial guess).
    pub fn set_pose(&mut self, node: NodeId, map_from_node: Se2) -> Result<()> {
        self.check_node(node)?;
        if !is_finite(&map_from_node) {
            return Err(SlamError::NotFinite {
                what: "node pose".into(),
            });
        }
        self.poses[node] = map_from_node;
        self.estimate_version += 1;
        Ok(())
    }

    /// All edges, by index.
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// All priors.
    pub fn priors(&self) -> &[Prior] {
        &self.priors
    }

    /// Robust-kernel weights of the edges after the last optimisation, by edge index
    /// (1 = fully trusted, near 0 = treated as an outlier).
    pub fn edge_weights(&self) -> &[f64] {
        &self.weights
    }

    /// The variable nodes (not fixed) and each node's variable index (`usize::MAX` if
    /// fixed). With no prior and no fixed node, node 0 is held fixed (the gauge).
    pub(crate) fn variables(&self) -> Vec<usize> {
        let gauge_free = self.priors.is_empty() && !self.fixed.iter().any(|&f| f);
        let mut index = vec![usize::MAX; self.poses.len()];
        let mut k = 0;
        for (i, slot) in index.iter_mut().enumerate() {
            if self.fixed[i] || (gauge_free && i == 0) {
                continue;
            }
            *slot = k;
            k += 1;
        }
        index
    }

    /// The marginal covariance of one node's (x, y, theta) (zero for a fixed node).
    pub fn marginal(&mut self, node: NodeId) -> Result<Matrix3<f64>> {
        let m = self.joint_marginal(&[node])?;
        Ok(m.fixed_view::<3, 3>(0, 0).into_owned())
    }

    /// The marginal covariances of several nodes (one solve with 3 right-hand sides each).
    pub fn marginals(&mut self, nodes: &[NodeId]) -> Result<Vec<Matrix3<f64>>> {
        let mut out = Vec::with_capacity(nodes.len());
        // Chunks bound the dense right-hand side to 3 * 64 columns.
        for chunk in nodes.chunks(64) {
            let cols = self.inverse_columns(chunk)?;
            for (k, &n) in chunk.iter().enumerate() {
                out.push(Self::block(&cols, n, k, &self.variables()));
            }
        }
        Ok(out)
    }

    /// The joint covariance of `nodes` (3k x 3k, blocks in the order given), from the
    /// columns of the inverse information matrix at the current estimate.
    pub fn joint_marginal(&mut self, nodes: &[NodeId]) -> Result<DMatrix<f64>> {
        let cols = self.inverse_columns(nodes)?;
        let index = self.variables();
        let k = nodes.len();
        let mut out = DMatrix::zeros(3 * k, 3 * k);
        for (a, &na) in nodes.iter().enumerate() {
            if index[na] == usize::MAX {
                continue;
            }
            for (b, _) in nodes.iter().enumerate() {
                for r in 0..3 {
                    for c in 0..3 {
                        out[(3 * a + r, 3 * b + c)] = cols[(3 * index[na] + r, 3 * b + c)];
                    }
                }
            }
        }
        Ok(out)
    }

    fn block(cols: &faer::Mat<f64>, node: NodeId, k: usize, index: &[usize]) -> Matrix3<f64> {
        if index[node] == usize::MAX {
            return Matrix3::zeros();
        }
        Matrix3::from_fn(|r, c| cols[(3 * index[node] + r, 3 * k + c)])
    }

    /// Columns of `H^-1` for the three variables of each node (zero columns for fixed ones).
    fn inverse_columns(&mut self, nodes: &[NodeId]) -> Result<faer::Mat<f64>> {
        for &n in nodes {
            self.check_node(n)?;
        }
        let index = self.variables();
        let nvars = index.iter().filter(|&&i| i != usize::MAX).count() + self.points.len();
        let mut cols = faer::Mat::<f64>::zeros(3 * nvars, 3 * nodes.len());
        if nvars == 0 {
            return Ok(cols);
        }
        let factor = self.factor_at_estimate()?;
        let idx = &index;
        let want: Vec<(usize, usize)> = nodes
            .iter()
            .enumerate()
            .filter(|(_, &n)| idx[n] != usize::MAX)
            .flat_map(|(k, &n)| (0..3).map(move |r| (3 * k + r, 3 * idx[n] + r)))
            .collect();
        let solved = factor.inverse_columns(&want.iter().map(|w| w.1).collect::<Vec<_>>());
        for (j, &(out_col, _)) in want.iter().enumerate() {
            for i in 0..3 * nvars {
                cols[(i, out_col)] = solved[(i, j)];
            }
        }
        Ok(cols)
    }

    /// The Cholesky factor of the information matrix at the current estimate (cached).
    fn factor_at_estimate(&mut self) -> Result<Factor> {
        if let Some(l) = &self.linearization {
            if l.estimate_version == self.estimate_version
                && l.structure_version == self.structure_version
            {
                return Ok(l.factor.clone());
            }
        }
        let (values, _, _) = self.linearize(&self.variables(), 0.0)?;
        let factor = self.pattern()?.factorize(&values)?;
        self.linearization = Some(Linearization {
            estimate_version: self.estimate_version,
            structure_version: self.structure_version,
            factor: factor.clone(),
        });
        Ok(factor)
    }

    /// The (x, y, theta) of every node, for reports.
    pub fn pose_vectors(&self) -> Vec<nalgebra::Vector3<f64>> {
        self.poses.iter().map(to_vector).collect()
    }
}
