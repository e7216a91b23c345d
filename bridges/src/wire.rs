//! Fixed-size binary wire format shared by all messages.
//!
//! Every frame is little-endian and laid out as
//!
//! | bytes            | content                                      |
//! |------------------|----------------------------------------------|
//! | `0`              | format version, [`WIRE_VERSION`]             |
//! | `1`              | message kind ([`Wire::KIND`])                |
//! | `2..4`           | reserved, written as zero, ignored           |
//! | `4..size-4`      | payload (message fields, see each message)   |
//! | `size-4..size`   | CRC-32C of bytes `0..size-4`                  |
//!
//! Decoding checks, in order: length, CRC, version, kind, then field
//! validity (finite floats, known enum values). Any corruption of any byte
//! is therefore reported as [`DecodeError::BadCrc`].
//!
//! # Real-time
//!
//! Encoding and decoding are real-time safe: no allocation, no panics, work
//! bounded by the frame size.

use crate::crc::crc32c;
use crate::link::Message;

/// Version byte written into every frame.
pub const WIRE_VERSION: u8 = 1;
/// Size of the frame header (version, kind, reserved).
pub const HEADER_LEN: usize = 4;
/// Size of the CRC trailer.
pub const CRC_LEN: usize = 4;

/// Why a frame was rejected by a decoder. Cycle-time error: `Copy`, no
/// allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DecodeError {
    /// The frame does not have the fixed size of the message type.
    #[error("frame is {actual} bytes, expected {expected}")]
    WrongLength {
        /// Expected frame size in bytes.
        expected: usize,
        /// Received frame size in bytes.
        actual: usize,
    },
    /// The CRC trailer does not match the frame contents.
    #[error("CRC mismatch: frame says {expected:#010x}, computed {computed:#010x}")]
    BadCrc {
        /// CRC stored in the frame.
        expected: u32,
        /// CRC computed over the received bytes.
        computed: u32,
    },
    /// Intact frame of an unsupported format version.
    #[error("unsupported wire version {found}")]
    BadVersion {
        /// Version byte found.
        found: u8,
    },
    /// Intact frame of another message kind.
    #[error("wrong message kind {found}, expected {expected}")]
    WrongKind {
        /// Kind byte expected for this message type.
        expected: u8,
        /// Kind byte found.
        found: u8,
    },
    /// A floating-point field is NaN or infinite.
    #[error("field `{field}` is not finite")]
    NonFinite {
        /// Name of the offending field.
        field: &'static str,
    },
    /// The command mode is not a known [`CommandMode`](crate::CommandMode).
    #[error("unknown command mode {found}")]
    UnknownMode {
        /// Raw mode value found.
        found: u32,
    },
}

/// A message with a fixed-size binary encoding.
///
/// Implemented by [`RigMeasurement`](crate::RigMeasurement) and
/// [`RigCommand`](crate::RigCommand); transports use it to move messages as
/// byte frames without knowing their type.
pub trait Wire: Message {
    /// Kind byte identifying this message type on the wire.
    const KIND: u8;
    /// Encoded size in bytes, header and CRC included.
    const WIRE_SIZE: usize;
    /// The fixed-size frame buffer, `[u8; WIRE_SIZE]`.
    type Frame: Copy + Send + 'static + core::fmt::Debug + AsRef<[u8]> + AsMut<[u8]>;
    /// An all-zero frame, for pre-allocating buffers.
    const ZERO_FRAME: Self::Frame;
    /// Name and byte offset of every `f64` field in the frame (used by fault
    /// injection and tooling).
    const FLOAT_FIELDS: &'static [(&'static str, usize)];

    /// Encodes `self` into `frame`, header and CRC included.
    ///
    /// Encoding does not validate: a non-finite value is encoded as is and
    /// rejected by the receiver.
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    fn encode_frame(&self, frame: &mut Self::Frame);

    /// Decodes and validates a frame. Never panics, whatever the input.
    ///
    /// # Errors
    ///
    /// See [`DecodeError`].
    ///
    /// # Real-time
    ///
    /// Real-time safe.
    fn decode_frame(bytes: &[u8]) -> Result<Self, DecodeError>;
}

