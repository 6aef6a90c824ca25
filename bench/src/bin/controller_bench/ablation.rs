//! `controller_bench --ablations`: does the paper's NN tuning act? SFSMNN with tuning on and
//! off (fixed singletons), with nominal and four-times-too-large initial singletons, with our
//! integral velocity surface and the paper's literal rate surface, beside PID, on the same
//! randomised plants (every physical parameter drawn within `--spread` of nominal: the plant
//! mismatch the controller was not designed for) and the paper's three paths. Mean ± 95 %
//! interval over the runs, and tuning on minus off paired per run.

use std::path::Path;

use anyhow::{Context, Result};
use multibot_control::tracking::{run_tracking, PaperPath, TrackingConfig, TrackingMetrics};
use multibot_control::{ControllerConfig, ControllerKind, VelocitySurface, WheelLoopConfig};
use multibot_core::stats::MeanCi;
use multibot_sim::dynamics::WheelParams;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// One configuration.
struct Variant {
    label: String,
    config: WheelLoopConfig,
}

/// SFSMNN with the singletons scaled by `factor`, tuning on or off, on `surface`.
fn sfsmnn(factor: f64, tuning: bool, surface: VelocitySurface) -> WheelLoopConfig {
    let mut cfg = WheelLoopConfig::for_kind(ControllerKind::Sfsmnn);
    cfg.velocity_surface = surface;
    for c in [&mut cfg.velocity, &mut cfg.azimuth] {
        if let ControllerConfig::Sfsmnn(s) = c {
            s.small *= factor;
            s.big *= factor;
            s.tuning = tuning;
        }
    }
    cfg
}

fn variants(aggressive: f64) -> Vec<Variant> {
    let mut out = vec![];
    for (surface, sname) in [
        (VelocitySurface::Integral, "integral"),
        (VelocitySurface::Rate, "rate (paper)"),
    ] {
        for (factor, fname) in [(1.0, "nominal"), (aggressive, "x4")] {
            for (tuning, tname) in [(true, "tuning on"), (false, "tuning off")] {
                out.push(Variant {
                    label: format!("SFSMNN {sname}, {fname}, {tname}"),
                    config: sfsmnn(factor, tuning, surface),
                });
            }
        }
    }
    out.push(Variant {
        label: "PID".into(),
        config: WheelLoopConfig::for_kind(ControllerKind::Pid),
    });
    out
}

/// One variant's figures over the runs.
#[derive(Debug, Serialize)]
pub struct VariantResult {
    label: String,
    runs: usize,
    /// Runs that arrived with a max cross-track after settling below 1 m.
    stable: usize,
    rms_cross_track_m: MeanCi,
    max_cross_track_m: MeanCi,
    torque_tv_per_s: MeanCi,
    s_phi_flips_per_s: MeanCi,
    /// Tuning on minus off, paired per run (on the "tuning on" rows).
    on_minus_off_rms_cross_track_m: Option<MeanCi>,
    on_minus_off_torque_tv_per_s: Option<MeanCi>,
}

/// The report.
#[derive(Debug, Serialize)]
pub struct Report {
    seeds: u64,
    spread: f64,
    paths: Vec<&'static str>,
    variants: Vec<VariantResult>,
    wall_s: f64,
}

fn ci(v: &[f64]) -> MeanCi {
    MeanCi::of(v).unwrap_or(MeanCi {
        mean: f64::NAN,
        ci95: f64::NAN,
        n: v.len(),
    })
}

