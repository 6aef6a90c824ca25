//! Log-odds occupancy grids rendered from scans at known poses, saved and loaded in the
//! ROS map_server format.
//!
//! Inverse sensor model per beam (from the laser origin, cells by a DDA walk through the
//! grid): the cells the beam crosses before its end get `l_free`, the end cell gets
//! `l_occupied`; a no-return beam (+inf) frees cells up to `free_range_no_return`. Log-odds
//! are clamped to `[l_min, l_max]`. `P(occupied) = 1 - 1 / (1 + exp(l))`; never-seen cells
//! have `l = 0`, i.e. p = 0.5.

use std::path::{Path, PathBuf};

use nalgebra::Point2;

use multibot_core::GridGeometry;

use crate::error::{check, positive, Result, SlamError};
use crate::scan::{KeyScan, ScanGeometry};
use crate::se2::Se2;
use crate::walk::CellWalk;

/// map_server's standard thresholds (nav2 map_saver defaults).
pub const OCCUPIED_THRESH: f64 = 0.65;
/// map_server's standard free threshold.
pub const FREE_THRESH: f64 = 0.196;
/// PGM values written (as map_saver): free, occupied, unknown.
pub const PGM_FREE: u8 = 254;
/// PGM value of occupied cells.
pub const PGM_OCCUPIED: u8 = 0;
/// PGM value of unknown cells.
pub const PGM_UNKNOWN: u8 = 205;

/// Settings of map rendering.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapConfig {
    /// Cell side (m); 0.05, the simulator's ground-truth resolution.
    pub resolution: f64,
    /// Log-odds added at a beam's end; 0.85 (p = 0.7 per hit).
    pub l_occupied: f64,
    /// Log-odds added along a beam; -0.4 (p = 0.4 per pass).
    pub l_free: f64,
    /// Clamp (lower); -5 (p = 0.007) so that a moved obstacle can still be relearnt.
    pub l_min: f64,
    /// Clamp (upper); 5.
    pub l_max: f64,
    /// Distance freed by a no-return beam (m); 0 = the scan's range_max.
    pub free_range_no_return: f64,
    /// Margin added around the scanned area (m); 0.5.
    pub margin: f64,
}

impl Default for MapConfig {
    fn default() -> Self {
        MapConfig {
            resolution: 0.05,
            l_occupied: 0.85,
            l_free: -0.4,
            l_min: -5.0,
            l_max: 5.0,
            free_range_no_return: 0.0,
            margin: 0.5,
        }
    }
}

impl MapConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        positive("resolution", self.resolution)?;
        positive("l_occupied", self.l_occupied)?;
        check(
            self.l_free.is_finite() && self.l_free < 0.0,
            "l_free",
            || format!("must be < 0, got {}", self.l_free),
        )?;
        check(self.l_min.is_finite() && self.l_min < 0.0, "l_min", || {
            format!("must be < 0, got {}", self.l_min)
        })?;
        positive("l_max", self.l_max)?;
        check(
            self.free_range_no_return.is_finite() && self.free_range_no_return >= 0.0,
            "free_range_no_return",
            || "must be >= 0".into(),
        )?;
        check(
            self.margin.is_finite() && self.margin >= 0.0,
            "margin",
            || "must be >= 0".into(),
        )?;
        Ok(())
    }
}

/// Three-state view of a cell with the map_server thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trinary {
    /// p < [`FREE_THRESH`].
    Free,
    /// p > [`OCCUPIED_THRESH`].
    Occupied,
    /// Otherwise.
    Unknown,
}

/// A log-odds occupancy grid (row-major, row 0 at the bottom, as `nav_msgs/OccupancyGrid`).
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    geometry: GridGeometry,
    log_odds: Vec<f32>,
}

impl OccupancyGrid {
    /// An all-unknown grid.
    pub fn new(width: usize, height: usize, resolution: f64, origin: (f64, f64)) -> Result<Self> {
        check(width.saturating_mul(height) <= 100_000_000, "width", || {
            "grid too large (over 1e8 cells)".into()
        })?;
        let geometry = GridGeometry::new(width, height, resolution, origin)?;
        Ok(OccupancyGrid {
            geometry,
            log_odds: vec![0.0; width * height],
        })
    }

