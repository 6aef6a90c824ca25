//! `explore_bench --ablations`: does the paper's mechanism act? The Renyi utility's
//! dependence on the predicted uncertainty (alpha = 1 + 1/sigma) is switched off and
//! rescaled with everything else equal, on the same starts and seeds:
//!
//! - `SH`: Shannon only (the paper's baseline);
//! - `A-opt`: the proposed utility as shipped (predicted sigma, `unknown_prior` 0.45);
//! - `A-opt, p'=0.5`: without our `unknown_prior` (the literal eq. 11: a never-seen cell
//!   is worth nothing for any alpha);
//! - `A-opt, sigma fixed`: every plan gets the median predicted sigma of the `A-opt` runs
//!   (one alpha: the uncertainty mechanism off);
//! - `A-opt, sigma/median`: ours, not the paper's: sigma divided by that median, so alpha is
//!   about 2 where the Renyi gain is sensitive to it (instead of 100 to 1000).
//!
//! Per variant: the mean over runs of each run's P75 current-pose uncertainty, the explored
//! share and the paper's Table II columns (free, occupied, BAC) with 95 % intervals, the
//! alphas the chosen plans had, and the paired differences against `A-opt`.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::{Context, Result};
use multibot_core::stats::MeanCi;
use multibot_explore::scenario::{run, ExploreScenario, RunRecord};
use multibot_explore::{CovarianceMode, Optimality, PlannerConfig, SigmaMode, Utility};
use multibot_sim::World;
use serde::Serialize;

use crate::report::{percentile, PAPER_LESS_PERCENT};

/// P5, P50 and P95 of the chosen plans' alphas.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AlphaRange {
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
}

/// One configuration of the ablation.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Short label (table row).
    pub label: String,
    /// What it changes, in words.
    pub what: String,
    /// The planner configuration (utility included).
    pub config: PlannerConfig,
}

fn a_opt() -> Utility {
    Utility::Renyi {
        criterion: Optimality::A,
        mode: CovarianceMode::Full,
    }
}

/// The variants that need no measured sigma.
pub fn first_variants() -> Vec<Variant> {
    let d = PlannerConfig::default();
    vec![
        Variant {
            label: "SH".into(),
            what: "Shannon only (the paper's baseline)".into(),
            config: PlannerConfig {
                utility: Utility::Shannon,
                ..d
            },
        },
        Variant {
            label: "A-opt".into(),
            what: "as shipped: predicted sigma, unknown_prior 0.45".into(),
            config: PlannerConfig {
                utility: a_opt(),
                ..d
            },
        },
        Variant {
            label: "A-opt, p'=0.5".into(),
            what: "without unknown_prior (literal eq. 11: unknown cells worth 0)".into(),
            config: PlannerConfig {
                utility: a_opt(),
                unknown_prior: 0.5,
                ..d
            },
        },
    ]
}

/// The variants built on the median predicted sigma of the `A-opt` runs.
pub fn second_variants(median_sigma: f64) -> Vec<Variant> {
    let d = PlannerConfig::default();
    vec![
        Variant {
            label: "A-opt, sigma fixed".into(),
            what: format!("sigma fixed at the A-opt median {median_sigma:.2e} (mechanism off)"),
            config: PlannerConfig {
                utility: a_opt(),
                sigma_mode: SigmaMode::Fixed(median_sigma),
                ..d
            },
        },
        Variant {
            label: "A-opt, sigma/median".into(),
            what: format!("ours: sigma / {median_sigma:.2e}, alpha 2 at the median"),
            config: PlannerConfig {
                utility: a_opt(),
                sigma_mode: SigmaMode::Normalised(median_sigma),
                ..d
            },
        },
    ]
}

