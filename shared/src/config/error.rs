use std::path::PathBuf;

/// A configuration that cannot be used. Printed as `file: key = value, allowed: ...`.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{file}: cannot read: {reason}")]
    Io {
        /// The file.
        file: PathBuf,
        /// OS error text.
        reason: String,
    },
    /// Not valid TOML, an unknown key, or a value of the wrong type (the text names the line).
    #[error("{file}: {reason}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// The TOML parser's message with line and column.
        reason: String,
    },
    /// A value outside its allowed range.
    #[error("{file}: {key} = {value}, allowed: {allowed}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Dotted key, e.g. `tracker.ramp_time_s`.
        key: String,
        /// The offending value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The robot description does not fit the configuration (or cannot be loaded).
    #[error("{file}: {key}: {source}")]
    Robot {
        /// The configuration file.
        file: PathBuf,
        /// The key whose value led to the description's error, e.g. `robot.tip_link`.
        key: String,
        /// The description's error (names the URDF, the link or joint, and what is allowed).
        source: Box<crate::model::ModelError>,
    },
}

impl ConfigError {
    /// A description error met while resolving `key`.
    pub fn robot(file: &std::path::Path, key: &str, source: crate::model::ModelError) -> Self {
        Self::Robot {
            file: file.to_path_buf(),
            key: key.into(),
            source: Box::new(source),
        }
    }

    /// An out-of-range value.
    pub fn invalid(
        file: &std::path::Path,
        key: impl Into<String>,
        value: impl std::fmt::Debug,
        allowed: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            file: file.to_path_buf(),
            key: key.into(),
            value: format!("{value:?}"),
            allowed: allowed.into(),
        }
    }
}

/// Checks `lo <= v <= hi` (and finiteness).
/// A SCHED_FIFO priority: 1..=99, or 0 for SCHED_OTHER.
pub(crate) fn check_rt_priority(
    file: &std::path::Path,
    key: &str,
    priority: i32,
) -> Result<(), ConfigError> {
    if (0..=99).contains(&priority) {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            file,
            key,
            priority,
            "0 ..= 99 (0: SCHED_OTHER)",
        ))
    }
}

pub(crate) fn check_range(
    file: &std::path::Path,
    key: &str,
    v: f64,
    lo: f64,
    hi: f64,
) -> Result<(), ConfigError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ConfigError::invalid(file, key, v, format!("{lo} ..= {hi}")))
    }
}
