//! Incremental updates of a growing pose graph: what to do after new nodes and their edges
//! are added, so that the estimate stays near the optimum of the graph so far at a cost far
//! below a batch solve per update.
//!
//! The strategy (iSAM's, Kaess, Ranganathan and Dellaert 2008, section V: a cheap update
//! each step, a batch step now and then, with the batch forced when the new data disagree):
//!
//! 1. **Local**: each new node is refined alone, by Gauss-Newton on its three unknowns over
//!    its new edges to nodes already placed, the rest of the graph held (a few 3 x 3 solves:
//!    microseconds).
//! 2. **Gate**: then the chi2 of every new edge is looked at. One above `chi2_gate` (the new
//!    node cannot satisfy it alone: a loop closure that bends the map) forces a batch step.
//! 3. **Batch**: otherwise a batch step runs every `batch_every` updates, so small
//!    disagreements that the gate lets through cannot pile up: the whole graph, warm-started
//!    from the current estimate (`batch`, Levenberg-Marquardt to convergence).
//!
//! The estimate between batch steps is within the gate of the optimum edge by edge, not at
//! it: [`Incremental::finish`] runs one batch step when the caller needs the optimum now.

use nalgebra::{Matrix3, Vector3};

use crate::error::{check, Result};
use crate::graph::PoseGraph;
use crate::optimize::{point_error, OptimizerConfig};
use crate::se2::{pose, relative_error, to_vector, wrap_angle};

/// Parameters of [`Incremental`].
#[derive(Debug, Clone, PartialEq)]
pub struct IncrementalConfig {
    /// Gauss-Newton iterations of the local refinement of a new node; 3.
    pub local_iterations: usize,
    /// A new edge whose chi2 (3 dof) is above this after the local refinement forces a
    /// batch step; 11.34 (the 99 % quantile).
    pub chi2_gate: f64,
    /// A batch step at least every this many updates; 100.
    pub batch_every: usize,
    /// The batch step, warm-started from the current estimate: Levenberg-Marquardt to
    /// convergence (at most 30 iterations; one or two when little changed). A step cut at a
    /// few iterations after a closure that bends the map leaves it bent half-way, and the
    /// next closures pile onto that.
    pub batch: OptimizerConfig,
}

impl Default for IncrementalConfig {
    fn default() -> Self {
        IncrementalConfig {
            local_iterations: 3,
            chi2_gate: 11.34,
            batch_every: 100,
            batch: OptimizerConfig::default(),
        }
    }
}

impl IncrementalConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        check(self.batch_every > 0, "batch_every", || {
            "must be >= 1".into()
        })?;
        check(
            self.chi2_gate.is_finite() && self.chi2_gate > 0.0,
            "chi2_gate",
            || format!("must be finite and > 0, got {}", self.chi2_gate),
        )?;
        self.batch.validate()
    }
}

/// What one [`Incremental::update`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateReport {
    /// Nodes refined locally (the new ones).
    pub refined: usize,
    /// New edges (those added since the last update).
    pub new_edges: usize,
    /// The largest chi2 of a new edge after the local refinement.
    pub max_new_chi2: f64,
    /// Whether a batch step ran, and why.
    pub batch: Option<BatchReason>,
}

/// Why a batch step ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatchReason {
    /// A new edge was above the gate after the local refinement.
    Gate,
    /// `batch_every` updates since the last batch step.
    Periodic,
    /// [`Incremental::finish`].
    Finish,
}

/// The incremental updater of one growing graph (see the module docs). It remembers how
/// many nodes and edges it has seen; nodes and edges are only ever appended to the graph.
#[derive(Debug, Clone)]
pub struct Incremental {
    config: IncrementalConfig,
    nodes_seen: usize,
    edges_seen: usize,
    points_seen: usize,
    point_edges_seen: usize,
    since_batch: usize,
    batches: usize,
}

impl Incremental {
    /// An updater for `graph` as it is now: its nodes, landmarks and edges are placed
    /// (optimised, or a chain composed from its odometry); what is appended later is new.
    pub fn new(config: IncrementalConfig, graph: &PoseGraph) -> Result<Incremental> {
        config.validate()?;
        Ok(Incremental {
            config,
            nodes_seen: graph.len(),
            edges_seen: graph.edges().len(),
            points_seen: graph.points().len(),
            point_edges_seen: graph.point_edges().len(),
            since_batch: 0,
            batches: 0,
        })
    }

    /// Batch steps run so far.
    pub fn batches(&self) -> usize {
        self.batches
    }

