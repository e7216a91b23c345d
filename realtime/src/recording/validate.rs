//! The whole-file check that [`McapReader::open`](super::McapReader::open)
//! runs: every record parsed, chunk and section CRCs checked, messages
//! counted per channel — with every record length bounded.
//!
//! (The `mcap` crate's `MessageStream` sets no record-length limit inside
//! chunks, so one damaged length field there makes it try to allocate
//! exabytes and abort the process; the sans-I/O reader used here takes a
//! limit.)

use std::collections::HashMap;

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

/// Messages per channel id of the MCAP file in `bytes`, after checking it
/// end to end. No record (or decompressed chunk) may exceed `limit` bytes.
pub(crate) fn count_messages(bytes: &[u8], limit: usize) -> mcap::McapResult<HashMap<u16, u64>> {
    let options = LinearReaderOptions::default()
        .with_validate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true)
        .with_record_length_limit(limit);
    let mut reader = LinearReader::new_with_options(options);
    let mut rest = bytes;
    let mut counts: HashMap<u16, u64> = HashMap::new();
    while let Some(event) = reader.next_event() {
        match event? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { data, opcode } => {
                let record = mcap::parse_record(opcode, data)?;
                if let Record::Message { header, .. } = record {
                    *counts.entry(header.channel_id).or_default() += 1;
                }
            }
        }
    }
    Ok(counts)
}
