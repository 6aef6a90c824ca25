use multibot_grid::raycast::{bench, maps};
use multibot_grid::{RayBatch, RayCaster, RayCasterConfig};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map(|s| s.as_str()).unwrap_or("batch");
    let sub: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let jm: u8 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(2);
    let g = if args.get(4).map(|s| s.as_str()) == Some("cave") {
        maps::cave(16.0, 0.05, 2)
    } else {
        maps::office(20.0, 0.05, 1)
    };
    let cfg = RayCasterConfig {
        sectors_per_octant: sub,
        jump_min: jm,
    };
    let rc = RayCaster::with_config(&g, 10.0, &cfg).unwrap();
    let q = bench::random_free_queries(&g, 1_000_000, 7);
    let mut b = RayBatch::new();
    for x in &q {
        b.push(x.x, x.y, x.dx, x.dy);
    }
    let mut out = vec![0.0; q.len()];
    let (mut tb, mut td) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..7 {
        let t0 = std::time::Instant::now();
        rc.cast_batch(&b, &mut out);
        tb = tb.min(t0.elapsed().as_secs_f64());
        if mode == "dda" {
            let t0 = std::time::Instant::now();
            for (o, x) in out.iter_mut().zip(&q) {
                *o = multibot_grid::cast_dda_dir(&g, x.x, x.y, x.dx, x.dy, 10.0);
            }
            td = td.min(t0.elapsed().as_secs_f64());
        }
    }
    println!(
        "{mode} sub {sub} jm {jm} batch {:.3e} rays/s dda {:.3e} ratio {:.2}",
        1e6 / tb,
        1e6 / td,
        td / tb
    );
}