/// Runs the ablation and writes `controller_ablation.md` and `.json` into `out`.
pub fn run(
    cfg: &TrackingConfig,
    seeds: u64,
    spread: f64,
    aggressive: f64,
    out: &Path,
) -> Result<()> {
    let t0 = std::time::Instant::now();
    let nominal = WheelParams::default();
    let plants: Vec<WheelParams> = (0..seeds)
        .map(|s| nominal.randomized(spread, &mut ChaCha8Rng::seed_from_u64(s)))
        .collect();
    let paths: Vec<(PaperPath, Vec<(f64, f64)>)> = PaperPath::ALL
        .iter()
        .map(|&p| (p, p.points(0.02)))
        .collect();
    let vs = variants(aggressive);
    let mut metrics: Vec<Vec<TrackingMetrics>> = vec![];
    for (k, v) in vs.iter().enumerate() {
        let mut m = vec![];
        for (s, plant) in plants.iter().enumerate() {
            for (path, pts) in &paths {
                let r = run_tracking(pts, &v.config, plant, cfg)
                    .with_context(|| format!("{} seed {s} {}", v.label, path.name()))?;
                m.push(r.metrics);
            }
        }
        eprintln!(
            "[{}/{}] {}: {} runs, {:.0} s",
            k + 1,
            vs.len(),
            v.label,
            m.len(),
            t0.elapsed().as_secs_f64()
        );
        metrics.push(m);
    }
    let col = |m: &[TrackingMetrics], f: fn(&TrackingMetrics) -> f64| -> Vec<f64> {
        m.iter().map(f).collect()
    };
    let mut results = vec![];
    for (k, (v, m)) in vs.iter().zip(&metrics).enumerate() {
        // "tuning on" rows are followed by their "tuning off" twin.
        let twin = (v.label.ends_with("tuning on")).then(|| &metrics[k + 1]);
        let paired = |f: fn(&TrackingMetrics) -> f64| {
            twin.and_then(|t| MeanCi::paired(&col(m, f), &col(t, f)))
        };
        results.push(VariantResult {
            label: v.label.clone(),
            runs: m.len(),
            stable: m
                .iter()
                .filter(|x| x.arrived && x.max_cross_track < 1.0)
                .count(),
            rms_cross_track_m: ci(&col(m, |x| x.rms_cross_track)),
            max_cross_track_m: ci(&col(m, |x| x.max_cross_track)),
            torque_tv_per_s: ci(&col(m, |x| x.torque_tv_per_s)),
            s_phi_flips_per_s: ci(&col(m, |x| x.s_phi_flips_per_s)),
            on_minus_off_rms_cross_track_m: paired(|x| x.rms_cross_track),
            on_minus_off_torque_tv_per_s: paired(|x| x.torque_tv_per_s),
        });
    }
    let report = Report {
        seeds,
        spread,
        paths: PaperPath::ALL.iter().map(|p| p.name()).collect(),
        variants: results,
        wall_s: t0.elapsed().as_secs_f64(),
    };
    let lines = table(&report);
    for l in &lines {
        println!("{l}");
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let md = out.join("controller_ablation.md");
    std::fs::write(&md, format!("# SFSMNN ablations\n\n{}\n", lines.join("\n")))
        .with_context(|| format!("writing {}", md.display()))?;
    let json = out.join("controller_ablation.json");
    let body = serde_json::to_string_pretty(&report).context("encoding the report")?;
    std::fs::write(&json, body + "\n").with_context(|| format!("writing {}", json.display()))?;
    println!("wrote {}\nwrote {}", md.display(), json.display());
    Ok(())
}

fn table(r: &Report) -> Vec<String> {
    let t = |m: &MeanCi, d: usize| m.text(1.0, d);
    let o = |m: &Option<MeanCi>, d: usize| m.as_ref().map_or("-".into(), |m| m.text(1.0, d));
    let mut out = vec![
        format!(
            "Randomised plants (seeds 0..{}, every physical parameter within ±{:.0} % of nominal) x the paper's paths ({}); mean ± 95 % interval over {} runs; \"on - off\": tuning on minus off, paired per run.",
            r.seeds,
            100.0 * r.spread,
            r.paths.join(", "),
            r.variants.first().map_or(0, |v| v.runs)
        ),
        String::new(),
        "| variant | stable | rms cross-track (m) | max cross-track (m) | torque TV (N m/s) | s_phi flips/s | on - off: rms cross-track | on - off: torque TV |".into(),
        "|---|---:|---:|---:|---:|---:|---:|---:|".into(),
    ];
    for v in &r.variants {
        out.push(format!(
            "| {} | {}/{} | {} | {} | {} | {} | {} | {} |",
            v.label,
            v.stable,
            v.runs,
            t(&v.rms_cross_track_m, 4),
            t(&v.max_cross_track_m, 3),
            t(&v.torque_tv_per_s, 3),
            t(&v.s_phi_flips_per_s, 2),
            o(&v.on_minus_off_rms_cross_track_m, 4),
            o(&v.on_minus_off_torque_tv_per_s, 3),
        ));
    }
    out.push(format!("\nwall time {:.0} s", r.wall_s));
    out
}
