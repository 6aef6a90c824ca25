//! Bench: SLAM on simulated office and cave loops, pose-graph optimisation on Manhattan
//! graphs, batch vs incremental updates, marginal covariance time; and pose-graph files
//! (`--g2o FILE ...`: g2o, TORO or iSAM text, the format from the records or `--format`):
//! per file its size, the initial and final cost on both scales (the sum of squared
//! Mahalanobis errors, and half of it as g2o and GTSAM print), iterations, why it stopped,
//! time, the same from the rotation-first (LAGO) start, and the incremental update time per
//! pose (median, p95, max) when the last poses are added in order.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Parser;
use multibot_slam::scenario::{relative_error_per_metre, run, Scenario};
use multibot_slam::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[derive(Parser)]
#[command(about = "multibot-slam bench")]
struct Args {
    /// Also optimise these pose-graph files (g2o, TORO or iSAM text).
    #[arg(long, num_args = 1..)]
    g2o: Vec<PathBuf>,
    /// Format of the --g2o files: g2o, toro, isam or isam-cov (iSAM records with
    /// covariances, as GTSAM reads its copies; default: from their records).
    #[arg(long)]
    format: Option<String>,
    /// Only the --g2o files (skip the simulated loops and Manhattan graphs).
    #[arg(long)]
    files_only: bool,
    /// Also write the --g2o files' results here as JSON (one object per file).
    #[arg(long)]
    json: Option<PathBuf>,
    /// Iteration limit of the batch solves of the --g2o files (GTSAM's LM default: 100).
    #[arg(long, default_value_t = 100)]
    max_iterations: usize,
    /// Poses added incrementally, at the end of each file (0: skip).
    #[arg(long, default_value_t = 500)]
    incremental: usize,
    /// Seed of the simulator and graph generator.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Smaller runs (< 30 s).
    #[arg(long)]
    quick: bool,
    /// Write a generated Manhattan graph (g2o; the composed odometry as its estimates) to
    /// this file and stop: a test input with a known world (`--nodes`,
    /// `--rotation-stddev`, `--seed`).
    #[arg(long)]
    write_manhattan: Option<PathBuf>,
    /// Write each --g2o file, as read (after its format's conventions: TORO's and iSAM's
    /// information orders, iSAM's chained start, the first pose fixed), as g2o into this
    /// folder (`NAME.g2o`) and stop: the same problem for another solver.
    #[arg(long)]
    convert_to: Option<PathBuf>,
    /// --write-manhattan: poses (M3500 has 3500).
    #[arg(long, default_value_t = 3500)]
    nodes: usize,
    /// --write-manhattan: odometry heading noise per step (rad; 0.1 makes LM from
    /// odometry fail).
    #[arg(long, default_value_t = 0.01)]
    rotation_stddev: f64,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    if let Some(path) = &args.write_manhattan {
        let cfg = ManhattanConfig {
            nodes: args.nodes,
            rotation_stddev: args.rotation_stddev,
            ..ManhattanConfig::default()
        };
        let m = manhattan(&cfg, &mut ChaCha8Rng::seed_from_u64(args.seed))?;
        write_g2o(&m.graph, path)?;
        println!(
            "{}: a Manhattan graph of {} poses, {} edges (seed {}, heading noise {} rad per step)",
            path.display(),
            m.graph.len(),
            m.graph.edges().len(),
            args.seed,
            args.rotation_stddev
        );
        return Ok(());
    }
    if let Some(dir) = &args.convert_to {
        anyhow::ensure!(!args.g2o.is_empty(), "--convert-to needs --g2o FILE ...");
        let format = file_format(&args.format)?;
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        for p in &args.g2o {
            let mut g =
                read_graph(p, format).with_context(|| format!("reading {}", p.display()))?;
            hold_gauge(&mut g.graph)?;
            let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("graph");
            let out = dir.join(format!("{stem}.g2o"));
            write_g2o(&g.graph, &out)?;
            println!("{} -> {}", p.display(), out.display());
        }
        return Ok(());
    }
    let t0 = Instant::now();
    let clock = move || t0.elapsed().as_secs_f64();
    if args.files_only {
        anyhow::ensure!(!args.g2o.is_empty(), "--files-only needs --g2o FILE ...");
        let format = file_format(&args.format)?;
        let mut json = Vec::new();
        for p in &args.g2o {
            bench_file(p, format, args.incremental, args.max_iterations, &mut json)?;
        }
        write_json(&args.json, &json)?;
        return Ok(());
    }
    println!("== SLAM on simulated loops (seed {}) ==", args.seed);
    let scenarios = if args.quick {
        vec![Scenario::office_loop(args.seed)]
    } else {
        vec![
            Scenario::office_loop(args.seed),
            Scenario::cave_loop(args.seed),
        ]
    };
    for sc in &scenarios {
        for closures in [false, true] {
            let mut cfg = SlamConfig::default();
            cfg.loop_closure.enabled = closures;
            let r = run(sc, cfg, &clock).with_context(|| format!("{} run", sc.world))?;
            let (ate, _) = rms_error(&r.slam, &r.truth);
            let (ate_odo, _) = rms_error(&r.odometry, &r.truth);
            let rpe = relative_error_per_metre(&r.slam, &r.truth, 1.0);
            let rpe_odo = relative_error_per_metre(&r.odometry, &r.truth, 1.0);
            let fin = |v: &[Se2]| {
                (v.last().unwrap().translation.vector - r.truth.last().unwrap().translation.vector)
                    .norm()
            };
            println!(
                "{:7} closures {:5}: {:5.1} m, {:3} nodes, {:2} closures ({} rejected) | ATE RMS slam {:.3} m vs odom {:.3} m | RPE/m slam {:.2}% vs odom {:.2}% | final err slam {:.3} m vs odom {:.3} m | {:.0} scans/s",
                sc.world,
                if closures { "on" } else { "off" },
                r.distance,
                r.slam.len(),
                r.closures,
                r.rejected,
                ate,
                ate_odo,
                100.0 * rpe,
                100.0 * rpe_odo,
                fin(&r.slam),
                fin(&r.odometry),
                r.scans as f64 / r.slam_seconds.max(1e-9)
            );
        }
    }
    println!("== Pose-graph optimisation on Manhattan graphs ==");
    let sizes: &[usize] = if args.quick {
        &[1000, 3000]
    } else {
        &[1000, 3000, 10000]
    };
    for &n in sizes {
        let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
        let m = manhattan(
            &ManhattanConfig {
                nodes: n,
                ..Default::default()
            },
            &mut rng,
        )?;
        bench_graph(
            &format!("manhattan {n}"),
            m.graph.clone(),
            Some(&m.truth),
            args.quick,
        )?;
        if n == 1000 || (!args.quick && n == 3000) {
            incremental(&m, if args.quick { 200 } else { 500 })?;
        }
    }
    let format = file_format(&args.format)?;
    let mut json = Vec::new();
    for p in &args.g2o {
        bench_file(p, format, args.incremental, args.max_iterations, &mut json)?;
    }
    write_json(&args.json, &json)?;
    println!("total bench time {:.1} s", t0.elapsed().as_secs_f64());
    Ok(())
}

