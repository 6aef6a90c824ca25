# Every parameter of multibot_learner at its default, with its description (generated from the
# node's config and its doc comments: do not edit; the node's unit tests check it, and
# MULTIBOT_WRITE_DEFAULTS=1 cargo test rewrites it). Copy it as a --params-file to
# change values; `ros2 param describe` gives the ranges.
/**/learner:
  ros__parameters:
    # Checkpoint period while learning (trials).
    checkpoint_every: 20
    # Where learning saves its checkpoint; empty: `<policy_file stem>.live.<ext>` beside it (the
    # trained input is never overwritten). With `learn`, an existing checkpoint is resumed from,
    # so a restarted learner keeps what it learned live (a damaged one is moved aside as
    # `.damaged` and `policy_file` used).
    checkpoint_file: ""
    # Keep learning from the live trials (GraWoLF updates) instead of playing frozen.
    learn: false
    # The checkpoint to play (written by `learning_train`). Required.
    policy_file: ""
    # `attacker` or `defender`.
    role: "attacker"
    # Seed of the action sampling.
    seed: 1
    # Use the /clock topic's time (simulated) instead of the system clock; the timers and
    # message stamps of the node follow it.
    use_sim_time: false
