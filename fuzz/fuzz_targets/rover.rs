//! Rover descriptions (axel-dyn's loader): TOML and JSON, validated.
#![no_main]

use axel_dyn::Rover;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = Rover::from_toml_str(text);
        let _ = Rover::from_json_str(text);
    }
});
