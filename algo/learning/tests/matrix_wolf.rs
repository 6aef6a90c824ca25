//! WoLF in matching pennies and rock-paper-scissors: the GraWoLF learners (sampled play,
//! Sarsa critic, Gibbs actor) approach the mixed equilibrium with the WoLF rate and drift
//! to the boundary with either fixed rate.

use multibot_learning::matrix::{self_play, MatrixGame};
use multibot_learning::{GraWoLFConfig, RateMode};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const ROUNDS: u64 = 60_000;

fn config(mode: RateMode) -> GraWoLFConfig {
    GraWoLFConfig {
        lambda: 0.0,
        critic_rate: 0.1,
        critic_decay: f64::INFINITY,
        win_rate: 0.005,
        lose_rate: 0.02,
        actor_decay: f64::INFINITY,
        rate_mode: mode,
        ..GraWoLFConfig::default()
    }
}

/// Mean largest deviation from the equilibrium over the second half of the run.
fn deviation(game: &MatrixGame, eq: &[f64], mode: RateMode, seed: u64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let h = self_play(game, config(mode), ROUNDS, 100, &mut rng).unwrap();
    h.mean_deviation(h.row.len() / 2, eq, eq)
}

fn check(game: MatrixGame, eq: &[f64]) {
    for seed in 0..3 {
        let wolf = deviation(&game, eq, RateMode::Wolf, seed);
        let slow = deviation(&game, eq, RateMode::Slow, seed);
        let fast = deviation(&game, eq, RateMode::Fast, seed);
        // Measured: WoLF about 0.02, Slow 0.27 to 0.48, Fast about 0.5 to 0.66.
        assert!(wolf < 0.05, "seed {seed}: WoLF deviation {wolf}");
        assert!(
            slow > 0.2,
            "seed {seed}: Slow deviation {slow} (converged?)"
        );
        assert!(
            fast > 0.2,
            "seed {seed}: Fast deviation {fast} (converged?)"
        );
    }
}

#[test]
fn wolf_converges_in_matching_pennies_fixed_rates_do_not() {
    check(MatrixGame::matching_pennies(), &[0.5, 0.5]);
}

#[test]
fn wolf_converges_in_rock_paper_scissors_fixed_rates_do_not() {
    check(MatrixGame::rock_paper_scissors(), &[1.0 / 3.0; 3]);
}

#[test]
fn bad_games_are_errors() {
    assert!(MatrixGame::new(vec![]).is_err());
    assert!(MatrixGame::new(vec![vec![1.0], vec![1.0, 2.0]]).is_err());
    assert!(MatrixGame::new(vec![vec![f64::NAN]]).is_err());
}
