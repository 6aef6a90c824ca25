use super::*;
use multibot_explore::scenario::Accuracy;

fn record(pose: &[f64], explored: &[(f64, f64)], free: f64, occupied: f64) -> RunRecord {
    let mut hist = vec![];
    let mut sum = 0.0;
    for (k, p) in pose.iter().enumerate() {
        sum += p;
        hist.push(sum / (k + 1) as f64);
    }
    RunRecord {
        pose_uncertainty: pose.to_vec(),
        history_uncertainty: hist,
        explored: explored.to_vec(),
        accuracy: Accuracy {
            free,
            occupied,
            balanced: 0.5 * (free + occupied),
        },
        cycles: 4,
        planning_seconds: 0.2,
        distance: 10.0,
        closures: 3,
        failures: 1,
        ..RunRecord::default()
    }
}

#[test]
fn percentiles_known_answers() {
    let v = [1.0, 2.0, 3.0, 4.0, 5.0];
    assert_eq!(percentile(&v, 0.5), 3.0);
    assert_eq!(percentile(&v, 0.75), 4.0); // round(4 * 0.75) = 3
    assert_eq!(percentile(&v, 0.95), 5.0); // round(3.8) = 4
    assert_eq!(percentile(&v, 0.0), 1.0);
    assert_eq!(percentile(&v, 1.0), 5.0);
    assert_eq!(percentile(&[7.0], 0.3), 7.0);
    assert!(percentile(&[], 0.5).is_nan());
    // 20 values 0..19: P95 = element round(19 * 0.95) = round(18.05) = 18.
    let w: Vec<f64> = (0..20).map(f64::from).collect();
    let p = Percentiles::of_sorted(&w);
    assert_eq!((p.p50, p.p75, p.p95), (10.0, 14.0, 18.0));
}

#[test]
fn mean_sd_known_answers() {
    assert_eq!(
        mean_sd(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]),
        (5.0, 2.0)
    );
    assert_eq!(mean_sd(&[3.0]), (3.0, 0.0));
    let (m, s) = mean_sd(&[]);
    assert!(m.is_nan() && s.is_nan());
}

#[test]
fn explored_share_is_the_last_cycle_at_or_before_t() {
    let e = [(0.1, 0.1), (8.0, 0.2), (16.0, 0.3)];
    assert_eq!(explored_at(&e, 0.0), 0.0);
    assert_eq!(explored_at(&e, 0.1), 0.1);
    assert_eq!(explored_at(&e, 8.0), 0.2);
    assert_eq!(explored_at(&e, 15.9), 0.2);
    assert_eq!(explored_at(&e, 100.0), 0.3);
    assert_eq!(explored_at(&[], 5.0), 0.0);
    let a = record(&[1.0], &e, 0.5, 0.5);
    let b = record(&[1.0], &[(5.0, 0.5)], 0.5, 0.5);
    assert_eq!(
        mean_explored(&[&a, &b], &[1.0, 10.0, 20.0]),
        vec![(1.0, 0.05), (10.0, 0.35), (20.0, 0.4)]
    );
    assert_eq!(
        time_marks(30.0, 180.0),
        [30.0, 60.0, 90.0, 120.0, 150.0, 180.0]
    );
    assert_eq!(time_marks(30.0, 60.0), [30.0, 60.0]);
    assert_eq!(time_marks(30.0, 20.0), Vec::<f64>::new());
}

fn two_runs() -> (RunRecord, RunRecord) {
    (
        record(&[4.0, 2.0, 3.0], &[(1.0, 0.2), (30.0, 0.6)], 0.6, 0.2),
        record(&[1.0, 5.0], &[(1.0, 0.1), (29.0, 0.4)], 0.8, 0.4),
    )
}