/// What one run gives the tables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunFigures {
    /// P75 of the run's current-pose uncertainty samples.
    pub pose_p75: f64,
    /// Explored share at the last planning cycle.
    pub explored: f64,
    /// Final free, occupied and balanced accuracy.
    pub free: f64,
    /// See `free`.
    pub occupied: f64,
    /// See `free`.
    pub balanced: f64,
    /// Accepted loop closures.
    pub closures: f64,
}

impl RunFigures {
    /// From a finished run.
    pub fn of(r: &RunRecord) -> RunFigures {
        let mut u = r.pose_uncertainty.clone();
        u.sort_by(f64::total_cmp);
        RunFigures {
            pose_p75: percentile(&u, 0.75),
            explored: r.explored.last().map_or(0.0, |e| e.1),
            free: r.accuracy.free,
            occupied: r.accuracy.occupied,
            balanced: r.accuracy.balanced,
            closures: r.closures as f64,
        }
    }
}

/// Paired differences against the `A-opt` variant (same start and seed; pairs where both
/// finished).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Paired {
    /// Pairs.
    pub pairs: usize,
    /// `100 (x - A-opt) / A-opt` of the per-run P75 pose uncertainty (%).
    pub pose_p75_percent: MeanCi,
    /// Explored share, this minus A-opt (fraction).
    pub explored: MeanCi,
    /// BAC, this minus A-opt (fraction).
    pub balanced: MeanCi,
}

/// One variant's results (fractions, not percent).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VariantResult {
    /// Label.
    pub label: String,
    /// What it changes.
    pub what: String,
    /// The planner's `unknown_prior`.
    pub unknown_prior: f64,
    /// The planner's sigma mode.
    pub sigma_mode: String,
    /// Runs that finished.
    pub runs: usize,
    /// Runs that returned an error (left out).
    pub failed_runs: usize,
    /// Per-run P75 of the current-pose uncertainty.
    pub pose_p75: MeanCi,
    /// P75 of all scans of all runs pooled (the main bench's figure).
    pub pooled_pose_p75: f64,
    /// Final explored share.
    pub explored: MeanCi,
    /// Final free-cell accuracy (Table II).
    pub free: MeanCi,
    /// Final wall-surface accuracy (Table II).
    pub occupied: MeanCi,
    /// Final balanced accuracy (Table II).
    pub balanced: MeanCi,
    /// Accepted loop closures per run.
    pub closures: MeanCi,
    /// Alpha of the chosen plans, all cycles of all runs (absent for SH).
    pub chosen_alpha: Option<AlphaRange>,
    /// Against `A-opt` (absent for A-opt itself).
    pub vs_a_opt: Option<Paired>,
}

/// A-opt against SH at P75.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LessThanSh {
    /// `100 (SH - A-opt) / SH` of the pooled P75 (%).
    pub pooled_percent: f64,
    /// The same per pair of runs: mean and 95 % interval (%).
    pub paired_percent: MeanCi,
    /// The paper's (%).
    pub paper_percent: f64,
}

/// The ablation's report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AblationReport {
    /// World.
    pub map: String,
    /// Starts.
    pub starts: usize,
    /// Seeds per start.
    pub seeds: u64,
    /// Sim-time budget per run (s).
    pub budget_s: f64,
    /// Median predicted sigma over every candidate of every cycle of the A-opt runs.
    pub median_sigma: f64,
    /// Per variant, in order.
    pub variants: Vec<VariantResult>,
    /// A-opt against SH.
    pub a_opt_vs_sh: Option<LessThanSh>,
    /// Wall seconds.
    pub wall_s: f64,
}

/// One run: its record, or why it failed.
type Outcome = Result<RunRecord, String>;

