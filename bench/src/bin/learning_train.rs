//! Trains a GraWoLF attacker and defender in self-play, in-process against the simulator's
//! game arena, and saves them as a checkpoint that `multibot_learner` plays over ROS 2.
//!
//! `learning_train --out policy.mbgw [--trials 4000] [--every 200] [--resume] [--seed 1]`
//!
//! Progress is printed every `--every` trials, and the checkpoint is written then
//! (atomically: a crash or Ctrl-C never leaves a half-written file). Ctrl-C stops after the
//! current trial and saves; `--resume` continues a checkpoint exactly where it stopped
//! (the same as one uninterrupted run).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use clap::Parser;
use multibot_learning::{Session, SessionConfig};

#[derive(Parser)]
#[command(about = "Self-play GraWoLF training against the simulator's game arena")]
struct Args {
    /// Checkpoint file to write (and to resume from with --resume).
    #[arg(long)]
    out: PathBuf,
    /// Trials to train in this run.
    #[arg(long, default_value_t = 4000)]
    trials: u64,
    /// Progress and checkpoint period (trials).
    #[arg(long, default_value_t = 200)]
    every: u64,
    /// Continue from the checkpoint at --out.
    #[arg(long)]
    resume: bool,
    /// Seed of a new session.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn main() -> ExitCode {
    let a = Args::parse();
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        if let Err(e) = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst)) {
            eprintln!("learning_train: cannot install the Ctrl-C handler: {e}");
        }
    }
    let mut session = if a.resume {
        match Session::load(&a.out) {
            Ok(s) => s,
            Err(e) => {
                eprintln!(
                    "learning_train: cannot resume from {}: {e}",
                    a.out.display()
                );
                return ExitCode::from(2);
            }
        }
    } else {
        let cfg = SessionConfig {
            seed: a.seed,
            ..SessionConfig::default()
        };
        match Session::self_play(cfg) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("learning_train: {e}");
                return ExitCode::from(2);
            }
        }
    };
    let every = a.every.max(1);
    let start = Instant::now();
    let mut done = 0;
    println!(
        "training {} trials from trial {} (checkpoint {} every {every} trials)",
        a.trials,
        session.trial(),
        a.out.display()
    );
    while done < a.trials && !stop.load(Ordering::SeqCst) {
        let n = every.min(a.trials - done);
        // Chunks of at most 10 trials so that Ctrl-C is answered within milliseconds.
        let mut chunk = multibot_learning::RunStats::default();
        let mut left = n;
        while left > 0 && !stop.load(Ordering::SeqCst) {
            let k = left.min(10);
            match session.run_quiet(k) {
                Ok(s) => {
                    chunk.trials += s.trials;
                    chunk.scored += s.scored;
                    chunk.attacker_return_sum += s.attacker_return_sum;
                    chunk.duration_sum += s.duration_sum;
                }
                Err(e) => {
                    eprintln!("learning_train: training failed: {e}");
                    return ExitCode::from(1);
                }
            }
            left -= k;
        }
        done += n - left;
        if let Err(e) = session.save(&a.out) {
            eprintln!("learning_train: cannot save {}: {e}", a.out.display());
            return ExitCode::from(1);
        }
        println!(
            "trial {:>6}  attacker scored {:5.1}%  discounted reward {:.3}  {:.0} trials/s  saved",
            session.trial(),
            100.0 * chunk.score_rate(),
            chunk.expected_attacker_reward(),
            done as f64 / start.elapsed().as_secs_f64().max(1e-9)
        );
    }
    if stop.load(Ordering::SeqCst) {
        println!(
            "interrupted: {} trials trained, checkpoint saved at trial {}",
            done,
            session.trial()
        );
        return ExitCode::from(130);
    }
    println!(
        "done: {} trials in {:.1} s",
        done,
        start.elapsed().as_secs_f64()
    );
    ExitCode::SUCCESS
}
