//! Exploration bench: the paper's simulated experiment in-process (office and cave, several
//! starts, a sim-time budget, strategies SH, A-opt, D-opt, E-opt and nearest frontier),
//! uncertainty CDF percentiles, map accuracy, and the planning-cycle time on a 400 x 400
//! grid (as ratios against nearest frontier measured in the same run). Prints the tables
//! and writes, into `--out`, per map `MAP_pose_cdf.png`, `MAP_history_cdf.png` and
//! `MAP_explored.png`, and for the whole run `explore_results.md` and `explore_results.json`.

#[path = "explore_bench/ablation.rs"]
mod ablation;
#[path = "explore_bench/plots.rs"]
mod plots;
#[path = "explore_bench/report.rs"]
mod report;

use std::path::{Path, PathBuf};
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
use plots::{cdf_figure, colour, explored_figure, Curve};
use report::{
    explored_block, markdown, mean_explored, table_header, table_row, time_marks, AOptVsSh,
    BenchReport, CycleTiming, MapReport, StrategySummary,
};

#[derive(Parser, Debug)]
#[command(about = "Exploration bench (Shannon vs Renyi utilities)")]
struct Args {
    /// Short run: 2 starts per map, 60 s budget.
    #[arg(long)]
    quick: bool,
    /// A map_server YAML world to use instead of the embedded office and cave.
    #[arg(long)]
    map: Option<PathBuf>,
    /// An embedded world (office, cave, lab, ...) instead of office and cave.
    #[arg(long, conflicts_with = "map")]
    world: Option<String>,
    /// Seeds per start location; 1, or 4 with --ablations (20 runs per variant).
    #[arg(long)]
    seeds: Option<u64>,
    /// Sim-time budget per run (s); 180 (the paper's 3 minutes), 60 with --quick.
    #[arg(long)]
    budget: Option<f64>,
    /// The ablations of the paper's mechanism instead of the strategy comparison: SH, A-opt,
    /// A-opt without unknown_prior, with sigma fixed at its median, with sigma normalised by
    /// it (ours), on the same starts and seeds (office and cave, or --world/--map); writes
    /// ablation.md and ablation.json.
    #[arg(long)]
    ablations: bool,
    /// Directory for the PNG plots and the markdown / JSON result tables.
    #[arg(long, default_value = "target/bench/explore")]
    out: PathBuf,
    /// A start pose `X,Y,YAW` (m, m, rad; repeat for several) instead of the world's spawn
    /// poses. A world without spawn poses and no --start gets free starts spread over its
    /// largest free region.
    #[arg(long, value_name = "X,Y,YAW")]
    start: Vec<String>,
}

/// Clearance (m) a start must have from every obstacle.
const START_CLEARANCE: f64 = 0.35;

/// `X,Y,YAW` as numbers.
fn parse_start(s: &str) -> Result<(f64, f64, f64)> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .with_context(|| format!("--start {s}: three numbers X,Y,YAW"))?;
    anyhow::ensure!(
        v.len() == 3 && v.iter().all(|x| x.is_finite()),
        "--start {s}: three finite numbers X,Y,YAW"
    );
    Ok((v[0], v[1], v[2]))
}

/// `n` starts spread over the world's largest free region (farthest-point sampling from the
/// free cell farthest from its centroid; each facing the centroid): deterministic, for
/// worlds without spawn poses.
fn free_starts(world: &World, n: usize) -> Vec<(f64, f64, f64)> {
    let region = world.largest_free_region(START_CLEARANCE);
    let g = &world.grid;
    let (nx, (ox, oy), r) = (g.width(), g.origin(), g.resolution());
    let cells: Vec<(f64, f64)> = (0..region.len())
        .filter(|&k| region[k])
        .map(|k| {
            (
                ox + ((k % nx) as f64 + 0.5) * r,
                oy + ((k / nx) as f64 + 0.5) * r,
            )
        })
        .collect();
    if cells.is_empty() {
        return vec![];
    }
    let c = cells.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let c = (c.0 / cells.len() as f64, c.1 / cells.len() as f64);
    let d = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1);
    let mut near: Vec<f64> = cells.iter().map(|&p| -d(p, c)).collect();
    let mut out = Vec::new();
    for _ in 0..n {
        let k = (0..cells.len())
            .max_by(|&a, &b| near[a].total_cmp(&near[b]))
            .expect("cells");
        let p = cells[k];
        out.push((p.0, p.1, (c.1 - p.1).atan2(c.0 - p.0)));
        for (j, q) in cells.iter().enumerate() {
            let dj = d(*q, p);
            near[j] = if out.len() == 1 { dj } else { near[j].min(dj) };
        }
    }
    out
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

