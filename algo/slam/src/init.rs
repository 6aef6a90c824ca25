//! Rotation-first initialisation of a pose graph (LAGO: Carlone, Aragues, Castellanos and
//! Bona, "A linear approximation for graph-based simultaneous localization and mapping",
//! RSS 2011): the orientations first, from the relative rotations alone, as a linear least
//! squares once each edge's multiple of 2 pi is fixed along a spanning tree; then the
//! positions, linear too once the orientations are known. The result is the start the
//! solvers that do well on the hard public graphs (Intel, W10000, Victoria Park) use: LM
//! from odometry wanders into a local minimum when the heading drift is large, LM from this
//! start converges to the optimum.
//!
//! 1. A spanning tree (breadth-first from the anchors) gives every node a tree orientation
//!    `theta_tree`; each edge `(i, j)` with measured relative rotation `d` gets the winding
//!    `k = round((theta_tree_j - theta_tree_i - d) / 2 pi)`, and its regularised
//!    measurement `d + 2 pi k`.
//! 2. `min sum w (theta_j - theta_i - d - 2 pi k)^2` (`w` the marginal rotation information
//!    `1 / Sigma_thth`, `Sigma` the edge's covariance) over the free nodes, the anchors
//!    held; priors add `w_p (theta_i - mean)^2` with the mean unwound next to the tree's.
//! 3. With those orientations, `p_j - p_i = R(theta_i) t` is linear:
//!    `min sum (p_j - p_i - R t)^T W (...)` with `W = R Omega_xy R^T` (`Omega_xy` the
//!    marginal translation information).
//!
//! Anchors are the fixed nodes, else the nodes with a prior, else node 0, held at their
//! current estimates; a component of the graph that reaches none of them is anchored at its
//! first node. Landmarks take no part in the linear solves (LAGO is for pose graphs): each is
//! placed at the mean of its observations from the placed poses.

use nalgebra::{Matrix2, Vector2};

use crate::error::{Result, SlamError};
use crate::graph::PoseGraph;
use crate::optimize::{OptimizeReport, OptimizerConfig};
use crate::se2::{pose, to_vector, wrap_angle};
use crate::sparse::Pattern;

/// What the initialisation did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitReport {
    /// Nodes held where they were (fixed, the anchor, one per unanchored component).
    pub anchors: usize,
    /// Edges whose relative rotation was unwound by a non-zero multiple of 2 pi.
    pub wound_edges: usize,
}

/// A sparse symmetric system `H x = g` of `n` scalar unknowns, assembled by terms.
struct System {
    n: usize,
    entries: Vec<(usize, usize)>,
    values: Vec<f64>,
    g: Vec<f64>,
}

impl System {
    fn new(n: usize) -> System {
        let mut s = System {
            n,
            entries: Vec::new(),
            values: Vec::new(),
            g: vec![0.0; n],
        };
        // Every diagonal entry present (an unknown no term touches is caught as singular).
        for i in 0..n {
            s.entries.push((i, i));
            s.values.push(0.0);
        }
        s
    }

    fn add(&mut self, r: usize, c: usize, v: f64) {
        if r <= c {
            self.entries.push((r, c));
            self.values.push(v);
        }
    }

    /// Adds the 2 x 2 block `blk` at block row `a`, block column `b` (`a <= b`).
    fn add_block2(&mut self, a: usize, b: usize, blk: &Matrix2<f64>) {
        for r in 0..2 {
            for c in 0..2 {
                let (row, col) = (2 * a + r, 2 * b + c);
                if row == col {
                    self.values[row] += blk[(r, c)];
                } else {
                    self.add(row, col, blk[(r, c)]);
                }
            }
        }
    }

    /// Adds `v` to the right-hand side of block `a`.
    fn add_g2(&mut self, a: usize, v: Vector2<f64>) {
        self.g[2 * a] += v.x;
        self.g[2 * a + 1] += v.y;
    }

    fn solve(mut self) -> Result<Vec<f64>> {
        if self.n == 0 {
            return Ok(vec![]);
        }
        let p = Pattern::new(self.n, &self.entries)?;
        let f = p.factorize(&self.values)?;
        f.solve(&mut self.g);
        Ok(self.g)
    }
}

