//! The live view: a [`SceneLog`](super::SceneLog)'s channels served over the Foxglove
//! WebSocket protocol, for the Foxglove app (Open connection -> Foxglove WebSocket,
//! `ws://ADDRESS`).
//!
//! The server runs on its own single-threaded runtime thread. Logging a message only
//! queues it for each subscribed client (at most [`BACKLOG`] messages per client; when a client
//! does not read, its oldest messages are dropped), so a slow or vanished viewer never holds up
//! the process that logs, let alone the tracker and the planner, which are other processes.

use foxglove::{Context, WebSocketServer, WebSocketServerHandle};
use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::Arc;

/// The default address: loopback only; another one is the user's explicit choice.
pub const DEFAULT_ADDRESS: &str = "127.0.0.1:8765";
/// Messages queued per client before the oldest are dropped.
pub const BACKLOG: usize = 1024;

/// How long stopping waits for the clients' connections to close.
const STOP_PATIENCE: std::time::Duration = std::time::Duration::from_millis(500);

/// A running live server.
pub struct LiveServer {
    handle: Option<WebSocketServerHandle>,
    runtime: Option<tokio::runtime::Runtime>,
    address: SocketAddr,
}

/// Parses `HOST:PORT` (`--live` and `pathwise view --address`).
pub fn parse_address(address: &str) -> Result<SocketAddr, String> {
    address
        .to_socket_addrs()
        .ok()
        .and_then(|mut a| a.next())
        .ok_or_else(|| {
            format!("live address '{address}': allowed HOST:PORT, e.g. {DEFAULT_ADDRESS}")
        })
}

impl LiveServer {
    /// Serves the channels of `ctx` at `address` (`HOST:PORT`; port 0 picks a free one).
    /// Fails naming the address when it cannot be bound (in use, not local).
    pub fn start(ctx: &Arc<Context>, address: &str, name: &str) -> Result<Self, String> {
        let addr = parse_address(address)?;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("live-view")
            .enable_all()
            .build()
            .map_err(|e| format!("live view runtime: {e}"))?;
        let handle = runtime
            .block_on(
                WebSocketServer::new()
                    .context(ctx)
                    .name(name)
                    .bind(addr.ip().to_string(), addr.port())
                    .message_backlog_size(BACKLOG)
                    .tokio_runtime(runtime.handle())
                    .start(),
            )
            .map_err(|e| format!("live view at {addr}: {e}"))?;
        let address = SocketAddr::new(addr.ip(), handle.port());
        Ok(Self {
            handle: Some(handle),
            runtime: Some(runtime),
            address,
        })
    }

    /// Where it listens (the port chosen when 0 was asked for).
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.handle.as_ref().map_or(0, |h| h.client_count())
    }
}

impl Drop for LiveServer {
    fn drop(&mut self) {
        // a client that stopped reading keeps its connection's writer waiting on a full
        // socket: stop gracefully for at most a moment, then drop whatever is left
        if let (Some(h), Some(rt)) = (self.handle.take(), self.runtime.as_ref()) {
            let stopped = h.stop();
            let _ =
                rt.block_on(async { tokio::time::timeout(STOP_PATIENCE, stopped.wait()).await });
        }
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_background();
        }
    }
}
