//! The bench's numbers and how they are printed and saved: percentiles of pooled samples,
//! mean ± sd over runs, explored share against sim time, the console table rows, the
//! markdown report and the JSON report (same numbers).

use multibot_explore::scenario::RunRecord;
use serde::Serialize;

/// The paper's reduction of the P75 current-pose uncertainty by A-opt against SH (%).
pub const PAPER_LESS_PERCENT: f64 = 49.7;

/// Nearest-rank percentile of ascending `sorted`: element `round((n - 1) q)`; NaN when empty.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    sorted[k]
}

/// Mean and population standard deviation; (NaN, NaN) for no values.
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
    (m, var.sqrt())
}

/// Explored share at sim time `t`: the value of the last planning cycle at or before `t`
/// (`explored` is `(time, share)` in time order), 0 before the first cycle.
pub fn explored_at(explored: &[(f64, f64)], t: f64) -> f64 {
    explored
        .iter()
        .take_while(|e| e.0 <= t + 1e-9)
        .last()
        .map_or(0.0, |e| e.1)
}

/// Mean over `runs` of [`explored_at`] at each of `times`: `(t, mean share)`.
pub fn mean_explored(runs: &[&RunRecord], times: &[f64]) -> Vec<(f64, f64)> {
    times
        .iter()
        .map(|&t| {
            let v: Vec<f64> = runs.iter().map(|r| explored_at(&r.explored, t)).collect();
            (t, mean_sd(&v).0)
        })
        .collect()
}

/// `step, 2 step, ...` up to `end` (inclusive within 1e-9).
pub fn time_marks(step: f64, end: f64) -> Vec<f64> {
    (1..)
        .map(|k| k as f64 * step)
        .take_while(|t| *t <= end + 1e-9)
        .collect()
}

/// P50, P75, P95 of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 75th percentile.
    pub p75: f64,
    /// 95th percentile.
    pub p95: f64,
}

impl Percentiles {
    /// Nearest-rank percentiles of ascending `sorted`.
    pub fn of_sorted(sorted: &[f64]) -> Self {
        Percentiles {
            p50: percentile(sorted, 0.5),
            p75: percentile(sorted, 0.75),
            p95: percentile(sorted, 0.95),
        }
    }
}

/// Mean and population standard deviation over runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeanSd {
    /// Mean.
    pub mean: f64,
    /// Population standard deviation.
    pub sd: f64,
}

impl MeanSd {
    /// Of `f` over `runs`.
    fn over(runs: &[&RunRecord], f: impl Fn(&RunRecord) -> f64) -> Self {
        let (mean, sd) = mean_sd(&runs.iter().map(|r| f(r)).collect::<Vec<_>>());
        MeanSd { mean, sd }
    }
}

/// One strategy's results on one map (fractions, not percent).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrategySummary {
    /// Utility label (SH, A-opt, D-opt, E-opt, NF).
    pub label: String,
    /// Runs that finished.
    pub runs: usize,
    /// Runs that returned an error (left out of every figure).
    pub failed_runs: usize,
    /// Samples pooled for the uncertainty percentiles (one per scan per run).
    pub samples: usize,
    /// Current-pose uncertainty (D-opt of the 3x3 covariance) percentiles, pooled scans.
    pub pose_uncertainty: Percentiles,
    /// Pose-history uncertainty (running mean of the above) percentiles, pooled scans.
    pub history_uncertainty: Percentiles,
    /// Free-cell accuracy at the end of the run.
    pub free: MeanSd,
    /// Occupied (wall-surface) accuracy at the end of the run.
    pub occupied: MeanSd,
    /// Balanced accuracy, mean of the two.
    pub balanced: MeanSd,
    /// Explored share at the last planning cycle.
    pub explored_final: MeanSd,
    /// Mean distance driven (m).
    pub distance_m: f64,
    /// Mean accepted SLAM loop closures per run.
    pub closures: f64,
    /// Mean abandoned actions per run.
    pub failures: f64,
    /// Wall milliseconds per planning cycle, all runs pooled (machine-dependent).
    pub plan_ms_per_cycle: f64,
    /// Mean explored share at 30 s steps: (sim s, share).
    pub explored_vs_time: Vec<(f64, f64)>,
}