/// Where a batch solve starts ([`PoseGraph::solve`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// The current estimates (a file's vertices, the composed odometry).
    Current,
    /// [`PoseGraph::initialize_rotation_first`] (LAGO): for pose graphs whose heading
    /// drift is large.
    RotationFirst,
    /// [`PoseGraph::initialize_incremental`]: the graph replayed in node order; for graphs
    /// with landmarks, which LAGO does not place.
    Incremental,
    /// [`Start::Incremental`] when the graph has landmark observations, else
    /// [`Start::RotationFirst`] when it has an edge between non-consecutive nodes (a loop
    /// closure), else [`Start::Current`] (a chain: the composed odometry is its optimum).
    Auto,
}

impl Start {
    /// The start `Auto` picks for `graph` (any other start is itself).
    pub fn resolve(self, graph: &PoseGraph) -> Start {
        if self != Start::Auto {
            return self;
        }
        if !graph.point_edges().is_empty() {
            Start::Incremental
        } else if graph.edges().iter().any(|e| e.from.abs_diff(e.to) != 1) {
            Start::RotationFirst
        } else {
            Start::Current
        }
    }
}

/// What [`PoseGraph::solve`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveReport {
    /// The start used (`Auto` resolved).
    pub start: Start,
    /// The cost (no robust kernel) at the start, after the initialisation.
    pub start_cost: f64,
    /// The optimisation from it.
    pub optimize: OptimizeReport,
}

impl PoseGraph {
    /// A batch solve from `start` (see [`Start`]): the initialisation, then
    /// [`PoseGraph::optimize`] with `config`. The way to solve a graph read from a file,
    /// from its odometry: `Start::Auto` reaches the optimum of the public sets where LM
    /// from the file's estimates stops in a local minimum (W20000, Victoria Park).
    pub fn solve(&mut self, start: Start, config: &OptimizerConfig) -> Result<SolveReport> {
        config.validate()?;
        let start = start.resolve(self);
        match start {
            Start::RotationFirst => {
                self.initialize_rotation_first()?;
            }
            Start::Incremental => {
                self.initialize_incremental(&crate::IncrementalConfig::default())?;
            }
            Start::Current | Start::Auto => {}
        }
        let start_cost = self.total_cost(crate::RobustKernel::None);
        let optimize = self.optimize(config)?;
        Ok(SolveReport {
            start,
            start_cost,
            optimize,
        })
    }
}

