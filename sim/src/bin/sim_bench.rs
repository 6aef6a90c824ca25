//! `sim_bench`: the whole simulation in-process, as a multiple of real time, on one core and
//! on all cores (`Sim::set_threads`: the robots' laser fans in parallel). 8 robots (by
//! default) with full lasers (1080 beams at 10 Hz), odometry, landmark bearings at 10 Hz and
//! relative sensing on the first robot, driving arcs in the office world with a 10 ms physics
//! step. Prints simulated seconds per wall second (targets on a 2-core AVX2 machine: >= 100x
//! on one core, >= 180x on two), the same figure without lasers in the same run (the baseline
//! that shows what the lasers cost), the ray-casting kernel, and checks that every thread
//! count gives the same run (checksums of every range's bits).

use std::time::Instant;

use multibot_sim::drive::Twist2;
use multibot_sim::sensors::RelativeSensor;
use multibot_sim::sim::{RobotConfig, Sim};
use multibot_sim::World;

fn run(world: &World, robots: usize, seconds: f64, lasers: bool, threads: usize) -> (f64, u64) {
    let cfgs: Vec<RobotConfig> = world
        .spawn_poses
        .iter()
        .take(robots)
        .enumerate()
        .map(|(i, p)| {
            let mut r = RobotConfig::new(&format!("robot{}", i + 1), *p);
            if !lasers {
                r.laser = None;
            }
            if i == 0 {
                r.relative = Some(RelativeSensor::default());
            }
            r
        })
        .collect();
    let n = cfgs.len();
    let mut sim = Sim::new(world.clone(), cfgs, 42).expect("spawn poses are free");
    sim.set_threads(threads);
    for i in 0..n {
        sim.set_command(
            i,
            Twist2 {
                v: 0.3,
                w: 0.15 + 0.05 * i as f64,
            },
        )
        .expect("finite");
    }
    let steps = (seconds / 0.01).round() as u64;
    let mut scans = Vec::new();
    let mut checksum = 0u64;
    let t0 = Instant::now();
    for k in 1..=steps {
        checksum += sim.step(0.01).len() as u64;
        if k % 10 == 0 {
            sim.scan_all(&mut scans);
            for (i, scan) in scans.iter().enumerate() {
                checksum = scan.iter().fold(checksum, |c, r| {
                    c.wrapping_mul(31).wrapping_add(r.to_bits() as u64)
                });
                checksum += sim.bearings(i).0.len() as u64;
            }
            checksum += sim.relative(0).len() as u64;
        }
    }
    (seconds / t0.elapsed().as_secs_f64(), checksum)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let robots: usize = args
        .iter()
        .position(|a| a == "--robots")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(8);
    let seconds: f64 = args
        .iter()
        .position(|a| a == "--seconds")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(60.0);
    let world = World::embedded("office").expect("embedded");
    let robots = robots.min(world.spawn_poses.len());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (one, c1) = run(&world, robots, seconds, true, 1);
    let (all, c2) = run(&world, robots, seconds, true, cores);
    let (bare, _) = run(&world, robots, seconds, false, 1);
    println!("whole simulation, office world, {robots} robots, {seconds} s simulated:");
    println!(
        "  ray-casting kernel: {} (this CPU runs: {})",
        multibot_sim::grid::Kernel::best(),
        multibot_sim::grid::Kernel::available()
            .iter()
            .map(|k| k.name())
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "  with lasers (1080 beams, 10 Hz), 1 core : {one:8.1} x real time   (target >= 100x)"
    );
    println!(
        "  with lasers, {cores} threads             : {all:8.1} x real time   (target >= 180x on 2 cores; {:.2}x the 1-core run)",
        all / one
    );
    println!("  without lasers (baseline), 1 core      : {bare:8.1} x real time");
    println!(
        "  lasers cost {:.1} % of the 1-core run",
        100.0 * (1.0 - one / bare)
    );
    println!(
        "  same run on 1 and {cores} threads: {} [checksums {c1:016x} {c2:016x}]",
        if c1 == c2 { "yes" } else { "NO" }
    );
    if c1 != c2 {
        std::process::exit(1);
    }
}
