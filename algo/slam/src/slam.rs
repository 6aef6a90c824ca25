//! The SLAM facade: odometry and scans in, a pose graph, poses with covariances and maps
//! out.
//!
//! A scan becomes a node when the odometry has moved `node_distance` or turned
//! `node_angle` since the last node (the first scan always does). Its edge to the previous
//! node comes from ICP of the scan against a local submap (the last `submap_nodes` nodes'
//! points in the previous node's frame), started at and regularised by the wheel odometry:
//! the MAP estimate of the relative pose, with information `H_icp + Omega_odom`, so a
//! corridor (no information along it) falls back on the odometry there.
//!
//! Incremental strategy: without loop closures the graph is a chain, whose estimate (the
//! composed edges) is already optimal, so nothing is solved; after a closure, the whole
//! graph is optimised by Levenberg-Marquardt warm-started from the current estimate (a few
//! iterations: the new closure is the only disagreement). Closures are searched at every
//! new node (see `loop_closure.rs`).
//!
//! Time going back (a bag loop, a simulation reset) clears everything and is reported;
//! an odometry step longer than `max_odometry_jump` or turning more than
//! `max_odometry_turn` is a jump: it is reported, not applied, and the next edge relies on
//! scan matching with a weak odometry prior.

use std::collections::VecDeque;

use nalgebra::{Matrix3, Point2};

use crate::error::{check, positive, Result, SlamError};
use crate::graph::{EdgeKind, NodeId, OdometryNoiseModel, PoseGraph};
use crate::icp::{match_scan, IcpConfig, Reference};
use crate::loop_closure::{
    gate_statistic, predicted_relative, verify_closure, LoopClosureConfig, Rejection, Verdict,
};
use crate::occupancy::{MapConfig, OccupancyGrid};
use crate::optimize::OptimizerConfig;
use crate::scan::{scan_points, thin, KeyScan, ScanGeometry};
use crate::se2::{is_finite, pose, to_vector, Se2};

/// SLAM settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlamConfig {
    /// Distance travelled that makes a new node (m); 0.3.
    pub node_distance: f64,
    /// Rotation that makes a new node (rad); 0.3.
    pub node_angle: f64,
    /// The laser in the base frame; identity (the simulator's is 0.1 m ahead: set it).
    pub base_from_laser: Se2,
    /// Readings below this are invalid (m); 0.05.
    pub range_min: f64,
    /// Readings at or beyond this count as no return, whatever a scan's `range_max` says
    /// (m); 50, beyond every laser of the stack: a scan claiming kilometres would otherwise
    /// size the map by its readings (and one such scan in the graph stops every render).
    pub range_limit: f64,
    /// Spacing of the points kept for matching (m); 0.03.
    pub point_spacing: f64,
    /// Nodes in the odometry submap; 5.
    pub submap_nodes: usize,
    /// Least inlier ratio for a laser-odometry match to be used; 0.4.
    pub min_odometry_inlier_ratio: f64,
    /// Wheel odometry noise.
    pub odometry_noise: OdometryNoiseModel,
    /// Scan matching for laser odometry.
    pub icp: IcpConfig,
    /// Loop closure.
    pub loop_closure: LoopClosureConfig,
    /// Optimisation after a closure (warm start).
    pub optimizer: OptimizerConfig,
    /// Largest odometry step between two readings before it is a jump (m); 0.5.
    pub max_odometry_jump: f64,
    /// Largest odometry turn between two readings before it is a jump (rad); 1.0.
    pub max_odometry_turn: f64,
    /// Initial pose of the first node (`map_from_base`); identity.
    pub initial_pose: Se2,
}

impl Default for SlamConfig {
    fn default() -> Self {
        SlamConfig {
            node_distance: 0.3,
            node_angle: 0.3,
            base_from_laser: Se2::identity(),
            range_min: 0.05,
            range_limit: 50.0,
            point_spacing: 0.03,
            submap_nodes: 5,
            min_odometry_inlier_ratio: 0.4,
            odometry_noise: OdometryNoiseModel::default(),
            icp: IcpConfig::default(),
            loop_closure: LoopClosureConfig::default(),
            optimizer: OptimizerConfig {
                max_iterations: 10,
                ..OptimizerConfig::default()
            },
            max_odometry_jump: 0.5,
            max_odometry_turn: 1.0,
            initial_pose: Se2::identity(),
        }
    }
}

