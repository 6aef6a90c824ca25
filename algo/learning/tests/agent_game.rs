//! Agents on the game arena: latency prediction, decision timing, bad input, and learning
//! that improves on the random starting policy for both sides.

use multibot_game::{Game, GameConfig, Outcome, Role};
use multibot_learning::agent::{Agent, AgentConfig, Brain, MotionModel};
use multibot_learning::state::RobotState;
use multibot_learning::{evaluate, Session, SessionConfig, TileCoder, TileConfig};
use nalgebra::Vector2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn states(g: &Game) -> (RobotState, RobotState) {
    (
        RobotState {
            position: g.attacker.position,
            velocity: g.attacker.velocity,
        },
        RobotState {
            position: g.defender.position,
            velocity: g.defender.velocity,
        },
    )
}

fn agent(role: Role, cfg: AgentConfig, dt: f64) -> Agent {
    Agent::new(
        role,
        cfg,
        MotionModel::from_game(&GameConfig::default(), dt),
        TileCoder::new(TileConfig::default()).unwrap(),
        Brain::Random,
        Agent::rng_for(3, 1),
    )
    .unwrap()
}

/// The attacker's prediction through the latency against the game 3 frames later, in
/// `game`; returns the worst error, the frames checked and the closest approach to the
/// defender.
fn prediction_error(game: GameConfig, defender_still: bool) -> (f64, usize, f64) {
    let dt = 1.0 / 30.0;
    let mut g = Game::new(game, ChaCha8Rng::seed_from_u64(8));
    if !defender_still {
        let away = g.config().goal_center + Vector2::new(3.0, -3.0);
        g.command(Role::Defender, away).unwrap();
    }
    let mut a = Agent::new(
        Role::Attacker,
        AgentConfig::default(),
        MotionModel::from_game(&game, dt),
        TileCoder::new(TileConfig::default()).unwrap(),
        Brain::Random,
        Agent::rng_for(3, 1),
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    let mut closest = f64::INFINITY;
    for _ in 0..90 {
        let t = g.trial_time;
        let (at, de) = states(&g);
        closest = closest.min((at.position - de.position).norm());
        if let Some(target) = a.act(t, &at, &de).unwrap() {
            g.command(Role::Attacker, target).unwrap();
        }
        let predicted = a.predict_own(t, &at, &de);
        let mut ahead = g.clone();
        let mut ended = false;
        for _ in 0..3 {
            ended |= ahead.step(dt).outcome != Outcome::Running;
        }
        let contact = (ahead.attacker.position - ahead.defender.position).norm()
            <= 2.0 * game.robot_radius + 1e-9;
        if !ended
            && !contact
            && (defender_still || (ahead.attacker.position - ahead.defender.position).norm() > 0.25)
        {
            worst = worst.max((predicted.position - ahead.attacker.position).norm());
            worst = worst.max((predicted.velocity - ahead.attacker.velocity).norm());
            checked += 1;
        }
        if g.step(dt).outcome != Outcome::Running {
            break;
        }
    }
    (worst, checked, closest)
}

#[test]
fn own_state_prediction_through_the_latency_matches_the_game() {
    let (worst, checked, _) = prediction_error(GameConfig::open(), false);
    assert!(checked >= 8, "only {checked} frames checked");
    assert!(worst < 1e-9, "prediction error {worst}");
    // With avoidance, round a defender standing in the way: the prediction runs the same
    // avoidance round the observed defender, so it still matches, and the attacker keeps
    // the avoidance's distance.
    let paper = GameConfig::default();
    let (worst, checked, closest) = prediction_error(paper, true);
    assert!(checked >= 8, "only {checked} frames checked");
    assert!(worst < 1e-9, "prediction error with avoidance {worst}");
    assert!(
        closest > 2.0 * paper.robot_radius,
        "attacker touched the defender ({closest} m)"
    );
}

#[test]
fn decisions_every_period_and_none_while_features_are_unchanged() {
    let cfg = AgentConfig {
        predict_own_state: false,
        ..AgentConfig::default()
    };
    let mut a = agent(Role::Defender, cfg, 1.0 / 30.0);
    let still = |x: f64| RobotState {
        position: Vector2::new(x, 3.0),
        velocity: Vector2::zeros(),
    };
    let (at, de) = (still(5.5), still(5.0));
    assert!(a.act(0.0, &at, &de).unwrap().is_some());
    // Between ticks: nothing.
    assert!(a.act(0.05, &at, &de).unwrap().is_none());
    // Tick with identical features: no decision.
    assert!(a.act(0.1, &at, &de).unwrap().is_none());
    assert_eq!(a.stats().unchanged_ticks, 1);
    // The attacker moved 0.4 m: features change, decision.
    let target = a.act(0.2, &still(5.9), &de).unwrap().expect("decision");
    // The defender's target bisects attacker -> action point: within 3/4 of the line.
    assert!(
        (target - Vector2::new(5.9, 3.0)).norm()
            <= 0.5 * (1.9f64.powi(2) + (1.5 * 1.9f64).powi(2)).sqrt() + 1e-9
    );
    assert_eq!(a.stats().decisions, 2);
    // Bad input is an error, not a panic.
    let nan = RobotState {
        position: Vector2::new(f64::NAN, 0.0),
        velocity: Vector2::zeros(),
    };
    assert!(a.act(0.3, &nan, &de).is_err());
    assert!(a.act(f64::NAN, &at, &de).is_err());
    assert!(a.end_trial(0.4, f64::INFINITY).is_err());
}

#[test]
fn bad_configs_name_the_parameter() {
    let c = SessionConfig {
        frame_dt: 0.5,
        ..SessionConfig::default()
    };
    let e = Session::self_play(c).unwrap_err().to_string();
    assert!(e.contains("session.frame_dt"), "{e}");
    let mut c = SessionConfig::default();
    c.agent.line_factor = -1.0;
    let e = Session::self_play(c).unwrap_err().to_string();
    assert!(e.contains("agent.line_factor"), "{e}");
}

#[test]
fn trials_last_what_the_paper_reports_in_its_arena_and_not_in_the_open_one() {
    // Random against random, 1000 trials. The paper's Figures 2-3 put its simulated trials
    // between 2.7 and 7.2 s (the attacker's expected reward 0.8^T read as seconds).
    // Measured (seed 3): default arena mean 3.5 s, 0.8^T read 3.2 s; open 1.4 s / 1.4 s.
    let mut lengths = Vec::new();
    for game in [GameConfig::default(), GameConfig::open()] {
        let cfg = SessionConfig {
            game,
            seed: 3,
            ..SessionConfig::default()
        };
        let e = evaluate(&cfg, &Brain::Random, &Brain::Random, 1000).unwrap();
        let mean = e.stats.duration_sum / e.stats.trials as f64;
        let read = e.stats.expected_attacker_reward().ln() / cfg.learner.gamma.ln();
        lengths.push((mean, read));
    }
    let (paper, open) = (lengths[0], lengths[1]);
    assert!(
        (2.7..7.2).contains(&paper.0) && (2.7..7.2).contains(&paper.1),
        "{paper:?}"
    );
    assert!(open.0 < 2.0 && open.1 < 2.0, "{open:?}");
}

#[test]
fn self_play_learning_improves_on_the_random_policy_for_both_sides() {
    // 2000 trials of self-play (about 1 s in release), then 1500 evaluation trials per
    // match on common seeds. Measured (seed 5, the default arena): R v R 0.492, L v R 0.630,
    // R v L 0.207 (in the open arena, where trials last 1.4 s: 0.741, 0.763, 0.717).
    let cfg = SessionConfig {
        seed: 5,
        ..SessionConfig::default()
    };
    let mut s = Session::self_play(cfg).unwrap();
    s.run_quiet(2000).unwrap();
    let eval_cfg = SessionConfig { seed: 77, ..cfg };
    let n = 1500;
    let v = |a: &Brain, d: &Brain| {
        evaluate(&eval_cfg, a, d, n)
            .unwrap()
            .stats
            .expected_attacker_reward()
    };
    let rr = v(&Brain::Random, &Brain::Random);
    let lr = v(s.attacker().brain(), &Brain::Random);
    let rl = v(&Brain::Random, s.defender().brain());
    eprintln!("R v R {rr:.4}  L v R {lr:.4}  R v L {rl:.4}");
    // The standard error of each mean is about 0.007; demand 0.05.
    assert!(
        lr > rr + 0.05,
        "attacker did not improve: L v R {lr} vs R v R {rr}"
    );
    assert!(
        rl < rr - 0.05,
        "defender did not improve: R v L {rl} vs R v R {rr}"
    );
}

#[test]
fn a_moved_goal_circle_moves_the_actions_with_it() {
    // The same agent (same seed) on an arena translated by `shift`: with the goal centre
    // moved too, every target is the translated one; without, the play differs.
    let shift = Vector2::new(-4.0, -3.0);
    let mut g = Game::new(GameConfig::default(), ChaCha8Rng::seed_from_u64(5));
    let mut a = agent(Role::Attacker, AgentConfig::default(), 0.05);
    let mut b = agent(Role::Attacker, AgentConfig::default(), 0.05);
    let mut c = agent(Role::Attacker, AgentConfig::default(), 0.05);
    b.set_goal_center(g.config().goal_center + shift).unwrap();
    let moved = |s: &RobotState| RobotState {
        position: s.position + shift,
        velocity: s.velocity,
    };
    let (mut same, mut differs) = (0, 0);
    for _ in 0..40 {
        let t = g.trial_time;
        let (at, de) = states(&g);
        let ta = a.act(t, &at, &de).unwrap();
        let tb = b.act(t, &moved(&at), &moved(&de)).unwrap();
        let tc = c.act(t, &moved(&at), &moved(&de)).unwrap();
        if let (Some(ta), Some(tb), Some(tc)) = (ta, tb, tc) {
            assert!((tb - (ta + shift)).norm() < 1e-9, "{ta} vs {tb}");
            same += 1;
            differs += ((tc - (ta + shift)).norm() > 1e-3) as usize;
            g.command(Role::Attacker, ta).unwrap();
        }
        g.step(0.05);
    }
    assert!(
        same > 5 && differs > 0,
        "{same} decisions, {differs} differ without the move"
    );
    assert!(b.set_goal_center(Vector2::new(f64::NAN, 0.0)).is_err());
}