    /// Renders key scans at the poses `map_from_base[k]` into a grid covering them, its
    /// origin a multiple of the resolution.
    pub fn render(
        scans: &[&KeyScan],
        map_from_base: &[Se2],
        base_from_laser: &Se2,
        config: &MapConfig,
    ) -> Result<Self> {
        config.validate()?;
        check(scans.len() == map_from_base.len(), "map_from_base", || {
            "needs one pose per scan".into()
        })?;
        let (mut lo, mut hi) = (
            Point2::new(f64::MAX, f64::MAX),
            Point2::new(f64::MIN, f64::MIN),
        );
        for (s, p) in scans.iter().zip(map_from_base) {
            let reach = s.geometry.range_max;
            let o = p * base_from_laser * Point2::origin();
            lo = lo.inf(&(o - nalgebra::Vector2::repeat(reach)));
            hi = hi.sup(&(o + nalgebra::Vector2::repeat(reach)));
        }
        if scans.is_empty() {
            lo = Point2::origin();
            hi = Point2::origin();
        }
        let r = config.resolution;
        let ox = ((lo.x - config.margin) / r).floor() * r;
        let oy = ((lo.y - config.margin) / r).floor() * r;
        let w = (((hi.x + config.margin) - ox) / r).ceil().max(1.0) as usize;
        let h = (((hi.y + config.margin) - oy) / r).ceil().max(1.0) as usize;
        let mut g = OccupancyGrid::new(w, h, r, (ox, oy))?;
        for (s, p) in scans.iter().zip(map_from_base) {
            g.insert(&s.ranges, &s.geometry, &(p * base_from_laser), config);
        }
        Ok(g)
    }

    /// Adds one scan taken from `map_from_laser` (cells outside the grid are skipped).
    pub fn insert(
        &mut self,
        ranges: &[f32],
        geometry: &ScanGeometry,
        map_from_laser: &Se2,
        config: &MapConfig,
    ) {
        let o = map_from_laser.translation.vector;
        let yaw = map_from_laser.rotation.angle();
        let no_return = if config.free_range_no_return > 0.0 {
            config.free_range_no_return
        } else {
            geometry.range_max
        };
        for (k, &r) in ranges.iter().enumerate() {
            let r = r as f64;
            let (len, hit) = if r.is_nan() || r < geometry.range_min {
                continue;
            } else if r.is_finite() && r < geometry.range_max {
                (r, true)
            } else {
                (no_return, false)
            };
            let a = yaw + geometry.angle(k);
            self.trace(o.x, o.y, a, len, hit, config);
        }
    }

    /// DDA through the cells from (x, y) along angle `a` for `len` metres.
    fn trace(&mut self, x: f64, y: f64, a: f64, len: f64, hit: bool, config: &MapConfig) {
        let res = self.geometry.resolution();
        let (dx, dy) = (a.cos(), a.sin());
        let fx = (x - self.geometry.origin().0) / res;
        let fy = (y - self.geometry.origin().1) / res;
        let ex = ((x + dx * len - self.geometry.origin().0) / res).floor() as i64;
        let ey = ((y + dy * len - self.geometry.origin().1) / res).floor() as i64;
        for (ix, iy) in CellWalk::new(fx, fy, dx, dy, len / res + 1.0) {
            if ix == ex && iy == ey {
                let l = if hit {
                    config.l_occupied
                } else {
                    config.l_free
                };
                self.add(ix, iy, l, config);
                return;
            }
            self.add(ix, iy, config.l_free, config);
        }
    }

    fn add(&mut self, ix: i64, iy: i64, l: f64, config: &MapConfig) {
        let Some(i) = self.geometry.checked_index(ix, iy) else {
            return;
        };
        let c = &mut self.log_odds[i];
        *c = (*c as f64 + l).clamp(config.l_min, config.l_max) as f32;
    }

