//! The exploration executive: when to plan, which action to run, and what to do when an
//! action fails. It wraps a [`Planner`] and is driven by the robot's position over time
//! (time is always an argument), so the in-process scenario and the ROS node share one
//! behaviour:
//!
//! - A planning cycle is due at the start, when the goal is reached (`goal_tolerance`),
//!   every `replan_period` while an action runs, and after a failure with no fallback.
//! - Between cycles, [`Executive::check_path`] replans the current goal with A* when the
//!   rest of the path became blocked on the new map (a cycle is due if no path is left).
//! - No progress (`progress_distance` less path still to go: the distance to the nearest
//!   waypoint ahead plus the path length from it) for `progress_timeout` is a failure: within `early_failure` of the action's start the next-best candidate of the
//!   same plan is taken (the failed goal blacklisted), later a fresh cycle runs with the
//!   goal blacklisted.
//! - A goal that was reached but whose frontier stays (cells the sensor cannot see from
//!   there: in its blind sector, below its minimum range, behind the robot's own body) would
//!   be chosen again at once, and the robot would stand on it for ever. Reached goals are
//!   remembered: a candidate within `goal_tolerance` of the robot (a no-op) is dropped, and
//!   one within `goal_tolerance` of a goal reached before is ranked after every other.
//! - Commitment (off by default): with `switch_margin` > 0 a periodic cycle keeps the
//!   current goal (its candidate: the one sharing the most frontier cells with the action's,
//!   else the one whose goal lies within `commit_radius` of it; none once the goal was
//!   reached) unless another candidate's utility beats it by `switch_margin` of its magnitude. Meant
//!   for goals of close utility in opposite directions that take turns every cycle (seen
//!   once in the main scenario: robot1 alternated between a goal 3 m south and one 11 m
//!   north for 80 s). Measured, it did not clearly help (nodes/explorer/README.md), so the default, 0, is the
//!   plain argmax of the papers.
//! - Team coordination: what the sensor would see from a teammate's current goal counts
//!   as seen (Burgard et al.'s discounting: a candidate is worth only what nobody else is
//!   about to reveal), and candidates whose goal lies within `team_radius` of a teammate's
//!   goal are ranked after all others (robots do not chase the same frontier unless
//!   nothing else is left). The frontier is also divided by the teammates' current
//!   positions (MinPos, Bautin et al. 2012): a candidate nearer, along the path on the same
//!   map, to a teammate than to this robot belongs to that teammate's region and ranks after
//!   this robot's own, so the robots fan out from a common start instead of taking turns
//!   in one doorway. Within each group the paper's utility keeps its order ([`deconflict`]).

use crate::error::{check, positive, Result};
use crate::grid::ProbabilityGrid;
use crate::planner::{Candidate, NodeEstimate, PlanResult, Planner, PlannerConfig, RobotEstimate};

/// Timing and tolerances of the executive.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExecutiveConfig {
    /// Seconds between planning cycles while an action runs; 8 (the map changes little in
    /// less at 0.4 m/s, and a cycle costs tens of milliseconds).
    pub replan_period: f64,
    /// Distance to the goal that counts as reached (m); 0.3 (the controller's arrival radius).
    pub goal_tolerance: f64,
    /// Getting this much closer to the goal along the path is progress (m); 0.2.
    pub progress_distance: f64,
    /// Seconds without progress that make a failure; 6.
    pub progress_timeout: f64,
    /// A failure within this many seconds of the action's start takes the next-best
    /// candidate of the same plan; 10.
    pub early_failure: f64,
    /// Goals within this distance of a teammate's goal are ranked last (m); 2.
    pub team_radius: f64,
    /// A candidate nearer to `n` teammates than to this robot (a teammate's region) is worth
    /// `region_weight^n` of its utility in the ranking ([`region_value`]); 0.5. 1 ignores the
    /// teammates' positions (the papers' order), near 0 is MinPos's strict division.
    pub region_weight: f64,
    /// A new cycle keeps the current goal unless another candidate's utility is higher by
    /// this share of the current one's magnitude; 0 (always the best: no commitment).
    pub switch_margin: f64,
    /// The candidate whose goal lies within this distance of the current goal continues
    /// it (frontier goals move as the map grows) (m); 1.0.
    pub commit_radius: f64,
    /// A cycle that goes back to a goal left for another at most this long ago (s) keeps it
    /// from then on, until it is reached, fails or a teammate claims it: two goals of close
    /// utility that take turns every cycle get neither (the robot turns back each time);
    /// 20 is two and a half cycles (A, B, A). 0 (default): off; measured, not yet a clear
    /// gain (nodes/explorer/README.md).
    pub return_window: f64,
}

impl Default for ExecutiveConfig {
    fn default() -> Self {
        ExecutiveConfig {
            replan_period: 8.0,
            goal_tolerance: 0.3,
            progress_distance: 0.2,
            progress_timeout: 6.0,
            early_failure: 10.0,
            team_radius: 2.0,
            region_weight: 0.5,
            switch_margin: 0.0,
            commit_radius: 1.0,
            return_window: 0.0,
        }
    }
}

impl ExecutiveConfig {
    /// Validates every field, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        positive("replan_period", self.replan_period)?;
        positive("goal_tolerance", self.goal_tolerance)?;
        positive("progress_distance", self.progress_distance)?;
        positive("progress_timeout", self.progress_timeout)?;
        positive("early_failure", self.early_failure)?;
        check(
            self.team_radius >= 0.0 && self.team_radius.is_finite(),
            "team_radius",
            || format!("must be finite and >= 0, got {}", self.team_radius),
        )?;
        check(
            self.region_weight > 0.0 && self.region_weight <= 1.0,
            "region_weight",
            || format!("must be in (0, 1], got {}", self.region_weight),
        )?;
        check(
            self.switch_margin >= 0.0 && self.switch_margin.is_finite(),
            "switch_margin",
            || format!("must be finite and >= 0, got {}", self.switch_margin),
        )?;
        check(
            self.commit_radius >= 0.0 && self.commit_radius.is_finite(),
            "commit_radius",
            || format!("must be finite and >= 0, got {}", self.commit_radius),
        )?;
        check(
            self.return_window >= 0.0 && self.return_window.is_finite(),
            "return_window",
            || format!("must be finite and >= 0, got {}", self.return_window),
        )?;
        Ok(())
    }
}

