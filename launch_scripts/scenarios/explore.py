"""explore (the main scenario): the simulator with a team in the office world (dynamic,
wheel-torque drive), faster than real time; per robot a localizer (RTLS and KF, evaluated
only), graph SLAM (the map -> odom authority), the controller (SFSMNN torque loops following
the explorer's plan on slam/pose) and the explorer (Shannon-Renyi utility); one cooperative
PF for the team (its estimates evaluated, not the authority); the team map (multibot_map_merge
fusing the SLAM maps into /map), on which every explorer plans. A missing explorer binary
(multibot_explorer) is skipped with a warning: the rest runs, the robots then stand still.
Ends after the duration, when the team has explored `explored_share` of the free space, or
when every explorer reports that nothing is left to explore."""

OPTIONS = {
    # End once the team's maps know this share of the ground-truth free cells (0: off).
    "explored_share": 0.0,
}

DONE, NO_REACHABLE_FRONTIER = 2, 3   # multibot_msgs/ExplorationStatus states
# The simulator's odometry noise parameters (and defaults), which the SLAM models under the
# same names: a SLAM more confident in the wheels than they deserve refuses true closures.
ODOM_NOISE = {"odom_translation_stddev_per_m": 0.05, "odom_rotation_stddev_per_45deg": 1.0}


def build(sc):
    o = sc.options
    sim = sc.sim()
    odom_noise = {k: sc.param(sim, k, d) for k, d in ODOM_NOISE.items()}
    high = [r for r in sc.robots if r.high_level]
    low = [r for r in sc.robots if not r.high_level]
    explorers = []
    for r in sc.robots:
        sc.node("multibot_localizer", "localizer", ns=r.name, params={"initial_yaw": r.yaw}, wait=["rtls/pose"])
        # The SLAM map frame is the world's: the map starts at the robot's spawn pose.
        # Its state (graph and scans) autosaves to maps/ROBOT.slam: a respawned SLAM resumes
        # from it with its map (launch option respawn).
        maps = (sc.run_dir / "maps").resolve()
        # It models the simulator's odometry noise unless a section sets its own.
        slam = {"initial_x": r.x, "initial_y": r.y, "initial_yaw": r.yaw, "map_dir": str(maps),
                "state_file": str(maps / f"{r.name}.slam"), "resume": True, "autosave_period": 2.0}
        slam.update(sc.unless_set(f"/{r.name}/slam", odom_noise))
        sc.node("multibot_slam", "slam", ns=r.name, params=slam, wait=["map", "slam/pose"])
        # The navigation layer: the team map as its static layer, the teammates' nav/status
        # for the right of way.
        mates = [t.name for t in sc.robots if t is not r]
        sc.node("multibot_controller", "controller", ns=r.name,
                params={"mode": r.drive, "team": mates, "map_topic": "/map" if mates else "map"},
                wait=["tracking_error", "nav/status"])
        # Every explorer plans on the team map (/map, below) and reads its teammates' goals,
        # so that the robots share what they map and spread out.
        e = sc.node("multibot_explorer", "explorer", ns=r.name, optional=True, rename=True,
                    params={"team": [t.name for t in sc.robots if t is not r]},
                    remaps={"map": "/map"} if len(sc.robots) > 1 else None)
        if e:
            explorers.append(r.name)
    if len(sc.robots) > 1:
        sc.node("multibot_map_merge", "map_merge", params={"robots": [r.name for r in sc.robots]}, wait=["/map"])
    if high and low:
        # The spawn poses are exact: a prior as wide as the node's default (0.3 m, 0.2 rad)
        # let the first observations pick particles with a heading a tenth of a radian off,
        # and a low-level robot out of the observer's sight then drifted 4 m in 120 s (its
        # odometry 0.5 m). The observer's pose is its SLAM's, the best estimate it has.
        # A section setting any of these wins.
        coop = {"low_level": [r.name for r in low], "high_level": [r.name for r in high],
                "initial_x": [r.x for r in low], "initial_y": [r.y for r in low], "initial_yaw": [r.yaw for r in low]}
        coop.update(sc.unless_set("/coop_pf", {"initial_stddev_xy": 0.05, "initial_stddev_yaw": 0.02,
                                               "high_level_pose_topic": "slam/pose"}))
        sc.node("multibot_coop_pf", "coop_pf", params=coop, wait=[f"/{r.name}/coop/pose" for r in low])

    def explored(data):
        share = o["explored_share"]
        if share and data.explored and data.explored[-1][1] >= share:
            return f"{100 * data.explored[-1][1]:.1f} % explored"
        return None

    def explorers_done(data):
        if explorers and all(data.explorer.get(r, (None,))[0] in (DONE, NO_REACHABLE_FRONTIER) for r in explorers):
            return "every explorer reports nothing left to explore"
        return None
    sc.end_when(explored)
    sc.end_when(explorers_done)
