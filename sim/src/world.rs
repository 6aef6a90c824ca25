//! Simulator worlds: an occupancy grid (the ground truth), named landmarks and suggested
//! spawn poses, all in the ROS `map` frame (metres, radians).
//!
//! Worlds come from map_server files ([`World::load_map_server`], [`World::save_map_server`])
//! or are generated deterministically in code ([`World::embedded`]).

mod embedded;
mod mapserver;

use std::path::PathBuf;

use multibot_grid::{Cell, Grid, GridError};
use serde::{Deserialize, Serialize};

pub use embedded::EMBEDDED_RESOLUTION;
pub use mapserver::{MapMode, SAVE_FREE, SAVE_OCCUPIED, SAVE_UNKNOWN};

/// A named point with a known position, e.g. a visual marker for the bearing sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Landmark {
    /// Unique name within its world, e.g. `"L1"`.
    pub id: String,
    /// Position in the map frame (m).
    pub x: f64,
    /// Position in the map frame (m).
    pub y: f64,
}

impl Landmark {
    /// A landmark at map position (`x`, `y`) (m).
    pub fn new(id: impl Into<String>, x: f64, y: f64) -> Landmark {
        Landmark {
            id: id.into(),
            x,
            y,
        }
    }
}

/// A simulator world.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// The world's name (the embedded name, or the map YAML file's stem).
    pub name: String,
    /// The ground-truth occupancy grid (map frame).
    pub grid: Grid,
    /// Landmarks (map frame, m); ids are unique.
    pub landmarks: Vec<Landmark>,
    /// Suggested robot start poses `(x, y, yaw)` (m, m, rad, map frame), for robot 1, 2, ...
    /// in order; for the embedded worlds each is free of obstacles within
    /// [`SPAWN_CLEARANCE`] and they are pairwise at least `2 * SPAWN_CLEARANCE` apart.
    pub spawn_poses: Vec<(f64, f64, f64)>,
}

/// Obstacle clearance (m) guaranteed around every embedded world's spawn poses.
pub const SPAWN_CLEARANCE: f64 = 0.3;

impl World {
    /// A world without landmarks or spawn poses.
    pub fn new(name: impl Into<String>, grid: Grid) -> World {
        World {
            name: name.into(),
            grid,
            landmarks: Vec::new(),
            spawn_poses: Vec::new(),
        }
    }

    /// The landmark called `id`, if any.
    /// The cells (row-major, as the grid) whose centre has `clearance` m of free space
    /// around it and that belong to the largest 4-connected region of such cells: where a
    /// robot of that radius can be placed and reach every other placement.
    pub fn largest_free_region(&self, clearance: f64) -> Vec<bool> {
        let g = &self.grid;
        let (nx, ny) = (g.width(), g.height());
        let (ox, oy) = g.origin();
        let r = g.resolution();
        let ok: Vec<bool> = (0..nx * ny)
            .map(|k| {
                let x = ox + ((k % nx) as f64 + 0.5) * r;
                let y = oy + ((k / nx) as f64 + 0.5) * r;
                !g.disc_collides(x, y, clearance)
            })
            .collect();
        let (label, sizes) = components(&ok, nx, ny);
        let best = (0..sizes.len()).max_by_key(|&i| sizes[i]);
        label.iter().map(|&l| Some(l) == best).collect()
    }

    pub fn landmark(&self, id: &str) -> Option<&Landmark> {
        self.landmarks.iter().find(|l| l.id == id)
    }
}

