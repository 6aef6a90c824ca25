//! Loading and saving worlds in the ROS map_server format (a YAML file plus a PGM or PNG
//! image); see [`World::load_map_server`].

use std::io::Cursor;
use std::path::{Path, PathBuf};

use multibot_grid::{Cell, Grid};
use serde::Serialize;
use serde_norway::{Mapping, Value};

use super::{Landmark, World, WorldError};

/// How pixel values become cells (map_server's `mode` key). `p` is the occupancy
/// probability of a pixel: `(255 - v) / 255`, or `v / 255` when `negate` is set; cells are
/// `Occupied` when `p > occupied_thresh`, `Free` when `p < free_thresh`, else `Unknown`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MapMode {
    /// map_server's default: the thresholds above; alpha is ignored.
    #[default]
    Trinary,
    /// As `Trinary`, except that a pixel that is not fully opaque (alpha < 255) is `Unknown`
    /// (as nav2's map_server). Pixels between the thresholds, to which map_server gives an
    /// intermediate occupancy, are `Unknown`: our grid has only three states.
    Scale,
    /// The value is the occupancy in percent (as nav2, `negate` is ignored): `v > 100` is
    /// `Unknown`; otherwise `p = v / 100` and the thresholds above decide.
    Raw,
}

impl MapMode {
    /// The cell for a pixel of value `v` (grey level or RGB mean, 0..=255) and `alpha`.
    pub fn classify(self, v: f64, alpha: u8, negate: bool, occupied: f64, free: f64) -> Cell {
        let p = match self {
            MapMode::Trinary | MapMode::Scale => {
                if self == MapMode::Scale && alpha < 255 {
                    return Cell::Unknown;
                }
                if negate {
                    v / 255.0
                } else {
                    (255.0 - v) / 255.0
                }
            }
            MapMode::Raw => {
                let v = v.round();
                if v > 100.0 {
                    return Cell::Unknown;
                }
                v / 100.0
            }
        };
        if p > occupied {
            Cell::Occupied
        } else if p < free {
            Cell::Free
        } else {
            Cell::Unknown
        }
    }
}

/// Pixel values written by [`World::save_map_server`] (as ROS map_saver): free, occupied,
/// unknown.
pub const SAVE_FREE: u8 = 254;
/// See [`SAVE_FREE`].
pub const SAVE_OCCUPIED: u8 = 0;
/// See [`SAVE_FREE`].
pub const SAVE_UNKNOWN: u8 = 205;
/// Thresholds written by [`World::save_map_server`] (as ROS map_saver): 205 reads as unknown.
const SAVE_OCCUPIED_THRESH: f64 = 0.65;
const SAVE_FREE_THRESH: f64 = 0.196;

/// Typed access to the YAML mapping, with errors naming the file and key.
struct Keys<'a> {
    path: &'a Path,
    map: &'a Mapping,
}

impl Keys<'_> {
    fn bad(&self, key: impl Into<String>, reason: impl Into<String>) -> WorldError {
        WorldError::BadValue {
            path: self.path.to_path_buf(),
            key: key.into(),
            reason: reason.into(),
        }
    }

    fn opt(&self, key: &str) -> Option<&Value> {
        self.map.get(key).filter(|v| !v.is_null())
    }

    fn req(&self, key: &'static str) -> Result<&Value, WorldError> {
        self.opt(key).ok_or_else(|| WorldError::MissingKey {
            path: self.path.to_path_buf(),
            key,
        })
    }

    fn number(&self, key: &str, v: &Value) -> Result<f64, WorldError> {
        match v.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            Some(x) => Err(self.bad(key, format!("{x} is not finite"))),
            None => Err(self.bad(key, format!("expected a number, got {}", describe(v)))),
        }
    }

    fn req_number(&self, key: &'static str) -> Result<f64, WorldError> {
        self.number(key, self.req(key)?)
    }

    fn numbers(&self, key: &str, v: &Value, lens: &[usize]) -> Result<Vec<f64>, WorldError> {
        let seq = v
            .as_sequence()
            .filter(|s| lens.contains(&s.len()))
            .ok_or_else(|| {
                self.bad(
                    key,
                    format!("expected a list of {lens:?} numbers, got {}", describe(v)),
                )
            })?;
        seq.iter()
            .enumerate()
            .map(|(i, x)| self.number(&format!("{key}[{i}]"), x))
            .collect()
    }
}

