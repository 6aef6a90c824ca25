//! `world_tool`: the simulator's worlds for scripts (benches, tests).
//!
//! * `world_tool export WORLD BASE`: writes the embedded world `WORLD` (or a map_server
//!   `WORLD.yaml`) as `BASE.pgm` + `BASE.yaml` (map_server format);
//! * `world_tool spawns WORLD`: prints the world's spawn poses as JSON;
//! * `world_tool starts WORLD N SEED [CLEARANCE [SPREAD]]`: prints `N` random start poses
//!   as JSON (`[[x, y, yaw], ...]`), free with `CLEARANCE` m (default 0.35) around them,
//!   pairwise at least 0.8 m apart and, with `SPREAD`, within `SPREAD` m of the first (a
//!   team set down together), all in the largest free region (so that every robot can
//!   reach every other's space), drawn from a ChaCha8 generator seeded with `SEED`.

use std::path::Path;
use std::process::ExitCode;

use multibot_sim::World;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn load(name: &str) -> Result<World, String> {
    if name.ends_with(".yaml") {
        World::load_map_server(Path::new(name)).map_err(|e| e.to_string())
    } else {
        World::embedded(name).map_err(|e| e.to_string())
    }
}

fn starts(
    w: &World,
    n: usize,
    seed: u64,
    clearance: f64,
    spread: f64,
) -> Result<Vec<(f64, f64, f64)>, String> {
    let region = w.largest_free_region(clearance);
    let g = &w.grid;
    let (nx, r, (ox, oy)) = (g.width(), g.resolution(), g.origin());
    let cells: Vec<usize> = (0..region.len()).filter(|&k| region[k]).collect();
    if cells.is_empty() {
        return Err(format!(
            "world '{}' has no cell with {clearance} m clearance",
            w.name
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out: Vec<(f64, f64, f64)> = vec![];
    for _ in 0..100_000 {
        if out.len() == n {
            break;
        }
        let k = cells[rng.random_range(0..cells.len())];
        let (x, y) = (
            ox + ((k % nx) as f64 + 0.5) * r,
            oy + ((k / nx) as f64 + 0.5) * r,
        );
        let near_first = out
            .first()
            .is_none_or(|p| (p.0 - x).hypot(p.1 - y) <= spread);
        if near_first && out.iter().all(|p| (p.0 - x).hypot(p.1 - y) >= 0.8) {
            let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            out.push((x, y, yaw));
        }
    }
    if out.len() < n {
        return Err(format!(
            "could not place {n} robots 0.8 m apart in '{}'",
            w.name
        ));
    }
    Ok(out)
}

fn json(poses: &[(f64, f64, f64)]) -> String {
    let items: Vec<String> = poses
        .iter()
        .map(|(x, y, t)| format!("[{x:.3}, {y:.3}, {t:.3}]"))
        .collect();
    format!("[{}]", items.join(", "))
}

fn run(args: &[String]) -> Result<(), String> {
    match args {
        [cmd, world, base] if cmd == "export" => {
            let w = load(world)?;
            let p = w.save_map_server(Path::new(base)).map_err(|e| e.to_string())?;
            println!("{}", p.display());
            Ok(())
        }
        [cmd, world] if cmd == "spawns" => {
            let w = load(world)?;
            println!("{}", json(&w.spawn_poses));
            Ok(())
        }
        [cmd, world, n, seed, rest @ ..] if cmd == "starts" && rest.len() <= 2 => {
            let w = load(world)?;
            let n: usize = n.parse().map_err(|_| format!("N: not a count: {n}"))?;
            let seed: u64 = seed.parse().map_err(|_| format!("SEED: not a number: {seed}"))?;
            let clearance: f64 = match rest.first() {
                Some(c) => c.parse().map_err(|_| format!("CLEARANCE: not a number: {c}"))?,
                None => 0.35,
            };
            let spread: f64 = match rest.get(1) {
                Some(c) => c.parse().map_err(|_| format!("SPREAD: not a number: {c}"))?,
                None => f64::INFINITY,
            };
            println!("{}", json(&starts(&w, n, seed, clearance, spread)?));
            Ok(())
        }
        _ => Err("usage: world_tool export WORLD BASE | spawns WORLD | starts WORLD N SEED [CLEARANCE [SPREAD]]".into()),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("world_tool: {e}");
            ExitCode::from(2)
        }
    }
}
