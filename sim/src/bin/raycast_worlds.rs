//! `raycast_worlds`: ray-casting throughput on the embedded worlds and on any map_server map
//! (`--map FILE.yaml`), the fast caster beside the plain DDA caster in the same run, single
//! thread, random (x, y, theta) queries in free cells, 10 m range; exactness against DDA.
//! Rays are given by unit direction vector (drawn once, the same vectors for every caster)
//! and cast one per call (`fast`) and all in one batch (`batch`, on the best kernel the CPU
//! runs: the figure); labelled `ang`, by heading (libm `sin_cos` inside each
//! per-ray caster; `batch ang` adds all headings with `RayBatch::extend_headings`, whose
//! directions come eight a vector from `trig::directions`, then casts the batch; it is
//! checked against the DDA on the same directions). A second table gives the batch on every
//! kernel this CPU runs (AVX-512, AVX2, portable lanes, per ray) beside the DDA of the same
//! run, and on all cores; a third the tables' memory.

use multibot_sim::grid::raycast::bench::{bench_grid, random_free_queries};
use multibot_sim::World;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let rays: usize = arg("--rays")
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let range: f64 = arg("--range").and_then(|s| s.parse().ok()).unwrap_or(10.0);
    let mut worlds = Vec::new();
    if let Some(path) = arg("--map") {
        match World::load_map_server(std::path::Path::new(&path)) {
            Ok(w) => worlds.push(w),
            Err(e) => {
                eprintln!("raycast_worlds: --map {path}: {e}");
                std::process::exit(2);
            }
        }
    } else {
        for n in World::embedded_names() {
            worlds.push(World::embedded(n).expect("embedded worlds build"));
        }
    }
    println!(
        "{:>8} {:>9} {:>11} {:>11} {:>11} {:>6} {:>11} {:>6} {:>11} {:>11} {:>6} {:>11} {:>6} {:>9}",
        "world",
        "cells",
        "mean range",
        "DDA dir/s",
        "fast dir/s",
        "ratio",
        "batch dir/s",
        "ratio",
        "DDA ang/s",
        "fast ang/s",
        "ratio",
        "batch ang/s",
        "ratio",
        "mismatch"
    );
    let mut headings = Vec::new();
    let mut per_world = Vec::new();
    for w in &worlds {
        let q = random_free_queries(&w.grid, rays, 7);
        let f = bench_grid(&w.grid, &q, range);
        headings.push((f.libm_sin_cos_ns, f.directions_ns));
        println!(
            "{:>8} {:>9} {:>9.2} m {:>11.3e} {:>11.3e} {:>6.2} {:>11.3e} {:>6.2} {:>11.3e} {:>11.3e} {:>6.2} {:>11.3e} {:>6.2} {:>9}",
            w.name,
            w.grid.width() * w.grid.height(),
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
            f.mismatches + f.inexact
        );
        per_world.push((w.name.clone(), f));
    }
    println!(
        "batch = RayCaster::cast_batch on all queries at once (kernel: {}); fast = one ray a call",
        multibot_sim::grid::Kernel::best()
    );
    println!();
    println!(
        "batch by kernel (one core unless said; ratio = rays/s over the DDA's in the same run):"
    );
    println!(
        "{:>8} {:>12} {:>12} {:>7} {:>9}",
        "world", "kernel", "rays/s", "x DDA", "mismatch"
    );
    for (name, f) in &per_world {
        for k in f.kernels.iter().rev() {
            println!(
                "{:>8} {:>12} {:>12.3e} {:>7.2} {:>9}",
                name,
                k.kernel.name(),
                k.rays_per_s,
                k.ratio,
                k.mismatches
            );
        }
        println!(
            "{:>8} {:>12} {:>12.3e} {:>7.2} {:>9}",
            name,
            format!("{} x{}", f.kernel.name(), f.threads),
            f.all_cores_rays_per_s,
            f.all_cores_ratio,
            "-"
        );
    }
    println!();
    println!(
        "{:>8} {:>14} {:>16} {:>10}",
        "world", "per-ray MB", "kernel table MB", "build s"
    );
    for (name, f) in &per_world {
        println!(
            "{:>8} {:>14.2} {:>16.2} {:>10.3}",
            name,
            f.per_ray_table_bytes as f64 / 1e6,
            f.kernel_table_bytes as f64 / 1e6,
            f.build_s
        );
    }
    if let Some(&(libm, ours)) = headings
        .iter()
        .min_by(|a, b| (a.0 + a.1).total_cmp(&(b.0 + b.1)))
    {
        println!(
            "directions from headings: libm sin_cos {libm:.1} ns, trig::directions {ours:.2} ns \
             a heading (best world)"
        );
    }
    println!(
        "targets: batch >= 10x DDA and >= 1.5e7 rays/s on one core, 0 mismatches, on every CPU"
    );
}
