//! Replay: re-runs an emulator on recorded inputs and checks that every output is
//! bit-identical to the recording.

use super::cycle::Emulator;
use super::record::{ChannelInput, CycleRecord};
use catenary_bridges::RigCommand;

/// Outcome of a replay.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct ReplaySummary {
    /// Cycles replayed.
    pub cycles: u64,
    /// Records compared (cycles × channels).
    pub records: u64,
    /// Records whose outputs differ.
    pub mismatches: u64,
    /// First differing cycle, if any.
    pub first_mismatch_cycle: Option<u64>,
}

/// Errors of a replay.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReplayError {
    /// The recording's channels do not match the emulator's.
    #[error("recording has {found} channel(s) per cycle at cycle {cycle}, the emulator {expected}")]
    Channels {
        /// Cycle.
        cycle: u64,
        /// Emulator channels.
        expected: usize,
        /// Records found.
        found: usize,
    },
    /// Cycles are not consecutive from 0.
    #[error("recording is not consecutive: expected cycle {expected}, found {found}")]
    Gap {
        /// Expected cycle.
        expected: u64,
        /// Found cycle.
        found: u64,
    },
}

/// Replays `records` (ordered by cycle, then channel; from cycle 0) on `emulator`, which must be
/// built exactly as the recorded one was.
///
/// # Errors
/// [`ReplayError`] when the records do not form consecutive cycles of the emulator's channels.
pub fn replay(
    emulator: &mut Emulator<'_>,
    records: &[CycleRecord],
) -> Result<ReplaySummary, ReplayError> {
    let n = emulator.channel_count();
    let mut inputs: Vec<ChannelInput> = Vec::with_capacity(n);
    let mut commands = vec![RigCommand::default(); n];
    let mut out = vec![CycleRecord::default(); n];
    let mut summary = ReplaySummary {
        cycles: 0,
        records: 0,
        mismatches: 0,
        first_mismatch_cycle: None,
    };
    for chunk in records.chunk_by(|a, b| a.cycle == b.cycle) {
        let cycle = chunk[0].cycle;
        if chunk.len() != n {
            return Err(ReplayError::Channels {
                cycle,
                expected: n,
                found: chunk.len(),
            });
        }
        if cycle != summary.cycles {
            return Err(ReplayError::Gap {
                expected: summary.cycles,
                found: cycle,
            });
        }
        inputs.clear();
        inputs.extend(chunk.iter().map(CycleRecord::input));
        emulator.cycle(
            chunk[0].now_ns,
            chunk[0].control,
            &inputs,
            &mut commands,
            &mut out,
        );
        for (a, b) in chunk.iter().zip(&out) {
            summary.records += 1;
            if !a.same_outputs(b) {
                summary.mismatches += 1;
                summary.first_mismatch_cycle.get_or_insert(cycle);
            }
        }
        summary.cycles += 1;
    }
    Ok(summary)
}
