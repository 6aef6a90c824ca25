//! Reproduces the paper's evaluation of GraWoLF on the attacker/defender task in-process:
//! self-play training, learned vs random policies, challengers for WoLF / Slow / Fast,
//! winning-rate shares, stochasticity and training throughput. Every table in one run.

use std::time::Instant;

use anyhow::{Context, Result};
use clap::Parser;
use multibot_game::Role;
use multibot_learning::{challenge, evaluate, Brain, RateMode, Session, SessionConfig};

#[derive(Parser, Debug)]
#[command(about = "GraWoLF benchmark: the paper's simulation experiments")]
struct Args {
    /// Independent repeats (the paper: 9).
    #[arg(long, default_value_t = 9)]
    repeats: u64,
    /// Self-play training trials per repeat (the paper: 4000); challengers train as long.
    #[arg(long, default_value_t = 4000)]
    trials: u64,
    /// Evaluation trials per measurement (the paper: 1000).
    #[arg(long, default_value_t = 1000)]
    eval_trials: u64,
    /// Base seed (repeat r uses seed + 1000 r).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Quick mode: 1 repeat, 400 trials, 200 evaluation trials (under a minute).
    #[arg(long)]
    quick: bool,
    /// Repeats run in parallel on this many threads (timings then share the cores).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Progress line every N training trials (0: one line per phase).
    #[arg(long, default_value_t = 0)]
    progress: u64,
    /// Override the actor's winning rate `delta_w` (default: GraWoLFConfig::default()).
    #[arg(long)]
    win_rate: Option<f64>,
    /// Override the actor's losing rate `delta_l`.
    #[arg(long)]
    lose_rate: Option<f64>,
    /// Override the critic rate `alpha_0`.
    #[arg(long)]
    critic_rate: Option<f64>,
    /// Override the Sarsa trace parameter `lambda`.
    #[arg(long)]
    lambda: Option<f64>,
}

impl Args {
    /// The session configuration of repeat seed `seed`, with the overrides applied.
    fn config(&self, seed: u64) -> SessionConfig {
        let mut c = SessionConfig {
            seed,
            ..SessionConfig::default()
        };
        let l = &mut c.learner;
        l.win_rate = self.win_rate.unwrap_or(l.win_rate);
        l.lose_rate = self.lose_rate.unwrap_or(l.lose_rate);
        l.critic_rate = self.critic_rate.unwrap_or(l.critic_rate);
        l.lambda = self.lambda.unwrap_or(l.lambda);
        c
    }
}

/// Results of one repeat.
#[derive(Debug, Clone, Default)]
struct Repeat {
    r_v_r: f64,
    l_v_r: f64,
    r_v_l: f64,
    l_v_l: f64,
    /// Per mode (WoLF, Slow, Fast): defender's and attacker's worst case (attacker's
    /// expected reward against the challenger), averaged over the snapshots.
    worst: [(f64, f64); 3],
    win_share: (f64, f64),
    max_prob: (f64, f64),
    used_features: (usize, usize),
    random_trials_per_s: f64,
    train_trials_per_s: f64,
    train_seconds: f64,
    decisions_per_trial: f64,
}

