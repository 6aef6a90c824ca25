# Scenario game: overrides only.
launch:
  description: GraWoLF attacker (frozen) against a learning defender in the simulator's arena
  duration: 120.0
  rtf: 3.0
  world: arena
  robots: []              # the simulator's default robot1 at the arena's spawn pose; the game's two robots are its own
  evaluate_poses: false
  trials: 10
# No node parameter overrides: the learners get their role and policy from the launch script.
