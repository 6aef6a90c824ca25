//! The bench's PNG figures (`multibot_bench::plot`): empirical CDFs of the uncertainties on
//! a log10 x axis with P50/P75/P95 reference lines, and explored share against sim time.

use multibot_bench::plot::{ecdf, Figure, Legend, PlotError, RefLine, Scale, Series};

/// Colour per strategy in bench order (SH, A-opt, D-opt, E-opt, NF): Okabe-Ito blue,
/// vermillion, bluish green, reddish purple, and black (distinct for colour-blind readers).
pub const COLOURS: [[u8; 3]; 5] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [204, 121, 167],
    [0, 0, 0],
];

/// The colour of strategy `index` (cycling past the palette).
pub fn colour(index: usize) -> [u8; 3] {
    COLOURS[index % COLOURS.len()]
}

/// One labelled curve's input.
pub struct Curve<T> {
    /// Legend label.
    pub label: String,
    /// Line colour.
    pub color: [u8; 3],
    /// Samples (CDF) or points (time series).
    pub data: Vec<T>,
}

/// Dashed grey lines at the percentiles the tables report.
fn percentile_lines() -> Vec<RefLine> {
    [0.5, 0.75, 0.95]
        .iter()
        .map(|&q| RefLine {
            y: q,
            label: format!("P{:.0}", 100.0 * q),
            colour: [140, 140, 140],
        })
        .collect()
}

/// Empirical CDFs of `curves` (one per strategy) on a log10 x axis over the range of the
/// pooled samples; y from 0 to 1 with P50/P75/P95 lines. Samples <= 0 (a log axis cannot
/// show them) count in the CDF, whose curve then starts at their share. Curves without
/// samples are left out; `NoSeries` when none has any.
pub fn cdf_figure(title: &str, x_label: &str, curves: &[Curve<f64>]) -> Result<Figure, PlotError> {
    let mut series = vec![];
    for c in curves.iter().filter(|c| !c.data.is_empty()) {
        let points: Vec<(f64, f64)> = ecdf(&c.data)?.into_iter().filter(|p| p.0 > 0.0).collect();
        if !points.is_empty() {
            series.push(Series::new(points, c.color, 2).labelled(c.label.clone()));
        }
    }
    Ok(Figure {
        title: title.to_string(),
        x_label: x_label.to_string(),
        y_label: "fraction of scans ≤ x (empirical CDF)".into(),
        x_scale: Scale::Log10,
        y_range: Some((0.0, 1.0)),
        ref_lines: percentile_lines(),
        legend: Legend::UpperLeft,
        ..Figure::new(series)
    })
}

/// Explored share (%) against sim time, one curve per strategy, x from 0 to `budget`.
pub fn explored_figure(title: &str, budget: f64, curves: &[Curve<(f64, f64)>]) -> Figure {
    let series = curves
        .iter()
        .filter(|c| !c.data.is_empty())
        .map(|c| {
            let pts = c.data.iter().map(|&(t, v)| (t, 100.0 * v)).collect();
            Series::new(pts, c.color, 2).labelled(c.label.clone())
        })
        .collect();
    Figure {
        title: title.to_string(),
        x_label: "simulated time (s)".into(),
        y_label: "explored share (%, mean over starts)".into(),
        x_range: Some((0.0, budget)),
        y_range: Some((0.0, 100.0)),
        legend: Legend::UpperLeft,
        ..Figure::new(series)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_carry_every_strategy_in_its_colour() {
        let curves: Vec<Curve<f64>> = (0..5)
            .map(|k| Curve {
                label: format!("S{k}"),
                color: colour(k),
                data: (1..=50).map(|i| (i + 10 * k) as f64 * 1e-4).collect(),
            })
            .collect();
        let fig = cdf_figure("t", "x", &curves).unwrap();
        assert_eq!(fig.series.len(), 5);
        assert_eq!(fig.x_scale, Scale::Log10);
        let img = fig.render().unwrap();
        for k in 0..5 {
            assert!(
                img.chunks_exact(3).filter(|p| p == &colour(k)).count() > 200,
                "{k}"
            );
        }
        // A strategy without samples is left out, not an error; none at all is.
        let mut some = curves;
        some[2].data.clear();
        assert_eq!(cdf_figure("t", "x", &some).unwrap().series.len(), 4);
        let empty: Vec<Curve<f64>> = vec![];
        assert!(matches!(
            cdf_figure("t", "x", &empty).unwrap().render(),
            Err(PlotError::NoSeries)
        ));
        // Zeros count in the CDF but are not drawn: the curve starts at their share.
        let zeros = [Curve {
            label: "z".into(),
            color: colour(0),
            data: vec![0.0, 0.0, 1.0, 2.0],
        }];
        let fig = cdf_figure("t", "x", &zeros).unwrap();
        assert_eq!(
            fig.series[0].points,
            vec![(1.0, 0.5), (1.0, 0.75), (2.0, 0.75), (2.0, 1.0)]
        );
        assert!(fig.render().is_ok());
        let only_zeros = [Curve {
            label: "z".into(),
            color: colour(0),
            data: vec![0.0],
        }];
        assert!(cdf_figure("t", "x", &only_zeros).unwrap().series.is_empty());
        // NaN samples are refused.
        let bad = [Curve {
            label: "x".into(),
            color: colour(0),
            data: vec![f64::NAN],
        }];
        assert!(cdf_figure("t", "x", &bad).is_err());
    }

    #[test]
    fn explored_is_in_percent() {
        let c = [Curve {
            label: "SH".into(),
            color: colour(0),
            data: vec![(0.0, 0.1), (60.0, 0.5)],
        }];
        let fig = explored_figure("t", 60.0, &c);
        assert_eq!(fig.series[0].points, vec![(0.0, 10.0), (60.0, 50.0)]);
        assert!(fig.render().is_ok());
    }
}
