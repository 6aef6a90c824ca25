//! Tracking bench: the paper's line and sinusoid tasks on the simulator's dynamic model
//! with SFSMNN, plain SMC and PID side by side, then the same over randomised physical
//! parameters. Prints tables and writes PNG plots.
//!
//! `cargo run -p multibot-bench --release --bin controller_bench -- --out DIR`; with
//! `--ablations`, the NN tuning switched off with everything else equal (`ablation.rs`).

#[path = "controller_bench/ablation.rs"]
mod ablation;

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Parser;
use multibot_bench::plot::{Figure, Legend, Series};
use multibot_control::tracking::{run_tracking, PaperPath, TrackingConfig, TrackingRun};
use multibot_control::{ControllerKind, VelocitySurface, WheelLoopConfig};
use multibot_sim::dynamics::WheelParams;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[derive(Parser, Debug)]
#[command(about = "SFSMNN vs SMC vs PID on the paper's tracking tasks (dynamic model)")]
struct Args {
    /// Output directory for the PNG plots.
    #[arg(long, default_value = "target/controller_bench")]
    out: PathBuf,
    /// Control period (s).
    #[arg(long, default_value_t = 0.02)]
    dt: f64,
    /// Encoder ticks per wheel revolution (0 = exact).
    #[arg(long, default_value_t = 2048)]
    ticks: u32,
    /// Control periods of actuation delay.
    #[arg(long, default_value_t = 1)]
    delay: usize,
    /// Cruise speed (m/s).
    #[arg(long, default_value_t = 0.4)]
    speed: f64,
    /// Seeds of the randomised-parameter runs (0 skips them).
    #[arg(long, default_value_t = 8)]
    seeds: u64,
    /// Relative spread of the randomised parameters.
    #[arg(long, default_value_t = 0.3)]
    spread: f64,
    /// Use the paper's literal velocity inputs (e_v, de_v/dt) instead of the integral surface.
    #[arg(long)]
    rate_surface: bool,
    /// Disable SFSMNN tuning (fixed singletons).
    #[arg(long)]
    no_tuning: bool,
    /// Skip writing plots.
    #[arg(long)]
    no_plots: bool,
    /// Instead of the tables: SFSMNN tuning on vs off (nominal and x4 initial singletons,
    /// integral and the paper's rate surface) beside PID on `--ablation-seeds` randomised
    /// plants x the three paths; writes controller_ablation.md and .json into --out.
    #[arg(long)]
    ablations: bool,
    /// Randomised plants of --ablations.
    #[arg(long, default_value_t = 20)]
    ablation_seeds: u64,
}

/// Factor on the initial singletons of the "too large" scenario.
const AGGRESSIVE: f64 = 4.0;

const COLORS: [[u8; 3]; 3] = [[31, 119, 180], [214, 39, 40], [44, 160, 44]];

fn loop_config(kind: ControllerKind, args: &Args) -> WheelLoopConfig {
    let mut cfg = WheelLoopConfig::for_kind(kind);
    if args.rate_surface {
        cfg.velocity_surface = VelocitySurface::Rate;
    }
    if args.no_tuning {
        for c in [&mut cfg.velocity, &mut cfg.azimuth] {
            if let multibot_control::ControllerConfig::Sfsmnn(s) = c {
                s.tuning = false;
            }
        }
    }
    cfg
}

fn header() {
    println!(
        "{:<10} {:>4} {:>6} {:>8} {:>8} {:>7} {:>7} {:>9} {:>8} {:>8} {:>7} {:>7}",
        "ctrl",
        "arr",
        "time_s",
        "rms_ct_m",
        "max_ct_m",
        "rms_ev",
        "sv_fl/s",
        "sphi_fl/s",
        "sphi_raw",
        "TV_Nm/s",
        "int_u2",
        "work_J"
    );
}

fn row(name: &str, r: &TrackingRun) {
    let m = &r.metrics;
    println!(
        "{:<10} {:>4} {:>6.1} {:>8.3} {:>8.3} {:>7.4} {:>7.2} {:>9.2} {:>8.2} {:>8.3} {:>7.3} {:>7.1}",
        name,
        if m.arrived { "yes" } else { "NO" },
        m.duration,
        m.rms_cross_track,
        m.max_cross_track,
        m.rms_velocity_error,
        m.s_v_flips_per_s,
        m.s_phi_flips_per_s,
        m.s_phi_raw_flips_per_s,
        m.torque_tv_per_s,
        m.energy_u2,
        m.work
    );
}

