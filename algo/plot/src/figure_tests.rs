use super::*;
use crate::ecdf;

const RED: [u8; 3] = [255, 0, 0];

fn count(img: &RgbImage, c: [u8; 3]) -> usize {
    img.pixels().filter(|p| p.0 == c).count()
}

fn fixed(series: Vec<Series>) -> Figure {
    Figure {
        x_range: Some((0.0, 10.0)),
        y_range: Some((0.0, 10.0)),
        ..Figure::new(series, PlotStyle::default())
    }
}

#[test]
fn a_horizontal_segment_lights_exactly_its_pixels() {
    let fig = fixed(vec![Series::new(vec![(2.0, 5.0), (8.0, 5.0)], RED, 1)]);
    let lay = fig.layout().unwrap();
    let img = fig.render().unwrap();
    let (a, b) = (lay.to_px((2.0, 5.0)), lay.to_px((8.0, 5.0)));
    let row = a.1.round() as u32;
    let (x0, x1) = (a.0.round() as u32, b.0.round() as u32);
    assert!(x1 - x0 > 400, "{x0}..{x1}");
    for (x, y, p) in img.enumerate_pixels() {
        let expected = y == row && (x0..=x1).contains(&x);
        assert_eq!(p.0 == RED, expected, "pixel ({x}, {y})");
    }
}

#[test]
fn a_diagonal_stays_on_its_line_and_is_connected() {
    let fig = fixed(vec![Series::new(vec![(1.0, 1.0), (9.0, 7.0)], RED, 1)]);
    let lay = fig.layout().unwrap();
    let img = fig.render().unwrap();
    let (a, b) = (lay.to_px((1.0, 1.0)), lay.to_px((9.0, 7.0)));
    let mut cols = std::collections::BTreeMap::new();
    for (x, y, p) in img.enumerate_pixels() {
        if p.0 == RED {
            // Distance to the ideal line below one pixel.
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let d = ((x as f64 - a.0) * dy - (y as f64 - a.1) * dx).abs() / dx.hypot(dy);
            assert!(d < 1.0, "({x}, {y}) is {d} px off");
            cols.entry(x).or_insert(y);
        }
    }
    // One pixel per column from end to end (the x span is the longer one).
    let (c0, c1) = (a.0.round() as u32, b.0.round() as u32);
    assert_eq!(cols.len() as u32, c1 - c0 + 1);
    assert_eq!(count(&img, RED) as u32, c1 - c0 + 1);
}

#[test]
fn draws_lines_in_their_colour_inside_the_frame() {
    let s = Series::new(vec![(0.0, 0.0), (1.0, 1.0)], RED, 2);
    let fig = Figure::new(vec![s.clone()], PlotStyle::default());
    let r = fig.layout().unwrap().plot;
    let img = render(&[s], PlotStyle::default()).unwrap();
    assert!(count(&img, RED) > 500);
    for (x, y, p) in img.enumerate_pixels() {
        if p.0 == RED {
            let (x, y) = (x as f64, y as f64);
            assert!(
                x >= r.left - 2.0 && x <= r.right + 2.0 && y >= r.top - 2.0 && y <= r.bottom + 2.0
            );
        }
    }
}

#[test]
fn lines_outside_a_fixed_range_are_clipped() {
    let fig = fixed(vec![Series::new(vec![(-50.0, 5.0), (50.0, 5.0)], RED, 1)]);
    let r = fig.layout().unwrap().plot;
    let img = fig.render().unwrap();
    let n = count(&img, RED) as f64;
    // Every column strictly between the frame's sides (the frame is drawn over the ends).
    assert_eq!(n, r.right - r.left - 1.0);
    let far = fixed(vec![Series::new(vec![(20.0, 20.0), (30.0, 40.0)], RED, 1)]);
    assert_eq!(count(&far.render().unwrap(), RED), 0);
}

#[test]
fn a_rendered_cdf_rises_monotonically() {
    let samples: Vec<f64> = (1..=500u64)
        .map(|k| (((k * 37) % 101) as f64 + 1.0) * 1e-4)
        .collect();
    let fig = Figure {
        x_scale: Scale::Log10,
        y_range: Some((0.0, 1.0)),
        ..Figure::new(
            vec![Series::new(ecdf(&samples).unwrap(), RED, 1)],
            PlotStyle::default(),
        )
    };
    let img = fig.render().unwrap();
    // The highest red pixel of each column never moves down as x grows.
    let mut last = u32::MAX;
    let mut columns = 0;
    for x in 0..img.width() {
        if let Some(y) = (0..img.height()).find(|&y| img.get_pixel(x, y).0 == RED) {
            assert!(y <= last, "column {x}: {y} below {last}");
            last = y;
            columns += 1;
        }
    }
    assert!(columns > 500, "{columns}");
}

