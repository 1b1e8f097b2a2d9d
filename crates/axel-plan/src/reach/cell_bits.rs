//! A set of a reach grid's window cells held as one bit each: the passability walk's marks
//! (its current set, its queued crossings) on windows of millions of cells, an eighth of a
//! `Vec<bool>`'s memory and of the page faults that zeroing it costs on the first touch.
//!
//! Entry point: [`CellBits`]. May touch: nothing else.

/// A set of cell indices `0 .. n`, one bit each.
#[derive(Debug, Clone)]
pub(crate) struct CellBits {
    words: Vec<u64>,
}

impl CellBits {
    /// The empty set over `n` cells.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            words: vec![0; n.div_ceil(64)],
        }
    }

    /// Whether cell `i` is in the set.
    #[inline]
    pub(crate) fn contains(&self, i: usize) -> bool {
        (self.words[i / 64] >> (i % 64)) & 1 != 0
    }

    /// Puts cell `i` in the set (`on`) or takes it out.
    #[inline]
    pub(crate) fn set(&mut self, i: usize, on: bool) {
        let bit = 1u64 << (i % 64);
        if on {
            self.words[i / 64] |= bit;
        } else {
            self.words[i / 64] &= !bit;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::CellBits;
    use proptest::prelude::*;

    proptest! {
        /// The bits hold what a `Vec<bool>` given the same writes holds, at every index
        /// (word edges and a last partial word included).
        #[test]
        fn bits_agree_with_a_vec_of_bools(
            n in 1usize..300,
            writes in proptest::collection::vec((0usize..300, any::<bool>()), 0..400),
        ) {
            let mut bits = CellBits::new(n);
            let mut plain = vec![false; n];
            for (i, on) in writes {
                let i = i % n;
                bits.set(i, on);
                plain[i] = on;
            }
            for (i, &want) in plain.iter().enumerate() {
                prop_assert_eq!(bits.contains(i), want, "cell {}", i);
            }
        }
    }
}
