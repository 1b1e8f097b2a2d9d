//! Exact order statistics of a large array, in parallel: the values of given ranks (in
//! `f64::total_cmp` order) among the non-NaN values, as a sort would give them, without the
//! serial selection over the whole array (the map's hillshade stretches its grey ramp between
//! two percentiles of two million pixels).
//!
//! How: the values are put in buckets by `(v − min) · B / (max − min)`, which is monotonic in
//! `v` (a difference, a positive scale and a floor each keep the order, also rounded), so every
//! value of a lower bucket is at most every value of a higher one; the bucket counts (in
//! parallel) name the bucket of each rank and its rank inside, and only that bucket's values
//! are collected and selected. Values equal in `total_cmp` order are the same bits, so the
//! answer does not depend on the order they are collected in.
//!
//! Entry point: [`values_at_ranks`]. May touch: nothing else (rayon for the passes).

use rayon::prelude::*;

/// Buckets of the first pass.
const BUCKETS: usize = 4096;
/// Below this many values one serial selection is cheaper than the passes.
const SERIAL_BELOW: usize = 1 << 16;

/// The values of ranks `ranks(n)` (0-based, `n` the count of non-NaN values of `v`) among the
/// non-NaN values of `v`, in `f64::total_cmp` order; `None` when `v` has no such value or a
/// rank is past the count.
pub(crate) fn values_at_ranks<const K: usize>(
    v: &[f64],
    ranks: impl FnOnce(usize) -> [usize; K],
) -> Option<[f64; K]> {
    let (n, lo, hi) = v
        .par_iter()
        .filter(|x| !x.is_nan())
        .fold(
            || (0usize, f64::INFINITY, f64::NEG_INFINITY),
            |(n, lo, hi), &x| (n + 1, lo.min(x), hi.max(x)),
        )
        .reduce(
            || (0, f64::INFINITY, f64::NEG_INFINITY),
            |a, b| (a.0 + b.0, a.1.min(b.1), a.2.max(b.2)),
        );
    if n == 0 {
        return None;
    }
    let ranks = ranks(n);
    if ranks.iter().any(|&k| k >= n) {
        return None;
    }
    let scale = BUCKETS as f64 / (hi - lo);
    if n < SERIAL_BELOW || !(scale.is_finite() && scale > 0.0) || lo.is_infinite() {
        let mut all: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
        return Some(ranks.map(|k| *all.select_nth_unstable_by(k, f64::total_cmp).1));
    }
    let bucket = |x: f64| (((x - lo) * scale) as usize).min(BUCKETS - 1);
    let counts = v
        .par_chunks(1 << 15)
        .map(|chunk| {
            let mut c = vec![0usize; BUCKETS];
            for &x in chunk.iter().filter(|x| !x.is_nan()) {
                c[bucket(x)] += 1;
            }
            c
        })
        .reduce(
            || vec![0usize; BUCKETS],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x += y;
                }
                a
            },
        );
    // Each rank's bucket and its rank within it.
    let targets = ranks.map(|k| {
        let (mut b, mut below) = (0, 0);
        while below + counts[b] <= k {
            below += counts[b];
            b += 1;
        }
        (b, k - below)
    });
    // The target buckets' values, all ranks in one pass.
    let members = v
        .par_chunks(1 << 15)
        .map(|chunk| {
            let mut m: [Vec<f64>; K] = std::array::from_fn(|_| Vec::new());
            for &x in chunk.iter().filter(|x| !x.is_nan()) {
                let b = bucket(x);
                for (t, &(tb, _)) in targets.iter().enumerate() {
                    if b == tb {
                        m[t].push(x);
                    }
                }
            }
            m
        })
        .reduce(
            || std::array::from_fn(|_| Vec::new()),
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    x.extend(y);
                }
                a
            },
        );
    let mut members = members.into_iter();
    Some(targets.map(|(_, k)| {
        let mut m = members.next().unwrap_or_default();
        *m.select_nth_unstable_by(k, f64::total_cmp).1
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The sorted array's values at the ranks.
    fn sorted_at<const K: usize>(v: &[f64], ranks: [usize; K]) -> [f64; K] {
        let mut s: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
        s.sort_by(f64::total_cmp);
        ranks.map(|k| s[k])
    }

    /// Arrays past the serial size: clustered shades in [0.3, 0.9] with repeats, NaN holes,
    /// ±0 and a far outlier (most values then share a few buckets), at random ranks and at
    /// both ends.
    #[test]
    fn ranks_are_the_sorted_values() {
        let mut runner = proptest::test_runner::TestRunner::new(proptest::test_runner::Config {
            cases: 24,
            source_file: Some(file!()),
            ..Default::default()
        });
        let strategy = (
            70_000usize..140_000,
            any::<u64>(),
            prop_oneof![Just(0.0), Just(1e9), Just(-3.0)],
        );
        runner
            .run(&strategy, |(n, seed, outlier)| {
                let mut rng = crate::test_rng::XorShift::new(seed);
                let mut next = || rng.next_u64();
                let mut v: Vec<f64> = (0..n)
                    .map(|_| match next() % 50 {
                        0 => f64::NAN,
                        1 => 0.0,
                        2 => -0.0,
                        3 => 0.5,
                        _ => 0.3 + 0.6 * ((next() >> 11) as f64 / (1u64 << 53) as f64),
                    })
                    .collect();
                v[n / 2] = outlier;
                let count = v.iter().filter(|x| !x.is_nan()).count();
                let ranks = [
                    0,
                    count - 1,
                    (next() as usize) % count,
                    count / 100,
                    count * 99 / 100,
                ];
                let got = values_at_ranks(&v, |m| {
                    assert_eq!(m, count);
                    ranks
                })
                .unwrap();
                let want = sorted_at(&v, ranks);
                for (g, w) in got.iter().zip(&want) {
                    prop_assert_eq!(g.to_bits(), w.to_bits());
                }
                Ok(())
            })
            .unwrap();
    }

    /// Small arrays (the serial path), all-NaN and all-equal arrays, ranks past the count.
    #[test]
    fn edge_cases() {
        let v = [3.0, f64::NAN, 1.0, 2.0];
        assert_eq!(values_at_ranks(&v, |n| [0, n - 1]), Some([1.0, 3.0]));
        assert_eq!(values_at_ranks(&[f64::NAN; 4], |_| [0]), None);
        assert_eq!(values_at_ranks(&[1.0, 2.0], |n| [n]), None);
        let same = vec![0.25; 100_000];
        assert_eq!(values_at_ranks(&same, |n| [0, n - 1]), Some([0.25, 0.25]));
    }
}