impl PoseGraph {
    /// Replaces every non-anchor estimate by the rotation-first (LAGO) solution (see the
    /// module docs); optimise afterwards. Nothing changes when the solve fails (a singular
    /// system: an edge with a degenerate covariance).
    pub fn initialize_rotation_first(&mut self) -> Result<InitReport> {
        let n = self.poses.len();
        if n == 0 {
            return Ok(InitReport {
                anchors: 0,
                wound_edges: 0,
            });
        }
        // Anchors.
        let mut anchor = self.fixed.clone();
        if !anchor.iter().any(|&a| a) {
            // (With priors, the nodes that have one are held by them; a component with
            // neither is anchored below.)
            if self.priors.is_empty() {
                anchor[0] = true;
            }
        }
        let has_prior: Vec<bool> = {
            let mut v = vec![false; n];
            for p in &self.priors {
                v[p.node] = true;
            }
            v
        };
        // Adjacency.
        let mut adj: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
        for (k, e) in self.edges.iter().enumerate() {
            adj[e.from].push((e.to, k));
            adj[e.to].push((e.from, k));
        }
        // Spanning tree orientations, breadth first from the anchors (and priors), then
        // from the first node of every component not reached.
        let mut tree = vec![f64::NAN; n];
        let mut queue = std::collections::VecDeque::new();
        for i in 0..n {
            if anchor[i] || has_prior[i] {
                tree[i] = to_vector(&self.poses[i]).z;
                queue.push_back(i);
            }
        }
        let mut next_root = 0;
        loop {
            while let Some(i) = queue.pop_front() {
                for &(j, k) in &adj[i] {
                    if !tree[j].is_nan() {
                        continue;
                    }
                    let e = &self.edges[k];
                    let d = to_vector(&e.measurement).z;
                    tree[j] = if e.from == i {
                        tree[i] + d
                    } else {
                        tree[i] - d
                    };
                    queue.push_back(j);
                }
            }
            while next_root < n && !tree[next_root].is_nan() {
                next_root += 1;
            }
            if next_root == n {
                break;
            }
            anchor[next_root] = true;
            tree[next_root] = to_vector(&self.poses[next_root]).z;
            queue.push_back(next_root);
        }
        // Unknowns: the non-anchors.
        let mut var = vec![usize::MAX; n];
        let mut nv = 0;
        for i in 0..n {
            if !anchor[i] {
                var[i] = nv;
                nv += 1;
            }
        }
        // 1-2. Orientations.
        let two_pi = 2.0 * std::f64::consts::PI;
        let mut wound = 0;
        let mut rot = System::new(nv);
        let mut marginal = Vec::with_capacity(self.edges.len());
        for e in &self.edges {
            let cov = e
                .information
                .try_inverse()
                .ok_or_else(|| SlamError::Singular("an edge's information".into()))?;
            marginal.push(cov);
            let d = to_vector(&e.measurement).z;
            let k = ((tree[e.to] - tree[e.from] - d) / two_pi).round();
            if k != 0.0 {
                wound += 1;
            }
            let r = d + two_pi * k;
            let w = 1.0 / cov[(2, 2)];
            // w (theta_j - theta_i - r)^2
            let (i, j) = (var[e.from], var[e.to]);
            match (i != usize::MAX, j != usize::MAX) {
                (true, true) => {
                    rot.values[i] += w;
                    rot.values[j] += w;
                    rot.add(i.min(j), i.max(j), -w);
                    rot.g[i] -= w * r;
                    rot.g[j] += w * r;
                }
                (true, false) => {
                    // theta_j known: w (theta_i - (theta_j - r))^2
                    rot.values[i] += w;
                    rot.g[i] += w * (self.anchor_theta(e.to, tree[e.to]) - r);
                }
                (false, true) => {
                    rot.values[j] += w;
                    rot.g[j] += w * (self.anchor_theta(e.from, tree[e.from]) + r);
                }
                (false, false) => {}
            }
        }
        for p in &self.priors {
            let i = var[p.node];
            if i == usize::MAX {
                continue;
            }
            let cov = p
                .information
                .try_inverse()
                .ok_or_else(|| SlamError::Singular("a prior's information".into()))?;
            let m = to_vector(&p.mean).z;
            let m = m + two_pi * ((tree[p.node] - m) / two_pi).round();
            let w = 1.0 / cov[(2, 2)];
            rot.values[i] += w;
            rot.g[i] += w * m;
        }
        let theta_free = rot.solve()?;
        let theta: Vec<f64> = (0..n)
            .map(|i| {
                if var[i] == usize::MAX {
                    self.anchor_theta(i, tree[i])
                } else {
                    theta_free[var[i]]
                }
            })
            .collect();
        // 3. Positions.
        let mut pos = System::new(2 * nv);
        let at = |i: usize| to_vector(&self.poses[i]);
        for (e, cov) in self.edges.iter().zip(&marginal) {
            let info_xy = cov
                .fixed_view::<2, 2>(0, 0)
                .into_owned()
                .try_inverse()
                .ok_or_else(|| SlamError::Singular("an edge's translation covariance".into()))?;
            let (s, c) = theta[e.from].sin_cos();
            let rm = Matrix2::new(c, -s, s, c);
            let w = rm * info_xy * rm.transpose();
            let m = to_vector(&e.measurement);
            let t = rm * Vector2::new(m.x, m.y);
            let (i, j) = (var[e.from], var[e.to]);
            match (i != usize::MAX, j != usize::MAX) {
                (true, true) => {
                    pos.add_block2(i, i, &w);
                    pos.add_block2(j, j, &w);
                    pos.add_block2(i.min(j), i.max(j), &(-w));
                    pos.add_g2(i, -(w * t));
                    pos.add_g2(j, w * t);
                }
                (true, false) => {
                    // p_j known: (p_i - (p_j - t))^T W (...)
                    pos.add_block2(i, i, &w);
                    let pj = at(e.to);
                    pos.add_g2(i, w * (Vector2::new(pj.x, pj.y) - t));
                }
                (false, true) => {
                    pos.add_block2(j, j, &w);
                    let pi = at(e.from);
                    pos.add_g2(j, w * (Vector2::new(pi.x, pi.y) + t));
                }
                (false, false) => {}
            }
        }
        for p in &self.priors {
            let i = var[p.node];
            if i == usize::MAX {
                continue;
            }
            let cov = p.information.try_inverse().expect("inverted above");
            let w = cov
                .fixed_view::<2, 2>(0, 0)
                .into_owned()
                .try_inverse()
                .ok_or_else(|| SlamError::Singular("a prior's position covariance".into()))?;
            let m = to_vector(&p.mean);
            pos.add_block2(i, i, &w);
            pos.add_g2(i, w * Vector2::new(m.x, m.y));
        }
        let xy = pos.solve()?;
        let placed: Vec<(usize, crate::se2::Se2)> = (0..n)
            .filter(|&i| var[i] != usize::MAX)
            .map(|i| {
                (
                    i,
                    pose(xy[2 * var[i]], xy[2 * var[i] + 1], wrap_angle(theta[i])),
                )
            })
            .collect();
        if !placed.iter().all(|(_, p)| crate::se2::is_finite(p)) {
            return Err(SlamError::NotFinite {
                what: "rotation-first initial estimate".into(),
            });
        }
        for (i, p) in placed {
            self.poses[i] = p;
        }
        // Landmarks: the mean of their observations from the placed poses.
        let mut sum = vec![(nalgebra::Vector2::zeros(), 0usize); self.points.len()];
        for pe in &self.point_edges {
            let at = self.poses[pe.pose] * nalgebra::Point2::from(pe.measurement);
            sum[pe.point].0 += at.coords;
            sum[pe.point].1 += 1;
        }
        for (p, (s, c)) in self.points.iter_mut().zip(sum) {
            if c > 0 {
                *p = s / c as f64;
            }
        }
        self.estimate_version += 1;
        Ok(InitReport {
            anchors: anchor.iter().filter(|&&a| a).count(),
            wound_edges: wound,
        })
    }

