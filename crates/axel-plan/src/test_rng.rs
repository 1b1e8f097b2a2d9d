//! A seeded xorshift64 stream for the unit tests' generated inputs (proptest draws the
//! seed; the stream turns it into as many values as a case needs).
//!
//! May touch: nothing; tests only.

/// Marsaglia's xorshift64 (13, 7, 17) from a seed made odd.
pub(crate) struct XorShift(u64);

impl XorShift {
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed | 1)
    }

    /// The next state.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// The next state's top 53 bits as a float in [0, 1).
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}
