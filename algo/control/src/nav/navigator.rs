//! The local navigator: one robot's layer between the global plan and the wheels.
//!
//! Each [`Navigator::step`] (time is an argument) runs, in order:
//!
//! 1. the path bookkeeping (projection on the global plan, arrival: the pure-pursuit
//!    follower's, [`PathFollower`]);
//! 2. right of way against the teammates ([`super::team`]): yield (stop and wait), make
//!    way (drive to a nearby point off the other's path), or proceed;
//! 3. a running recovery, or the local planner ([`super::dwa`]) on the local costmap
//!    ([`super::costmap`]) towards the carrot `carrot_distance` ahead on the plan;
//! 4. the progress checker: less than `progress_distance` of path gained in
//!    `progress_timeout` (yielding does not count) starts a recovery that knows the
//!    blocker: a teammate close ahead means wait (and report it as the blocker, so that
//!    a teammate yielding to us makes way); a wall means back up (only if the costmap
//!    behind is clear), then turn towards the carrot, then wait; each is logged (the
//!    returned `event`) and counted;
//! 5. the safety layer ([`super::safety`]) last, on the raw laser points: nothing above
//!    can overrule it.

use serde::{Deserialize, Serialize};

use super::costmap::{LocalCostmap, LocalCostmapConfig, StaticMap};
use super::dwa::{LocalPlanner, LocalPlannerConfig, PlanOutcome, PlanRequest};
use super::safety::{SafetyAction, SafetyConfig, SafetyLayer};
use super::team::{
    breaks_cycle, in_conflict, make_way_goal, right_of_way, waiting_cycle, waits, Me, NavState,
    RightOfWay, TeamConfig, Teammate,
};
use crate::error::{positive, ControlError};
use crate::follower::{FollowStatus, FollowerConfig, PathFollower};
use crate::types::{wrap_angle, Pose2};

/// Recovery parameters (Nav2's progress checker and behaviours, scaled to our robots).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecoveryConfig {
    /// Path gained that counts as progress (m); 0.2.
    pub progress_distance: f64,
    /// Seconds without progress that start a recovery; 4 (Nav2: 0.5 m in 10 s; our
    /// explorer gives a goal up after 6 s).
    pub progress_timeout: f64,
    /// Waiting for a teammate to pass (s); 3.
    pub wait_time: f64,
    /// Backing up (m, m/s); 0.25 at 0.1 (Nav2: 0.30 m at 0.15 m/s).
    pub backup_distance: f64,
    /// Backing-up speed (m/s).
    pub backup_speed: f64,
    /// Turning towards the plan (rad/s); 1.0.
    pub spin_rate: f64,
    /// Longest a single recovery runs (s); 5.
    pub max_duration: f64,
    /// A teammate closer than this (centre to centre, m) ahead is the blocker; 0.9.
    pub blocker_distance: f64,
}

impl Default for RecoveryConfig {
    fn default() -> Self {
        RecoveryConfig {
            progress_distance: 0.2,
            progress_timeout: 4.0,
            wait_time: 3.0,
            backup_distance: 0.25,
            backup_speed: 0.1,
            spin_rate: 1.0,
            max_duration: 5.0,
            blocker_distance: 0.9,
        }
    }
}

impl RecoveryConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("progress_distance", self.progress_distance)?;
        positive("progress_timeout", self.progress_timeout)?;
        positive("wait_time", self.wait_time)?;
        positive("backup_distance", self.backup_distance)?;
        positive("backup_speed", self.backup_speed)?;
        positive("spin_rate", self.spin_rate)?;
        positive("max_duration", self.max_duration)?;
        positive("blocker_distance", self.blocker_distance)?;
        Ok(())
    }
}

/// Everything the navigator needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NavigatorConfig {
    /// The robot's footprint radius (m); 0.18 (the simulator's robots).
    pub robot_radius: f64,
    /// The local costmap.
    pub costmap: LocalCostmapConfig,
    /// The local planner.
    pub planner: LocalPlannerConfig,
    /// The safety layer.
    pub safety: SafetyConfig,
    /// Right of way.
    pub team: TeamConfig,
    /// Recoveries.
    pub recovery: RecoveryConfig,
    /// Path bookkeeping (lookahead = the carrot's distance, arrival radius).
    pub follower: FollowerConfig,
}

