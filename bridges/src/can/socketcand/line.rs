//! The socketcand ASCII protocol, raw mode: parsing and formatting of one
//! `< … >` element.
//!
//! Elements used (whitespace-separated tokens between `<` and `>`):
//!
//! | element                               | direction        |
//! |---------------------------------------|------------------|
//! | `< hi >`                              | server → client  |
//! | `< open BUS >`                        | client → server  |
//! | `< rawmode >`                         | client → server  |
//! | `< ok >` / `< error TEXT >`           | server → client  |
//! | `< send ID LEN B0 B1 … >`             | client → server  |
//! | `< frame ID SECS.USECS HEXDATA >`     | server → client  |
//!
//! `ID` is hexadecimal: 3 digits for a standard identifier, 8 for an
//! extended one (the convention of socketcand and python-can). `LEN` is
//! hexadecimal; each `B` is one byte in one or two hex digits. `HEXDATA` is
//! the payload as contiguous hex digits. The protocol has no FD flag: a
//! payload longer than 8 bytes is taken as a CAN FD frame.

use std::io::Write;

use crate::can::frame::{CanFrame, FD_MAX_LEN, valid_len};

/// Longest element accepted, bytes (a 64-byte `send` is about 210).
pub const MAX_LINE_LEN: usize = 400;

/// One parsed element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Element {
    /// `< hi >`.
    Hi,
    /// `< ok >`.
    Ok,
    /// `< error … >`.
    Error,
    /// `< open BUS >`.
    Open,
    /// `< rawmode >`.
    Rawmode,
    /// `< send … >`: a frame from a client.
    Send(CanFrame),
    /// `< frame … >`: a frame from a server.
    Frame(CanFrame),
}

/// Why an element was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LineError {
    /// Not of the form `< … >`.
    #[error("element is not enclosed in '< ' and ' >'")]
    NotFramed,
    /// Longer than [`MAX_LINE_LEN`].
    #[error("element longer than {MAX_LINE_LEN} bytes")]
    TooLong,
    /// Not ASCII text.
    #[error("element is not ASCII")]
    NotAscii,
    /// An unknown or unsupported command.
    #[error("unknown command")]
    UnknownCommand,
    /// A token is missing.
    #[error("missing {0}")]
    Missing(&'static str),
    /// The identifier is not 3 or 8 hex digits or out of range.
    #[error("bad CAN ID")]
    BadId,
    /// The length is not hex or not a valid CAN/CAN FD length.
    #[error("bad length")]
    BadLength,
    /// A data byte is not hex.
    #[error("bad data byte")]
    BadByte,
    /// The number of data bytes does not match the length.
    #[error("data does not match the length")]
    LengthMismatch,
    /// The timestamp is not `SECS.USECS`.
    #[error("bad timestamp")]
    BadTimestamp,
    /// Tokens after the end of the element.
    #[error("trailing tokens")]
    Trailing,
}

fn hex_digit(c: u8) -> Option<u8> {
    match c {
        b'0'..=b'9' => Some(c - b'0'),
        b'a'..=b'f' => Some(c - b'a' + 10),
        b'A'..=b'F' => Some(c - b'A' + 10),
        _ => None,
    }
}

fn hex_u32(tok: &[u8], max_digits: usize) -> Option<u32> {
    if tok.is_empty() || tok.len() > max_digits {
        return None;
    }
    tok.iter()
        .try_fold(0u32, |acc, &c| Some((acc << 4) | u32::from(hex_digit(c)?)))
}

fn parse_id(tok: &[u8]) -> Result<(u32, bool), LineError> {
    let extended = match tok.len() {
        3 => false,
        8 => true,
        _ => return Err(LineError::BadId),
    };
    let id = hex_u32(tok, 8).ok_or(LineError::BadId)?;
    let max = if extended { 0x1FFF_FFFF } else { 0x7FF };
    if id > max {
        return Err(LineError::BadId);
    }
    Ok((id, extended))
}

fn make_frame(id: u32, extended: bool, data: &[u8]) -> Result<CanFrame, LineError> {
    let fd = data.len() > 8;
    if !valid_len(fd, data.len()) {
        return Err(LineError::BadLength);
    }
    CanFrame::new(id, extended, fd, data).ok_or(LineError::BadLength)
}

