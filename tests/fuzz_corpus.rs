//! The kept fuzz corpora replayed through the fuzz targets' own bodies (`fuzz/bodies`), on
//! stable and in seconds: every input the fuzzers kept (the seeds and what they found
//! interesting) must still end in an error or a value, never a panic, and every target must
//! have its corpus.

#[path = "../fuzz/bodies/mod.rs"]
mod bodies;

use std::path::Path;

#[test]
fn every_kept_fuzz_input_replays_without_a_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    let mut replayed = Vec::new();
    for (name, body) in bodies::TARGETS {
        let dir = root.join(name);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("the corpus of fuzz target {name} ({}): {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        assert!(
            !files.is_empty(),
            "the corpus of fuzz target {name} is empty"
        );
        for file in &files {
            let data = std::fs::read(file).unwrap();
            let outcome = std::panic::catch_unwind(|| body(&data));
            assert!(
                outcome.is_ok(),
                "fuzz target {name} panics on {}",
                file.display()
            );
        }
        replayed.push(format!("{name}: {}", files.len()));
    }
    eprintln!("replayed {}", replayed.join(", "));
}
