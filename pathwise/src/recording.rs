//! Every `sim` run's recording: an MCAP file (`recording.mcap` next to the logs) that Foxglove
//! opens with the scene in 3D — the robot's links moving on their transforms, the object at its
//! measured configuration, the planner's optimal tip path — and what the launcher sees of the
//! stack: robot and object state, the plans, the tracker's commands, the planner's and the
//! tracker's statistics (the channels of [`crate::scene::SceneLog`]). The robot's URDF is
//! attached (`robot.urdf`). `pathwise replay FILE` summarises one without Foxglove.
//!
//! Written through the Foxglove SDK's MCAP sink, uncompressed: a 10 s drawer run is about
//! 8 MB.

use foxglove::{McapAttachment, McapWriterHandle};
use serde_json::{json, Value};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Name of the URDF attachment.
pub const URDF_ATTACHMENT: &str = "robot.urdf";

/// An MCAP file taking the messages of a scene log's context.
pub struct Recording {
    handle: McapWriterHandle<BufWriter<File>>,
    path: PathBuf,
}

impl Recording {
    /// Creates `path` as a sink of `log`'s context and attaches its URDF.
    pub fn create(path: &Path, log: &crate::scene::SceneLog) -> Result<Self, String> {
        let err = |e: &dyn std::fmt::Display| format!("recording {}: {e}", path.display());
        let handle = log
            .context()
            .mcap_writer()
            .create_new_buffered_file(path)
            .map_err(|e| err(&e))?;
        handle
            .attach(&McapAttachment {
                log_time: 0,
                create_time: 0,
                name: URDF_ATTACHMENT.into(),
                media_type: "application/xml".into(),
                data: Cow::Borrowed(log.urdf().as_bytes()),
            })
            .map_err(|e| err(&e))?;
        Ok(Self {
            handle,
            path: path.to_path_buf(),
        })
    }

    /// Writes the summary and closes the file; returns its path.
    pub fn finish(self) -> Result<PathBuf, String> {
        self.handle
            .close()
            .map_err(|e| format!("recording {}: {e}", self.path.display()))?;
        Ok(self.path)
    }
}

/// What `pathwise replay` prints: per topic the message count, the time span, and the newest
/// message.
pub fn summarise(path: &Path) -> Result<Value, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let stream = mcap::MessageStream::new(&bytes)
        .map_err(|e| format!("{}: not a readable MCAP file: {e}", path.display()))?;
    let mut topics: BTreeMap<String, (u64, u64, u64, Value)> = BTreeMap::new();
    for m in stream {
        let m = m.map_err(|e| format!("{}: not a readable MCAP file: {e}", path.display()))?;
        // the scene's channels are protobuf (Foxglove's schemas): their size, not their text
        let v: Value = if m.channel.message_encoding == "json" {
            serde_json::from_slice(&m.data).map_err(|e| {
                format!(
                    "{}: a message on {} is not JSON: {e}",
                    path.display(),
                    m.channel.topic
                )
            })?
        } else {
            let schema = m.channel.schema.as_ref().map(|s| s.name.clone());
            json!({"encoding": m.channel.message_encoding, "schema": schema, "bytes": m.data.len()})
        };
        // the URDF is the attachment's text again: its size only
        let v = if m.channel.topic == crate::scene::DESCRIPTION_TOPIC {
            json!({"urdf_bytes": v["data"].as_str().map_or(0, str::len)})
        } else {
            v
        };
        let e = topics
            .entry(m.channel.topic.clone())
            .or_insert((0, u64::MAX, 0, Value::Null));
        e.0 += 1;
        e.1 = e.1.min(m.log_time);
        e.2 = e.2.max(m.log_time);
        e.3 = v;
    }
    Ok(json!({
        "file": path.display().to_string(),
        "topics": topics.iter().map(|(t, (count, first, last, newest))| (t.clone(), json!({
            "messages": count,
            "first_s": *first as f64 * 1e-9,
            "last_s": *last as f64 * 1e-9,
            "rate_hz": if last > first { (*count as f64 - 1.0) / ((last - first) as f64 * 1e-9) } else { 0.0 },
            "newest": newest,
        }))).collect::<serde_json::Map<String, Value>>(),
    }))
}
