//! map_server loading and saving: pixel semantics, flips, origin, errors, round trips.

use std::path::{Path, PathBuf};

use image::{GrayImage, Luma, Rgb, RgbImage, Rgba, RgbaImage};
use multibot_sim::grid::{Cell, Grid, GridError};
use multibot_sim::world::MapMode;
use multibot_sim::{Landmark, World, WorldError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tempfile::TempDir;

use Cell::{Free as F, Occupied as O, Unknown as U};

const HEAD: &str =
    "resolution: 0.05\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A binary PGM (P5) from rows, top row first.
fn pgm(rows: &[&[u8]]) -> Vec<u8> {
    let mut v = format!("P5\n{} {}\n255\n", rows[0].len(), rows.len()).into_bytes();
    for r in rows {
        v.extend_from_slice(r);
    }
    v
}

/// Loads `image` (already written in `dir`) with the YAML `extra` appended to `head`.
fn load(dir: &Path, image: &str, head: &str, extra: &str) -> Result<World, WorldError> {
    let y = write(dir, "map.yaml", &format!("image: {image}\n{head}{extra}"));
    World::load_map_server(&y)
}

/// Row `iy` of the grid (bottom row 0).
fn row(g: &Grid, iy: i64) -> Vec<Cell> {
    (0..g.width() as i64)
        .map(|ix| g.get(ix, iy).unwrap())
        .collect()
}

#[test]
fn trinary_thresholds_on_p5() {
    let d = TempDir::new().unwrap();
    // p = (255 - v) / 255: 89 -> 0.651 (> 0.65), 90 -> 0.647; 191 -> 0.251, 192 -> 0.247.
    std::fs::write(
        d.path().join("m.pgm"),
        pgm(&[&[0, 89, 90, 128, 191, 192, 254, 255]]),
    )
    .unwrap();
    let w = load(d.path(), "m.pgm", HEAD, "negate: 0\n").unwrap();
    assert_eq!((w.grid.width(), w.grid.height()), (8, 1));
    assert_eq!(row(&w.grid, 0), vec![O, O, U, U, U, F, F, F]);
    assert_eq!(w.name, "map");
}

#[test]
fn negate_inverts_probability() {
    let d = TempDir::new().unwrap();
    // p = v / 255: 166 -> 0.651, 165 -> 0.647, 64 -> 0.251, 63 -> 0.247.
    std::fs::write(d.path().join("m.pgm"), pgm(&[&[0, 63, 64, 165, 166, 255]])).unwrap();
    let w = load(d.path(), "m.pgm", HEAD, "negate: 1\n").unwrap();
    assert_eq!(row(&w.grid, 0), vec![F, F, U, U, O, O]);
    let w = load(d.path(), "m.pgm", HEAD, "negate: true\n").unwrap();
    assert_eq!(row(&w.grid, 0), vec![F, F, U, U, O, O]);
}

#[test]
fn ascii_p2_is_flipped_vertically() {
    let d = TempDir::new().unwrap();
    // Top row: occupied, unknown, free; bottom row: free, free, occupied.
    write(
        d.path(),
        "m.pgm",
        "P2\n# comment\n3 2\n255\n0 128 255\n255 255 0\n",
    );
    let w = load(d.path(), "m.pgm", HEAD, "").unwrap();
    assert_eq!(row(&w.grid, 1), vec![O, U, F]);
    assert_eq!(row(&w.grid, 0), vec![F, F, O]);
}

#[test]
fn png_top_left_pixel_is_column_0_top_row() {
    let d = TempDir::new().unwrap();
    let mut img = GrayImage::from_pixel(3, 5, Luma([255]));
    img.put_pixel(0, 0, Luma([0]));
    img.put_pixel(2, 4, Luma([128]));
    img.save(d.path().join("m.png")).unwrap();
    let w = load(d.path(), "m.png", HEAD, "").unwrap();
    let g = &w.grid;
    assert_eq!((g.width(), g.height()), (3, 5));
    assert_eq!(g.get(0, 4), Some(O));
    assert_eq!(g.get(2, 0), Some(U));
    let blocked = g.cells().iter().filter(|c| c.blocks()).count();
    assert_eq!(blocked, 2);
}

#[test]
fn rgb_png_uses_the_mean_of_rgb() {
    let d = TempDir::new().unwrap();
    // Green: mean 85 -> p 0.667 occupied (its luma, 150, would be unknown).
    // Yellow: mean 170 -> p 0.333 unknown (its luma, 226, would be free).
    let img = RgbImage::from_fn(3, 1, |x, _| match x {
        0 => Rgb([0, 255, 0]),
        1 => Rgb([255, 255, 0]),
        _ => Rgb([255, 255, 255]),
    });
    img.save(d.path().join("m.png")).unwrap();
    let w = load(d.path(), "m.png", HEAD, "").unwrap();
    assert_eq!(row(&w.grid, 0), vec![O, U, F]);
}

#[test]
fn scale_mode_makes_transparent_pixels_unknown() {
    let d = TempDir::new().unwrap();
    let img = RgbaImage::from_fn(4, 1, |x, _| match x {
        0 => Rgba([255, 255, 255, 0]),   // transparent white
        1 => Rgba([255, 255, 255, 255]), // opaque white
        2 => Rgba([0, 0, 0, 255]),       // opaque black
        _ => Rgba([128, 128, 128, 255]), // between the thresholds
    });
    img.save(d.path().join("m.png")).unwrap();
    let w = load(d.path(), "m.png", HEAD, "mode: scale\n").unwrap();
    assert_eq!(row(&w.grid, 0), vec![U, F, O, U]);
    // Trinary ignores alpha.
    let w = load(d.path(), "m.png", HEAD, "mode: trinary\n").unwrap();
    assert_eq!(row(&w.grid, 0), vec![F, F, O, U]);
}

#[test]
fn raw_mode_reads_percent_and_ignores_negate() {
    let d = TempDir::new().unwrap();
    std::fs::write(
        d.path().join("m.pgm"),
        pgm(&[&[0, 20, 50, 70, 100, 101, 255]]),
    )
    .unwrap();
    for negate in ["0", "1"] {
        let w = load(
            d.path(),
            "m.pgm",
            HEAD,
            &format!("mode: raw\nnegate: {negate}\n"),
        )
        .unwrap();
        assert_eq!(
            row(&w.grid, 0),
            vec![F, F, U, O, O, U, U],
            "negate {negate}"
        );
    }
    assert_eq!(MapMode::Raw.classify(100.0, 255, false, 0.65, 0.25), O);
}

#[test]
fn origin_and_resolution_place_the_grid() {
    let d = TempDir::new().unwrap();
    std::fs::write(d.path().join("m.pgm"), pgm(&[&[255, 0], &[255, 255]])).unwrap();
    let head = "resolution: 0.1\norigin: [-1.5, 2, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";
    let w = load(d.path(), "m.pgm", head, "").unwrap();
    assert_eq!(w.grid.origin(), (-1.5, 2.0));
    assert_eq!(w.grid.resolution(), 0.1);
    assert_eq!(w.grid.cell_of(-1.45, 2.05), (0, 0));
    // The occupied pixel is top right: cell (1, 1), world [-1.4, -1.3] x [2.1, 2.2].
    assert!(w.grid.blocks_at(-1.35, 2.15));
    assert!(!w.grid.blocks_at(-1.45, 2.15));
    assert!(!w.grid.blocks_at(-1.35, 2.05));
}

#[test]
fn image_paths_relative_to_the_yaml_or_absolute() {
    let d = TempDir::new().unwrap();
    std::fs::create_dir(d.path().join("sub")).unwrap();
    std::fs::write(d.path().join("sub/m.pgm"), pgm(&[&[0, 255]])).unwrap();
    let w = load(d.path(), "sub/m.pgm", HEAD, "").unwrap();
    assert_eq!(row(&w.grid, 0), vec![O, F]);
    let abs = d.path().join("sub/m.pgm");
    let w = load(d.path(), &format!("'{}'", abs.display()), HEAD, "").unwrap();
    assert_eq!(row(&w.grid, 0), vec![O, F]);
}

#[test]
fn landmarks_and_spawn_poses_are_read() {
    let d = TempDir::new().unwrap();
    std::fs::write(d.path().join("m.pgm"), pgm(&[&[255, 255]])).unwrap();
    let extra = "landmarks:\n  - {id: door, x: 1.5, y: -2}\n  - {id: 7, x: 0.25, y: 3.0}\n\
                 spawn_poses:\n  - [1.0, 2.0, 0.5]\n  - [3, 4]\n";
    let w = load(d.path(), "m.pgm", HEAD, extra).unwrap();
    assert_eq!(
        w.landmarks,
        vec![
            Landmark::new("door", 1.5, -2.0),
            Landmark::new("7", 0.25, 3.0)
        ]
    );
    assert_eq!(w.landmark("7").map(|l| l.x), Some(0.25));
    assert_eq!(w.spawn_poses, vec![(1.0, 2.0, 0.5), (3.0, 4.0, 0.0)]);
}

fn bad_value_key(r: Result<World, WorldError>) -> String {
    match r {
        Err(WorldError::BadValue { key, .. }) => key,
        other => panic!("expected BadValue, got {other:?}"),
    }
}

#[test]
fn every_error_variant_is_reported() {
    let d = TempDir::new().unwrap();
    let dp = d.path();
    std::fs::write(dp.join("m.pgm"), pgm(&[&[255, 0]])).unwrap();

    let e = World::load_map_server(&dp.join("absent.yaml")).unwrap_err();
    assert!(
        matches!(&e, WorldError::ReadYaml { source, .. } if source.kind() == std::io::ErrorKind::NotFound)
    );
    assert!(e.to_string().contains("absent.yaml"));

    let y = write(dp, "bad.yaml", "image: [unclosed\n");
    assert!(matches!(
        World::load_map_server(&y),
        Err(WorldError::BadYaml { .. })
    ));
    let y = write(dp, "list.yaml", "- a\n- b\n");
    assert!(matches!(
        World::load_map_server(&y),
        Err(WorldError::BadYaml { .. })
    ));

    let full = format!("image: m.pgm\n{HEAD}");
    for key in [
        "image",
        "resolution",
        "origin",
        "occupied_thresh",
        "free_thresh",
    ] {
        let text: String = full
            .lines()
            .filter(|l| !l.starts_with(key))
            .map(|l| format!("{l}\n"))
            .collect();
        let y = write(dp, "missing.yaml", &text);
        match World::load_map_server(&y) {
            Err(WorldError::MissingKey { key: k, .. }) => assert_eq!(k, key),
            other => panic!("{key}: expected MissingKey, got {other:?}"),
        }
    }

    let with = |replace: &str, by: &str| full.replace(replace, by);
    let cases = [
        (with("resolution: 0.05", "resolution: fine"), "resolution"),
        (with("resolution: 0.05", "resolution: -0.05"), "resolution"),
        (with("resolution: 0.05", "resolution: .nan"), "resolution"),
        (with("[0.0, 0.0, 0.0]", "[0.0, 0.0]"), "origin"),
        (with("[0.0, 0.0, 0.0]", "[zero, 0.0, 0.0]"), "origin[0]"),
        (with("image: m.pgm", "image: 5"), "image"),
        (format!("{full}negate: 2\n"), "negate"),
        (format!("{full}mode: fancy\n"), "mode"),
        (format!("{full}landmarks: 3\n"), "landmarks"),
        (
            format!("{full}landmarks:\n  - {{id: a, x: 1}}\n"),
            "landmarks[0].y",
        ),
        (
            format!("{full}landmarks:\n  - {{id: a, x: 1, y: q}}\n"),
            "landmarks[0].y",
        ),
        (
            format!("{full}landmarks:\n  - {{id: a, x: 1, y: 2}}\n  - {{id: a, x: 0, y: 0}}\n"),
            "landmarks[1].id",
        ),
        (
            format!("{full}spawn_poses:\n  - [1, 2, 3, 4]\n"),
            "spawn_poses[0]",
        ),
    ];
    for (text, key) in cases {
        let y = write(dp, "value.yaml", &text);
        assert_eq!(bad_value_key(World::load_map_server(&y)), key, "{text}");
    }

    let y = write(dp, "rot.yaml", &with("[0.0, 0.0, 0.0]", "[0.0, 0.0, 0.5]"));
    assert!(
        matches!(World::load_map_server(&y), Err(WorldError::RotatedMap { yaw, .. }) if yaw == 0.5)
    );

    let y = write(
        dp,
        "range.yaml",
        &with("occupied_thresh: 0.65", "occupied_thresh: 1.5"),
    );
    assert!(matches!(World::load_map_server(&y),
        Err(WorldError::ThresholdRange { key: "occupied_thresh", value, .. }) if value == 1.5));
    let y = write(
        dp,
        "range.yaml",
        &with("free_thresh: 0.25", "free_thresh: -0.1"),
    );
    assert!(matches!(
        World::load_map_server(&y),
        Err(WorldError::ThresholdRange {
            key: "free_thresh",
            ..
        })
    ));
    for free in ["0.7", "0.65"] {
        let y = write(
            dp,
            "order.yaml",
            &with("free_thresh: 0.25", &format!("free_thresh: {free}")),
        );
        assert!(
            matches!(World::load_map_server(&y), Err(WorldError::ThresholdOrder { occupied, .. }) if occupied == 0.65)
        );
    }

    let y = write(dp, "noimg.yaml", &with("m.pgm", "none.pgm"));
    assert!(matches!(World::load_map_server(&y),
        Err(WorldError::ReadImage { source, .. }) if source.kind() == std::io::ErrorKind::NotFound));
    write(dp, "junk.pgm", "this is not an image");
    let y = write(dp, "junk.yaml", &with("m.pgm", "junk.pgm"));
    assert!(matches!(
        World::load_map_server(&y),
        Err(WorldError::DecodeImage { .. })
    ));
    let mut short = b"P5\n10 10\n255\n".to_vec();
    short.extend_from_slice(&[0, 1, 2]);
    std::fs::write(dp.join("short.pgm"), short).unwrap();
    let y = write(dp, "short.yaml", &with("m.pgm", "short.pgm"));
    assert!(matches!(
        World::load_map_server(&y),
        Err(WorldError::DecodeImage { .. })
    ));

    let w = World::embedded("lab").unwrap();
    let e = w.save_map_server(&dp.join("no/such/dir/map")).unwrap_err();
    assert!(matches!(e, WorldError::Write { .. }));
    assert!(matches!(
        w.save_map_server(Path::new("..")),
        Err(WorldError::BadSavePath { .. })
    ));

    assert!(
        matches!(World::embedded("moon"), Err(WorldError::UnknownWorld { ref name, .. }) if name == "moon")
    );
}

#[test]
fn grid_errors_surface_as_world_errors() {
    // An empty image is the only file input that reaches Grid::new's checks.
    let d = TempDir::new().unwrap();
    std::fs::write(d.path().join("e.pgm"), b"P5\n0 0\n255\n").unwrap();
    let r = load(d.path(), "e.pgm", HEAD, "");
    assert!(
        matches!(
            r,
            Err(WorldError::Grid(GridError::Size {
                width: 0,
                height: 0,
                ..
            }))
        ),
        "{r:?}"
    );
}

#[test]
fn save_writes_map_saver_values() {
    let d = TempDir::new().unwrap();
    let cells = vec![F, O, U, F, F, O]; // bottom row F O U, top row F F O
    let mut w = World::new("t", Grid::new(3, 2, 0.1, (1.0, -2.0), cells).unwrap());
    w.landmarks.push(Landmark::new("a", 1.0, 2.0));
    let y = w.save_map_server(&d.path().join("out")).unwrap();
    assert_eq!(y, d.path().join("out.yaml"));
    let bytes = std::fs::read(d.path().join("out.pgm")).unwrap();
    let header = b"P5\n3 2\n255\n";
    assert_eq!(&bytes[..header.len()], header);
    assert_eq!(&bytes[header.len()..], &[254, 254, 0, 254, 0, 205]);
    let text = std::fs::read_to_string(&y).unwrap();
    assert!(text.contains("image: out.pgm"), "{text}");
    assert!(text.contains("landmarks:"), "{text}");
}

#[test]
fn save_then_load_round_trips() {
    let d = TempDir::new().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (wd, ht) = (37, 23);
    let cells = (0..wd * ht)
        .map(|_| [F, O, U][rng.random_range(0..3)])
        .collect();
    let mut w = World::new("rt", Grid::new(wd, ht, 0.037, (-3.21, 4.5), cells).unwrap());
    w.landmarks = vec![
        Landmark::new("L1", 0.1 + 0.2, -1.0 / 3.0),
        Landmark::new("two words", 1e-7, 12345.678),
    ];
    w.spawn_poses = vec![(0.5, 0.25, std::f64::consts::PI), (-1.0, 2.0, -0.1)];
    let y = w.save_map_server(&d.path().join("rt")).unwrap();
    let back = World::load_map_server(&y).unwrap();
    assert_eq!(back, w);

    for name in World::embedded_names() {
        let w = World::embedded(name).unwrap();
        let back =
            World::load_map_server(&w.save_map_server(&d.path().join(name)).unwrap()).unwrap();
        assert_eq!(back, w, "{name}");
    }
}
