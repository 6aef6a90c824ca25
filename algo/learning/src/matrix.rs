//! The matrix-game check of WoLF: two GraWoLF learners (the same critic, actor and WoLF
//! code as the robots, over one state with one indicator feature per action) play a
//! repeated zero-sum matrix game with sampled actions. Each round is a one-step episode:
//! the critic learns `Q(a)` from the sampled payoff (terminal Sarsa update), then the actor
//! takes its WoLF policy-gradient step. In matching pennies and rock-paper-scissors the
//! variable rate draws the policies toward the mixed equilibrium where fixed rates orbit
//! or spiral outward (the paper's motivation, after Bowling and Veloso 2002).

use rand_chacha::ChaCha8Rng;

use crate::error::{invalid, Result};
use crate::grawolf::{GraWoLF, GraWoLFConfig};
use crate::policy::{sample, FeatureSet};

/// A two-player zero-sum matrix game: `payoff[i][j]` to the row player, its negative to the
/// column player.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixGame {
    payoff: Vec<Vec<f64>>,
}

impl MatrixGame {
    /// A game from the row player's payoffs (non-empty, rectangular, finite).
    pub fn new(payoff: Vec<Vec<f64>>) -> Result<Self> {
        let cols = payoff.first().map_or(0, |r| r.len());
        if payoff.is_empty() || cols == 0 {
            return Err(invalid("matrix.payoff", "empty matrix"));
        }
        if payoff.iter().any(|r| r.len() != cols) {
            return Err(invalid("matrix.payoff", "rows of different lengths"));
        }
        if payoff.iter().flatten().any(|x| !x.is_finite()) {
            return Err(invalid("matrix.payoff", "non-finite payoff"));
        }
        Ok(MatrixGame { payoff })
    }

    /// Matching pennies (equilibrium: both 1/2, 1/2).
    pub fn matching_pennies() -> Self {
        MatrixGame {
            payoff: vec![vec![1.0, -1.0], vec![-1.0, 1.0]],
        }
    }

    /// Rock-paper-scissors (equilibrium: both uniform).
    pub fn rock_paper_scissors() -> Self {
        MatrixGame {
            payoff: vec![
                vec![0.0, -1.0, 1.0],
                vec![1.0, 0.0, -1.0],
                vec![-1.0, 1.0, 0.0],
            ],
        }
    }

    /// Row player's actions.
    pub fn rows(&self) -> usize {
        self.payoff.len()
    }

    /// Column player's actions.
    pub fn cols(&self) -> usize {
        self.payoff[0].len()
    }

    /// Row player's payoff.
    pub fn payoff(&self, row: usize, col: usize) -> f64 {
        self.payoff[row][col]
    }
}

/// Policies recorded during [`self_play`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MatrixHistory {
    /// The row player's policy at each record.
    pub row: Vec<Vec<f64>>,
    /// The column player's policy at each record.
    pub col: Vec<Vec<f64>>,
}

impl MatrixHistory {
    /// Mean over records from index `from` of the largest deviation of either policy from
    /// the given equilibrium strategies.
    pub fn mean_deviation(&self, from: usize, row_eq: &[f64], col_eq: &[f64]) -> f64 {
        let dev = |p: &[f64], q: &[f64]| {
            p.iter()
                .zip(q)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        let n = self.row.len().saturating_sub(from);
        if n == 0 {
            return 0.0;
        }
        (from..self.row.len())
            .map(|k| dev(&self.row[k], row_eq).max(dev(&self.col[k], col_eq)))
            .sum::<f64>()
            / n as f64
    }
}

/// Plays `rounds` rounds of `game` between two fresh learners with `cfg`, recording both
/// policies every `record_every` rounds.
pub fn self_play(
    game: &MatrixGame,
    cfg: GraWoLFConfig,
    rounds: u64,
    record_every: u64,
    rng: &mut ChaCha8Rng,
) -> Result<MatrixHistory> {
    if record_every == 0 {
        return Err(invalid("matrix.record_every", "must be > 0"));
    }
    let fr = FeatureSet::new(game.rows(), 1, (0..game.rows() as u32).collect())?;
    let fc = FeatureSet::new(game.cols(), 1, (0..game.cols() as u32).collect())?;
    let mut row = GraWoLF::new(cfg, game.rows())?;
    let mut col = GraWoLF::new(cfg, game.cols())?;
    let mut hist = MatrixHistory::default();
    for k in 0..rounds {
        let pr = row.policy(&fr)?;
        let pc = col.policy(&fc)?;
        if k % record_every == 0 {
            hist.row.push(pr.clone());
            hist.col.push(pc.clone());
        }
        let i = sample(&pr, rng);
        let j = sample(&pc, rng);
        let r = game.payoff(i, j);
        row.critic_update(fr.action(i), r, 0.0, None)?;
        col.critic_update(fc.action(j), -r, 0.0, None)?;
        row.end_episode();
        col.end_episode();
        row.actor_update(&fr, 0.0)?;
        col.actor_update(&fc, 0.0)?;
    }
    Ok(hist)
}