impl StrategySummary {
    /// Summarises the finished `runs` of one strategy; `marks` are the explored-share times.
    pub fn from_runs(label: &str, runs: &[&RunRecord], failed_runs: usize, marks: &[f64]) -> Self {
        let sorted = |f: fn(&RunRecord) -> &Vec<f64>| {
            let mut v: Vec<f64> = runs.iter().flat_map(|r| f(r).iter().copied()).collect();
            v.sort_by(f64::total_cmp);
            v
        };
        let pose = sorted(|r| &r.pose_uncertainty);
        let hist = sorted(|r| &r.history_uncertainty);
        let mean = |f: fn(&RunRecord) -> f64| MeanSd::over(runs, f).mean;
        let cycles: usize = runs.iter().map(|r| r.cycles).sum();
        let secs: f64 = runs.iter().map(|r| r.planning_seconds).sum();
        StrategySummary {
            label: label.to_string(),
            runs: runs.len(),
            failed_runs,
            samples: pose.len(),
            pose_uncertainty: Percentiles::of_sorted(&pose),
            history_uncertainty: Percentiles::of_sorted(&hist),
            free: MeanSd::over(runs, |r| r.accuracy.free),
            occupied: MeanSd::over(runs, |r| r.accuracy.occupied),
            balanced: MeanSd::over(runs, |r| r.accuracy.balanced),
            explored_final: MeanSd::over(runs, |r| r.explored.last().map_or(0.0, |e| e.1)),
            distance_m: mean(|r| r.distance),
            closures: mean(|r| r.closures as f64),
            failures: mean(|r| r.failures as f64),
            plan_ms_per_cycle: 1e3 * secs / cycles.max(1) as f64,
            explored_vs_time: mean_explored(runs, marks),
        }
    }
}

/// A-opt against SH at the P75 of the current-pose uncertainty.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AOptVsSh {
    /// A-opt's P75.
    pub a_opt_p75: f64,
    /// SH's P75.
    pub sh_p75: f64,
    /// `100 (SH - A-opt) / SH`: how much less uncertain A-opt is (%).
    pub less_percent: f64,
    /// The paper's figure (%).
    pub paper_less_percent: f64,
}

impl AOptVsSh {
    /// From the two strategies' summaries.
    pub fn new(a_opt: &StrategySummary, sh: &StrategySummary) -> Self {
        let (a, s) = (a_opt.pose_uncertainty.p75, sh.pose_uncertainty.p75);
        AOptVsSh {
            a_opt_p75: a,
            sh_p75: s,
            less_percent: 100.0 * (s - a) / s,
            paper_less_percent: PAPER_LESS_PERCENT,
        }
    }

    /// The console line.
    pub fn line(&self) -> String {
        format!(
            "A-opt vs SH at P75 of current-pose uncertainty: {:.2e} vs {:.2e} -> A-opt {} ({:+.1}% less; paper: {PAPER_LESS_PERCENT}% less)",
            self.a_opt_p75,
            self.sh_p75,
            if self.a_opt_p75 < self.sh_p75 {
                "LESS uncertain"
            } else {
                "NOT less uncertain"
            },
            self.less_percent
        )
    }
}

/// One map's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapReport {
    /// World name.
    pub map: String,
    /// Start poses.
    pub starts: usize,
    /// Seeds per start.
    pub seeds: u64,
    /// Sim-time budget per run (s).
    pub budget_s: f64,
    /// Per strategy, in bench order.
    pub strategies: Vec<StrategySummary>,
    /// A-opt against SH (absent if either strategy is missing).
    pub a_opt_vs_sh: Option<AOptVsSh>,
    /// PNG files written for this map.
    pub plots: Vec<String>,
}

/// One row of the planning-cycle timing on the synthetic 400 x 400 grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleTiming {
    /// Utility label.
    pub label: String,
    /// Wall milliseconds per planning cycle.
    pub ms_per_cycle: f64,
    /// Against nearest frontier, measured in the same run.
    pub ratio_to_nearest_frontier: f64,
    /// Candidates the cycle returned.
    pub candidates: usize,
}

impl CycleTiming {
    /// The console line.
    pub fn line(&self) -> String {
        format!(
            "{:<10} {:7.1} ms/cycle  ({:4.1}x nearest frontier)  {} candidates",
            self.label, self.ms_per_cycle, self.ratio_to_nearest_frontier, self.candidates
        )
    }
}

/// Everything the bench measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchReport {
    /// `--quick` run.
    pub quick: bool,
    /// Per map.
    pub maps: Vec<MapReport>,
    /// Planning-cycle time on the 400 x 400 grid.
    pub planning_cycle: Vec<CycleTiming>,
    /// Wall seconds of the whole bench.
    pub total_wall_s: f64,
}

/// Header of the console strategy table.
pub fn table_header() -> String {
    format!(
        "{:<6} | pose D-opt P50 / P75 / P95      | history P50 / P75 / P95      | free          occupied      BAC    | explored | dist m | closures | fail | plan ms/cycle",
        "util"
    )
}

/// One console row of the strategy table.
pub fn table_row(s: &StrategySummary) -> String {
    let (p, h) = (s.pose_uncertainty, s.history_uncertainty);
    format!(
        "{:<6} | {:.2e} / {:.2e} / {:.2e} | {:.2e} / {:.2e} / {:.2e} | {:5.1}±{:4.1}% {:5.1}±{:4.1}% {:5.1}% | {:6.1}%  | {:6.1} | {:8.1} | {:4.1} | {:6.1}",
        s.label,
        p.p50,
        p.p75,
        p.p95,
        h.p50,
        h.p75,
        h.p95,
        100.0 * s.free.mean,
        100.0 * s.free.sd,
        100.0 * s.occupied.mean,
        100.0 * s.occupied.sd,
        100.0 * s.balanced.mean,
        100.0 * s.explored_final.mean,
        s.distance_m,
        s.closures,
        s.failures,
        s.plan_ms_per_cycle,
    )
}