/// A short description of a YAML value for error messages.
fn describe(v: &Value) -> String {
    match v {
        Value::Null => "nothing".into(),
        Value::Bool(b) => format!("`{b}`"),
        Value::Number(n) => format!("`{n}`"),
        Value::String(s) => format!("the string {s:?}"),
        Value::Sequence(s) => format!("a list of {}", s.len()),
        Value::Mapping(_) => "a mapping".into(),
        Value::Tagged(_) => "a tagged value".into(),
    }
}

impl World {
    /// Loads a world from a map_server YAML file; the world is named after the file's stem.
    ///
    /// YAML keys (as map_server): `image` (path relative to the YAML file's directory, or
    /// absolute), `resolution` (m per cell), `origin: [x, y, yaw]` (the map-frame position of
    /// the image's lower-left corner, m; yaw must be 0: rotated maps are rejected),
    /// `occupied_thresh`, `free_thresh` (in [0, 1], free below occupied), optional `negate`
    /// (0/1 or a boolean, default 0) and `mode` (`trinary` by default, `scale` or `raw`; see
    /// [`MapMode`] for how pixels become cells). Our extensions, both optional:
    /// `landmarks: [{id: L1, x: 1.0, y: 2.0}, ...]` (map frame, m; ids unique) and
    /// `spawn_poses: [[x, y, yaw], ...]` (m, m, rad; yaw may be left out). Other keys are
    /// ignored.
    ///
    /// A pixel's value v is its grey level, or the mean of R, G and B for colour images (as
    /// map_server); 16-bit images are scaled to 8 bits. The image's top row is the grid's
    /// highest row (largest y). PGM (P2 or P5) and PNG images are read, recognised by content.
    pub fn load_map_server(yaml_path: &Path) -> Result<World, WorldError> {
        let path = yaml_path;
        let text = std::fs::read_to_string(path).map_err(|source| WorldError::ReadYaml {
            path: path.to_path_buf(),
            source,
        })?;
        let bad_yaml = |reason: String| WorldError::BadYaml {
            path: path.to_path_buf(),
            reason,
        };
        let doc: Value = serde_norway::from_str(&text).map_err(|e| bad_yaml(e.to_string()))?;
        let map = doc.as_mapping().ok_or_else(|| {
            bad_yaml(format!(
                "the top level is {}, not a mapping",
                describe(&doc)
            ))
        })?;
        let k = Keys { path, map };

        let image = k.req("image")?;
        let image = image.as_str().filter(|s| !s.is_empty()).ok_or_else(|| {
            k.bad(
                "image",
                format!("expected a file name, got {}", describe(image)),
            )
        })?;
        let resolution = k.req_number("resolution")?;
        if resolution <= 0.0 {
            return Err(k.bad(
                "resolution",
                format!("{resolution} is not a positive number of metres"),
            ));
        }
        let origin = k.numbers("origin", k.req("origin")?, &[3])?;
        if origin[2].abs() > 1e-9 {
            return Err(WorldError::RotatedMap {
                path: path.to_path_buf(),
                yaw: origin[2],
            });
        }
        let negate = match k.opt("negate") {
            None => false,
            Some(Value::Bool(b)) => *b,
            Some(v) => match v.as_i64() {
                Some(0) => false,
                Some(1) => true,
                _ => return Err(k.bad("negate", format!("expected 0 or 1, got {}", describe(v)))),
            },
        };
        let occupied = k.req_number("occupied_thresh")?;
        let free = k.req_number("free_thresh")?;
        for (key, value) in [("occupied_thresh", occupied), ("free_thresh", free)] {
            if !(0.0..=1.0).contains(&value) {
                return Err(WorldError::ThresholdRange {
                    path: path.to_path_buf(),
                    key,
                    value,
                });
            }
        }
        if free >= occupied {
            return Err(WorldError::ThresholdOrder {
                path: path.to_path_buf(),
                free,
                occupied,
            });
        }
        let mode = match k.opt("mode") {
            None => MapMode::Trinary,
            Some(v) => match v.as_str() {
                Some("trinary") => MapMode::Trinary,
                Some("scale") => MapMode::Scale,
                Some("raw") => MapMode::Raw,
                _ => {
                    return Err(k.bad(
                        "mode",
                        format!("expected trinary, scale or raw, got {}", describe(v)),
                    ))
                }
            },
        };
        let landmarks = parse_landmarks(&k)?;
        let spawn_poses = match k.opt("spawn_poses") {
            None => Vec::new(),
            Some(v) => {
                let seq = v.as_sequence().ok_or_else(|| {
                    k.bad(
                        "spawn_poses",
                        format!("expected a list, got {}", describe(v)),
                    )
                })?;
                let mut poses = Vec::with_capacity(seq.len());
                for (i, p) in seq.iter().enumerate() {
                    let n = k.numbers(&format!("spawn_poses[{i}]"), p, &[2, 3])?;
                    poses.push((n[0], n[1], n.get(2).copied().unwrap_or(0.0)));
                }
                poses
            }
        };

        let image_path = match path.parent() {
            Some(dir) => dir.join(image),
            None => PathBuf::from(image),
        };
        let grid = load_image(
            &image_path,
            resolution,
            (origin[0], origin[1]),
            mode,
            negate,
            occupied,
            free,
        )?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Ok(World {
            name,
            grid,
            landmarks,
            spawn_poses,
        })
    }

