//! The whole-file check that [`McapReader::open`](super::McapReader::open)
//! runs: every record parsed, chunk and section CRCs checked, messages
//! counted per channel — with every record length bounded — and, when a
//! check fails, where in the file it failed.
//!
//! (The `mcap` crate's `MessageStream` sets no record-length limit inside
//! chunks, so one damaged length field there makes it try to allocate
//! exabytes and abort the process; the sans-I/O reader used here takes a
//! limit.)

use std::collections::HashMap;
use std::fmt;

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

/// A top-level record of an MCAP file: where a check failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordAt {
    /// Position among the file's top-level records (0-based; the header is 0).
    pub index: usize,
    /// Byte offset of the record's opcode in the file.
    pub offset: u64,
    /// The record's length with its opcode and length field \[bytes\] (`None`: its length
    /// field reaches past the end of the file).
    pub len: Option<u64>,
    /// The record's opcode.
    pub opcode: u8,
}

impl RecordAt {
    /// The record's kind, from the MCAP specification's opcodes.
    pub fn kind(&self) -> &'static str {
        match self.opcode {
            0x01 => "header",
            0x02 => "footer",
            0x03 => "schema",
            0x04 => "channel",
            0x05 => "message",
            0x06 => "chunk",
            0x07 => "message index",
            0x08 => "chunk index",
            0x09 => "attachment",
            0x0A => "attachment index",
            0x0B => "statistics",
            0x0C => "metadata",
            0x0D => "metadata index",
            0x0E => "summary offset",
            0x0F => "data end",
            _ => "unknown (damaged opcode)",
        }
    }
}

impl fmt::Display for RecordAt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "record {} ({}", self.index, self.kind())?;
        match self.len {
            Some(len) => write!(
                f,
                ", bytes {} to {})",
                self.offset,
                (self.offset + len).saturating_sub(1)
            ),
            None => write!(
                f,
                " at byte {}, its length reaching past the end of the file)",
                self.offset
            ),
        }
    }
}

/// The last top-level record of `bytes` that starts before `fed` bytes (what the reader had
/// been given when it failed), walking the record framing (opcode, u64 length) from the
/// magic. `None` before the first record.
pub(crate) fn record_before(bytes: &[u8], fed: usize) -> Option<RecordAt> {
    let mut offset = mcap::MAGIC.len();
    let mut found = None;
    let mut index = 0;
    while offset < fed && offset < bytes.len() {
        let len = bytes
            .get(offset + 1..offset + 9)
            .and_then(|b| <[u8; 8]>::try_from(b).ok())
            .map(u64::from_le_bytes);
        let next = len
            .and_then(|l| usize::try_from(l).ok())
            .and_then(|l| (offset + 9).checked_add(l))
            .filter(|&n| n <= bytes.len());
        found = Some(RecordAt {
            index,
            offset: offset as u64,
            opcode: bytes[offset],
            len: next.map(|n| (n - offset) as u64),
        });
        match next {
            Some(n) => offset = n,
            // A length beyond the file: this record is where the reader stopped.
            None => break,
        }
        index += 1;
    }
    found
}

/// Messages per channel id of the MCAP file in `bytes`, after checking it
/// end to end. No record (or decompressed chunk) may exceed `limit` bytes.
/// On failure, the error and the top-level record the reader was in.
pub(crate) fn count_messages(
    bytes: &[u8],
    limit: usize,
) -> Result<HashMap<u16, u64>, (mcap::McapError, Option<RecordAt>)> {
    let options = LinearReaderOptions::default()
        .with_validate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true)
        .with_record_length_limit(limit);
    let mut reader = LinearReader::new_with_options(options);
    let mut rest = bytes;
    let mut counts: HashMap<u16, u64> = HashMap::new();
    let at = |rest: &[u8]| record_before(bytes, bytes.len() - rest.len());
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| (e, at(rest)))? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { data, opcode } => {
                let record = mcap::parse_record(opcode, data).map_err(|e| (e, at(rest)))?;
                if let Record::Message { header, .. } = record {
                    *counts.entry(header.channel_id).or_default() += 1;
                }
            }
        }
    }
    Ok(counts)
}
