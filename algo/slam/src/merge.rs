//! Team map merging with known start poses: every robot's map is already in the shared
//! `map` frame (each SLAM starts at its robot's known pose, `SlamConfig::initial_pose`), so
//! merging is a per-cell fusion over the union of the maps' bounds, as m-explore's
//! `map_merge` does with `known_init_poses`.
//!
//! Cells use the ROS `nav_msgs/OccupancyGrid` encoding (-1 unknown, 0..=100 the occupancy
//! probability in percent). Fusion: the log-odds of the maps that know a cell are summed
//! (independent observations by different robots), each clamped to p in [0.02, 0.98] so that
//! one saturated map does not make a cell immovable; unknown everywhere stays unknown.
//! A target cell takes each source's cell that contains its centre.

use crate::error::{Result, SlamError};

/// One robot's map (borrowed ROS-encoded cells).
#[derive(Debug, Clone, Copy)]
pub struct MapLayer<'a> {
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Cell size (m).
    pub resolution: f64,
    /// World position of cell (0, 0)'s corner (m); unrotated.
    pub origin: (f64, f64),
    /// Row-major cells, row 0 at the bottom: -1 unknown, 0..=100 occupancy percent.
    pub data: &'a [i8],
}

/// A merged map (owned cells, same encoding).
#[derive(Debug, Clone, PartialEq)]
pub struct MergedMap {
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Cell size (m).
    pub resolution: f64,
    /// World position of cell (0, 0)'s corner (m).
    pub origin: (f64, f64),
    /// Row-major cells.
    pub data: Vec<i8>,
}

fn bad(reason: String) -> SlamError {
    SlamError::BadMap(reason)
}

impl MapLayer<'_> {
    /// Refuses an empty layer, a data length that is not width x height, a bad resolution
    /// or origin, and values outside -1..=100.
    pub fn validate(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            return Err(bad("empty map".into()));
        }
        if self.data.len() != self.width * self.height {
            return Err(bad(format!(
                "{} cells for {} x {}",
                self.data.len(),
                self.width,
                self.height
            )));
        }
        if !(self.resolution > 0.0 && self.resolution.is_finite()) {
            return Err(bad(format!("resolution {}", self.resolution)));
        }
        if !(self.origin.0.is_finite() && self.origin.1.is_finite()) {
            return Err(bad("non-finite origin".into()));
        }
        if let Some(v) = self.data.iter().find(|&&v| !(-1..=100).contains(&v)) {
            return Err(bad(format!("cell value {v} outside -1..=100")));
        }
        Ok(())
    }

    /// The cell containing world point (x, y), if inside.
    fn at(&self, x: f64, y: f64) -> Option<i8> {
        let ix = ((x - self.origin.0) / self.resolution).floor();
        let iy = ((y - self.origin.1) / self.resolution).floor();
        if ix < 0.0 || iy < 0.0 || ix >= self.width as f64 || iy >= self.height as f64 {
            return None;
        }
        Some(self.data[iy as usize * self.width + ix as usize])
    }
}

/// Log-odds of a known cell, clamped to p in [0.02, 0.98].
fn log_odds(v: i8) -> f64 {
    let p = (v as f64 / 100.0).clamp(0.02, 0.98);
    (p / (1.0 - p)).ln()
}

/// Largest merged map [`merge_maps`] builds (cells): 64 M, a 400 m x 400 m floor at 5 cm
/// (64 MB). A union larger than this comes from a map far from the others (a bad origin),
/// not from a building.
pub const MAX_MERGED_CELLS: usize = 64_000_000;