/// The `--format` option.
fn file_format(name: &Option<String>) -> anyhow::Result<Option<Format>> {
    name.as_deref()
        .map(|f| {
            Format::from_name(f)
                .with_context(|| format!("--format {f}: one of g2o, toro, isam, isam-cov"))
        })
        .transpose()
}

/// `--json FILE`: the files' results.
fn write_json(path: &Option<PathBuf>, json: &[serde_json::Value]) -> anyhow::Result<()> {
    if let Some(p) = path {
        std::fs::write(p, serde_json::to_string_pretty(json)?)
            .with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}

/// Fixes the first pose of a graph that fixes none (the gauge); whether it did.
fn hold_gauge(graph: &mut PoseGraph) -> anyhow::Result<bool> {
    if graph.is_empty() || (0..graph.len()).any(|k| graph.is_fixed(k)) {
        return Ok(false);
    }
    graph.set_fixed(0, true)?;
    Ok(true)
}

/// One pose-graph file: batch optimisation from its initial poses, then the last
/// `incremental` poses added in order (see the module docs).
fn bench_file(
    path: &std::path::Path,
    format: Option<Format>,
    incremental: usize,
    max_iterations: usize,
    json: &mut Vec<serde_json::Value>,
) -> anyhow::Result<()> {
    let mut rec = serde_json::Map::new();
    let solve = |iterations: usize, seconds: f64, stop: StopReason, cost: f64| {
        serde_json::json!({"iterations": iterations, "seconds": seconds,
                           "stop": stop.describe(), "cost": cost})
    };
    let batch = OptimizerConfig {
        max_iterations: max_iterations.max(1),
        ..OptimizerConfig::default()
    };
    let g = read_graph(path, format).with_context(|| format!("reading {}", path.display()))?;
    let mut graph = g.graph;
    anyhow::ensure!(!graph.is_empty(), "{}: no poses", path.display());
    let note = if hold_gauge(&mut graph)? {
        " (no FIX: first pose fixed)"
    } else {
        ""
    };
    let closures = graph
        .edges()
        .iter()
        .filter(|e| e.kind == EdgeKind::LoopClosure)
        .count();
    let initial = graph.total_cost(RobustKernel::None);
    let full = graph.clone();
    let t = Instant::now();
    let rep = graph.optimize(&batch);
    let took = t.elapsed().as_secs_f64();
    println!(
        "{}: {} poses, {} edges ({} loop closures), {} landmarks, {} landmark observations{note}",
        path.display(),
        graph.len(),
        graph.edges().len(),
        closures,
        graph.points().len(),
        graph.point_edges().len()
    );
    rec.insert(
        "file".into(),
        serde_json::json!({"path": path.display().to_string(), "poses": graph.len(),
                           "edges": graph.edges().len(), "loop_closures": closures,
                           "landmarks": graph.points().len(),
                           "landmark_edges": graph.point_edges().len(),
                           "initial_cost": initial}),
    );
    match rep {
        Ok(rep) => {
            let last = graph.total_cost(RobustKernel::None);
            rec.insert("lm".into(), solve(rep.iterations, took, rep.stop, last));
            println!(
                "  batch LM from the file's poses: {} iterations, {:.3} s, {}; cost (sum of squared errors) {:.6e} -> {:.6e}, half (g2o/GTSAM scale) {:.6e} -> {:.6e}",
                rep.iterations,
                took,
                rep.stop.describe(),
                initial,
                last,
                initial / 2.0,
                last / 2.0
            );
        }
        Err(e) => println!("  batch LM failed after {took:.3} s: {e}"),
    }
    // The way to solve a file: the automatic start, then LM.
    let mut auto = full.clone();
    let t = Instant::now();
    match auto.solve(Start::Auto, &batch) {
        Ok(rep) => {
            let took = t.elapsed().as_secs_f64();
            let last = auto.total_cost(RobustKernel::None);
            let mut r = solve(rep.optimize.iterations, took, rep.optimize.stop, last);
            r["start"] = format!("{:?}", rep.start).into();
            rec.insert("solve".into(), r);
            println!(
                "  solve (start {:?}, then LM): {} iterations, {took:.3} s in all, {}; cost {:.6e} -> {last:.6e} (half {:.6e})",
                rep.start,
                rep.optimize.iterations,
                rep.optimize.stop.describe(),
                rep.start_cost,
                last / 2.0
            );
        }
        Err(e) => println!("  solve failed: {e}"),
    }
    // Powell's dogleg from the file's poses.
    let mut dl = full.clone();
    let t = Instant::now();
    match dl.optimize(&OptimizerConfig {
        dogleg: true,
        ..batch
    }) {
        Ok(rep) => {
            let took = t.elapsed().as_secs_f64();
            let last = dl.total_cost(RobustKernel::None);
            rec.insert("dogleg".into(), solve(rep.iterations, took, rep.stop, last));
            println!(
                "  batch dogleg from the file's poses: {} iterations, {took:.3} s, {}; cost {last:.6e} (half {:.6e})",
                rep.iterations,
                rep.stop.describe(),
                last / 2.0
            )
        }
        Err(e) => println!("  batch dogleg failed: {e}"),
    }
    // A start, then LM: printed and recorded under `key`. `init` moves the graph to the
    // start and describes it.
    let mut from_start =
        |key: &str, name: &str, init: &dyn Fn(&mut PoseGraph) -> Result<String>| {
            let mut g = full.clone();
            let t = Instant::now();
            let what = match init(&mut g) {
                Ok(what) => what,
                Err(e) => return println!("  {name} failed: {e}"),
            };
            let init_took = t.elapsed().as_secs_f64();
            let start = g.total_cost(RobustKernel::None);
            let t = Instant::now();
            match g.optimize(&batch) {
                Ok(rep) => {
                    let last = g.total_cost(RobustKernel::None);
                    let mut r = solve(rep.iterations, t.elapsed().as_secs_f64(), rep.stop, last);
                    r["init_seconds"] = init_took.into();
                    r["init_cost"] = start.into();
                    rec.insert(key.into(), r);
                    println!(
                    "  {name} ({init_took:.3} s, {what}): cost {start:.6e}; then LM: {} iterations, {:.3} s, {}; cost {last:.6e} (half {:.6e})",
                    rep.iterations,
                    t.elapsed().as_secs_f64(),
                    rep.stop.describe(),
                    last / 2.0
                );
                }
                Err(e) => println!("  LM from the {name} failed: {e}"),
            }
        };
    // The rotation-first (LAGO) start: orientations, then positions, linear.
    from_start("lago_lm", "rotation-first start", &|g| {
        g.initialize_rotation_first()
            .map(|init| format!("{} edges unwound", init.wound_edges))
    });
    // The incremental start: the graph replayed in order (local updates, batch steps at
    // the gate and every 100 nodes).
    from_start("incremental_lm", "incremental start", &|g| {
        g.initialize_incremental(&IncrementalConfig::default())
            .map(|init| {
                format!(
                    "{} batch steps, {} forced by the gate",
                    init.batches, init.gated
                )
            })
    });
    if incremental == 0 {
        json.push(rec.into());
        return Ok(());
    }
    // The last `incremental` poses added one at a time: each starts from an odometry edge
    // into it (else the previous pose), every edge between known poses and every landmark
    // observation it makes are added (a landmark seen for the first time enters where the
    // observation puts it), then the incremental updater (local refinement, a batch step
    // when a new edge is above the gate or every 100 updates).
    let n = full.len();
    let start = n.saturating_sub(incremental).max(1);
    let mut g = PoseGraph::new();
    for p in &full.poses()[..start] {
        g.add_node(*p)?;
    }
    for k in 0..start {
        g.set_fixed(k, full.is_fixed(k))?;
    }
    let mut into: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, e) in full.edges().iter().enumerate() {
        into[e.from.max(e.to)].push(i);
    }
    for e in full.edges().iter().filter(|e| e.from.max(e.to) < start) {
        let id = g.add_edge(e.from, e.to, e.measurement, e.information, e.kind)?;
        g.set_robust(id, e.robust)?;
    }
    // Landmarks by first observation; ids in `g` follow that order.
    let mut seen_by: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, pe) in full.point_edges().iter().enumerate() {
        seen_by[pe.pose].push(i);
    }
    let mut point_of: Vec<Option<usize>> = vec![None; full.points().len()];
    let mut observe = |g: &mut PoseGraph, i: usize, guess: nalgebra::Vector2<f64>| {
        let pe = &full.point_edges()[i];
        let id = match point_of[pe.point] {
            Some(id) => id,
            None => {
                let id = g.add_point(guess)?;
                point_of[pe.point] = Some(id);
                id
            }
        };
        g.add_point_edge(pe.pose, id, pe.measurement, pe.information)
    };
    for &i in seen_by[..start].iter().flatten() {
        let p = full.points()[full.point_edges()[i].point];
        observe(&mut g, i, p)?;
    }
    if let Err(e) = g.optimize(&batch) {
        println!("  incremental: the first {start} poses do not optimise ({e}); skipped");
        json.push(rec.into());
        return Ok(());
    }
    let mut inc = Incremental::new(IncrementalConfig::default(), &g)?;
    let mut times = Vec::with_capacity(n - start);
    let (mut gated, mut periodic) = (0, 0);
    for (k, edges) in into.iter().enumerate().skip(start) {
        let t = Instant::now();
        let guess = edges
            .iter()
            .map(|&i| &full.edges()[i])
            .find(|e| e.to == k && e.kind == EdgeKind::Odometry)
            .map(|e| g.poses()[e.from] * e.measurement)
            .unwrap_or(g.poses()[k - 1]);
        g.add_node(guess)?;
        g.set_fixed(k, full.is_fixed(k))?;
        for &i in edges {
            let e = &full.edges()[i];
            let id = g.add_edge(e.from, e.to, e.measurement, e.information, e.kind)?;
            g.set_robust(id, e.robust)?;
        }
        for &i in &seen_by[k] {
            let pe = &full.point_edges()[i];
            let at = g.poses()[k] * nalgebra::Point2::from(pe.measurement);
            observe(&mut g, i, at.coords)?;
        }
        match inc.update(&mut g)?.batch {
            Some(BatchReason::Gate) => gated += 1,
            Some(_) => periodic += 1,
            None => {}
        }
        times.push(t.elapsed().as_secs_f64());
    }
    let before_finish = g.total_cost(RobustKernel::None);
    let t = Instant::now();
    inc.finish(&mut g)?;
    let finish = t.elapsed().as_secs_f64();
    times.sort_by(f64::total_cmp);
    let q = |f: f64| times[((times.len() - 1) as f64 * f).round() as usize] * 1e3;
    println!(
        "  incremental, the last {} of {n} poses added in order: {:.3} ms median, {:.3} ms p95, {:.3} ms max, {:.3} ms mean per pose ({} batch steps forced by the gate, {} periodic); cost then {:.6e}, after a final batch step ({:.3} s) {:.6e}",
        times.len(),
        q(0.5),
        q(0.95),
        q(1.0),
        1e3 * times.iter().sum::<f64>() / times.len() as f64,
        gated,
        periodic,
        before_finish,
        finish,
        g.total_cost(RobustKernel::None)
    );
    rec.insert(
        "incremental".into(),
        serde_json::json!({"poses": times.len(), "median_s": q(0.5) / 1e3, "p95_s": q(0.95) / 1e3,
                           "max_s": q(1.0) / 1e3,
                           "mean_s": times.iter().sum::<f64>() / times.len() as f64,
                           "gated": gated, "periodic": periodic, "cost": before_finish,
                           "final_batch_seconds": finish,
                           "cost_after_final_batch": g.total_cost(RobustKernel::None)}),
    );
    json.push(rec.into());
    Ok(())
}

