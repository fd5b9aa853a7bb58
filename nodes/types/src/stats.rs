//! Percentiles of timing samples: one function and one rule for every report, bench and
//! summary of the project.
//!
//! The rule is the **nearest rank**: the q-quantile of n sorted samples is the sample of rank
//! ⌈q·n⌉ (1-based, at least 1), so it is always one of the measured values and p100 is the
//! maximum. With 100 samples 1..=100, p50 = 50 and p99 = 99.

use serde::{Deserialize, Serialize};

/// p50 / p99 / max of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
}

impl Percentiles {
    /// The percentiles of `values` (any order; NaN sorts last), `None` when empty.
    pub fn of(values: &[f64]) -> Option<Self> {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Some(Self {
            p50: percentile_sorted(&v, 0.50)?,
            p99: percentile_sorted(&v, 0.99)?,
            max: *v.last()?,
        })
    }
}

/// The nearest-rank `q`-quantile (`q` in [0, 1]) of ascending `sorted` samples, `None` when
/// empty.
pub fn percentile_sorted(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let rank = ((q * n as f64).ceil() as usize).clamp(1, n);
    Some(sorted[rank - 1])
}

/// The nearest-rank `q`-quantile of `values` in any order.
pub fn percentile(values: &[f64], q: f64) -> Option<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    percentile_sorted(&v, q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank() {
        let v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        let p = Percentiles::of(&v).unwrap();
        assert_eq!((p.p50, p.p99, p.max), (50.0, 99.0, 100.0));
        assert_eq!(percentile(&v, 0.0), Some(1.0));
        assert_eq!(percentile(&[3.0], 0.99), Some(3.0));
        assert_eq!(percentile(&[1.0, 2.0, 3.0], 0.5), Some(2.0));
        assert_eq!(percentile(&[1.0, 2.0], 0.5), Some(1.0));
        assert!(Percentiles::of(&[]).is_none());
    }
}
