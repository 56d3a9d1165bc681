//! The `smooth_options` fuzzer's corpus, replayed on stable through the fuzz
//! target's own body (`colorsmooth_wasm::fuzzing`).
#![cfg(not(target_arch = "wasm32"))]

use std::path::Path;

#[test]
fn the_smooth_options_corpus_replays_without_a_panic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus/smooth_options");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 10, "{} inputs", files.len());
    for path in files {
        let bytes = std::fs::read(&path).unwrap();
        let replay = std::panic::catch_unwind(|| colorsmooth_wasm::fuzzing::smooth_options(&bytes));
        assert!(replay.is_ok(), "fuzz input {}", path.display());
    }
}
