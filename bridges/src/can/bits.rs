//! Little-endian (Intel, DBC `@1`) bit-field access on a frame payload.
//!
//! Bit `n` is bit `n % 8` of byte `n / 8`, as in a DBC file with Intel byte
//! order. Out-of-range accesses are ignored (writes) or read as zero: the
//! layouts are fixed and tested, so they never happen.

/// Writes the low `len` bits of `raw` at `start`.
pub(crate) fn put(data: &mut [u8], start: usize, len: usize, raw: u64) {
    for i in 0..len {
        let bit = start + i;
        if let Some(byte) = data.get_mut(bit / 8) {
            let mask = 1u8 << (bit % 8);
            if (raw >> i) & 1 == 1 {
                *byte |= mask;
            } else {
                *byte &= !mask;
            }
        }
    }
}

/// Reads `len` bits at `start` as an unsigned value.
pub(crate) fn get(data: &[u8], start: usize, len: usize) -> u64 {
    let mut raw = 0u64;
    for i in 0..len {
        let bit = start + i;
        if let Some(byte) = data.get(bit / 8) {
            raw |= u64::from((byte >> (bit % 8)) & 1) << i;
        }
    }
    raw
}

/// Reads `len` bits at `start` as a two's-complement signed value.
pub(crate) fn get_signed(data: &[u8], start: usize, len: usize) -> i64 {
    let raw = get(data, start, len);
    if len == 0 || len >= 64 {
        return raw as i64;
    }
    let shift = 64 - len;
    ((raw << shift) as i64) >> shift
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_across_byte_boundaries() {
        let mut d = [0u8; 8];
        put(&mut d, 18, 14, (-1234i64) as u64);
        put(&mut d, 16, 2, 2);
        assert_eq!(get_signed(&d, 18, 14), -1234);
        assert_eq!(get(&d, 16, 2), 2);
        put(&mut d, 0, 8, 0xA5);
        assert_eq!(d[0], 0xA5);
        assert_eq!(get_signed(&d, 18, 14), -1234);
    }
}
