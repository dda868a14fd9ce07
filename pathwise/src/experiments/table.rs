//! An experiment's table, written as markdown (for the README) and as JSON (for scripts).

use serde_json::{json, Value};

/// Rows of named columns; cells are JSON values (numbers stay numbers in the JSON file).
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, one cell per column.
    pub rows: Vec<Vec<Value>>,
}

/// A number rounded for the markdown cell.
fn cell(v: &Value) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => {
                if x.abs() >= 100.0 {
                    format!("{x:.0}")
                } else if x.abs() >= 1.0 {
                    format!("{x:.2}")
                } else {
                    format!("{x:.3}")
                }
            }
            _ => n.to_string(),
        },
        Value::String(s) => s.clone(),
        Value::Null => "–".into(),
        other => other.to_string(),
    }
}

/// A finite number as JSON, else null.
pub fn num(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// "mean ± std" for a markdown cell, with both as JSON numbers in the JSON file: a string
/// cell holds the rendered text, so the JSON keeps `[mean, std]` instead.
pub fn mean_pm(mean: f64, std: f64) -> Value {
    json!([num(mean), num(std)])
}

impl Table {
    /// A table with these columns.
    pub fn new(columns: &[&str]) -> Self {
        Self {
            columns: columns.iter().map(|c| c.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row (one cell per column).
    pub fn push(&mut self, row: Vec<Value>) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.rows.push(row);
    }

    /// The markdown table; a `[mean, std]` pair renders as "mean ± std".
    pub fn markdown(&self) -> String {
        let mut s = format!("| {} |\n", self.columns.join(" | "));
        s += &format!("|{}\n", "---|".repeat(self.columns.len()));
        for r in &self.rows {
            let cells: Vec<String> = r
                .iter()
                .map(|v| match v.as_array().map(|a| a.as_slice()) {
                    Some([m, sd]) if !m.is_null() => format!("{} ± {}", cell(m), cell(sd)),
                    Some([_, _]) => "–".into(),
                    _ => cell(v),
                })
                .collect();
            s += &format!("| {} |\n", cells.join(" | "));
        }
        s
    }

    /// The JSON form: one object per row, keyed by column.
    pub fn json(&self) -> Value {
        Value::Array(
            self.rows
                .iter()
                .map(|r| {
                    Value::Object(
                        self.columns
                            .iter()
                            .cloned()
                            .zip(r.iter().cloned())
                            .collect(),
                    )
                })
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_json_hold_the_same_cells() {
        let mut t = Table::new(&["variant", "cost", "runs"]);
        t.push(vec![json!("plain"), mean_pm(12.345, 0.5), json!(3)]);
        t.push(vec![
            json!("momentum"),
            mean_pm(f64::NAN, f64::NAN),
            json!(3),
        ]);
        let md = t.markdown();
        assert!(md.contains("| plain | 12.35 ± 0.500 | 3 |"), "{md}");
        assert!(md.contains("| momentum | – | 3 |"), "{md}");
        assert_eq!(t.json()[0]["cost"], json!([12.345, 0.5]));
        assert_eq!(t.json()[1]["runs"], json!(3));
    }
}
