//! Tiny deterministic PRNG (xorshift64*) for fault injection.

/// xorshift64* generator, seeded through splitmix64 (so any seed, zero
/// included, gives a good non-zero state). Not cryptographic.
///
/// # Real-time
///
/// Real-time safe: a few integer operations per draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct XorShift64 {
    state: u64,
}

impl XorShift64 {
    /// Generator seeded from `seed`.
    pub(crate) fn new(seed: u64) -> Self {
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        Self {
            state: if z == 0 { 0x2545_F491_4F6C_DD1D } else { z },
        }
    }

    /// Next 64 random bits.
    pub(crate) fn next_u64(&mut self) -> u64 {
        let mut x = self.state;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.state = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in `[0, 1)`.
    pub(crate) fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// `true` with probability `p` (`p <= 0` never, `p >= 1` always).
    pub(crate) fn chance(&mut self, p: f64) -> bool {
        p > 0.0 && self.next_f64() < p
    }

    /// Uniform in `[0, n)`; 0 when `n == 0`.
    pub(crate) fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next_u64() % n as u64) as usize
        }
    }
}

#[cfg(test)]
mod tests {
    use super::XorShift64;

    #[test]
    fn deterministic_and_roughly_uniform() {
        let mut a = XorShift64::new(0);
        let mut b = XorShift64::new(0);
        let hits = (0..10_000).filter(|_| a.chance(0.25)).count();
        let hits_b = (0..10_000).filter(|_| b.chance(0.25)).count();
        assert_eq!(hits, hits_b);
        assert!((2_300..2_700).contains(&hits), "{hits}");
        assert!(a.chance(1.0));
        assert!(!a.chance(0.0));
    }
}