/// Runs every (variant, start, seed) on up to two threads, printing a line per finished run.
/// Returns, per variant, one slot per (start, seed) pair in order.
fn run_all(
    variants: &[Variant],
    world: &World,
    starts: &[(f64, f64, f64)],
    seeds: u64,
    budget: f64,
    clock: &(dyn Fn() -> f64 + Sync),
) -> Vec<Vec<Outcome>> {
    let pairs: Vec<(usize, u64)> = (0..starts.len())
        .flat_map(|si| (0..seeds).map(move |s| (si, s)))
        .collect();
    let jobs: Vec<(usize, usize)> = (0..variants.len())
        .flat_map(|v| (0..pairs.len()).map(move |p| (v, p)))
        .collect();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let slots: Mutex<Vec<Vec<Option<Outcome>>>> =
        Mutex::new(vec![vec![None; pairs.len()]; variants.len()]);
    let threads = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .min(2);
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some(&(v, p)) = jobs.get(k) else { break };
                let (si, seed) = pairs[p];
                let sc = ExploreScenario::new(
                    world.clone(),
                    starts[si],
                    variants[v].config.utility,
                    budget,
                    1 + seed + 100 * si as u64,
                );
                let t0 = clock();
                let r = run(&sc, &variants[v].config, clock).map_err(|e| e.to_string());
                let n = done.fetch_add(1, Ordering::SeqCst) + 1;
                match &r {
                    Ok(rec) => eprintln!(
                        "[{n}/{}] {:<20} start {si} seed {seed}: explored {:5.1} %, {:.1} s wall",
                        jobs.len(),
                        variants[v].label,
                        100.0 * rec.explored.last().map_or(0.0, |e| e.1),
                        clock() - t0
                    ),
                    Err(e) => eprintln!(
                        "[{n}/{}] {} start {si} seed {seed}: FAILED: {e}",
                        jobs.len(),
                        variants[v].label
                    ),
                }
                slots.lock().expect("slots")[v][p] = Some(r);
            });
        }
    });
    slots
        .into_inner()
        .expect("slots")
        .into_iter()
        .map(|v| v.into_iter().map(|r| r.expect("every job ran")).collect())
        .collect()
}

/// The median of the finite values (NaN for none).
fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    s.sort_by(f64::total_cmp);
    percentile(&s, 0.5)
}

fn mean_ci(v: &[f64]) -> MeanCi {
    MeanCi::of(v).unwrap_or(MeanCi {
        mean: f64::NAN,
        ci95: f64::NAN,
        n: v.len(),
    })
}

/// Summarises one variant's runs; `base` is A-opt's (paired by slot).
fn summarise(v: &Variant, runs: &[Outcome], base: Option<&[Outcome]>) -> VariantResult {
    let ok: Vec<&RunRecord> = runs.iter().filter_map(|r| r.as_ref().ok()).collect();
    let figs: Vec<RunFigures> = ok.iter().map(|r| RunFigures::of(r)).collect();
    let col = |f: fn(&RunFigures) -> f64| mean_ci(&figs.iter().map(f).collect::<Vec<_>>());
    let mut pooled: Vec<f64> = ok
        .iter()
        .flat_map(|r| r.pose_uncertainty.iter().copied())
        .collect();
    pooled.sort_by(f64::total_cmp);
    let mut alphas: Vec<f64> = ok
        .iter()
        .flat_map(|r| r.chosen_alphas.iter().copied())
        .filter(|a| a.is_finite())
        .collect();
    alphas.sort_by(f64::total_cmp);
    let vs_a_opt = base.map(|b| {
        let both: Vec<(RunFigures, RunFigures)> = runs
            .iter()
            .zip(b)
            .filter_map(|(x, y)| match (x, y) {
                (Ok(x), Ok(y)) => Some((RunFigures::of(x), RunFigures::of(y))),
                _ => None,
            })
            .collect();
        let d = |f: &dyn Fn(&RunFigures, &RunFigures) -> f64| {
            mean_ci(&both.iter().map(|(x, y)| f(x, y)).collect::<Vec<_>>())
        };
        Paired {
            pairs: both.len(),
            pose_p75_percent: d(&|x, y| 100.0 * (x.pose_p75 - y.pose_p75) / y.pose_p75),
            explored: d(&|x, y| x.explored - y.explored),
            balanced: d(&|x, y| x.balanced - y.balanced),
        }
    });
    VariantResult {
        label: v.label.clone(),
        what: v.what.clone(),
        unknown_prior: v.config.unknown_prior,
        sigma_mode: v.config.sigma_mode.label(),
        runs: ok.len(),
        failed_runs: runs.len() - ok.len(),
        pose_p75: col(|f| f.pose_p75),
        pooled_pose_p75: percentile(&pooled, 0.75),
        explored: col(|f| f.explored),
        free: col(|f| f.free),
        occupied: col(|f| f.occupied),
        balanced: col(|f| f.balanced),
        closures: col(|f| f.closures),
        chosen_alpha: (!alphas.is_empty()).then(|| AlphaRange {
            p5: percentile(&alphas, 0.05),
            p50: percentile(&alphas, 0.5),
            p95: percentile(&alphas, 0.95),
        }),
        vs_a_opt,
    }
}

