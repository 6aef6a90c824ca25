# Every parameter of multibot_map_merge at its default, with its description (generated from the
# node's config and its doc comments: do not edit; the node's unit tests check it, and
# MULTIBOT_WRITE_DEFAULTS=1 cargo test rewrites it). Copy it as a --params-file to
# change values; `ros2 param describe` gives the ranges.
/**/map_merge:
  ros__parameters:
    # The shared frame of every map.
    map_frame: "map"
    # Each robot's map topic, relative to its namespace.
    map_topic: "map"
    # Largest merged map (cells; 64 M, a 400 m x 400 m floor at 5 cm): a robot's map that would
    # make the union larger (a far-away origin) is ignored with a warning, the others are merged
    # as before.
    max_cells: 64000000
    # The merged map's topic.
    merged_topic: "/map"
    # Least wall time between two merges (s): a merge of three 400 x 400 maps costs a few
    # milliseconds, the maps arrive every ~2 s each.
    min_interval: 0.5
    # The robots' namespaces, e.g. `[robot1, robot2, robot3]`.
    robots: []
    # Use the /clock topic's time (simulated) instead of the system clock; the timers and
    # message stamps of the node follow it.
    use_sim_time: false