/// The union of the layers' bounds, snapped to the first layer's lattice: (origin x,
/// origin y, width, height) in cells, as counts in f64 (so that an absurd union can be
/// refused before it is allocated). Layers must be valid and share the first's resolution.
pub fn union_extent(layers: &[MapLayer<'_>]) -> Option<(f64, f64, f64, f64)> {
    let first = layers.first()?;
    let res = first.resolution;
    let (mut x0, mut y0) = (f64::INFINITY, f64::INFINITY);
    let (mut x1, mut y1) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for l in layers {
        x0 = x0.min(l.origin.0);
        y0 = y0.min(l.origin.1);
        x1 = x1.max(l.origin.0 + l.width as f64 * res);
        y1 = y1.max(l.origin.1 + l.height as f64 * res);
    }
    // Snap the union to the first layer's cell lattice so that its cells map one to one.
    let snap = |v: f64, o: f64| o + ((v - o) / res).floor() * res;
    let (ox, oy) = (
        snap(x0 + 1e-9, first.origin.0),
        snap(y0 + 1e-9, first.origin.1),
    );
    let width = ((x1 - ox) / res - 1e-9).ceil().max(1.0);
    let height = ((y1 - oy) / res - 1e-9).ceil().max(1.0);
    Some((ox, oy, width, height))
}

/// Merges `layers` over the union of their bounds at the first layer's resolution (all must
/// share it within 1e-6 m), refusing a union of more than [`MAX_MERGED_CELLS`] cells.
/// Errors name the bad layer.
pub fn merge_maps(layers: &[MapLayer<'_>]) -> Result<MergedMap> {
    merge_maps_within(layers, MAX_MERGED_CELLS)
}

/// [`merge_maps`] with a bound of `max_cells` on the merged map.
pub fn merge_maps_within(layers: &[MapLayer<'_>], max_cells: usize) -> Result<MergedMap> {
    let first = layers
        .first()
        .ok_or_else(|| bad("no map to merge".into()))?;
    for (i, l) in layers.iter().enumerate() {
        l.validate().map_err(|e| match e {
            SlamError::BadMap(r) => bad(format!("map {i}: {r}")),
            e => e,
        })?;
        if (l.resolution - first.resolution).abs() > 1e-6 {
            return Err(bad(format!(
                "map {i}: resolution {} differs from {}",
                l.resolution, first.resolution
            )));
        }
    }
    let res = first.resolution;
    let (ox, oy, w, h) = union_extent(layers).expect("at least one layer");
    if w * h > max_cells as f64 || !(w * h).is_finite() {
        return Err(bad(format!(
            "the union of the maps' bounds is {w:.0} x {h:.0} cells, more than {max_cells}: \
             a map far from the others?"
        )));
    }
    let (width, height) = (w as usize, h as usize);
    let mut data = vec![-1i8; width * height];
    for j in 0..height {
        let y = oy + (j as f64 + 0.5) * res;
        for i in 0..width {
            let x = ox + (i as f64 + 0.5) * res;
            let mut sum = 0.0;
            let mut known = false;
            for l in layers {
                if let Some(v) = l.at(x, y) {
                    if v >= 0 {
                        sum += log_odds(v);
                        known = true;
                    }
                }
            }
            if known {
                let p = 1.0 / (1.0 + (-sum).exp());
                data[j * width + i] = (p * 100.0).round() as i8;
            }
        }
    }
    Ok(MergedMap {
        width,
        height,
        resolution: res,
        origin: (ox, oy),
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer(w: usize, h: usize, origin: (f64, f64), data: &[i8]) -> MapLayer<'_> {
        MapLayer {
            width: w,
            height: h,
            resolution: 0.5,
            origin,
            data,
        }
    }

    #[test]
    fn one_map_merges_to_itself() {
        let d = [-1, 0, 100, 30, 70, 50];
        let m = merge_maps(&[layer(3, 2, (1.0, -1.0), &d)]).unwrap();
        assert_eq!((m.width, m.height, m.origin), (3, 2, (1.0, -1.0)));
        // Clamped to [2, 98] by the log-odds floor.
        assert_eq!(m.data, vec![-1, 2, 98, 30, 70, 50]);
    }

    #[test]
    fn two_offset_maps_cover_the_union_and_fuse_the_overlap() {
        // Map A: 2 x 1 at x in [0, 1); map B: 2 x 1 at x in [0.5, 1.5), one cell overlap.
        let a = [20, 80];
        let b = [80, 0];
        let m = merge_maps(&[layer(2, 1, (0.0, 0.0), &a), layer(2, 1, (0.5, 0.0), &b)]).unwrap();
        assert_eq!((m.width, m.height, m.origin), (3, 1, (0.0, 0.0)));
        assert_eq!(m.data[0], 20);
        // 80 % twice: odds 4 x 4 = 16, p = 16/17.
        assert_eq!(m.data[1], (100.0 * 16.0 / 17.0_f64).round() as i8);
        assert_eq!(m.data[2], 2);
        // Disagreement 20 % vs 80 % cancels to 50 %.
        let c = [80];
        let d = [20];
        let m = merge_maps(&[layer(1, 1, (0.0, 0.0), &c), layer(1, 1, (0.0, 0.0), &d)]).unwrap();
        assert_eq!(m.data, vec![50]);
        // Unknown in one map leaves the other's value.
        let e = [-1];
        let m = merge_maps(&[layer(1, 1, (0.0, 0.0), &c), layer(1, 1, (0.0, 0.0), &e)]).unwrap();
        assert_eq!(m.data, vec![80]);
    }

    #[test]
    fn disjoint_maps_leave_unknown_between_them() {
        let a = [0];
        let b = [100];
        let m = merge_maps(&[layer(1, 1, (0.0, 0.0), &a), layer(1, 1, (1.5, 1.0), &b)]).unwrap();
        assert_eq!((m.width, m.height), (4, 3));
        assert_eq!(m.data.iter().filter(|&&v| v >= 0).count(), 2);
        assert_eq!(m.data[0], 2);
        assert_eq!(m.data[2 * 4 + 3], 98);
    }

    #[test]
    fn bad_maps_are_refused_by_index() {
        let d = [0, 0];
        let bad_len = layer(3, 1, (0.0, 0.0), &d);
        let e = merge_maps(&[layer(2, 1, (0.0, 0.0), &d), bad_len]).unwrap_err();
        assert_eq!(e.to_string(), "bad map: map 1: 2 cells for 3 x 1");
        assert!(merge_maps(&[]).is_err());
        // A valid 1 x 1 map 10 km away (at 0.5 m: 20000 x 20000 cells): refused before
        // anything is allocated.
        let one = [50i8];
        let far = merge_maps(&[
            layer(2, 1, (0.0, 0.0), &d),
            layer(1, 1, (10_000.0, 10_000.0), &one),
        ])
        .unwrap_err()
        .to_string();
        assert!(far.contains("more than 64000000"), "{far}");
        assert!(merge_maps_within(&[layer(2, 1, (0.0, 0.0), &d)], 1).is_err());
        assert!(merge_maps_within(&[layer(2, 1, (0.0, 0.0), &d)], 2).is_ok());
        let v = [101, 0];
        assert!(merge_maps(&[layer(2, 1, (0.0, 0.0), &v)]).is_err());
        let mut other = layer(2, 1, (0.0, 0.0), &d);
        other.resolution = 0.05;
        assert!(merge_maps(&[layer(2, 1, (0.0, 0.0), &d), other]).is_err());
        let mut nan = layer(2, 1, (0.0, 0.0), &d);
        nan.origin.0 = f64::NAN;
        assert!(merge_maps(&[nan]).is_err());
    }
}