    /// Saves the world as `<base>.pgm` (P5; 254 free, 0 occupied, 205 unknown, as map_saver)
    /// and `<base>.yaml` (trinary, thresholds 0.65 / 0.196, with the landmarks and spawn
    /// poses), returning the YAML's path. Loading it gives back the same grid, landmarks and
    /// spawn poses.
    pub fn save_map_server(&self, base: &Path) -> Result<PathBuf, WorldError> {
        let stem =
            base.file_name()
                .and_then(|s| s.to_str())
                .ok_or_else(|| WorldError::BadSavePath {
                    path: base.to_path_buf(),
                })?;
        let image_name = format!("{stem}.pgm");
        let image_path = base.with_file_name(&image_name);
        let yaml_path = base.with_file_name(format!("{stem}.yaml"));

        let g = &self.grid;
        let (w, h) = (g.width(), g.height());
        let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
        pgm.reserve(w * h);
        for row in g.cells().chunks(w).rev() {
            pgm.extend(row.iter().map(|c| match c {
                Cell::Free => SAVE_FREE,
                Cell::Occupied => SAVE_OCCUPIED,
                Cell::Unknown => SAVE_UNKNOWN,
            }));
        }
        multibot_files::write_atomic(&image_path, &pgm).map_err(|source| WorldError::Write {
            path: image_path,
            source,
        })?;

        #[derive(Serialize)]
        struct MapYaml<'a> {
            image: &'a str,
            mode: &'static str,
            resolution: f64,
            origin: [f64; 3],
            negate: u8,
            occupied_thresh: f64,
            free_thresh: f64,
            #[serde(skip_serializing_if = "<[_]>::is_empty")]
            landmarks: &'a [Landmark],
            #[serde(skip_serializing_if = "Vec::is_empty")]
            spawn_poses: Vec<[f64; 3]>,
        }
        let (ox, oy) = g.origin();
        let doc = MapYaml {
            image: &image_name,
            mode: "trinary",
            resolution: g.resolution(),
            origin: [ox, oy, 0.0],
            negate: 0,
            occupied_thresh: SAVE_OCCUPIED_THRESH,
            free_thresh: SAVE_FREE_THRESH,
            landmarks: &self.landmarks,
            spawn_poses: self
                .spawn_poses
                .iter()
                .map(|&(x, y, t)| [x, y, t])
                .collect(),
        };
        let text = serde_norway::to_string(&doc).map_err(|e| WorldError::Write {
            path: yaml_path.clone(),
            source: std::io::Error::other(e.to_string()),
        })?;
        multibot_files::write_atomic(&yaml_path, text.as_bytes()).map_err(|source| {
            WorldError::Write {
                path: yaml_path.clone(),
                source,
            }
        })?;
        Ok(yaml_path)
    }
}

