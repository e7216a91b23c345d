//! [`McapWriter`]: an MCAP file of JSON messages with JSON Schemas, and
//! [`TypedChannel`], the handle that fixes a channel's Rust type.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use mcap::records::{MessageHeader, Metadata};
use serde::Serialize;

use super::error::McapWriteError;
use super::finite::first_non_finite;

/// Message encoding of every channel written here.
pub const MESSAGE_ENCODING: &str = "json";
/// Schema encoding of every channel written here (Foxglove shows it).
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// Chunk compression of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ChunkCompression {
    /// Zstandard (default): readers need zstd (Python: `zstandard`).
    #[default]
    Zstd,
    /// Uncompressed chunks.
    None,
}

/// Handle of a channel registered on one [`McapWriter`]; `T` is the only
/// type [`McapWriter::write`] accepts on it.
///
/// Valid only with the writer that made it (checked at every write).
///
/// # Real-time
/// NOT cycle-safe (cloning copies the topic string); it belongs to the
/// recorder thread with the writer.
#[derive(Debug)]
pub struct TypedChannel<T> {
    writer_id: u64,
    channel_id: u16,
    topic: String,
    _type: PhantomData<fn(&T)>,
}

impl<T> Clone for TypedChannel<T> {
    fn clone(&self) -> Self {
        Self {
            writer_id: self.writer_id,
            channel_id: self.channel_id,
            topic: self.topic.clone(),
            _type: PhantomData,
        }
    }
}

impl<T> TypedChannel<T> {
    /// The channel's topic.
    pub fn topic(&self) -> &str {
        &self.topic
    }
}

static NEXT_WRITER_ID: AtomicU64 = AtomicU64::new(1);

/// Writes an MCAP file: channels of JSON messages (`json`) described by JSON
/// Schemas (`jsonschema`), plus named metadata records; readable by
/// [`McapReader`](super::McapReader), the Python `mcap` package and Foxglove.
///
/// Floats are written with the shortest text that reads back to the same
/// bits (`serde_json`, `float_roundtrip` on the read side). NaN and ±∞ have
/// no JSON form: [`write`](Self::write) rejects them with
/// [`McapWriteError::NonFinite`] naming the field, rather than writing
/// `null` and breaking replay. Integers are exact in the file; note that
/// JavaScript viewers (Foxglove) show integers above 2^53 rounded.
///
/// Call [`finish`](Self::finish): a writer dropped unfinished still tries to
/// write the summary, but cannot report a failure.
///
/// # Real-time
/// NOT cycle-safe: allocates, serialises, compresses and does file I/O. Use
/// it on a recorder thread fed by the telemetry queue
/// ([`record_to_mcap`](super::record_to_mcap)).
pub struct McapWriter {
    path: PathBuf,
    id: u64,
    inner: mcap::Writer<BufWriter<File>>,
    /// Topic and messages written so far, by channel id.
    channels: BTreeMap<u16, (String, u64)>,
    buf: Vec<u8>,
}

impl std::fmt::Debug for McapWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapWriter")
            .field("path", &self.path)
            .field("channels", &self.channels)
            .finish_non_exhaustive()
    }
}

