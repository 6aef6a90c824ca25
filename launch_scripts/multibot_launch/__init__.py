"""Scripted bringup of multibot scenarios: `launch_scripts/launch.py` is the command line.

Modules: `scenario` (scenario files, options, the node list a scenario's launch script
builds), `supervisor` (node processes, logs, clean stop), `observer` (the launcher's own
rclpy node: graph, subscriptions), `collect` (what is kept from the run's messages),
`record` (rosbag2 recording of the raw CDR bytes), `report` (maps, metrics.json, PNG plots,
summary), `run` (the whole run), `driver` (a small cmd_vel / path driver node), `bench`
(`bench.sh system`)."""
