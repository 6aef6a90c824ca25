//! Empirical cumulative distribution functions as step polylines.

use crate::error::PlotError;

/// The empirical CDF `F(x) = #{samples <= x} / n` of `samples` as a step polyline ready
/// for a [`Series`](crate::Series): for each distinct value `v` (ascending) the points
/// `(v, F(v-))` and `(v, F(v))`, so vertical risers sit on the samples and the flats
/// between them are horizontal. The first point is `(min, 0)`, the last `(max, 1)`.
///
/// Errors: no samples, or a NaN / infinite sample (its index is named).
pub fn ecdf(samples: &[f64]) -> Result<Vec<(f64, f64)>, PlotError> {
    if samples.is_empty() {
        return Err(PlotError::NoSamples);
    }
    if let Some(index) = samples.iter().position(|v| !v.is_finite()) {
        return Err(PlotError::NonFiniteSample { index });
    }
    let mut sorted = samples.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len() as f64;
    let mut points = Vec::with_capacity(2 * sorted.len());
    let mut below = 0usize;
    let mut i = 0;
    while i < sorted.len() {
        let v = sorted[i];
        let mut j = i;
        while j < sorted.len() && sorted[j] == v {
            j += 1;
        }
        points.push((v, below as f64 / n));
        below = j;
        points.push((v, below as f64 / n));
        i = j;
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_answer_with_ties() {
        let c = ecdf(&[3.0, 1.0, 2.0, 2.0]).unwrap();
        assert_eq!(
            c,
            vec![
                (1.0, 0.0),
                (1.0, 0.25),
                (2.0, 0.25),
                (2.0, 0.75),
                (3.0, 0.75),
                (3.0, 1.0)
            ]
        );
        assert_eq!(ecdf(&[5.0]).unwrap(), vec![(5.0, 0.0), (5.0, 1.0)]);
    }

    #[test]
    fn monotone_from_zero_to_one_and_matches_counts() {
        // A deterministic scrambled sequence with repeats (no RNG needed).
        let samples: Vec<f64> = (0..997u64)
            .map(|k| ((k * 7919) % 211) as f64 * 0.01 - 0.5)
            .collect();
        let c = ecdf(&samples).unwrap();
        assert_eq!(c.first().unwrap().1, 0.0);
        assert_eq!(c.last().unwrap().1, 1.0);
        for w in c.windows(2) {
            assert!(w[1].0 >= w[0].0 && w[1].1 >= w[0].1, "{w:?}");
        }
        // Every riser top equals the fraction of samples <= its x.
        for p in c.iter().skip(1).step_by(2) {
            let count = samples.iter().filter(|&&s| s <= p.0).count();
            assert!((p.1 - count as f64 / samples.len() as f64).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(matches!(ecdf(&[]), Err(PlotError::NoSamples)));
        assert!(matches!(
            ecdf(&[1.0, f64::NAN]),
            Err(PlotError::NonFiniteSample { index: 1 })
        ));
        assert!(matches!(
            ecdf(&[f64::INFINITY]),
            Err(PlotError::NonFiniteSample { index: 0 })
        ));
    }
}
