//! Real-time process setup: SCHED_FIFO, memory locking and core pinning, each with a clean
//! fall-back and a log line saying what was granted.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// What the process got of its real-time requests.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RtGrant {
    /// The calling thread runs under SCHED_FIFO.
    pub fifo: bool,
    /// mlockall succeeded.
    pub memory_locked: bool,
    /// The calling thread was pinned to the requested core.
    pub pinned: bool,
}

/// Asks for SCHED_FIFO at `priority` for the calling thread, locks memory and pins to `core`
/// (if given). Whatever is not permitted is logged and skipped; nothing fails.
pub fn make_realtime(priority: i32, core: Option<usize>) -> RtGrant {
    let mut grant = RtGrant {
        fifo: false,
        memory_locked: false,
        pinned: false,
    };
    // SAFETY: mlockall has no memory-safety preconditions.
    grant.memory_locked = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0;
    if !grant.memory_locked {
        tracing::warn!(
            "mlockall failed ({}); page faults may cause latency spikes",
            std::io::Error::last_os_error()
        );
    }
    if priority > 0 {
        grant.fifo = set_fifo_priority(priority);
    }
    if let Some(core) = core {
        let ids = core_affinity_ids();
        if core < ids {
            // SAFETY: a zeroed cpu_set_t is valid; CPU_SET writes within its bounds.
            let ok = unsafe {
                let mut set: libc::cpu_set_t = std::mem::zeroed();
                libc::CPU_SET(core, &mut set);
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) == 0
            };
            grant.pinned = ok;
            if !ok {
                tracing::warn!("cannot pin to core {core}; running unpinned");
            }
        } else {
            tracing::warn!("core {core} does not exist ({ids} cores); running unpinned");
        }
    }
    grant
}

/// Puts the calling thread under SCHED_FIFO at `priority` (1..=99); logs what was granted.
pub fn set_fifo_priority(priority: i32) -> bool {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: valid sched_param pointer; pid 0 is the calling thread.
    let fifo = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } == 0;
    if fifo {
        tracing::info!("real-time: SCHED_FIFO priority {priority}");
    } else {
        tracing::warn!(
            "real-time: SCHED_FIFO priority {priority} not permitted ({}); running under \
             SCHED_OTHER, expect more jitter (grant CAP_SYS_NICE or LimitRTPRIO)",
            std::io::Error::last_os_error()
        );
    }
    fifo
}

fn core_affinity_ids() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// A flag set by SIGINT or SIGTERM.
pub fn termination_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        if let Err(e) = signal_hook::flag::register(sig, Arc::clone(&flag)) {
            tracing::warn!("cannot install handler for signal {sig}: {e}");
        }
    }
    flag
}

/// Sets `flag` when signal `sig` arrives.
pub fn register_flag(sig: i32, flag: Arc<AtomicBool>) -> std::io::Result<()> {
    signal_hook::flag::register(sig, flag).map(|_| ())
}

/// An empty vector with room for `capacity` elements whose pages are already touched: the
/// loop that fills it later takes no page faults (latency) and its resident memory does not
/// creep up as it fills (which a restart-cycle memory check would read as a leak).
pub fn prefaulted_vec<T: Copy + Default>(capacity: usize) -> Vec<T> {
    // `vec![0; n]` would come from calloc, whose fresh pages are not touched; writing each
    // element is what faults them in
    let mut v = Vec::with_capacity(capacity);
    v.resize(capacity, T::default());
    v.clear();
    v
}
