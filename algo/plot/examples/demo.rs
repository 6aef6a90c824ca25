//! Writes `demo.png` (or the path given as the first argument): three labelled CDFs on a
//! log axis with percentile reference lines, and every glyph of the font in the title.

use std::path::PathBuf;

use multibot_plot::{ecdf, Figure, PlotStyle, RefLine, Scale, Series};

fn main() -> Result<(), multibot_plot::PlotError> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("demo.png"));
    let colours = [[0, 114, 178], [213, 94, 0], [0, 158, 115]];
    let series = colours
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            // Deterministic samples spread over a decade, shifted per series.
            let s: Vec<f64> = (1..=400u64)
                .map(|i| 1e-3 * (1.0 + k as f64) * 10f64.powf(((i * 61) % 400) as f64 / 400.0))
                .collect();
            Ok(Series::new(ecdf(&s)?, c, 2).labelled(format!("series {k}")))
        })
        .collect::<Result<Vec<_>, multibot_plot::PlotError>>()?;
    let fig = Figure {
        title: std::env::args().nth(2).unwrap_or_else(|| "ABCDEFGHIJKLMNOPQRSTUVWXYZ abcdefghijklmnopqrstuvwxyz 0123456789 -+=.,:/%()<>^_'*|±?".into()),
        x_label: "uncertainty det(Sigma)^(1/3), log scale".into(),
        y_label: "fraction of scans <= x".into(),
        x_scale: Scale::Log10,
        y_range: Some((0.0, 1.0)),
        ref_lines: [0.5, 0.75, 0.95]
            .iter()
            .map(|&q| RefLine {
                y: q,
                label: format!("P{:.0}", 100.0 * q),
                color: [150, 150, 150],
            })
            .collect(),
        ..Figure::new(series, PlotStyle::default())
    };
    fig.save(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
