//! Parameters of the explorer node (every field is a ROS parameter).

use multibot_explore::{
    CostmapConfig, CovarianceMode, ExecutiveConfig, Optimality, PlannerConfig, Utility,
};
use multibot_ros::{require, require_namespace_names, ArrayKind, Invalid, NodeConfig};
use serde::{Deserialize, Serialize};

/// Whose goals a robot plans around (`goal_priority`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalPriority {
    /// Every teammate's.
    All,
    /// Those of the teammates before it in the team's order (robot names).
    Above,
}

/// Explorer node configuration; planner and executive defaults are those of
/// `multibot-explore` (documented there).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// `shannon_renyi` (the paper's proposed utility; `renyi` is accepted for it), `shannon`
    /// (SH) or `nearest` (nearest frontier).
    pub utility: String,
    /// sigma of the predicted covariance for `shannon_renyi`: `a`, `d` or `e` (A-, D-,
    /// E-optimality).
    pub criterion: String,
    /// Which covariance gives sigma: `full` (the joint of the whole plan) or `per_node`.
    pub covariance: String,
    /// The map frame (the map, the pose and the plan must be in it).
    pub map_frame: String,
    /// Other robots' namespaces (e.g. `[robot2, robot3]`): their `goal` topics are read and
    /// frontiers within `team_radius` of those goals are ranked last; their poses
    /// (`team_pose_topic`) divide the frontier: a frontier nearer (along the path on the map)
    /// to a teammate than to this robot is its region and ranks after this robot's own.
    pub team: Vec<String>,
    /// Whose goals this robot plans around: `all` teammates', or only those of teammates
    /// `above` it in the team's fixed order (robot names), Burgard et al.'s sequential
    /// assignment. With `all`, two robots discounting each other's goals can take turns:
    /// one's goal makes the other switch, whose new goal makes the first switch back, every
    /// planning cycle. `above` breaks the loop (the first robot plans on the map alone, the
    /// next around its goal, ...). The region division by positions uses every teammate.
    pub goal_priority: GoalPriority,
    /// The teammates' pose topic under their namespace (PoseWithCovarianceStamped in the map
    /// frame); `slam/pose`.
    pub team_pose_topic: String,
    /// A teammate's pose older than this (s, message time, against this robot's own pose)
    /// is ignored with a warning: no region is left to a robot that went silent; 5.
    pub team_pose_timeout: f64,
    /// Goals within this distance of a teammate's goal are ranked last (m); 2.
    pub team_radius: f64,
    /// A frontier nearer (along the path) to `n` teammates than to this robot is a teammate's
    /// region and worth `region_weight^n` of its utility in the ranking (a cost such as the
    /// nearest frontier's is divided by it); 0.5. 1 ignores the teammates' positions.
    pub region_weight: f64,
    /// Seconds between planning cycles while a goal is pursued; 8.
    pub replan_period: f64,
    /// Distance to the goal that counts as reached (m); 0.3.
    pub goal_tolerance: f64,
    /// Seconds without 0.2 m of progress along the path that make the goal a failure; 6.
    pub progress_timeout: f64,
    /// A failure within this many seconds of the goal's start takes the next-best candidate
    /// of the same plan (later: a new cycle, the goal blacklisted); 10.
    pub early_failure: f64,
    /// Goal commitment: a cycle keeps the current goal unless another candidate's utility is
    /// higher by this share of the current one's magnitude; 0 (always the best candidate, as
    /// in the papers; 0.25 was tried against goals of close utility taking turns, see
    /// nodes/explorer/README.md).
    pub switch_margin: f64,
    /// A cycle that goes back to a goal it left for another at most this long ago (s) keeps
    /// it until it is reached, fails or a teammate claims it (two goals of close utility
    /// taking turns every cycle, neither reached); 0 (off; 20 measured, no clear gain yet).
    pub return_window: f64,
    /// Clearance from walls on the planning grid (m).
    pub inflation_radius: f64,
    /// Most candidates evaluated per cycle (nearest first).
    pub max_candidates: usize,
    /// Blacklist radius around failed goals (m).
    pub blacklist_radius: f64,
    /// The published plan keeps a waypoint every this many metres (and the last one) (m).
    pub plan_spacing: f64,
}

