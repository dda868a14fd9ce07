use super::Header;
use iceoryx2::prelude::ZeroCopySend;

/// An external push on the simulated robot's hand (the paper's replanning test: the end
/// effector knocked off the handle). Sent by the launcher, applied by simbridge only.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("pathwise::Disturbance::v1")]
pub struct Disturbance {
    /// Producer, sequence number (a new one starts a push) and the clock time it was sent.
    pub header: Header,
    /// Force on the hand in the world frame (N).
    pub force: [f64; 3],
    /// How long the force acts (ns of the clock).
    pub duration_ns: i64,
}
