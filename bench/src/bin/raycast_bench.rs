//! Benchmarks the reference DDA caster against `RayCaster` on synthetic 5 cm worlds: random
//! single rays by direction vector (the figure) and by angle, and 1080-beam fans.
//!
//! `cargo run -p multibot-bench --release --bin raycast_bench -- [--rays N] [--range M]`

use clap::Parser;
use multibot_grid::raycast::{bench, maps};
use multibot_grid::{RayCaster, RayCasterConfig};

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
    /// Direction slices per octant of the fast caster (default: the library default).
    #[arg(long)]
    sectors_per_octant: Option<usize>,
    /// Smallest jump (cells) of the fast caster (default: the library default).
    #[arg(long)]
    jump_min: Option<u8>,
    /// Fans per map (1080 beams over 270 degrees each).
    #[arg(long, default_value_t = 1000)]
    fans: usize,
}

fn main() {
    let a = Args::parse();
    let mut config = RayCasterConfig::default();
    if let Some(n) = a.sectors_per_octant {
        config.sectors_per_octant = n;
    }
    if let Some(j) = a.jump_min {
        config.jump_min = j;
    }
    if let Err(e) = config.validate() {
        eprintln!("raycast_bench: {e}");
        std::process::exit(2);
    }
    let worlds = [
        ("office", maps::office(a.size, a.resolution, 1)),
        ("cave", maps::cave(a.size, a.resolution, 2)),
        ("arena", maps::arena(a.size, a.resolution, 3)),
    ];
    println!(
        "{} rays/map, max range {} m, {} m cells, {} x {} m maps, single thread, {:?}",
        a.rays, a.range, a.resolution, a.size, a.size, config
    );
    println!("dir = rays given by unit direction vector (same vectors for every caster);");
    println!(
        "batch = RayCaster::cast_batch on all of them at once (AVX-512 kernel: {})",
        multibot_grid::vector_available()
    );
    println!(
        "ang = rays given by heading: libm sin_cos inside each per-ray caster; batch_ang = \
         RayCaster::cast_headings (directions made in the kernel, eight a vector)"
    );
    println!(
        "{:<7} {:>6} {:>7} {:>10} {:>10} {:>6} {:>11} {:>6} {:>10} {:>10} {:>6} {:>11} {:>6} {:>5} {:>5} {:>6} {:>7}",
        "map",
        "block",
        "mean_m",
        "dda_dir/s",
        "fast_dir/s",
        "ratio",
        "batch_dir/s",
        "ratio",
        "dda_ang/s",
        "fast_ang/s",
        "ratio",
        "batch_ang/s",
        "ratio",
        "mism",
        "inex",
        "build",
        "mem_KiB"
    );
    let mut bad = 0;
    let mut fans = Vec::new();
    for (name, g) in &worlds {
        let q = bench::random_free_queries(g, a.rays, a.seed);
        let f = bench::bench_grid_with(g, &q, a.range, &config);
        bad += f.mismatches + f.inexact;
        println!(
            "{:<7} {:>6.3} {:>7.3} {:>10.3e} {:>10.3e} {:>6.2} {:>11.3e} {:>6.2} {:>10.3e} {:>10.3e} {:>6.2} {:>11.3e} {:>6.2} {:>5} {:>5} {:>6.2} {:>7}",
            name,
            g.blocked_share(),
            f.mean_range,
            f.dda_dir_rays_per_s,
            f.fast_dir_rays_per_s,
            f.dir_ratio,
            f.batch_rays_per_s,
            f.batch_ratio,
            f.dda_rays_per_s,
            f.fast_rays_per_s,
            f.ratio,
            f.batch_ang_rays_per_s,
            f.batch_ang_ratio,
            f.mismatches,
            f.inexact,
            f.build_s,
            f.memory_bytes / 1024
        );
        let caster = RayCaster::with_config(g, a.range, &config).expect("validated");
        let fq = bench::random_free_queries(g, a.fans, a.seed + 1);
        let inc = 1.5 * std::f64::consts::PI / 1080.0;
        fans.push((*name, bench::bench_fans(g, &caster, &fq, 1080, inc)));
    }
    println!("fans: 1080 beams over 270 deg; reference = same beam vectors through the DDA");
    println!(
        "{:<7} {:>10} {:>12} {:>12} {:>6} {:>9}",
        "map", "beams", "dda_beam/s", "fast_beam/s", "ratio", "mismatch"
    );
    for (name, f) in &fans {
        bad += f.mismatches;
        println!(
            "{:<7} {:>10} {:>12.3e} {:>12.3e} {:>6.2} {:>9}",
            name, f.beams, f.dda_beams_per_s, f.fast_beams_per_s, f.ratio, f.mismatches
        );
    }
    if bad > 0 {
        eprintln!("{bad} mismatches against the reference");
        std::process::exit(1);
    }
}