    /// Cells per row.
    pub fn width(&self) -> usize {
        self.geometry.width()
    }
    /// Rows.
    pub fn height(&self) -> usize {
        self.geometry.height()
    }
    /// Cell side (m).
    pub fn resolution(&self) -> f64 {
        self.geometry.resolution()
    }
    /// Map position of cell (0, 0)'s lower-left corner (m).
    pub fn origin(&self) -> (f64, f64) {
        self.geometry.origin()
    }
    /// Size, resolution and origin, with the cell/world conversions.
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }
    /// Log-odds, row-major from the bottom row.
    pub fn log_odds(&self) -> &[f32] {
        &self.log_odds
    }

    /// The cell containing map point (x, y) (may lie outside the grid).
    pub fn cell_of(&self, x: f64, y: f64) -> (i64, i64) {
        self.geometry.cell_of(x, y)
    }

    /// P(occupied) of cell (ix, iy); 0.5 outside the grid or never seen.
    pub fn probability(&self, ix: i64, iy: i64) -> f64 {
        let Some(i) = self.geometry.checked_index(ix, iy) else {
            return 0.5;
        };
        let l = self.log_odds[i] as f64;
        1.0 - 1.0 / (1.0 + l.exp())
    }

    /// P(occupied) of every cell, row-major from the bottom row.
    pub fn probabilities(&self) -> Vec<f64> {
        self.log_odds
            .iter()
            .map(|&l| 1.0 - 1.0 / (1.0 + (l as f64).exp()))
            .collect()
    }

    /// The trinary state of cell (ix, iy) under the map_server thresholds.
    pub fn trinary(&self, ix: i64, iy: i64) -> Trinary {
        let p = self.probability(ix, iy);
        if p > OCCUPIED_THRESH {
            Trinary::Occupied
        } else if p < FREE_THRESH {
            Trinary::Free
        } else {
            Trinary::Unknown
        }
    }

    /// `nav_msgs/OccupancyGrid` data: -1 unknown, else round(100 p) (0 free .. 100 occupied).
    pub fn to_ros_data(&self) -> Vec<i8> {
        self.log_odds
            .iter()
            .map(|&l| {
                if l == 0.0 {
                    -1
                } else {
                    (100.0 * (1.0 - 1.0 / (1.0 + (l as f64).exp()))).round() as i8
                }
            })
            .collect()
    }

    /// Saves `<base>.pgm` (P5: 254 free, 0 occupied, 205 unknown) and `<base>.yaml`
    /// (trinary, thresholds 0.65 / 0.196); returns the YAML's path.
    pub fn save_map_server(&self, base: &Path) -> Result<PathBuf> {
        let stem =
            base.file_name()
                .and_then(|s| s.to_str())
                .ok_or_else(|| SlamError::BadParameter {
                    name: "base".into(),
                    reason: format!("{} has no UTF-8 file name", base.display()),
                })?;
        let image = format!("{stem}.pgm");
        let image_path = base.with_file_name(&image);
        let yaml_path = base.with_file_name(format!("{stem}.yaml"));
        let mut pgm = format!(
            "P5\n{} {}\n255\n",
            self.geometry.width(),
            self.geometry.height()
        )
        .into_bytes();
        for iy in (0..self.geometry.height()).rev() {
            for ix in 0..self.geometry.width() {
                pgm.push(match self.trinary(ix as i64, iy as i64) {
                    Trinary::Free => PGM_FREE,
                    Trinary::Occupied => PGM_OCCUPIED,
                    Trinary::Unknown => PGM_UNKNOWN,
                });
            }
        }
        write(&image_path, &pgm)?;
        let yaml = format!(
            "image: {image}\nmode: trinary\nresolution: {:?}\norigin: [{:?}, {:?}, 0.0]\nnegate: 0\noccupied_thresh: {OCCUPIED_THRESH}\nfree_thresh: {FREE_THRESH}\n",
            self.geometry.resolution(), self.geometry.origin().0, self.geometry.origin().1
        );
        write(&yaml_path, yaml.as_bytes())?;
        Ok(yaml_path)
    }

    /// Loads a trinary map_server map (P5 PGM, `negate: 0`) saved by
    /// [`OccupancyGrid::save_map_server`] or map_saver: occupied cells get log-odds `l_max`
    /// of the default [`MapConfig`], free cells `l_min`, unknown 0, so that saving again
    /// gives the same files.
    pub fn load_map_server(yaml_path: &Path) -> Result<Self> {
        let text = read(yaml_path)?;
        let text = String::from_utf8_lossy(&text);
        let err = |reason: String| SlamError::Parse {
            path: yaml_path.display().to_string(),
            line: 0,
            reason,
        };
        let doc: serde_norway::Value =
            serde_norway::from_str(&text).map_err(|e| err(e.to_string()))?;
        let get = |k: &str| doc.get(k).ok_or_else(|| err(format!("missing key `{k}`")));
        let num = |k: &str| -> Result<f64> {
            get(k)?
                .as_f64()
                .ok_or_else(|| err(format!("`{k}` is not a number")))
        };
        let image = get("image")?
            .as_str()
            .ok_or_else(|| err("`image` is not a string".into()))?
            .to_string();
        let resolution = num("resolution")?;
        let occ = num("occupied_thresh")?;
        let free = num("free_thresh")?;
        let negate = doc.get("negate").and_then(|v| v.as_i64()).unwrap_or(0);
        let origin: Vec<f64> = get("origin")?
            .as_sequence()
            .ok_or_else(|| err("`origin` is not a list".into()))?
            .iter()
            .filter_map(|v| v.as_f64())
            .collect();
        if origin.len() != 3 || origin[2] != 0.0 {
            return Err(err("origin must be [x, y, 0]".into()));
        }
        let image_path = yaml_path.with_file_name(&image);
        let bytes = read(&image_path)?;
        let (w, h, pixels) = parse_pgm(&bytes).map_err(|r| SlamError::Parse {
            path: image_path.display().to_string(),
            line: 0,
            reason: r,
        })?;
        let mut g = OccupancyGrid::new(w, h, resolution, (origin[0], origin[1]))?;
        let d = MapConfig::default();
        for (row, line) in pixels.chunks(w).enumerate() {
            let iy = h - 1 - row;
            for (ix, &v) in line.iter().enumerate() {
                let p = if negate != 0 {
                    v as f64 / 255.0
                } else {
                    (255.0 - v as f64) / 255.0
                };
                g.log_odds[iy * w + ix] = if p > occ {
                    d.l_max as f32
                } else if p < free {
                    d.l_min as f32
                } else {
                    0.0
                };
            }
        }
        Ok(g)
    }
}

