# Every parameter of multibot_explorer at its default, with its description (generated from the
# node's config and its doc comments: do not edit; the node's unit tests check it, and
# MULTIBOT_WRITE_DEFAULTS=1 cargo test rewrites it). Copy it as a --params-file to
# change values; `ros2 param describe` gives the ranges.
/**/explorer:
  ros__parameters:
    # Blacklist radius around failed goals (m).
    blacklist_radius: 0.75
    # Which covariance gives sigma: `full` (the joint of the whole plan) or `per_node`.
    covariance: "full"
    # sigma of the predicted covariance for `shannon_renyi`: `a`, `d` or `e` (A-, D-,
    # E-optimality).
    criterion: "a"
    # A failure within this many seconds of the goal's start takes the next-best candidate of
    # the same plan (later: a new cycle, the goal blacklisted); 10.
    early_failure: 10.0
    # Whose goals this robot plans around: `all` teammates', or only those of teammates `above`
    # it in the team's fixed order (robot names), Burgard et al.'s sequential assignment. With
    # `all`, two robots discounting each other's goals can take turns: one's goal makes the
    # other switch, whose new goal makes the first switch back, every planning cycle. `above`
    # breaks the loop (the first robot plans on the map alone, the next around its goal, ...).
    # The region division by positions uses every teammate.
    goal_priority: "all"
    # Distance to the goal that counts as reached (m); 0.3.
    goal_tolerance: 0.3
    # Clearance from walls on the planning grid (m).
    inflation_radius: 0.25
    # The map frame (the map, the pose and the plan must be in it).
    map_frame: "map"
    # Most candidates evaluated per cycle (nearest first).
    max_candidates: 12
    # The published plan keeps a waypoint every this many metres (and the last one) (m).
    plan_spacing: 0.25
    # Seconds without 0.2 m of progress along the path that make the goal a failure; 6.
    progress_timeout: 6.0
    # A frontier nearer (along the path) to `n` teammates than to this robot is a teammate's
    # region and worth `region_weight^n` of its utility in the ranking (a cost such as the
    # nearest frontier's is divided by it); 0.5. 1 ignores the teammates' positions.
    region_weight: 0.5
    # Seconds between planning cycles while a goal is pursued; 8.
    replan_period: 8.0
    # A cycle that goes back to a goal it left for another at most this long ago (s) keeps it
    # until it is reached, fails or a teammate claims it (two goals of close utility taking
    # turns every cycle, neither reached); 0 (off; 20 measured, no clear gain yet).
    return_window: 0.0
    # Goal commitment: a cycle keeps the current goal unless another candidate's utility is
    # higher by this share of the current one's magnitude; 0 (always the best candidate, as in
    # the papers; 0.25 was tried against goals of close utility taking turns, see
    # nodes/explorer/README.md).
    switch_margin: 0.0
    # Other robots' namespaces (e.g. `[robot2, robot3]`): their `goal` topics are read and
    # frontiers within `team_radius` of those goals are ranked last; their poses
    # (`team_pose_topic`) divide the frontier: a frontier nearer (along the path on the map) to
    # a teammate than to this robot is its region and ranks after this robot's own.
    team: []
    # A teammate's pose older than this (s, message time, against this robot's own pose) is
    # ignored with a warning: no region is left to a robot that went silent; 5.
    team_pose_timeout: 5.0
    # The teammates' pose topic under their namespace (PoseWithCovarianceStamped in the map
    # frame); `slam/pose`.
    team_pose_topic: "slam/pose"
    # Goals within this distance of a teammate's goal are ranked last (m); 2.
    team_radius: 2.0
    # Use the /clock topic's time (simulated) instead of the system clock; the timers and
    # message stamps of the node follow it.
    use_sim_time: false
    # `shannon_renyi` (the paper's proposed utility; `renyi` is accepted for it), `shannon` (SH)
    # or `nearest` (nearest frontier).
    utility: "shannon_renyi"
