//! The paper's experiment in-process: a 5 m x 5 m lab, R1 high-level (pose = ground truth
//! plus small noise, with that covariance), R2 and R3 low-level with odometry only; R1
//! measures range and bearing of R2 and R3. Motions: (i) uniform linear, heading 0; (ii)
//! broken line (heading switching between +30 and -30 degrees). PF, PSO-PF and PDPSO-PF
//! run side by side on the same recorded data; position MSE per robot with a 95 % interval
//! over the seeds, error per time step, cost per step (swarm iterations and fitness
//! evaluations per update), and a comparison at equal compute time.
//!
//! Two configurations of the swarm filters: "paper" (eq. 18's weights `w p(z | x)` at the
//! moved positions, and the swarm runs its full `max_iterations` every update: no early
//! stop, the paper gives none) and "ours" (prior-corrected weights and the 0.6 fitness stop,
//! the library default). The ablation switches PDPSO's population-density step off (a
//! multi-swarm PSO with the starting split), everything else equal; "eq. 18, stop 0.6" rows
//! take the paper's weights with our early stop, to tell which choice moves the result.
//! `--out DIR` writes the
//! tables as coop_pf.md and coop_pf.json.

use std::time::Instant;

use anyhow::{Context, Result};
use clap::Parser;
use multibot_coop_pf::{
    Algorithm, FilterConfig, Geometry, Measurement, Observation, ParticleFilter, Pose2,
    PoseEstimate, PsoWeighting,
};
use multibot_sim::drive::Twist2;
use multibot_sim::sensors::RelativeSensor;
use multibot_sim::sim::{RobotConfig, Sim};
use multibot_sim::World;
use nalgebra::Isometry2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