fn bench_graph(
    name: &str,
    mut g: PoseGraph,
    truth: Option<&[Se2]>,
    quick: bool,
) -> anyhow::Result<()> {
    let before = truth.map(|t| rms_error(g.poses(), t).0);
    let t = Instant::now();
    let rep = g.optimize(&OptimizerConfig::default())?;
    let opt = t.elapsed().as_secs_f64();
    let after = truth.map(|t| rms_error(g.poses(), t).0);
    let last = g.len() - 1;
    let t = Instant::now();
    let _ = g.marginal(last)?; // includes the factorization at the optimum
    let first_marginal = t.elapsed().as_secs_f64();
    let k = if quick { 20 } else { 100 };
    let nodes: Vec<usize> = (0..k).map(|i| i * (g.len() - 1) / k).collect();
    let t = Instant::now();
    let _ = g.marginals(&nodes)?;
    let more = t.elapsed().as_secs_f64() / k as f64;
    println!(
        "{name}: {} nodes {} edges | LM {} it {:.3} s, cost {:.3e} -> {:.3e}{} | marginal: first {:.1} ms (with factorization), then {:.2} ms/node",
        g.len(),
        g.edges().len(),
        rep.iterations,
        opt,
        rep.initial_cost,
        rep.final_cost,
        match (before, after) {
            (Some(b), Some(a)) => format!(", RMS error {b:.3} -> {a:.3} m"),
            _ => String::new(),
        },
        1e3 * first_marginal,
        1e3 * more
    );
    Ok(())
}

