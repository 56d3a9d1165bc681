//! The fuzzer's corpus and every input it ever flagged, replayed on stable
//! through the fuzz target's own body (`colorsmooth::fuzzing`), plus one test
//! per finding that pins what the fix does.

use std::path::Path;

use colorsmooth::CloudFile;

fn inputs(dir: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz").join(dir);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

/// Every input through a fuzz target's body, none of which may panic.
fn replay(inputs: &[(String, Vec<u8>)], body: fn(&[u8])) {
    for (name, bytes) in inputs {
        let replay = std::panic::catch_unwind(|| body(bytes));
        assert!(replay.is_ok(), "fuzz input {name}");
    }
}

#[test]
fn the_cloud_file_corpus_replays_without_a_panic() {
    let corpus = inputs("corpus/cloud_file");
    assert!(corpus.len() >= 10, "{} inputs", corpus.len());
    replay(&corpus, colorsmooth::fuzzing::cloud_file);
    replay(
        &inputs("regressions/cloud_file"),
        colorsmooth::fuzzing::cloud_file,
    );
}

fn finding(name: &str) -> String {
    let bytes = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fuzz/regressions/cloud_file")
            .join(name),
    )
    .unwrap();
    CloudFile::parse(&bytes).unwrap_err().to_string()
}

#[test]
fn laz_chunk_table_count_of_billions_is_refused_before_allocating() {
    // The laz crate sized its chunk table from this count (25 GB).
    let err = finding("laz_chunk_table_count_of_billions");
    assert!(
        err.contains("chunks, more than 576 points can fill"),
        "{err}"
    );
}

#[test]
fn laz_layer_size_of_gigabytes_is_refused_before_allocating() {
    // A layered chunk (point format 8) whose layer sizes add up to 18 GB:
    // the laz crate resized a buffer to each before reading it.
    let err = finding("laz_layer_size_of_gigabytes");
    assert!(
        err.contains("declares 576 points in layers of 18342954054 bytes, past the file's end"),
        "{err}"
    );
}

#[test]
fn laz_decoder_panics_on_corrupt_stream_become_an_error() {
    // The laz crate's arithmetic decoder indexed past its model's table on
    // this stream (a panic, a trap in wasm); the vendored copy checks it.
    let err = finding("laz_decoder_panics_on_corrupt_stream");
    assert_eq!(
        err,
        "LAS file: LAZ chunk 0 (points 0 to 575): IoError: corrupt arithmetic-coded stream: the value is past the model's table"
    );
}

#[test]
fn laz_gps_time_recursion_overflows_the_stack_no_more() {
    // Point format 6: the laz crate decoded gps time sequence switches by
    // calling itself, without end on this stream (a stack overflow abort
    // natively, a RangeError in wasm); the vendored copy loops, bounded.
    let err = finding("laz_gps_time_recursion_overflows_the_stack");
    assert_eq!(
        err,
        "LAS file: LAZ chunk 0 (points 0 to 575): IoError: corrupt gps time: more sequence switches than sequences"
    );
}

#[test]
fn las_header_size_past_the_file_end_is_refused() {
    // A 1.4 header size of 375 in a 230-byte file: the point count was read
    // from past the end before the sizes were checked.
    let err = finding("las_header_size_past_the_file_end");
    assert_eq!(
        err,
        "LAS file: header size 375 and point data offset 794 do not fit a file of 230 bytes"
    );
}

#[test]
fn laz_records_longer_than_the_vlr_items_are_refused() {
    // The header's record length and the laszip items disagreed: the points
    // were compressed misaligned and came back with other colors.
    let err = finding("laz_records_longer_than_the_vlr_items");
    assert_eq!(
        err,
        "LAS file: the header's records are 34 bytes but the laszip VLR's items make 50"
    );
}

#[test]
fn laz_items_size_sum_overflows_u16_no_more() {
    // The laz crate summed the laszip VLR's item sizes in 16 bits: these add
    // up to 65,573 (an overflow panic in the fuzz build, 37 when wrapped).
    let err = finding("laz_items_size_sum_overflows_u16");
    assert_eq!(
        err,
        "LAS file: the header's records are 42 bytes but the laszip VLR's items make 65573"
    );
}
