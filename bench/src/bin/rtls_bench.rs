//! `rtls_bench`: the paper's three experiments (Kalman filter beside RTLS) and the cost per
//! update of ULV updating against recomputing the SVD, in one run.
//!
//! ```text
//! cargo run -p multibot-bench --release --bin rtls_bench -- --trials 1000 --seed 1
//! ```

use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::Parser;
use multibot_rtls::experiments::{
    experiment1, experiment2, experiment3, format_experiment, Comparison, ExperimentOptions,
    ExperimentResult,
};
use multibot_rtls::{Ulv, UlvConfig};
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;

/// Command-line options.
#[derive(Debug, Parser)]
#[command(about = "RTLS vs Kalman filter experiments and ULV-vs-SVD update cost")]
struct Args {
    /// Seeded trials per error group.
    #[arg(long, default_value_t = 1000)]
    trials: usize,
    /// Use the paper's trial counts (10, 4, 19) instead of --trials.
    #[arg(long)]
    paper_trials: bool,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Kalman filter initial standard deviation per start coordinate.
    #[arg(long, default_value_t = 1000.0)]
    kf_initial_std: f64,
    /// Converged = mean deviation stays below this fraction of the start distance.
    #[arg(long, default_value_t = 0.1)]
    settle_fraction: f64,
    /// Time budget per method and p, milliseconds (best of 5 slices is reported).
    #[arg(long, default_value_t = 200)]
    timing_ms: u64,
    /// Forgetting factor of the timed decompositions.
    #[arg(long, default_value_t = 0.99)]
    beta: f64,
    /// Skip the experiments.
    #[arg(long)]
    no_experiments: bool,
    /// Skip the timing.
    #[arg(long)]
    no_timing: bool,
    /// Also run the three experiments over a range of Kalman priors (1 to 1e5 per start
    /// coordinate; the paper gives none): does "RTLS converges faster" hinge on it?
    #[arg(long)]
    kf_prior_sweep: bool,
    /// Directory for `rtls.md` and `rtls.json` (the printed tables and their numbers).
    #[arg(long, default_value = "target/bench/rtls")]
    out: PathBuf,
}

/// One of the paper's experiments.
type Experiment = fn(&ExperimentOptions) -> Result<ExperimentResult, multibot_rtls::RtlsError>;

/// One Kalman prior of the sweep: each experiment's comparison.
#[derive(Debug, Serialize)]
struct SweepRow {
    kf_initial_std: f64,
    experiments: Vec<Comparison>,
}

/// One p of the timing.
#[derive(Debug, Serialize)]
struct TimingRow {
    p: usize,
    ulv_ns_per_update: f64,
    svd_ns_per_update: f64,
    svd_over_ulv: f64,
}

fn main() -> Result<()> {
    let args = Args::parse();
    let start = Instant::now();
    let mut md = String::from(
        "# RTLS bench\n\nThe paper's three experiments (Kalman filter beside RTLS) and the cost per \
         update of ULV updating against recomputing the SVD (`rtls_bench`).\n",
    );
    let mut experiments = vec![];
    let mut sweep = vec![];
    let mut costs = vec![];
    if !args.no_experiments {
        let base = ExperimentOptions {
            trials: args.trials,
            seed: args.seed,
            kf_initial_std: args.kf_initial_std,
            settle_fraction: args.settle_fraction,
            ..ExperimentOptions::default()
        };
        base.validate().context("invalid experiment options")?;
        let with_trials = |paper: usize| ExperimentOptions {
            trials: if args.paper_trials {
                paper
            } else {
                args.trials
            },
            ..base
        };
        let runs: [(Experiment, usize, &str); 3] = [
            (experiment1, 10, "experiment 1"),
            (experiment2, 4, "experiment 2"),
            (experiment3, 19, "experiment 3"),
        ];
        for (run, paper, what) in runs {
            let e: ExperimentResult = run(&with_trials(paper)).context(what)?;
            let text = format_experiment(&e);
            println!("{text}");
            md += &format!("\n```\n{text}```\n");
            experiments.push(e);
        }
        if args.kf_prior_sweep {
            let (rows, text) = prior_sweep(&base)?;
            md += &format!("\n```\n{text}```\n");
            sweep = rows;
        }
    }
    if !args.no_timing {
        let (rows, text) = timing(&args)?;
        md += &format!("\n```\n{text}```\n");
        costs = rows;
    }
    let total = start.elapsed().as_secs_f64();
    println!("total time {total:.1} s");
    md += &format!("\ntotal time {total:.1} s\n");
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let md_path = args.out.join("rtls.md");
    std::fs::write(&md_path, md).with_context(|| format!("writing {}", md_path.display()))?;
    let doc = serde_json::json!({
        "trials": args.trials, "paper_trials": args.paper_trials, "seed": args.seed,
        "kf_initial_std": args.kf_initial_std, "settle_fraction": args.settle_fraction,
        "experiments": experiments,
        "comparisons": experiments.iter().map(ExperimentResult::comparison).collect::<Vec<_>>(),
        "kf_prior_sweep": sweep, "timing": costs, "total_s": total,
    });
    let json_path = args.out.join("rtls.json");
    let body = serde_json::to_string_pretty(&doc).context("encoding rtls.json")?;
    std::fs::write(&json_path, body + "\n")
        .with_context(|| format!("writing {}", json_path.display()))?;
    println!("wrote {}", md_path.display());
    println!("wrote {}", json_path.display());
    Ok(())
}

