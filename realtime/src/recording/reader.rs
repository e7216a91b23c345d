//! [`McapReader`]: an MCAP recording read fully into memory, its channels
//! and metadata, and typed messages of one topic in log-time order.

use std::collections::BTreeMap;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use mcap::sans_io::indexed_reader::{
    IndexedReadEvent, IndexedReader, IndexedReaderOptions, ReadOrder,
};
use serde::de::DeserializeOwned;

use super::error::{McapCause, McapReadError};
use super::validate::{RecordAt, count_messages, record_before};
use super::writer::MESSAGE_ENCODING;

/// One channel of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelInfo {
    /// Channel id in the file.
    pub id: u16,
    /// Topic.
    pub topic: String,
    /// Message encoding (`json` for files written by
    /// [`McapWriter`](super::McapWriter)).
    pub message_encoding: String,
    /// Schema name (empty when the channel has no schema).
    pub schema_name: String,
    /// Schema encoding (`jsonschema` for files written here).
    pub schema_encoding: String,
    /// Schema text (lossy UTF-8).
    pub schema: String,
    /// Key–value metadata of the channel record.
    pub metadata: BTreeMap<String, String>,
    /// Messages on the channel.
    pub message_count: u64,
}

/// One file-level metadata record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MetadataRecord {
    /// Record name, e.g. `run` or `recording`.
    pub name: String,
    /// Its entries.
    pub entries: BTreeMap<String, String>,
}

/// A decoded message with its header fields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recorded<T> {
    /// Log time as written.
    pub log_time_ns: u64,
    /// Publish time as written.
    pub publish_time_ns: u64,
    /// Sequence number as written.
    pub sequence: u32,
    /// The decoded value.
    pub value: T,
}

/// A complete MCAP recording held in memory.
///
/// [`open`](Self::open) reads the whole file and checks it before anything
/// is used: the summary and footer must be present (a truncated or
/// unfinished file fails here), every record must parse within bounded
/// lengths, the chunk, data-section and summary CRCs must match, and each
/// channel's message count must agree with the summary. So a replay fails
/// before it starts, not halfway through.
///
/// JSON floats decode to the exact `f64` that was written (`serde_json`
/// with `float_roundtrip`).
///
/// # Real-time
/// NOT cycle-safe: file I/O, allocation, decompression and JSON decoding.
/// Read before the loop starts and hand the decoded values to it.
#[derive(Debug)]
pub struct McapReader {
    path: PathBuf,
    bytes: Vec<u8>,
    summary: mcap::Summary,
    channels: Vec<ChannelInfo>,
    metadata: Vec<MetadataRecord>,
    record_limit: usize,
}

impl McapReader {
    /// Read and check the file at `path`.
    ///
    /// # Real-time
    /// NOT cycle-safe.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, McapReadError> {
        let path = path.as_ref().to_path_buf();
        let bytes = std::fs::read(&path).map_err(|source| McapReadError::Read {
            path: path.clone(),
            source,
        })?;
        let file_len = bytes.len() as u64;
        let corrupt = |what: &str, at: Option<RecordAt>, source| McapReadError::Corrupt {
            path: path.clone(),
            what: what.to_owned(),
            at: at.map(Box::new),
            file_len,
            source: McapCause(source),
        };
        if !bytes.starts_with(mcap::MAGIC) {
            let what = if bytes.len() < mcap::MAGIC.len() {
                "the file is shorter than the MCAP magic bytes it must start with (truncated, \
                 or not a recording)"
            } else {
                "it does not start with the MCAP magic bytes (not an MCAP recording, or its \
                 first bytes are damaged)"
            };
            return Err(corrupt(what, None, mcap::McapError::BadMagic));
        }
        let summary = mcap::Summary::read(&bytes)
            .map_err(|e| {
                let what = match e {
                    mcap::McapError::BadMagic | mcap::McapError::UnexpectedEof => {
                        "it does not end with the MCAP footer and magic bytes: the file is \
                         truncated (cut short, or the recording was not finished), or its last \
                         bytes are damaged"
                    }
                    _ => {
                        "the summary section at the end of the file (channels, counts, \
                          indexes) cannot be read"
                    }
                };
                corrupt(what, None, e)
            })?
            .ok_or_else(|| McapReadError::NoSummary { path: path.clone() })?;

        let mut metadata = Vec::with_capacity(summary.metadata_indexes.len());
        for index in &summary.metadata_indexes {
            let record = mcap::read::metadata(&bytes, index).map_err(|e| {
                let at = usize::try_from(index.offset)
                    .ok()
                    .and_then(|o| record_before(&bytes, o.saturating_add(1)));
                corrupt(
                    &format!("the metadata record `{}` cannot be read", index.name),
                    at,
                    e,
                )
            })?;
            metadata.push(MetadataRecord {
                name: record.name,
                entries: record.metadata,
            });
        }

