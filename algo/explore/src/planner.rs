//! The exploration planner facade: map, pose estimate and SLAM graph in; ranked candidate
//! actions, the best one and a status out. Also replanning, blacklisting of failed goals
//! and the next-best action after an early failure.

use multibot_slam::Se2;
use nalgebra::Matrix3;

use crate::costmap::{Costmap, CostmapConfig, DistanceField};
use crate::error::{check, ExploreError, Result};
use crate::frontier::{frontier_regions, region_goal, FrontierConfig};
use crate::grid::{CellState, CellThresholds, ProbabilityGrid};
use crate::predict::{interpolate, predict, Prediction, PredictionConfig, SlamNode};
use crate::sensor::SensorModel;
use crate::utility::{evaluate, Scratch, SigmaMode, Utility};

/// All planner settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// The utility; default the proposed one with A-opt on the full covariance (the
    /// paper's best).
    pub utility: Utility,
    /// Free / occupied thresholds.
    pub thresholds: CellThresholds,
    /// Frontier extraction.
    pub frontier: FrontierConfig,
    /// Planning grid.
    pub costmap: CostmapConfig,
    /// Predicted sensor.
    pub sensor: SensorModel,
    /// Covariance prediction.
    pub prediction: PredictionConfig,
    /// p used for never-seen cells (p = 0.5) in the Renyi term; 0.45 (a weakly
    /// informative, free-leaning prior; exactly 0.5 makes eq. 11 zero for every alpha).
    pub unknown_prior: f64,
    /// How the predicted sigma gives alpha; `predicted` (the paper's). The others are for
    /// the explore bench's ablations.
    pub sigma_mode: SigmaMode,
    /// Radius blacklisted around a failed goal (m); 0.75.
    pub blacklist_radius: f64,
    /// Most candidates evaluated, nearest by path cost first; 12 (bounds the cycle time).
    pub max_candidates: usize,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            utility: Utility::Renyi {
                criterion: crate::entropy::Optimality::A,
                mode: crate::utility::CovarianceMode::Full,
            },
            thresholds: CellThresholds::default(),
            frontier: FrontierConfig::default(),
            costmap: CostmapConfig::default(),
            sensor: SensorModel::default(),
            prediction: PredictionConfig::default(),
            unknown_prior: 0.45,
            sigma_mode: SigmaMode::Predicted,
            blacklist_radius: 0.75,
            max_candidates: 12,
        }
    }
}

impl PlannerConfig {
    /// Validates every part, naming the bad parameter.
    pub fn validate(&self) -> Result<()> {
        self.thresholds.validate()?;
        self.frontier.validate()?;
        self.costmap.validate()?;
        self.sensor.validate()?;
        self.prediction.validate()?;
        check(
            self.unknown_prior > 0.0 && self.unknown_prior < 1.0,
            "unknown_prior",
            || format!("must be in (0, 1), got {}", self.unknown_prior),
        )?;
        self.sigma_mode.validate()?;
        crate::error::positive("blacklist_radius", self.blacklist_radius)?;
        check(self.max_candidates >= 1, "max_candidates", || {
            "must be at least 1".into()
        })?;
        Ok(())
    }
}

/// The robot's pose estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotEstimate {
    /// `map_from_base`.
    pub pose: Se2,
    /// Covariance of (x, y, theta).
    pub covariance: Matrix3<f64>,
}

/// An existing SLAM node (pose and marginal covariance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeEstimate {
    /// Optimised `map_from_node`.
    pub pose: Se2,
    /// Marginal covariance.
    pub covariance: Matrix3<f64>,
}

/// One candidate action.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Goal (m, cell centre).
    pub goal: (f64, f64),
    /// Frontier cells of its region.
    pub region_cells: usize,
    /// Centres of those cells (m): a later plan's candidate for the same frontier is the
    /// one that shares cells with it, however far its goal moved as the frontier shrank.
    pub frontier: Vec<(f64, f64)>,
    /// Waypoints (m, cell centres) from the robot's cell to the goal.
    pub path: Vec<(f64, f64)>,
    /// Path length (m).
    pub length: f64,
    /// Utility (higher is better).
    pub utility: f64,
    /// Shannon sum of the cells it would see (bits).
    pub shannon: f64,
    /// sigma of the predicted covariance (Renyi utilities).
    pub sigma: Option<f64>,
    /// alpha = 1 + 1/sigma (Renyi utilities).
    pub alpha: Option<f64>,
    /// Potential loop closures in the prediction.
    pub closures: usize,
    /// Teammates nearer to its goal than this robot along their paths on the same map
    /// (0: the goal lies in this robot's share of the frontier; see [`Planner::plan_team`]).
    pub nearer_teammates: usize,
}