/// Prints a line and keeps it for the markdown.
fn emit(text: &mut String, line: String) {
    println!("{line}");
    text.push_str(&line);
    text.push('\n');
}

/// The experiments' comparison (groups where RTLS converged at an earlier measurement, and
/// where it ended closer) for each Kalman prior standard deviation.
fn prior_sweep(base: &ExperimentOptions) -> Result<(Vec<SweepRow>, String)> {
    let priors = [1.0, 10.0, 100.0, 1e3, 1e4, 1e5];
    let mut text = String::new();
    emit(
        &mut text,
        format!(
            "== Kalman prior sweep ({} trials per group, seed {}): groups where RTLS converged faster / ended closer\n   (ended closer with the paired 95 % interval excluding zero: RTLS / KF)",
            base.trials, base.seed
        ),
    );
    let mut head = format!("{:>14}", "KF initial sd");
    for name in ["experiment 1", "experiment 2", "experiment 3"] {
        head += &format!(" {name:>30}");
    }
    emit(&mut text, head);
    let mut rows = vec![];
    for &sd in &priors {
        let o = ExperimentOptions {
            kf_initial_std: sd,
            ..*base
        };
        let mut line = format!("{sd:>14.0e}");
        let mut row = SweepRow {
            kf_initial_std: sd,
            experiments: vec![],
        };
        for run in [experiment1, experiment2, experiment3] {
            let c = run(&o)?.comparison();
            line += &format!(
                " {:>30}",
                format!(
                    "{}/{} faster, {}/{} closer ({}/{})",
                    c.rtls_faster,
                    c.groups,
                    c.rtls_closer,
                    c.groups,
                    c.rtls_significantly_closer,
                    c.kf_significantly_closer
                )
            );
            row.experiments.push(c);
        }
        emit(&mut text, line);
        rows.push(row);
    }
    Ok((rows, text))
}

