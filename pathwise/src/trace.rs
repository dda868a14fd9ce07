//! Merges the Chrome trace files the processes wrote (`$PATHWISE_TRACE`) into one, each
//! process on its own track, named after its role.

use serde_json::{json, Value};
use std::path::Path;

/// Reads `<dir>/<role>.trace.json` for every role, gives each its own `pid` and a
/// `process_name` record, and writes the union to `out`. Returns the number of events.
pub fn merge(dir: &Path, roles: &[&str], out: &Path) -> Result<usize, String> {
    let mut events = Vec::new();
    for (i, role) in roles.iter().enumerate() {
        let file = dir.join(format!("{role}.trace.json"));
        let Ok(text) = std::fs::read_to_string(&file) else {
            continue; // killed processes write nothing
        };
        let parsed: Vec<Value> = serde_json::from_str(&text)
            .or_else(|_| {
                serde_json::from_str(&format!("{}]", text.trim_end().trim_end_matches(',')))
            })
            .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        let pid = i as u64 + 1;
        events.push(json!({"name": "process_name", "ph": "M", "pid": pid, "args": {"name": role}}));
        for mut e in parsed {
            e["pid"] = json!(pid);
            events.push(e);
        }
    }
    if events.is_empty() {
        return Err(format!("no trace files in {}", dir.display()));
    }
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
    }
    let n = events.len();
    std::fs::write(out, serde_json::to_string(&events).expect("serialises"))
        .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    Ok(n)
}
