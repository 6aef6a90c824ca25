//! Reproduces the paper's evaluation of GraWoLF on the attacker/defender task in-process:
//! self-play training, learned vs random policies, challengers for WoLF / Slow / Fast (the
//! ablation of the WoLF rate), learning curves of the three, winning-rate shares,
//! stochasticity and training throughput. Every table in one run, each figure with its 95 %
//! Student-t interval over the repeats, written as markdown and JSON.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Parser;
use multibot_core::stats::MeanCi;
use multibot_game::Role;
use multibot_learning::{challenge, evaluate, Brain, RateMode, Session, SessionConfig};
use serde::Serialize;

#[derive(Parser, Debug)]
#[command(about = "GraWoLF benchmark: the paper's simulation experiments")]
struct Args {
    /// Independent repeats (the paper: 9).
    #[arg(long, default_value_t = 20)]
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
    /// Quick mode: 2 repeats, 400 trials, 200 evaluation trials, curve points every 100
    /// (seconds).
    #[arg(long)]
    quick: bool,
    /// Repeats run in parallel on this many threads (0: one per core; timings then share
    /// the cores).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Challengers per policy: 3 trains one against the policy after 3/4, 7/8 and all of the
    /// training (the paper's protocol), 2 after 7/8 and all, 1 only against the final policy.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(1..=3))]
    snapshots: u8,
    /// Learning curves: evaluate the self-play policies every N training trials (0: none).
    #[arg(long, default_value_t = 500)]
    curve_every: u64,
    /// Evaluation trials per learning-curve point and side.
    #[arg(long, default_value_t = 200)]
    curve_eval_trials: u64,
    /// Directory for `learning.md` and `learning.json` (the printed tables and numbers).
    #[arg(long, default_value = "target/bench/learning")]
    out: PathBuf,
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
    /// The arena: `paper` (obstacle avoidance, trials as long as the paper's) or `open`
    /// (robots shove each other; the attacker scores in about 1.3 s).
    #[arg(long, value_enum, default_value_t = ArenaArg::Paper)]
    arena: ArenaArg,
    /// Override the robots' speed limit (m/s).
    #[arg(long)]
    max_speed: Option<f64>,
    /// Override the robots' acceleration limit (m/s^2).
    #[arg(long)]
    max_acceleration: Option<f64>,
    /// Override the goal circle's radius (m).
    #[arg(long)]
    goal_radius: Option<f64>,
    /// Override the avoidance's clearance between the robots' edges (m).
    #[arg(long)]
    avoidance_margin: Option<f64>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum ArenaArg {
    Paper,
    Open,
}

impl Args {
    /// The session configuration of repeat seed `seed`, with the overrides applied.
    fn config(&self, seed: u64) -> SessionConfig {
        let mut c = SessionConfig {
            seed,
            game: match self.arena {
                ArenaArg::Paper => multibot_game::GameConfig::default(),
                ArenaArg::Open => multibot_game::GameConfig::open(),
            },
            ..SessionConfig::default()
        };
        let g = &mut c.game;
        g.max_speed = self.max_speed.unwrap_or(g.max_speed);
        g.max_acceleration = self.max_acceleration.unwrap_or(g.max_acceleration);
        g.goal_radius = self.goal_radius.unwrap_or(g.goal_radius);
        g.avoidance_margin = self.avoidance_margin.unwrap_or(g.avoidance_margin);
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
    /// Mean trial length (s) of random against random.
    r_v_r_seconds: f64,
    /// Per mode: (trial, L v R, R v L) at each learning-curve point.
    curves: [Vec<(u64, f64, f64)>; 3],
}

const MODES: [RateMode; 3] = [RateMode::Wolf, RateMode::Slow, RateMode::Fast];

/// Mean and 95 % interval over the repeats (the values are finite by construction).
fn ci(xs: &[f64]) -> MeanCi {
    MeanCi::of(xs).expect("bench figures are never NaN")
}

/// Seconds equivalent of an expected discounted reward `gamma^T`.
fn seconds(v: f64, gamma: f64) -> String {
    if v > 0.0 {
        format!("{:.1} s", v.ln() / gamma.ln())
    } else {
        "inf".into()
    }
}

/// The training trials after which challengers are trained against the policy.
fn snapshots(args: &Args) -> Vec<u64> {
    let all = [args.trials * 3 / 4, args.trials * 7 / 8, args.trials];
    all[3 - args.snapshots as usize..].to_vec()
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
    out.r_v_r_seconds = rr.stats.duration_sum / rr.stats.trials as f64;
    let snaps = snapshots(args);
    let mut stops = snaps.clone();
    if args.curve_every > 0 {
        stops.extend((0..=args.trials).step_by(args.curve_every as usize));
    }
    stops.sort_unstable();
    stops.dedup();
    for (m, mode) in MODES.into_iter().enumerate() {
        let mut cfg = base;
        cfg.learner.rate_mode = mode;
        let mut s = Session::self_play(cfg)?;
        let mut snapshots = Vec::new();
        let t0 = Instant::now();
        let mut decisions = 0;
        let mut eval_secs = 0.0;
        for &until in &stops {
            let n = until - s.trial();
            let every = args.progress;
            if n > 0 {
                s.run(n, every, &mut |p| {
                    eprintln!(
                        "repeat {r} {}: trial {} attacker E[gamma^T] {:.3} scored {:.0}%",
                        mode.name(),
                        p.trial,
                        p.recent.expected_attacker_reward(),
                        100.0 * p.recent.score_rate()
                    )
                })?;
            }
            let (a, d) = (s.attacker().brain().frozen(), s.defender().brain().frozen());
            if args.curve_every > 0 && until % args.curve_every == 0 {
                let te = Instant::now();
                let c = SessionConfig {
                    seed: seed + 500 + until,
                    ..base
                };
                let lr = evaluate(&c, &a, &Brain::Random, args.curve_eval_trials)?;
                let rl = evaluate(&c, &Brain::Random, &d, args.curve_eval_trials)?;
                out.curves[m].push((
                    until,
                    lr.stats.expected_attacker_reward(),
                    rl.stats.expected_attacker_reward(),
                ));
                eval_secs += te.elapsed().as_secs_f64();
            }
            if snaps.contains(&until) {
                snapshots.push((a, d));
            }
        }
        let secs = t0.elapsed().as_secs_f64() - eval_secs;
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

/// One line of a table, printed and kept for the markdown file.
struct Report(String);

impl Report {
    fn line(&mut self, l: impl AsRef<str>) {
        println!("{}", l.as_ref());
        self.0 += l.as_ref();
        self.0.push('\n');
    }
}

/// A figure and its interval, for the JSON file.
#[derive(Serialize)]
struct Figure {
    name: String,
    #[serde(flatten)]
    value: MeanCi,
    paper: Option<String>,
}

fn main() -> Result<()> {
    let mut args = Args::parse();
    if args.quick {
        args.repeats = 2;
        args.trials = 400;
        args.eval_trials = 200;
        args.curve_every = 100;
        args.curve_eval_trials = 100;
    }
    anyhow::ensure!(args.repeats > 0, "--repeats must be > 0");
    anyhow::ensure!(args.trials >= 8, "--trials must be >= 8");
    anyhow::ensure!(args.eval_trials > 0, "--eval-trials must be > 0");
    anyhow::ensure!(
        args.curve_every == 0 || args.curve_eval_trials > 0,
        "--curve-eval-trials must be > 0"
    );
    let threads = if args.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        args.threads
    }
    .min(args.repeats as usize);
    args.config(args.seed).validate()?;
    let t_all = Instant::now();
    // Repeats are handed to the threads one at a time (a shared counter), so a slow repeat
    // does not hold the others back.
    let next = std::sync::atomic::AtomicU64::new(0);
    let results = std::sync::Mutex::new(Vec::<(u64, Result<Repeat>)>::new());
    std::thread::scope(|sc| {
        for _ in 0..threads {
            sc.spawn(|| loop {
                let r = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                if r >= args.repeats {
                    break;
                }
                let res = run_repeat(&args, r);
                eprintln!(
                    "repeat {r} done ({:.0} s into the bench)",
                    t_all.elapsed().as_secs_f64()
                );
                results
                    .lock()
                    .expect("no thread panics holding it")
                    .push((r, res));
            });
        }
    });
    let mut results = results.into_inner().expect("threads joined");
    results.sort_by_key(|(r, _)| *r);
    let mut reps = Vec::new();
    for (r, res) in results {
        reps.push(res.with_context(|| format!("repeat {r}"))?);
    }
    let gamma = args.config(args.seed).learner.gamma;
    let game = args.config(args.seed).game;
    let col = |f: &dyn Fn(&Repeat) -> f64| reps.iter().map(f).collect::<Vec<_>>();
    let mut figures: Vec<Figure> = Vec::new();
    let mut fig = |name: &str, v: MeanCi, paper: Option<&str>| {
        figures.push(Figure {
            name: name.into(),
            value: v,
            paper: paper.map(String::from),
        });
        v
    };
    let mut rep = Report(String::new());
    rep.line(format!(
        "GraWoLF bench: {} repeats x {} self-play trials, {} evaluation trials, seed {}, {} thread(s)",
        args.repeats, args.trials, args.eval_trials, args.seed, threads
    ));
    rep.line(format!(
        "arena {:?}: goal radius {} m, attacker {} m out, {} m/s, {} m/s^2, avoidance {} (margin {} m); \
         figures are mean ± 95 % t-interval over the repeats",
        args.arena,
        game.goal_radius,
        game.attacker_distance,
        game.max_speed,
        game.max_acceleration,
        if game.avoidance { "on" } else { "off" },
        game.avoidance_margin
    ));
    rep.line("");
    rep.line("Table 1: attacker's expected discounted reward against the random policy");
    rep.line(format!(
        "{:<8} {:>16} {:>8}",
        "match", "E[gamma^T]", "~time"
    ));
    let t1 = [
        ("L v R", col(&|x| x.l_v_r)),
        ("R v R", col(&|x| x.r_v_r)),
        ("R v L", col(&|x| x.r_v_l)),
        ("L v L", col(&|x| x.l_v_l)),
    ];
    for (name, v) in &t1 {
        let c = fig(name, ci(v), None);
        rep.line(format!(
            "{name:<8} {:>16} {:>8}",
            c.text(1.0, 3),
            seconds(c.mean, gamma)
        ));
    }
    let rvr_len = fig(
        "R v R mean trial length (s)",
        ci(&col(&|x| x.r_v_r_seconds)),
        Some("2.7-7.2 s (Figures 2-3 range)"),
    );
    rep.line(format!(
        "R v R trials last {} s on average (the paper's Figures 2-3 span 2.7-7.2 s)",
        rvr_len.text(1.0, 2)
    ));
    let att = fig(
        "attacker gain L v R - R v R",
        MeanCi::paired(&t1[0].1, &t1[1].1).expect("equal lengths"),
        Some("positive"),
    );
    let def = fig(
        "defender gain R v R - R v L",
        MeanCi::paired(&t1[1].1, &t1[2].1).expect("equal lengths"),
        Some("positive, larger than the attacker's"),
    );
    let verdict = |c: &MeanCi| {
        if c.excludes_zero() && c.mean > 0.0 {
            "yes"
        } else if c.excludes_zero() {
            "NO (worse)"
        } else {
            "not significant"
        }
    };
    rep.line(format!(
        "learning improves on the random start (paired): attacker {} {}, defender {} {}",
        att.text(1.0, 3),
        verdict(&att),
        def.text(1.0, 3),
        verdict(&def)
    ));
    rep.line("");
    rep.line(format!(
        "Table 2: worst case against a challenger trained {} trials (policies after {:?} trials, averaged; the paper: 3/4, 7/8, all)",
        args.trials,
        snapshots(&args)
    ));
    rep.line("defender worst case = challenger attacker's reward (lower is better); attacker worst case = its reward vs the challenger defender (higher is better)");
    rep.line(format!(
        "{:<6} {:>18} {:>18}",
        "rate", "defender worst", "attacker worst"
    ));
    let worst_d: Vec<Vec<f64>> = (0..3).map(|m| col(&|x| x.worst[m].0)).collect();
    let worst_a: Vec<Vec<f64>> = (0..3).map(|m| col(&|x| x.worst[m].1)).collect();
    for (m, mode) in MODES.iter().enumerate() {
        let d = fig(
            &format!("{} defender worst", mode.name()),
            ci(&worst_d[m]),
            None,
        );
        let a = fig(
            &format!("{} attacker worst", mode.name()),
            ci(&worst_a[m]),
            None,
        );
        rep.line(format!(
            "{:<6} {:>18} {:>18}",
            mode.name(),
            d.text(1.0, 3),
            a.text(1.0, 3)
        ));
    }
    rep.line("WoLF against each fixed rate, paired over repeats (defender: Slow/Fast - WoLF, attacker: WoLF - Slow/Fast; > 0 favours WoLF):");
    for (m, paper_d, paper_a) in [(1, "WoLF better", "tie"), (2, "WoLF better", "WoLF better")] {
        let name = MODES[m].name();
        let d = fig(
            &format!("defender WoLF advantage over {name}"),
            MeanCi::paired(&worst_d[m], &worst_d[0]).expect("equal lengths"),
            Some(paper_d),
        );
        let a = fig(
            &format!("attacker WoLF advantage over {name}"),
            MeanCi::paired(&worst_a[0], &worst_a[m]).expect("equal lengths"),
            Some(paper_a),
        );
        rep.line(format!(
            "  vs {name:<5} defender {:>16} ({}; paper: {paper_d})   attacker {:>16} ({}; paper: {paper_a})",
            d.text(1.0, 3),
            verdict(&d),
            a.text(1.0, 3),
            verdict(&a)
        ));
    }
    if args.curve_every > 0 {
        rep.line("");
        rep.line(format!(
            "Learning curves: the self-play policies after N trials against the random policy ({} evaluation trials per point)",
            args.curve_eval_trials
        ));
        rep.line("L v R: the learned attacker (higher is better); R v L: the learned defender (lower is better)");
        let mut head = format!("{:>6}", "trial");
        for mode in MODES {
            head += &format!(
                " {:>15} {:>15}",
                format!("{} L v R", mode.name()),
                format!("{} R v L", mode.name())
            );
        }
        rep.line(head);
        let points = reps[0].curves[0].len();
        for k in 0..points {
            let trial = reps[0].curves[0][k].0;
            let mut line = format!("{trial:>6}");
            for (m, mode) in MODES.iter().enumerate() {
                let lr = ci(&col(&|x| x.curves[m][k].1));
                let rl = ci(&col(&|x| x.curves[m][k].2));
                fig(&format!("curve {} L v R at {trial}", mode.name()), lr, None);
                fig(&format!("curve {} R v L at {trial}", mode.name()), rl, None);
                line += &format!(" {:>15} {:>15}", lr.text(1.0, 3), rl.text(1.0, 3));
            }
            rep.line(line);
        }
    }
    for (title, rows) in [
        (
            "Table 3: share of actor updates with the winning rate (WoLF self-play)",
            [
                ("attacker winning share", col(&|x| x.win_share.0), "92.3 %"),
                ("defender winning share", col(&|x| x.win_share.1), "84.2 %"),
            ],
        ),
        (
            "Table 4: stochasticity, mean probability of the most probable action (L v L evaluation)",
            [
                ("attacker most probable action", col(&|x| x.max_prob.0), "~40 %"),
                ("defender most probable action", col(&|x| x.max_prob.1), "~70 %"),
            ],
        ),
    ] {
        rep.line("");
        rep.line(title);
        for (name, values, paper) in rows {
            let c = fig(name, ci(&values), Some(paper));
            let who = name.split(' ').next().expect("a role first");
            rep.line(format!("{who} {:>14} %  (paper {paper})", c.text(100.0, 1)));
        }
    }
    rep.line("");
    rep.line(format!(
        "Table 5: throughput (one core per repeat; {threads} thread(s), so figures share the cores)"
    ));
    let rt = ci(&col(&|x| x.random_trials_per_s)).mean;
    let tt = ci(&col(&|x| x.train_trials_per_s)).mean;
    let ts = ci(&col(&|x| x.train_seconds)).mean;
    let dpt = ci(&col(&|x| x.decisions_per_trial)).mean;
    rep.line(format!(
        "baseline: random v random play       {rt:>9.0} trials/s"
    ));
    rep.line(format!(
        "self-play training (both learning)   {tt:>9.0} trials/s  = {:.2} x baseline",
        tt / rt
    ));
    rep.line(format!(
        "{} self-play trials of one repeat     {ts:>9.2} s (target < 60 s)",
        args.trials
    ));
    rep.line(format!("decisions per trial (both agents)    {dpt:>9.1}"));
    let table = 1u64 << SessionConfig::default().tiles.table_bits;
    let ua = ci(&col(&|x| x.used_features.0 as f64)).mean;
    let ud = ci(&col(&|x| x.used_features.1 as f64)).mean;
    rep.line(format!(
        "hash table occupancy after training: attacker {:.1}%, defender {:.1}% of {table}",
        100.0 * ua / table as f64,
        100.0 * ud / table as f64
    ));
    let total = t_all.elapsed().as_secs_f64();
    rep.line(format!("total bench time {total:.1} s"));
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let md_path = args.out.join("learning.md");
    std::fs::write(&md_path, format!("# learning_bench\n\n```\n{}```\n", rep.0))
        .with_context(|| format!("writing {}", md_path.display()))?;
    let doc = serde_json::json!({
        "repeats": args.repeats, "trials": args.trials, "eval_trials": args.eval_trials,
        "seed": args.seed, "arena": format!("{:?}", args.arena),
        "game": {
            "goal_radius": game.goal_radius, "attacker_distance": game.attacker_distance,
            "max_speed": game.max_speed, "max_acceleration": game.max_acceleration,
            "avoidance": game.avoidance, "avoidance_margin": game.avoidance_margin,
            "trial_duration": game.trial_duration, "latency": game.latency,
        },
        "figures": figures,
        "throughput": {"random_trials_per_s": rt, "train_trials_per_s": tt,
                       "train_seconds": ts, "decisions_per_trial": dpt},
        "total_s": total,
    });
    let json_path = args.out.join("learning.json");
    let body = serde_json::to_string_pretty(&doc).context("encoding learning.json")?;
    std::fs::write(&json_path, body + "\n")
        .with_context(|| format!("writing {}", json_path.display()))?;
    println!("wrote {}", md_path.display());
    println!("wrote {}", json_path.display());
    Ok(())
}