#[derive(Parser, Debug)]
#[command(about = "PF vs PSO-PF vs PDPSO-PF on the paper's three-robot lab experiment")]
struct Args {
    /// Number of seeds (runs) per motion.
    #[arg(long, default_value_t = 50)]
    seeds: u64,
    /// First seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Particles per filter (equal-count comparison).
    #[arg(long, default_value_t = 100)]
    particles: usize,
    /// Filter steps per run (one observation of each low-level robot per step).
    #[arg(long, default_value_t = 80)]
    steps: usize,
    /// Time per filter step (s).
    #[arg(long, default_value_t = 0.5)]
    step_time: f64,
    /// PSO stop threshold on the best fitness (the library default when absent).
    #[arg(long)]
    stop_fitness: Option<f64>,
    /// PSO iteration limit (the library default when absent).
    #[arg(long)]
    iterations: Option<usize>,
    /// Skip the equal-compute-time comparison.
    #[arg(long)]
    no_equal_time: bool,
    /// Write the tables as DIR/coop_pf.md and DIR/coop_pf.json.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

/// Sim integration step (s).
const SIM_DT: f64 = 0.05;
/// R1's pose error (stddev: m, m, rad) and the covariance it reports.
const R1_SIGMA: (f64, f64, f64) = (0.01, 0.01, 0.5 * std::f64::consts::PI / 180.0);
/// Prior on the low-level robots' start poses (stddev: m, m, rad).
const PRIOR_SIGMA: (f64, f64, f64) = (0.3, 0.3, 10.0 * std::f64::consts::PI / 180.0);

#[derive(Clone, Copy, PartialEq)]
enum Motion {
    Linear,
    BrokenLine,
}

/// One filter step of recorded data for one low-level robot.
#[derive(Clone)]
struct Frame {
    increment: Pose2,
    observation: Option<Observation>,
    truth: Pose2,
    odometry_only: Pose2,
}

/// One run's data: per low-level robot, its prior and frames.
struct Run {
    priors: Vec<PoseEstimate>,
    frames: Vec<Vec<Frame>>,
}

fn pose_of(iso: &Isometry2<f64>) -> Pose2 {
    Pose2::new(iso.translation.x, iso.translation.y, iso.rotation.angle())
}

fn record(motion: Motion, seed: u64, args: &Args) -> Result<Run> {
    let world = World::embedded("lab").context("lab world")?;
    let mut cfgs = vec![
        RobotConfig::new("r1", (0.5, 2.5, 0.0)),
        RobotConfig::new("r2", (0.5, 1.0, 0.0)),
        RobotConfig::new("r3", (0.5, 4.0, 0.0)),
    ];
    for c in &mut cfgs {
        c.laser = None;
        c.bearings = None;
    }
    cfgs[0].relative = Some(RelativeSensor::default());
    let sensor = RelativeSensor::default();
    let mut sim = Sim::new(world, cfgs, seed).context("sim")?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED_0000_BE4C);
    let mut n = || -> f64 { StandardNormal.sample(&mut rng) };
    let low = [1usize, 2];
    let priors: Vec<PoseEstimate> = low
        .iter()
        .map(|&i| {
            let t = pose_of(&sim.robots()[i].pose);
            let mean = Pose2::new(
                t.x + PRIOR_SIGMA.0 * n(),
                t.y + PRIOR_SIGMA.1 * n(),
                t.theta + PRIOR_SIGMA.2 * n(),
            );
            PoseEstimate::with_stddevs(mean, PRIOR_SIGMA.0, PRIOR_SIGMA.1, PRIOR_SIGMA.2)
        })
        .collect();
    let mut dead: Vec<Pose2> = priors.iter().map(|p| p.mean).collect();
    let mut last_odom: Vec<Pose2> = low.iter().map(|_| Pose2::default()).collect();
    let mut frames = vec![Vec::with_capacity(args.steps); low.len()];
    let sub = (args.step_time / SIM_DT).round().max(1.0) as usize;
    let speed = 0.1;
    for k in 0..args.steps {
        for _ in 0..sub {
            let t = sim.time();
            for i in 0..3 {
                let heading = sim.robots()[i].pose.rotation.angle();
                let target: f64 = match (motion, i) {
                    (Motion::Linear, _) | (_, 0) => 0.0,
                    (Motion::BrokenLine, _) => {
                        let seg = (t / 8.0) as i64;
                        let up = (seg % 2 == 0) == (i == 1);
                        if up {
                            30f64.to_radians()
                        } else {
                            -30f64.to_radians()
                        }
                    }
                };
                let w = (2.0 * multibot_coop_pf::wrap_angle(target - heading)).clamp(-1.0, 1.0);
                sim.set_command(i, Twist2 { v: speed, w })?;
            }
            sim.step(SIM_DT);
        }
        let obs = sim.relative(0);
        let r1 = pose_of(&sim.robots()[0].pose);
        let r1_est = PoseEstimate::with_stddevs(
            Pose2::new(
                r1.x + R1_SIGMA.0 * n(),
                r1.y + R1_SIGMA.1 * n(),
                r1.theta + R1_SIGMA.2 * n(),
            ),
            R1_SIGMA.0,
            R1_SIGMA.1,
            R1_SIGMA.2,
        );
        for (j, &i) in low.iter().enumerate() {
            let odom = pose_of(sim.robots()[i].odometry.pose());
            let increment = last_odom[j].between(&odom);
            last_odom[j] = odom;
            dead[j] = dead[j].compose(&increment);
            let observation = obs.iter().find(|o| o.target == i).map(|o| Observation {
                measurement: Measurement {
                    range: o.range,
                    bearing: o.bearing,
                    range_stddev: sensor.range_stddev,
                    bearing_stddev: sensor.bearing_stddev,
                },
                geometry: Geometry::SeenBy(r1_est),
            });
            frames[j].push(Frame {
                increment,
                observation,
                truth: pose_of(&sim.robots()[i].pose),
                odometry_only: dead[j],
            });
        }
        let _ = k;
    }
    Ok(Run { priors, frames })
}

/// Squared position errors per robot per step, and the filter time (s).
struct Result1 {
    sq: Vec<Vec<f64>>,
    seconds: f64,
    iterations: usize,
    evaluations: usize,
    updates: usize,
    reinits: usize,
}

fn run_filter(run: &Run, cfg: &FilterConfig, seed: u64) -> Result<Result1> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Result1 {
        sq: Vec::new(),
        seconds: 0.0,
        iterations: 0,
        evaluations: 0,
        updates: 0,
        reinits: 0,
    };
    for (prior, frames) in run.priors.iter().zip(&run.frames) {
        let mut f = ParticleFilter::new(*cfg)?;
        f.init_gaussian(prior, &mut rng)?;
        let mut sq = Vec::with_capacity(frames.len());
        for fr in frames {
            let t0 = Instant::now();
            f.predict(&fr.increment, &mut rng)?;
            if let Some(o) = &fr.observation {
                let r = f.update(o, &mut rng)?;
                out.evaluations += r.evaluations;
                out.iterations += r.iterations;
                out.updates += 1;
                out.reinits += (r.outcome == multibot_coop_pf::Outcome::Reinitialised) as usize;
            }
            let est = f.estimate().context("estimate")?;
            out.seconds += t0.elapsed().as_secs_f64();
            sq.push(est.mean.distance(&fr.truth).powi(2));
        }
        out.sq.push(sq);
    }
    Ok(out)
}

