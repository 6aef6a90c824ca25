//! Benchmarks the reference DDA caster against `RayCaster` on synthetic 5 cm worlds.
//!
//! `cargo run -p multibot-grid --release --bin raycast_bench -- [--rays N] [--range M]`

use clap::Parser;
use multibot_grid::raycast::{bench, maps};

#[derive(Parser)]
#[command(about = "Ray casting benchmark: reference DDA vs RayCaster, single-threaded")]
struct Args {
    /// Rays per map.
    #[arg(long, default_value_t = 2_000_000)]
    rays: usize,
    /// Maximum range (m).
    #[arg(long, default_value_t = 10.0)]
    range: f64,
    /// Cell size (m).
    #[arg(long, default_value_t = 0.05)]
    resolution: f64,
    /// Map side (m).
    #[arg(long, default_value_t = 20.0)]
    size: f64,
    /// Query seed.
    #[arg(long, default_value_t = 7)]
    seed: u64,
}

fn main() {
    let a = Args::parse();
    let worlds = [
        ("office", maps::office(a.size, a.resolution, 1)),
        ("cave", maps::cave(a.size, a.resolution, 2)),
        ("arena", maps::arena(a.size, a.resolution, 3)),
    ];
    println!(
        "{} rays/map, max range {} m, {} m cells, {} x {} m maps, single thread",
        a.rays, a.range, a.resolution, a.size, a.size
    );
    println!(
        "{:<8} {:>8} {:>10} {:>12} {:>12} {:>7} {:>10} {:>8} {:>8} {:>9}",
        "map",
        "blocked",
        "mean_m",
        "dda_ray/s",
        "fast_ray/s",
        "ratio",
        "mismatch",
        "inexact",
        "build_s",
        "mem_KiB"
    );
    let mut bad = 0;
    for (name, g) in &worlds {
        let q = bench::random_free_queries(g, a.rays, a.seed);
        let f = bench::bench_grid(g, &q, a.range);
        bad += f.mismatches;
        println!(
            "{:<8} {:>8.3} {:>10.3} {:>12.3e} {:>12.3e} {:>7.2} {:>10} {:>8} {:>8.3} {:>9}",
            name,
            g.blocked_share(),
            f.mean_range,
            f.dda_rays_per_s,
            f.fast_rays_per_s,
            f.ratio,
            f.mismatches,
            f.inexact,
            f.build_s,
            f.memory_bytes / 1024
        );
    }
    if bad > 0 {
        eprintln!("{bad} mismatches against the reference");
        std::process::exit(1);
    }
}
