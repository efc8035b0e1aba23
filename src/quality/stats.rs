//! Summary statistics of a sample: the distributions the report gives instead of only the worst.

use serde::Serialize;

/// Number of histogram bins over [0, 1].
pub const HISTOGRAM_BINS: usize = 10;

/// Nearest-rank percentile `q` in [0, 1] of sorted values (`None` if empty).
pub fn percentile_sorted(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = (q * sorted.len() as f64).ceil() as usize;
    Some(sorted[rank.clamp(1, sorted.len()) - 1])
}

/// Median of sorted values: the mean of the two middle ones for an even count.
pub fn median_sorted(sorted: &[f64]) -> Option<f64> {
    let n = sorted.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(sorted[n / 2]),
        _ => Some(0.5 * (sorted[n / 2 - 1] + sorted[n / 2])),
    }
}

pub fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

pub fn sorted(values: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

/// A distribution of values in [0, 1] (skewness): extremes, mean, 99th percentile and a
/// histogram of `HISTOGRAM_BINS` equal bins, bin k = [k/10, (k+1)/10), the last one closed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UnitDistribution {
    pub count: usize,
    pub min: f64,
    pub max: f64,
    pub mean: f64,
    pub p99: f64,
    pub histogram: [usize; HISTOGRAM_BINS],
}

impl UnitDistribution {
    pub fn of(values: &[f64]) -> Option<UnitDistribution> {
        let s = sorted(values);
        let mut histogram = [0; HISTOGRAM_BINS];
        for &v in &s {
            let bin = (v * HISTOGRAM_BINS as f64).floor();
            histogram[(bin.max(0.0) as usize).min(HISTOGRAM_BINS - 1)] += 1;
        }
        Some(UnitDistribution {
            count: s.len(),
            min: *s.first()?,
            max: *s.last()?,
            mean: mean(&s)?,
            p99: percentile_sorted(&s, 0.99)?,
            histogram,
        })
    }
}