impl Default for NavigatorConfig {
    /// The parts' defaults; the follower's carrot 0.8 m ahead (a little over the planner's
    /// 2 s reach at cruise) and an arrival radius of 0.2 m (the explorer's goals count as
    /// reached within 0.3 m).
    fn default() -> Self {
        NavigatorConfig {
            robot_radius: 0.18,
            costmap: LocalCostmapConfig::default(),
            planner: LocalPlannerConfig::default(),
            safety: SafetyConfig::default(),
            team: TeamConfig::default(),
            recovery: RecoveryConfig::default(),
            follower: FollowerConfig {
                lookahead: 0.8,
                goal_tolerance: 0.2,
                ..FollowerConfig::default()
            },
        }
    }
}

impl NavigatorConfig {
    /// The configuration with the radius copied into the planner's and the safety layer's.
    fn with_radius(&self) -> NavigatorConfig {
        let mut c = self.clone();
        c.planner.robot_radius = self.robot_radius;
        c.safety.robot_radius = self.robot_radius;
        c
    }

    /// Validates every part.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("robot_radius", self.robot_radius)?;
        self.costmap.validate()?;
        self.with_radius().planner.validate()?;
        self.with_radius().safety.validate()?;
        self.team.validate()?;
        self.recovery.validate()?;
        self.follower.validate()
    }
}

/// A recovery behaviour.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Recovery {
    /// Wait for a teammate (its name is in the output's `other`).
    WaitForTeammate,
    /// Back up to this distance (m).
    BackUp,
    /// Turn towards the plan.
    Spin,
    /// Wait (nothing else possible).
    Wait,
}

impl Recovery {
    /// Its name in logs and statuses.
    pub fn name(self) -> &'static str {
        match self {
            Recovery::WaitForTeammate => "wait for teammate",
            Recovery::BackUp => "back up",
            Recovery::Spin => "spin",
            Recovery::Wait => "wait",
        }
    }
}

/// Counters for the report.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct NavStats {
    /// Recoveries started.
    pub recoveries: u32,
    /// Times the robot started yielding.
    pub yields: u32,
    /// Times the safety layer stopped the robot (onsets).
    pub safety_stops: u32,
    /// Distance driven (m, from the poses).
    pub distance: f64,
    /// Time spent yielding (s): the priority's ageing.
    pub yield_time: f64,
    /// Time without progress in the current episode (s).
    pub stalled: f64,
    /// Longest time without progress (yielding excluded) so far (s).
    pub longest_stall: f64,
}

/// What one step decided.
#[derive(Debug, Clone, PartialEq)]
pub struct NavOutput {
    /// Forward speed command (m/s; negative: backing up).
    pub v: f64,
    /// Yaw-rate command (rad/s).
    pub w: f64,
    /// The state.
    pub state: NavState,
    /// The teammate the state refers to ("" if none).
    pub other: String,
    /// The local arc chosen (empty when not planning).
    pub trajectory: Vec<Pose2>,
    /// What the safety layer did.
    pub safety: SafetyAction,
    /// A line worth logging (a recovery started, yielding began or ended), if any.
    pub event: Option<String>,
}

/// My inputs of one step.
#[derive(Debug, Clone, Copy)]
pub struct NavInput<'a> {
    /// Time (s).
    pub t: f64,
    /// Pose (map frame).
    pub pose: Pose2,
    /// Laser points of the latest scan in the robot frame (m).
    pub scan_points: &'a [(f64, f64)],
    /// Fresh, valid teammates.
    pub teammates: &'a [Teammate],
}

#[derive(Debug, Clone)]
struct RunningRecovery {
    kind: Recovery,
    since: f64,
    start: Pose2,
    target_yaw: f64,
    other: String,
}

/// The navigator (see the module docs).
#[derive(Debug, Clone)]
pub struct Navigator {
    cfg: NavigatorConfig,
    name: String,
    follower: PathFollower,
    costmap: LocalCostmap,
    planner: LocalPlanner,
    safety: SafetyLayer,
    map: Option<StaticMap>,
    /// Last command (v, w).
    command: (f64, f64),
    last_t: Option<f64>,
    last_pose: Option<Pose2>,
    last_plan_t: f64,
    trajectory: Vec<Pose2>,
    blocked: bool,
    best_progress: f64,
    best_progress_t: f64,
    recovery: Option<RunningRecovery>,
    recovery_round: usize,
    yielding_to: Option<String>,
    /// Since when the conflict of the current yield has been gone (s).
    clear_since: Option<f64>,
    /// Making way, while it lasts.
    making_way: Option<MakeWayPlan>,
    /// The teammate I failed to make way for, and when (s).
    gave_up: Option<(String, f64)>,
    /// Since when I have been in a waiting cycle of three or more (s).
    cycle_since: Option<f64>,
    /// The teammates of the waiting cycle I broke, still waiting in my way, and since when
    /// (see [`Me::passing`]).
    passing: Vec<String>,
    passing_since: f64,
    last_safety: SafetyAction,
    /// The state published last (what the teammates see of me).
    last_state: NavState,
    /// The teammate it referred to ("" if none).
    last_other: String,
    /// Since when (s) the published state has been "blocked by `last_other`".
    blocked_since: f64,
    stats: NavStats,
}

