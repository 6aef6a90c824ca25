//! The embedded worlds: sizes, walls, connectivity, spawn poses, landmarks, determinism.

use std::collections::HashSet;

use multibot_sim::grid::{Cell, Grid};
use multibot_sim::world::SPAWN_CLEARANCE;
use multibot_sim::World;

fn all() -> Vec<World> {
    World::embedded_names()
        .iter()
        .map(|n| World::embedded(n).unwrap())
        .collect()
}

/// Free cells 4-connected to (x, y) (m), as a mask.
fn flood(g: &Grid, x: f64, y: f64) -> Vec<bool> {
    let (w, h) = (g.width() as i64, g.height() as i64);
    let mut seen = vec![false; (w * h) as usize];
    let start = g.cell_of(x, y);
    assert_eq!(
        g.get(start.0, start.1),
        Some(Cell::Free),
        "flood start ({x}, {y}) not free"
    );
    let mut stack = vec![start];
    seen[(start.1 * w + start.0) as usize] = true;
    while let Some((ix, iy)) = stack.pop() {
        for (nx, ny) in [(ix + 1, iy), (ix - 1, iy), (ix, iy + 1), (ix, iy - 1)] {
            if g.get(nx, ny) == Some(Cell::Free) && !seen[(ny * w + nx) as usize] {
                seen[(ny * w + nx) as usize] = true;
                stack.push((nx, ny));
            }
        }
    }
    seen
}

#[test]
fn names_and_sizes() {
    assert_eq!(World::embedded_names(), &["office", "cave", "lab", "arena"]);
    let expect = [
        ("office", 400, 320, (0.0, 0.0)),
        ("cave", 320, 320, (0.0, 0.0)),
        ("lab", 100, 100, (0.0, 0.0)),
        ("arena", 160, 120, (-4.0, -3.0)),
    ];
    for (name, w, h, origin) in expect {
        let world = World::embedded(name).unwrap();
        assert_eq!(world.name, name);
        let g = &world.grid;
        assert_eq!(
            (g.width(), g.height(), g.resolution(), g.origin()),
            (w, h, 0.05, origin),
            "{name}"
        );
        assert!(
            g.cells().iter().all(|&c| c != Cell::Unknown),
            "{name} has unknown cells"
        );
    }
}

#[test]
fn outer_boundary_is_blocked() {
    for w in all() {
        let g = &w.grid;
        let (wd, ht) = (g.width() as i64, g.height() as i64);
        for ix in 0..wd {
            assert!(
                g.blocks(ix, 0) && g.blocks(ix, ht - 1),
                "{} column {ix}",
                w.name
            );
        }
        for iy in 0..ht {
            assert!(
                g.blocks(0, iy) && g.blocks(wd - 1, iy),
                "{} row {iy}",
                w.name
            );
        }
    }
}

#[test]
fn free_space_is_connected() {
    for w in all() {
        let g = &w.grid;
        let (x, y, _) = w.spawn_poses[0];
        let reached = flood(g, x, y);
        let free: Vec<bool> = g.cells().iter().map(|&c| c == Cell::Free).collect();
        let missed = free
            .iter()
            .zip(&reached)
            .filter(|(f, r)| **f && !**r)
            .count();
        assert_eq!(missed, 0, "{}: {missed} free cells unreachable", w.name);
        let share = free.iter().filter(|f| **f).count() as f64 / free.len() as f64;
        assert!(share > 0.3, "{}: only {share} free", w.name);
    }
}

#[test]
fn spawn_poses_are_clear_and_apart() {
    for w in all() {
        assert!(
            w.spawn_poses.len() >= 5,
            "{}: {} spawn poses",
            w.name,
            w.spawn_poses.len()
        );
        for (i, &(x, y, yaw)) in w.spawn_poses.iter().enumerate() {
            assert!(yaw.is_finite());
            assert!(
                !w.grid.disc_collides(x, y, SPAWN_CLEARANCE),
                "{} spawn {i} at ({x}, {y})",
                w.name
            );
            for &(x2, y2, _) in &w.spawn_poses[..i] {
                assert!(
                    (x - x2).hypot(y - y2) >= 2.0 * SPAWN_CLEARANCE,
                    "{} spawn {i} overlaps",
                    w.name
                );
            }
        }
    }
}