struct Variant {
    name: String,
    cfg: FilterConfig,
}

struct Totals {
    name: String,
    particles: usize,
    /// Sum over seeds of squared errors, indexed by robot, then step.
    sq: Vec<Vec<f64>>,
    seconds: f64,
    steps: usize,
    iterations: usize,
    evaluations: usize,
    updates: usize,
    reinits: usize,
    runs: usize,
    /// Per-run MSE (both robots, all steps).
    per_run: Vec<f64>,
}

impl Totals {
    fn mse(&self, robot: usize) -> f64 {
        self.sq[robot].iter().sum::<f64>() / (self.sq[robot].len() * self.runs) as f64
    }
    /// Mean filter time per team step (both robots) (s).
    fn step_time(&self) -> f64 {
        self.seconds / self.steps as f64
    }
    /// Mean and half-width of the 95 % Student-t interval of the per-run MSE (0 for one run).
    fn mse_interval(&self) -> (f64, f64) {
        let c = multibot_core::stats::MeanCi::of(&self.per_run).expect("finite MSEs");
        (c.mean, if c.ci95.is_finite() { c.ci95 } else { 0.0 })
    }
    fn per_update(&self, count: usize) -> f64 {
        count as f64 / self.updates.max(1) as f64
    }
    fn json(&self) -> serde_json::Value {
        let (m, ci) = self.mse_interval();
        serde_json::json!({
            "filter": self.name, "particles": self.particles,
            "mse_r2": self.mse(0), "mse_r3": self.mse(1), "mse_mean": m, "mse_ci95": ci,
            "step_us": self.step_time() * 1e6,
            "iterations_per_update": self.per_update(self.iterations),
            "evaluations_per_update": self.per_update(self.evaluations),
            "reinits": self.reinits, "runs": self.runs,
        })
    }
}

fn evaluate(runs: &[Run], variants: &[Variant], base_seed: u64) -> Result<Vec<Totals>> {
    let mut all = Vec::new();
    for (vi, v) in variants.iter().enumerate() {
        let mut t = Totals {
            name: v.name.clone(),
            particles: v.cfg.particles,
            sq: vec![vec![0.0; runs[0].frames[0].len()]; runs[0].frames.len()],
            seconds: 0.0,
            steps: 0,
            iterations: 0,
            evaluations: 0,
            updates: 0,
            reinits: 0,
            runs: runs.len(),
            per_run: Vec::new(),
        };
        for (k, run) in runs.iter().enumerate() {
            let r = run_filter(run, &v.cfg, base_seed * 1000 + k as u64 * 17 + vi as u64)?;
            for (acc, sq) in t.sq.iter_mut().zip(&r.sq) {
                for (a, s) in acc.iter_mut().zip(sq) {
                    *a += s;
                }
            }
            let cells: usize = r.sq.iter().map(Vec::len).sum();
            t.per_run
                .push(r.sq.iter().flatten().sum::<f64>() / cells as f64);
            t.seconds += r.seconds;
            t.steps += run.frames[0].len();
            t.evaluations += r.evaluations;
            t.iterations += r.iterations;
            t.updates += r.updates;
            t.reinits += r.reinits;
        }
        all.push(t);
    }
    Ok(all)
}

