//! Axis ranges and ticks: 1-2-5 steps on linear axes, decades (with 2 and 5 between them
//! when they fit) on log10 axes, and the tick labels in the built-in font's characters.

/// One tick of an axis, in axis units (log10 of the data on a log axis).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tick {
    /// Position (axis units).
    pub at: f64,
    /// Label; `None` for an unlabelled minor grid line.
    pub label: Option<String>,
    /// Drawn in the axis colour (the zero line of a linear axis).
    pub zero: bool,
}

/// A 1-2-5 step giving about `target` intervals over `span`.
pub(crate) fn nice_step(span: f64, target: f64) -> f64 {
    let raw = (span / target).max(1e-300);
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// `v` printed with as many decimals as `step` needs; `-0.0001` at step 0.1 is "0".
pub(crate) fn label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

/// Label of `m * 10^d` on a log axis: plain for 0.01 .. 10000, else `me-d` ("2e-3").
pub(crate) fn log_label(m: u32, d: i32) -> String {
    if (-2..=4).contains(&d) {
        let decimals = (-d).max(0) as usize;
        format!("{:.decimals$}", m as f64 * 10f64.powi(d))
    } else {
        format!("{m}e{d}")
    }
}

/// Ticks of a linear axis over `[lo, hi]`, about `target` intervals.
pub(crate) fn linear_ticks(lo: f64, hi: f64, target: f64) -> Vec<Tick> {
    let step = nice_step(hi - lo, target);
    let (k0, k1) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
    (k0..=k1)
        .map(|k| {
            let at = k as f64 * step;
            Tick {
                at,
                label: Some(label(at, step)),
                zero: k == 0,
            }
        })
        .collect()
}

/// Ticks of a log10 axis over `[lo, hi]` (log10 units): a line at every `m * 10^d`,
/// labels on decades, also on 2 and 5 when the axis spans at most 2.5 decades, on every
/// line below 0.7 decades; axes narrower than two lines get linear 1-2-5 ticks in data
/// units instead.
pub(crate) fn log_ticks(lo: f64, hi: f64) -> Vec<Tick> {
    let span = hi - lo;
    let every = (span / 8.0).ceil().max(1.0) as i32;
    let mut ticks = vec![];
    for d in lo.floor() as i32..=hi.ceil() as i32 {
        for m in 1..=9u32 {
            let at = d as f64 + (m as f64).log10();
            if at < lo - 1e-12 || at > hi + 1e-12 {
                continue;
            }
            let labelled = (m == 1 && d.rem_euclid(every) == 0)
                || (span <= 2.5 && (m == 2 || m == 5))
                || span <= 0.7;
            if m != 1 && span > 4.0 {
                continue; // minor lines would crowd
            }
            ticks.push(Tick {
                at,
                label: labelled.then(|| log_label(m, d)),
                zero: false,
            });
        }
    }
    if ticks.iter().filter(|t| t.label.is_some()).count() < 2 {
        let (a, b) = (10f64.powf(lo), 10f64.powf(hi));
        let step = nice_step(b - a, 4.0);
        let (k0, k1) = ((a / step).ceil() as i64, (b / step).floor() as i64);
        return (k0..=k1)
            .filter(|&k| k > 0)
            .map(|k| Tick {
                at: (k as f64 * step).log10(),
                label: Some(label(k as f64 * step, step)),
                zero: false,
            })
            .collect();
    }
    ticks
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(t: &[Tick]) -> Vec<String> {
        t.iter().filter_map(|t| t.label.clone()).collect()
    }

    #[test]
    fn linear_known_answers() {
        assert_eq!(nice_step(10.0, 5.0), 2.0);
        assert_eq!(nice_step(0.7, 7.0), 0.1);
        assert_eq!(nice_step(180.0, 8.0), 20.0);
        assert_eq!(label(-0.0001, 0.1), "0");
        assert_eq!(label(2.5, 0.5), "2.5");
        let t = linear_ticks(-0.05, 1.05, 6.0);
        assert_eq!(labels(&t), ["0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        assert!(t[0].zero && !t[1].zero);
    }

    #[test]
    fn log_known_answers() {
        assert_eq!(log_label(2, -3), "2e-3");
        assert_eq!(log_label(5, -2), "0.05");
        assert_eq!(log_label(1, 0), "1");
        assert_eq!(log_label(2, 1), "20");
        // 4e-4 .. 1.2e-2: 1.5 decades, decades and 2, 5 labelled.
        let t = log_ticks(4e-4f64.log10(), 1.2e-2f64.log10());
        assert_eq!(
            labels(&t),
            ["5e-4", "1e-3", "2e-3", "5e-3", "0.01"],
            "{t:?}"
        );
        assert_eq!(t.len(), 6 + 9 + 1); // 4e-4 ..9e-4, 1e-3 .. 9e-3, 1e-2
        for w in t.windows(2) {
            assert!(w[1].at > w[0].at);
        }
        // Six decades: decades only, no minor lines.
        let t = log_ticks(-6.0, 0.0);
        assert_eq!(labels(&t).len(), 7);
        assert_eq!(t.len(), 7);
        // Narrow: 2.1e-3 .. 2.9e-3 has no log tick pair; linear ones in data units.
        let t = log_ticks(2.1e-3f64.log10(), 2.9e-3f64.log10());
        assert_eq!(
            labels(&t),
            ["0.0022", "0.0024", "0.0026", "0.0028"],
            "{t:?}"
        );
    }
}