fn mean_std(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let v = if xs.len() > 1 {
        xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (m, v.sqrt())
}

/// Seconds equivalent of an expected discounted reward `gamma^T`.
fn seconds(v: f64, gamma: f64) -> String {
    if v > 0.0 {
        format!("{:.1} s", v.ln() / gamma.ln())
    } else {
        "inf".into()
    }
}

fn run_repeat(args: &Args, r: u64) -> Result<Repeat> {
    let seed = args.seed + 1000 * r;
    let base = args.config(seed);
    base.validate()?;
    let mut out = Repeat::default();
    // Baseline: random against random (also the throughput baseline).
    let t0 = Instant::now();
    let rr = evaluate(&base, &Brain::Random, &Brain::Random, args.eval_trials)?;
    out.random_trials_per_s = args.eval_trials as f64 / t0.elapsed().as_secs_f64();
    out.r_v_r = rr.stats.expected_attacker_reward();
    let snaps = [args.trials * 3 / 4, args.trials * 7 / 8, args.trials];
    for (m, mode) in [RateMode::Wolf, RateMode::Slow, RateMode::Fast]
        .into_iter()
        .enumerate()
    {
        let mut cfg = base;
        cfg.learner.rate_mode = mode;
        let mut s = Session::self_play(cfg)?;
        let mut snapshots = Vec::new();
        let t0 = Instant::now();
        let mut decisions = 0;
        for &until in &snaps {
            let n = until - s.trial();
            let every = args.progress;
            s.run(n, every, &mut |p| {
                eprintln!(
                    "repeat {r} {}: trial {} attacker E[gamma^T] {:.3} scored {:.0}%",
                    mode.name(),
                    p.trial,
                    p.recent.expected_attacker_reward(),
                    100.0 * p.recent.score_rate()
                )
            })?;
            snapshots.push((s.attacker().brain().frozen(), s.defender().brain().frozen()));
        }
        let secs = t0.elapsed().as_secs_f64();
        decisions += s.attacker().stats().decisions + s.defender().stats().decisions;
        eprintln!(
            "repeat {r} {}: {} self-play trials in {secs:.1} s",
            mode.name(),
            args.trials
        );
        if mode == RateMode::Wolf {
            out.train_seconds = secs;
            out.train_trials_per_s = args.trials as f64 / secs;
            out.decisions_per_trial = decisions as f64 / args.trials as f64;
            let la = s.attacker().brain();
            let ld = s.defender().brain();
            let share = |b: &Brain| b.learner().map_or(0.0, |l| l.winning_share());
            out.win_share = (share(la), share(ld));
            let used = |b: &Brain| b.learner().map_or(0, |l| l.used_features());
            out.used_features = (used(la), used(ld));
            out.l_v_r = evaluate(&base, la, &Brain::Random, args.eval_trials)?
                .stats
                .expected_attacker_reward();
            out.r_v_l = evaluate(&base, &Brain::Random, ld, args.eval_trials)?
                .stats
                .expected_attacker_reward();
            let ll = evaluate(&base, la, ld, args.eval_trials)?;
            out.l_v_l = ll.stats.expected_attacker_reward();
            out.max_prob = (ll.attacker_max_probability, ll.defender_max_probability);
        }
        let (mut wd, mut wa) = (0.0, 0.0);
        for (k, (a, d)) in snapshots.iter().enumerate() {
            let c = SessionConfig {
                seed: seed + 100 + k as u64,
                ..base
            };
            wd += challenge(&c, d, Role::Defender, args.trials, args.eval_trials)?
                .stats
                .expected_attacker_reward();
            wa += challenge(&c, a, Role::Attacker, args.trials, args.eval_trials)?
                .stats
                .expected_attacker_reward();
        }
        out.worst[m] = (wd / snaps.len() as f64, wa / snaps.len() as f64);
        eprintln!(
            "repeat {r} {}: challengers done (defender worst {:.3}, attacker worst {:.3})",
            mode.name(),
            out.worst[m].0,
            out.worst[m].1
        );
    }
    Ok(out)
}

fn main() -> Result<()> {
    let mut args = Args::parse();
    if args.quick {
        args.repeats = 1;
        args.trials = 400;
        args.eval_trials = 200;
    }
    anyhow::ensure!(args.repeats > 0, "--repeats must be > 0");
    anyhow::ensure!(args.trials >= 8, "--trials must be >= 8");
    anyhow::ensure!(args.eval_trials > 0, "--eval-trials must be > 0");
    let threads = args.threads.max(1);
    let t_all = Instant::now();
    let mut results: Vec<(u64, Result<Repeat>)> = Vec::new();
    let reps: Vec<u64> = (0..args.repeats).collect();
    for chunk in reps.chunks(threads) {
        std::thread::scope(|sc| {
            let handles: Vec<_> = chunk
                .iter()
                .map(|&r| {
                    let a = &args;
                    (r, sc.spawn(move || run_repeat(a, r)))
                })
                .collect();
            for (r, h) in handles {
                results.push((r, h.join().expect("repeat thread panicked")));
            }
        });
    }
    let mut reps = Vec::new();
    for (r, res) in results {
        reps.push(res.with_context(|| format!("repeat {r}"))?);
    }
    let gamma = SessionConfig::default().learner.gamma;
    let col = |f: &dyn Fn(&Repeat) -> f64| mean_std(&reps.iter().map(f).collect::<Vec<_>>());
    println!(
        "GraWoLF bench: {} repeats x {} self-play trials, {} evaluation trials, seed {}, {} thread(s)",
        args.repeats, args.trials, args.eval_trials, args.seed, threads
    );
    println!();
    println!("Table 1: attacker's expected discounted reward against the random policy (mean +- std over repeats)");
    println!("{:<10} {:>8} {:>8} {:>10}", "match", "mean", "std", "~time");
    for (name, f) in [
        ("L v R", &(|x: &Repeat| x.l_v_r) as &dyn Fn(&Repeat) -> f64),
        ("R v R", &|x: &Repeat| x.r_v_r),
        ("R v L", &|x: &Repeat| x.r_v_l),
        ("L v L", &|x: &Repeat| x.l_v_l),
    ] {
        let (m, s) = col(f);
        println!("{name:<10} {m:>8.3} {s:>8.3} {:>10}", seconds(m, gamma));
    }
    let (lr, _) = col(&|x| x.l_v_r);
    let (rr, _) = col(&|x| x.r_v_r);
    let (rl, _) = col(&|x| x.r_v_l);
    println!(
        "learning improves on the random start: attacker {} (L v R > R v R), defender {} (R v L < R v R)",
        if lr > rr { "yes" } else { "NO" },
        if rl < rr { "yes" } else { "NO" }
    );
    println!();
    println!("Table 2: worst case against a challenger trained {} trials (policies after {}/{}/{} trials, averaged)", args.trials, args.trials * 3 / 4, args.trials * 7 / 8, args.trials);
    println!("defender worst case = challenger attacker's reward (lower is better); attacker worst case = its reward vs the challenger defender (higher is better)");
    println!(
        "{:<6} {:>16} {:>16}",
        "rate", "defender worst", "attacker worst"
    );
    for (m, mode) in [RateMode::Wolf, RateMode::Slow, RateMode::Fast]
        .iter()
        .enumerate()
    {
        let (dm, ds) = col(&|x| x.worst[m].0);
        let (am, as_) = col(&|x| x.worst[m].1);
        println!(
            "{:<6} {dm:>9.3} +-{ds:.3} {am:>9.3} +-{as_:.3}",
            mode.name()
        );
    }
    println!();
    println!("Table 3: share of actor updates with the winning rate (WoLF self-play)");
    let (wa, sa) = col(&|x| x.win_share.0);
    let (wd, sd) = col(&|x| x.win_share.1);
    println!(
        "attacker {:>6.1}% +-{:.1}  (paper 92.3%)",
        100.0 * wa,
        100.0 * sa
    );
    println!(
        "defender {:>6.1}% +-{:.1}  (paper 84.2%)",
        100.0 * wd,
        100.0 * sd
    );
    println!();
    println!(
        "Table 4: stochasticity, mean probability of the most probable action (L v L evaluation)"
    );
    let (pa, psa) = col(&|x| x.max_prob.0);
    let (pd, psd) = col(&|x| x.max_prob.1);
    println!(
        "attacker {:>6.1}% +-{:.1}  (paper ~40%)",
        100.0 * pa,
        100.0 * psa
    );
    println!(
        "defender {:>6.1}% +-{:.1}  (paper ~70%)",
        100.0 * pd,
        100.0 * psd
    );
    println!();
    println!("Table 5: throughput (one core per repeat; {threads} thread(s))");
    let (rt, _) = col(&|x| x.random_trials_per_s);
    let (tt, _) = col(&|x| x.train_trials_per_s);
    let (ts, _) = col(&|x| x.train_seconds);
    let (dpt, _) = col(&|x| x.decisions_per_trial);
    println!("baseline: random v random play       {rt:>9.0} trials/s");
    println!(
        "self-play training (both learning)   {tt:>9.0} trials/s  = {:.2} x baseline",
        tt / rt
    );
    println!(
        "{} self-play trials of one repeat     {ts:>9.2} s (target < 60 s)",
        args.trials
    );
    println!("decisions per trial (both agents)    {dpt:>9.1}");
    let table = 1u64 << SessionConfig::default().tiles.table_bits;
    let (ua, _) = col(&|x| x.used_features.0 as f64);
    let (ud, _) = col(&|x| x.used_features.1 as f64);
    println!(
        "hash table occupancy after training: attacker {:.1}%, defender {:.1}% of {table}",
        100.0 * ua / table as f64,
        100.0 * ud / table as f64
    );
    println!("total bench time {:.1} s", t_all.elapsed().as_secs_f64());
    Ok(())
}