/// The table of one comparison, printed and as markdown lines.
fn print_tables(
    title: &str,
    totals: &[Totals],
    runs: &[Run],
    marks: &[usize],
    md: &mut Vec<String>,
) {
    println!("\n## {title}");
    println!(
        "{:<30} {:>5} {:>10} {:>10} {:>19} {:>9} {:>8} {:>6} {:>9} {:>6}",
        "filter",
        "N",
        "MSE R2",
        "MSE R3",
        "MSE mean +- 95 %",
        "step us",
        "x PF",
        "it/upd",
        "eval/upd",
        "reinit"
    );
    md.push(format!("\n### {title}\n"));
    md.push(
        "| filter | N | MSE R2 (m^2) | MSE R3 (m^2) | MSE per run, mean +- 95 % | step (us) | x PF time | iterations / update | evaluations / update | reinits |"
            .into(),
    );
    md.push("|---|---|---|---|---|---|---|---|---|---|".into());
    let base = totals[0].step_time();
    for t in totals {
        let (m, ci) = t.mse_interval();
        let (it, ev) = (t.per_update(t.iterations), t.per_update(t.evaluations));
        println!(
            "{:<30} {:>5} {:>10.5} {:>10.5} {:>10.5} +- {:<6.5} {:>9.1} {:>8.2} {:>6.2} {:>9.1} {:>6}",
            t.name,
            t.particles,
            t.mse(0),
            t.mse(1),
            m,
            ci,
            t.step_time() * 1e6,
            t.step_time() / base,
            it,
            ev,
            t.reinits
        );
        md.push(format!(
            "| {} | {} | {:.5} | {:.5} | {:.5} +- {:.5} | {:.1} | {:.2} | {:.2} | {:.1} | {} |",
            t.name,
            t.particles,
            t.mse(0),
            t.mse(1),
            m,
            ci,
            t.step_time() * 1e6,
            t.step_time() / base,
            it,
            ev,
            t.reinits
        ));
    }
    // Odometry only, for scale.
    let mut odo = [0.0; 2];
    for run in runs {
        for (j, fr) in run.frames.iter().enumerate() {
            odo[j] += fr
                .iter()
                .map(|f| f.odometry_only.distance(&f.truth).powi(2))
                .sum::<f64>();
        }
    }
    let cnt = (runs.len() * runs[0].frames[0].len()) as f64;
    println!(
        "{:<22} {:>5} {:>11.5} {:>11.5} {:>11.5}",
        "odometry only",
        "-",
        odo[0] / cnt,
        odo[1] / cnt,
        0.5 * (odo[0] + odo[1]) / cnt
    );
    println!("\nposition RMSE (m, both robots, over seeds) at time step:");
    print!("{:<22}", "filter");
    for m in marks {
        print!(" {:>7}", format!("k={m}"));
    }
    println!();
    for t in totals {
        print!("{:<22}", t.name);
        for &m in marks {
            let s = (t.sq[0][m - 1] + t.sq[1][m - 1]) / (2 * t.runs) as f64;
            print!(" {:>7.4}", s.sqrt());
        }
        println!();
    }
}

/// A default filter config with the CLI's PSO overrides.
fn config(args: &Args, algorithm: Algorithm, particles: usize) -> FilterConfig {
    let mut c = FilterConfig::with(algorithm, particles);
    if let Some(f) = args.stop_fitness {
        c.pso.stop_fitness = f;
    }
    if let Some(i) = args.iterations {
        c.pso.max_iterations = i;
    }
    c
}

/// Filter time per team step (s): the minimum over `reps` timed passes over the first few
/// runs (the minimum filters out the other jobs on a shared machine).
fn calibrate(runs: &[Run], cfg: &FilterConfig, reps: usize) -> Result<f64> {
    let sample = &runs[..runs.len().min(5)];
    let mut best = f64::INFINITY;
    for rep in 0..reps {
        let mut secs = 0.0;
        let mut steps = 0;
        for (k, run) in sample.iter().enumerate() {
            secs += run_filter(run, cfg, 99 + (rep * 31 + k) as u64)?.seconds;
            steps += run.frames[0].len();
        }
        best = best.min(secs / steps as f64);
    }
    Ok(best)
}

/// Mean, standard error and 95 % Student-t half-width of the per-run MSE differences
/// `a - b` (paired by seed).
fn paired(a: &Totals, b: &Totals) -> (f64, f64, f64) {
    let d: Vec<f64> = a
        .per_run
        .iter()
        .zip(&b.per_run)
        .map(|(x, y)| x - y)
        .collect();
    let n = d.len() as f64;
    let m = d.iter().sum::<f64>() / n;
    let v = d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    let se = (v / n).sqrt();
    (m, se, multibot_core::stats::t975(d.len().max(2) - 1) * se)
}

/// Paired differences of per-run MSE, `a - b` for each (a, b) of `pairs` (indices).
fn print_paired(
    t: &[Totals],
    pairs: &[(usize, usize)],
    md: &mut Vec<String>,
    json: &mut Vec<serde_json::Value>,
) {
    md.push(String::new());
    for &(a, b) in pairs {
        let (m, se, ci) = paired(&t[a], &t[b]);
        let line = format!(
            "MSE({}) - MSE({}) per seed: {:+.5} +- {:.5} m^2 (mean +- 95 % t-interval, {:.1} s.e.)",
            t[a].name,
            t[b].name,
            m,
            ci,
            m / se.max(1e-300)
        );
        println!("  {line}");
        md.push(format!("- {line}"));
        json.push(serde_json::json!({"a": t[a].name, "b": t[b].name, "mean": m, "ci95": ci}));
    }
}

