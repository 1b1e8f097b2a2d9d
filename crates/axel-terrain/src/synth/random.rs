//! The generator's random numbers: counter-based (splitmix64 over seed, stream and
//! indices), so a draw depends on what is drawn, never on the order or the thread.
//!
//! Entry points: [`uniform`], [`stream`]. May touch: nothing.

/// splitmix64's step and finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
#[allow(
    clippy::inline_always,
    reason = "inlined into the AVX-512 build of `Roughness::add`, which a call would leave scalar"
)]
#[inline(always)]
pub(super) fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of one stream of draws: (seed, stream) mixed.
pub(super) fn stream_key(seed: u64, stream: u64) -> u64 {
    mix(mix(seed) ^ stream)
}

/// Uniform in [0, 1) from the 53 high bits of a hash (converted as an `i64`, which they fit:
/// the same value, in one instruction where `u64` takes several).
#[allow(
    clippy::inline_always,
    reason = "inlined into the AVX-512 build of `Roughness::add`, which a call would leave scalar"
)]
#[inline(always)]
pub(super) fn unit(h: u64) -> f64 {
    ((h >> 11) as i64) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Counter-based random numbers: uniform in [0, 1) from (seed, stream, a, b), splitmix64
/// chained over them.
pub(super) fn uniform(seed: u64, stream: u64, a: u64, b: u64) -> f64 {
    unit(mix(mix(stream_key(seed, stream) ^ a) ^ b))
}

/// Streams of the random draws: one per kind of thing drawn.
pub(super) mod stream {
    pub const CRATER: u64 = 1;
    pub const BOULDER: u64 = 2;
    pub const LATTICE: u64 = 3;
    pub const OFFSET: u64 = 4;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform draws: in [0, 1), a function of their arguments only, and with the mean and
    /// variance of U(0, 1) (1/2, 1/12) within 5 standard errors over 10^5 draws.
    #[test]
    fn uniform_is_deterministic_and_uniform() {
        let n = 100_000u64;
        let xs: Vec<f64> = (0..n).map(|i| uniform(7, stream::CRATER, i, 3)).collect();
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        assert_eq!(xs[17], uniform(7, stream::CRATER, 17, 3));
        assert_ne!(xs[17], uniform(8, stream::CRATER, 17, 3));
        assert_ne!(xs[17], uniform(7, stream::BOULDER, 17, 3));
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard error of the mean: sqrt(1/12 / n); of the variance: sqrt(1/180 / n).
        assert!(
            (mean - 0.5).abs() < 5.0 * (1.0 / 12.0 / n as f64).sqrt(),
            "{mean}"
        );
        assert!(
            (var - 1.0 / 12.0).abs() < 5.0 * (1.0 / 180.0 / n as f64).sqrt(),
            "{var}"
        );
    }
}
