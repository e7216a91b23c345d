//! [`SequenceTracker`]: classifies received sequence numbers.

/// Classification of one received sequence number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum SeqClass {
    /// First message since the tracker was created or reset.
    First,
    /// Exactly one more than the newest seen so far.
    InOrder,
    /// Newer than expected: `lost` messages in between were not seen (yet).
    Gap {
        /// Number of sequence numbers skipped.
        lost: u64,
    },
    /// Already seen (within the tracking window).
    Duplicate,
    /// Older than the newest seen and not seen before: a late (reordered)
    /// message, or one older than the tracking window.
    OutOfOrder,
}

impl SeqClass {
    /// `true` for messages newer than anything seen before (`First`,
    /// `InOrder`, `Gap`): the ones a receiver should act on.
    pub const fn is_fresh(self) -> bool {
        matches!(self, Self::First | Self::InOrder | Self::Gap { .. })
    }
}

/// Counters kept by a [`SequenceTracker`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SeqCounters {
    /// Messages classified `First` or `InOrder`.
    pub in_order: u64,
    /// Messages classified `Gap` (gap events, not messages lost).
    pub gaps: u64,
    /// Net number of sequence numbers never seen: skipped by gaps, minus
    /// late arrivals that filled a gap within the window.
    pub lost: u64,
    /// Messages classified `Duplicate`.
    pub duplicates: u64,
    /// Messages classified `OutOfOrder`.
    pub out_of_order: u64,
}

/// Width of the duplicate-detection window, in sequence numbers.
pub const SEQ_WINDOW: u64 = 64;

/// Classifies each received sequence number as in order, duplicate, out of
/// order or after a gap, with a 64-entry sliding window (a bit mask) to tell
/// duplicates from late arrivals. Fixed size, no allocation.
///
/// ```
/// use catenary_bridges::{SeqClass, SequenceTracker};
/// let mut t = SequenceTracker::new();
/// assert_eq!(t.observe(10), SeqClass::First);
/// assert_eq!(t.observe(11), SeqClass::InOrder);
/// assert_eq!(t.observe(14), SeqClass::Gap { lost: 2 });
/// assert_eq!(t.observe(12), SeqClass::OutOfOrder);
/// assert_eq!(t.observe(12), SeqClass::Duplicate);
/// assert_eq!(t.counters().lost, 1);
/// ```
///
/// # Real-time
///
/// Every method is real-time safe: O(1), no allocation.
#[derive(Debug, Clone, Copy, Default)]
pub struct SequenceTracker {
    /// Newest sequence number seen, `None` before the first.
    newest: Option<u64>,
    /// Bit `i` set: `newest - i` was seen.
    window: u64,
    counters: SeqCounters,
}

impl SequenceTracker {
    /// A tracker that has seen nothing.
    pub const fn new() -> Self {
        Self {
            newest: None,
            window: 0,
            counters: SeqCounters {
                in_order: 0,
                gaps: 0,
                lost: 0,
                duplicates: 0,
                out_of_order: 0,
            },
        }
    }

    /// Forgets the history (the next message is `First`); keeps counters.
    pub fn reset(&mut self) {
        self.newest = None;
        self.window = 0;
    }

    /// Newest sequence number seen since the last reset.
    pub const fn newest(&self) -> Option<u64> {
        self.newest
    }

    /// Counters since creation.
    pub const fn counters(&self) -> SeqCounters {
        self.counters
    }

    /// Classifies `seq` and updates the window and counters.
    pub fn observe(&mut self, seq: u64) -> SeqClass {
        let Some(newest) = self.newest else {
            self.newest = Some(seq);
            self.window = 1;
            self.counters.in_order += 1;
            return SeqClass::First;
        };
        if seq > newest {
            let ahead = seq - newest;
            self.window = if ahead >= SEQ_WINDOW {
                1
            } else {
                (self.window << ahead) | 1
            };
            self.newest = Some(seq);
            if ahead == 1 {
                self.counters.in_order += 1;
                SeqClass::InOrder
            } else {
                let lost = ahead - 1;
                self.counters.gaps += 1;
                self.counters.lost = self.counters.lost.saturating_add(lost);
                SeqClass::Gap { lost }
            }
        } else {
            let behind = newest - seq;
            if behind >= SEQ_WINDOW {
                self.counters.out_of_order += 1;
                return SeqClass::OutOfOrder;
            }
            let bit = 1u64 << behind;
            if self.window & bit != 0 {
                self.counters.duplicates += 1;
                SeqClass::Duplicate
            } else {
                self.window |= bit;
                self.counters.lost = self.counters.lost.saturating_sub(1);
                self.counters.out_of_order += 1;
                SeqClass::OutOfOrder
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_each_case() {
        let mut t = SequenceTracker::new();
        assert_eq!(t.observe(0), SeqClass::First);
        assert_eq!(t.observe(1), SeqClass::InOrder);
        assert_eq!(t.observe(1), SeqClass::Duplicate);
        assert_eq!(t.observe(0), SeqClass::Duplicate);
        assert_eq!(t.observe(5), SeqClass::Gap { lost: 3 });
        assert_eq!(t.observe(3), SeqClass::OutOfOrder);
        assert_eq!(t.observe(3), SeqClass::Duplicate);
        assert_eq!(t.observe(6), SeqClass::InOrder);
        let c = t.counters();
        assert_eq!(c.in_order, 3);
        assert_eq!(c.gaps, 1);
        assert_eq!(c.lost, 2);
        assert_eq!(c.duplicates, 3);
        assert_eq!(c.out_of_order, 1);
    }

    #[test]
    fn far_jumps_and_old_messages() {
        let mut t = SequenceTracker::new();
        t.observe(u64::MAX - 200);
        assert_eq!(t.observe(u64::MAX), SeqClass::Gap { lost: 199 });
        assert_eq!(t.observe(u64::MAX - 100), SeqClass::OutOfOrder);
        assert_eq!(t.observe(0), SeqClass::OutOfOrder);
        t.reset();
        assert_eq!(t.observe(0), SeqClass::First);
        assert_eq!(t.counters().lost, 199);
    }
}