    /// After nodes and edges were appended to `graph` (each new node's initial estimate
    /// set, e.g. from its odometry edge): refine the new nodes locally, then run a batch
    /// step if a new edge is above the gate or one is due.
    pub fn update(&mut self, graph: &mut PoseGraph) -> Result<UpdateReport> {
        let n0 = self.nodes_seen.min(graph.len());
        let e0 = self.edges_seen.min(graph.edges().len());
        let pe0 = self.point_edges_seen.min(graph.point_edges().len());
        let p0 = self.points_seen.min(graph.points().len());
        let new_edges = graph.edges().len() - e0 + graph.point_edges().len() - pe0;
        for node in n0..graph.len() {
            if !graph.is_fixed(node) {
                self.refine(graph, node, n0, e0, p0, pe0)?;
            }
        }
        // New landmarks: from their new observations by the (refined) poses.
        for point in p0..graph.points().len() {
            place_point(graph, point, pe0)?;
        }
        let pose_chi2 = graph.edges()[e0..].iter().map(|e| {
            let (r, _, _) =
                relative_error(&graph.poses()[e.from], &graph.poses()[e.to], &e.measurement);
            r.dot(&(e.information * r))
        });
        let point_chi2 = graph.point_edges()[pe0..].iter().map(|pe| {
            let (r, _, _) = point_error(&graph.poses()[pe.pose], &graph.points()[pe.point], pe);
            r.dot(&(pe.information * r))
        });
        let max_new_chi2 = pose_chi2.chain(point_chi2).fold(0.0, f64::max);
        self.nodes_seen = graph.len();
        self.edges_seen = graph.edges().len();
        self.points_seen = graph.points().len();
        self.point_edges_seen = graph.point_edges().len();
        self.since_batch += 1;
        let reason = if max_new_chi2 > self.config.chi2_gate {
            Some(BatchReason::Gate)
        } else if self.since_batch >= self.config.batch_every {
            Some(BatchReason::Periodic)
        } else {
            None
        };
        if reason.is_some() {
            self.batch(graph)?;
        }
        Ok(UpdateReport {
            refined: graph.len() - n0,
            new_edges,
            max_new_chi2,
            batch: reason,
        })
    }

    /// One batch step now (the caller wants the optimum, e.g. at the end of a run).
    pub fn finish(&mut self, graph: &mut PoseGraph) -> Result<UpdateReport> {
        self.nodes_seen = graph.len();
        self.edges_seen = graph.edges().len();
        self.points_seen = graph.points().len();
        self.point_edges_seen = graph.point_edges().len();
        self.batch(graph)?;
        Ok(UpdateReport {
            refined: 0,
            new_edges: 0,
            max_new_chi2: 0.0,
            batch: Some(BatchReason::Finish),
        })
    }

    fn batch(&mut self, graph: &mut PoseGraph) -> Result<()> {
        graph.optimize(&self.config.batch)?;
        self.since_batch = 0;
        self.batches += 1;
        Ok(())
    }

    /// Gauss-Newton on `node` alone over the new edges (index >= `e0`) between it and
    /// nodes placed before it (index < `n0`, or new nodes before it, already refined), and
    /// its new observations (index >= `pe0`) of landmarks placed before (index < `p0`).
    fn refine(
        &self,
        graph: &mut PoseGraph,
        node: usize,
        n0: usize,
        e0: usize,
        p0: usize,
        pe0: usize,
    ) -> Result<()> {
        let placed = |k: usize| k < n0 || k < node;
        for _ in 0..self.config.local_iterations {
            let mut h = Matrix3::zeros();
            let mut b = Vector3::zeros();
            for e in &graph.edges()[e0..] {
                let jac = if e.to == node && placed(e.from) {
                    1
                } else if e.from == node && placed(e.to) {
                    0
                } else {
                    continue;
                };
                let (r, ja, jb) =
                    relative_error(&graph.poses()[e.from], &graph.poses()[e.to], &e.measurement);
                let j = if jac == 1 { jb } else { ja };
                let jt_omega = j.transpose() * e.information;
                h += jt_omega * j;
                b += jt_omega * r;
            }
            for pe in &graph.point_edges()[pe0..] {
                if pe.pose != node || pe.point >= p0 {
                    continue;
                }
                let (r, jp, _) = point_error(&graph.poses()[node], &graph.points()[pe.point], pe);
                let jt_omega = jp.transpose() * pe.information;
                h += jt_omega * jp;
                b += jt_omega * r;
            }
            let Some(step) = h.cholesky().map(|c| c.solve(&(-b))) else {
                return Ok(()); // not constrained alone (yet): keep its initial estimate
            };
            let v = to_vector(&graph.poses()[node]) + step;
            graph.set_pose(node, pose(v.x, v.y, wrap_angle(v.z)))?;
            if step.amax() < 1e-10 {
                break;
            }
        }
        Ok(())
    }
}