/// Runs the ablation on `world` from `starts` x `seeds`, `budget` sim seconds each.
pub fn ablations(
    world: &World,
    starts: &[(f64, f64, f64)],
    seeds: u64,
    budget: f64,
    clock: &(dyn Fn() -> f64 + Sync),
) -> Result<AblationReport> {
    let t0 = clock();
    let first = first_variants();
    eprintln!(
        "ablations on {}: {} starts x {seeds} seeds x {} variants, then 2 more, {budget:.0} s each",
        world.name,
        starts.len(),
        first.len()
    );
    let mut runs = run_all(&first, world, starts, seeds, budget, clock);
    let a_opt_runs = &runs[1];
    let sigmas: Vec<f64> = a_opt_runs
        .iter()
        .filter_map(|r| r.as_ref().ok())
        .flat_map(|r| r.candidate_sigmas.iter().copied())
        .collect();
    let median_sigma = median(&sigmas);
    anyhow::ensure!(
        median_sigma.is_finite() && median_sigma > 0.0,
        "{}: the A-opt runs predicted no finite sigma (every run failed?)",
        world.name
    );
    eprintln!(
        "median predicted sigma of A-opt: {median_sigma:.3e} ({} candidates)",
        sigmas.len()
    );
    let second = second_variants(median_sigma);
    runs.extend(run_all(&second, world, starts, seeds, budget, clock));
    let variants: Vec<Variant> = first.into_iter().chain(second).collect();
    let base = runs[1].clone();
    let results: Vec<VariantResult> = variants
        .iter()
        .zip(&runs)
        .enumerate()
        .map(|(k, (v, r))| summarise(v, r, (k != 1).then_some(&base[..])))
        .collect();
    let a_opt_vs_sh = {
        let (sh, a) = (&results[0], &results[1]);
        let pairs: Vec<f64> = runs[0]
            .iter()
            .zip(&runs[1])
            .filter_map(|(s, a)| match (s, a) {
                (Ok(s), Ok(a)) => {
                    let (s, a) = (RunFigures::of(s).pose_p75, RunFigures::of(a).pose_p75);
                    Some(100.0 * (s - a) / s)
                }
                _ => None,
            })
            .collect();
        (sh.runs > 0 && a.runs > 0).then(|| LessThanSh {
            pooled_percent: 100.0 * (sh.pooled_pose_p75 - a.pooled_pose_p75) / sh.pooled_pose_p75,
            paired_percent: mean_ci(&pairs),
            paper_percent: PAPER_LESS_PERCENT,
        })
    };
    for r in &results {
        anyhow::ensure!(
            r.runs > 0,
            "{}: every run of {} failed (the errors above): no table",
            world.name,
            r.label
        );
    }
    Ok(AblationReport {
        map: world.name.clone(),
        starts: starts.len(),
        seeds,
        budget_s: budget,
        median_sigma,
        variants: results,
        a_opt_vs_sh,
        wall_s: clock() - t0,
    })
}