/// The console "explored share vs sim time" block at `marks` (one row per strategy).
pub fn explored_block(marks: &[f64], rows: &[(String, Vec<(f64, f64)>)]) -> Vec<String> {
    let head: Vec<String> = marks.iter().map(|t| format!("{t:>6.0}s")).collect();
    let mut out = vec![format!("explored share vs sim time: {}", head.join(" "))];
    for (label, curve) in rows {
        let cells: Vec<String> = curve
            .iter()
            .map(|(_, v)| format!("{:6.1}%", 100.0 * v))
            .collect();
        out.push(format!("  {:<25} {}", label, cells.join(" ")));
    }
    out
}

fn pm(m: MeanSd) -> String {
    format!("{:.1} ± {:.1} %", 100.0 * m.mean, 100.0 * m.sd)
}

/// The markdown report: per map the uncertainty percentiles, accuracy and explored share
/// tables, then A-opt vs SH and the planning-cycle times.
pub fn markdown(r: &BenchReport) -> String {
    let mut s = String::from("# Exploration bench results\n\n");
    s += "Current-pose uncertainty: D-opt `det(Sigma)^(1/3)` of the SLAM's 3x3 current-pose \
          covariance at every scan; pose-history uncertainty: its running mean over the run. \
          Percentiles are nearest-rank order statistics of all scans of all runs pooled. \
          Accuracy is the mean ± population sd over runs at the end of the budget.";
    s += if r.quick { " `--quick` run.\n" } else { "\n" };
    for m in &r.maps {
        s += &format!(
            "\n## {} ({} starts x {} seeds, {:.0} s budget)\n\n",
            m.map, m.starts, m.seeds, m.budget_s
        );
        s += "| strategy | runs | pose P50 | pose P75 | pose P95 | history P50 | history P75 | history P95 |\n";
        s += "|---|---:|---:|---:|---:|---:|---:|---:|\n";
        for x in &m.strategies {
            let (p, h) = (x.pose_uncertainty, x.history_uncertainty);
            s += &format!(
                "| {} | {} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} |\n",
                x.label, x.runs, p.p50, p.p75, p.p95, h.p50, h.p75, h.p95
            );
        }
        s += "\n| strategy | free | occupied | BAC | explored (final) | distance m | closures | failures | plan ms/cycle |\n";
        s += "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        for x in &m.strategies {
            s += &format!(
                "| {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} |\n",
                x.label,
                pm(x.free),
                pm(x.occupied),
                pm(x.balanced),
                pm(x.explored_final),
                x.distance_m,
                x.closures,
                x.failures,
                x.plan_ms_per_cycle
            );
        }
        if let Some(first) = m.strategies.first() {
            s += "\nExplored share (mean over runs) against sim time:\n\n| strategy |";
            for (t, _) in &first.explored_vs_time {
                s += &format!(" {t:.0} s |");
            }
            s += "\n|---|";
            s += &"---:|".repeat(first.explored_vs_time.len());
            s += "\n";
            for x in &m.strategies {
                s += &format!("| {} |", x.label);
                for (_, v) in &x.explored_vs_time {
                    s += &format!(" {:.1} % |", 100.0 * v);
                }
                s += "\n";
            }
        }
        if !m.plots.is_empty() {
            s += "\nPlots: ";
            s += &m
                .plots
                .iter()
                .map(|p| format!("`{p}`"))
                .collect::<Vec<_>>()
                .join(", ");
            s += "\n";
        }
    }
    s += "\n## A-opt vs SH at P75 of the current-pose uncertainty\n\n";
    s += "| map | A-opt P75 | SH P75 | A-opt less uncertain by | paper |\n|---|---:|---:|---:|---:|\n";
    for m in &r.maps {
        if let Some(a) = m.a_opt_vs_sh {
            s += &format!(
                "| {} | {:.2e} | {:.2e} | {:+.1} % | {:.1} % |\n",
                m.map, a.a_opt_p75, a.sh_p75, a.less_percent, a.paper_less_percent
            );
        }
    }
    s += "\n## Planning-cycle time on a 400 x 400 grid\n\n";
    s += "Frontiers, candidate plans and utilities of one cycle; wall time on the bench \
          machine, ratios against nearest frontier measured in the same run.\n\n";
    s += "| utility | ms/cycle | x nearest frontier | candidates |\n|---|---:|---:|---:|\n";
    for c in &r.planning_cycle {
        s += &format!(
            "| {} | {:.1} | {:.2} | {} |\n",
            c.label, c.ms_per_cycle, c.ratio_to_nearest_frontier, c.candidates
        );
    }
    s += &format!("\nTotal wall time {:.1} s.\n", r.total_wall_s);
    s
}

#[cfg(test)]
#[path = "report_tests.rs"]
mod tests;
