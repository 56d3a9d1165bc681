//! The body of the `cloud_file` fuzz target in `fuzz/`, public so that the
//! stable test suite replays the fuzzer's corpus and findings through exactly
//! the same code (`tests/integration/fuzz_replay.rs`). It returns quietly on
//! an error value and panics only on a bug: a panic, a file written that does
//! not read back, or a round trip that changes the cloud.

use crate::cloud::{PointCloud, is_valid_position};
use crate::io::{CloudFile, Encoding};

/// Any bytes through [`CloudFile::parse`] and [`CloudFile::parse_owned`],
/// which must agree; a file that parses gets half its
/// colors changed and is written in every encoding of its container, each
/// of which must read back to the same cloud.
pub fn cloud_file(data: &[u8]) {
    let parsed = CloudFile::parse(data);
    // The reader that takes the buffer reads the same file (compared as
    // written: NaN positions are not equal to themselves), or fails the same way.
    match (&parsed, CloudFile::parse_owned(data.to_vec())) {
        (Ok(a), Ok(b)) => assert_eq!(a.to_bytes(None), b.to_bytes(None), "parse_owned"),
        (Err(a), Err(b)) => assert_eq!(*a, b, "parse_owned"),
        (a, b) => panic!("parse gave {a:?}, parse_owned {b:?}"),
    }
    let Ok(mut file) = parsed else {
        return;
    };
    let n = file.cloud().len();
    let colors: Vec<[u8; 3]> = file.cloud().colors.iter().map(|c| c.map(|v| !v)).collect();
    let rewrite: Vec<bool> = (0..n).map(|i| i % 2 == 0).collect();
    if let Err(e) = file.set_colors(&colors, &rewrite) {
        panic!("colors of the right length refused: {e}");
    }
    for &encoding in Encoding::ALL {
        let Ok(bytes) = file.to_bytes(Some(encoding)) else {
            continue;
        };
        match CloudFile::parse(&bytes) {
            Ok(back) => same_cloud(file.cloud(), back.cloud(), encoding),
            Err(e) => panic!("written as {encoding} but not read back: {e}"),
        }
    }
}

fn same_cloud(a: &PointCloud, b: &PointCloud, encoding: Encoding) {
    assert_eq!(a.len(), b.len(), "{encoding}: point count");
    assert_eq!(a.colors, b.colors, "{encoding}: colors");
    assert_eq!(a.grid, b.grid, "{encoding}: organized size");
    for (i, (p, q)) in a.positions.iter().zip(&b.positions).enumerate() {
        let valid = is_valid_position(p);
        assert_eq!(
            valid,
            is_valid_position(q),
            "{encoding}: validity of point {i}"
        );
        if valid {
            assert_eq!(
                p.map(f32::to_bits),
                q.map(f32::to_bits),
                "{encoding}: point {i}"
            );
        }
    }
}