#[test]
fn log_axis_places_decades_proportionally() {
    let fig = Figure {
        x_scale: Scale::Log10,
        x_range: Some((1e-3, 1e-1)),
        ..Figure::new(
            vec![Series::new(vec![(1e-3, 0.0), (1e-1, 1.0)], RED, 1)],
            PlotStyle::default(),
        )
    };
    let lay = fig.layout().unwrap();
    let (l, m, r) = (
        lay.to_px((1e-3, 0.0)).0,
        lay.to_px((1e-2, 0.0)).0,
        lay.to_px((1e-1, 0.0)).0,
    );
    assert!((l - lay.plot.left).abs() < 1e-9 && (r - lay.plot.right).abs() < 1e-9);
    assert!((m - (l + r) / 2.0).abs() < 1e-9);
    let labels: Vec<_> = lay.x_ticks.iter().filter_map(|t| t.label.clone()).collect();
    assert_eq!(
        labels,
        ["1e-3", "2e-3", "5e-3", "0.01", "0.02", "0.05", "0.1"]
    );
}

#[test]
fn legend_shows_every_labelled_colour_beside_the_plot() {
    let colours = [
        [0, 114, 178],
        [213, 94, 0],
        [0, 158, 115],
        [204, 121, 167],
        [0, 0, 0],
    ];
    let series: Vec<Series> = colours
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            Series::new(vec![(0.0, k as f64), (1.0, k as f64 + 1.0)], c, 2)
                .labelled(format!("S{k}"))
        })
        .collect();
    let fig = Figure::new(series, PlotStyle::default());
    let lay = fig.layout().unwrap();
    let img = fig.render().unwrap();
    let right = lay.plot.right as u32 + 3;
    for c in colours {
        let n = img
            .enumerate_pixels()
            .filter(|(x, _, p)| *x > right && p.0 == c)
            .count();
        assert!(
            n >= (SWATCH_W * 8) as usize,
            "colour {c:?}: {n} legend pixels"
        );
    }
    // Labels are written in ink next to the swatches.
    let ink = img
        .enumerate_pixels()
        .filter(|(x, _, p)| *x > right && p.0 == INK)
        .count();
    assert!(ink > 5 * 10, "{ink}");
    // Without labels there is no legend: nothing right of the frame but tick text.
    let bare = Figure::new(
        fig.series
            .iter()
            .map(|s| Series {
                label: String::new(),
                ..s.clone()
            })
            .collect(),
        PlotStyle::default(),
    );
    let lay = bare.layout().unwrap();
    let img = bare.render().unwrap();
    let coloured = img
        .enumerate_pixels()
        .filter(|(x, _, p)| *x > lay.plot.right as u32 + 3 && colours.contains(&p.0))
        .count();
    assert_eq!(coloured, 0);
}

#[test]
fn reference_lines_are_dashed_and_labelled() {
    let grey = [100, 100, 255];
    let fig = Figure {
        ref_lines: vec![RefLine {
            y: 5.0,
            label: "P50".into(),
            color: grey,
        }],
        ..fixed(vec![Series::new(vec![(0.0, 0.0), (1.0, 1.0)], RED, 1)])
    };
    let lay = fig.layout().unwrap();
    let img = fig.render().unwrap();
    let row = lay.to_px((0.0, 5.0)).1.round() as u32;
    let on = (lay.plot.left as u32..=lay.plot.right as u32)
        .filter(|&x| img.get_pixel(x, row).0 == grey)
        .count() as f64;
    let width = lay.plot.right - lay.plot.left;
    assert!((on / width - 0.6).abs() < 0.05, "{on} of {width}");
    // The label sits above the line.
    let above = img
        .enumerate_pixels()
        .filter(|(_, y, p)| *y < row && p.0 == grey)
        .count();
    assert!(above > 10, "{above}");
}

#[test]
fn titles_are_written_in_the_margins() {
    let fig = Figure {
        title: "Title".into(),
        x_label: "time s".into(),
        y_label: "share %".into(),
        ..fixed(vec![Series::new(vec![(0.0, 0.0), (1.0, 1.0)], RED, 1)])
    };
    let lay = fig.layout().unwrap();
    let img = fig.render().unwrap();
    let ink_in = |f: &dyn Fn(u32, u32) -> bool| {
        img.enumerate_pixels()
            .filter(|(x, y, p)| f(*x, *y) && p.0 == INK)
            .count()
    };
    assert!(ink_in(&|_, y| (y as f64) < lay.plot.top - 2.0) > 20);
    assert!(ink_in(&|_, y| (y as f64) > lay.plot.bottom + 24.0) > 20);
    assert!(ink_in(&|x, _| x < 20) > 20);
    // The y title takes room: the plot starts further right than without it.
    let plain = fixed(vec![Series::new(vec![(0.0, 0.0), (1.0, 1.0)], RED, 1)]);
    assert!(plain.layout().unwrap().plot.left < lay.plot.left);
}

