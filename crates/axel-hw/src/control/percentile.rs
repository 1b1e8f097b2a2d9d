//! Nearest-rank percentiles of sorted samples: what the hardware run reports of its cycle
//! jitter and the fault campaigns of their quick-stop latencies.
//!
//! May touch: nothing outside this module.

use std::time::Duration;

/// The nearest-rank percentile `p` (0–100) of sorted values (NaN when there are none).
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil().max(1.0) as usize;
    sorted[rank.min(sorted.len()) - 1]
}

/// The nearest-rank percentile `p` (0–100) of sorted durations, in µs.
pub fn percentile_us(sorted: &[Duration], p: f64) -> f64 {
    percentile(
        &sorted
            .iter()
            .map(|d| d.as_secs_f64() * 1e6)
            .collect::<Vec<_>>(),
        p,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(&v, 50.0), 50.0);
        assert_eq!(percentile(&v, 99.0), 99.0);
        assert_eq!(percentile(&v[..10], 99.0), 10.0);
        assert!(percentile(&[], 50.0).is_nan());
        let d: Vec<Duration> = (1..=4).map(Duration::from_micros).collect();
        assert_eq!(percentile_us(&d, 50.0), 2.0);
    }
}