        // Bound every record by the file size or the largest chunk the
        // (CRC-checked) summary declares, then check the whole file.
        let limit = summary
            .chunk_indexes
            .iter()
            .map(|c| usize::try_from(c.uncompressed_size).unwrap_or(usize::MAX))
            .fold(bytes.len(), usize::max);
        let counts = count_messages(&bytes, limit).map_err(|(e, at)| {
            if let (mcap::McapError::BadDataCrc { .. }, Some(a)) = (&e, at) {
                let what = format!(
                    "the data section's CRC does not match: a byte from {} to {} (in a record \
                     no other CRC covers) is damaged",
                    mcap::MAGIC.len(),
                    a.offset.saturating_sub(1)
                );
                return corrupt(&what, at, e);
            }
            let what = match e {
                mcap::McapError::BadChunkCrc { .. } => "a chunk's CRC does not match its content",
                mcap::McapError::DecompressionError(_) => "a chunk does not decompress",
                mcap::McapError::BadDataCrc { .. } => {
                    "the data section's CRC does not match (a byte before the record named is \
                     damaged)"
                }
                mcap::McapError::BadSummaryCrc { .. } => "the summary section's CRC does not match",
                mcap::McapError::RecordTooLarge { .. } | mcap::McapError::ChunkTooLarge(_) => {
                    "a record's length field is impossible (larger than the file or its chunk)"
                }
                mcap::McapError::UnexpectedEof => {
                    "the file ends in the middle of a record (truncated)"
                }
                mcap::McapError::UnexpectedEoc => "a chunk ends in the middle of a record",
                _ => "a record does not parse",
            };
            corrupt(what, at, e)
        })?;

        let mut channels: Vec<ChannelInfo> = summary
            .channels
            .values()
            .map(|c| {
                let (schema_name, schema_encoding, schema) = match &c.schema {
                    Some(s) => (
                        s.name.clone(),
                        s.encoding.clone(),
                        String::from_utf8_lossy(&s.data).into_owned(),
                    ),
                    None => Default::default(),
                };
                ChannelInfo {
                    id: c.id,
                    topic: c.topic.clone(),
                    message_encoding: c.message_encoding.clone(),
                    schema_name,
                    schema_encoding,
                    schema,
                    metadata: c.metadata.clone(),
                    message_count: counts.get(&c.id).copied().unwrap_or(0),
                }
            })
            .collect();
        channels.sort_by_key(|c| c.id);
        if let Some(stats) = &summary.stats {
            for c in &channels {
                let expected = stats
                    .channel_message_counts
                    .get(&c.id)
                    .copied()
                    .unwrap_or(0);
                if expected != c.message_count {
                    return Err(McapReadError::CountMismatch {
                        path,
                        topic: c.topic.clone(),
                        expected,
                        found: c.message_count,
                    });
                }
            }
        }
        Ok(Self {
            path,
            bytes,
            summary,
            channels,
            metadata,
            record_limit: limit,
        })
    }

    /// The file read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Channels, by id.
    pub fn channels(&self) -> &[ChannelInfo] {
        &self.channels
    }

    /// The channel on `topic`, if any.
    pub fn channel(&self, topic: &str) -> Option<&ChannelInfo> {
        self.channels.iter().find(|c| c.topic == topic)
    }

    /// Topics, in channel-id order.
    pub fn topics(&self) -> Vec<&str> {
        self.channels.iter().map(|c| c.topic.as_str()).collect()
    }

    /// Metadata records, in file order.
    pub fn metadata(&self) -> &[MetadataRecord] {
        &self.metadata
    }

    /// Entries of the first metadata record called `name`.
    pub fn metadata_named(&self, name: &str) -> Option<&BTreeMap<String, String>> {
        self.metadata
            .iter()
            .find(|m| m.name == name)
            .map(|m| &m.entries)
    }

    /// Messages of `topic` in log-time order (equal log times: file order),
    /// each decoded as `T`. Errors name the file, topic and message index.
    ///
    /// # Real-time
    /// NOT cycle-safe.
    pub fn messages<T: DeserializeOwned>(
        &self,
        topic: &str,
    ) -> Result<Messages<'_, T>, McapReadError> {
        let channel = self
            .channel(topic)
            .ok_or_else(|| McapReadError::UnknownTopic {
                path: self.path.clone(),
                topic: topic.to_owned(),
                available: self.topics().into_iter().map(str::to_owned).collect(),
            })?;
        if channel.message_encoding != MESSAGE_ENCODING {
            return Err(McapReadError::Encoding {
                path: self.path.clone(),
                topic: topic.to_owned(),
                encoding: channel.message_encoding.clone(),
            });
        }
        let mut options = IndexedReaderOptions::new()
            .with_order(ReadOrder::LogTime)
            .include_topics([topic]);
        options.record_length_limit = Some(self.record_limit);
        let indexed =
            IndexedReader::new_with_options(&self.summary, options).map_err(|source| {
                McapReadError::Message {
                    path: self.path.clone(),
                    topic: topic.to_owned(),
                    index: 0,
                    source: McapCause(source),
                }
            })?;
        Ok(Messages {
            reader: self,
            channel,
            indexed,
            index: 0,
            done: false,
            _type: PhantomData,
        })
    }

    /// All messages of `topic`, decoded as `T`, in log-time order.
    ///
    /// # Real-time
    /// NOT cycle-safe.
    pub fn read_all<T: DeserializeOwned>(
        &self,
        topic: &str,
    ) -> Result<Vec<Recorded<T>>, McapReadError> {
        self.messages(topic)?.collect()
    }
}