/// A yield ends once its conflict has been gone this long (s).
const YIELD_RELEASE: f64 = 0.5;

/// Making way gives up when the robot has not come 0.1 m closer to its make-way point
/// for this long (s): turning to face it included.
const MAKE_WAY_PATIENCE: f64 = 4.0;
/// Making way: metres of progress one radian of turn towards the path is worth.
const MAKE_WAY_TURN_WEIGHT: f64 = 0.3;

/// After giving up, the robot does not try to make way for the same teammate again for
/// this long (s); meanwhile it reports itself blocked by it, for that one to give room.
const GAVE_UP_FOR: f64 = 10.0;

/// The way through a waiting cycle I broke lasts at most this long (s).
const PASS_FOR: f64 = 20.0;

/// Planning period of the local planner (s): 20 Hz.
const PLAN_PERIOD: f64 = 0.05;

impl Navigator {
    /// A navigator for robot `name` with a validated configuration.
    pub fn new(name: &str, cfg: NavigatorConfig) -> Result<Navigator, ControlError> {
        cfg.validate()?;
        let cfg = cfg.with_radius();
        Ok(Navigator {
            name: name.to_string(),
            follower: PathFollower::new(cfg.follower.clone())?,
            costmap: LocalCostmap::new(cfg.costmap.clone())?,
            planner: LocalPlanner::new(cfg.planner.clone())?,
            safety: SafetyLayer::new(cfg.safety.clone())?,
            map: None,
            command: (0.0, 0.0),
            last_t: None,
            last_pose: None,
            last_plan_t: f64::NEG_INFINITY,
            trajectory: vec![],
            blocked: false,
            best_progress: f64::INFINITY,
            best_progress_t: 0.0,
            recovery: None,
            recovery_round: 0,
            yielding_to: None,
            clear_since: None,
            making_way: None,
            gave_up: None,
            cycle_since: None,
            passing: vec![],
            passing_since: 0.0,
            last_safety: SafetyAction::None,
            last_state: NavState::Idle,
            last_other: String::new(),
            blocked_since: 0.0,
            stats: NavStats::default(),
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &NavigatorConfig {
        &self.cfg
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The local costmap (the node feeds it scans).
    pub fn costmap_mut(&mut self) -> &mut LocalCostmap {
        &mut self.costmap
    }

    /// The local costmap.
    pub fn costmap(&self) -> &LocalCostmap {
        &self.costmap
    }

    /// Replaces the static layer (the global map); `None` drops it.
    pub fn set_map(&mut self, map: Option<StaticMap>) {
        self.map = map;
    }

    /// The static layer (the global map), if any.
    pub fn map(&self) -> Option<&StaticMap> {
        self.map.as_ref()
    }

    /// Counters.
    pub fn stats(&self) -> &NavStats {
        &self.stats
    }

    /// The priority (ageing: the time spent yielding so far).
    pub fn priority(&self) -> f64 {
        self.stats.yield_time
    }

    /// The path bookkeeping.
    pub fn follower(&self) -> &PathFollower {
        &self.follower
    }

    /// A new global plan (refused if empty or non-finite: the old one stays).
    pub fn set_path(&mut self, path: &[(f64, f64)], t: f64) -> Result<(), ControlError> {
        self.follower.set_path(path)?;
        self.reset_progress(t);
        self.recovery = None;
        self.making_way = None;
        Ok(())
    }

    /// Drops the plan (stop).
    pub fn clear_path(&mut self) {
        self.follower.clear();
        self.recovery = None;
        self.making_way = None;
        self.yielding_to = None;
        self.clear_since = None;
    }

    /// Forgets time-dependent state (time went back, the pose jumped): the plan stays,
    /// the costmap's laser layer is cleared.
    pub fn reset(&mut self) {
        self.costmap.clear();
        self.command = (0.0, 0.0);
        self.last_t = None;
        self.last_pose = None;
        self.last_plan_t = f64::NEG_INFINITY;
        self.recovery = None;
        self.making_way = None;
        self.yielding_to = None;
        self.clear_since = None;
        self.gave_up = None;
        self.cycle_since = None;
        self.passing.clear();
        self.last_state = NavState::Idle;
        self.last_other.clear();
        self.best_progress = f64::INFINITY;
    }

    fn reset_progress(&mut self, t: f64) {
        self.best_progress = f64::INFINITY;
        self.best_progress_t = t;
        self.stats.stalled = 0.0;
    }

    /// Points of the plan ahead (the published intent).
    pub fn path_ahead(&self) -> Vec<(f64, f64)> {
        if self.follower.status() != FollowStatus::Following {
            return vec![];
        }
        self.follower.points_ahead(self.cfg.team.path_ahead, 0.2)
    }

    fn teammate_discs(&self, teammates: &[Teammate]) -> Vec<(f64, f64, f64)> {
        teammates.iter().map(|t| (t.x, t.y, t.radius)).collect()
    }

    /// The nearest teammate within `blocker_distance` in the front half, if any.
    fn blocker(&self, pose: Pose2, teammates: &[Teammate]) -> Option<String> {
        teammates
            .iter()
            .filter(|t| {
                let (dx, dy) = (t.x - pose.x, t.y - pose.y);
                let d = dx.hypot(dy);
                let ahead = wrap_angle(dy.atan2(dx) - pose.theta).abs() < 1.9;
                d <= self.cfg.recovery.blocker_distance && ahead
            })
            .min_by(|a, b| {
                let da = (a.x - pose.x).hypot(a.y - pose.y);
                let db = (b.x - pose.x).hypot(b.y - pose.y);
                da.total_cmp(&db)
            })
            .map(|t| t.name.clone())
    }

    /// Whether backing up `distance` m from `pose` stays clear on the costmap.
    fn rear_clear(&self, pose: Pose2, distance: f64) -> bool {
        let steps = (distance / 0.05).ceil() as usize;
        (1..=steps).all(|k| {
            let s = k as f64 * 0.05;
            let (x, y) = (pose.x - s * pose.theta.cos(), pose.y - s * pose.theta.sin());
            self.planner.admissible(&self.costmap, x, y)
        })
    }

    fn start_recovery(&mut self, t: f64, pose: Pose2, teammates: &[Teammate]) -> String {
        self.stats.recoveries += 1;
        let carrot = self
            .follower
            .point_ahead(self.cfg.follower.lookahead)
            .unwrap_or((pose.x + pose.theta.cos(), pose.y + pose.theta.sin()));
        let target_yaw = (carrot.1 - pose.y).atan2(carrot.0 - pose.x);
        let (kind, other) = match self.blocker(pose, teammates) {
            Some(b) => (Recovery::WaitForTeammate, b),
            None => {
                let order = [Recovery::BackUp, Recovery::Spin, Recovery::Wait];
                let mut k = order[self.recovery_round % order.len()];
                self.recovery_round += 1;
                if k == Recovery::BackUp
                    && !self.rear_clear(pose, self.cfg.recovery.backup_distance + 0.05)
                {
                    k = Recovery::Spin;
                }
                if k == Recovery::Spin && wrap_angle(target_yaw - pose.theta).abs() < 0.3 {
                    // Already facing the plan: turning achieves nothing; back up or wait.
                    k = if self.rear_clear(pose, self.cfg.recovery.backup_distance + 0.05) {
                        Recovery::BackUp
                    } else {
                        Recovery::Wait
                    };
                }
                (k, String::new())
            }
        };
        let msg = format!(
            "no progress for {:.1} s at ({:.2}, {:.2}): recovery '{}'{} (#{})",
            t - self.best_progress_t,
            pose.x,
            pose.y,
            kind.name(),
            if other.is_empty() {
                String::new()
            } else {
                format!(" ({other} is in the way)")
            },
            self.stats.recoveries
        );
        self.recovery = Some(RunningRecovery {
            kind,
            since: t,
            start: pose,
            target_yaw,
            other,
        });
        msg
    }

    /// One step (see the module docs).
    pub fn step(&mut self, input: NavInput) -> NavOutput {
        let t = input.t;
        let out = self.step_inner(input);
        let blocked = |s: NavState, o: &str| s == NavState::Blocked && !o.is_empty();
        if !blocked(self.last_state, &self.last_other)
            || !blocked(out.state, &out.other)
            || self.last_other != out.other
        {
            self.blocked_since = t;
        }
        self.last_state = out.state;
        self.last_other.clone_from(&out.other);
        out
    }

    fn step_inner(&mut self, input: NavInput) -> NavOutput {
        let NavInput {
            t,
            pose,
            scan_points,
            teammates,
        } = input;
        let dt = match self.last_t {
            Some(l) if t >= l => (t - l).min(1.0),
            _ => 0.0,
        };
        self.last_t = Some(t);
        if let Some(p) = self.last_pose {
            let d = (pose.x - p.x).hypot(pose.y - p.y);
            if d < 1.0 {
                self.stats.distance += d;
            }
        }
        self.last_pose = Some(pose);
        self.costmap.recentre(pose.x, pose.y);
        let discs = self.teammate_discs(teammates);
        let footprint = crate::types::check_pose(&pose).is_ok().then_some((
            pose.x,
            pose.y,
            self.cfg.robot_radius + 0.02,
        ));
        self.costmap.update(self.map.as_ref(), &discs, footprint);
        let mut out = NavOutput {
            v: 0.0,
            w: 0.0,
            state: NavState::Idle,
            other: String::new(),
            trajectory: vec![],
            safety: SafetyAction::None,
            event: None,
        };
        if crate::types::check_pose(&pose).is_err() {
            self.command = (0.0, 0.0);
            return out;
        }
        let status = match self.follower.status() {
            FollowStatus::Idle => None,
            _ => self.follower.update(&pose).ok().map(|o| o.status),
        };
        match status {
            None => {
                self.command = (0.0, 0.0);
                self.yielding_to = None;
                return out;
            }
            Some(FollowStatus::Arrived) => {
                self.command = (0.0, 0.0);
                self.yielding_to = None;
                out.state = NavState::Arrived;
                return out;
            }
            _ => {}
        }
        // Progress along the plan: remaining path length.
        let remaining = self.follower.length() - self.follower.progress();
        let to_end = self
            .follower
            .path()
            .last()
            .map(|e| (e.0 - pose.x).hypot(e.1 - pose.y))
            .unwrap_or(0.0);
        let left = remaining.max(to_end);
        if left < self.best_progress - self.cfg.recovery.progress_distance {
            self.best_progress = left;
            self.best_progress_t = t;
            self.recovery_round = 0;
        }
        // Right of way.
        if self.gave_up.as_ref().is_some_and(|g| t - g.1 > GAVE_UP_FOR) {
            self.gave_up = None;
            self.cycle_since = None;
        }
        let ahead = self.path_ahead();
        let blocked_by = (self.last_state == NavState::Blocked && !self.last_other.is_empty())
            .then_some(self.last_other.as_str());
        let mut me = Me {
            name: &self.name,
            x: pose.x,
            y: pose.y,
            yaw: pose.theta,
            radius: self.cfg.robot_radius,
            priority: self.priority(),
            yielding_to: self.yielding_to.as_deref(),
            waiting: matches!(
                self.last_state,
                NavState::Yielding | NavState::MakingWay | NavState::Blocked | NavState::Recovering
            ),
            path_ahead: &ahead,
            blocked_by,
            blocked_for: t - self.blocked_since,
            gave_up_on: self.gave_up.as_ref().map(|g| g.0.as_str()),
            in_cycle_for: 0.0,
            passing: &self.passing,
        };
        if waiting_cycle(&me, teammates).len() >= 2 {
            me.in_cycle_for = t - *self.cycle_since.get_or_insert(t);
        } else {
            self.cycle_since = None;
        }
        let decision = right_of_way(&self.cfg.team, &me, teammates);
        let mut cycle_note = None;
        // The way through a cycle I broke lasts while its teammates wait in conflict with me
        // (at most PASS_FOR): then they are behind me, or moving, and the rules apply again.
        let passing: Vec<String> =
            if decision == RightOfWay::Proceed && breaks_cycle(&self.cfg.team, &me, teammates) {
                let cycle = waiting_cycle(&me, teammates);
                if self.passing.is_empty() {
                    cycle_note = Some(format!(
                        "waiting cycle with {} for {:.1} s: I go through",
                        cycle.join(", "),
                        me.in_cycle_for
                    ));
                }
                cycle
            } else {
                self.passing
                    .iter()
                    .filter(|n| {
                        teammates.iter().any(|m| {
                            m.name == **n && waits(m.state) && in_conflict(&self.cfg.team, &me, m)
                        })
                    })
                    .cloned()
                    .collect()
            };
        if passing.is_empty() || self.passing.is_empty() {
            self.passing_since = t;
        }
        self.passing = if t - self.passing_since <= PASS_FOR {
            passing
        } else {
            vec![]
        };
        if decision != RightOfWay::Proceed {
            self.clear_since = None;
        }
        let (mut v, mut w);
        match decision {
            RightOfWay::Yield(to) | RightOfWay::MakeWay(to)
                if self.making_way.as_ref().is_some_and(|m| m.to == to) =>
            {
                // Keep driving to the make-way point.
                let mut plan = self.making_way.take().expect("checked");
                let goal = *plan.path.last().expect("a make-way path has its goal");
                let (left, carrot) = along(&plan.path, (pose.x, pose.y));
                // Turning towards the path counts as progress: a robot nose to nose with a
                // teammate turns in place (slowly, near it) before it moves at all.
                let effort = left + MAKE_WAY_TURN_WEIGHT * heading_error(pose, carrot);
                if effort < plan.best.0 - 0.1 {
                    plan.best = (effort, t);
                }
                let reached = left < 0.12;
                if !reached && t - plan.best.1 > MAKE_WAY_PATIENCE {
                    // Stuck: say so (blocked by the teammate) and leave it to give room.
                    out.event = Some(format!(
                        "cannot make way for {to} (no closer to ({:.2}, {:.2}) in {:.1} s): \
                         waiting for it to give room",
                        goal.0,
                        goal.1,
                        t - plan.since
                    ));
                    self.gave_up = Some((to.clone(), t));
                    (v, w) = (0.0, 0.0);
                    out.state = NavState::Blocked;
                } else if reached || t > plan.until {
                    (v, w) = (0.0, 0.0);
                    out.state = NavState::Yielding;
                } else {
                    (v, w) = self.drive_to(pose, carrot, &plan.path, true, t);
                    out.state = NavState::MakingWay;
                    self.making_way = Some(plan);
                }
                self.stats.yield_time += dt;
                self.yielding_to = Some(to.clone());
                out.other = to;
                self.best_progress_t = t;
            }
            RightOfWay::MakeWay(to) => {
                let mate = teammates.iter().find(|m| m.name == to).cloned();
                let radius = self.cfg.robot_radius;
                let way = mate.and_then(|m| {
                    make_way_goal(&self.cfg.team, (pose.x, pose.y), radius, &m, &|x, y| {
                        self.planner.admissible(&self.costmap, x, y)
                    })
                });
                match way {
                    Some(path) if path.len() == 1 && along(&path, (pose.x, pose.y)).0 < 0.12 => {
                        // Already off its way: wait here.
                        (v, w) = (0.0, 0.0);
                        out.state = NavState::Yielding;
                    }
                    Some(path) => {
                        let g = *path.last().expect("a make-way path has its goal");
                        let (left, carrot) = along(&path, (pose.x, pose.y));
                        out.event = Some(format!(
                            "{to} is blocked by me: making way to ({:.2}, {:.2}), {left:.1} m away",
                            g.0, g.1
                        ));
                        self.recovery = None;
                        (v, w) = self.drive_to(pose, carrot, &path, true, t);
                        self.making_way = Some(MakeWayPlan {
                            to: to.clone(),
                            until: t + make_way_time(&path),
                            best: (left + MAKE_WAY_TURN_WEIGHT * heading_error(pose, carrot), t),
                            path,
                            since: t,
                        });
                        out.state = NavState::MakingWay;
                    }
                    None => {
                        out.event = Some(format!(
                            "{to} is blocked by me and no free point is in reach: \
                             waiting for it to give room"
                        ));
                        self.gave_up = Some((to.clone(), t));
                        (v, w) = (0.0, 0.0);
                        out.state = NavState::Blocked;
                    }
                }
                self.stats.yield_time += dt;
                self.yielding_to = Some(to.clone());
                out.other = to;
                self.best_progress_t = t;
            }
            RightOfWay::Yield(to) => {
                if self.yielding_to.as_deref() != Some(to.as_str()) {
                    self.stats.yields += 1;
                    out.event = Some(format!(
                        "yielding to {to} (priority {:.1} against mine {:.1})",
                        teammates
                            .iter()
                            .find(|m| m.name == to)
                            .map(|m| m.priority)
                            .unwrap_or(0.0),
                        self.priority()
                    ));
                }
                self.making_way = None;
                self.recovery = None;
                self.stats.yield_time += dt;
                // Yielding but unable to make way: blocked by it, as the teammate sees me.
                out.state = if self.gave_up.as_ref().is_some_and(|g| g.0 == to) {
                    NavState::Blocked
                } else {
                    NavState::Yielding
                };
                self.yielding_to = Some(to.clone());
                (v, w) = (0.0, 0.0);
                out.other = to;
                // Waiting for a teammate is not a stall.
                self.best_progress_t = t;
            }
            RightOfWay::Proceed
                if self.yielding_to.is_some()
                    && t - *self.clear_since.get_or_insert(t) < YIELD_RELEASE =>
            {
                // The conflict must stay gone a moment before the yield ends (no flicker
                // when a teammate's intent brushes the conflict distance).
                (v, w) = (0.0, 0.0);
                self.stats.yield_time += dt;
                out.state = NavState::Yielding;
                out.other = self.yielding_to.clone().unwrap_or_default();
                self.best_progress_t = t;
            }
            RightOfWay::Proceed => {
                if let Some(was) = self.yielding_to.take() {
                    out.event = Some(format!("{was} has passed: going on"));
                    self.best_progress_t = t;
                }
                self.making_way = None;
                (v, w, out.state, out.other) = self.proceed(t, pose, teammates, &mut out.event);
            }
        }
        if let Some(note) = cycle_note {
            out.event = Some(match out.event.take() {
                Some(e) => format!("{note}; {e}"),
                None => note,
            });
        }
        self.stats.stalled = t - self.best_progress_t;
        if out.state != NavState::Yielding && out.state != NavState::MakingWay {
            self.stats.longest_stall = self.stats.longest_stall.max(self.stats.stalled);
        }
        // The safety layer, last (backing up is checked on the costmap by the recovery).
        let (sv, sw, action) = if v < 0.0 {
            (v, w, SafetyAction::None)
        } else {
            self.safety.limit(scan_points, v, w)
        };
        if action == SafetyAction::Stop && self.last_safety != SafetyAction::Stop {
            self.stats.safety_stops += 1;
        }
        self.last_safety = action;
        (v, w) = (sv, sw);
        self.command = (v, w);
        out.v = v;
        out.w = w;
        out.safety = action;
        out.trajectory = self.trajectory.clone();
        out
    }

    /// Following (or recovering): returns (v, w, state, other).
    fn proceed(
        &mut self,
        t: f64,
        pose: Pose2,
        teammates: &[Teammate],
        event: &mut Option<String>,
    ) -> (f64, f64, NavState, String) {
        if let Some(r) = self.recovery.clone() {
            let elapsed = t - r.since;
            let rc = &self.cfg.recovery;
            let done = elapsed > rc.max_duration;
            let (v, w, finished) = match r.kind {
                Recovery::WaitForTeammate => {
                    let still = self.blocker(pose, teammates).is_some();
                    (0.0, 0.0, done || elapsed > rc.wait_time || !still)
                }
                Recovery::Wait => (0.0, 0.0, done || elapsed > rc.wait_time),
                Recovery::BackUp => {
                    let d = (pose.x - r.start.x).hypot(pose.y - r.start.y);
                    let clear = self.rear_clear(pose, 0.1);
                    (
                        -rc.backup_speed,
                        0.0,
                        done || d >= rc.backup_distance || !clear,
                    )
                }
                Recovery::Spin => {
                    let e = wrap_angle(r.target_yaw - pose.theta);
                    (
                        0.0,
                        (2.0 * e).clamp(-rc.spin_rate, rc.spin_rate),
                        done || e.abs() < 0.15,
                    )
                }
            };
            if !finished {
                self.trajectory.clear();
                let state = if r.kind == Recovery::WaitForTeammate {
                    NavState::Blocked
                } else {
                    NavState::Recovering
                };
                return (v, w, state, r.other.clone());
            }
            self.recovery = None;
            // A fresh chance for the planner.
            self.best_progress_t = t;
            self.best_progress = f64::INFINITY;
            *event = Some(format!(
                "recovery '{}' done after {elapsed:.1} s",
                r.kind.name()
            ));
        }
        let carrot = self
            .follower
            .point_ahead(self.cfg.follower.lookahead)
            .unwrap_or((pose.x, pose.y));
        let ahead = self
            .follower
            .points_ahead(self.cfg.follower.lookahead + 1.0, 0.1);
        let blocked_path = ahead
            .iter()
            .skip(2)
            .any(|p| !self.planner.admissible(&self.costmap, p.0, p.1));
        let (v, w) = self.drive_to(pose, carrot, &ahead, blocked_path, t);
        let mut state = if self.blocked {
            NavState::Blocked
        } else {
            NavState::Following
        };
        let mut other = String::new();
        if self.blocked {
            other = self.blocker(pose, teammates).unwrap_or_default();
        }
        if t - self.best_progress_t > self.cfg.recovery.progress_timeout {
            *event = Some(self.start_recovery(t, pose, teammates));
            let r = self.recovery.as_ref().expect("just started");
            state = if r.kind == Recovery::WaitForTeammate {
                NavState::Blocked
            } else {
                NavState::Recovering
            };
            other = r.other.clone();
            return (0.0, 0.0, state, other);
        }
        (v, w, state, other)
    }

    /// The local planner towards `carrot` (replanned every [`PLAN_PERIOD`]).
    fn drive_to(
        &mut self,
        pose: Pose2,
        carrot: (f64, f64),
        path: &[(f64, f64)],
        path_blocked: bool,
        t: f64,
    ) -> (f64, f64) {
        if t - self.last_plan_t < PLAN_PERIOD && !self.trajectory.is_empty() {
            return self.command;
        }
        self.last_plan_t = t;
        // Slow down over the last metre to the carrot when it is the plan's end.
        let end = self.follower.path().last().copied();
        let mut limit = f64::INFINITY;
        let mut is_goal = false;
        if let Some(e) = end {
            if (e.0 - carrot.0).hypot(e.1 - carrot.1) < 1e-6 {
                is_goal = true;
                let d = (e.0 - pose.x).hypot(e.1 - pose.y);
                let f = &self.cfg.follower;
                limit = (f.max_speed * (d / f.slow_down_distance).min(1.0)).max(f.min_speed);
            }
        }
        let req = PlanRequest {
            pose,
            previous: self.command,
            carrot,
            path_ahead: path,
            path_blocked,
            carrot_is_goal: is_goal,
            speed_limit: limit,
        };
        match self.planner.plan(&req, &self.costmap) {
            PlanOutcome::Drive(tr) => {
                self.blocked = tr.v == 0.0 && tr.w == 0.0;
                self.trajectory = tr.poses;
                (tr.v, tr.w)
            }
            PlanOutcome::Blocked => {
                self.blocked = true;
                self.trajectory.clear();
                (0.0, 0.0)
            }
        }
    }
}

/// Along a make-way path from `p`: the path left to its end (m), from the path point
/// nearest to `p`, and the carrot: the first point from there on at least 0.3 m from `p`
/// (else the end).
fn along(path: &[(f64, f64)], p: (f64, f64)) -> (f64, (f64, f64)) {
    let d = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1);
    let near = (0..path.len())
        .min_by(|&a, &b| d(path[a], p).total_cmp(&d(path[b], p)))
        .unwrap_or(0);
    let left = d(p, path[near]) + path[near..].windows(2).map(|w| d(w[0], w[1])).sum::<f64>();
    let carrot = path[near..]
        .iter()
        .copied()
        .find(|&q| d(q, p) >= 0.3)
        .unwrap_or(path[path.len() - 1]);
    (left, carrot)
}

/// How far `carrot` is off my heading (rad, 0..π).
fn heading_error(pose: Pose2, carrot: (f64, f64)) -> f64 {
    let a = (carrot.1 - pose.y).atan2(carrot.0 - pose.x);
    crate::types::wrap_angle(a - pose.theta).abs()
}

/// The longest a robot drives along a make-way path before it waits where it is (s): 8 s
/// (a turn in place near the teammate) plus the path at 0.15 m/s (half our speed: the local
/// planner's caution).
fn make_way_time(path: &[(f64, f64)]) -> f64 {
    let len: f64 = path
        .windows(2)
        .map(|w| (w[0].0 - w[1].0).hypot(w[0].1 - w[1].1))
        .sum();
    8.0 + len / 0.15
}

/// Making way for a teammate.
#[derive(Debug, Clone)]
struct MakeWayPlan {
    /// For whom.
    to: String,
    /// Along which path (its last point is the goal).
    path: Vec<(f64, f64)>,
    /// Since when (s).
    since: f64,
    /// Until when at most ([`make_way_time`] after `since`, s).
    until: f64,
    /// The least effort so far (path left, m, plus the turn weighted) and when (s).
    best: (f64, f64),
}

// The tests run navigators on the simulator (`nav::harness`), the `scenario` feature that
// the package's own dev-dependency turns on.
#[cfg(all(test, feature = "scenario"))]
mod tests;