/// A new landmark at the mean of its new observations (index >= `pe0`) from their poses.
fn place_point(graph: &mut PoseGraph, point: usize, pe0: usize) -> Result<()> {
    let (mut sum, mut count) = (nalgebra::Vector2::zeros(), 0.0);
    for pe in &graph.point_edges()[pe0..] {
        if pe.point == point {
            let p = graph.poses()[pe.pose] * nalgebra::Point2::from(pe.measurement);
            sum += p.coords;
            count += 1.0;
        }
    }
    if count > 0.0 {
        graph.set_point(point, sum / count)?;
    }
    Ok(())
}

/// What [`PoseGraph::initialize_incremental`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IncrementalStart {
    /// Batch steps run while the graph was replayed (the last one included).
    pub batches: usize,
    /// Of those, the ones the gate forced.
    pub gated: usize,
}

impl PoseGraph {
    /// An incremental start: the graph replayed in node order, as a robot would have built
    /// it, through [`Incremental`] (each node from the edge into it from the node before,
    /// else from another placed node, else the file's relative pose to the node before;
    /// each landmark from its first observations by the corrected poses), then one batch
    /// step; the estimates are replaced by the result. Where a batch solve from the file's
    /// estimates lands in a local minimum because drift misplaces landmarks and loop
    /// closures by far (Victoria Park, W20000 from odometry), this start is near the
    /// optimum; optimise afterwards.
    pub fn initialize_incremental(
        &mut self,
        config: &IncrementalConfig,
    ) -> Result<IncrementalStart> {
        config.validate()?;
        let n = self.len();
        let mut into: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, e) in self.edges.iter().enumerate() {
            into[e.from.max(e.to)].push(i);
        }
        let mut seen: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, pe) in self.point_edges.iter().enumerate() {
            seen[pe.pose].push(i);
        }
        let mut priors: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, p) in self.priors.iter().enumerate() {
            priors[p.node].push(i);
        }
        let mut g = PoseGraph::new();
        let mut point_of: Vec<Option<usize>> = vec![None; self.points.len()];
        let mut inc = Incremental::new(config.clone(), &g)?;
        let mut gated = 0;
        for k in 0..n {
            let guess = if k == 0 || self.is_fixed(k) {
                self.poses[k]
            } else {
                let from_edge = |e: &crate::graph::Edge| {
                    if e.to == k && e.from < k {
                        Some(g.poses[e.from] * e.measurement)
                    } else if e.from == k && e.to < k {
                        Some(g.poses[e.to] * e.measurement.inverse())
                    } else {
                        None
                    }
                };
                let edges = || into[k].iter().map(|&i| &self.edges[i]);
                edges()
                    .filter(|e| e.from.min(e.to) == k - 1)
                    .find_map(from_edge)
                    .or_else(|| edges().find_map(from_edge))
                    .unwrap_or_else(|| {
                        g.poses[k - 1] * (self.poses[k - 1].inverse() * self.poses[k])
                    })
            };
            g.add_node(guess)?;
            g.set_fixed(k, self.is_fixed(k))?;
            for &i in &priors[k] {
                let p = &self.priors[i];
                g.add_prior(k, p.mean, p.information)?;
            }
            for &i in &into[k] {
                let e = &self.edges[i];
                let id = g.add_edge(e.from, e.to, e.measurement, e.information, e.kind)?;
                g.set_robust(id, e.robust)?;
            }
            for &i in &seen[k] {
                let pe = &self.point_edges[i];
                let point = match point_of[pe.point] {
                    Some(p) => p,
                    None => {
                        let p = g.add_point(self.points[pe.point])?;
                        point_of[pe.point] = Some(p);
                        p
                    }
                };
                g.add_point_edge(k, point, pe.measurement, pe.information)?;
            }
            if inc.update(&mut g)?.batch == Some(BatchReason::Gate) {
                gated += 1;
            }
        }
        inc.finish(&mut g)?;
        for k in 0..n {
            self.poses[k] = g.poses[k];
        }
        for (old, new) in point_of.iter().enumerate() {
            if let Some(new) = new {
                self.points[old] = g.points[*new];
            }
        }
        self.estimate_version += 1;
        Ok(IncrementalStart {
            batches: inc.batches(),
            gated,
        })
    }
}
