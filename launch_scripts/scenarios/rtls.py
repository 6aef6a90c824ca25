"""rtls: the simulator and a localizer per robot (RTLS beside the Kalman filter, RTLS the
map -> odom authority), the robots driven in circles by the launch package's driver; the
report compares rtls/pose and kf/pose with ground truth and with dead reckoning."""

OPTIONS = {
    "circle_speed": 0.25,   # m/s
    "circle_turn": 0.35,    # rad/s (radius 0.71 m at the default speed)
}


def build(sc):
    o = sc.options
    sc.sim()
    for r in sc.robots:
        # The start heading is known (the robot is spawned there): the localizer's initial_yaw.
        sc.node("multibot_localizer", "localizer", ns=r.name, params={"initial_yaw": r.yaw},
                wait=["rtls/pose", "kf/pose"])
    sc.driver("circles", [r.name for r in sc.robots], f"--v={o['circle_speed']}", f"--w={o['circle_turn']}")
