//! A configuration written out as TOML with every key's documentation above it. The comments
//! are the doc comments of the section structs, read from this crate's own source, so the
//! printed file and the reference documentation cannot drift apart.

use super::PathwiseConfig;
use std::collections::HashMap;
use std::fmt::Write;

/// The source of every section struct, in the order the sections are written.
const SOURCES: [&str; 10] = [
    include_str!("robot.rs"),
    include_str!("sections.rs"),
    include_str!("planner.rs"),
    include_str!("manipulation.rs"),
    include_str!("object.rs"),
    include_str!("hardware.rs"),
    include_str!("task.rs"),
    include_str!("scene.rs"),
    include_str!("mod.rs"),
    include_str!("derived.rs"),
];

/// Each table of the file and the struct that holds it.
const TABLES: [(&str, &str); 12] = [
    ("robot", "RobotConfig"),
    ("tracker", "TrackerConfig"),
    ("planner", "MppiParams"),
    ("kinematic", "KinematicConfig"),
    ("reach", "ReachConfig"),
    ("sim", "SimConfig"),
    ("sim.object", "ObjectConfig"),
    ("manipulation", "ManipulationConfig"),
    ("hardware", "HardwareConfig"),
    ("task", "TaskConfig"),
    ("scene", "SceneConfig"),
    ("collision", "CollisionConfig"),
];

/// A struct's documentation and its fields' (name, documentation) in source order.
#[derive(Debug, Default)]
struct StructDocs {
    doc: Vec<String>,
    fields: Vec<(String, Vec<String>)>,
}

/// Reads `/// ...` comments before `pub struct Name {` and before each `pub field:` inside it.
fn struct_docs() -> HashMap<String, StructDocs> {
    let mut out = HashMap::new();
    for src in SOURCES {
        let mut doc: Vec<String> = Vec::new();
        let mut current: Option<(String, StructDocs)> = None;
        for line in src.lines() {
            let t = line.trim();
            if let Some(d) = t.strip_prefix("///") {
                doc.push(d.strip_prefix(' ').unwrap_or(d).to_string());
                continue;
            }
            if t.starts_with("#[") {
                continue;
            }
            if let Some(rest) = t.strip_prefix("pub struct ") {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if rest.trim_end().ends_with('{') {
                    current = Some((
                        name,
                        StructDocs {
                            doc: std::mem::take(&mut doc),
                            fields: Vec::new(),
                        },
                    ));
                }
            } else if let Some((_, s)) = current.as_mut() {
                if t == "}" {
                    let (name, s) = current.take().expect("inside a struct");
                    out.insert(name, s);
                } else if let Some(rest) = t.strip_prefix("pub ") {
                    if let Some((field, _)) = rest.split_once(':') {
                        s.fields
                            .push((field.trim().to_string(), std::mem::take(&mut doc)));
                    }
                }
            }
            doc.clear();
        }
    }
    out
}

impl PathwiseConfig {
    /// This configuration as a TOML file with each key's documentation as comments above it;
    /// `header` lines open the file. Keys without a value (an unset option) are written as
    /// comments. The text parses back to this configuration.
    pub fn to_commented_toml(&self, header: &[String]) -> String {
        let docs = struct_docs();
        let value = toml::Value::try_from(self).expect("a configuration serialises");
        let mut out = String::new();
        for h in header {
            let _ = writeln!(out, "# {h}");
        }
        for (table, strukt) in TABLES {
            let mut v = &value;
            for part in table.split('.') {
                v = &v[part];
            }
            let Some(values) = v.as_table() else {
                continue;
            };
            let d = docs.get(strukt);
            out.push('\n');
            if let Some(d) = d {
                for line in &d.doc {
                    let _ = writeln!(out, "# {line}");
                }
            }
            let _ = writeln!(out, "[{table}]");
            let fields: Vec<(String, Vec<String>)> = match d {
                Some(d) => d.fields.clone(),
                None => values.keys().map(|k| (k.clone(), Vec::new())).collect(),
            };
            for (key, doc) in fields {
                let is_subtable = TABLES.iter().any(|(t, _)| *t == format!("{table}.{key}"));
                if is_subtable {
                    continue;
                }
                for line in &doc {
                    let _ = writeln!(out, "# {line}");
                }
                match values.get(&key) {
                    Some(v) => {
                        let _ = writeln!(out, "{key} = {v}");
                    }
                    None => {
                        let _ = writeln!(out, "# {key} = (not set)");
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn every_key_has_its_documentation_and_the_text_reads_back() {
        let cfg = PathwiseConfig::default();
        let text = cfg.to_commented_toml(&["test".into()]);
        let docs = struct_docs();
        for (table, strukt) in TABLES {
            let d = docs
                .get(strukt)
                .unwrap_or_else(|| panic!("{strukt} documented"));
            assert!(!d.fields.is_empty(), "{strukt}");
            for (key, doc) in &d.fields {
                assert!(!doc.is_empty(), "{table}.{key} has no doc comment");
            }
        }
        assert!(text.contains("# The tool link (end effector)."), "{text}");
        let back = PathwiseConfig::from_toml_str(&text, Path::new("<printed>")).unwrap();
        assert_eq!(back, cfg);
    }
}
