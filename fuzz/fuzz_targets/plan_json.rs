//! Fuzz target `plan_json`: see `bodies::plan_json` (the body the corpus replay in
//! `tests/fuzz_corpus.rs` runs too).
#![no_main]

#[path = "../bodies/mod.rs"]
mod bodies;

libfuzzer_sys::fuzz_target!(|data: &[u8]| bodies::plan_json(data));