/// The action being executed.
#[derive(Debug, Clone, PartialEq)]
pub struct Action {
    /// Index of its candidate in the last plan.
    pub candidate: usize,
    /// Waypoints (m).
    pub path: Vec<(f64, f64)>,
    /// Goal (m).
    pub goal: (f64, f64),
    /// Increases every time the action (or its path) changes.
    pub version: u64,
}

/// (candidate index, waypoints, goal) of an action to start.
type NewAction = (usize, Vec<(f64, f64)>, (f64, f64));

/// What [`Executive::on_position`] concluded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// Nothing changed.
    Running,
    /// The goal was reached; a cycle is due.
    Reached,
    /// The action failed early; the next-best candidate now runs.
    NextBest,
    /// The action failed; a cycle is due (goal blacklisted).
    Failed,
}

/// The executive (see the module docs).
#[derive(Debug, Clone)]
pub struct Executive {
    planner: Planner,
    config: ExecutiveConfig,
    plan: Option<PlanResult>,
    action: Option<Action>,
    version: u64,
    action_start: f64,
    last_cycle: f64,
    best_dist: f64,
    best_dist_t: f64,
    /// Index of the waypoint the robot is nearest to (monotonic within an action).
    progress_index: usize,
    /// Path length from each waypoint of the action to its end (m).
    remaining: Vec<f64>,
    need_cycle: bool,
    /// The teammates' goals the current action was planned with (its claims are already
    /// discounted: announcing them again is no reason to replan).
    accounted: Vec<(f64, f64)>,
    failures: usize,
    cycles: usize,
    /// Goals reached (see the module docs); cleared by [`Executive::reset`].
    reached: Vec<(f64, f64)>,
    /// The frontier cells (m) of the current action's candidate ([`committed`]).
    frontier: Vec<(f64, f64)>,
    /// The current action's goal was reached (no commitment to it in the next cycle).
    arrived: bool,
    /// Goals left for another by a cycle within `return_window`: (when, its frontier cells,
    /// goal).
    left: Vec<Left>,
    /// The current action went back to a goal left lately: cycles keep it ([`committed`]
    /// with no margin) until it ends.
    kept: bool,
}

/// A goal a cycle left for another: when, its candidate's frontier cells, the goal.
type Left = (f64, Vec<(f64, f64)>, (f64, f64));

/// A teammate's goal within this distance of one already planned with is the same claim
/// (m): teammates re-announce, and replan to the same region, every few seconds.
const SAME_CLAIM: f64 = 0.75;

impl Executive {
    /// An executive with validated configurations.
    pub fn new(planner: PlannerConfig, config: ExecutiveConfig) -> Result<Executive> {
        config.validate()?;
        Ok(Executive {
            planner: Planner::new(planner)?,
            config,
            plan: None,
            action: None,
            version: 0,
            action_start: 0.0,
            last_cycle: f64::NEG_INFINITY,
            best_dist: f64::INFINITY,
            best_dist_t: 0.0,
            progress_index: 0,
            remaining: vec![],
            need_cycle: true,
            accounted: vec![],
            failures: 0,
            cycles: 0,
            reached: vec![],
            frontier: vec![],
            arrived: false,
            left: vec![],
            kept: false,
        })
    }

    /// The planner.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// The configuration.
    pub fn config(&self) -> &ExecutiveConfig {
        &self.config
    }

    /// The current action, if any.
    pub fn action(&self) -> Option<&Action> {
        self.action.as_ref()
    }

    /// The last planning cycle's result.
    pub fn last_plan(&self) -> Option<&PlanResult> {
        self.plan.as_ref()
    }

    /// Whether the current action went back to a goal left lately and is kept until it
    /// ends (see `return_window`).
    pub fn kept(&self) -> bool {
        self.kept
    }

    /// Actions abandoned so far.
    pub fn failures(&self) -> usize {
        self.failures
    }

    /// Planning cycles run so far.
    pub fn cycles(&self) -> usize {
        self.cycles
    }

    /// Forgets the plan and the action (a reset: time went back, the map restarted); the
    /// blacklist is kept only if `keep_blacklist`.
    pub fn reset(&mut self, keep_blacklist: bool) {
        let cfg = *self.planner.config();
        if !keep_blacklist {
            // Planner::new cannot fail on a configuration it already accepted.
            if let Ok(p) = Planner::new(cfg) {
                self.planner = p;
            }
        }
        self.plan = None;
        self.set_action(None, 0.0);
        self.last_cycle = f64::NEG_INFINITY;
        self.need_cycle = true;
        self.accounted.clear();
        self.reached.clear();
        self.frontier.clear();
        self.left.clear();
    }

    /// Goals reached so far whose candidates rank last (see the module docs).
    pub fn reached_goals(&self) -> &[(f64, f64)] {
        &self.reached
    }

    fn set_action(&mut self, action: Option<NewAction>, t: f64) {
        self.version += 1;
        self.arrived = false;
        self.kept = false;
        self.remaining = match &action {
            Some((_, path, _)) => {
                let mut r = vec![0.0; path.len()];
                for k in (0..path.len().saturating_sub(1)).rev() {
                    let (a, b) = (path[k], path[k + 1]);
                    r[k] = r[k + 1] + (b.0 - a.0).hypot(b.1 - a.1);
                }
                r
            }
            None => vec![],
        };
        self.action = action.map(|(candidate, path, goal)| Action {
            candidate,
            path,
            goal,
            version: self.version,
        });
        self.action_start = t;
        self.best_dist = f64::INFINITY;
        self.best_dist_t = t;
        self.progress_index = 0;
    }

    /// Distance still to go from `pos` along the action's path, by way of waypoint `i`
    /// (infinite without an action).
    fn path_distance(&self, i: usize, pos: (f64, f64)) -> f64 {
        let Some(a) = &self.action else {
            return f64::INFINITY;
        };
        let d = |p: &(f64, f64)| (p.0 - pos.0).hypot(p.1 - pos.1);
        match a.path.get(i) {
            Some(p) => d(p) + self.remaining.get(i).copied().unwrap_or(0.0),
            None => d(&a.goal),
        }
    }