/// The optional `landmarks` list: mappings with `id` (a string or number, unique), `x`, `y`.
fn parse_landmarks(k: &Keys) -> Result<Vec<Landmark>, WorldError> {
    let Some(v) = k.opt("landmarks") else {
        return Ok(Vec::new());
    };
    let seq = v
        .as_sequence()
        .ok_or_else(|| k.bad("landmarks", format!("expected a list, got {}", describe(v))))?;
    let mut out: Vec<Landmark> = Vec::with_capacity(seq.len());
    for (i, item) in seq.iter().enumerate() {
        let key = format!("landmarks[{i}]");
        let field = |name: &str| {
            item.get(name).filter(|v| !v.is_null()).ok_or_else(|| {
                k.bad(
                    format!("{key}.{name}"),
                    format!(
                        "missing (each landmark needs id, x and y), got {}",
                        describe(item)
                    ),
                )
            })
        };
        let id = match field("id")? {
            Value::String(s) if !s.is_empty() => s.clone(),
            Value::Number(n) => n.to_string(),
            other => {
                return Err(k.bad(
                    format!("{key}.id"),
                    format!("expected a name, got {}", describe(other)),
                ))
            }
        };
        if out.iter().any(|l| l.id == id) {
            return Err(k.bad(format!("{key}.id"), format!("duplicate landmark id {id:?}")));
        }
        let x = k.number(&format!("{key}.x"), field("x")?)?;
        let y = k.number(&format!("{key}.y"), field("y")?)?;
        out.push(Landmark { id, x, y });
    }
    Ok(out)
}

/// Reads and converts the map image (top image row = highest grid row).
fn load_image(
    path: &Path,
    resolution: f64,
    origin: (f64, f64),
    mode: MapMode,
    negate: bool,
    occupied: f64,
    free: f64,
) -> Result<Grid, WorldError> {
    let bytes = std::fs::read(path).map_err(|source| WorldError::ReadImage {
        path: path.to_path_buf(),
        source,
    })?;
    let decode_err = |source| WorldError::DecodeImage {
        path: path.to_path_buf(),
        source,
    };
    let mut reader = image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| decode_err(image::ImageError::IoError(e)))?;
    if reader.format().is_none() {
        if let Ok(format) = image::ImageFormat::from_path(path) {
            reader.set_format(format);
        }
    }
    let img = reader.decode().map_err(decode_err)?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    // (value, alpha) per pixel, top row first.
    let pixels: Vec<(f64, u8)> = if img.color().has_color() {
        img.to_rgba8()
            .pixels()
            .map(|p| ((p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0, p[3]))
            .collect()
    } else {
        img.to_luma_alpha8()
            .pixels()
            .map(|p| (p[0] as f64, p[1]))
            .collect()
    };
    let mut cells = Vec::with_capacity(w * h);
    for row in pixels.chunks(w.max(1)).rev() {
        cells.extend(
            row.iter()
                .map(|&(v, a)| mode.classify(v, a, negate, occupied, free)),
        );
    }
    Ok(Grid::new(w, h, resolution, origin, cells)?)
}
