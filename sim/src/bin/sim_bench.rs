//! `sim_bench`: the whole simulation in-process on one core, as a multiple of real time.
//! 8 robots (by default) with full lasers (1080 beams at 10 Hz), odometry, landmark bearings
//! at 10 Hz and relative sensing on the first robot, driving arcs in the office world with a
//! 10 ms physics step. Prints simulated seconds per wall second (target: >= 100x), and the
//! same figure without lasers in the same run (the baseline that shows what the lasers cost).

use std::time::Instant;

use multibot_sim::drive::Twist2;
use multibot_sim::sensors::RelativeSensor;
use multibot_sim::sim::{RobotConfig, Sim};
use multibot_sim::World;

fn run(world: &World, robots: usize, seconds: f64, lasers: bool) -> (f64, u64) {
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
    let mut scan = Vec::with_capacity(1080);
    let mut checksum = 0u64;
    let t0 = Instant::now();
    for k in 1..=steps {
        checksum += sim.step(0.01).len() as u64;
        if k % 10 == 0 {
            for i in 0..n {
                sim.scan(i, &mut scan);
                checksum += scan.iter().filter(|r| r.is_finite()).count() as u64;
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
    let (full, c1) = run(&world, robots, seconds, true);
    let (bare, c2) = run(&world, robots, seconds, false);
    println!("whole simulation, office world, {robots} robots, {seconds} s simulated, one core:");
    println!("  with lasers (1080 beams, 10 Hz): {full:8.1} x real time   (target >= 100x)");
    println!("  without lasers (baseline)      : {bare:8.1} x real time");
    println!(
        "  lasers cost {:.1} % of the run   [checksums {c1} {c2}]",
        100.0 * (1.0 - full / bare)
    );
}