    /// The robot is at `pos` (m) at time `t` (s): progress bookkeeping, failure handling.
    pub fn on_position(&mut self, t: f64, pos: (f64, f64)) -> Progress {
        self.planner.notify_position(pos);
        let Some(a) = &self.action else {
            return Progress::Running;
        };
        // Advance the progress index to the nearest waypoint ahead.
        let mut i = self.progress_index;
        let d = |p: &(f64, f64)| (p.0 - pos.0).hypot(p.1 - pos.1);
        while i + 1 < a.path.len() && d(&a.path[i + 1]) <= d(&a.path[i]) {
            i += 1;
        }
        self.progress_index = i;
        let (idx, goal) = (a.candidate, a.goal);
        if d(&goal) < self.config.goal_tolerance {
            self.need_cycle = true;
            // Nothing to commit to: the next cycle chooses afresh (a goal left before this
            // one was reached is no going back and forth).
            self.frontier.clear();
            self.left.clear();
            self.arrived = true;
            if !self.reached.contains(&goal) {
                self.reached.push(goal);
            }
            return Progress::Reached;
        }
        // Distance still to go along the path (a detour away from the goal is progress).
        let dist = self.path_distance(i, pos);
        if dist < self.best_dist - self.config.progress_distance {
            self.best_dist = dist;
            self.best_dist_t = t;
            return Progress::Running;
        }
        if t - self.best_dist_t <= self.config.progress_timeout {
            return Progress::Running;
        }
        self.failures += 1;
        if t - self.action_start < self.config.early_failure {
            let next = self.plan.as_ref().and_then(|p| {
                let c = self.planner.next_best(p, idx)?;
                let i = p.candidates.iter().position(|q| q.goal == c.goal)?;
                Some(((i, c.path.clone(), c.goal), c.frontier.clone()))
            });
            if let Some((n, frontier)) = next {
                self.frontier = frontier;
                self.set_action(Some(n), t);
                return Progress::NextBest;
            }
        } else {
            self.planner.blacklist_goal(goal);
        }
        self.set_action(None, t);
        self.need_cycle = true;
        Progress::Failed
    }

    /// A teammate announced `goal`. If it ranks above this robot (`ranks_above`: a fixed
    /// order, robot names) and the goal lies within `2 * team_radius` of our current goal,
    /// the region is left to it: a planning cycle is due now (which discounts what its goal
    /// will reveal). Robots that planned at the same moment (at the start, all of them) so
    /// do not both head for one room. A goal the current action was already planned with
    /// (within `SAME_CLAIM`, 0.75 m) changes nothing: the plan took it into account, and keeping
    /// a goal near it means nothing better was left (replanning on every re-announcement
    /// would restart the action, and its progress clock, for ever). Returns whether a
    /// cycle became due.
    pub fn on_teammate_goal(&mut self, goal: (f64, f64), ranks_above: bool) -> bool {
        let Some(a) = &self.action else { return false };
        let near = (a.goal.0 - goal.0).hypot(a.goal.1 - goal.1) <= 2.0 * self.config.team_radius;
        let known = self
            .accounted
            .iter()
            .any(|c| (c.0 - goal.0).hypot(c.1 - goal.1) <= SAME_CLAIM);
        if ranks_above && near && !known && !self.need_cycle {
            self.need_cycle = true;
            return true;
        }
        false
    }

    /// Whether a planning cycle is due at `t`.
    pub fn cycle_due(&self, t: f64) -> bool {
        self.need_cycle || t - self.last_cycle >= self.config.replan_period
    }

    /// Between cycles: if the rest of the current path is blocked on `grid`, replans the
    /// same goal (the action's version changes) or, with no path left, makes a cycle due.
    /// Returns whether the action changed or was dropped.
    pub fn check_path(&mut self, grid: &ProbabilityGrid, t: f64, pos: (f64, f64)) -> bool {
        let Some(a) = &self.action else { return false };
        let ahead = &a.path[self.progress_index.min(a.path.len())..];
        if self.planner.first_blocked(grid, pos, ahead).is_none() {
            return false;
        }
        let (idx, goal) = (a.candidate, a.goal);
        match self.planner.replan(grid, pos, goal) {
            Some(p) => {
                // Same goal, same clock for progress: a detour is not a new action. The
                // distance to go is measured on the new path from here (it may be metres
                // longer: following it is progress), with at least half the timeout to
                // start paying off.
                let (start, best_t) = (self.action_start, self.best_dist_t);
                let kept = self.kept;
                self.set_action(Some((idx, p, goal)), t);
                self.kept = kept;
                self.action_start = start;
                self.best_dist = self.path_distance(0, pos);
                self.best_dist_t = best_t.max(t - 0.5 * self.config.progress_timeout);
            }
            None => {
                self.set_action(None, t);
                self.need_cycle = true;
            }
        }
        true
    }

    /// One planning cycle at `t`: plans with what `teammate_goals` will reveal discounted
    /// and the frontier divided by the `teammate_positions` ([`Planner::plan_team`]),
    /// orders the candidates for the team ([`deconflict`]), and starts the best candidate
    /// (or no action). Errors only on invalid input.
    pub fn cycle(
        &mut self,
        t: f64,
        grid: &ProbabilityGrid,
        robot: &RobotEstimate,
        nodes: &[NodeEstimate],
        teammate_goals: &[(f64, f64)],
        teammate_positions: &[(f64, f64)],
    ) -> Result<&PlanResult> {
        let mut result =
            self.planner
                .plan_team(grid, robot, nodes, teammate_goals, teammate_positions)?;
        deconflict(
            &mut result.candidates,
            teammate_goals,
            self.config.team_radius,
            self.config.region_weight,
        );
        let here = (robot.pose.translation.x, robot.pose.translation.y);
        settle_reached(
            &mut result.candidates,
            here,
            &self.reached,
            self.config.goal_tolerance,
        );
        self.cycles += 1;
        self.last_cycle = t;
        self.need_cycle = false;
        self.accounted = teammate_goals.to_vec();
        let current = self
            .action
            .as_ref()
            .filter(|_| !self.arrived)
            .map(|a| a.goal);
        // A kept action (it went back to a goal left lately) is committed to whatever the
        // margin; otherwise the configured commitment, if any.
        let mut commitment = self.config;
        if self.kept {
            commitment.switch_margin = f64::INFINITY;
        }
        let keep = current.and_then(|goal| {
            committed(
                &result.candidates,
                goal,
                &self.frontier,
                teammate_goals,
                &commitment,
            )
        });
        let chosen = keep.unwrap_or(0);
        let kept = match (current, keep) {
            (Some(_), Some(_)) => self.kept,
            _ => {
                self.left.retain(|l| t - l.0 <= self.config.return_window);
                let back = self.config.return_window > 0.0
                    && self.left.iter().any(|(_, frontier, goal)| {
                        continuation(&result.candidates, *goal, frontier, &self.config)
                            == Some(chosen)
                    });
                // The current goal, left now for another (unless the chosen candidate
                // continues it after all: it fell out of the commitment's reach only).
                if let Some(goal) = current {
                    if continuation(&result.candidates, goal, &self.frontier, &self.config)
                        != Some(chosen)
                    {
                        self.left
                            .push((t, std::mem::take(&mut self.frontier), goal));
                    }
                }
                back
            }
        };
        self.frontier = result
            .candidates
            .get(chosen)
            .map(|c| c.frontier.clone())
            .unwrap_or_default();
        let best = result
            .candidates
            .get(chosen)
            .map(|c| (chosen, c.path.clone(), c.goal));
        self.set_action(best, t);
        self.kept = kept && self.action.is_some();
        Ok(self.plan.insert(result))
    }
}