/// Iterator over the decoded messages of one topic; see
/// [`McapReader::messages`]. Ends after the first error.
///
/// # Real-time
/// NOT cycle-safe (decompresses chunks, decodes JSON, allocates).
pub struct Messages<'r, T> {
    reader: &'r McapReader,
    channel: &'r ChannelInfo,
    indexed: IndexedReader,
    index: u64,
    done: bool,
    _type: PhantomData<fn() -> T>,
}

impl<T> std::fmt::Debug for Messages<'_, T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Messages")
            .field("path", &self.reader.path)
            .field("topic", &self.channel.topic)
            .field("index", &self.index)
            .finish_non_exhaustive()
    }
}

enum Step<T> {
    Chunk { offset: u64, length: usize },
    Message(Recorded<Result<T, serde_json::Error>>),
    Failed(mcap::McapError),
    End,
}

impl<T: DeserializeOwned> Messages<'_, T> {
    fn fail(&mut self, source: mcap::McapError) -> Option<Result<Recorded<T>, McapReadError>> {
        self.done = true;
        Some(Err(McapReadError::Message {
            path: self.reader.path.clone(),
            topic: self.channel.topic.clone(),
            index: self.index,
            source: McapCause(source),
        }))
    }
}

impl<T: DeserializeOwned> Iterator for Messages<'_, T> {
    type Item = Result<Recorded<T>, McapReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        loop {
            let step = match self.indexed.next_event() {
                None => Step::End,
                Some(Err(e)) => Step::Failed(e),
                Some(Ok(IndexedReadEvent::ReadChunkRequest { offset, length })) => {
                    Step::Chunk { offset, length }
                }
                Some(Ok(IndexedReadEvent::Message { header, data })) => {
                    if header.channel_id != self.channel.id {
                        continue;
                    }
                    Step::Message(Recorded {
                        log_time_ns: header.log_time,
                        publish_time_ns: header.publish_time,
                        sequence: header.sequence,
                        value: serde_json::from_slice::<T>(data),
                    })
                }
            };
            match step {
                Step::Chunk { offset, length } => {
                    let bytes = &self.reader.bytes;
                    let slice = usize::try_from(offset)
                        .ok()
                        .and_then(|start| bytes.get(start..start.checked_add(length)?));
                    let Some(slice) = slice else {
                        return self.fail(mcap::McapError::BadIndex);
                    };
                    if let Err(e) = self.indexed.insert_chunk_record_data(offset, slice) {
                        return self.fail(e);
                    }
                }
                Step::Failed(e) => return self.fail(e),
                Step::Message(m) => {
                    let index = self.index;
                    self.index += 1;
                    return Some(match m.value {
                        Ok(value) => Ok(Recorded {
                            log_time_ns: m.log_time_ns,
                            publish_time_ns: m.publish_time_ns,
                            sequence: m.sequence,
                            value,
                        }),
                        Err(source) => {
                            self.done = true;
                            Err(McapReadError::Decode {
                                path: self.reader.path.clone(),
                                topic: self.channel.topic.clone(),
                                index,
                                type_name: std::any::type_name::<T>(),
                                source,
                            })
                        }
                    });
                }
                Step::End => {
                    self.done = true;
                    if self.index != self.channel.message_count {
                        return Some(Err(McapReadError::CountMismatch {
                            path: self.reader.path.clone(),
                            topic: self.channel.topic.clone(),
                            expected: self.channel.message_count,
                            found: self.index,
                        }));
                    }
                    return None;
                }
            }
        }
    }
}
