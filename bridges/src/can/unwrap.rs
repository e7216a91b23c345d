//! [`CounterUnwrapper`]: narrow wire counter → 64-bit sequence number.

/// Extends an `bits`-wide wrapping counter to a `u64` sequence number.
///
/// The first counter after a reset is taken as the sequence number itself.
/// Each later one is placed within half the counter range of the newest
/// sequence number so far: ahead when less than half a wrap ahead, behind
/// otherwise. With 8 bits, gaps of up to 127 messages and reorderings of up
/// to 128 are therefore unwrapped correctly; a longer silence of the peer
/// (a multiple of 256 messages lost) cannot be seen on the wire.
#[derive(Debug, Clone, Copy)]
pub struct CounterUnwrapper {
    bits: u32,
    newest: Option<u64>,
}

impl CounterUnwrapper {
    /// An unwrapper for a `bits`-wide counter (1–63).
    pub const fn new(bits: u32) -> Self {
        Self {
            bits: if bits == 0 {
                1
            } else if bits > 63 {
                63
            } else {
                bits
            },
            newest: None,
        }
    }

    /// Forgets the history.
    pub fn reset(&mut self) {
        self.newest = None;
    }

    /// The sequence number of wire counter `raw`.
    pub fn unwrap(&mut self, raw: u64) -> u64 {
        let modulus = 1u64 << self.bits;
        let raw = raw & (modulus - 1);
        let Some(newest) = self.newest else {
            self.newest = Some(raw);
            return raw;
        };
        let ahead = raw.wrapping_sub(newest) & (modulus - 1);
        if ahead < modulus / 2 {
            let seq = newest.saturating_add(ahead);
            self.newest = Some(seq);
            seq
        } else {
            newest.saturating_sub(modulus - ahead)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwraps_across_wraps_gaps_and_reordering() {
        let mut u = CounterUnwrapper::new(8);
        assert_eq!(u.unwrap(250), 250);
        assert_eq!(u.unwrap(255), 255);
        assert_eq!(u.unwrap(0), 256);
        assert_eq!(u.unwrap(254), 254);
        assert_eq!(u.unwrap(100), 356);
        assert_eq!(u.unwrap(100), 356);
        assert_eq!(u.unwrap(100 + 128), 356 - 128, "128 ahead reads as behind");
        assert_eq!(
            u.unwrap(100 + 127),
            356 + 127,
            "127 ahead is the farthest forward"
        );
        u.reset();
        assert_eq!(u.unwrap(7), 7);
    }
}