#[test]
fn strategy_summary_known_answer() {
    let (a, b) = two_runs();
    let s = StrategySummary::from_runs("SH", &[&a, &b], 1, &[30.0, 60.0]);
    assert_eq!((s.runs, s.failed_runs, s.samples), (2, 1, 5));
    // Pooled sorted 1 2 3 4 5.
    assert_eq!(
        s.pose_uncertainty,
        Percentiles {
            p50: 3.0,
            p75: 4.0,
            p95: 5.0
        }
    );
    // Running means: 4, 3, 3 and 1, 3 -> sorted 1 3 3 3 4.
    assert_eq!(
        s.history_uncertainty,
        Percentiles {
            p50: 3.0,
            p75: 3.0,
            p95: 4.0
        }
    );
    let close = |x: f64, y: f64| (x - y).abs() < 1e-12;
    assert!(close(s.free.mean, 0.7) && close(s.free.sd, 0.1));
    assert!(close(s.occupied.mean, 0.3) && close(s.occupied.sd, 0.1));
    assert!(close(s.balanced.mean, 0.5) && close(s.balanced.sd, 0.1));
    assert!(close(s.explored_final.mean, 0.5) && close(s.explored_final.sd, 0.1));
    assert_eq!((s.distance_m, s.closures, s.failures), (10.0, 3.0, 1.0));
    assert!(close(s.plan_ms_per_cycle, 50.0)); // 0.4 s over 8 cycles
    assert_eq!(s.explored_vs_time.len(), 2);
    assert!(close(s.explored_vs_time[0].1, 0.5) && close(s.explored_vs_time[1].1, 0.5));
    let none = StrategySummary::from_runs("NF", &[], 5, &[30.0]);
    assert!(none.pose_uncertainty.p50.is_nan() && none.free.mean.is_nan());
}

#[test]
fn console_lines_keep_their_format() {
    let (a, b) = two_runs();
    let s = StrategySummary::from_runs("A-opt", &[&a, &b], 0, &[30.0]);
    assert_eq!(
        table_row(&s),
        "A-opt  | 3.00e0 / 4.00e0 / 5.00e0 | 3.00e0 / 3.00e0 / 4.00e0 |  70.0±10.0%  30.0±10.0%  50.0% |   50.0%  |   10.0 |      3.0 |  1.0 |   50.0"
    );
    assert!(table_header().starts_with("util   | pose D-opt P50 / P75 / P95 "));
    let block = explored_block(
        &[30.0, 60.0],
        &[("SH".into(), vec![(30.0, 0.364), (60.0, 0.518)])],
    );
    assert_eq!(block[0], "explored share vs sim time:     30s     60s");
    assert_eq!(block[1], format!("  {:<25}   36.4%   51.8%", "SH"));
    let sh = StrategySummary {
        pose_uncertainty: Percentiles {
            p50: 1.0,
            p75: 1.98e-3,
            p95: 3.0,
        },
        ..s.clone()
    };
    let a_opt = StrategySummary {
        pose_uncertainty: Percentiles {
            p50: 1.0,
            p75: 1.36e-3,
            p95: 3.0,
        },
        ..s.clone()
    };
    let v = AOptVsSh::new(&a_opt, &sh);
    assert!((v.less_percent - 100.0 * 0.62 / 1.98).abs() < 1e-9);
    assert_eq!(
        v.line(),
        "A-opt vs SH at P75 of current-pose uncertainty: 1.36e-3 vs 1.98e-3 -> A-opt LESS uncertain (+31.3% less; paper: 49.7% less)"
    );
    assert!(AOptVsSh::new(&sh, &a_opt)
        .line()
        .contains("NOT less uncertain (-45.6% less"));
    let c = CycleTiming {
        label: "SH".into(),
        ms_per_cycle: 40.9,
        ratio_to_nearest_frontier: 0.94,
        candidates: 8,
    };
    assert_eq!(
        c.line(),
        "SH            40.9 ms/cycle  ( 0.9x nearest frontier)  8 candidates"
    );
}