/// What the planner concluded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Candidates exist; execute `best`.
    Exploring,
    /// No frontier left: exploration is complete.
    Done,
    /// Frontiers exist but none is reachable (or all are blacklisted).
    NoReachableFrontier,
    /// The robot's cell is occupied.
    RobotInObstacle,
    /// The robot lies outside the map.
    RobotOutsideMap,
    /// The map has no free cell (empty or all unknown).
    EmptyMap,
}

/// A planning cycle's result.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanResult {
    /// The conclusion.
    pub status: Status,
    /// Candidates, best first.
    pub candidates: Vec<Candidate>,
    /// Frontier regions found (before reachability and blacklist).
    pub regions: usize,
}

impl PlanResult {
    /// The best candidate, if exploring.
    pub fn best(&self) -> Option<&Candidate> {
        self.candidates.first()
    }
}

/// The planner (holds the blacklist and scratch space).
#[derive(Debug, Clone)]
pub struct Planner {
    config: PlannerConfig,
    blacklist: Vec<(f64, f64)>,
    scratch: Scratch,
}

impl Planner {
    /// A planner with a validated configuration.
    pub fn new(config: PlannerConfig) -> Result<Planner> {
        config.validate()?;
        Ok(Planner {
            config,
            blacklist: vec![],
            scratch: Scratch::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// Changes the utility.
    pub fn set_utility(&mut self, utility: Utility) {
        self.config.utility = utility;
    }

    /// Blacklisted goals (m).
    pub fn blacklist(&self) -> &[(f64, f64)] {
        &self.blacklist
    }

    /// Blacklists the neighbourhood of `goal`.
    pub fn blacklist_goal(&mut self, goal: (f64, f64)) {
        self.blacklist.push(goal);
    }

    /// The robot is at `position`: blacklisted goals within the radius were shown
    /// accessible and are released.
    pub fn notify_position(&mut self, position: (f64, f64)) {
        let r = self.config.blacklist_radius;
        self.blacklist
            .retain(|g| (g.0 - position.0).hypot(g.1 - position.1) > r);
    }

    fn blacklisted(&self, p: (f64, f64)) -> bool {
        let r = self.config.blacklist_radius;
        self.blacklist
            .iter()
            .any(|g| (g.0 - p.0).hypot(g.1 - p.1) <= r)
    }

    /// After candidate `failed` of `plan` failed early: blacklists its goal and returns the
    /// next candidate (in rank order, after `failed`) whose goal is not blacklisted,
    /// without recomputing the set.
    pub fn next_best<'a>(&mut self, plan: &'a PlanResult, failed: usize) -> Option<&'a Candidate> {
        let goal = plan.candidates.get(failed)?.goal;
        self.blacklist_goal(goal);
        plan.candidates[failed + 1..]
            .iter()
            .find(|c| !self.blacklisted(c.goal))
    }

    /// The index of the first waypoint of `path` that is no longer passable on `grid` for
    /// a robot at `robot` (m): occupied or within the inflation radius of an occupied cell
    /// (waypoints within `start_free_radius` of the robot are not checked). Cheap: only the
    /// discs around the waypoints are read.
    pub fn first_blocked(
        &self,
        grid: &ProbabilityGrid,
        robot: (f64, f64),
        path: &[(f64, f64)],
    ) -> Option<usize> {
        let t = &self.config.thresholds;
        let c = &self.config.costmap;
        let r = c.inflation_radius / grid.resolution();
        let ri = r.floor() as i64;
        path.iter().position(|&(x, y)| {
            if (x - robot.0).hypot(y - robot.1) <= c.start_free_radius {
                return false;
            }
            let (cx, cy) = grid.cell_of(x, y);
            (-ri..=ri).any(|dy| {
                (-ri..=ri).any(|dx| {
                    ((dx * dx + dy * dy) as f64) <= r * r
                        && grid.state(cx + dx, cy + dy, t) == CellState::Occupied
                })
            })
        })
    }

    /// A fresh A* plan from `robot` to `goal` (m) on the current map; `None` if no path.
    pub fn replan(
        &self,
        grid: &ProbabilityGrid,
        robot: (f64, f64),
        goal: (f64, f64),
    ) -> Option<Vec<(f64, f64)>> {
        let s = grid.cell_of(robot.0, robot.1);
        let cm = Costmap::build(grid, &self.config.thresholds, &self.config.costmap, s);
        let g = grid.cell_of(goal.0, goal.1);
        cm.astar(s, g)
            .map(|p| p.into_iter().map(|c| grid.center_of(c.0, c.1)).collect())
    }

    /// One planning cycle. Errors only on invalid input (NaN pose, bad covariance).
    pub fn plan(
        &mut self,
        grid: &ProbabilityGrid,
        robot: &RobotEstimate,
        nodes: &[NodeEstimate],
    ) -> Result<PlanResult> {
        self.plan_claimed(grid, robot, nodes, &[])
    }

    /// One planning cycle with the teammates' targets `claims` (m): what the sensor sees
    /// all round from them counts as seen already, so a candidate's information is only
    /// what no teammate is about to reveal (the coordinated exploration of Burgard, Moors,
    /// Stachniss and Schneider, T-RO 2005: the discount applied to the paper's utilities).
    pub fn plan_claimed(
        &mut self,
        grid: &ProbabilityGrid,
        robot: &RobotEstimate,
        nodes: &[NodeEstimate],
        claims: &[(f64, f64)],
    ) -> Result<PlanResult> {
        self.plan_team(grid, robot, nodes, claims, &[])
    }

    /// [`Planner::plan_claimed`] that also counts, per candidate, the teammates at
    /// `teammates` (m, their current positions) whose path to its goal on the same map is
    /// shorter than this robot's: the division of the frontier into the robots' regions of
    /// MinPos (Bautin, Simonin and Charpillet, ICTAI 2012), a Voronoi partition by path
    /// distance. A teammate whose cell is blocked on the map (a robot's cell next to a
    /// wall lies in the inflation) starts from the nearest passable cell within
    /// `start_free_radius`; one with none, or outside the map, is nearer to nothing.
    pub fn plan_team(
        &mut self,
        grid: &ProbabilityGrid,
        robot: &RobotEstimate,
        nodes: &[NodeEstimate],
        claims: &[(f64, f64)],
        teammates: &[(f64, f64)],
    ) -> Result<PlanResult> {
        let sensor = self.config.sensor;
        let thresholds = self.config.thresholds;
        self.scratch.claim(grid, &thresholds, &sensor, claims);
        let t = self.config.thresholds;
        let (x, y) = (robot.pose.translation.x, robot.pose.translation.y);
        if !(x.is_finite() && y.is_finite() && robot.pose.rotation.angle().is_finite()) {
            return Err(ExploreError::NotFinite { what: "robot pose" });
        }
        if robot.covariance.iter().any(|v| !v.is_finite()) {
            return Err(ExploreError::NotFinite {
                what: "robot covariance",
            });
        }
        if robot.covariance.cholesky().is_none() {
            return Err(ExploreError::BadCovariance { what: "robot pose" });
        }
        let done = |status| PlanResult {
            status,
            candidates: vec![],
            regions: 0,
        };
        let rc = grid.cell_of(x, y);
        if !grid.contains(rc.0, rc.1) {
            return Ok(done(Status::RobotOutsideMap));
        }
        if grid.state(rc.0, rc.1, &t) == CellState::Occupied {
            return Ok(done(Status::RobotInObstacle));
        }
        let (free, _, _) = grid.counts(&t);
        if free == 0 {
            return Ok(done(Status::EmptyMap));
        }
        let regions = frontier_regions(grid, &t, self.config.frontier.min_cluster_cells);
        if regions.is_empty() {
            return Ok(done(Status::Done));
        }
        let cm = Costmap::build(grid, &t, &self.config.costmap, rc);
        let field = cm.dijkstra(rc);
        let reach = (self.config.costmap.start_free_radius / grid.resolution()).ceil() as i64;
        let team_fields: Vec<_> = teammates
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .filter_map(|&(tx, ty)| cm.nearest_passable(grid.cell_of(tx, ty), reach))
            .map(|c| cm.dijkstra(c))
            .collect();
        let mut goals = vec![];
        for r in &regions {
            if self.blacklisted(r.mean) {
                continue;
            }
            let clear = |x, y| cm.clear_of_walls(x, y);
            let Some(g) = region_goal(
                grid,
                r,
                &field,
                self.config.frontier.goal_search_radius,
                &clear,
            ) else {
                continue;
            };
            let gm = grid.center_of(g.0, g.1);
            if self.blacklisted(gm) || goals.iter().any(|&(q, _, _)| q == g) {
                continue;
            }
            goals.push((g, field.cost(g.0, g.1), r));
        }
        goals.sort_by(|a, b| a.1.total_cmp(&b.1));
        goals.truncate(self.config.max_candidates);
        if goals.is_empty() {
            return Ok(PlanResult {
                status: Status::NoReachableFrontier,
                candidates: vec![],
                regions: regions.len(),
            });
        }
        let slam_nodes = if self.config.utility.needs_prediction() {
            self.structure(grid, nodes)
        } else {
            vec![]
        };
        let mut candidates = vec![];
        for (g, _, region) in goals {
            let Some(cells_path) = field.path_to(g.0, g.1) else {
                continue;
            };
            let path: Vec<(f64, f64)> = cells_path
                .iter()
                .skip(1)
                .map(|c| grid.center_of(c.0, c.1))
                .collect();
            let mut length = 0.0;
            let mut prev = (x, y);
            for &p in &path {
                length += (p.0 - prev.0).hypot(p.1 - prev.1);
                prev = p;
            }
            let prediction = if self.config.utility.needs_prediction() {
                predict(
                    &robot.pose,
                    &robot.covariance,
                    &path,
                    &slam_nodes,
                    &self.config.prediction,
                )?
            } else {
                Prediction {
                    poses: interpolate(&robot.pose, &path, self.config.prediction.node_step),
                    marginals: vec![],
                    joint: nalgebra::DMatrix::zeros(0, 0),
                    closures: 0,
                }
            };
            let e = evaluate(
                &self.config.utility,
                grid,
                &t,
                &self.config.sensor,
                &prediction,
                length,
                self.config.unknown_prior,
                self.config.sigma_mode,
                &mut self.scratch,
            );
            candidates.push(Candidate {
                goal: grid.center_of(g.0, g.1),
                region_cells: region.cells.len(),
                frontier: region
                    .cells
                    .iter()
                    .map(|c| grid.center_of(c.0, c.1))
                    .collect(),
                path,
                length,
                utility: e.utility,
                shannon: e.shannon,
                sigma: e.sigma,
                alpha: e.alpha,
                closures: prediction.closures,
                nearer_teammates: nearer(&team_fields, g, field.cost(g.0, g.1)),
            });
        }
        candidates.sort_by(|a, b| {
            b.utility
                .total_cmp(&a.utility)
                .then(a.length.total_cmp(&b.length))
        });
        Ok(PlanResult {
            status: Status::Exploring,
            candidates,
            regions: regions.len(),
        })
    }
}

/// How many of the teammates' distance fields reach cell `g` for less than `mine`.
fn nearer(fields: &[DistanceField], g: (i64, i64), mine: f64) -> usize {
    fields.iter().filter(|f| f.cost(g.0, g.1) < mine).count()
}

impl Planner {
    /// SLAM nodes with their structure (occupied cells in a square of half-side
    /// `structure_radius` around them, by a summed-area table). Nodes with NaN are dropped.
    fn structure(&self, grid: &ProbabilityGrid, nodes: &[NodeEstimate]) -> Vec<SlamNode> {
        let (w, h) = (grid.width(), grid.height());
        let mut sat = vec![0u32; (w + 1) * (h + 1)];
        for iy in 0..h {
            for ix in 0..w {
                let occ = (grid.state(ix as i64, iy as i64, &self.config.thresholds)
                    == CellState::Occupied) as u32;
                sat[(iy + 1) * (w + 1) + ix + 1] =
                    occ + sat[iy * (w + 1) + ix + 1] + sat[(iy + 1) * (w + 1) + ix]
                        - sat[iy * (w + 1) + ix];
            }
        }
        let r = (self.config.prediction.structure_radius / grid.resolution()).ceil() as i64;
        nodes
            .iter()
            .filter(|n| {
                n.pose.translation.x.is_finite()
                    && n.pose.translation.y.is_finite()
                    && n.covariance.iter().all(|v| v.is_finite())
            })
            .map(|n| {
                let c = grid.cell_of(n.pose.translation.x, n.pose.translation.y);
                let x0 = (c.0 - r).clamp(0, w as i64) as usize;
                let x1 = (c.0 + r + 1).clamp(0, w as i64) as usize;
                let y0 = (c.1 - r).clamp(0, h as i64) as usize;
                let y1 = (c.1 + r + 1).clamp(0, h as i64) as usize;
                let s = sat[y1 * (w + 1) + x1] + sat[y0 * (w + 1) + x0]
                    - sat[y0 * (w + 1) + x1]
                    - sat[y1 * (w + 1) + x0];
                SlamNode {
                    pose: n.pose,
                    covariance: n.covariance,
                    structure: s as usize,
                }
            })
            .collect()
    }
}