#[test]
fn equal_aspect_gives_square_pixels() {
    let style = PlotStyle {
        width: 800,
        height: 500,
        equal_aspect: true,
    };
    let fig = Figure::new(
        vec![Series::new(vec![(0.0, 0.0), (4.0, 1.0)], RED, 1)],
        style,
    );
    let lay = fig.layout().unwrap();
    let a = lay.to_px((0.0, 0.0));
    let b = lay.to_px((1.0, 1.0));
    assert!(((b.0 - a.0) - (a.1 - b.1)).abs() < 1e-9, "{a:?} {b:?}");
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let ok = Series::new(vec![(0.0, 0.0), (1.0, 1.0)], RED, 1);
    let style = PlotStyle::default();
    assert!(matches!(render(&[], style), Err(PlotError::NoSeries)));
    assert!(matches!(
        render(&[ok.clone(), Series::new(vec![], RED, 1)], style),
        Err(PlotError::EmptySeries { series: 1 })
    ));
    let nan = Series::new(vec![(0.0, 0.0), (1.0, f64::NAN)], RED, 1);
    assert!(matches!(
        render(&[nan], style),
        Err(PlotError::NonFinitePoint {
            series: 0,
            index: 1
        })
    ));
    let inf = Series::new(vec![(f64::INFINITY, 0.0)], RED, 1);
    assert!(matches!(
        render(&[inf], style),
        Err(PlotError::NonFinitePoint {
            series: 0,
            index: 0
        })
    ));
    for (w, h) in [(0, 600), (900, 0), (0, 0), (100, 100), (50, 600)] {
        let s = PlotStyle {
            width: w,
            height: h,
            equal_aspect: false,
        };
        assert!(
            matches!(
                render(std::slice::from_ref(&ok), s),
                Err(PlotError::InvalidSize { .. })
            ),
            "{w} x {h}"
        );
    }
    let thick = Series {
        thickness: 0,
        ..ok.clone()
    };
    assert!(
        matches!(render(&[thick], style), Err(PlotError::InvalidParameter { name, .. }) if name == "series[0].thickness")
    );
    let log = |s: Series| {
        Figure {
            x_scale: Scale::Log10,
            ..Figure::new(vec![s], style)
        }
        .render()
    };
    assert!(matches!(
        log(ok.clone()),
        Err(PlotError::NonPositiveOnLogAxis {
            series: 0,
            index: 0,
            ..
        })
    ));
    let base = Figure::new(vec![ok.clone()], style);
    let bad = [
        Figure {
            x_range: Some((1.0, 1.0)),
            ..base.clone()
        },
        Figure {
            y_range: Some((0.0, f64::NAN)),
            ..base.clone()
        },
        Figure {
            x_scale: Scale::Log10,
            x_range: Some((0.0, 1.0)),
            series: vec![Series::new(vec![(1.0, 1.0)], RED, 1)],
            ..base.clone()
        },
        Figure {
            ref_lines: vec![RefLine {
                y: f64::NAN,
                label: String::new(),
                color: RED,
            }],
            ..base.clone()
        },
        Figure {
            x_scale: Scale::Log10,
            style: PlotStyle {
                equal_aspect: true,
                ..style
            },
            series: vec![Series::new(vec![(1.0, 1.0)], RED, 1)],
            ..base.clone()
        },
    ];
    for f in bad {
        assert!(
            matches!(f.render(), Err(PlotError::InvalidParameter { .. })),
            "{f:?}"
        );
    }
    let huge = Series::new(vec![(-1e308, 0.0), (1e308, 1.0)], RED, 1);
    assert!(matches!(
        render(&[huge], style),
        Err(PlotError::InvalidParameter { .. })
    ));
    // A single point, or a constant series, is fine.
    assert!(render(&[Series::new(vec![(3.0, 3.0)], RED, 3)], style).is_ok());
    assert!(render(&[Series::new(vec![(0.0, 2.0), (5.0, 2.0)], RED, 1)], style).is_ok());
}

#[test]
fn save_writes_a_readable_png_and_reports_bad_paths() {
    let dir = std::env::temp_dir().join(format!("multibot-plot-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("a.png");
    let s = Series::new(vec![(0.0, 0.0), (1.0, 1.0)], RED, 2).labelled("A-opt");
    line_plot(std::slice::from_ref(&s), PlotStyle::default(), &path).unwrap();
    let back = image::open(&path).unwrap().to_rgb8();
    assert_eq!(
        back,
        render(std::slice::from_ref(&s), PlotStyle::default()).unwrap()
    );
    let missing = dir.join("no/such/dir/a.png");
    assert!(matches!(
        line_plot(&[s], PlotStyle::default(), &missing),
        Err(PlotError::Write { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}
