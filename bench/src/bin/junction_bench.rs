//! The junction of the navigation tests from a grid of start positions (`bench.sh
//! junction`): three robots, one per arm, meeting at a plus of 1.2 m corridors
//! (`multibot_control::nav::harness::junction`), in process with the controller node's
//! navigator. Prints each start that did not get all three through without contact in
//! 120 s, and the totals (how many, and the times of those that did).
//!
//! `cargo run -p multibot-bench --release --bin junction_bench [-- --seed N]`

use multibot_control::nav::harness::junction;
use multibot_control::nav::NavigatorConfig;

fn main() {
    let mut seed = 2u64;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--seed" => match args.next().and_then(|s| s.parse().ok()) {
                Some(s) => seed = s,
                None => {
                    eprintln!("junction_bench: --seed needs an integer");
                    std::process::exit(2);
                }
            },
            "-h" | "--help" => {
                println!(
                    "junction_bench [--seed N]: the navigation junction from 100 start positions"
                );
                return;
            }
            other => {
                eprintln!("junction_bench: unknown argument {other:?} (try --help)");
                std::process::exit(2);
            }
        }
    }
    let cfg = NavigatorConfig::default();
    // robot1's start along the west arm, robot2's along the east arm, robot3's along the
    // south arm: from the arms' ends to inside the centre square ([4.4, 5.6]).
    let (west, east, south) = (
        [1.0, 3.0, 3.6, 4.1, 4.6],
        [9.0, 7.0, 6.4, 5.9, 5.5],
        [1.0, 3.0, 3.6, 3.9],
    );
    let t0 = std::time::Instant::now();
    let (mut through, mut times, mut failed) = (0usize, Vec::new(), Vec::new());
    for a in west {
        for b in east {
            for c in south {
                let o = match junction(a, b, c, &cfg, seed) {
                    Ok(o) => o,
                    Err(e) => {
                        eprintln!("junction_bench: ({a}, {b}, {c}): {e}");
                        std::process::exit(1);
                    }
                };
                let arrived: Vec<Option<f64>> = o.robots.iter().map(|r| r.arrived_at).collect();
                if o.contacts() == 0 && arrived.iter().all(|t| t.is_some()) {
                    through += 1;
                    times.push(arrived.iter().flatten().fold(0.0f64, |m, &t| m.max(t)));
                } else {
                    let shown: Vec<String> = arrived
                        .iter()
                        .map(|t| t.map_or("-".into(), |t| format!("{t:.1}")))
                        .collect();
                    failed.push(format!(
                        "  starts west {a}, east {b}, south {c}: arrived at [{}] s, contacts {}",
                        shown.join(", "),
                        o.contacts()
                    ));
                }
            }
        }
    }
    times.sort_by(f64::total_cmp);
    let n = through + failed.len();
    println!(
        "junction bench: {n} start positions, seed {seed}, {:.1} s wall",
        t0.elapsed().as_secs_f64()
    );
    for f in &failed {
        println!("{f}");
    }
    let pct = |q: f64| {
        times
            .get(((times.len() as f64 - 1.0) * q).round() as usize)
            .copied()
    };
    println!(
        "all three through without contact: {through} of {n}; time for the last of them: \
         median {} s, max {} s",
        pct(0.5).map_or("-".into(), |t| format!("{t:.1}")),
        pct(1.0).map_or("-".into(), |t| format!("{t:.1}"))
    );
}