    /// An anchor's orientation, unwound next to its tree orientation (the same angle, in
    /// the tree's winding).
    fn anchor_theta(&self, node: usize, tree: f64) -> f64 {
        let th = to_vector(&self.poses[node]).z;
        let two_pi = 2.0 * std::f64::consts::PI;
        th + two_pi * ((tree - th) / two_pi).round()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::EdgeKind;
    use crate::manhattan::{manhattan, rms_error, ManhattanConfig};
    use crate::optimize::{OptimizerConfig, RobustKernel};
    use nalgebra::{Matrix3, Vector3};
    use rand::SeedableRng;

    /// Three laps of a circle (radius 5 m, 60 poses a lap: the heading winds through 6 pi),
    /// exact odometry and exact closures between laps, every estimate but node 0's wrong.
    fn laps() -> (PoseGraph, Vec<crate::se2::Se2>) {
        let per_lap = 60;
        let truth: Vec<_> = (0..3 * per_lap)
            .map(|k| {
                let a = k as f64 * 2.0 * std::f64::consts::PI / per_lap as f64;
                pose(5.0 * a.sin(), 5.0 - 5.0 * a.cos(), wrap_angle(a))
            })
            .collect();
        let info = Matrix3::from_diagonal(&Vector3::new(100.0, 100.0, 400.0));
        let mut g = PoseGraph::new();
        for (k, t) in truth.iter().enumerate() {
            // Garbage estimates: far off and turned.
            let bad = if k == 0 {
                *t
            } else {
                pose(k as f64 * 0.37, -(k as f64) * 0.11, k as f64 * 1.3)
            };
            g.add_node(bad).unwrap();
        }
        for k in 1..truth.len() {
            g.add_edge(
                k - 1,
                k,
                truth[k - 1].inverse() * truth[k],
                info,
                EdgeKind::Odometry,
            )
            .unwrap();
        }
        for k in 0..2 * per_lap {
            if k % 7 == 0 {
                let e = g
                    .add_edge(
                        k,
                        k + per_lap,
                        truth[k].inverse() * truth[k + per_lap],
                        info,
                        EdgeKind::LoopClosure,
                    )
                    .unwrap();
                g.set_robust(e, false).unwrap();
            }
        }
        (g, truth)
    }

    #[test]
    fn exact_measurements_give_the_exact_poses_through_every_winding() {
        let (mut g, truth) = laps();
        let r = g.initialize_rotation_first().unwrap();
        assert_eq!(r.anchors, 1);
        assert!(r.wound_edges > 0, "three laps: some edge must be unwound");
        for (e, t) in g.poses().iter().zip(&truth) {
            assert!(
                (e.translation.vector - t.translation.vector).norm() < 1e-8,
                "{e:?} vs {t:?}"
            );
            assert!(wrap_angle(e.rotation.angle() - t.rotation.angle()).abs() < 1e-9);
        }
        assert!(g.total_cost(RobustKernel::None) < 1e-12);
    }

    #[test]
    fn fixed_nodes_and_priors_anchor_and_other_components_keep_their_first_node() {
        let (mut g, truth) = laps();
        // Node 5 fixed at the truth: it and node 0 stay; the rest is exact again.
        g.set_fixed(5, true).unwrap();
        g.set_pose(5, truth[5]).unwrap();
        g.initialize_rotation_first().unwrap();
        assert!((g.poses()[100].translation.vector - truth[100].translation.vector).norm() < 1e-8);
        // A second component (two nodes, one edge) is placed from its first node.
        let a = g.add_node(pose(50.0, 0.0, 0.5)).unwrap();
        let b = g.add_node(pose(0.0, 0.0, 0.0)).unwrap();
        let info = Matrix3::identity();
        g.add_edge(a, b, pose(1.0, 0.0, 0.0), info, EdgeKind::Odometry)
            .unwrap();
        let r = g.initialize_rotation_first().unwrap();
        assert_eq!(r.anchors, 2); // node 5 (fixed), node a
        let pb = g.poses()[b];
        let want = pose(50.0, 0.0, 0.5) * pose(1.0, 0.0, 0.0);
        assert!((pb.translation.vector - want.translation.vector).norm() < 1e-9);
        // With a prior and nothing fixed, the prior holds the graph.
        let (mut h, truth) = laps();
        h.add_prior(0, truth[0], Matrix3::identity() * 1e6).unwrap();
        h.set_pose(0, pose(3.0, 3.0, 1.0)).unwrap();
        h.initialize_rotation_first().unwrap();
        assert!((h.poses()[90].translation.vector - truth[90].translation.vector).norm() < 1e-4);
        // An empty graph is nothing to do.
        assert_eq!(
            PoseGraph::new()
                .initialize_rotation_first()
                .unwrap()
                .anchors,
            0
        );
    }

    #[test]
    fn with_a_large_heading_drift_lm_from_it_reaches_the_optimum_lm_from_odometry_misses() {
        // A Manhattan world of 1500 poses with 5.7 degrees of heading noise per step: the
        // composed odometry is wound far off. Measured (seeds 1-3): optimum 1545 / 1047 /
        // 850; LM from odometry stops at 23650 / 5396 / 2083 (15x / 5.2x / 2.5x); LM from
        // the rotation-first start 1545 / 1047 / 850. (At 0.2 rad per step it stops at
        // 1.4x the optimum on seed 1: LAGO's linearisation degrades with the noise.)
        let cfg = ManhattanConfig {
            nodes: 1500,
            rotation_stddev: 0.1,
            ..ManhattanConfig::default()
        };
        let opt = OptimizerConfig {
            max_iterations: 100,
            kernel: RobustKernel::None,
            ..OptimizerConfig::default()
        };
        for seed in 1..=3u64 {
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
            let m = manhattan(&cfg, &mut rng).unwrap();
            // The optimum: LM from the truth.
            let mut best = m.graph.clone();
            for (i, t) in m.truth.iter().enumerate() {
                best.set_pose(i, *t).unwrap();
            }
            let opt_cost = best.optimize(&opt).unwrap().final_cost;
            let mut odo = m.graph.clone();
            let odo_cost = odo.optimize(&opt).unwrap().final_cost;
            let mut lago = m.graph.clone();
            lago.initialize_rotation_first().unwrap();
            let lago_start = lago.total_cost(RobustKernel::None);
            let lago_cost = lago.optimize(&opt).unwrap().final_cost;
            let (rms_odo, _) = rms_error(odo.poses(), &m.truth);
            let (rms_lago, _) = rms_error(lago.poses(), &m.truth);
            println!(
                "seed {seed}: optimum {opt_cost:.1}; LM from odometry {odo_cost:.1} (rms {rms_odo:.2} m); \
                 rotation-first start {lago_start:.1}, LM from it {lago_cost:.1} (rms {rms_lago:.2} m)"
            );
            assert!(
                odo_cost > 1.5 * opt_cost,
                "seed {seed}: the case is hard for LM from odometry"
            );
            assert!(
                lago_cost <= opt_cost * 1.01,
                "seed {seed}: {lago_cost} vs {opt_cost}"
            );
            assert!(rms_lago < rms_odo);
        }
    }
}
