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

#[test]
fn own_state_prediction_through_the_latency_matches_the_game() {
    let dt = 1.0 / 30.0;
    let mut g = Game::new(GameConfig::default(), ChaCha8Rng::seed_from_u64(8));
    let away = g.config().goal_center + Vector2::new(3.0, -3.0);
    g.command(Role::Defender, away).unwrap();
    let mut a = agent(Role::Attacker, AgentConfig::default(), dt);
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for _ in 0..60 {
        let t = g.trial_time;
        let (at, de) = states(&g);
        if let Some(target) = a.act(t, &at, &de).unwrap() {
            g.command(Role::Attacker, target).unwrap();
        }
        let predicted = a.predict_own(t, &at);
        let mut ahead = g.clone();
        let mut ended = false;
        for _ in 0..3 {
            ended |= ahead.step(dt).outcome != Outcome::Running;
        }
        if !ended && (ahead.attacker.position - ahead.defender.position).norm() > 0.25 {
            worst = worst.max((predicted.position - ahead.attacker.position).norm());
            worst = worst.max((predicted.velocity - ahead.attacker.velocity).norm());
            checked += 1;
        }
        if g.step(dt).outcome != Outcome::Running {
            break;
        }
    }
    assert!(checked >= 8, "only {checked} frames checked");
    assert!(worst < 1e-9, "prediction error {worst}");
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
fn self_play_learning_improves_on_the_random_policy_for_both_sides() {
    // 2000 trials of self-play (about 0.5 s in release), then 1500 evaluation trials per
    // match on common seeds. Measured (seed 5): R v R 0.741, L v R 0.763, R v L 0.717.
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
    // The standard error of each mean is about 0.003; demand 0.01.
    assert!(
        lr > rr + 0.01,
        "attacker did not improve: L v R {lr} vs R v R {rr}"
    );
    assert!(
        rl < rr - 0.01,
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
