"""coop_localization: cooperative localization in the lab. The high-level robots (landmark
camera, relative range/bearing sensor) localize themselves with a localizer (RTLS, their
map -> odom authority); the low-level robots have odometry only (made poor by the scenario's
simulator parameters), are driven in circles by the launch package's driver, and are
localized by one multibot_coop_pf for the team (PDPSO-PF, their map -> odom authority) from
the high-level robots' relative observations."""

OPTIONS = {
    "circle_speed": 0.25,   # m/s
    "circle_turn": 0.35,    # rad/s
}


def build(sc):
    o = sc.options
    high = [r for r in sc.robots if r.high_level]
    low = [r for r in sc.robots if not r.high_level]
    sc.sim()
    for r in high:
        sc.node("multibot_localizer", "localizer", ns=r.name, params={"initial_yaw": r.yaw}, wait=["rtls/pose"])
    sc.node("multibot_coop_pf", "coop_pf", params={
        "low_level": [r.name for r in low], "high_level": [r.name for r in high],
        "initial_x": [r.x for r in low], "initial_y": [r.y for r in low], "initial_yaw": [r.yaw for r in low],
    }, wait=[f"/{r.name}/coop/pose" for r in low])
    sc.driver("circles", [r.name for r in low], f"--v={o['circle_speed']}", f"--w={o['circle_turn']}")