fn report() -> BenchReport {
    let (a, b) = two_runs();
    let sh = StrategySummary::from_runs("SH", &[&a, &b], 0, &[30.0, 60.0]);
    let a_opt = StrategySummary::from_runs("A-opt", &[&b], 0, &[30.0, 60.0]);
    BenchReport {
        quick: false,
        maps: vec![MapReport {
            map: "office".into(),
            starts: 2,
            seeds: 1,
            budget_s: 60.0,
            a_opt_vs_sh: Some(AOptVsSh::new(&a_opt, &sh)),
            strategies: vec![sh, a_opt],
            plots: vec!["office_pose_cdf.png".into()],
        }],
        planning_cycle: vec![CycleTiming {
            label: "NF".into(),
            ms_per_cycle: 43.7,
            ratio_to_nearest_frontier: 1.0,
            candidates: 8,
        }],
        total_wall_s: 12.0,
    }
}

#[test]
fn markdown_tables_hold_the_numbers() {
    let md = markdown(&report());
    let lines: Vec<&str> = md.lines().collect();
    assert!(lines.contains(&"## office (2 starts x 1 seeds, 60 s budget)"));
    assert!(lines.contains(&"| SH | 2 | 3.00e0 | 4.00e0 | 5.00e0 | 3.00e0 | 3.00e0 | 4.00e0 |"));
    // A-opt alone on run b: pose 1, 5 -> P50 = element round(0.5) = 1 (index 1 -> 5.0).
    assert!(
        lines.contains(&"| A-opt | 1 | 5.00e0 | 5.00e0 | 5.00e0 | 3.00e0 | 3.00e0 | 3.00e0 |"),
        "{md}"
    );
    assert!(lines.contains(
        &"| SH | 70.0 ± 10.0 % | 30.0 ± 10.0 % | 50.0 ± 10.0 % | 50.0 ± 10.0 % | 10.0 | 3.0 | 1.0 | 50.0 |"
    ), "{md}");
    assert!(lines.contains(&"| strategy | 30 s | 60 s |"));
    assert!(lines.contains(&"| SH | 50.0 % | 50.0 % |"));
    assert!(lines.contains(&"| A-opt | 40.0 % | 40.0 % |"));
    // A-opt's P75 5.0 against SH's 4.0: 25 % more uncertain.
    assert!(
        lines.contains(&"| office | 5.00e0 | 4.00e0 | -25.0 % | 49.7 % |"),
        "{md}"
    );
    assert!(lines.contains(&"| NF | 43.7 | 1.00 | 8 |"));
    // Every table row of a table has as many cells as its header.
    let mut cols = 0;
    for l in &lines {
        if l.starts_with('|') {
            let n = l.matches('|').count();
            if cols == 0 {
                cols = n;
            }
            assert_eq!(n, cols, "{l}");
        } else {
            cols = 0;
        }
    }
}

#[test]
fn json_holds_the_same_numbers() {
    let r = report();
    let v: serde_json::Value = serde_json::to_value(&r).unwrap();
    let sh = &v["maps"][0]["strategies"][0];
    assert_eq!(sh["label"], "SH");
    assert_eq!(sh["pose_uncertainty"]["p75"], 4.0);
    assert_eq!(sh["explored_vs_time"][1][0], 60.0);
    assert_eq!(v["maps"][0]["a_opt_vs_sh"]["less_percent"], -25.0);
    assert_eq!(v["maps"][0]["a_opt_vs_sh"]["paper_less_percent"], 49.7);
    assert_eq!(v["planning_cycle"][0]["ms_per_cycle"], 43.7);
    // NaN (no runs) becomes null, still valid JSON.
    let mut r = r;
    r.maps[0].strategies[1].free.mean = f64::NAN;
    let text = serde_json::to_string(&r).unwrap();
    let back: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(back["maps"][0]["strategies"][1]["free"]["mean"].is_null());
}
