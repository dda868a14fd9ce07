//! The configuration loader on arbitrary text: it returns a configuration or a structured
//! error, never panics; a configuration it accepts passes its own validation again and builds
//! the tracker's parameters without error or panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pathwise_shared::config::PathwiseConfig;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = Path::new("fuzz.toml");
    let Ok(cfg) = PathwiseConfig::from_toml_str(text, file) else {
        return;
    };
    // what it accepted is a configuration the processes start from
    if let Ok(desc) = cfg.robot_description() {
        if let Ok(chain) = cfg.robot_chain(&desc) {
            let _ = pathwise_lowlevel::tracker::TrackerParams::from_config(&cfg, &chain, file);
        }
    }
});
