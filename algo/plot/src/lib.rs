//! Font-free PNG line plots (ROS-free): every pixel is drawn by hand on an RGB buffer and
//! the `image` crate only encodes the PNG, so plots need no system fonts or C libraries.
//!
//! * [`Figure`]: several [`Series`] with a legend (colour swatches and labels in a built-in
//!   3x5 pixel font), title and axis titles, linear or log10 x ([`Scale`]), dashed
//!   horizontal [`RefLine`]s, automatic (padded) or fixed ranges, 1-2-5 grid lines.
//! * [`line_plot`] / [`render`]: the short form (series and a [`PlotStyle`]).
//! * [`ecdf`]: an empirical CDF as a step polyline.
//!
//! Bad input (no series, an empty series, NaN points, x <= 0 on a log axis, a zero or
//! too small image) is a [`PlotError`], never a panic.

#![warn(missing_docs)]

mod axis;
mod canvas;
pub mod cdf;
mod draw;
pub mod error;
pub mod figure;
mod font;

pub use cdf::ecdf;
pub use error::PlotError;
pub use figure::{line_plot, render, Figure, LegendPlace, PlotStyle, RefLine, Scale, Series};
