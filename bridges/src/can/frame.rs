//! [`CanFrame`]: one raw classic or FD frame, fixed size, `Copy`.

/// Largest payload of a CAN FD frame, bytes.
pub const FD_MAX_LEN: usize = 64;

/// Largest payload of a classic CAN frame, bytes.
pub const CLASSIC_MAX_LEN: usize = 8;

/// Payload lengths a CAN FD frame may have (DLC 0–15).
pub const FD_LENGTHS: [usize; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64];

/// Largest standard (11-bit) identifier.
pub const STANDARD_ID_MAX: u32 = 0x7FF;

/// Largest extended (29-bit) identifier.
pub const EXTENDED_ID_MAX: u32 = 0x1FFF_FFFF;

/// One raw CAN frame: identifier, payload (up to 64 bytes), FD flag. Plain
/// data, no allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CanFrame {
    /// Identifier (11-bit unless `extended`).
    pub id: u32,
    /// Whether `id` is a 29-bit extended identifier.
    pub extended: bool,
    /// Whether this is a CAN FD frame.
    pub fd: bool,
    len: u8,
    data: [u8; FD_MAX_LEN],
}

impl CanFrame {
    /// An empty standard-ID frame.
    pub const EMPTY: Self = Self {
        id: 0,
        extended: false,
        fd: false,
        len: 0,
        data: [0; FD_MAX_LEN],
    };

    /// A frame with payload `data`; `None` when the identifier is out of
    /// range or the length is not valid for the frame type (classic: 0–8;
    /// FD: one of [`FD_LENGTHS`]).
    pub fn new(id: u32, extended: bool, fd: bool, data: &[u8]) -> Option<Self> {
        let id_max = if extended {
            EXTENDED_ID_MAX
        } else {
            STANDARD_ID_MAX
        };
        if id > id_max || !valid_len(fd, data.len()) {
            return None;
        }
        let mut frame = Self {
            id,
            extended,
            fd,
            len: data.len() as u8,
            data: [0; FD_MAX_LEN],
        };
        frame.data[..data.len()].copy_from_slice(data);
        Some(frame)
    }

    /// The payload.
    pub fn data(&self) -> &[u8] {
        &self.data[..usize::from(self.len).min(FD_MAX_LEN)]
    }

    /// Payload length, bytes.
    pub const fn len(&self) -> usize {
        self.len as usize
    }

    /// Whether the payload is empty.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// Whether `len` is a valid payload length for a classic (`fd == false`) or
/// FD frame.
pub fn valid_len(fd: bool, len: usize) -> bool {
    if fd {
        FD_LENGTHS.contains(&len)
    } else {
        len <= CLASSIC_MAX_LEN
    }
}
