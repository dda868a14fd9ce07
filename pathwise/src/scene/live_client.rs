//! A minimal client of the Foxglove WebSocket protocol (subprotocol `foxglove.sdk.v1`):
//! connects, reads the channel advertisements, subscribes and receives message data. The
//! live benchmark's viewers (one that reads, one that never does) and the tests use it;
//! speaking the protocol on the wire, it checks the server as the Foxglove app sees it.

use std::collections::HashMap;
use std::net::TcpStream;
use std::time::{Duration, Instant};
use tungstenite::{client::IntoClientRequest, Message, WebSocket};

/// The protocol's subprotocol name.
pub const SUBPROTOCOL: &str = "foxglove.sdk.v1";

/// One message received on a subscription.
#[derive(Debug, Clone)]
pub struct LiveMessage {
    /// Its channel's topic.
    pub topic: String,
    /// Its log time (ns of the stack's clock).
    pub log_time_ns: u64,
    /// The payload (protobuf or JSON, as the channel says).
    pub payload: Vec<u8>,
}

/// An advertised channel.
#[derive(Debug, Clone)]
pub struct LiveChannel {
    /// Topic.
    pub topic: String,
    /// Message encoding (`protobuf`, `json`).
    pub encoding: String,
    /// Schema name.
    pub schema_name: String,
}

/// A connected client.
pub struct LiveClient {
    ws: WebSocket<TcpStream>,
    channels: HashMap<u64, LiveChannel>,
    subscriptions: HashMap<u32, u64>,
    next_subscription: u32,
    closed: bool,
}

impl LiveClient {
    /// Connects to `ws://address`, retrying until `patience` has passed.
    pub fn connect(address: &str, patience: Duration) -> Result<Self, String> {
        let start = Instant::now();
        loop {
            match Self::try_connect(address) {
                Ok(c) => return Ok(c),
                Err(e) if start.elapsed() > patience => {
                    return Err(format!("live client: ws://{address}: {e}"))
                }
                Err(_) => std::thread::sleep(Duration::from_millis(50)),
            }
        }
    }

    fn try_connect(address: &str) -> Result<Self, String> {
        let stream = TcpStream::connect(address).map_err(|e| e.to_string())?;
        let mut request = format!("ws://{address}")
            .into_client_request()
            .map_err(|e| e.to_string())?;
        request.headers_mut().insert(
            "Sec-WebSocket-Protocol",
            SUBPROTOCOL.parse().expect("a header value"),
        );
        let (ws, _) = tungstenite::client(request, stream).map_err(|e| e.to_string())?;
        ws.get_ref()
            .set_read_timeout(Some(Duration::from_millis(100)))
            .map_err(|e| e.to_string())?;
        Ok(Self {
            ws,
            channels: HashMap::new(),
            subscriptions: HashMap::new(),
            next_subscription: 1,
            closed: false,
        })
    }

    /// True once the server closed the connection (e.g. at the end of a run).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The channels advertised so far, by id.
    pub fn channels(&self) -> &HashMap<u64, LiveChannel> {
        &self.channels
    }

    /// Reads until every topic of `topics` is advertised (all advertised ones when empty,
    /// after the first advertisement) and subscribes to them; fails after `patience`.
    pub fn subscribe(&mut self, topics: &[&str], patience: Duration) -> Result<usize, String> {
        let start = Instant::now();
        loop {
            let wanted: Vec<u64> = self
                .channels
                .iter()
                .filter(|(_, c)| topics.is_empty() || topics.contains(&c.topic.as_str()))
                .map(|(id, _)| *id)
                .collect();
            let complete = if topics.is_empty() {
                !wanted.is_empty()
            } else {
                wanted.len() >= topics.len()
            };
            if complete {
                let subscriptions: Vec<serde_json::Value> = wanted
                    .iter()
                    .map(|&channel| {
                        let id = self.next_subscription;
                        self.next_subscription += 1;
                        self.subscriptions.insert(id, channel);
                        serde_json::json!({"id": id, "channelId": channel})
                    })
                    .collect();
                let n = subscriptions.len();
                let text = serde_json::json!({"op": "subscribe", "subscriptions": subscriptions});
                self.ws
                    .send(Message::text(text.to_string()))
                    .map_err(|e| format!("live client: subscribe: {e}"))?;
                return Ok(n);
            }
            if start.elapsed() > patience || self.closed {
                return Err(format!(
                    "live client: {topics:?} not advertised within {patience:?} (advertised: {:?})",
                    self.channels.values().map(|c| &c.topic).collect::<Vec<_>>()
                ));
            }
            self.read_one()?;
        }
    }

    /// The next message on a subscription, or `None` when none came within `patience`.
    pub fn next_message(&mut self, patience: Duration) -> Result<Option<LiveMessage>, String> {
        let start = Instant::now();
        while start.elapsed() < patience && !self.closed {
            if let Some(m) = self.read_one()? {
                return Ok(Some(m));
            }
        }
        Ok(None)
    }

    /// Reads one frame: advertisements are kept, message data returned.
    fn read_one(&mut self) -> Result<Option<LiveMessage>, String> {
        let msg = match self.ws.read() {
            Ok(m) => m,
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                return Ok(None)
            }
            Err(tungstenite::Error::ConnectionClosed | tungstenite::Error::AlreadyClosed) => {
                self.closed = true;
                return Ok(None);
            }
            Err(e) => return Err(format!("live client: {e}")),
        };
        match msg {
            Message::Text(t) => {
                let v: serde_json::Value = serde_json::from_str(t.as_str())
                    .map_err(|e| format!("live client: not JSON: {e}"))?;
                if v["op"] == "advertise" {
                    for c in v["channels"].as_array().into_iter().flatten() {
                        let s = |k: &str| c[k].as_str().unwrap_or_default().to_string();
                        if let Some(id) = c["id"].as_u64() {
                            self.channels.insert(
                                id,
                                LiveChannel {
                                    topic: s("topic"),
                                    encoding: s("encoding"),
                                    schema_name: s("schemaName"),
                                },
                            );
                        }
                    }
                }
                Ok(None)
            }
            // message data: opcode 1, subscription id (u32 LE), log time (u64 LE), payload
            Message::Binary(b) if b.len() >= 13 && b[0] == 1 => {
                let sub = u32::from_le_bytes(b[1..5].try_into().expect("4 bytes"));
                let log_time_ns = u64::from_le_bytes(b[5..13].try_into().expect("8 bytes"));
                let topic = self
                    .subscriptions
                    .get(&sub)
                    .and_then(|c| self.channels.get(c))
                    .map(|c| c.topic.clone())
                    .unwrap_or_default();
                Ok(Some(LiveMessage {
                    topic,
                    log_time_ns,
                    payload: b[13..].to_vec(),
                }))
            }
            _ => Ok(None),
        }
    }
}
