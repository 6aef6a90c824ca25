"""game: the simulator's game arena with two GraWoLF learners, an attacker playing a frozen
policy and a defender that keeps learning (`learn` option). The policy is trained first into
the run folder with learning_train (`train_trials` self-play trials, about a second per
4000); the defender's live checkpoint is saved in the run folder at shutdown. Ends after
`trials` trials (or the duration); the report counts outcomes and the agents' statistics."""
GAME = True

OPTIONS = {
    "train_trials": 2000,       # learning_train self-play trials before the run
    "trials": 0,                # end after this many trials (0: the duration)
    "learn": ["defender"],      # roles that keep learning live
}


def build(sc):
    o = sc.options
    policy = sc.run_dir / "policy.mbgw"
    from multibot_launch.scenario import BIN
    sc.pre("learning_train", [BIN / "learning_train", "--out", policy, "--trials", o["train_trials"],
                              "--every", max(o["train_trials"], 1)])
    sc.sim(game=True)
    for role in ("attacker", "defender"):
        p = {"role": role, "policy_file": str(policy)}
        if role in o["learn"]:
            p.update(learn=True, checkpoint_file=str(sc.run_dir / f"{role}_live.mbgw"))
        sc.node("multibot_learner", role, params=p, rename=True, wait=[f"/{role}/goal", "/game/stats"])
    if o["trials"]:
        sc.end_when(lambda d: f"{o['trials']} trials played"
                    if d.game_trial is not None and d.game_trial >= o["trials"] else None)