/// Why a world cannot be loaded, saved or built.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The map YAML file is missing or cannot be read.
    #[error("cannot read map file {path}: {source}")]
    ReadYaml {
        /// The YAML file.
        path: PathBuf,
        /// The I/O error (`NotFound` when missing).
        #[source]
        source: std::io::Error,
    },
    /// The map file is not valid YAML or its top level is not a mapping.
    #[error("map file {path} is not a valid map_server YAML: {reason}")]
    BadYaml {
        /// The YAML file.
        path: PathBuf,
        /// What is wrong (the parser's message).
        reason: String,
    },
    /// A required key is absent.
    #[error("map file {path} lacks the required key `{key}`")]
    MissingKey {
        /// The YAML file.
        path: PathBuf,
        /// The key, e.g. `"resolution"`.
        key: &'static str,
    },
    /// A key has a value of the wrong type or out of range.
    #[error("map file {path}: bad value for `{key}`: {reason}")]
    BadValue {
        /// The YAML file.
        path: PathBuf,
        /// The key, e.g. `"resolution"` or `"landmarks[2].x"`.
        key: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The origin's yaw is not zero: rotated maps are not supported.
    #[error("map file {path}: origin yaw {yaw} rad is not zero; rotated maps are not supported")]
    RotatedMap {
        /// The YAML file.
        path: PathBuf,
        /// The yaw given (rad).
        yaw: f64,
    },
    /// A threshold is outside [0, 1].
    #[error("map file {path}: `{key}` = {value} is outside [0, 1]")]
    ThresholdRange {
        /// The YAML file.
        path: PathBuf,
        /// `"occupied_thresh"` or `"free_thresh"`.
        key: &'static str,
        /// The value given.
        value: f64,
    },
    /// `free_thresh` is not below `occupied_thresh`.
    #[error("map file {path}: free_thresh {free} must be below occupied_thresh {occupied}")]
    ThresholdOrder {
        /// The YAML file.
        path: PathBuf,
        /// `free_thresh`.
        free: f64,
        /// `occupied_thresh`.
        occupied: f64,
    },
    /// The map image is missing or cannot be read.
    #[error("cannot read map image {path}: {source}")]
    ReadImage {
        /// The image file (resolved against the YAML's directory).
        path: PathBuf,
        /// The I/O error (`NotFound` when missing).
        #[source]
        source: std::io::Error,
    },
    /// The map image cannot be decoded (not a PGM/PNG, or corrupt).
    #[error("cannot decode map image {path}: {source}")]
    DecodeImage {
        /// The image file.
        path: PathBuf,
        /// The decoder's error.
        #[source]
        source: image::ImageError,
    },
    /// The grid cannot be built (e.g. an empty image).
    #[error("invalid grid: {0}")]
    Grid(#[from] GridError),
    /// A file cannot be written while saving.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The save base path has no usable (UTF-8) file name.
    #[error("cannot save a map under {path}: it needs a UTF-8 file name")]
    BadSavePath {
        /// The base path given.
        path: PathBuf,
    },
    /// No embedded world has this name.
    #[error("no embedded world `{name}` (known: {known:?})")]
    UnknownWorld {
        /// The name asked for.
        name: String,
        /// The embedded worlds' names.
        known: &'static [&'static str],
    },
}

/// A boolean mask the size of `grid` (row-major, row 0 at the bottom).
pub(crate) type Mask = Vec<bool>;

/// Cells within `radius` cells (centre distance, inclusive) of a `true` cell of `mask`
/// (`width` x `height`, row-major).
pub(crate) fn dilate(mask: &[bool], width: usize, height: usize, radius: i64) -> Mask {
    let offsets = disc_offsets(radius);
    let mut out = mask.to_vec();
    for iy in 0..height as i64 {
        for ix in 0..width as i64 {
            if !mask[iy as usize * width + ix as usize] {
                continue;
            }
            // Interior cells of the mask add nothing: their disc is covered by neighbours'.
            let interior = [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().all(|&(dx, dy)| {
                let (nx, ny) = (ix + dx, iy + dy);
                nx < 0
                    || ny < 0
                    || nx >= width as i64
                    || ny >= height as i64
                    || mask[ny as usize * width + nx as usize]
            });
            if interior {
                continue;
            }
            for &(dx, dy) in &offsets {
                let (nx, ny) = (ix + dx, iy + dy);
                if nx >= 0 && ny >= 0 && nx < width as i64 && ny < height as i64 {
                    out[ny as usize * width + nx as usize] = true;
                }
            }
        }
    }
    out
}

/// Integer offsets (dx, dy) with dx² + dy² <= radius².
fn disc_offsets(radius: i64) -> Vec<(i64, i64)> {
    let r2 = radius * radius;
    let mut v = Vec::new();
    for dy in -radius..=radius {
        for dx in -radius..=radius {
            if dx * dx + dy * dy <= r2 {
                v.push((dx, dy));
            }
        }
    }
    v
}

/// Labels of the 4-connected components of `mask` (`usize::MAX` where false) and each
/// component's size, labels in order of their first cell (row-major from the bottom).
pub(crate) fn components(mask: &[bool], width: usize, height: usize) -> (Vec<usize>, Vec<usize>) {
    let mut label = vec![usize::MAX; mask.len()];
    let mut sizes = Vec::new();
    let mut stack = Vec::new();
    for start in 0..mask.len() {
        if !mask[start] || label[start] != usize::MAX {
            continue;
        }
        let id = sizes.len();
        let mut size = 0;
        label[start] = id;
        stack.push(start);
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i % width, i / width);
            let mut visit = |j: usize| {
                if mask[j] && label[j] == usize::MAX {
                    label[j] = id;
                    stack.push(j);
                }
            };
            if x > 0 {
                visit(i - 1);
            }
            if x + 1 < width {
                visit(i + 1);
            }
            if y > 0 {
                visit(i - width);
            }
            if y + 1 < height {
                visit(i + width);
            }
        }
        sizes.push(size);
    }
    (label, sizes)
}

/// The free-cell mask of a grid.
pub(crate) fn free_mask(grid: &Grid) -> Mask {
    grid.cells().iter().map(|&c| c == Cell::Free).collect()
}