/// Writes the header of a frame of `kind`.
pub(crate) fn write_header(frame: &mut [u8], kind: u8) {
    if let Some(h) = frame.get_mut(..HEADER_LEN) {
        h.copy_from_slice(&[WIRE_VERSION, kind, 0, 0]);
    }
}

/// Recomputes and writes the CRC trailer of `frame`.
///
/// Public so that tools and fault injectors can forge frames whose only
/// defect is in their content.
///
/// # Real-time
///
/// Real-time safe.
pub fn reseal(frame: &mut [u8]) {
    let Some(body_len) = frame.len().checked_sub(CRC_LEN) else {
        return;
    };
    let crc = crc32c(&frame[..body_len]);
    frame[body_len..].copy_from_slice(&crc.to_le_bytes());
}

/// Checks length, CRC, version and kind; returns the payload reader.
pub(crate) fn open_frame(bytes: &[u8], kind: u8, size: usize) -> Result<Reader<'_>, DecodeError> {
    if bytes.len() != size || size < HEADER_LEN + CRC_LEN {
        return Err(DecodeError::WrongLength {
            expected: size,
            actual: bytes.len(),
        });
    }
    let (body, trailer) = bytes.split_at(size - CRC_LEN);
    let mut crc_bytes = [0u8; CRC_LEN];
    crc_bytes.copy_from_slice(trailer);
    let expected = u32::from_le_bytes(crc_bytes);
    let computed = crc32c(body);
    if expected != computed {
        return Err(DecodeError::BadCrc { expected, computed });
    }
    if body[0] != WIRE_VERSION {
        return Err(DecodeError::BadVersion { found: body[0] });
    }
    if body[1] != kind {
        return Err(DecodeError::WrongKind {
            expected: kind,
            found: body[1],
        });
    }
    Ok(Reader {
        bytes: body,
        pos: HEADER_LEN,
    })
}

/// Sequential little-endian writer over a frame; out-of-range writes are
/// ignored (sizes are fixed and tested, so they never happen).
pub(crate) struct Writer<'a> {
    bytes: &'a mut [u8],
    pos: usize,
}

impl<'a> Writer<'a> {
    /// Starts writing the payload of `frame` after its header.
    pub(crate) fn new(frame: &'a mut [u8], kind: u8) -> Self {
        write_header(frame, kind);
        Self {
            bytes: frame,
            pos: HEADER_LEN,
        }
    }

    fn put<const N: usize>(&mut self, v: [u8; N]) {
        if let Some(dst) = self.bytes.get_mut(self.pos..self.pos + N) {
            dst.copy_from_slice(&v);
        }
        self.pos += N;
    }

    pub(crate) fn u32(&mut self, v: u32) {
        self.put(v.to_le_bytes());
    }

    pub(crate) fn u64(&mut self, v: u64) {
        self.put(v.to_le_bytes());
    }

    pub(crate) fn f64(&mut self, v: f64) {
        self.put(v.to_le_bytes());
    }

    /// Seals the frame with its CRC.
    pub(crate) fn finish(self) {
        reseal(self.bytes);
    }
}

/// Sequential little-endian reader over a checked frame body. Reads past
/// the end yield zero (never happens for checked frames; never panics).
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        if let Some(src) = self.bytes.get(self.pos..self.pos + N) {
            out.copy_from_slice(src);
        }
        self.pos += N;
        out
    }

    pub(crate) fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }

    pub(crate) fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }

    /// Reads an `f64`, rejecting NaN and infinities.
    pub(crate) fn finite(&mut self, field: &'static str) -> Result<f64, DecodeError> {
        let v = f64::from_le_bytes(self.take());
        if v.is_finite() {
            Ok(v)
        } else {
            Err(DecodeError::NonFinite { field })
        }
    }
}
