//! MCAP recording tests: telemetry queue → recorder thread → file → reader,
//! bit-exact floats, metadata, damaged files, wrong types, and the Python
//! `mcap` package as a real peer.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use catenary_realtime::recording::{
    self, ChunkCompression, McapReadError, McapReader, McapWriteError, McapWriter, Stamp,
};
use catenary_realtime::telemetry::{self, RecorderConfig};
use proptest::prelude::*;
use serde::{Deserialize, Serialize};

/// A cycle sample as the emulator would send it: `Copy`, small.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Sample {
    cycle: u32,
    deadline_ns: u64,
    input: f64,
    outputs: [f64; 3],
    overrun: bool,
}

const SAMPLE_SCHEMA: &str = r#"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "Sample",
  "type": "object",
  "properties": {
    "cycle": {"type": "integer", "minimum": 0},
    "deadline_ns": {"type": "integer", "minimum": 0},
    "input": {"type": "number"},
    "outputs": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
    "overrun": {"type": "boolean"}
  },
  "required": ["cycle", "deadline_ns", "input", "outputs", "overrun"]
}"#;

const TOPIC: &str = "/emulator/cycle";
const PERIOD_NS: u64 = 1_000_000;

/// Awkward finite values: non-terminating decimals, subnormals, signed
/// zero, extremes, integers around 2^53.
const AWKWARD: [f64; 20] = [
    0.1,
    0.2,
    0.3,
    1.0 / 3.0,
    -0.0,
    0.0,
    1e-310,
    -1e-310,
    5e-324,
    f64::MIN_POSITIVE,
    f64::MAX,
    f64::MIN,
    f64::EPSILON,
    9_007_199_254_740_992.0,  // 2^53
    9_007_199_254_740_991.0,  // 2^53 - 1
    9_007_199_254_740_994.0,  // 2^53 + 2
    18_014_398_509_481_982.0, // near 2^54
    std::f64::consts::PI,
    123_456.789e300,
    -2.5e-308,
];

fn temp_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("recording-{name}.mcap"))
}

fn sample(i: u32) -> Sample {
    let a = AWKWARD[i as usize % AWKWARD.len()];
    Sample {
        cycle: i,
        deadline_ns: 5_000_000 + u64::from(i) * PERIOD_NS,
        input: a,
        outputs: [a * 0.5, -a, f64::from(i) * 0.1],
        overrun: matches!(i % 7, 0),
    }
}

fn stamp(s: &Sample) -> Stamp {
    Stamp {
        log_time_ns: s.deadline_ns,
        publish_time_ns: s.deadline_ns + 1_000,
        sequence: s.cycle,
    }
}

fn bits(s: &Sample) -> (u32, u64, u64, [u64; 3], bool) {
    (
        s.cycle,
        s.deadline_ns,
        s.input.to_bits(),
        s.outputs.map(f64::to_bits),
        s.overrun,
    )
}

