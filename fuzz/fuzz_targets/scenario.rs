//! Simulation scenarios (axel-dyn): JSON, validated.
#![no_main]

use axel_dyn::Scenario;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = Scenario::from_json_str(text);
    }
});