fn starts(world: &World, n: usize) -> Vec<(f64, f64, f64)> {
    let s = &world.spawn_poses;
    if s.is_empty() {
        return free_starts(world, n);
    }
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
    let (mut n_starts, mut duration) = if args.quick { (2, 60.0) } else { (5, 180.0) };
    if let Some(b) = args.budget {
        anyhow::ensure!(b.is_finite() && b > 0.0, "--budget {b}: must be positive");
        duration = b;
    }
    let seeds = args
        .seeds
        .unwrap_or(if args.ablations && !args.quick { 4 } else { 1 });
    anyhow::ensure!(seeds >= 1, "--seeds 0: at least one seed");
    let given: Vec<(f64, f64, f64)> = args
        .start
        .iter()
        .map(|s| parse_start(s))
        .collect::<Result<_>>()?;
    if !given.is_empty() {
        n_starts = given.len();
    }
    let worlds: Vec<World> = match &args.map {
        Some(p) => {
            vec![World::load_map_server(p).with_context(|| format!("loading {}", p.display()))?]
        }
        None => match &args.world {
            Some(w) => vec![World::embedded(w)?],
            None => vec![World::embedded("office")?, World::embedded("cave")?],
        },
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let config = PlannerConfig::default();
    let mut maps = vec![];
    let mut ablation_reports = vec![];
    for world in &worlds {
        let mut jobs = vec![];
        let world_starts = if given.is_empty() {
            starts(world, n_starts)
        } else {
            given.clone()
        };
        for &(x, y, _) in &world_starts {
            anyhow::ensure!(
                !world.grid.disc_collides(x, y, START_CLEARANCE),
                "{}: start ({x:.2}, {y:.2}) is not free ({START_CLEARANCE} m clearance)",
                world.name
            );
        }
        anyhow::ensure!(
            !world_starts.is_empty(),
            "{}: no free place for a start ({START_CLEARANCE} m clearance)",
            world.name
        );
        if world.spawn_poses.is_empty() && given.is_empty() {
            println!(
                "{}: no spawn poses; starts spread over the free space: {}",
                world.name,
                world_starts
                    .iter()
                    .map(|s| format!("({:.2}, {:.2}, {:.2})", s.0, s.1, s.2))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        if args.ablations {
            let report = ablation::ablations(world, &world_starts, seeds, duration, &clock)?;
            for line in ablation::table(&report) {
                println!("{line}");
            }
            ablation_reports.push(report);
            continue;
        }
        let n_starts = world_starts.len();
        for (si, &start) in world_starts.iter().enumerate() {
            for seed in 0..seeds {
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
            world.name, n_starts, seeds, duration
        );
        println!("{}", table_header());
        let file_marks = time_marks(30.0, duration);
        let mut per_strategy: Vec<(Utility, Vec<&RunRecord>)> = vec![];
        let mut summaries = vec![];
        for (ui, u) in strategies().into_iter().enumerate() {
            let mut failed = 0;
            let recs: Vec<&RunRecord> = results
                .iter()
                .filter(|r| r.0 == ui)
                .filter_map(|r| match &r.1 {
                    Ok(rec) => Some(rec),
                    Err(e) => {
                        eprintln!("run failed ({}): {e:#}", u.label());
                        failed += 1;
                        None
                    }
                })
                .collect();
            anyhow::ensure!(
                !recs.is_empty(),
                "{}: every run of {} failed (the errors above): no table",
                world.name,
                u.label()
            );
            let summary = StrategySummary::from_runs(&u.label(), &recs, failed, &file_marks);
            println!("{}", table_row(&summary));
            summaries.push(summary);
            per_strategy.push((u, recs));
        }
        // Explored share vs time (mean over runs of the last cycle at or before t).
        let marks: Vec<f64> = (1..=6).map(|k| duration * k as f64 / 6.0).collect();
        let rows: Vec<(String, Vec<(f64, f64)>)> = per_strategy
            .iter()
            .map(|(u, recs)| (u.label(), mean_explored(recs, &marks)))
            .collect();
        for line in explored_block(&marks, &rows) {
            println!("{line}");
        }
        let find = |l: &str| summaries.iter().find(|s| s.label == l);
        let a_opt_vs_sh = match (find("A-opt"), find("SH")) {
            (Some(a), Some(sh)) => Some(AOptVsSh::new(a, sh)),
            _ => None,
        };
        if let Some(v) = &a_opt_vs_sh {
            println!("{}", v.line());
        }
        let plots = write_plots(&args.out, &world.name, n_starts, duration, &per_strategy)?;
        for p in &plots {
            println!("wrote {}", p.display());
        }
        maps.push(MapReport {
            map: world.name.clone(),
            starts: n_starts,
            seeds,
            budget_s: duration,
            strategies: summaries,
            a_opt_vs_sh,
            plots: plots
                .iter()
                .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
                .collect(),
        });
    }
    if args.ablations {
        for p in ablation::write(&args.out, &ablation_reports, clock())? {
            println!("wrote {}", p.display());
        }
        return Ok(());
    }
    let planning_cycle = cycle_timing(&config)?;
    let report = BenchReport {
        quick: args.quick,
        maps,
        planning_cycle,
        total_wall_s: clock(),
    };
    println!("total wall time {:.1} s", report.total_wall_s);
    let md = args.out.join("explore_results.md");
    std::fs::write(&md, markdown(&report)).with_context(|| format!("writing {}", md.display()))?;
    let json = args.out.join("explore_results.json");
    let text = serde_json::to_string_pretty(&report).context("encoding the JSON report")?;
    std::fs::write(&json, text + "\n").with_context(|| format!("writing {}", json.display()))?;
    println!("wrote {}", md.display());
    println!("wrote {}", json.display());
    Ok(())
}

/// Writes `MAP_pose_cdf.png`, `MAP_history_cdf.png` and `MAP_explored.png` into `dir`.
fn write_plots(
    dir: &Path,
    map: &str,
    n_starts: usize,
    duration: f64,
    per_strategy: &[(Utility, Vec<&RunRecord>)],
) -> Result<Vec<PathBuf>> {
    let runs = format!("{n_starts} starts, {duration:.0} s");
    let samples = |f: fn(&RunRecord) -> &Vec<f64>| -> Vec<Curve<f64>> {
        per_strategy
            .iter()
            .enumerate()
            .map(|(k, (u, recs))| Curve {
                label: u.label(),
                color: colour(k),
                data: recs.iter().flat_map(|r| f(r).iter().copied()).collect(),
            })
            .collect()
    };
    let times: Vec<f64> = (0..=duration.round() as usize).map(|t| t as f64).collect();
    let explored: Vec<Curve<(f64, f64)>> = per_strategy
        .iter()
        .enumerate()
        .map(|(k, (u, recs))| Curve {
            label: u.label(),
            color: colour(k),
            data: mean_explored(recs, &times),
        })
        .collect();
    let figures = [
        (
            format!("{map}_pose_cdf.png"),
            cdf_figure(
                &format!("{map}: current-pose uncertainty, all scans of {runs} runs"),
                "current-pose uncertainty det(Sigma)^(1/3), log scale",
                &samples(|r| &r.pose_uncertainty),
            )?,
        ),
        (
            format!("{map}_history_cdf.png"),
            cdf_figure(
                &format!("{map}: pose-history uncertainty, all scans of {runs} runs"),
                "pose-history uncertainty (running mean of det(Sigma)^(1/3)), log scale",
                &samples(|r| &r.history_uncertainty),
            )?,
        ),
        (
            format!("{map}_explored.png"),
            explored_figure(
                &format!("{map}: explored share, mean over {runs} runs"),
                duration,
                &explored,
            ),
        ),
    ];
    let mut written = vec![];
    for (file, fig) in figures {
        let path = dir.join(file);
        fig.save(&path)
            .with_context(|| format!("writing {}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// Planning-cycle time on a 400 x 400 grid (20 m x 20 m at 5 cm): the office's ground truth
/// known within 6 m of two points, unknown elsewhere, 150 SLAM nodes along the corridor.
fn cycle_timing(config: &PlannerConfig) -> Result<Vec<CycleTiming>> {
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
    let mut rows = vec![];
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
        let row = CycleTiming {
            label: u.label(),
            ms_per_cycle: ms,
            ratio_to_nearest_frontier: ms / b,
            candidates: n,
        };
        println!("{}", row.line());
        rows.push(row);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_world_without_spawn_poses_gets_free_starts_spread_apart() {
        let mut w = World::embedded("office").unwrap();
        w.spawn_poses.clear();
        let s = starts(&w, 5);
        assert_eq!(s.len(), 5);
        for (i, a) in s.iter().enumerate() {
            assert!(!w.grid.disc_collides(a.0, a.1, START_CLEARANCE), "{a:?}");
            for b in &s[i + 1..] {
                assert!((a.0 - b.0).hypot(a.1 - b.1) > 2.0, "{a:?} {b:?}");
            }
        }
        assert_eq!(s, starts(&w, 5), "deterministic");
        // The embedded spawn poses are kept when there are some.
        let office = World::embedded("office").unwrap();
        assert_eq!(starts(&office, 2)[0], office.spawn_poses[1]);
        assert_eq!(parse_start("1,2.5,-0.5").unwrap(), (1.0, 2.5, -0.5));
        assert!(parse_start("1,2").is_err() && parse_start("1,x,0").is_err());
        assert!(parse_start("1,nan,0").is_err());
    }
}
