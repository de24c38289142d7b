//! Classification of received sequence numbers.

/// How one received sequence number relates to the ones before it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum SeqClass {
    /// The next expected number.
    #[default]
    InOrder,
    /// Newer than expected: this many messages in between never arrived.
    Lost(u64),
    /// The same number as the previous message.
    Duplicate,
    /// Older than the previous message (it arrived after a newer one).
    Stale,
}

/// Counts of every [`SeqClass`] seen so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SeqCounts {
    /// Messages received, of any class.
    pub received: u64,
    /// Messages that were the next expected number.
    pub in_order: u64,
    /// Messages skipped over (sum of all [`SeqClass::Lost`] gaps).
    pub lost: u64,
    /// Repeated messages.
    pub duplicates: u64,
    /// Out-of-date messages.
    pub stale: u64,
}

/// Tracks the sequence numbers of one stream, which start at 0 and count up by 1.
#[derive(Debug, Clone, Default)]
pub struct SeqTracker {
    next: u64,
    counts: SeqCounts,
}

impl SeqTracker {
    /// A tracker expecting sequence number 0 first.
    pub fn new() -> Self {
        Self::default()
    }

    /// Classifies `seq` and counts it.
    pub fn observe(&mut self, seq: u64) -> SeqClass {
        self.counts.received += 1;
        let class = if seq == self.next {
            self.counts.in_order += 1;
            SeqClass::InOrder
        } else if seq > self.next {
            let gap = seq - self.next;
            self.counts.lost += gap;
            SeqClass::Lost(gap)
        } else if seq + 1 == self.next {
            self.counts.duplicates += 1;
            return SeqClass::Duplicate;
        } else {
            self.counts.stale += 1;
            return SeqClass::Stale;
        };
        self.next = seq + 1;
        class
    }

    /// The number expected next.
    pub fn expected(&self) -> u64 {
        self.next
    }

    /// The counts so far.
    pub fn counts(&self) -> SeqCounts {
        self.counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_every_case() {
        let mut t = SeqTracker::new();
        assert_eq!(t.observe(0), SeqClass::InOrder);
        assert_eq!(t.observe(1), SeqClass::InOrder);
        assert_eq!(t.observe(1), SeqClass::Duplicate);
        assert_eq!(t.observe(5), SeqClass::Lost(3));
        assert_eq!(t.observe(3), SeqClass::Stale);
        assert_eq!(t.observe(6), SeqClass::InOrder);
        assert_eq!(t.expected(), 7);
        assert_eq!(
            t.counts(),
            SeqCounts {
                received: 6,
                in_order: 3,
                lost: 3,
                duplicates: 1,
                stale: 1,
            }
        );
    }

    #[test]
    fn first_message_late_counts_the_gap() {
        let mut t = SeqTracker::new();
        assert_eq!(t.observe(2), SeqClass::Lost(2));
        assert_eq!(t.observe(3), SeqClass::InOrder);
    }
}