/// The index of the candidate that continues the current action, if the cycle should keep
/// it (see the module docs): the candidate sharing the most cells with the action's
/// `frontier` (its region: the goal moves as the region shrinks or splits while the robot
/// sees into it), else the one whose goal lies within `commit_radius` of `goal`; not near a
/// teammate's goal (a claim there is a reason to leave it), and not beaten by the best
/// candidate by more than `switch_margin` of its utility's magnitude.
pub fn committed(
    candidates: &[Candidate],
    goal: (f64, f64),
    frontier: &[(f64, f64)],
    teammate_goals: &[(f64, f64)],
    config: &ExecutiveConfig,
) -> Option<usize> {
    let best = candidates.first()?;
    let i = continuation(candidates, goal, frontier, config)?;
    if i == 0 {
        return Some(0);
    }
    let c = &candidates[i];
    let claimed = teammate_goals
        .iter()
        .any(|g| (g.0 - c.goal.0).hypot(g.1 - c.goal.1) <= config.team_radius);
    let margin = config.switch_margin * c.utility.abs().max(1e-9);
    (!claimed && best.utility - c.utility <= margin).then_some(i)
}

/// The index of the candidate that continues the action to `goal` whose candidate had the
/// `frontier` cells: the one sharing the most of them, else the one whose goal lies within
/// `commit_radius` of `goal` (the nearest).
pub fn continuation(
    candidates: &[Candidate],
    goal: (f64, f64),
    frontier: &[(f64, f64)],
    config: &ExecutiveConfig,
) -> Option<usize> {
    // Cell centres lie on the map's lattice: millimetre keys match them exactly.
    let key = |p: &(f64, f64)| ((p.0 * 1e3).round() as i64, (p.1 * 1e3).round() as i64);
    let mine: std::collections::HashSet<(i64, i64)> = frontier.iter().map(key).collect();
    let shared = |c: &Candidate| c.frontier.iter().filter(|p| mine.contains(&key(p))).count();
    let by_frontier = candidates
        .iter()
        .enumerate()
        .map(|(i, c)| (shared(c), i))
        .filter(|&(n, _)| n > 0)
        .max_by_key(|&(n, i)| (n, std::cmp::Reverse(i)))
        .map(|(_, i)| i);
    let by_goal = || {
        candidates
            .iter()
            .enumerate()
            .filter(|(_, c)| (c.goal.0 - goal.0).hypot(c.goal.1 - goal.1) <= config.commit_radius)
            .min_by(|a, b| {
                let da = (a.1.goal.0 - goal.0).hypot(a.1.goal.1 - goal.1);
                let db = (b.1.goal.0 - goal.0).hypot(b.1.goal.1 - goal.1);
                da.total_cmp(&db)
            })
            .map(|(i, _)| i)
    };
    by_frontier.or_else(by_goal)
}

/// Candidates within `tolerance` of the robot at `here` are dropped (reached the moment they
/// start), unless nothing else is left; then those within `tolerance` of a `reached` goal go
/// last (stable: the order is kept within both groups).
pub fn settle_reached(
    candidates: &mut Vec<Candidate>,
    here: (f64, f64),
    reached: &[(f64, f64)],
    tolerance: f64,
) {
    let near = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1) < tolerance;
    if candidates.iter().any(|c| !near(c.goal, here)) {
        candidates.retain(|c| !near(c.goal, here));
    }
    if reached.is_empty() {
        return;
    }
    let (fresh, old): (Vec<Candidate>, Vec<Candidate>) = std::mem::take(candidates)
        .into_iter()
        .partition(|c| !reached.iter().any(|&g| near(c.goal, g)));
    candidates.extend(fresh);
    candidates.extend(old);
}

/// A candidate's utility for the team: worth `weight` of itself per teammate nearer to its
/// goal (a positive utility is multiplied by `weight^n`, a negative one, a cost such as the
/// nearest frontier's minus path length, divided by it).
pub fn region_value(utility: f64, nearer_teammates: usize, weight: f64) -> f64 {
    let f = weight.powi(nearer_teammates.min(i32::MAX as usize) as i32);
    if utility >= 0.0 {
        utility * f
    } else {
        utility / f
    }
}

