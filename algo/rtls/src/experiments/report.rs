//! Plain-text tables of an experiment's results (KF beside RTLS per group).

use std::fmt::Write;

use super::{settle_index, ExperimentResult};

/// Formats `value` in at most 8 characters.
fn num(value: f64) -> String {
    if !value.is_finite() {
        format!("{value:>8}")
    } else if value.abs() >= 1e6 {
        format!("{value:>8.1e}")
    } else if value.abs() >= 100.0 {
        format!("{value:>8.1}")
    } else {
        format!("{value:>8.2}")
    }
}

/// `12.3 ± 1.4` in at most 19 characters (the mean alone for one trial).
fn interval(m: &multibot_core::stats::MeanCi) -> String {
    if m.ci95.is_finite() {
        format!("{} ± {}", num(m.mean).trim(), num(m.ci95).trim())
    } else {
        num(m.mean).trim().to_string()
    }
}

/// The experiment as text: mean deviation per measurement (KF | RTLS per group), the table
/// after the last measurement (means, medians, convergence index, RTLS failures) and the
/// summary line against the paper.
pub fn format_experiment(result: &ExperimentResult) -> String {
    let mut out = String::new();
    let measurements = result.groups.first().map_or(0, |g| g.kf_mean.len());
    let _ = writeln!(
        out,
        "== {}\n   {} trials per group (paper: {}); mean deviation of the estimated start from the true start",
        result.name, result.trials, result.paper_trials
    );
    let _ = write!(out, "{:>5}", "meas");
    for g in &result.groups {
        let _ = write!(out, " | {:^17}", g.label);
    }
    let _ = write!(out, "\n{:>5}", "");
    for _ in &result.groups {
        let _ = write!(out, " | {:>8} {:>8}", "KF", "RTLS");
    }
    out.push('\n');
    for k in 0..measurements {
        let _ = write!(out, "{:>5}", k + 1);
        for g in &result.groups {
            let _ = write!(out, " | {} {}", num(g.kf_mean[k]), num(g.rtls_mean[k]));
        }
        out.push('\n');
    }
    let _ = writeln!(
        out,
        "\n   After {measurements} measurements (converged = mean deviation stays <= {:.1}, i.e. {:.0}% of the mean start distance {:.1}):",
        result.settle_threshold,
        100.0 * result.settle_threshold / result.mean_start_distance,
        result.mean_start_distance
    );
    let _ = writeln!(
        out,
        "   {:<14} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9} {:>7} {:>8} {:>19}",
        "group",
        "KF mean",
        "RTLS",
        "KF med",
        "RTLS med",
        "KF conv",
        "RTLS conv",
        "no-sol",
        "KF sd(R)",
        "KF-RTLS (95 %)"
    );
    let conv = |s: Option<usize>| s.map_or("never".to_string(), |k| k.to_string());
    for g in &result.groups {
        let last = measurements.saturating_sub(1);
        let _ = writeln!(
            out,
            "   {:<14} {} {} {} {} {:>9} {:>9} {:>7} {} {:>19}",
            g.label,
            num(g.kf_mean[last]),
            num(g.rtls_mean[last]),
            num(g.kf_median[last]),
            num(g.rtls_median[last]),
            conv(settle_index(&g.kf_mean, result.settle_threshold)),
            conv(settle_index(&g.rtls_mean, result.settle_threshold)),
            g.rtls_failures,
            num(g.kf_measurement_std),
            interval(&g.final_kf_minus_rtls),
        );
    }
    let c = result.comparison();
    let _ = writeln!(
        out,
        "   RTLS converged faster in {}/{} groups and ended closer in {}/{} (paper: {}).",
        c.rtls_faster, c.groups, c.rtls_closer, c.groups, result.paper_claim
    );
    let _ = writeln!(
        out,
        "   Paired per trial, 95 % interval excluding zero: RTLS closer in {}/{}, KF closer in {}/{}.",
        c.rtls_significantly_closer, c.groups, c.kf_significantly_closer, c.groups
    );
    out
}