impl McapWriter {
    /// Create (or truncate) `path` with zstd-compressed chunks.
    ///
    /// # Real-time
    /// NOT cycle-safe (file I/O).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, McapWriteError> {
        Self::create_with(path, ChunkCompression::default())
    }

    /// Create (or truncate) `path` with the given chunk compression.
    /// Compression runs on the calling thread (no zstd worker threads).
    ///
    /// # Real-time
    /// NOT cycle-safe (file I/O).
    pub fn create_with(
        path: impl AsRef<Path>,
        compression: ChunkCompression,
    ) -> Result<Self, McapWriteError> {
        let path = path.as_ref().to_path_buf();
        let file = File::create(&path).map_err(|source| McapWriteError::Create {
            path: path.clone(),
            source,
        })?;
        let options = mcap::WriteOptions::new()
            .library(format!(
                "catenary-realtime/{} {}",
                env!("CARGO_PKG_VERSION"),
                mcap::LIBRARY_IDENTIFIER
            ))
            .compression(match compression {
                ChunkCompression::Zstd => Some(mcap::Compression::Zstd),
                ChunkCompression::None => None,
            })
            .compression_threads(0);
        let inner =
            options
                .create(BufWriter::new(file))
                .map_err(|source| McapWriteError::Mcap {
                    path: path.clone(),
                    action: "write the MCAP header".to_owned(),
                    source,
                })?;
        Ok(Self {
            path,
            id: NEXT_WRITER_ID.fetch_add(1, Ordering::Relaxed),
            inner,
            channels: BTreeMap::new(),
            buf: Vec::with_capacity(1024),
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Register a channel on `topic` whose messages are `T` as JSON, described
    /// by `json_schema` (a JSON Schema document, hand-written or generated;
    /// checked to be valid JSON) under the name `schema_name`.
    ///
    /// Topics are unique within a file.
    ///
    /// # Real-time
    /// NOT cycle-safe.
    pub fn add_channel<T: Serialize>(
        &mut self,
        topic: &str,
        schema_name: &str,
        json_schema: &str,
    ) -> Result<TypedChannel<T>, McapWriteError> {
        self.add_channel_with_metadata(topic, schema_name, json_schema, &BTreeMap::new())
    }

    /// [`add_channel`](Self::add_channel) with key–value metadata on the
    /// channel record (e.g. units).
    ///
    /// # Real-time
    /// NOT cycle-safe.
    pub fn add_channel_with_metadata<T: Serialize>(
        &mut self,
        topic: &str,
        schema_name: &str,
        json_schema: &str,
        metadata: &BTreeMap<String, String>,
    ) -> Result<TypedChannel<T>, McapWriteError> {
        if self.channels.values().any(|(t, _)| t == topic) {
            return Err(McapWriteError::DuplicateTopic {
                path: self.path.clone(),
                topic: topic.to_owned(),
            });
        }
        serde_json::from_str::<serde::de::IgnoredAny>(json_schema).map_err(|source| {
            McapWriteError::InvalidSchema {
                path: self.path.clone(),
                topic: topic.to_owned(),
                source,
            }
        })?;
        let schema_id = self
            .inner
            .add_schema(schema_name, SCHEMA_ENCODING, json_schema.as_bytes())
            .map_err(|source| {
                self.mcap_error(format!("add the schema of topic `{topic}`"), source)
            })?;
        let channel_id = self
            .inner
            .add_channel(schema_id, topic, MESSAGE_ENCODING, metadata)
            .map_err(|source| self.mcap_error(format!("add the channel `{topic}`"), source))?;
        self.channels.insert(channel_id, (topic.to_owned(), 0));
        Ok(TypedChannel {
            writer_id: self.id,
            channel_id,
            topic: topic.to_owned(),
            _type: PhantomData,
        })
    }

    /// Write `value` as one message on `channel`.
    ///
    /// `log_time_ns` is when it was recorded (readers order by it),
    /// `publish_time_ns` when it was produced, `sequence` its sequence number
    /// (e.g. the cycle's); all three are stored as given.
    ///
    /// Fails without writing anything if a float in `value` is NaN or
    /// infinite ([`McapWriteError::NonFinite`]).
    ///
    /// # Real-time
    /// NOT cycle-safe (serialises, may compress a chunk and write the file).
    pub fn write<T: Serialize>(
        &mut self,
        channel: &TypedChannel<T>,
        log_time_ns: u64,
        publish_time_ns: u64,
        sequence: u32,
        value: &T,
    ) -> Result<(), McapWriteError> {
        let index = match self.channels.get(&channel.channel_id) {
            Some(&(_, count)) if channel.writer_id == self.id => count,
            _ => return Err(self.foreign(channel)),
        };
        if let Some((field, v)) = first_non_finite(value) {
            return Err(McapWriteError::NonFinite {
                path: self.path.clone(),
                topic: channel.topic.clone(),
                index,
                field,
                value: v,
            });
        }
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, value).map_err(|source| {
            McapWriteError::Serialize {
                path: self.path.clone(),
                topic: channel.topic.clone(),
                index,
                source,
            }
        })?;
        let header = MessageHeader {
            channel_id: channel.channel_id,
            sequence,
            log_time: log_time_ns,
            publish_time: publish_time_ns,
        };
        if let Err(source) = self.inner.write_to_known_channel(&header, &self.buf) {
            return Err(self.mcap_error(
                format!("write message {index} of topic `{}`", channel.topic),
                source,
            ));
        }
        if let Some((_, count)) = self.channels.get_mut(&channel.channel_id) {
            *count += 1;
        }
        Ok(())
    }

    /// Messages written so far on `channel`.
    pub fn written<T>(&self, channel: &TypedChannel<T>) -> u64 {
        if channel.writer_id != self.id {
            return 0;
        }
        self.channels.get(&channel.channel_id).map_or(0, |c| c.1)
    }

    /// Add a file-level metadata record `name` (e.g. `run` with the
    /// configuration text, its hash and the program version). Several
    /// records may share a name; readers see them in write order.
    ///
    /// # Real-time
    /// NOT cycle-safe.
    pub fn add_metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), McapWriteError> {
        let record = Metadata {
            name: name.to_owned(),
            metadata,
        };
        self.inner.write_metadata(&record).map_err(|source| {
            self.mcap_error(format!("write the metadata record `{name}`"), source)
        })
    }

    /// Write the summary (indexes, statistics) and footer, and flush the
    /// file. The file is complete only after this returns `Ok`.
    ///
    /// # Real-time
    /// NOT cycle-safe.
    pub fn finish(mut self) -> Result<(), McapWriteError> {
        self.inner
            .finish()
            .map_err(|source| self.mcap_error("write the summary and footer".to_owned(), source))?;
        let path = self.path.clone();
        let mut out = self.inner.into_inner();
        out.flush()
            .map_err(|source| McapWriteError::Flush { path, source })
    }

    fn mcap_error(&self, action: String, source: mcap::McapError) -> McapWriteError {
        McapWriteError::Mcap {
            path: self.path.clone(),
            action,
            source,
        }
    }

    fn foreign<T>(&self, channel: &TypedChannel<T>) -> McapWriteError {
        McapWriteError::ForeignChannel {
            path: self.path.clone(),
            topic: channel.topic.clone(),
        }
    }
}