impl SlamConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        positive("node_distance", self.node_distance)?;
        positive("node_angle", self.node_angle)?;
        check(is_finite(&self.base_from_laser), "base_from_laser", || {
            "must be finite".into()
        })?;
        check(is_finite(&self.initial_pose), "initial_pose", || {
            "must be finite".into()
        })?;
        check(
            self.range_min.is_finite() && self.range_min >= 0.0,
            "range_min",
            || "must be >= 0".into(),
        )?;
        check(
            self.range_limit.is_finite() && self.range_limit > self.range_min,
            "range_limit",
            || {
                format!(
                    "must be finite and above range_min, got {}",
                    self.range_limit
                )
            },
        )?;
        positive("point_spacing", self.point_spacing)?;
        check(self.submap_nodes >= 1, "submap_nodes", || {
            "must be >= 1".into()
        })?;
        check(
            (0.0..=1.0).contains(&self.min_odometry_inlier_ratio),
            "min_odometry_inlier_ratio",
            || "must be in [0, 1]".into(),
        )?;
        positive("max_odometry_jump", self.max_odometry_jump)?;
        positive("max_odometry_turn", self.max_odometry_turn)?;
        self.odometry_noise.validate()?;
        self.icp.validate()?;
        self.loop_closure.validate()?;
        self.optimizer.validate()
    }
}

/// A pose with its covariance ((x, y, theta), map frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEstimate {
    /// `map_from_base`.
    pub map_from_base: Se2,
    /// Covariance of (x, y, theta).
    pub covariance: Matrix3<f64>,
}

/// What [`Slam::add_odometry`] noticed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OdometryReport {
    /// Time went back: everything was cleared.
    pub reset: bool,
    /// The step was a jump (m, rad): not applied.
    pub jump: Option<(f64, f64)>,
    /// Older than the newest reading (out of order): ignored.
    pub late: bool,
    /// The first odometry after a resume from a state file (`Slam::from_state`): `true`
    /// when it continued the saved session's time (its motion since was applied), `false`
    /// for a new session (the robot was placed at the first node).
    pub resumed: Option<bool>,
}

/// An accepted loop closure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureReport {
    /// The earlier node.
    pub from: NodeId,
    /// The new node.
    pub to: NodeId,
    /// Consistency chi2 of the match with the prediction.
    pub chi2: f64,
    /// Inlier ratio of the match.
    pub inlier_ratio: f64,
}

/// What [`Slam::add_scan`] did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScanReport {
    /// Time went back: everything was cleared before this scan.
    pub reset: bool,
    /// The node added for this scan, if any.
    pub node: Option<NodeId>,
    /// Whether laser odometry was used for the new node (false: wheel odometry only).
    pub matched: bool,
    /// Translation degeneracy of the laser-odometry match (0 = corridor).
    pub degeneracy: Option<f64>,
    /// The closure accepted, if any.
    pub closure: Option<ClosureReport>,
    /// Candidates refused, with the reason.
    pub rejected: Vec<(NodeId, Rejection)>,
}

/// Where a SLAM loaded from a state file stands (`persist.rs`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Resume {
    /// Loaded; the next reading decides how the session continues.
    Pending,
    /// A new session: the next odometry places the robot at the first node.
    Rebase,
    /// The same session: the next odometry step is real motion, not a jump.
    Continue,
}

/// Graph SLAM for one robot.
#[derive(Debug, Clone)]
pub struct Slam {
    pub(crate) config: SlamConfig,
    pub(crate) graph: PoseGraph,
    pub(crate) scans: Vec<KeyScan>,
    /// Odometry (`odom_from_base`, jumps removed) at each node.
    pub(crate) node_odometry: Vec<Option<Se2>>,
    /// Recent (time, odometry with jumps removed).
    pub(crate) odometry: VecDeque<(f64, Se2)>,
    /// `corrected = correction * raw`: accumulates removed jumps.
    pub(crate) correction: Se2,
    pub(crate) last_raw: Option<Se2>,
    pub(crate) last_time: f64,
    pub(crate) beams: Option<usize>,
    pub(crate) jump_pending: bool,
    /// Set by `from_state` until the first readings after it.
    pub(crate) resume: Option<Resume>,
}

