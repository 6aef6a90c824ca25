//! The figures against what they must draw: each series in its colour, text from the bundled
//! font, known answers of the CDF, errors for bad input.

use super::plot::*;

const BLUE: [u8; 3] = [0, 114, 178];
const ORANGE: [u8; 3] = [213, 94, 0];

fn count(buf: &[u8], colour: [u8; 3]) -> usize {
    buf.chunks_exact(3).filter(|p| p == &colour).count()
}

fn ramp(k: f64) -> Vec<(f64, f64)> {
    (0..50).map(|i| (f64::from(i), k * f64::from(i))).collect()
}

#[test]
fn each_series_is_drawn_in_its_colour_and_the_text_in_the_bundled_font() {
    let mut fig = Figure::new(vec![
        Series::new(ramp(1.0), BLUE, 2).labelled("one"),
        Series::new(ramp(2.0), ORANGE, 2).labelled("two"),
    ]);
    let bare = fig.render().unwrap();
    assert_eq!(bare.len(), 900 * 560 * 3);
    assert!(count(&bare, BLUE) > 500 && count(&bare, ORANGE) > 500);
    // Titles add dark (text) pixels: the font is there and draws.
    let dark = |b: &[u8]| {
        b.chunks_exact(3)
            .filter(|p| p.iter().all(|&c| c < 90))
            .count()
    };
    fig.title = "Title with Greek σ and α".into();
    fig.x_label = "time (s)".into();
    fig.y_label = "error (m)".into();
    let titled = fig.render().unwrap();
    assert!(
        dark(&titled) > dark(&bare) + 500,
        "{} vs {}",
        dark(&titled),
        dark(&bare)
    );
    // A series alone, unlabelled: no legend, fewer coloured pixels (no swatch).
    let one = Figure::new(vec![Series::new(ramp(1.0), BLUE, 2)])
        .render()
        .unwrap();
    assert!(count(&one, ORANGE) == 0 && count(&one, BLUE) < count(&bare, BLUE));
}

#[test]
fn a_log_axis_and_reference_lines_draw_and_refuse_what_they_cannot_show() {
    let pts: Vec<(f64, f64)> = (1..=100)
        .map(|i| (f64::from(i) * 1e-4, f64::from(i) / 100.0))
        .collect();
    let mut fig = Figure::new(vec![Series::new(pts, BLUE, 2).labelled("cdf")]);
    fig.x_scale = Scale::Log10;
    fig.y_range = Some((0.0, 1.0));
    fig.ref_lines = vec![RefLine {
        y: 0.5,
        label: "P50".into(),
        colour: ORANGE,
    }];
    let buf = fig.render().unwrap();
    assert!(count(&buf, ORANGE) > 100, "the dashed line");
    fig.series[0].points.push((0.0, 1.0));
    assert!(matches!(
        fig.render(),
        Err(PlotError::NonPositiveOnLogAxis {
            series: 0,
            index: 100,
            ..
        })
    ));
    fig.series[0].points.pop();
    fig.equal_aspect = true;
    assert!(matches!(
        fig.render(),
        Err(PlotError::InvalidParameter { .. })
    ));
}

#[test]
fn equal_aspect_gives_both_axes_the_same_scale() {
    // A 10 x 1 box: with equal aspect, its drawn height is a tenth of its width.
    let rect = vec![(0.0, 0.0), (10.0, 0.0), (10.0, 1.0), (0.0, 1.0), (0.0, 0.0)];
    let mut fig = Figure::new(vec![Series::new(rect, BLUE, 1)]);
    fig.width = 800;
    fig.height = 800;
    fig.equal_aspect = true;
    let buf = fig.render().unwrap();
    let (mut x0, mut x1, mut y0, mut y1) = (usize::MAX, 0, usize::MAX, 0);
    for (i, p) in buf.chunks_exact(3).enumerate() {
        if p == BLUE {
            let (x, y) = (i % 800, i / 800);
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
    }
    let ratio = (x1 - x0) as f64 / (y1 - y0) as f64;
    assert!((ratio - 10.0).abs() < 1.0, "{ratio}");
}

#[test]
fn bad_figures_are_errors_not_panics() {
    assert!(matches!(
        Figure::new(vec![]).render(),
        Err(PlotError::NoSeries)
    ));
    assert!(matches!(
        Figure::new(vec![Series::new(vec![], BLUE, 1)]).render(),
        Err(PlotError::EmptySeries { series: 0 })
    ));
    assert!(matches!(
        Figure::new(vec![Series::new(
            vec![(0.0, 1.0), (f64::NAN, 2.0)],
            BLUE,
            1
        )])
        .render(),
        Err(PlotError::NonFinitePoint {
            series: 0,
            index: 1
        })
    ));
    let mut fig = Figure::new(vec![Series::new(ramp(1.0), BLUE, 1)]);
    fig.x_range = Some((1.0, 1.0));
    assert!(matches!(
        fig.render(),
        Err(PlotError::InvalidParameter { .. })
    ));
    fig.x_range = None;
    fig.width = 10;
    assert!(matches!(
        fig.render(),
        Err(PlotError::InvalidParameter { .. })
    ));
    // One point (a zero span) is widened, not an error.
    assert!(Figure::new(vec![Series::new(vec![(3.0, 3.0)], BLUE, 1)])
        .render()
        .is_ok());
}

#[test]
fn a_figure_is_saved_as_a_png_of_its_size() {
    let dir = std::env::temp_dir().join(format!("multibot-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("f.png");
    Figure::new(vec![Series::new(ramp(1.0), BLUE, 2)])
        .save(&path)
        .unwrap();
    let img = image::open(&path).unwrap();
    assert_eq!((img.width(), img.height()), (900, 560));
    let missing = dir.join("no/such/dir/f.png");
    assert!(matches!(
        Figure::new(vec![Series::new(ramp(1.0), BLUE, 2)]).save(&missing),
        Err(PlotError::Draw { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_empirical_cdf_steps_at_each_distinct_value() {
    assert_eq!(
        ecdf(&[2.0, 1.0, 2.0, 4.0]).unwrap(),
        vec![
            (1.0, 0.0),
            (1.0, 0.25),
            (2.0, 0.25),
            (2.0, 0.75),
            (4.0, 0.75),
            (4.0, 1.0)
        ]
    );
    assert!(matches!(ecdf(&[]), Err(PlotError::NoSamples)));
    assert!(matches!(
        ecdf(&[1.0, f64::INFINITY]),
        Err(PlotError::NonFiniteSample { index: 1 })
    ));
}
