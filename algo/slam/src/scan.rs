//! Laser scans as point clouds: beam geometry (REP-117 ranges: +inf = no return, NaN =
//! invalid), validation, conversion to points in the base frame, thinning.

use nalgebra::Point2;

use crate::error::{Result, SlamError};
use crate::se2::Se2;

/// Beam geometry of a scan (`sensor_msgs/LaserScan` fields, radians and metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanGeometry {
    /// Angle of the first beam (rad, laser frame).
    pub angle_min: f64,
    /// Angle between beams (rad, non-zero).
    pub angle_increment: f64,
    /// Readings at or beyond this are no return (m).
    pub range_max: f64,
    /// Readings below this are invalid (m).
    pub range_min: f64,
}

impl ScanGeometry {
    /// Rejects non-finite or impossible geometry.
    pub fn validate(&self) -> Result<()> {
        let ok = self.angle_min.is_finite()
            && self.angle_increment.is_finite()
            && self.angle_increment != 0.0
            && self.range_max.is_finite()
            && self.range_min.is_finite()
            && self.range_min >= 0.0
            && self.range_max > self.range_min;
        if ok {
            Ok(())
        } else {
            Err(SlamError::BadScan(format!(
                "angle_min {} angle_increment {} range [{}, {}]",
                self.angle_min, self.angle_increment, self.range_min, self.range_max
            )))
        }
    }

    /// Angle of beam `k` (rad, laser frame).
    pub fn angle(&self, k: usize) -> f64 {
        self.angle_min + k as f64 * self.angle_increment
    }
}

/// A scan kept by the SLAM: its ranges and geometry (for map rendering) and its thinned
/// points in the base frame (for matching).
#[derive(Debug, Clone, PartialEq)]
pub struct KeyScan {
    /// Raw ranges (m).
    pub ranges: Vec<f32>,
    /// Beam geometry.
    pub geometry: ScanGeometry,
    /// Valid returns in the base frame, thinned to a minimum spacing.
    pub points: Vec<Point2<f64>>,
}

/// The valid returns of `ranges` (finite, within `[range_min, range_max)`) as points in the
/// base frame (`base_from_laser` places the laser).
pub fn scan_points(
    ranges: &[f32],
    geometry: &ScanGeometry,
    base_from_laser: &Se2,
) -> Vec<Point2<f64>> {
    ranges
        .iter()
        .enumerate()
        .filter_map(|(k, &r)| {
            let r = r as f64;
            (r.is_finite() && r >= geometry.range_min && r < geometry.range_max).then(|| {
                let a = geometry.angle(k);
                base_from_laser * Point2::new(r * a.cos(), r * a.sin())
            })
        })
        .collect()
}

/// Keeps points at least `spacing` (m) from the last kept one, in order (a scan-order
/// thinning that evens out the density near the sensor).
pub fn thin(points: &[Point2<f64>], spacing: f64) -> Vec<Point2<f64>> {
    let mut out: Vec<Point2<f64>> = Vec::with_capacity(points.len());
    for p in points {
        if out
            .last()
            .is_none_or(|q: &Point2<f64>| (p - q).norm() >= spacing)
        {
            out.push(*p);
        }
    }
    out
}

/// Transforms points by a pose.
pub fn transform(points: &[Point2<f64>], pose: &Se2) -> Vec<Point2<f64>> {
    points.iter().map(|p| pose * p).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_beams_are_dropped() {
        let g = ScanGeometry {
            angle_min: 0.0,
            angle_increment: std::f64::consts::FRAC_PI_2,
            range_max: 10.0,
            range_min: 0.05,
        };
        let r = [1.0, f32::NAN, f32::INFINITY, 0.01, 2.0, 10.0];
        let p = scan_points(&r, &g, &Se2::identity());
        assert_eq!(p.len(), 2);
        assert!((p[0] - Point2::new(1.0, 0.0)).norm() < 1e-12);
        assert!((p[1] - Point2::new(2.0, 0.0)).norm() < 1e-9); // beam 4: angle 2 pi
        let bad = ScanGeometry {
            angle_increment: 0.0,
            ..g
        };
        assert!(bad.validate().is_err());
        assert!(
            thin(
                &[
                    Point2::new(0.0, 0.0),
                    Point2::new(0.01, 0.0),
                    Point2::new(0.05, 0.0)
                ],
                0.03
            )
            .len()
                == 2
        );
    }
}