/// Parses one element (`<` to `>` inclusive). Never panics.
///
/// # Errors
///
/// [`LineError`] naming what is wrong.
pub fn parse(line: &[u8]) -> Result<Element, LineError> {
    if line.len() > MAX_LINE_LEN {
        return Err(LineError::TooLong);
    }
    if !line.is_ascii() {
        return Err(LineError::NotAscii);
    }
    let inner = line
        .strip_prefix(b"<")
        .and_then(|l| l.strip_suffix(b">"))
        .ok_or(LineError::NotFramed)?;
    let mut toks = inner
        .split(|c| c.is_ascii_whitespace())
        .filter(|t| !t.is_empty());
    let cmd = toks.next().ok_or(LineError::UnknownCommand)?;
    let element = match cmd {
        b"hi" => Element::Hi,
        b"ok" => Element::Ok,
        b"error" => return Ok(Element::Error),
        b"open" => {
            toks.next().ok_or(LineError::Missing("bus name"))?;
            Element::Open
        }
        b"rawmode" => Element::Rawmode,
        b"send" => {
            let (id, ext) = parse_id(toks.next().ok_or(LineError::Missing("CAN ID"))?)?;
            let len_tok = toks.next().ok_or(LineError::Missing("length"))?;
            let len = hex_u32(len_tok, 2).ok_or(LineError::BadLength)? as usize;
            if len > FD_MAX_LEN {
                return Err(LineError::BadLength);
            }
            let mut data = [0u8; FD_MAX_LEN];
            for slot in data.iter_mut().take(len) {
                let t = toks.next().ok_or(LineError::LengthMismatch)?;
                *slot = hex_u32(t, 2).ok_or(LineError::BadByte)? as u8;
            }
            Element::Send(make_frame(id, ext, &data[..len])?)
        }
        b"frame" => {
            let (id, ext) = parse_id(toks.next().ok_or(LineError::Missing("CAN ID"))?)?;
            let ts = toks.next().ok_or(LineError::Missing("timestamp"))?;
            let mut parts = ts.split(|&c| c == b'.');
            let secs_ok = parts
                .next()
                .is_some_and(|s| !s.is_empty() && s.iter().all(u8::is_ascii_digit));
            let usecs_ok = parts
                .next()
                .is_none_or(|s| s.iter().all(u8::is_ascii_digit));
            if !secs_ok || !usecs_ok || parts.next().is_some() {
                return Err(LineError::BadTimestamp);
            }
            let hex = toks.next().unwrap_or(b"");
            if hex.len() % 2 != 0 || hex.len() > 2 * FD_MAX_LEN {
                return Err(LineError::LengthMismatch);
            }
            let mut data = [0u8; FD_MAX_LEN];
            for (slot, pair) in data.iter_mut().zip(hex.chunks(2)) {
                let hi = hex_digit(pair[0]).ok_or(LineError::BadByte)?;
                let lo = hex_digit(pair[1]).ok_or(LineError::BadByte)?;
                *slot = (hi << 4) | lo;
            }
            Element::Frame(make_frame(id, ext, &data[..hex.len() / 2])?)
        }
        _ => return Err(LineError::UnknownCommand),
    };
    if toks.next().is_some() {
        return Err(LineError::Trailing);
    }
    Ok(element)
}

fn write_id(out: &mut Vec<u8>, f: &CanFrame) {
    let _ = if f.extended {
        write!(out, "{:08X}", f.id)
    } else {
        write!(out, "{:03X}", f.id)
    };
}

/// Appends `< send ID LEN B0 … >` (client → server).
pub fn format_send(out: &mut Vec<u8>, f: &CanFrame) {
    out.extend_from_slice(b"< send ");
    write_id(out, f);
    let _ = write!(out, " {:X}", f.len());
    for b in f.data() {
        let _ = write!(out, " {b:02X}");
    }
    out.extend_from_slice(b" >");
}

/// Appends `< frame ID SECS.USECS HEXDATA >` (server → client).
pub fn format_frame(out: &mut Vec<u8>, f: &CanFrame, unix_us: u64) {
    out.extend_from_slice(b"< frame ");
    write_id(out, f);
    let _ = write!(out, " {}.{:06} ", unix_us / 1_000_000, unix_us % 1_000_000);
    for b in f.data() {
        let _ = write!(out, "{b:02X}");
    }
    out.extend_from_slice(b" >");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_what_python_can_and_socketcand_write() {
        let e = parse(b"< send 123 3 a 0 ff >").expect("valid");
        let Element::Send(f) = e else { panic!("{e:?}") };
        assert_eq!(
            (f.id, f.extended, f.data()),
            (0x123, false, &[10u8, 0, 255][..])
        );
        let e = parse(b"< frame 1FFFFFFF 1700000000.000123 0102 >").expect("valid");
        let Element::Frame(f) = e else {
            panic!("{e:?}")
        };
        assert_eq!(
            (f.id, f.extended, f.data()),
            (0x1FFF_FFFF, true, &[1u8, 2][..])
        );
        assert_eq!(parse(b"< hi >"), Ok(Element::Hi));
        assert_eq!(parse(b"< open vcan0 >"), Ok(Element::Open));
        assert_eq!(parse(b"< send 12 1 0 >"), Err(LineError::BadId));
        assert_eq!(parse(b"< send 800 1 0 >"), Err(LineError::BadId));
        assert_eq!(parse(b"< send 123 2 0 >"), Err(LineError::LengthMismatch));
        assert_eq!(
            parse(b"< send 123 9 0 0 0 0 0 0 0 0 0 >"),
            Err(LineError::BadLength)
        );
        assert_eq!(parse(b"< send 123 1 0 0 >"), Err(LineError::Trailing));
        assert_eq!(parse(b"< frame 123 x 00 >"), Err(LineError::BadTimestamp));
        assert_eq!(parse(b"send 123 1 0"), Err(LineError::NotFramed));
    }

    #[test]
    fn formats_round_trip() {
        let f = CanFrame::new(0x210, false, true, &[7u8; 24]).expect("valid");
        let mut out = Vec::new();
        format_send(&mut out, &f);
        assert_eq!(parse(&out), Ok(Element::Send(f)));
        out.clear();
        format_frame(&mut out, &f, 1_234_567);
        assert_eq!(parse(&out), Ok(Element::Frame(f)));
    }
}
