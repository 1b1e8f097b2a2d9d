//! Fuzz target `esri_ascii`: see `bodies::esri_ascii` (the body the corpus replay in
//! `tests/fuzz_corpus.rs` runs too).
#![no_main]

#[path = "../bodies/mod.rs"]
mod bodies;

libfuzzer_sys::fuzz_target!(|data: &[u8]| bodies::esri_ascii(data));
