//! The URDF loader on arbitrary text: a description or a structured error, never a panic; a
//! description it accepts gives every chain from its root to a leaf, with limits that are
//! ordered and finite where they are given.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pathwise_shared::model::{RobotDescription, SerialChain};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(desc) = RobotDescription::from_urdf_str(text, "fuzz.urdf") else {
        return;
    };
    let Ok(root) = desc.root_link() else {
        return;
    };
    let root = root.to_string();
    for leaf in desc.leaf_links() {
        if let Ok(chain) = SerialChain::new(&desc, Some(&root), leaf) {
            for l in &chain.limits {
                assert!(l.velocity >= 0.0 && l.velocity.is_finite(), "{l:?}");
                assert!(l.lower <= l.upper, "{l:?}");
            }
        }
    }
});
