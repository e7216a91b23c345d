//! [`Signal`]: one scaled-integer field of a frame, as in a DBC file.

use super::bits;

/// One scaled-integer signal: `physical = raw * factor + offset`, Intel
/// (little-endian) byte order. The most negative raw value of a signed
/// signal, and the largest raw value of an unsigned one, are reserved as
/// "not a number": a non-finite physical value is sent as that raw value
/// and rejected by the receiver. Finite values beyond the range are clipped
/// to it (and the message is flagged [`SATURATED`](crate::StatusFlags)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Signal {
    /// Name, as in the DBC file.
    pub name: &'static str,
    /// Field name of the Rust message it carries.
    pub field: &'static str,
    /// First bit (Intel numbering).
    pub start: usize,
    /// Width in bits.
    pub len: usize,
    /// Two's-complement signed.
    pub signed: bool,
    /// Physical value of one raw step (the resolution).
    pub factor: f64,
    /// Physical value of raw zero.
    pub offset: f64,
    /// Unit, as in the DBC file.
    pub unit: &'static str,
}

/// What encoding a value did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoded {
    /// In range, rounded to the resolution.
    Exact,
    /// Out of range, clipped.
    Clipped,
    /// Not finite, sent as the reserved raw value.
    Invalid,
}

impl Signal {
    /// Reserved raw value meaning "not a number".
    pub const fn invalid_raw(&self) -> i64 {
        if self.signed {
            -(1i64 << (self.len - 1))
        } else {
            (1i64 << self.len) - 1
        }
    }

    /// Smallest and largest raw values carrying a number.
    pub const fn raw_range(&self) -> (i64, i64) {
        if self.signed {
            (-(1i64 << (self.len - 1)) + 1, (1i64 << (self.len - 1)) - 1)
        } else {
            (0, (1i64 << self.len) - 2)
        }
    }

    /// Smallest and largest physical values.
    pub fn range(&self) -> (f64, f64) {
        let (lo, hi) = self.raw_range();
        (self.physical(lo), self.physical(hi))
    }

    fn physical(&self, raw: i64) -> f64 {
        raw as f64 * self.factor + self.offset
    }

    /// Writes `value` into `data`.
    pub fn encode(&self, data: &mut [u8], value: f64) -> Encoded {
        let (raw, how) = if value.is_finite() {
            let (lo, hi) = self.raw_range();
            let scaled = ((value - self.offset) / self.factor).round();
            if scaled < lo as f64 {
                (lo, Encoded::Clipped)
            } else if scaled > hi as f64 {
                (hi, Encoded::Clipped)
            } else {
                (scaled as i64, Encoded::Exact)
            }
        } else {
            (self.invalid_raw(), Encoded::Invalid)
        };
        bits::put(data, self.start, self.len, raw as u64);
        how
    }

    /// Reads the value from `data`; `None` for the reserved raw value.
    pub fn decode(&self, data: &[u8]) -> Option<f64> {
        let raw = if self.signed {
            bits::get_signed(data, self.start, self.len)
        } else {
            bits::get(data, self.start, self.len) as i64
        };
        (raw != self.invalid_raw()).then(|| self.physical(raw))
    }
}

/// An unsigned integer field without scaling (counter, status, mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    /// Name, as in the DBC file.
    pub name: &'static str,
    /// First bit (Intel numbering).
    pub start: usize,
    /// Width in bits.
    pub len: usize,
}

impl Field {
    /// Writes the low `len` bits of `raw`.
    pub fn put(&self, data: &mut [u8], raw: u64) {
        bits::put(data, self.start, self.len, raw);
    }

    /// Reads the field.
    pub fn get(&self, data: &[u8]) -> u64 {
        bits::get(data, self.start, self.len)
    }
}