/// Width, height and pixels of a binary PGM (P5, maxval 255).
fn parse_pgm(bytes: &[u8]) -> std::result::Result<(usize, usize, &[u8]), String> {
    let mut fields = Vec::new();
    let mut i = 0;
    while fields.len() < 4 {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i < bytes.len() && bytes[i] == b'#' {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        let s = i;
        while i < bytes.len() && !bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if s == i {
            return Err("truncated PGM header".into());
        }
        fields.push(String::from_utf8_lossy(&bytes[s..i]).to_string());
    }
    i += 1; // the single whitespace after maxval
    if fields[0] != "P5" || fields[3] != "255" {
        return Err(format!(
            "not an 8-bit P5 PGM ({} maxval {})",
            fields[0], fields[3]
        ));
    }
    let w: usize = fields[1].parse().map_err(|_| "bad width".to_string())?;
    let h: usize = fields[2].parse().map_err(|_| "bad height".to_string())?;
    let n = w.checked_mul(h).ok_or("size overflow")?;
    if bytes.len() < i + n {
        return Err(format!(
            "PGM has {} pixel bytes, needs {n}",
            bytes.len().saturating_sub(i)
        ));
    }
    Ok((w, h, &bytes[i..i + n]))
}

fn write(path: &Path, data: &[u8]) -> Result<()> {
    multibot_files::write_atomic(path, data).map_err(|source| SlamError::Io {
        path: path.display().to_string(),
        source,
    })
}

fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| SlamError::Io {
        path: path.display().to_string(),
        source,
    })
}
