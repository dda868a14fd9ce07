use iceoryx2::prelude::ZeroCopySend;

/// Common message header: who produced the message, which one it is, and when.
///
/// `producer_id` is drawn randomly when a process starts, so a restarted producer is told
/// apart from its previous instance; `seq` counts up from 1 within one producer instance.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("pathwise::Header::v1")]
pub struct Header {
    /// Sequence number, starting at 1, strictly increasing per producer instance.
    pub seq: u64,
    /// Random id of the producing process instance (non-zero).
    pub producer_id: u64,
    /// Time stamp in nanoseconds on the stack's clock (CLOCK_MONOTONIC, or simulated time).
    pub stamp_ns: i64,
}

impl Header {
    /// A header for message number `seq` of producer `producer_id` at `stamp_ns`.
    pub fn new(seq: u64, producer_id: u64, stamp_ns: i64) -> Self {
        Self {
            seq,
            producer_id,
            stamp_ns,
        }
    }
}
