"""tracking: one robot with the dynamic (wheel-torque) drive and randomised wheel parameters
follows a path with the controller (SFSMNN torque loops, pure pursuit on ground truth so that
only control is judged); the launch package's driver publishes the path (latched `plan`).
Ends when the robot has reached the path's end (or after the duration); the report gives the
cross-track error against the path."""
import math

OPTIONS = {
    # Waypoints (map frame, m), the robot's start first.
    "path": [[1.0, 1.0], [3.8, 1.0], [3.8, 3.8], [2.0, 3.8]],
    # End once the robot is within this distance of the path's end (m); 0: run the duration.
    "end_tolerance": 0.15,
}


def build(sc):
    o = sc.options
    robot = sc.robots[0]
    sc.sim()
    sc.node("multibot_controller", "controller", ns=robot.name, params={"mode": robot.drive}, wait=["tracking_error"])
    points = ";".join(f"{x},{y}" for x, y in o["path"])
    sc.driver("path", [robot.name], f"--points={points}")
    sc.path = (robot.name, [tuple(p) for p in o["path"]])
    end = o["path"][-1]

    def arrived(data):
        gt = data.gt[robot.name]
        if o["end_tolerance"] > 0 and gt:
            _, x, y, _ = gt[-1]
            x0, y0 = gt[0][1], gt[0][2]
            moved = math.hypot(x - x0, y - y0) > 0.5
            if moved and math.hypot(x - end[0], y - end[1]) < o["end_tolerance"]:
                return f"{robot.name} reached the end of the path"
        return None
    sc.end_when(arrived)