fn print_singletons(s: &(Option<[f64; 5]>, Option<[f64; 5]>)) {
    let fmt = |m: &Option<[f64; 5]>| match m {
        Some(m) => format!("PS {:.4} PB {:.4} N m", m[3], m[4]),
        None => "-".into(),
    };
    println!(
        "   SFSMNN singletons at the end: velocity {}, azimuth {}",
        fmt(&s.0),
        fmt(&s.1)
    );
}

/// SFSMNN with every initial singleton multiplied by `factor`, tuning on or off.
fn scaled_sfsmnn(args: &Args, factor: f64, tuning: bool) -> WheelLoopConfig {
    let mut cfg = loop_config(ControllerKind::Sfsmnn, args);
    for c in [&mut cfg.velocity, &mut cfg.azimuth] {
        if let multibot_control::ControllerConfig::Sfsmnn(s) = c {
            s.small *= factor;
            s.big *= factor;
            s.tuning = tuning;
        }
    }
    cfg
}

fn plots(args: &Args, path: PaperPath, pts: &[(f64, f64)], runs: &[TrackingRun]) -> Result<()> {
    let name = path.name();
    let mut traj = vec![Series::new(pts.to_vec(), [0, 0, 0], 1).labelled("reference path")];
    let mut err = Vec::new();
    let mut torque = Vec::new();
    for ((r, color), kind) in runs.iter().zip(COLORS).zip(ControllerKind::ALL) {
        let label = kind.name();
        traj.push(
            Series::new(
                r.trace.iter().map(|s| (s.pose.x, s.pose.y)).collect(),
                color,
                2,
            )
            .labelled(label),
        );
        err.push(
            Series::new(
                r.trace.iter().map(|s| (s.t, s.cross_track)).collect(),
                color,
                2,
            )
            .labelled(label),
        );
        torque.push(
            Series::new(
                r.trace
                    .iter()
                    .filter(|s| s.t >= 20.0 && s.t < 25.0)
                    .map(|s| (s.t, s.u_right))
                    .collect(),
                color,
                1,
            )
            .labelled(label),
        );
    }
    let figure = |series, title: String, x: &str, y: &str| Figure {
        title,
        x_label: x.into(),
        y_label: y.into(),
        ..Figure::new(series)
    };
    let mut trajectory = figure(
        traj,
        format!("{name} path: the robot's trajectory per controller"),
        "x (m)",
        "y (m)",
    );
    (trajectory.width, trajectory.height, trajectory.equal_aspect) = (800, 800, true);
    trajectory.legend = Legend::LowerRight;
    let files = [
        (format!("{name}_trajectory.png"), trajectory),
        (
            format!("{name}_cross_track.png"),
            figure(
                err,
                format!("{name} path: cross-track error"),
                "time (s)",
                "cross-track error (m)",
            ),
        ),
        (
            format!("{name}_torque_right.png"),
            figure(
                torque,
                format!("{name} path: right wheel torque, 20-25 s"),
                "time (s)",
                "right wheel torque (N m)",
            ),
        ),
    ];
    for (file, fig) in files {
        let p = args.out.join(file);
        fig.save(&p)
            .with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}

fn main() -> Result<()> {
    let args = Args::parse();
    if !args.no_plots {
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("creating {}", args.out.display()))?;
    }
    let mut cfg = TrackingConfig {
        control_dt: args.dt,
        ..TrackingConfig::default()
    };
    cfg.plant.encoder_ticks = args.ticks;
    cfg.plant.delay_steps = args.delay;
    cfg.follower.max_speed = args.speed;
    cfg.validate().context("scenario")?;
    if args.ablations {
        return ablation::run(
            &cfg,
            args.ablation_seeds,
            args.spread,
            AGGRESSIVE,
            &args.out,
        );
    }
    println!(
        "dynamic two-wheel model, nominal parameters {:?}",
        WheelParams::default()
    );
    println!(
        "control {} Hz, delay {} period(s), encoder {} ticks/rev, cruise {} m/s, velocity surface {}, SFSMNN tuning {}",
        1.0 / args.dt,
        args.delay,
        args.ticks,
        args.speed,
        if args.rate_surface { "rate (literal)" } else { "integral" },
        if args.no_tuning { "off" } else { "on" }
    );
    println!(
        "start {} m left of the path, {} rad heading error; max_ct after {} s; energy int_u2 = \
         integral of u_r^2+u_l^2 (N^2 m^2 s), work_J = integral of |u w| over both wheels",
        cfg.start_offset, cfg.start_heading_error, cfg.settle_time
    );
    let nominal = WheelParams::default();
    for path in PaperPath::ALL {
        let pts = path.points(0.02);
        println!(
            "\n== {} ({}), nominal parameters",
            path.name(),
            path.equation()
        );
        header();
        let mut runs = Vec::new();
        for kind in ControllerKind::ALL {
            let r = run_tracking(&pts, &loop_config(kind, &args), &nominal, &cfg)
                .with_context(|| format!("{} on {}", kind.name(), path.name()))?;
            row(kind.name(), &r);
            runs.push(r);
        }
        if let Some(r) = runs.first() {
            print_singletons(&r.final_singletons);
        }
        if !args.no_plots {
            plots(&args, path, &pts, &runs)?;
        }
    }
    println!(
        "\n== line, nominal parameters, initial singletons x{AGGRESSIVE} (too large): tuning on vs off"
    );
    header();
    let pts = PaperPath::Line.points(0.02);
    for (name, tuning) in [("SFSMNN", true), ("fixed", false)] {
        let r = run_tracking(
            &pts,
            &scaled_sfsmnn(&args, AGGRESSIVE, tuning),
            &nominal,
            &cfg,
        )
        .with_context(|| format!("aggressive {name}"))?;
        row(name, &r);
        if tuning {
            print_singletons(&r.final_singletons);
        }
    }
    if args.seeds > 0 {
        println!(
            "\n== randomised parameters: spread {} on every physical parameter, seeds 0..{}, all three paths",
            args.spread, args.seeds
        );
        println!("   stable = arrived and max cross-track after settling < 1 m");
        println!(
            "{:<8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10}",
            "ctrl", "stable", "mean_rms", "worst_rms", "worst_max", "sphi_fl/s", "TV_Nm/s"
        );
        for kind in ControllerKind::ALL {
            let loop_cfg = loop_config(kind, &args);
            let (mut stable, mut total) = (0, 0);
            let (mut sum_rms, mut worst_rms, mut worst_max, mut flips, mut tv) =
                (0.0, 0.0f64, 0.0f64, 0.0, 0.0);
            for seed in 0..args.seeds {
                let params = nominal.randomized(args.spread, &mut ChaCha8Rng::seed_from_u64(seed));
                for path in PaperPath::ALL {
                    let pts = path.points(0.02);
                    let r = run_tracking(&pts, &loop_cfg, &params, &cfg)
                        .with_context(|| format!("{} seed {seed}", kind.name()))?;
                    let m = r.metrics;
                    total += 1;
                    if m.arrived && m.max_cross_track < 1.0 {
                        stable += 1;
                    }
                    sum_rms += m.rms_cross_track;
                    worst_rms = worst_rms.max(m.rms_cross_track);
                    worst_max = worst_max.max(m.max_cross_track);
                    flips += m.s_phi_flips_per_s;
                    tv += m.torque_tv_per_s;
                }
            }
            let n = total as f64;
            println!(
                "{:<8} {:>4}/{:<3} {:>10.3} {:>10.3} {:>10.3} {:>10.2} {:>10.3}",
                kind.name(),
                stable,
                total,
                sum_rms / n,
                worst_rms,
                worst_max,
                flips / n,
                tv / n
            );
        }
    }
    if !args.no_plots {
        println!(
            "\nplots in {}: <path>_trajectory.png (path black), <path>_cross_track.png (m vs s), \
             <path>_torque_right.png (u_r, t = 20..25 s); SFSMNN blue, SMC red, PID green",
            args.out.display()
        );
    }
    Ok(())
}
