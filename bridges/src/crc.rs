//! CRC-32C (Castagnoli) used to seal every wire frame.
//!
//! Table-driven, table built at compile time; no allocation, no panics.
//!
//! # Real-time
//!
//! [`crc32c`] is real-time safe: constant work per byte, no allocation.

/// Reflected CRC-32C polynomial (0x1EDC6F41 reversed).
const POLY_REFLECTED: u32 = 0x82F6_3B78;

/// Byte-wise lookup table, computed at compile time.
const TABLE: [u32; 256] = build_table();

const fn build_table() -> [u32; 256] {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = i as u32;
        let mut bit = 0;
        while bit < 8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ POLY_REFLECTED
            } else {
                crc >> 1
            };
            bit += 1;
        }
        table[i] = crc;
        i += 1;
    }
    table
}

/// CRC-32C (Castagnoli, as in iSCSI/ext4) of `bytes`.
///
/// Detects every error burst up to 32 bits long, hence every single
/// corrupted byte.
///
/// # Real-time
///
/// Real-time safe: no allocation, O(len) table look-ups.
pub fn crc32c(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc = TABLE[((crc ^ u32::from(b)) & 0xFF) as usize] ^ (crc >> 8);
    }
    !crc
}

#[cfg(test)]
mod tests {
    use super::crc32c;

    #[test]
    fn standard_check_value() {
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
        assert_eq!(crc32c(b""), 0);
    }
}
