//! systemd's notification protocol (`sd_notify(3)`) without libsystemd: a datagram to the
//! socket named by `$NOTIFY_SOCKET`. Every pathwise process sends `READY=1` once its services
//! are open and its first input has arrived, and `WATCHDOG=1` from its own loop's progress, so
//! `Type=notify` and `WatchdogSec=` in `deploy/systemd/` mean what they say. Outside systemd
//! (no `$NOTIFY_SOCKET`) every call is a no-op.
//!
//! The socket is opened once, non-blocking: a send never waits, and a failed send is dropped
//! (systemd then restarts the unit for a missing watchdog, which is the point).

use std::os::unix::net::UnixDatagram;
use std::time::{Duration, Instant};

/// A connection to systemd's notification socket, and the watchdog's pace.
pub struct Notifier {
    socket: Option<(UnixDatagram, std::os::unix::net::SocketAddr)>,
    /// Half the unit's `WatchdogSec` (from `$WATCHDOG_USEC`), when the watchdog is on.
    watchdog_every: Option<Duration>,
    last_watchdog: Option<Instant>,
    ready_sent: bool,
}

impl Notifier {
    /// Reads `$NOTIFY_SOCKET` and `$WATCHDOG_USEC` (honouring `$WATCHDOG_PID`: a watchdog meant
    /// for another process is ignored).
    pub fn from_env() -> Self {
        let socket = std::env::var_os("NOTIFY_SOCKET").and_then(|path| {
            let path = path.to_string_lossy().into_owned();
            let addr = if let Some(name) = path.strip_prefix('@') {
                use std::os::linux::net::SocketAddrExt;
                std::os::unix::net::SocketAddr::from_abstract_name(name.as_bytes()).ok()?
            } else {
                std::os::unix::net::SocketAddr::from_pathname(&path).ok()?
            };
            let sock = UnixDatagram::unbound().ok()?;
            sock.set_nonblocking(true).ok()?;
            Some((sock, addr))
        });
        let for_us = std::env::var("WATCHDOG_PID")
            .ok()
            .and_then(|p| p.parse::<u32>().ok())
            .is_none_or(|p| p == std::process::id());
        let watchdog_every = std::env::var("WATCHDOG_USEC")
            .ok()
            .and_then(|v| v.parse::<u64>().ok())
            .filter(|us| *us > 0 && for_us && socket.is_some())
            .map(|us| Duration::from_micros(us / 2));
        Self {
            socket,
            watchdog_every,
            last_watchdog: None,
            ready_sent: false,
        }
    }

    /// True when running under systemd with a notification socket.
    pub fn active(&self) -> bool {
        self.socket.is_some()
    }

    /// The watchdog's period (half of `WatchdogSec`), if it is on.
    pub fn watchdog_period(&self) -> Option<Duration> {
        self.watchdog_every
    }

    /// Sends `READY=1` with a status line (once; later calls do nothing).
    pub fn ready(&mut self, status: &str) {
        if !self.ready_sent {
            self.ready_sent = true;
            self.send(&format!("READY=1\nSTATUS={status}"));
        }
    }

    /// Sends `WATCHDOG=1` if half the watchdog period has passed since the last one. Call it
    /// from the loop whose progress it vouches for; cheap when not due (one clock read).
    pub fn watchdog(&mut self) {
        let Some(every) = self.watchdog_every else {
            return;
        };
        if self.last_watchdog.is_none_or(|t| t.elapsed() >= every) {
            self.last_watchdog = Some(Instant::now());
            self.send("WATCHDOG=1");
        }
    }

    /// Sends `STOPPING=1` (at orderly shutdown).
    pub fn stopping(&mut self) {
        self.send("STOPPING=1");
    }

    fn send(&self, msg: &str) {
        if let Some((sock, addr)) = &self.socket {
            let _ = sock.send_to_addr(msg.as_bytes(), addr);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ready_and_watchdog_reach_the_socket_named_by_the_environment() {
        let dir = std::env::temp_dir().join(format!("pathwise-sd-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("notify");
        let _ = std::fs::remove_file(&path);
        let server = UnixDatagram::bind(&path).unwrap();
        server
            .set_read_timeout(Some(Duration::from_secs(2)))
            .unwrap();
        // the environment is process-wide: build the notifier from explicit values instead
        let addr = std::os::unix::net::SocketAddr::from_pathname(&path).unwrap();
        let sock = UnixDatagram::unbound().unwrap();
        let mut n = Notifier {
            socket: Some((sock, addr)),
            watchdog_every: Some(Duration::from_millis(50)),
            last_watchdog: None,
            ready_sent: false,
        };
        n.ready("serving");
        n.ready("again");
        n.watchdog();
        n.watchdog(); // not due yet: dropped
        let mut buf = [0u8; 256];
        let k = server.recv(&mut buf).unwrap();
        assert_eq!(&buf[..k], b"READY=1\nSTATUS=serving");
        let k = server.recv(&mut buf).unwrap();
        assert_eq!(&buf[..k], b"WATCHDOG=1");
        server
            .set_read_timeout(Some(Duration::from_millis(100)))
            .unwrap();
        assert!(server.recv(&mut buf).is_err(), "one READY, one WATCHDOG");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn without_systemd_nothing_is_sent() {
        let n = Notifier {
            socket: None,
            watchdog_every: None,
            last_watchdog: None,
            ready_sent: false,
        };
        assert!(!n.active());
        assert!(n.watchdog_period().is_none());
    }
}
