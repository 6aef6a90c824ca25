//! Manhattan-world test graphs with known ground truth (in the style of Olson's M3500): a
//! robot walks a unit grid, one node per step, turning at random by +-90 degrees and staying
//! inside a square; odometry edges carry sampled noise; a loop closure joins a new node to an
//! earlier node at the same grid point (not one of the last few) with some probability. The
//! initial estimate is the composed noisy odometry. All edges are inliers, so none is
//! marked robust.

use nalgebra::{Matrix3, Vector3};
use rand::Rng;
use rand_distr::{Distribution, Normal};

use crate::error::{check, positive, Result};
use crate::graph::{EdgeKind, PoseGraph};
use crate::se2::{pose, Se2};

/// Parameters of [`manhattan`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManhattanConfig {
    /// Number of poses; 1000.
    pub nodes: usize,
    /// Grid step (m); 1.0 as M3500.
    pub step: f64,
    /// Half side of the square the walk stays in (grid steps); 0 = `sqrt(nodes) / 2`, which
    /// gives a well revisited world.
    pub half_extent: i64,
    /// Probability of turning at a step; 0.3.
    pub turn_probability: f64,
    /// Standard deviation of the odometry x/y error per step (m); 0.05 (5 cm per metre).
    pub translation_stddev: f64,
    /// Standard deviation of the odometry heading error per step (rad); 0.01 (0.6 degree).
    pub rotation_stddev: f64,
    /// Probability of closing a loop to each earlier visit of the same grid point; 0.4.
    pub loop_probability: f64,
    /// Nodes closer in sequence than this are not joined by closures; 10.
    pub min_loop_separation: usize,
}

impl Default for ManhattanConfig {
    fn default() -> Self {
        ManhattanConfig {
            nodes: 1000,
            step: 1.0,
            half_extent: 0,
            turn_probability: 0.3,
            translation_stddev: 0.05,
            rotation_stddev: 0.01,
            loop_probability: 0.4,
            min_loop_separation: 10,
        }
    }
}

impl ManhattanConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        check(self.nodes >= 2, "nodes", || "must be >= 2".into())?;
        positive("step", self.step)?;
        check(self.half_extent >= 0, "half_extent", || {
            "must be >= 0".into()
        })?;
        for (name, p) in [
            ("turn_probability", self.turn_probability),
            ("loop_probability", self.loop_probability),
        ] {
            check((0.0..=1.0).contains(&p), name, || {
                format!("must be in [0, 1], got {p}")
            })?;
        }
        positive("translation_stddev", self.translation_stddev)?;
        positive("rotation_stddev", self.rotation_stddev)?;
        Ok(())
    }
}

/// A generated graph and its ground truth (`truth[node]`, `map_from_node`).
#[derive(Debug, Clone)]
pub struct ManhattanGraph {
    /// The graph: node 0 at the true start, the rest at composed odometry.
    pub graph: PoseGraph,
    /// True poses.
    pub truth: Vec<Se2>,
}

/// Generates a Manhattan-world graph.
pub fn manhattan<R: Rng + ?Sized>(config: &ManhattanConfig, rng: &mut R) -> Result<ManhattanGraph> {
    config.validate()?;
    let half = if config.half_extent > 0 {
        config.half_extent
    } else {
        ((config.nodes as f64).sqrt() / 2.0).ceil().max(2.0) as i64
    };
    let nt = Normal::new(0.0, config.translation_stddev).expect("validated stddev");
    let nr = Normal::new(0.0, config.rotation_stddev).expect("validated stddev");
    let info = Matrix3::from_diagonal(&Vector3::new(
        1.0 / config.translation_stddev.powi(2),
        1.0 / config.translation_stddev.powi(2),
        1.0 / config.rotation_stddev.powi(2),
    ));
    let noisy = |z: Se2, rng: &mut R| {
        let v = crate::se2::to_vector(&z);
        pose(
            v.x + nt.sample(rng),
            v.y + nt.sample(rng),
            v.z + nr.sample(rng),
        )
    };
    let (mut gx, mut gy, mut dir) = (0i64, 0i64, 0i64); // dir: 0 E, 1 N, 2 W, 3 S
    let cell_pose = |gx: i64, gy: i64, dir: i64| {
        pose(
            gx as f64 * config.step,
            gy as f64 * config.step,
            dir as f64 * std::f64::consts::FRAC_PI_2,
        )
    };
    let mut truth = vec![cell_pose(0, 0, 0)];
    let mut visits: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
    visits.entry((0, 0)).or_default().push(0);
    let mut graph = PoseGraph::new();
    graph.add_node(truth[0])?;
    while truth.len() < config.nodes {
        if rng.random_bool(config.turn_probability) {
            dir = (dir + if rng.random_bool(0.5) { 1 } else { 3 }) % 4;
        }
        // Turn back inside the square when the next step would leave it.
        for _ in 0..4 {
            let (dx, dy) = [(1, 0), (0, 1), (-1, 0), (0, -1)][dir as usize];
            if (gx + dx).abs() <= half && (gy + dy).abs() <= half {
                break;
            }
            dir = (dir + 1) % 4;
        }
        let (dx, dy) = [(1, 0), (0, 1), (-1, 0), (0, -1)][dir as usize];
        gx += dx;
        gy += dy;
        let t = cell_pose(gx, gy, dir);
        let prev = truth.len() - 1;
        let z = noisy(truth[prev].inverse() * t, rng);
        let estimate = graph.poses()[prev] * z;
        let id = graph.add_node(estimate)?;
        graph.add_edge(prev, id, z, info, EdgeKind::Odometry)?;
        truth.push(t);
        let earlier = visits.entry((gx, gy)).or_default();
        for &j in earlier.iter() {
            if id - j >= config.min_loop_separation && rng.random_bool(config.loop_probability) {
                let z = noisy(truth[j].inverse() * t, rng);
                let e = graph.add_edge(j, id, z, info, EdgeKind::LoopClosure)?;
                graph.set_robust(e, false)?; // all generated closures are true ones
            }
        }
        earlier.push(id);
    }
    Ok(ManhattanGraph { graph, truth })
}

/// Root-mean-square position error (m) and heading error (rad) of `estimate` against
/// `truth`, node by node (same frame: node 0 anchored at the truth).
pub fn rms_error(estimate: &[Se2], truth: &[Se2]) -> (f64, f64) {
    let n = estimate.len().min(truth.len()).max(1) as f64;
    let (mut sp, mut sr) = (0.0, 0.0);
    for (e, t) in estimate.iter().zip(truth) {
        sp += (e.translation.vector - t.translation.vector).norm_squared();
        sr += crate::se2::wrap_angle(e.rotation.angle() - t.rotation.angle()).powi(2);
    }
    ((sp / n).sqrt(), (sr / n).sqrt())
}
