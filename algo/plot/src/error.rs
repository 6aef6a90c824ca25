//! The crate's error type.

use std::path::PathBuf;

/// Everything a plot or a CDF can refuse.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The image is too small for the margins and a plot area (or has a zero side).
    #[error(
        "image size {width} x {height} is too small: at least {min_width} x {min_height} needed"
    )]
    InvalidSize {
        /// Requested width (pixels).
        width: u32,
        /// Requested height (pixels).
        height: u32,
        /// Smallest width this figure fits in (pixels).
        min_width: u32,
        /// Smallest height this figure fits in (pixels).
        min_height: u32,
    },
    /// No series at all.
    #[error("nothing to plot: no series")]
    NoSeries,
    /// A series without points.
    #[error("series {series} has no points")]
    EmptySeries {
        /// Index of the series.
        series: usize,
    },
    /// A point with a NaN or infinite coordinate.
    #[error("series {series}: point {index} is not finite")]
    NonFinitePoint {
        /// Index of the series.
        series: usize,
        /// Index of the first bad point.
        index: usize,
    },
    /// A point a logarithmic axis cannot show (x <= 0).
    #[error("series {series}: point {index} has x = {x}, not > 0 as the log axis needs")]
    NonPositiveOnLogAxis {
        /// Index of the series.
        series: usize,
        /// Index of the first bad point.
        index: usize,
        /// The refused coordinate.
        x: f64,
    },
    /// A figure setting is impossible; `name` is its path (e.g. `series[2].thickness`).
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter path.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An empirical CDF of no samples.
    #[error("no samples for the CDF")]
    NoSamples,
    /// A NaN or infinite sample.
    #[error("sample {index} is not finite")]
    NonFiniteSample {
        /// Index of the first bad sample.
        index: usize,
    },
    /// The PNG could not be written.
    #[error("writing {}: {source}", path.display())]
    Write {
        /// Destination.
        path: PathBuf,
        /// The encoder's or the file system's error.
        #[source]
        source: image::ImageError,
    },
}

/// Shorthand for a parameter error.
pub(crate) fn invalid(name: impl Into<String>, reason: impl Into<String>) -> PlotError {
    PlotError::InvalidParameter {
        name: name.into(),
        reason: reason.into(),
    }
}