/// Adds the last `updates` nodes one by one (with their edges): incremental = warm-started
/// LM after each update that adds a closure; batch = LM from the odometry initialisation.
fn incremental(m: &ManhattanGraph, updates: usize) -> anyhow::Result<()> {
    let full = &m.graph;
    let n = full.len();
    let start = n - updates;
    // Graph of the first `start` nodes, optimised.
    let sub = |k: usize| -> anyhow::Result<PoseGraph> {
        let mut g = PoseGraph::new();
        for p in &full.poses()[..k] {
            g.add_node(*p)?;
        }
        for e in full.edges().iter().filter(|e| e.from < k && e.to < k) {
            let id = g.add_edge(e.from, e.to, e.measurement, e.information, e.kind)?;
            g.set_robust(id, e.robust)?;
        }
        Ok(g)
    };
    let mut g = sub(start)?;
    g.optimize(&OptimizerConfig::default())?;
    let cfg = OptimizerConfig {
        max_iterations: 5,
        ..Default::default()
    };
    let t = Instant::now();
    let mut solves = 0;
    for k in start..n {
        let e_odo = full
            .edges()
            .iter()
            .find(|e| e.to == k && e.kind == EdgeKind::Odometry)
            .expect("chain");
        let guess = g.poses()[e_odo.from] * e_odo.measurement;
        g.add_node(guess)?;
        let mut closed = false;
        for e in full.edges().iter().filter(|e| e.to == k) {
            let id = g.add_edge(e.from, e.to, e.measurement, e.information, e.kind)?;
            g.set_robust(id, e.robust)?;
            closed |= e.kind == EdgeKind::LoopClosure;
        }
        if closed {
            g.optimize(&cfg)?;
            solves += 1;
        }
    }
    let inc = t.elapsed().as_secs_f64() / updates as f64;
    let (inc_err, _) = rms_error(g.poses(), &m.truth);
    // Batch: from the odometry initial guess, at 5 checkpoints.
    let t = Instant::now();
    let checks = 5;
    let mut batch_err = 0.0;
    for c in 1..=checks {
        let k = start + c * updates / checks;
        let mut b = sub(k)?;
        b.optimize(&OptimizerConfig::default())?;
        batch_err = rms_error(b.poses(), &m.truth[..k]).0;
    }
    let batch = t.elapsed().as_secs_f64() / checks as f64;
    println!(
        "  incremental over the last {updates} of {n} nodes: {:.2} ms/update ({solves} warm-started solves), final RMS {:.3} m | batch from odometry: {:.1} ms/update, RMS {:.3} m | batch/incremental = {:.0}x",
        1e3 * inc,
        inc_err,
        1e3 * batch,
        batch_err,
        batch / inc
    );
    Ok(())
}