/// Record `n` samples through the telemetry queue and the recorder thread,
/// waiting for room rather than dropping (the test wants all of them).
fn record_through_queue(path: &Path, n: u32) -> recording::RecordingCounts {
    let mut writer = McapWriter::create(path).expect("create");
    writer
        .add_metadata(
            "run",
            BTreeMap::from([
                ("config".to_owned(), "period_ns = 1000000\n".to_owned()),
                ("version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
            ]),
        )
        .expect("metadata");
    let channel = writer
        .add_channel::<Sample>(TOPIC, "Sample", SAMPLE_SCHEMA)
        .expect("channel");
    let (tx, rx) = telemetry::channel::<Sample>(256).expect("capacity > 0");
    let config = RecorderConfig {
        poll_interval_ns: 100_000,
        ..RecorderConfig::default()
    };
    let recorder =
        recording::record_channel_to_mcap(rx, writer, config, channel, stamp).expect("spawn");
    for i in 0..n {
        while !tx.try_send(sample(i)) {
            std::thread::yield_now();
        }
    }
    drop(tx);
    recorder.finish().expect("finish")
}

#[test]
fn queue_to_file_round_trip_is_bit_exact() {
    let path = temp_file("round-trip");
    let n = 3_000;
    let counts = record_through_queue(&path, n);
    assert_eq!(counts.written, u64::from(n));
    assert_eq!(counts.failed, 0);
    // Waiting for room still counts the refused sends as drops.
    assert_eq!(counts.received, u64::from(n));

    let reader = McapReader::open(&path).expect("open");
    let info = reader.channel(TOPIC).expect("channel");
    assert_eq!(info.message_encoding, "json");
    assert_eq!(info.schema_encoding, "jsonschema");
    assert_eq!(info.schema_name, "Sample");
    assert_eq!(info.schema, SAMPLE_SCHEMA);
    assert_eq!(info.message_count, u64::from(n));
    assert_eq!(reader.topics(), [TOPIC]);

    let back = reader.read_all::<Sample>(TOPIC).expect("read");
    assert_eq!(back.len(), n as usize);
    for (i, m) in back.iter().enumerate() {
        let want = sample(i as u32);
        assert_eq!(bits(&m.value), bits(&want), "message {i}");
        assert_eq!((m.log_time_ns, m.sequence), (want.deadline_ns, want.cycle));
        assert_eq!(m.publish_time_ns, want.deadline_ns + 1_000);
    }

    let run = reader.metadata_named("run").expect("run metadata");
    assert_eq!(run["config"], "period_ns = 1000000\n");
    let rec = reader
        .metadata_named("recording")
        .expect("recording metadata");
    assert_eq!(rec["written"], n.to_string());
    assert_eq!(rec["received"], n.to_string());
    assert_eq!(rec["dropped"], counts.dropped.to_string());
    assert_eq!(rec["failed"], "0");
    assert!(!rec.contains_key("first_error"));
    let names: Vec<&str> = reader.metadata().iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["run", "recording"]);
}

#[test]
fn full_queue_drops_are_counted_in_the_file() {
    let path = temp_file("drops");
    let mut writer = McapWriter::create(&path).expect("create");
    let channel = writer
        .add_channel::<Sample>(TOPIC, "Sample", SAMPLE_SCHEMA)
        .expect("channel");
    let (tx, rx) = telemetry::channel::<Sample>(8).expect("capacity > 0");
    // Fill before the recorder starts: it cannot keep up.
    let accepted = (0..20).filter(|&i| tx.try_send(sample(i))).count();
    assert_eq!(accepted, 8);
    let recorder =
        recording::record_channel_to_mcap(rx, writer, RecorderConfig::default(), channel, stamp)
            .expect("spawn");
    drop(tx);
    let counts = recorder.finish().expect("finish");
    assert_eq!(
        (counts.received, counts.dropped, counts.written),
        (8, 12, 8)
    );

    let reader = McapReader::open(&path).expect("open");
    let rec = reader
        .metadata_named("recording")
        .expect("recording metadata");
    assert_eq!(
        (rec["received"].as_str(), rec["dropped"].as_str()),
        ("8", "12")
    );
    assert_eq!(reader.read_all::<Sample>(TOPIC).expect("read").len(), 8);
}

