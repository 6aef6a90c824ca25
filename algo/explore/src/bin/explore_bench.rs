//! Exploration bench: the paper's simulated experiment in-process (office and cave, several
//! starts, a sim-time budget, strategies SH, A-opt, D-opt, E-opt and nearest frontier),
//! uncertainty CDF percentiles, map accuracy, and the planning-cycle time on a 400 x 400
//! grid (as ratios against nearest frontier measured in the same run).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Parser;
use multibot_explore::scenario::{run, ExploreScenario, RunRecord};
use multibot_explore::{
    CovarianceMode, NodeEstimate, Optimality, Planner, PlannerConfig, ProbabilityGrid,
    RobotEstimate, Utility,
};
use multibot_sim::World;
use multibot_slam::se2::pose;
use nalgebra::Matrix3;

#[derive(Parser, Debug)]
#[command(about = "Exploration bench (Shannon vs Renyi utilities)")]
struct Args {
    /// Short run: 2 starts per map, 60 s budget.
    #[arg(long)]
    quick: bool,
    /// A map_server YAML world to use instead of the embedded office and cave.
    #[arg(long)]
    map: Option<PathBuf>,
    /// Seeds per start location.
    #[arg(long, default_value_t = 1)]
    seeds: u64,
}

fn strategies() -> Vec<Utility> {
    let r = |criterion| Utility::Renyi {
        criterion,
        mode: CovarianceMode::Full,
    };
    vec![
        Utility::Shannon,
        r(Optimality::A),
        r(Optimality::D),
        r(Optimality::E),
        Utility::NearestFrontier,
    ]
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[k]
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
    (m, var.sqrt())
}

fn starts(world: &World, n: usize) -> Vec<(f64, f64, f64)> {
    let s = &world.spawn_poses;
    // Spread over the spawn list (the office's first four are all in the corridor).
    let picks: Vec<usize> = if world.name == "office" && s.len() >= 8 {
        vec![1, 6, 4, 7, 0]
    } else {
        (0..s.len()).collect()
    };
    picks.into_iter().take(n).map(|i| s[i]).collect()
}