/// `1.23e-3 ± 4.5e-4` (the mean alone for one run).
fn sci(m: &MeanCi) -> String {
    if m.ci95.is_finite() {
        format!("{:.3e} ± {:.1e}", m.mean, m.ci95)
    } else {
        format!("{:.3e}", m.mean)
    }
}

fn pct(m: &MeanCi) -> String {
    m.text(100.0, 1)
}

/// The console and markdown table (the same lines).
pub fn table(r: &AblationReport) -> Vec<String> {
    let mut out = vec![
        format!(
            "ablations on {} ({} starts x {} seeds, {:.0} s budget; mean ± 95 % interval over runs; median predicted sigma {:.3e})",
            r.map, r.starts, r.seeds, r.budget_s, r.median_sigma
        ),
        String::new(),
        "| variant | runs | pose P75 (per run) | explored % | free % | occupied % | BAC % | closures | chosen alpha P5 / P50 / P95 | vs A-opt: pose P75 % | explored pts | BAC pts |".into(),
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|".into(),
    ];
    for v in &r.variants {
        let alpha = v.chosen_alpha.map_or("-".into(), |a| {
            format!("{:.3} / {:.3} / {:.3}", a.p5, a.p50, a.p95)
        });
        let (dp, de, db) = v
            .vs_a_opt
            .map_or(("-".into(), "-".into(), "-".into()), |p| {
                (
                    p.pose_p75_percent.text(1.0, 1),
                    pct(&p.explored),
                    pct(&p.balanced),
                )
            });
        out.push(format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {dp} | {de} | {db} |",
            v.label,
            v.runs,
            sci(&v.pose_p75),
            pct(&v.explored),
            pct(&v.free),
            pct(&v.occupied),
            pct(&v.balanced),
            v.closures.text(1.0, 1),
            alpha,
        ));
    }
    out.push(String::new());
    for v in &r.variants {
        out.push(format!(
            "- {}: {} ({} failed runs)",
            v.label, v.what, v.failed_runs
        ));
    }
    if let Some(l) = &r.a_opt_vs_sh {
        out.push(String::new());
        out.push(format!(
            "A-opt vs SH at P75 of the current-pose uncertainty: {:.1} % less (pooled scans), {} % less per pair of runs; paper: {} % less.",
            l.pooled_percent,
            l.paired_percent.text(1.0, 1),
            l.paper_percent
        ));
    }
    out.push(format!("wall time {:.0} s", r.wall_s));
    out
}

/// Writes `ablation.md` and `ablation.json` (every map's report) into `dir`; returns their
/// paths.
pub fn write(
    dir: &std::path::Path,
    reports: &[AblationReport],
    wall_s: f64,
) -> Result<Vec<std::path::PathBuf>> {
    let md = dir.join("ablation.md");
    let mut text = String::from(
        "# Exploration ablations

The paper's mechanism (alpha = 1 + 1/sigma of the \
         predicted covariance) switched off and rescaled, everything else equal, on the same \
         starts and seeds (`explore_bench --ablations`). Per run: the P75 of its current-pose \
         uncertainty samples (D-opt), final explored share, free / occupied / BAC accuracy \
         (the paper's Table II); mean ± 95 % Student-t interval over runs; paired \
         differences against A-opt over the same (start, seed).\n",
    );
    for r in reports {
        text += &format!("\n## {}\n\n{}\n", r.map, table(r).join("\n"));
    }
    text += &format!("\ntotal wall time {wall_s:.0} s\n");
    std::fs::write(&md, text).with_context(|| format!("writing {}", md.display()))?;
    let json = dir.join("ablation.json");
    let doc = serde_json::json!({ "maps": reports, "total_wall_s": wall_s });
    let body = serde_json::to_string_pretty(&doc).context("encoding the ablation report")?;
    std::fs::write(&json, body + "\n").with_context(|| format!("writing {}", json.display()))?;
    Ok(vec![md, json])
}