impl Default for Config {
    fn default() -> Self {
        let p = PlannerConfig::default();
        let e = ExecutiveConfig::default();
        Config {
            utility: "shannon_renyi".into(),
            criterion: "a".into(),
            covariance: "full".into(),
            map_frame: "map".into(),
            team: vec![],
            goal_priority: GoalPriority::All,
            team_pose_topic: "slam/pose".into(),
            team_pose_timeout: 5.0,
            team_radius: e.team_radius,
            region_weight: e.region_weight,
            replan_period: e.replan_period,
            goal_tolerance: e.goal_tolerance,
            progress_timeout: e.progress_timeout,
            early_failure: e.early_failure,
            switch_margin: e.switch_margin,
            return_window: e.return_window,
            inflation_radius: p.costmap.inflation_radius,
            max_candidates: p.max_candidates,
            blacklist_radius: p.blacklist_radius,
            plan_spacing: 0.25,
        }
    }
}

impl Config {
    /// The utility the parameters name (`utility`, `criterion`, `covariance`), parsed here
    /// and nowhere else; the error names the parameter at fault.
    pub fn utility(&self) -> Result<Utility, Invalid> {
        let bad = |param: &str, reason: String| Invalid {
            name: param.into(),
            reason,
        };
        let criterion: Optimality = self.criterion.parse().map_err(|e| bad("criterion", e))?;
        let mode: CovarianceMode = self.covariance.parse().map_err(|e| bad("covariance", e))?;
        Utility::from_name(&self.utility, criterion, mode).map_err(|e| bad("utility", e))
    }

    /// The planner configuration.
    pub fn planner(&self) -> PlannerConfig {
        let d = PlannerConfig::default();
        PlannerConfig {
            utility: self.utility().unwrap_or(d.utility),
            costmap: CostmapConfig {
                inflation_radius: self.inflation_radius,
                ..d.costmap
            },
            max_candidates: self.max_candidates,
            blacklist_radius: self.blacklist_radius,
            ..d
        }
    }

    /// The executive configuration.
    pub fn executive(&self) -> ExecutiveConfig {
        ExecutiveConfig {
            replan_period: self.replan_period,
            goal_tolerance: self.goal_tolerance,
            progress_timeout: self.progress_timeout,
            early_failure: self.early_failure,
            team_radius: self.team_radius,
            region_weight: self.region_weight,
            switch_margin: self.switch_margin,
            return_window: self.return_window,
            ..ExecutiveConfig::default()
        }
    }

    /// The label of the selected utility (`exploration/status`'s `utility`).
    pub fn utility_label(&self) -> String {
        match self.utility() {
            Ok(u @ Utility::Renyi { criterion, mode }) => format!(
                "{} ({}-opt, {mode})",
                u.name(),
                criterion.to_string().to_uppercase()
            ),
            Ok(u) => u.name().into(),
            Err(_) => self.utility.clone(),
        }
    }
}

include!(concat!(env!("OUT_DIR"), "/param_docs.rs"));

impl NodeConfig for Config {
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        PARAM_DOCS
    }
    fn validate(&self) -> Result<(), Invalid> {
        self.utility()?;
        require(!self.map_frame.is_empty(), "map_frame", "must not be empty")?;
        require_namespace_names(&self.team, "team")?;
        require(
            !self.team_pose_topic.is_empty() && !self.team_pose_topic.starts_with('/'),
            "team_pose_topic",
            "must be a relative topic name (under each teammate's namespace)",
        )?;
        require(
            self.team_pose_timeout > 0.0 && self.team_pose_timeout.is_finite(),
            "team_pose_timeout",
            "must be a positive number",
        )?;
        require(
            self.plan_spacing > 0.0 && self.plan_spacing.is_finite(),
            "plan_spacing",
            "must be a positive number",
        )?;
        let named = |e: multibot_explore::ExploreError| match e {
            multibot_explore::ExploreError::BadParameter { name, reason } => {
                Invalid { name, reason }
            }
            e => Invalid {
                name: "explorer".into(),
                reason: e.to_string(),
            },
        };
        self.planner().validate().map_err(named)?;
        self.executive().validate().map_err(named)
    }

    fn array_kinds() -> Vec<(&'static str, ArrayKind)> {
        vec![("team", ArrayKind::String)]
    }
}

// `params/defaults.yaml` is what the code says, and no parameter lacks a description.
multibot_ros::defaults_file_test!(Config, "multibot_explorer", "/**/explorer");