fn main() -> Result<()> {
    let args = Args::parse();
    let wall = Instant::now();
    let clock = move || wall.elapsed().as_secs_f64();
    let (n_starts, duration) = if args.quick { (2, 60.0) } else { (5, 180.0) };
    let worlds: Vec<World> = match &args.map {
        Some(p) => {
            vec![World::load_map_server(p).with_context(|| format!("loading {}", p.display()))?]
        }
        None => vec![World::embedded("office")?, World::embedded("cave")?],
    };
    let config = PlannerConfig::default();
    let mut a_vs_sh = vec![];
    for world in &worlds {
        let mut jobs = vec![];
        for (si, &start) in starts(world, n_starts).iter().enumerate() {
            for seed in 0..args.seeds {
                for (ui, u) in strategies().into_iter().enumerate() {
                    jobs.push((
                        ui,
                        ExploreScenario::new(
                            world.clone(),
                            start,
                            u,
                            duration,
                            1 + seed + 100 * si as u64,
                        ),
                    ));
                }
            }
        }
        let results: Vec<(usize, Result<RunRecord>)> = std::thread::scope(|scope| {
            let chunks: Vec<Vec<(usize, ExploreScenario)>> = (0..2)
                .map(|k| jobs.iter().skip(k).step_by(2).cloned().collect())
                .collect();
            let handles: Vec<_> = chunks
                .into_iter()
                .map(|chunk| {
                    scope.spawn(move || {
                        chunk
                            .into_iter()
                            .map(|(ui, sc)| {
                                (ui, run(&sc, &config, &clock).map_err(anyhow::Error::from))
                            })
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("worker"))
                .collect()
        });
        println!(
            "== {} ({} starts x {} seeds, {:.0} s budget) ==",
            world.name, n_starts, args.seeds, duration
        );
        println!(
            "{:<6} | pose D-opt P50 / P75 / P95      | history P50 / P75 / P95      | free          occupied      BAC    | explored | dist m | closures | fail | plan ms/cycle",
            "util"
        );
        let mut p75 = std::collections::HashMap::new();
        for (ui, u) in strategies().iter().enumerate() {
            let recs: Vec<&RunRecord> = results
                .iter()
                .filter(|r| r.0 == ui)
                .filter_map(|r| match &r.1 {
                    Ok(rec) => Some(rec),
                    Err(e) => {
                        eprintln!("run failed ({}): {e:#}", u.label());
                        None
                    }
                })
                .collect();
            let mut pose_u: Vec<f64> = recs
                .iter()
                .flat_map(|r| r.pose_uncertainty.clone())
                .collect();
            let mut hist_u: Vec<f64> = recs
                .iter()
                .flat_map(|r| r.history_uncertainty.clone())
                .collect();
            pose_u.sort_by(f64::total_cmp);
            hist_u.sort_by(f64::total_cmp);
            let acc =
                |f: fn(&RunRecord) -> f64| mean_sd(&recs.iter().map(|r| f(r)).collect::<Vec<_>>());
            let (fm, fs) = acc(|r| r.accuracy.free);
            let (om, os) = acc(|r| r.accuracy.occupied);
            let (bm, _) = acc(|r| r.accuracy.balanced);
            let (em, _) = acc(|r| r.explored.last().map(|e| e.1).unwrap_or(0.0));
            let (dm, _) = acc(|r| r.distance);
            let (cm, _) = acc(|r| r.closures as f64);
            let (xm, _) = acc(|r| r.failures as f64);
            let cycles: usize = recs.iter().map(|r| r.cycles).sum();
            let secs: f64 = recs.iter().map(|r| r.planning_seconds).sum();
            p75.insert(u.label(), percentile(&pose_u, 0.75));
            println!(
                "{:<6} | {:.2e} / {:.2e} / {:.2e} | {:.2e} / {:.2e} / {:.2e} | {:5.1}±{:4.1}% {:5.1}±{:4.1}% {:5.1}% | {:6.1}%  | {:6.1} | {:8.1} | {:4.1} | {:6.1}",
                u.label(),
                percentile(&pose_u, 0.5),
                percentile(&pose_u, 0.75),
                percentile(&pose_u, 0.95),
                percentile(&hist_u, 0.5),
                percentile(&hist_u, 0.75),
                percentile(&hist_u, 0.95),
                100.0 * fm,
                100.0 * fs,
                100.0 * om,
                100.0 * os,
                100.0 * bm,
                100.0 * em,
                dm,
                cm,
                xm,
                1e3 * secs / cycles.max(1) as f64,
            );
        }
        // Explored share vs time (mean over runs of the last cycle at or before t).
        let marks: Vec<f64> = (1..=6).map(|k| duration * k as f64 / 6.0).collect();
        let head: Vec<String> = marks.iter().map(|t| format!("{t:>6.0}s")).collect();
        println!("explored share vs sim time: {}", head.join(" "));
        for (ui, u) in strategies().iter().enumerate() {
            let recs: Vec<&RunRecord> = results
                .iter()
                .filter(|r| r.0 == ui)
                .filter_map(|r| r.1.as_ref().ok())
                .collect();
            let row: Vec<String> = marks
                .iter()
                .map(|&t| {
                    let v: Vec<f64> = recs
                        .iter()
                        .map(|r| {
                            r.explored
                                .iter()
                                .take_while(|e| e.0 <= t + 1e-9)
                                .last()
                                .map(|e| e.1)
                                .unwrap_or(0.0)
                        })
                        .collect();
                    format!("{:6.1}%", 100.0 * mean_sd(&v).0)
                })
                .collect();
            println!("  {:<25} {}", u.label(), row.join(" "));
        }
        let (a, sh) = (p75["A-opt"], p75["SH"]);
        let less = 100.0 * (sh - a) / sh;
        a_vs_sh.push((world.name.clone(), less));
        println!(
            "A-opt vs SH at P75 of current-pose uncertainty: {:.2e} vs {:.2e} -> A-opt {} ({:+.1}% less; paper: 49.7% less)",
            a,
            sh,
            if a < sh { "LESS uncertain" } else { "NOT less uncertain" },
            less
        );
    }
    cycle_timing(&config)?;
    println!("total wall time {:.1} s", clock());
    Ok(())
}

/// Planning-cycle time on a 400 x 400 grid (20 m x 20 m at 5 cm): the office's ground truth
/// known within 6 m of two points, unknown elsewhere, 150 SLAM nodes along the corridor.
fn cycle_timing(config: &PlannerConfig) -> Result<()> {
    let world = World::embedded("office")?;
    let (w, h, res) = (400usize, 400usize, 0.05);
    let mut p = vec![0.5; w * h];
    let centres = [(3.0, 8.0), (9.0, 8.0)];
    for iy in 0..h {
        for ix in 0..w {
            let (x, y) = ((ix as f64 + 0.5) * res, (iy as f64 + 0.5) * res);
            if centres.iter().any(|c| (x - c.0).hypot(y - c.1) < 6.0) {
                let g = world.grid.cell_of(x, y);
                if world.grid.get(g.0, g.1).is_some() {
                    p[iy * w + ix] = if world.grid.blocks(g.0, g.1) {
                        0.95
                    } else {
                        0.05
                    };
                }
            }
        }
    }
    let grid = ProbabilityGrid::new(w, h, res, (0.0, 0.0), p)?;
    let nodes: Vec<NodeEstimate> = (0..150)
        .map(|k| NodeEstimate {
            pose: pose(1.5 + 0.06 * k as f64, 8.0, 0.0),
            covariance: Matrix3::from_diagonal(&nalgebra::Vector3::new(1e-3, 1e-3, 1e-4))
                * (1.0 + k as f64 / 50.0),
        })
        .collect();
    let robot = RobotEstimate {
        pose: pose(9.0, 8.0, 0.0),
        covariance: Matrix3::from_diagonal(&nalgebra::Vector3::new(4e-3, 4e-3, 4e-4)),
    };
    println!("== planning cycle on a 400 x 400 grid (frontiers, candidate plans, utilities) ==");
    let reps = 10;
    let mut base = None;
    let mut list = strategies();
    list.rotate_right(1); // nearest frontier first: the baseline
    list.push(Utility::Renyi {
        criterion: Optimality::A,
        mode: CovarianceMode::PerNode,
    });
    for u in list {
        let mut planner = Planner::new(PlannerConfig {
            utility: u,
            ..*config
        })?;
        planner.plan(&grid, &robot, &nodes)?; // warm-up (allocations)
        let t0 = Instant::now();
        let mut n = 0;
        for _ in 0..reps {
            n = planner.plan(&grid, &robot, &nodes)?.candidates.len();
        }
        let ms = 1e3 * t0.elapsed().as_secs_f64() / reps as f64;
        let b = *base.get_or_insert(ms);
        println!(
            "{:<10} {:7.1} ms/cycle  ({:4.1}x nearest frontier)  {} candidates",
            u.label(),
            ms,
            ms / b,
            n
        );
    }
    Ok(())
}