/// A swarm filter in the paper's configuration: eq. 18's weights, the full iteration count
/// every update (no early stop: the paper gives none) unless the CLI sets one.
fn paper(args: &Args, algorithm: Algorithm, n: usize) -> FilterConfig {
    let mut c = config(args, algorithm, n);
    c.pso.weighting = PsoWeighting::Likelihood;
    c.pso.stop_fitness = args.stop_fitness.unwrap_or(f64::INFINITY);
    c
}

/// The library's default early stop (unless the CLI sets one).
fn stop_early(args: &Args, mut c: FilterConfig) -> FilterConfig {
    c.pso.stop_fitness = args
        .stop_fitness
        .unwrap_or(FilterConfig::default().pso.stop_fitness);
    c
}

fn without_density(mut c: FilterConfig) -> FilterConfig {
    c.pdpso.population_dynamics = false;
    c
}

fn main() -> Result<()> {
    let args = Args::parse();
    anyhow::ensure!(
        args.seeds >= 1 && args.steps >= 1 && args.particles >= 2,
        "need seeds, steps >= 1 and particles >= 2"
    );
    let n = args.particles;
    let v = |name: &str, cfg: FilterConfig| Variant {
        name: name.into(),
        cfg,
    };
    // Indices: 0 PF; 1, 2, 3 the paper's PSO-PF, PDPSO-PF, PDPSO-PF without the density
    // step; 4, 5, 6 the same in our configuration.
    let variants = vec![
        v("PF", config(&args, Algorithm::Pf, n)),
        v("PSO-PF (paper)", paper(&args, Algorithm::PsoPf, n)),
        v("PDPSO-PF (paper)", paper(&args, Algorithm::PdpsoPf, n)),
        v(
            "PDPSO-PF (paper, no density)",
            without_density(paper(&args, Algorithm::PdpsoPf, n)),
        ),
        v("PSO-PF (ours)", config(&args, Algorithm::PsoPf, n)),
        v("PDPSO-PF (ours)", config(&args, Algorithm::PdpsoPf, n)),
        v(
            "PDPSO-PF (ours, no density)",
            without_density(config(&args, Algorithm::PdpsoPf, n)),
        ),
        // 7, 8: eq. 18's weights with our early stop (the swarm then runs about 0.1
        // iteration per update): which of the two choices moves the result.
        v(
            "PSO-PF (eq. 18, stop 0.6)",
            stop_early(&args, paper(&args, Algorithm::PsoPf, n)),
        ),
        v(
            "PDPSO-PF (eq. 18, stop 0.6)",
            stop_early(&args, paper(&args, Algorithm::PdpsoPf, n)),
        ),
    ];
    let pairs = [
        (2, 1),
        (1, 0),
        (2, 0),
        (2, 3),
        (5, 4),
        (4, 0),
        (5, 0),
        (5, 6),
        (8, 7),
        (7, 0),
    ];
    let header = format!(
        "coop_pf_bench: lab 5 m x 5 m, R1 high-level (truth + N(0, 1 cm, 0.5 deg)), R2/R3 low-level; \
         {} seeds from {}, {} steps of {} s, N = {n}; prior sd 0.3 m / 10 deg; odometry: sim default",
        args.seeds, args.seed, args.steps, args.step_time
    );
    println!("{header}");
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "?".into());
    let mut md = vec![
        "# coop_pf_bench".to_string(),
        String::new(),
        format!("{header}. CPU: {cpu}."),
    ];
    let mut sections = Vec::new();
    let mut marks: Vec<usize> = [1, 2, 3, 5, 10, 20, 40, 60, 80, 120, 160]
        .into_iter()
        .filter(|&m| m <= args.steps)
        .collect();
    if marks.last() != Some(&args.steps) {
        marks.push(args.steps);
    }
    let wall = Instant::now();
    let order = |t: &[Totals], pso: usize, pd: usize| {
        let m = |i: usize| t[i].mse(0) + t[i].mse(1);
        m(pd) < m(pso) && m(pso) < m(0)
    };
    for (motion, title) in [
        (Motion::Linear, "(i) uniform linear motion"),
        (Motion::BrokenLine, "(ii) broken-line motion"),
    ] {
        let runs: Vec<Run> = (0..args.seeds)
            .map(|s| record(motion, args.seed + s, &args))
            .collect::<Result<_>>()?;
        let totals = evaluate(&runs, &variants, args.seed)?;
        let section = format!("{title}: equal particle count");
        print_tables(&section, &totals, &runs, &marks, &mut md);
        let verdict = format!(
            "paper's order PDPSO-PF < PSO-PF < PF reproduced: paper configuration {}, ours {}",
            if order(&totals, 1, 2) { "yes" } else { "no" },
            if order(&totals, 4, 5) { "yes" } else { "no" }
        );
        println!("{verdict}");
        md.push(String::new());
        md.push(verdict);
        let mut diffs = Vec::new();
        print_paired(&totals, &pairs, &mut md, &mut diffs);
        sections.push(serde_json::json!({
            "section": section,
            "filters": totals.iter().map(Totals::json).collect::<Vec<_>>(),
            "paired": diffs,
        }));
        let pf = &totals[0];
        println!(
            "throughput: PF {:.2e} particle updates/s; swarm filters (fitness evaluations/s): {}",
            (pf.particles * pf.updates) as f64 / pf.seconds,
            totals[1..]
                .iter()
                .map(|t| format!("{} {:.2e}", t.name, t.evaluations as f64 / t.seconds))
                .collect::<Vec<_>>()
                .join(", ")
        );
        if args.no_equal_time {
            continue;
        }
        // Equal compute time: scale PF's and PSO-PF's particle counts by the calibrated time
        // ratio to PDPSO-PF of the same configuration (cost is about linear in N), then
        // check with a second calibration.
        for (label, pso, pd) in [("paper", 1usize, 2usize), ("ours", 4, 5)] {
            let cal: Vec<f64> = [0, pso, pd]
                .iter()
                .map(|&i| calibrate(&runs, &variants[i].cfg, 5))
                .collect::<Result<_>>()?;
            println!(
                "calibrated step time ({label}, min of 5 passes): PF {:.1} us, PSO-PF {:.1} us ({:.2} x PF), PDPSO-PF {:.1} us ({:.2} x PF)",
                cal[0] * 1e6, cal[1] * 1e6, cal[1] / cal[0], cal[2] * 1e6, cal[2] / cal[0]
            );
            let scaled = |i: usize| ((n as f64 * cal[2] / cal[i]).round() as usize).max(2);
            let mut pso_cfg = variants[pso].cfg;
            pso_cfg.particles = scaled(1);
            let eq = vec![
                v("PF (equal time)", config(&args, Algorithm::Pf, scaled(0))),
                v(&format!("PSO-PF ({label}, equal time)"), pso_cfg),
                v(&variants[pd].name, variants[pd].cfg),
            ];
            let eq_totals = evaluate(&runs, &eq, args.seed + 7)?;
            let check: Vec<f64> = eq
                .iter()
                .map(|v| calibrate(&runs, &v.cfg, 5))
                .collect::<Result<_>>()?;
            println!(
                "equal-time check (calibrated): PF {:.1} us, PSO-PF {:.1} us, PDPSO-PF {:.1} us per team step",
                check[0] * 1e6, check[1] * 1e6, check[2] * 1e6
            );
            let section = format!("{title}: equal compute time, {label} configuration");
            print_tables(&section, &eq_totals, &runs, &marks, &mut md);
            let verdict = format!(
                "equal-time order PDPSO-PF < PSO-PF < PF ({label}): {}",
                if order(&eq_totals, 1, 2) { "yes" } else { "no" }
            );
            println!("{verdict}");
            md.push(String::new());
            md.push(verdict);
            let mut diffs = Vec::new();
            print_paired(&eq_totals, &[(2, 1), (1, 0), (2, 0)], &mut md, &mut diffs);
            sections.push(serde_json::json!({
                "section": section,
                "filters": eq_totals.iter().map(Totals::json).collect::<Vec<_>>(),
                "paired": diffs,
            }));
        }
    }
    println!("\nbench wall time {:.1} s", wall.elapsed().as_secs_f64());
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let md_path = dir.join("coop_pf.md");
        std::fs::write(&md_path, md.join("\n") + "\n")
            .with_context(|| format!("writing {}", md_path.display()))?;
        let json_path = dir.join("coop_pf.json");
        let doc = serde_json::json!({"header": header, "cpu": cpu, "sections": sections});
        std::fs::write(&json_path, serde_json::to_string_pretty(&doc)? + "\n")
            .with_context(|| format!("writing {}", json_path.display()))?;
        println!("written: {}, {}", md_path.display(), json_path.display());
    }
    Ok(())
}