impl Slam {
    /// A SLAM with `config` (validated).
    pub fn new(config: SlamConfig) -> Result<Slam> {
        config.validate()?;
        Ok(Slam {
            config,
            graph: PoseGraph::new(),
            scans: Vec::new(),
            node_odometry: Vec::new(),
            odometry: VecDeque::new(),
            correction: Se2::identity(),
            last_raw: None,
            last_time: f64::NEG_INFINITY,
            beams: None,
            jump_pending: false,
            resume: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SlamConfig {
        &self.config
    }

    /// Clears the graph, scans and odometry (the configuration stays).
    pub fn reset(&mut self) {
        *self = Slam::new(self.config).expect("validated config");
    }

    fn check_time(&mut self, t: f64) -> Result<bool> {
        /// A step back in time larger than this (s) is a reset.
        const RESET_STEP_BACK: f64 = 1.0;
        if !t.is_finite() {
            return Err(SlamError::NotFinite {
                what: "time".into(),
            });
        }
        if self.resume == Some(Resume::Pending) {
            // The first reading after a resume: the saved map is kept either way.
            if t < self.last_time - RESET_STEP_BACK {
                self.resume = Some(Resume::Rebase);
                self.odometry.clear();
                self.last_time = t;
            } else {
                self.resume = Some(Resume::Continue);
                self.last_time = self.last_time.max(t);
            }
            return Ok(false);
        }
        // Over DDS, scans and odometry travel on separate topics and arrive slightly out
        // of order: only a step back of more than RESET_STEP_BACK is a reset (a simulator
        // reset or a bag loop); smaller ones are late messages.
        if t < self.last_time - RESET_STEP_BACK {
            self.reset();
            self.last_time = t;
            return Ok(true);
        }
        self.last_time = self.last_time.max(t);
        Ok(false)
    }

    /// Adds a wheel-odometry reading (`odom_from_base`) at time `t` (s).
    pub fn add_odometry(&mut self, t: f64, odom_from_base: &Se2) -> Result<OdometryReport> {
        if !is_finite(odom_from_base) {
            return Err(SlamError::NotFinite {
                what: "odometry pose".into(),
            });
        }
        let mut report = OdometryReport {
            reset: self.check_time(t)?,
            jump: None,
            late: false,
            resumed: None,
        };
        // A late reading (older than the newest kept): the history already covers it.
        if self.odometry.back().is_some_and(|(last, _)| t <= *last) {
            report.late = true;
            return Ok(report);
        }
        let resume = self.resume.take();
        if resume == Some(Resume::Rebase) {
            // A new session over a saved map: the robot starts where the map's first node
            // is (slam_toolbox's "start at dock"). The corrected odometry is set so that
            // the next node's estimate is that pose; a weak odometry prior lets scan
            // matching and loop closure place it.
            report.resumed = Some(false);
            if let Some(last) = self.graph.len().checked_sub(1) {
                if let Some(at_last) = self.node_odometry[last] {
                    let dock = at_last * self.graph.poses()[last].inverse() * self.graph.poses()[0];
                    self.correction = dock * odom_from_base.inverse();
                }
            }
            self.jump_pending = true;
        } else if resume == Some(Resume::Continue) {
            // The same odometry frame: the motion while the node was down is real.
            report.resumed = Some(true);
        } else if let Some(last) = self.last_raw {
            let step = last.inverse() * odom_from_base;
            let (d, a) = (step.translation.vector.norm(), step.rotation.angle().abs());
            if d > self.config.max_odometry_jump || a > self.config.max_odometry_turn {
                report.jump = Some((d, a));
                // Keep the corrected odometry continuous: correction * new = correction * last.
                self.correction = self.correction * last * odom_from_base.inverse();
                self.jump_pending = true;
            }
        }
        self.last_raw = Some(*odom_from_base);
        self.odometry
            .push_back((t, self.correction * odom_from_base));
        while self.odometry.len() > 400 {
            self.odometry.pop_front();
        }
        Ok(report)
    }

    /// Odometry (jumps removed) interpolated at time `t`.
    fn odometry_at(&self, t: f64) -> Option<Se2> {
        let (first, last) = (self.odometry.front()?, self.odometry.back()?);
        if t <= first.0 {
            return Some(first.1);
        }
        if t >= last.0 {
            return Some(last.1);
        }
        let k = self.odometry.partition_point(|(s, _)| *s <= t);
        let (t0, p0) = self.odometry[k - 1];
        let (t1, p1) = self.odometry[k];
        let f = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        let d = p0.inverse() * p1;
        let v = to_vector(&d) * f;
        Some(p0 * pose(v.x, v.y, v.z))
    }

    /// Adds a laser scan taken at time `t` (ranges in m: +inf = no return, NaN = invalid).
    pub fn add_scan(
        &mut self,
        t: f64,
        ranges: &[f32],
        angle_min: f64,
        angle_increment: f64,
        range_max: f64,
    ) -> Result<ScanReport> {
        let geometry = ScanGeometry {
            angle_min,
            angle_increment,
            range_max: range_max.min(self.config.range_limit),
            range_min: self.config.range_min,
        };
        geometry.validate()?;
        if ranges.is_empty() {
            return Err(SlamError::BadScan("no beams".into()));
        }
        if let Some(b) = self.beams {
            if b != ranges.len() {
                return Err(SlamError::BeamCount {
                    expected: b,
                    got: ranges.len(),
                });
            }
        }
        let mut report = ScanReport {
            reset: self.check_time(t)?,
            ..ScanReport::default()
        };
        if self.resume == Some(Resume::Rebase) {
            // A new session's first scan before its first odometry: the robot's pose in
            // the saved map is not known yet.
            return Ok(report);
        }
        self.beams = Some(ranges.len());
        let odom = self.odometry_at(t);
        let Some(last) = self.graph.len().checked_sub(1) else {
            let id = self.graph.add_node(self.config.initial_pose)?;
            self.graph.set_fixed(id, true)?;
            self.push_scan(ranges, geometry, odom);
            report.node = Some(id);
            return Ok(report);
        };
        let delta = match (self.node_odometry[last], odom) {
            (Some(a), Some(b)) => a.inverse() * b,
            _ => Se2::identity(),
        };
        let moved = delta.translation.vector.norm() >= self.config.node_distance
            || delta.rotation.angle().abs() >= self.config.node_angle;
        let have_odometry = odom.is_some() && self.node_odometry[last].is_some();
        if have_odometry && !moved && !self.jump_pending {
            return Ok(report);
        }
        let mut odom_info = self.config.odometry_noise.information(&delta);
        if self.jump_pending || !have_odometry {
            odom_info /= 1e4; // a weak prior: trust the scan matcher
        }
        self.jump_pending = false;
        let points = thin(
            &scan_points(ranges, &geometry, &self.config.base_from_laser),
            self.config.point_spacing,
        );
        let mut measurement = delta;
        let mut information = odom_info;
        if let Ok(reference) = self.submap(
            (last + 1).saturating_sub(self.config.submap_nodes),
            last,
            last,
        ) {
            if let Ok(m) = match_scan(
                &reference,
                &points,
                &delta,
                Some((&delta, &odom_info)),
                &self.config.icp,
            ) {
                report.degeneracy = Some(m.degeneracy);
                if m.inlier_ratio >= self.config.min_odometry_inlier_ratio {
                    measurement = m.reference_from_scan;
                    information = m.information + odom_info;
                    information = (information + information.transpose()) * 0.5;
                    report.matched = true;
                }
            }
        }
        let estimate = self.graph.poses()[last] * measurement;
        let id = self.graph.add_node(estimate)?;
        self.graph
            .add_edge(last, id, measurement, information, EdgeKind::Odometry)?;
        self.scans.push(KeyScan {
            ranges: ranges.to_vec(),
            geometry,
            points,
        });
        self.node_odometry.push(odom);
        report.node = Some(id);
        if self.config.loop_closure.enabled {
            self.close_loops(id, &mut report)?;
        }
        Ok(report)
    }

    fn push_scan(&mut self, ranges: &[f32], geometry: ScanGeometry, odom: Option<Se2>) {
        let points = thin(
            &scan_points(ranges, &geometry, &self.config.base_from_laser),
            self.config.point_spacing,
        );
        self.scans.push(KeyScan {
            ranges: ranges.to_vec(),
            geometry,
            points,
        });
        self.node_odometry.push(odom);
    }

    /// A reference of nodes `lo..=hi` (clamped to the graph) in `frame`'s frame.
    fn submap(&self, lo: NodeId, hi: NodeId, frame: NodeId) -> Result<Reference> {
        let hi = hi.min(self.graph.len() - 1);
        let center = frame;
        let inv = self.graph.poses()[center].inverse();
        let mut pts: Vec<Point2<f64>> = Vec::new();
        for k in lo..=hi {
            let t = inv * self.graph.poses()[k];
            pts.extend(self.scans[k].points.iter().map(|p| t * p));
        }
        Reference::new(&pts, &self.config.icp)
    }

    fn close_loops(&mut self, i: NodeId, report: &mut ScanReport) -> Result<()> {
        let lc = self.config.loop_closure;
        if i < lc.min_separation {
            return Ok(());
        }
        let pi = self.graph.poses()[i];
        let cov_i = self.graph.marginal(i)?;
        let reach = lc.search_radius + 3.0 * cov_i.fixed_view::<2, 2>(0, 0).trace().sqrt() + 0.5;
        let mut near: Vec<(f64, NodeId)> = (0..=i - lc.min_separation)
            .filter_map(|j| {
                let d = (self.graph.poses()[j].translation.vector - pi.translation.vector).norm();
                (d < reach).then_some((d, j))
            })
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        near.truncate(4 * lc.max_candidates);
        let mut gated = Vec::new();
        for &(_, j) in &near {
            let joint = self.graph.joint_marginal(&[j, i])?;
            let (z, cov) = predicted_relative(&self.graph.poses()[j], &pi, &joint);
            let g = gate_statistic(&z, &cov, lc.search_radius);
            if g < lc.gate_chi2 {
                gated.push((z.translation.vector.norm(), j, z, cov));
            }
        }
        gated.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, j, z, cov) in gated.into_iter().take(lc.max_candidates) {
            let Ok(reference) = self.submap(
                j.saturating_sub(lc.submap_half_width),
                j + lc.submap_half_width,
                j,
            ) else {
                continue;
            };
            match verify_closure(&reference, &self.scans[i].points, &z, &cov, &lc)? {
                Verdict::Accepted(m, chi2) => {
                    // The covariance the consistency test used: match plus the drift floor.
                    let (ft, fr) = lc.consistency_floor;
                    let floor =
                        Matrix3::from_diagonal(&nalgebra::Vector3::new(ft * ft, ft * ft, fr * fr));
                    let c = m.covariance + floor;
                    let info = c.try_inverse().unwrap_or(m.information);
                    let info = (info + info.transpose()) * 0.5;
                    self.graph.add_edge(
                        j,
                        i,
                        m.reference_from_scan,
                        info,
                        EdgeKind::LoopClosure,
                    )?;
                    self.graph.optimize(&self.config.optimizer)?;
                    report.closure = Some(ClosureReport {
                        from: j,
                        to: i,
                        chi2,
                        inlier_ratio: m.inlier_ratio,
                    });
                    return Ok(());
                }
                Verdict::Rejected(why, _) => report.rejected.push((j, why)),
            }
        }
        Ok(())
    }

    /// The current pose (last node composed with the odometry since) and its covariance
    /// (the node's marginal plus the odometry noise since, to first order); `None` before
    /// the first scan.
    pub fn pose(&mut self) -> Result<Option<PoseEstimate>> {
        let Some(last) = self.graph.len().checked_sub(1) else {
            return Ok(None);
        };
        let node = self.graph.poses()[last];
        let delta = match (self.node_odometry[last], self.odometry.back()) {
            (Some(a), Some(&(_, b))) => a.inverse() * b,
            _ => Se2::identity(),
        };
        let sigma = self.graph.marginal(last)?;
        let th = node.rotation.angle();
        let (s, c) = th.sin_cos();
        let (dx, dy) = (delta.translation.x, delta.translation.y);
        // x' = x + R(th) d, th' = th + dth.
        let jx = Matrix3::new(
            1.0,
            0.0,
            -s * dx - c * dy,
            0.0,
            1.0,
            c * dx - s * dy,
            0.0,
            0.0,
            1.0,
        );
        let jd = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
        let covariance = jx * sigma * jx.transpose()
            + jd * self.config.odometry_noise.covariance(&delta) * jd.transpose();
        Ok(Some(PoseEstimate {
            map_from_base: node * delta,
            covariance,
        }))
    }

    /// `map_from_odom` for the tf tree: the current pose times the inverse raw odometry.
    pub fn map_from_odom(&mut self) -> Result<Option<Se2>> {
        let Some(p) = self.pose()? else {
            return Ok(None);
        };
        Ok(Some(match self.last_raw {
            Some(raw) => p.map_from_base * raw.inverse(),
            None => p.map_from_base,
        }))
    }

    /// Time of the newest reading (s); None before the first.
    pub fn time(&self) -> Option<f64> {
        self.last_time.is_finite().then_some(self.last_time)
    }

    /// The pose graph (nodes = key scans, edges, estimates).
    pub fn graph(&self) -> &PoseGraph {
        &self.graph
    }

    /// The pose graph, mutable (for marginal queries, which cache a factorization).
    pub fn graph_mut(&mut self) -> &mut PoseGraph {
        &mut self.graph
    }

    /// The key scans, by node.
    pub fn key_scans(&self) -> &[KeyScan] {
        &self.scans
    }

    /// The marginal covariance of a node.
    pub fn marginal(&mut self, node: NodeId) -> Result<Matrix3<f64>> {
        self.graph.marginal(node)
    }

    /// Renders the occupancy grid from the optimised poses.
    pub fn map(&self, config: &MapConfig) -> Result<OccupancyGrid> {
        let scans: Vec<&KeyScan> = self.scans.iter().collect();
        OccupancyGrid::render(
            &scans,
            self.graph.poses(),
            &self.config.base_from_laser,
            config,
        )
    }
}
