//! The paper's tracking paths, read with the paper's units as metres (scale 1:1): each
//! fits a 20 m x 20 m world.
//!
//! * line `y = x + 1`, x in [0, 12] m (17 m long, inside [0, 12] x [1, 13]);
//! * sinusoid `y = -6 sin(x/3 + pi)`, x in [0, 6 pi] m (one period, ~30 m long, inside
//!   [0, 18.9] x [-6, 6]; tightest bend radius 1.5 m);
//! * sinusoid `y = -6 cos(x/6 + pi)`, x in [0, 6 pi] m (half a period, ~23 m long, inside
//!   [0, 18.9] x [-6, 6]; tightest bend radius 6 m).

use std::f64::consts::PI;

/// One of the paper's tracking tasks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PaperPath {
    /// `y = x + 1`.
    Line,
    /// `y = -6 sin(x/3 + pi)`.
    Sine,
    /// `y = -6 cos(x/6 + pi)`.
    Cosine,
}

impl PaperPath {
    /// All tasks in table order.
    pub const ALL: [PaperPath; 3] = [PaperPath::Line, PaperPath::Sine, PaperPath::Cosine];

    /// Short name for tables and file names.
    pub fn name(self) -> &'static str {
        match self {
            PaperPath::Line => "line",
            PaperPath::Sine => "sine",
            PaperPath::Cosine => "cosine",
        }
    }

    /// The equation, for captions.
    pub fn equation(self) -> &'static str {
        match self {
            PaperPath::Line => "y = x + 1",
            PaperPath::Sine => "y = -6 sin(x/3 + pi)",
            PaperPath::Cosine => "y = -6 cos(x/6 + pi)",
        }
    }

    /// y (m) at x (m).
    pub fn y(self, x: f64) -> f64 {
        match self {
            PaperPath::Line => x + 1.0,
            PaperPath::Sine => -6.0 * (x / 3.0 + PI).sin(),
            PaperPath::Cosine => -6.0 * (x / 6.0 + PI).cos(),
        }
    }

    /// The x interval (m).
    pub fn x_range(self) -> (f64, f64) {
        match self {
            PaperPath::Line => (0.0, 12.0),
            PaperPath::Sine | PaperPath::Cosine => (0.0, 6.0 * PI),
        }
    }

    /// The path sampled every `dx` metres of x (the last sample at the end of the range).
    pub fn points(self, dx: f64) -> Vec<(f64, f64)> {
        let (x0, x1) = self.x_range();
        let n = ((x1 - x0) / dx.max(1e-3)).ceil().max(1.0) as usize;
        (0..=n)
            .map(|i| {
                let x = x0 + (x1 - x0) * i as f64 / n as f64;
                (x, self.y(x))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_fit_a_20_m_world_and_follow_their_equations() {
        for p in PaperPath::ALL {
            let pts = p.points(0.05);
            let (xmin, xmax, ymin, ymax) = pts.iter().fold(
                (
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                ),
                |a, q| (a.0.min(q.0), a.1.max(q.0), a.2.min(q.1), a.3.max(q.1)),
            );
            assert!(xmax - xmin <= 20.0 && ymax - ymin <= 20.0, "{}", p.name());
            assert!(pts.iter().all(|q| (q.1 - p.y(q.0)).abs() < 1e-12));
        }
        assert!((PaperPath::Sine.y(0.0)).abs() < 1e-12);
        assert!((PaperPath::Cosine.y(0.0) - 6.0).abs() < 1e-12);
        assert_eq!(PaperPath::Line.points(1.0).len(), 13);
    }
}
