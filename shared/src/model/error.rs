use std::path::PathBuf;

/// Everything that can go wrong loading a robot description. Each variant names the file and,
/// where it applies, the joint or link, the field, the bad value and what is allowed.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("{file}: cannot read: {reason}")]
    Io {
        /// The file.
        file: PathBuf,
        /// OS error text.
        reason: String,
    },
    /// The XML is malformed or does not follow the URDF schema.
    #[error("{file}: not a valid URDF: {reason}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// Parser message (includes the line where the parser knows it).
        reason: String,
    },
    /// A joint field holds a value outside what is allowed.
    #[error("{file}: joint '{joint_name}': {field} = {value}, allowed: {allowed}")]
    Joint {
        /// The file.
        file: PathBuf,
        /// The joint's name.
        joint_name: String,
        /// The field (e.g. `limit.velocity`).
        field: &'static str,
        /// The offending value, as text.
        value: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A link field holds a value outside what is allowed.
    #[error("{file}: link '{link_name}': {field} = {value}, allowed: {allowed}")]
    Link {
        /// The file.
        file: PathBuf,
        /// The link's name.
        link_name: String,
        /// The field.
        field: &'static str,
        /// The offending value.
        value: String,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A link named by a joint, or asked for as root or tip, does not exist.
    #[error("{file}: no link named '{link_name}' ({context})")]
    UnknownLink {
        /// The file.
        file: PathBuf,
        /// The missing link.
        link_name: String,
        /// Where it was referenced.
        context: String,
    },
    /// The links do not form a tree with one root.
    #[error("{file}: {reason}")]
    NotATree {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A joint in the chain has a type pathwise's chains do not support.
    #[error(
        "{file}: joint '{joint_name}' of type {kind} is in the chain to '{tip}'; allowed in a \
         chain: revolute, continuous, prismatic, fixed"
    )]
    UnsupportedJoint {
        /// The file.
        file: PathBuf,
        /// The joint.
        joint_name: String,
        /// Its type.
        kind: String,
        /// The chain's tip link.
        tip: String,
    },
}