/// The team's order: first the candidates farther than `radius` from every teammate goal,
/// then the others (a claimed neighbourhood only when nothing else is left); within each, by
/// [`region_value`] (best first, the shorter path on a tie). With `region_weight` 1 that is the
/// paper's utility order; as it goes to 0, each robot takes the best frontier of its own
/// region (no teammate nearer) whatever a teammate's region holds, and MinPos's strict
/// division. In between, a frontier of a teammate's region wins only by a clear margin: a
/// robot does not cross the building for what a teammate is nearer to, nor circle in a
/// room for leftovers while a region worth far more lies unclaimed.
pub fn deconflict(
    candidates: &mut [Candidate],
    teammate_goals: &[(f64, f64)],
    radius: f64,
    region_weight: f64,
) {
    let near = |c: &Candidate| {
        radius > 0.0
            && teammate_goals
                .iter()
                .any(|g| (g.0 - c.goal.0).hypot(g.1 - c.goal.1) <= radius)
    };
    let value = |c: &Candidate| region_value(c.utility, c.nearer_teammates, region_weight);
    candidates.sort_by(|a, b| {
        near(a)
            .cmp(&near(b))
            .then(value(b).total_cmp(&value(a)))
            .then(a.length.total_cmp(&b.length))
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::ProbabilityGrid;
    use multibot_slam::se2::pose;
    use nalgebra::Matrix3;

    /// An 8 m x 3 m room at 5 cm, closed by walls, free up to x = 4 m and unknown beyond;
    /// a wall stub at x = 4 m splits the frontier into two regions.
    fn room() -> ProbabilityGrid {
        let (w, h) = (160, 60);
        let mut p = vec![0.1; w * h];
        for j in 0..h {
            for i in 0..w {
                let wall = i == 0 || j == 0 || j == h - 1 || (i == 80 && (20..40).contains(&j));
                if wall {
                    p[j * w + i] = 0.95;
                } else if i >= 80 {
                    p[j * w + i] = 0.5;
                }
            }
        }
        ProbabilityGrid::new(w, h, 0.05, (0.0, 0.0), p).unwrap()
    }

    fn robot(x: f64, y: f64) -> RobotEstimate {
        RobotEstimate {
            pose: pose(x, y, 0.0),
            covariance: Matrix3::identity() * 0.01,
        }
    }

    fn exec() -> Executive {
        let pc = PlannerConfig {
            utility: crate::Utility::NearestFrontier,
            ..Default::default()
        };
        Executive::new(pc, ExecutiveConfig::default()).unwrap()
    }

    #[test]
    fn a_cycle_starts_the_best_action_and_reaching_it_makes_a_cycle_due() {
        let mut e = exec();
        assert!(e.cycle_due(0.0));
        let g = room();
        let r = e.cycle(0.0, &g, &robot(1.0, 1.5), &[], &[], &[]).unwrap();
        assert_eq!(r.status, crate::Status::Exploring);
        let a = e.action().unwrap().clone();
        assert!(
            a.goal.0 > 3.5 && a.goal.0 < 4.05,
            "goal at the frontier: {:?}",
            a.goal
        );
        assert!(!e.cycle_due(1.0));
        assert!(e.cycle_due(8.0), "replan period");
        assert_eq!(e.on_position(1.0, (2.0, 1.5)), Progress::Running);
        assert_eq!(e.on_position(2.0, a.goal), Progress::Reached);
        assert!(e.cycle_due(2.0));
    }

    #[test]
    fn a_reached_goal_whose_frontier_stays_is_not_chosen_again() {
        // The frontier next to the goal stays (say it lies in the sensor's blind sector):
        // the map does not change. Once the goal is reached, the next cycle must not send
        // the robot to the spot it stands on, and goals reached before rank last.
        let mut e = exec();
        let g = room();
        e.cycle(0.0, &g, &robot(1.0, 1.5), &[], &[], &[]).unwrap();
        let first = e.action().unwrap().goal;
        assert_eq!(e.on_position(3.0, first), Progress::Reached);
        assert_eq!(e.reached_goals(), &[first]);
        e.cycle(3.0, &g, &robot(first.0, first.1), &[], &[], &[])
            .unwrap();
        let second = e.action().unwrap().goal;
        let d = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1);
        assert!(
            d(second, first) >= 0.3,
            "the same spot again: {first:?} then {second:?}"
        );
        // Back at the start, the first goal (still the nearest frontier) ranks after the
        // other region's.
        e.cycle(6.0, &g, &robot(1.0, 1.5), &[], &[], &[]).unwrap();
        let plan = e.last_plan().unwrap();
        let last = plan.candidates.iter().rposition(|c| d(c.goal, first) < 0.3);
        let fresh = plan.candidates.iter().position(|c| d(c.goal, first) >= 0.3);
        assert!(
            fresh.is_some() && last.is_none_or(|l| l > fresh.unwrap()),
            "{:?}",
            plan.candidates
        );
        assert!(d(e.action().unwrap().goal, first) >= 0.3);
        // Only candidates at the robot: kept (nothing else to do), not dropped.
        let mut only = plan.candidates.clone();
        only.retain(|c| d(c.goal, first) < 0.3);
        if !only.is_empty() {
            let n = only.len();
            settle_reached(&mut only, first, &[], 0.3);
            assert_eq!(only.len(), n);
        }
        e.reset(true);
        assert!(e.reached_goals().is_empty());
    }

    #[test]
    fn no_progress_fails_over_to_the_next_best_then_blacklists() {
        let mut e = exec();
        let g = room();
        e.cycle(0.0, &g, &robot(1.0, 1.5), &[], &[], &[]).unwrap();
        let first = e.action().unwrap().clone();
        let n = e.last_plan().unwrap().candidates.len();
        assert_eq!(e.on_position(0.0, (1.0, 1.5)), Progress::Running);
        // Standing still for longer than the timeout, early in the action.
        let p = e.on_position(6.5, (1.0, 1.5));
        assert!(n >= 2, "two frontier regions: {n}");
        assert_eq!(p, Progress::NextBest);
        let a = e.action().unwrap();
        assert_ne!(a.goal, first.goal);
        assert!(a.version > first.version);
        assert_eq!(e.planner().blacklist(), &[first.goal]);
        assert_eq!(e.failures(), 1);
        // A late failure: no fallback, a cycle, the goal blacklisted.
        let mut e = exec();
        e.cycle(0.0, &g, &robot(1.0, 1.5), &[], &[], &[]).unwrap();
        e.on_position(0.0, (1.0, 1.5));
        e.on_position(5.0, (1.0, 1.5));
        // Progress at 5 s, then none until 20 s (after early_failure).
        e.on_position(5.5, (1.5, 1.5));
        assert_eq!(e.on_position(12.0, (1.5, 1.5)), Progress::Failed);
        assert!(e.action().is_none());
        assert!(e.cycle_due(12.0));
        assert_eq!(e.planner().blacklist().len(), 1);
    }

    #[test]
    fn a_blocked_path_is_replanned_or_dropped() {
        let mut e = exec();
        let mut g = room();
        e.cycle(0.0, &g, &robot(0.5, 1.5), &[], &[], &[]).unwrap();
        let v0 = e.action().unwrap().version;
        assert!(!e.check_path(&g, 1.0, (0.5, 1.5)), "nothing changed");
        // A wall across the room with a gap at the top: replanned through the gap.
        for j in 1..31 {
            g.set(40, j, 0.95);
        }
        assert!(e.check_path(&g, 1.0, (0.5, 1.5)));
        let a = e.action().unwrap();
        assert!(a.version > v0);
        assert!(
            a.path.iter().any(|p| p.1 > 1.75),
            "through the gap: {:?}",
            a.path
        );
        // Closed: no path, a cycle is due.
        for j in 31..59 {
            g.set(40, j, 0.95);
        }
        assert!(e.check_path(&g, 2.0, (0.5, 1.5)));
        assert!(e.action().is_none());
        assert!(e.cycle_due(2.0));
    }

    /// The point `s` metres along `path`.
    fn along(path: &[(f64, f64)], mut s: f64) -> (f64, f64) {
        for w in path.windows(2) {
            let l = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
            if s <= l {
                let f = if l > 0.0 { s / l } else { 0.0 };
                return (
                    w[0].0 + f * (w[1].0 - w[0].0),
                    w[0].1 + f * (w[1].1 - w[0].1),
                );
            }
            s -= l;
        }
        *path.last().unwrap()
    }

    #[test]
    fn a_detour_around_a_new_obstacle_is_progress_once_the_robot_follows_it() {
        // The robot has made progress on its path when a wall appears across the room with
        // a gap at the far side: the replanned path is metres longer. Following it at
        // 0.2 m/s is progress (the distance still to go along the new path falls), not a
        // failure because the new path is longer than the best distance on the old one (it
        // was: 1.5 m longer, at 0.2 m/s it took 8 s to get below the old best, and the
        // goal failed at 6 s).
        let mut e = exec();
        let mut g = room();
        e.cycle(0.0, &g, &robot(0.5, 1.5), &[], &[], &[]).unwrap();
        let path = e.action().unwrap().path.clone();
        let mut t = 0.0;
        let mut pos = path[0];
        for k in 0..=6 {
            t = k as f64 * 0.5;
            pos = along(&path, 0.3 * t);
            assert_eq!(e.on_position(t, pos), Progress::Running);
        }
        // A wall at x = 2.6 m with a 0.95 m gap on the side away from the goal: the
        // detour goes round it.
        let goal = e.action().unwrap().goal;
        let wall = if goal.1 > 1.5 { 20..59 } else { 1..40 };
        for j in wall {
            g.set(52, j, 0.95);
        }
        assert!(e.check_path(&g, t, pos), "replanned");
        let detour = e.action().expect("a path round the wall").path.clone();
        let length: f64 = detour
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .sum();
        let direct = (pos.0 - goal.0).hypot(pos.1 - goal.1);
        assert!(
            length > direct + 1.0,
            "a real detour: {length} m against {direct} m"
        );
        let t0 = t;
        for k in 1..=20 {
            t = t0 + k as f64 * 0.5;
            let p = along(&detour, 0.2 * (t - t0));
            assert_eq!(e.on_position(t, p), Progress::Running, "at {t} s, {p:?}");
        }
        // Standing still on the detour is still a failure after the timeout.
        let stop = along(&detour, 3.0);
        let mut last = Progress::Running;
        for k in 1..=16 {
            last = e.on_position(t + k as f64 * 0.5, stop);
            if last != Progress::Running {
                break;
            }
        }
        assert_ne!(last, Progress::Running, "no progress for 8 s fails");
    }

    #[test]
    fn a_teammates_target_discounts_what_it_will_reveal() {
        // Shannon utility: without claims the best goal is in one of the two frontier
        // regions; a teammate heading there leaves that region's information to it.
        let pc = PlannerConfig {
            utility: crate::Utility::Shannon,
            ..Default::default()
        };
        let mut e = Executive::new(pc, ExecutiveConfig::default()).unwrap();
        let g = room();
        let r = robot(1.0, 1.5);
        let free = e.cycle(0.0, &g, &r, &[], &[], &[]).unwrap().clone();
        let best = free.candidates[0].clone();
        let plain = e.planner.plan(&g, &r, &[]).unwrap();
        assert_eq!(
            plain.candidates[0].goal, best.goal,
            "no claims: the same plan"
        );
        let claimed = e.planner.plan_claimed(&g, &r, &[], &[best.goal]).unwrap();
        let same = claimed
            .candidates
            .iter()
            .find(|c| c.goal == best.goal)
            .expect("still a candidate");
        assert!(
            same.utility < 0.5 * best.utility,
            "claimed information is discounted: {} -> {}",
            best.utility,
            same.utility
        );
        assert_ne!(claimed.candidates[0].goal, best.goal);
        assert!(
            (claimed.candidates[0].goal.1 - best.goal.1).abs() > 0.5,
            "the other region: {:?} vs {:?}",
            claimed.candidates[0].goal,
            best.goal
        );
        // The claims do not leak into the next plain plan.
        let again = e.planner.plan(&g, &r, &[]).unwrap();
        assert_eq!(again.candidates[0].goal, best.goal);
    }

    #[test]
    fn a_higher_ranked_teammates_nearby_goal_makes_a_cycle_due() {
        let mut e = exec();
        let g = room();
        e.cycle(0.0, &g, &robot(1.0, 1.5), &[], &[], &[]).unwrap();
        let goal = e.action().unwrap().goal;
        assert!(!e.cycle_due(1.0));
        assert!(
            !e.on_teammate_goal((goal.0, goal.1 + 0.5), false),
            "a lower-ranked teammate: ours"
        );
        assert!(
            !e.on_teammate_goal((goal.0 + 20.0, goal.1), true),
            "far away: no matter"
        );
        assert!(!e.cycle_due(1.0));
        assert!(e.on_teammate_goal((goal.0, goal.1 + 0.5), true));
        assert!(e.cycle_due(1.0));
        // Replanned with that claim: its re-announcements (or a goal moved a little within
        // the same region) make no new cycle, whatever goal the plan kept.
        let claim = (goal.0, goal.1 + 0.5);
        e.cycle(2.0, &g, &robot(1.0, 1.5), &[], &[claim], &[])
            .unwrap();
        assert!(!e.cycle_due(2.5));
        assert!(!e.on_teammate_goal(claim, true));
        assert!(!e.on_teammate_goal((claim.0 + 0.3, claim.1 - 0.3), true));
        assert!(!e.cycle_due(2.5));
        // A new claim near the current goal (1 m from it, away from the old claim) still
        // does.
        let now = e.action().unwrap().goal;
        let (dx, dy) = (now.0 - claim.0, now.1 - claim.1);
        let n = dx.hypot(dy).max(1e-9);
        let (ux, uy) = if n > 1e-6 {
            (dx / n, dy / n)
        } else {
            (1.0, 0.0)
        };
        assert!(e.on_teammate_goal((now.0 + ux, now.1 + uy), true));
    }

    /// A 10 m x 1.5 m corridor at 5 cm, walls along both sides, known free from x = 1 m to
    /// x = 9 m and unknown at both ends: two frontier regions, 8 m apart.
    fn corridor() -> ProbabilityGrid {
        let (w, h) = (200, 30);
        let mut p = vec![0.1; w * h];
        for j in 0..h {
            for i in 0..w {
                if j == 0 || j == h - 1 {
                    p[j * w + i] = 0.95;
                } else if !(20..180).contains(&i) {
                    p[j * w + i] = 0.5;
                }
            }
        }
        ProbabilityGrid::new(w, h, 0.05, (0.0, 0.0), p).unwrap()
    }

    #[test]
    fn each_robot_takes_the_frontier_of_its_own_region() {
        // Alone at x = 5.5 the nearest frontier is the east end (3.5 m against 4.5 m). With a
        // teammate at x = 8 the east end is its region (1 m away): this robot goes west,
        // though the west end is farther. A teammate with no passable cell near it (off the
        // map's edge, far outside it, at NaN) is nearer to nothing.
        let g = corridor();
        let me = robot(5.5, 0.75);
        let mut e = exec();
        let alone = e.cycle(0.0, &g, &me, &[], &[], &[]).unwrap().clone();
        assert!(alone.best().unwrap().goal.0 > 8.0, "{:?}", alone.best());
        assert!(alone.candidates.iter().all(|c| c.nearer_teammates == 0));
        let mut e = exec();
        let team = e
            .cycle(0.0, &g, &me, &[], &[], &[(8.0, 0.75)])
            .unwrap()
            .clone();
        let best = team.best().unwrap();
        assert!(best.goal.0 < 2.0, "west end: {best:?}");
        assert_eq!(best.nearer_teammates, 0);
        let east = team.candidates.iter().find(|c| c.goal.0 > 8.0).unwrap();
        assert_eq!(east.nearer_teammates, 1);
        // Teammates at both ends: the nearer of the two regions' teammates counts once
        // each; this robot is nearest to neither, so the utility order decides.
        let mut e = exec();
        let both = e
            .cycle(0.0, &g, &me, &[], &[], &[(8.0, 0.75), (2.0, 0.75)])
            .unwrap()
            .clone();
        assert!(both.candidates.iter().all(|c| c.nearer_teammates == 1));
        assert!(both.best().unwrap().goal.0 > 8.0);
        for odd in [(5.5, -0.5), (50.0, 0.75), (f64::NAN, 0.75)] {
            let mut e = exec();
            let r = e.cycle(0.0, &g, &me, &[], &[], &[odd]).unwrap().clone();
            assert!(r.best().unwrap().goal.0 > 8.0, "teammate at {odd:?}");
        }
    }

    #[test]
    fn candidates_near_teammate_goals_go_last() {
        let c = |x: f64| Candidate {
            goal: (x, 0.0),
            region_cells: 10,
            frontier: vec![],
            path: vec![],
            length: x,
            utility: -x,
            shannon: 0.0,
            sigma: None,
            alpha: None,
            closures: 0,
            nearer_teammates: 0,
        };
        let mut v = vec![c(1.0), c(2.0), c(5.0), c(9.0)];
        deconflict(&mut v, &[(1.5, 0.0)], 1.0, 0.5);
        let order: Vec<f64> = v.iter().map(|c| c.goal.0).collect();
        assert_eq!(order, vec![5.0, 9.0, 1.0, 2.0]);
        let mut w = vec![c(1.0), c(2.0)];
        deconflict(&mut w, &[], 1.0, 0.5);
        assert_eq!(w[0].goal.0, 1.0);
        // Regions: utility (here positive) times 0.5 per nearer teammate; a claimed
        // neighbourhood after all of them, whatever its value.
        let r = |x: f64, u: f64, n: usize| Candidate {
            utility: u,
            nearer_teammates: n,
            ..c(x)
        };
        let mut v = vec![
            r(1.0, 100.0, 1), // 50
            r(2.0, 60.0, 0),  // 60
            r(3.0, 300.0, 2), // 75
            r(4.0, 40.0, 0),  // 40
            r(5.0, 900.0, 0), // claimed
        ];
        deconflict(&mut v, &[(5.0, 0.0)], 0.5, 0.5);
        let order: Vec<f64> = v.iter().map(|c| c.goal.0).collect();
        assert_eq!(order, vec![3.0, 2.0, 1.0, 4.0, 5.0]);
        // Weight 1: the utility order; a tiny weight: the own region first.
        deconflict(&mut v, &[], 0.5, 1.0);
        let order: Vec<f64> = v.iter().map(|c| c.goal.0).collect();
        assert_eq!(order, vec![5.0, 3.0, 1.0, 2.0, 4.0]);
        deconflict(&mut v, &[], 0.5, 1e-3);
        let order: Vec<f64> = v.iter().map(|c| c.goal.0).collect();
        assert_eq!(order, vec![5.0, 2.0, 4.0, 1.0, 3.0]);
        // Costs (negative utilities, the nearest frontier): divided, so a teammate's region
        // counts as twice as far per nearer teammate.
        assert_eq!(region_value(-3.0, 1, 0.5), -6.0);
        assert_eq!(region_value(-3.0, 0, 0.5), -3.0);
        assert_eq!(region_value(8.0, 3, 0.5), 1.0);
        for bad in [0.0, -0.5, 1.5, f64::NAN] {
            assert!(ExecutiveConfig {
                region_weight: bad,
                ..Default::default()
            }
            .validate()
            .is_err());
        }
        assert!(ExecutiveConfig {
            team_radius: f64::NAN,
            ..Default::default()
        }
        .validate()
        .is_err());
    }

    #[test]
    fn a_cycle_that_goes_back_to_a_goal_left_lately_keeps_it_until_it_ends() {
        // The room's two frontier regions, below and above the wall stub at x = 4: from
        // y = 0.6 the lower one is nearer, from y = 2.4 the upper one (nearest frontier).
        let g = room();
        let (low, high) = (robot(3.0, 0.6), robot(3.0, 2.4));
        let lower = |e: &Executive| e.action().unwrap().goal.1 < 1.5;
        let on = ExecutiveConfig {
            return_window: 20.0,
            ..Default::default()
        };
        let nearest = || PlannerConfig {
            utility: crate::Utility::NearestFrontier,
            ..Default::default()
        };
        let mut e = Executive::new(nearest(), on).unwrap();
        e.cycle(0.0, &g, &low, &[], &[], &[]).unwrap();
        assert!(lower(&e) && !e.kept());
        e.cycle(8.0, &g, &high, &[], &[], &[]).unwrap();
        assert!(!lower(&e) && !e.kept(), "the lower goal left for the upper");
        e.cycle(16.0, &g, &low, &[], &[], &[]).unwrap();
        assert!(
            lower(&e) && e.kept(),
            "back to the lower goal, left 8 s ago: kept"
        );
        e.cycle(24.0, &g, &high, &[], &[], &[]).unwrap();
        assert!(
            lower(&e) && e.kept(),
            "kept although the upper one is nearer now"
        );
        // Reached: the next cycle chooses afresh.
        let goal = e.action().unwrap().goal;
        assert_eq!(e.on_position(30.0, goal), Progress::Reached);
        e.cycle(30.0, &g, &high, &[], &[], &[]).unwrap();
        assert!(!lower(&e) && !e.kept());

        // Off (0), or back only after more than `return_window`: the plain argmax.
        for (cfg, period) in [
            (
                ExecutiveConfig {
                    return_window: 0.0,
                    ..Default::default()
                },
                8.0,
            ),
            (on, 21.0),
        ] {
            let pc = PlannerConfig {
                utility: crate::Utility::NearestFrontier,
                ..Default::default()
            };
            let mut e = Executive::new(pc, cfg).unwrap();
            for k in 0..4 {
                let r = if k % 2 == 0 { &low } else { &high };
                e.cycle(k as f64 * period, &g, r, &[], &[], &[]).unwrap();
                assert_eq!(lower(&e), k % 2 == 0, "{cfg:?}, cycle {k}");
                assert!(!e.kept());
            }
        }
        // A teammate claiming the kept goal takes it over (a team radius of 1 m: the two
        // goals are 2 m apart).
        let pc = PlannerConfig {
            utility: crate::Utility::NearestFrontier,
            ..Default::default()
        };
        let cfg = ExecutiveConfig {
            team_radius: 1.0,
            ..on
        };
        let mut e = Executive::new(pc, cfg).unwrap();
        e.cycle(0.0, &g, &low, &[], &[], &[]).unwrap();
        e.cycle(8.0, &g, &high, &[], &[], &[]).unwrap();
        e.cycle(16.0, &g, &low, &[], &[], &[]).unwrap();
        let claim = e.action().unwrap().goal;
        assert!(e.kept());
        e.cycle(24.0, &g, &low, &[], &[claim], &[]).unwrap();
        assert!(!lower(&e), "left to the teammate");
        assert!(ExecutiveConfig {
            return_window: -1.0,
            ..Default::default()
        }
        .validate()
        .is_err());
    }

    #[test]
    fn a_cycle_keeps_the_current_goal_unless_clearly_beaten() {
        let c = |x: f64, u: f64| Candidate {
            goal: (x, 0.0),
            region_cells: 10,
            frontier: vec![],
            path: vec![],
            length: x.abs(),
            utility: u,
            shannon: 0.0,
            sigma: None,
            alpha: None,
            closures: 0,
            nearer_teammates: 0,
        };
        let cfg = ExecutiveConfig {
            switch_margin: 0.25,
            ..Default::default()
        };
        // The current goal (at x = -3, moved 0.4 m since) now ranks second, 10 % below.
        let v = vec![c(11.0, 100.0), c(-2.6, 91.0), c(5.0, 50.0)];
        assert_eq!(committed(&v, (-3.0, 0.0), &[], &[], &cfg), Some(1));
        // 30 % below: the better one wins.
        let v = vec![c(11.0, 100.0), c(-2.6, 70.0)];
        assert_eq!(committed(&v, (-3.0, 0.0), &[], &[], &cfg), None);
        // Negative utilities (nearest: minus the length) by magnitude: -10 against -7.
        let v = vec![c(7.0, -7.0), c(-2.6, -10.0)];
        assert_eq!(committed(&v, (-3.0, 0.0), &[], &[], &cfg), None);
        let v = vec![c(7.0, -9.0), c(-2.6, -10.0)];
        assert_eq!(committed(&v, (-3.0, 0.0), &[], &[], &cfg), Some(1));
        // Gone (no candidate within commit_radius), or claimed by a teammate: no.
        let v = vec![c(11.0, 100.0), c(-1.5, 99.0)];
        assert_eq!(committed(&v, (-3.0, 0.0), &[], &[], &cfg), None);
        let v = vec![c(11.0, 100.0), c(-2.6, 99.0)];
        assert_eq!(committed(&v, (-3.0, 0.0), &[], &[(-2.0, 0.5)], &cfg), None);
        // Its goal moved 2 m (the region shrank as the robot saw into the room), but the
        // candidate shares frontier cells with the action's: it is the same frontier.
        let cells = |x0: f64| {
            (0..8)
                .map(|k| (x0 + 0.05 * k as f64, 1.0))
                .collect::<Vec<_>>()
        };
        let current = cells(-3.0);
        let moved = Candidate {
            frontier: cells(-2.8),
            ..c(-1.0, 91.0)
        };
        let other = Candidate {
            frontier: cells(5.0),
            ..c(11.0, 100.0)
        };
        let v = vec![other.clone(), moved.clone()];
        assert_eq!(committed(&v, (-3.0, 0.0), &current, &[], &cfg), Some(1));
        assert_eq!(committed(&v, (-3.0, 0.0), &[], &[], &cfg), None);
        // The most shared cells decide between two pieces of a split region.
        let piece = Candidate {
            frontier: cells(-3.3),
            ..c(-4.0, 95.0)
        };
        let v = vec![other, piece, moved];
        assert_eq!(committed(&v, (-3.0, 0.0), &current, &[], &cfg), Some(2));
        // Still the best: kept. switch_margin 0: only the best.
        assert_eq!(committed(&v, (11.2, 0.0), &[], &[], &cfg), Some(0));
        let plain = ExecutiveConfig {
            switch_margin: 0.0,
            ..cfg
        };
        let v = vec![c(11.0, 100.0), c(-2.6, 99.9)];
        assert_eq!(committed(&v, (-3.0, 0.0), &[], &[], &plain), None);
        assert!(ExecutiveConfig {
            switch_margin: -1.0,
            ..cfg
        }
        .validate()
        .is_err());
    }
}