/// ns per update of ULV updating and of recomputing the SVD, for each p.
fn timing(args: &Args) -> Result<(Vec<TimingRow>, String)> {
    let mut text = String::new();
    let ps = [3usize, 4, 6, 8, 12, 16, 24, 32, 48, 64];
    let budget = Duration::from_millis(args.timing_ms);
    emit(&mut text, format!(
        "== Cost per update, forgetting beta = {}: ULV updating (Stewart, refine_sweeps = 1) vs recomputing\n   the SVD of the accumulated weighted matrix (nalgebra SVD of [beta Sigma V^T; x^T], (p+1) x p,\n   which equals the SVD of all rows so far). Rows: Gaussian, last column = a^T x + noise.",
        args.beta
    ));
    emit(
        &mut text,
        format!(
            "{:>5} {:>14} {:>14} {:>10}",
            "p", "ULV ns/upd", "SVD ns/upd", "SVD/ULV"
        ),
    );
    let mut table = vec![];
    let mut ulv_ns = Vec::new();
    let mut svd_ns = Vec::new();
    for &p in &ps {
        let rows = test_rows(p, 2048, args.seed);
        // Best of 5 slices of the budget: the minimum is the least disturbed by other load.
        let slice = budget / 5;
        let mut u = f64::INFINITY;
        let mut s = f64::INFINITY;
        for _ in 0..5 {
            u = u.min(time_ulv(&rows, p, args.beta, slice)?);
            s = s.min(time_svd(&rows, p, args.beta, slice));
        }
        emit(
            &mut text,
            format!("{p:>5} {u:>14.0} {s:>14.0} {:>10.1}", s / u),
        );
        table.push(TimingRow {
            p,
            ulv_ns_per_update: u,
            svd_ns_per_update: s,
            svd_over_ulv: s / u,
        });
        ulv_ns.push(u);
        svd_ns.push(s);
    }
    let fit = |ys: &[f64], from: usize| {
        let xs: Vec<f64> = ps[from..].iter().map(|&p| (p as f64).ln()).collect();
        let ys: Vec<f64> = ys[from..].iter().map(|y| y.ln()).collect();
        slope(&xs, &ys)
    };
    let from12 = ps.iter().position(|&p| p >= 12).unwrap_or(0);
    emit(&mut text, format!(
        "   growth exponent (log-log least-squares slope of ns/update vs p): all p: ULV {:.2}, SVD {:.2}; p >= 12: ULV {:.2}, SVD {:.2}",
        fit(&ulv_ns, 0),
        fit(&svd_ns, 0),
        fit(&ulv_ns, from12),
        fit(&svd_ns, from12)
    ));
    Ok((table, text))
}

/// `n` rows of length p: Gaussian `a`, last entry `a^T x + 0.01 noise`.
fn test_rows(p: usize, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (p as u64) << 32);
    let mut g = || -> f64 { StandardNormal.sample(&mut rng) };
    let x: Vec<f64> = (0..p - 1).map(|_| g()).collect();
    (0..n)
        .map(|_| {
            let mut row: Vec<f64> = (0..p - 1).map(|_| g()).collect();
            let b = row.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>() + 0.01 * g();
            row.push(b);
            row
        })
        .collect()
}

fn time_ulv(rows: &[Vec<f64>], p: usize, beta: f64, budget: Duration) -> Result<f64> {
    let config = UlvConfig {
        forgetting: beta,
        ..UlvConfig::default()
    };
    let mut ulv = Ulv::new(p, config)?;
    for row in rows.iter().take(2 * p) {
        ulv.update(row)?;
    }
    let start = Instant::now();
    let mut n = 0usize;
    while n < 64 || start.elapsed() < budget {
        for row in rows.iter().skip(n % rows.len()).take(64) {
            ulv.update(black_box(row))?;
            n += 1;
        }
    }
    black_box(ulv.l());
    Ok(start.elapsed().as_nanos() as f64 / n as f64)
}

fn time_svd(rows: &[Vec<f64>], p: usize, beta: f64, budget: Duration) -> f64 {
    // B = Sigma V^T of everything so far (p x p); new SVD of [beta B; x^T].
    let mut b = DMatrix::<f64>::zeros(p, p);
    let mut m = DMatrix::<f64>::zeros(p + 1, p);
    let mut step = |row: &[f64], b: &mut DMatrix<f64>| {
        m.rows_mut(0, p).copy_from(&(&*b * beta));
        m.row_mut(p).copy_from_slice(row);
        let svd = m.clone().svd(false, true);
        if let Some(v_t) = svd.v_t {
            *b = DMatrix::from_diagonal(&DVector::from_iterator(
                p,
                svd.singular_values.iter().copied(),
            )) * v_t;
        }
    };
    for row in rows.iter().take(2 * p) {
        step(row, &mut b);
    }
    let start = Instant::now();
    let mut n = 0usize;
    while n < 8 || start.elapsed() < budget {
        for row in rows.iter().skip(n % rows.len()).take(8) {
            step(black_box(row), &mut b);
            n += 1;
        }
    }
    black_box(&b);
    start.elapsed().as_nanos() as f64 / n as f64
}

/// Least-squares slope of `ys` against `xs`.
fn slope(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}