#[test]
fn landmarks_are_in_free_space_near_walls() {
    let expect = [("office", 12), ("cave", 10), ("lab", 8), ("arena", 0)];
    for (name, min) in expect {
        let w = World::embedded(name).unwrap();
        assert!(
            w.landmarks.len() >= min,
            "{name}: {} landmarks",
            w.landmarks.len()
        );
        let ids: HashSet<&str> = w.landmarks.iter().map(|l| l.id.as_str()).collect();
        assert_eq!(ids.len(), w.landmarks.len(), "{name}: duplicate ids");
        for l in &w.landmarks {
            let (ix, iy) = w.grid.cell_of(l.x, l.y);
            assert_eq!(
                w.grid.get(ix, iy),
                Some(Cell::Free),
                "{name} {} at ({}, {})",
                l.id,
                l.x,
                l.y
            );
            assert!(
                !w.grid.disc_collides(l.x, l.y, 0.09),
                "{name} {} inside a wall",
                l.id
            );
            assert!(
                w.grid.disc_collides(l.x, l.y, 0.45),
                "{name} {} not near a wall",
                l.id
            );
        }
    }
}

#[test]
fn lab_is_an_empty_walled_square() {
    let w = World::embedded("lab").unwrap();
    let g = &w.grid;
    for iy in 0..100 {
        for ix in 0..100 {
            let (x, y) = g.center_of(ix, iy);
            let inside = (0.1..4.9).contains(&x) && (0.1..4.9).contains(&y);
            assert_eq!(
                g.get(ix, iy) == Some(Cell::Free),
                inside,
                "cell ({ix}, {iy})"
            );
        }
    }
    assert_eq!(w.landmarks.len(), 8);
    assert_eq!(w.landmark("L1").map(|l| (l.x, l.y)), Some((0.25, 0.25)));
}

#[test]
fn arena_is_an_open_field() {
    let w = World::embedded("arena").unwrap();
    let g = &w.grid;
    let blocked = g.cells().iter().filter(|c| c.blocks()).count();
    assert_eq!(blocked, 160 * 120 - 156 * 116);
    assert!(!g.blocks_at(0.0, 0.0) && !g.blocks_at(3.85, 2.85) && g.blocks_at(3.95, 0.0));
    assert!(w.landmarks.is_empty());
}

/// Lengths of the runs of free cells along row `iy`.
fn free_runs(g: &Grid, iy: i64) -> Vec<usize> {
    let mut runs = vec![];
    let mut n = 0;
    for ix in 0..g.width() as i64 {
        if g.get(ix, iy) == Some(Cell::Free) {
            n += 1;
        } else if n > 0 {
            runs.push(n);
            n = 0;
        }
    }
    runs
}

#[test]
fn office_has_a_corridor_rooms_and_doors() {
    let w = World::embedded("office").unwrap();
    let g = &w.grid;
    // Outer walls 15 cm (3 cells).
    assert!(g.blocks(2, 100) && !g.blocks(3, 100));
    // The corridor walls (y in [7.0, 7.1] and [8.9, 9.0]) have 0.9 m (18-cell) doors.
    assert_eq!(free_runs(g, 140), vec![18; 4]);
    assert_eq!(free_runs(g, 179), vec![18; 3]);
    // The corridor is free along its length, but for the printer at its east end.
    assert_eq!(free_runs(g, 160), vec![394]);
    assert_eq!(free_runs(g, 145), vec![394 - 11]);
    // Eight rooms: separate free regions once the doors are closed.
    let mut closed = g.clone();
    for iy in [140, 141, 178, 179] {
        for ix in 0..400 {
            closed.set(ix, iy, Cell::Occupied);
        }
    }
    for iy in 40..58 {
        closed.set(200, iy, Cell::Occupied); // door between the middle south rooms
    }
    let mut seen = vec![false; 400 * 320];
    let mut rooms = 0;
    for iy in 0..320 {
        for ix in 0..400 {
            if closed.get(ix, iy) == Some(Cell::Free) && !seen[(iy * 400 + ix) as usize] {
                let (x, y) = closed.center_of(ix, iy);
                let r = flood(&closed, x, y);
                let size = r.iter().filter(|b| **b).count();
                seen.iter_mut().zip(&r).for_each(|(s, r)| *s |= *r);
                if size > 400 {
                    rooms += 1;
                }
            }
        }
    }
    // 8 rooms + the corridor; the north-east inner room joins its outer one.
    assert_eq!(rooms, 8, "rooms and corridor");
}

#[test]
fn cave_is_irregular() {
    let w = World::embedded("cave").unwrap();
    let share = w.grid.blocked_share();
    assert!((0.25..0.7).contains(&share), "blocked share {share}");
    // Not a box: many rows cross several walls.
    let busy_rows = (0..320)
        .filter(|&iy| free_runs(&w.grid, iy).len() >= 3)
        .count();
    assert!(busy_rows > 100, "{busy_rows} rows with 3+ free runs");
}

#[test]
fn embedded_worlds_are_deterministic() {
    for name in World::embedded_names() {
        assert_eq!(
            World::embedded(name).unwrap(),
            World::embedded(name).unwrap(),
            "{name}"
        );
    }
}