/// Write `values` as one message each (uncompressed or zstd), read back.
fn float_round_trip(values: &[f64], compression: ChunkCompression, name: &str) -> Vec<f64> {
    let path = temp_file(name);
    let mut writer = McapWriter::create_with(&path, compression).expect("create");
    let channel = writer
        .add_channel::<f64>("/x", "number", r#"{"type":"number"}"#)
        .expect("channel");
    for (i, v) in values.iter().enumerate() {
        writer
            .write(&channel, i as u64, i as u64, i as u32, v)
            .expect("write");
    }
    assert_eq!(writer.written(&channel), values.len() as u64);
    writer.finish().expect("finish");
    let reader = McapReader::open(&path).expect("open");
    let back = reader
        .read_all::<f64>("/x")
        .expect("read")
        .into_iter()
        .map(|m| m.value)
        .collect();
    std::fs::remove_file(&path).ok();
    back
}

#[test]
fn awkward_floats_round_trip_bit_exact() {
    let mut values = AWKWARD.to_vec();
    // Neighbours of every awkward value, and a sweep of decades.
    for v in AWKWARD {
        values.push(f64::from_bits(v.to_bits().wrapping_add(1)));
        values.push(f64::from_bits(v.to_bits().wrapping_sub(1)));
    }
    values.retain(|v| v.is_finite());
    values.extend((-320..=308).map(|e| 1.7 * 10f64.powi(e)));
    for compression in [ChunkCompression::Zstd, ChunkCompression::None] {
        let back = float_round_trip(&values, compression, &format!("awkward-{compression:?}"));
        assert_eq!(back.len(), values.len());
        for (v, b) in values.iter().zip(&back) {
            assert_eq!(v.to_bits(), b.to_bits(), "{v:e} read back as {b:e}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn any_finite_f64_round_trips_bit_exact(
        raw in proptest::collection::vec(any::<u64>(), 1..64),
    ) {
        let values: Vec<f64> = raw.into_iter().map(f64::from_bits).filter(|v| v.is_finite()).collect();
        let back = float_round_trip(&values, ChunkCompression::Zstd, "proptest");
        prop_assert_eq!(
            values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            back.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }
}

#[test]
fn non_finite_floats_are_rejected_at_write_naming_the_field() {
    let path = temp_file("non-finite");
    let mut writer = McapWriter::create(&path).expect("create");
    let channel = writer
        .add_channel::<Sample>(TOPIC, "Sample", SAMPLE_SCHEMA)
        .expect("channel");
    let good = sample(1);
    writer.write(&channel, 1, 1, 1, &good).expect("finite");
    let mut bad = sample(2);
    bad.outputs[1] = f64::NAN;
    let err = writer
        .write(&channel, 2, 2, 2, &bad)
        .expect_err("NaN rejected");
    match &err {
        McapWriteError::NonFinite {
            topic,
            index,
            field,
            value,
            ..
        } => {
            assert_eq!(
                (topic.as_str(), *index, field.as_str()),
                (TOPIC, 1, "outputs[1]")
            );
            assert!(value.is_nan());
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("recording-non-finite.mcap") && text.contains("outputs[1]"),
        "{text}"
    );
    bad.outputs[1] = 0.0;
    bad.input = f64::NEG_INFINITY;
    assert!(matches!(
        writer.write(&channel, 2, 2, 2, &bad),
        Err(McapWriteError::NonFinite { ref field, .. }) if field == "input"
    ));
    writer.finish().expect("finish");
    // Nothing of the rejected messages reached the file.
    let back = McapReader::open(&path)
        .expect("open")
        .read_all::<Sample>(TOPIC)
        .expect("read");
    assert_eq!(back.len(), 1);
    assert_eq!(bits(&back[0].value), bits(&good));
}

#[test]
fn recorder_counts_failed_samples_and_still_finishes_the_file() {
    let path = temp_file("failed-samples");
    let mut writer = McapWriter::create(&path).expect("create");
    let channel = writer
        .add_channel::<Sample>(TOPIC, "Sample", SAMPLE_SCHEMA)
        .expect("channel");
    let (tx, rx) = telemetry::channel::<Sample>(16).expect("capacity > 0");
    let recorder =
        recording::record_channel_to_mcap(rx, writer, RecorderConfig::default(), channel, stamp)
            .expect("spawn");
    for i in 0..10 {
        let mut s = sample(i);
        if i == 4 {
            s.input = f64::INFINITY;
        }
        while !tx.try_send(s) {
            std::thread::yield_now();
        }
    }
    drop(tx);
    let err = recorder.finish().expect_err("one sample failed");
    match &err {
        McapWriteError::SamplesFailed { failed, first } => {
            assert_eq!(*failed, 1);
            assert!(
                matches!(**first, McapWriteError::NonFinite { index: 4, .. }),
                "{first:?}"
            );
        }
        other => panic!("expected SamplesFailed, got {other:?}"),
    }
    let reader = McapReader::open(&path).expect("the file is complete");
    let rec = reader
        .metadata_named("recording")
        .expect("recording metadata");
    assert_eq!(
        (rec["written"].as_str(), rec["failed"].as_str()),
        ("9", "1")
    );
    assert!(
        rec["first_error"].contains("input"),
        "{}",
        rec["first_error"]
    );
    assert_eq!(reader.read_all::<Sample>(TOPIC).expect("read").len(), 9);
}

#[test]
fn a_panicking_sample_closure_still_leaves_a_complete_file() {
    let path = temp_file("panicking-sink");
    let mut writer = McapWriter::create(&path).expect("create");
    let channel = writer
        .add_channel::<Sample>(TOPIC, "Sample", SAMPLE_SCHEMA)
        .expect("channel");
    let (tx, rx) = telemetry::channel::<Sample>(16).expect("capacity > 0");
    let recorder = recording::record_to_mcap(rx, writer, RecorderConfig::default(), move |w, s| {
        assert!(
            s.cycle != 3,
            "sink gives up at cycle 3 (intended by the test)"
        );
        let st = stamp(s);
        w.write(&channel, st.log_time_ns, st.publish_time_ns, st.sequence, s)
    })
    .expect("spawn");
    for i in 0..6 {
        while !tx.try_send(sample(i)) {
            std::thread::yield_now();
        }
    }
    drop(tx);
    let err = recorder.finish().expect_err("the sink panicked");
    assert!(matches!(err, McapWriteError::Recorder { .. }), "{err:?}");
    let reader = McapReader::open(&path).expect("the file is complete");
    let rec = reader
        .metadata_named("recording")
        .expect("recording metadata");
    assert_eq!(
        (rec["written"].as_str(), rec["recorder_panicked"].as_str()),
        ("3", "true")
    );
    assert_eq!(reader.read_all::<Sample>(TOPIC).expect("read").len(), 3);
}

#[test]
fn messages_come_back_in_log_time_order() {
    let path = temp_file("order");
    let mut writer = McapWriter::create(&path).expect("create");
    let channel = writer
        .add_channel::<u32>("/n", "n", r#"{"type":"integer"}"#)
        .expect("channel");
    let other = writer
        .add_channel::<u32>("/other", "n", r#"{"type":"integer"}"#)
        .expect("channel");
    for (seq, t) in [(0u32, 30u64), (1, 10), (2, 20), (3, 10)] {
        writer.write(&channel, t, t, seq, &seq).expect("write");
        writer
            .write(&other, t, t, seq, &(seq + 100))
            .expect("write");
    }
    writer.finish().expect("finish");
    let reader = McapReader::open(&path).expect("open");
    let got: Vec<(u64, u32)> = reader
        .read_all::<u32>("/n")
        .expect("read")
        .iter()
        .map(|m| (m.log_time_ns, m.value))
        .collect();
    // Equal log times keep file order.
    assert_eq!(got, [(10, 1), (10, 3), (20, 2), (30, 0)]);
}

#[test]
fn truncated_file_gives_a_clear_error() {
    let path = temp_file("whole");
    record_through_queue(&path, 200);
    let bytes = std::fs::read(&path).expect("read");
    let cut = temp_file("truncated");
    for len in [
        0,
        7,
        8,
        100,
        bytes.len() / 2,
        bytes.len() - 30,
        bytes.len() - 1,
    ] {
        std::fs::write(&cut, &bytes[..len]).expect("write");
        let err = McapReader::open(&cut).expect_err("truncated file rejected");
        let text = err.to_string();
        eprintln!("{len} bytes: {text}");
        assert!(text.contains("recording-truncated.mcap"), "{text}");
        assert!(
            matches!(
                err,
                McapReadError::Corrupt { .. } | McapReadError::NoSummary { .. }
            ),
            "{len} bytes: {err:?}"
        );
        if len > 16 {
            assert!(text.contains("truncated"), "{text}");
        }
    }
    let missing = McapReader::open(temp_file("does-not-exist")).expect_err("missing file");
    assert!(matches!(missing, McapReadError::Read { .. }), "{missing:?}");
}

#[test]
fn damaged_bytes_give_errors_not_panics() {
    let path = temp_file("intact");
    record_through_queue(&path, 200);
    let bytes = std::fs::read(&path).expect("read");
    let damaged = temp_file("damaged");
    let mut rejected = 0;
    let positions: Vec<usize> = (0..bytes.len()).step_by(7).collect();
    for &pos in &positions {
        let mut b = bytes.clone();
        b[pos] ^= 0x5a;
        std::fs::write(&damaged, &b).expect("write");
        // Either a clear error at open, or a file whose messages read (or
        // fail) cleanly: never a panic.
        let outcome = std::panic::catch_unwind(|| match McapReader::open(&damaged) {
            Err(e) => {
                // The whole chain reads as one line (no parser trace under it).
                let mut chain = e.to_string();
                let mut cause = std::error::Error::source(&e);
                while let Some(c) = cause {
                    chain.push_str(&format!(": {c}"));
                    cause = c.source();
                }
                assert!(!chain.contains('\n'), "flip at {pos}: {chain}");
                true
            }
            Ok(reader) => reader.read_all::<Sample>(TOPIC).is_err(),
        });
        match outcome {
            Ok(true) => rejected += 1,
            Ok(false) => {}
            Err(_) => panic!(
                "a flipped byte at {pos} of {} panicked the reader",
                bytes.len()
            ),
        }
    }
    // Chunks are CRC-checked: the great majority of flips are detected.
    assert!(
        rejected * 10 >= positions.len() * 9,
        "{rejected} of {} flips detected",
        positions.len()
    );
}

/// Same JSON shape as `Sample` except the input may be absent (`null`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct MaybeInput {
    cycle: u32,
    input: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct StrictInput {
    #[allow(dead_code)]
    cycle: u32,
    #[allow(dead_code)]
    input: f64,
}

#[test]
fn wrong_type_on_read_names_topic_and_index() {
    let path = temp_file("wrong-type");
    let mut writer = McapWriter::create(&path).expect("create");
    let channel = writer
        .add_channel::<MaybeInput>("/maybe", "MaybeInput", r#"{"type":"object"}"#)
        .expect("channel");
    for i in 0..10u32 {
        let input = (i != 6).then_some(f64::from(i));
        writer
            .write(
                &channel,
                u64::from(i),
                u64::from(i),
                i,
                &MaybeInput { cycle: i, input },
            )
            .expect("write");
    }
    writer.finish().expect("finish");
    let reader = McapReader::open(&path).expect("open");

    let mut messages = reader.messages::<StrictInput>("/maybe").expect("topic");
    for i in 0..6 {
        assert!(messages.next().expect("message").is_ok(), "message {i}");
    }
    let err = messages
        .next()
        .expect("message 6")
        .expect_err("null is not an f64");
    match &err {
        McapReadError::Decode { topic, index, .. } => {
            assert_eq!((topic.as_str(), *index), ("/maybe", 6))
        }
        other => panic!("expected Decode, got {other:?}"),
    }
    let text = err.to_string();
    eprintln!("{text}");
    assert!(
        text.contains("recording-wrong-type.mcap") && text.contains("`/maybe` message 6"),
        "{text}"
    );
    assert!(
        messages.next().is_none(),
        "the iterator ends after an error"
    );

    // A different struct altogether fails at the first message.
    let err = reader
        .read_all::<Sample>("/maybe")
        .expect_err("not a Sample");
    assert!(
        matches!(err, McapReadError::Decode { index: 0, .. }),
        "{err:?}"
    );

    let err = reader
        .read_all::<Sample>("/nope")
        .expect_err("no such topic");
    assert!(
        err.to_string().contains("/maybe"),
        "lists the topics: {err}"
    );
}

#[test]
fn channel_registration_errors() {
    let path = temp_file("registration");
    let mut writer = McapWriter::create(&path).expect("create");
    let mut other = McapWriter::create(temp_file("registration-other")).expect("create");
    let a = writer
        .add_channel::<u32>("/a", "n", r#"{"type":"integer"}"#)
        .expect("channel");
    assert!(matches!(
        writer.add_channel::<u32>("/a", "n", r#"{"type":"integer"}"#),
        Err(McapWriteError::DuplicateTopic { .. })
    ));
    assert!(matches!(
        writer.add_channel::<u32>("/b", "n", r#"{"type": integer}"#),
        Err(McapWriteError::InvalidSchema { .. })
    ));
    let foreign = other
        .add_channel::<u32>("/a", "n", r#"{"type":"integer"}"#)
        .expect("channel");
    assert!(matches!(
        writer.write(&foreign, 0, 0, 0, &1),
        Err(McapWriteError::ForeignChannel { .. })
    ));
    writer.write(&a, 0, 0, 0, &1).expect("own channel");
    writer.finish().expect("finish");
    other.finish().expect("finish");
    let err = McapWriter::create("/nonexistent-dir/x.mcap").expect_err("no such directory");
    assert!(matches!(err, McapWriteError::Create { .. }), "{err:?}");
    assert!(err.to_string().contains("/nonexistent-dir/x.mcap"), "{err}");
}

/// `$CATENARY_PYTHON tests/python/read_mcap.py FILE TOPIC COUNT`, or `None`
/// (with the reason printed) when no Python peer is configured outside CI.
fn python_peer(file: &Path, topic: &str, count: &str) -> Option<std::process::Output> {
    let Some(python) = std::env::var_os("CATENARY_PYTHON") else {
        if std::env::var_os("CI").is_some() {
            panic!("CATENARY_PYTHON is unset under CI: run the suite through tools/test.sh");
        }
        eprintln!(
            "skipped: CATENARY_PYTHON is unset (tools/test.sh installs the Python mcap package \
             into target/pyenv and sets it)"
        );
        return None;
    };
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/python/read_mcap.py");
    let out = Command::new(&python)
        .arg(&script)
        .arg(file)
        .arg(topic)
        .arg(count)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", Path::new(&python).display()));
    println!("{}", String::from_utf8_lossy(&out.stdout));
    eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    Some(out)
}

#[test]
fn mcap_file_reads_in_python_mcap() {
    let path = temp_file("python");
    let n = 500;
    record_through_queue(&path, n);
    let Some(out) = python_peer(&path, TOPIC, &n.to_string()) else {
        return;
    };
    assert!(
        out.status.success(),
        "the Python mcap reader rejected the file: {:?}",
        out.status
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains(&format!("{n} messages")), "{stdout}");
    assert!(
        stdout.contains("'recording'") && stdout.contains("'run'"),
        "{stdout}"
    );
}

#[test]
fn python_peer_reports_a_wrong_count() {
    let path = temp_file("python-mismatch");
    record_through_queue(&path, 20);
    let Some(out) = python_peer(&path, TOPIC, "21") else {
        return;
    };
    assert_eq!(
        out.status.code(),
        Some(1),
        "a wrong expected count must fail the peer check"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("20 messages"));
}

#[test]
fn a_damaged_chunk_is_named_with_its_bytes() {
    let path = temp_file("chunk-damage");
    record_through_queue(&path, 200);
    let mut bytes = std::fs::read(&path).expect("read");
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0xff;
    let damaged = temp_file("chunk-damaged");
    std::fs::write(&damaged, &bytes).expect("write");
    let err = McapReader::open(&damaged).expect_err("damaged file rejected");
    let text = err.to_string();
    eprintln!("{text}");
    match &err {
        McapReadError::Corrupt { at: Some(at), .. } => {
            // The flipped byte lies in the record named.
            let end = at.offset + at.len.expect("length within the file");
            assert!(
                (at.offset..end).contains(&(middle as u64)),
                "{at:?} against byte {middle}"
            );
        }
        other => panic!("expected Corrupt with a record, got {other:?}"),
    }
    assert!(
        text.contains("recording-chunk-damaged.mcap")
            && text.contains("damaged recording")
            && text.contains("record "),
        "{text}"
    );
    // The mcap crate's error is the source, not repeated in the message.
    let source = std::error::Error::source(&err)
        .expect("a source")
        .to_string();
    assert!(!text.contains(&source), "{text}");
}
