//! The bodies of the fuzz targets in `fuzz/`, public so that the stable test
//! suite replays the fuzzer's corpus and findings through exactly the same
//! code (`tests/integration/fuzz_replay.rs`). Each returns quietly on an error value and
//! panics only on a bug: a panic, a file written that does not read back, or
//! a round trip that changes the cloud.

use crate::cloud::{PointCloud, is_valid_position};
use crate::io::{CloudFile, Encoding};
use crate::option_object::{OptionObject, OptionValue, SMOOTH_KEYS};
use crate::options::{ColorRange, Filter, Method};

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

/// Any bytes decoded into the options object a JS caller could pass to
/// `smooth` (known and unknown keys, values of every JS type, the numbers
/// that sit on the edges of the SPEC's ranges), read by
/// [`OptionObject::smooth_options`] as the wasm binding reads it; options
/// that are accepted smooth a small cloud, which must give an error value or
/// one result per point with every unsmoothed point's color unchanged.
pub fn smooth_options(data: &[u8]) {
    let mut bytes = data.iter().copied();
    let mut entries = Vec::new();
    while let (Some(key), Some(kind)) = (bytes.next(), bytes.next()) {
        let key = match SMOOTH_KEYS.get(key as usize % (SMOOTH_KEYS.len() + 2)) {
            Some(k) => k.to_string(),
            None if key % 2 == 0 => "radious".to_string(),
            None => String::new(),
        };
        let value = match kind % 7 {
            0 => None,
            1 => Some(OptionValue::Bool(kind & 8 != 0)),
            2 => Some(OptionValue::Number(edge_number(&mut bytes))),
            3 => Some(OptionValue::Number(f64::from_le_bytes(
                std::array::from_fn(|_| bytes.next().unwrap_or(0)),
            ))),
            4 => {
                Some(OptionValue::BigInt((kind & 8 != 0).then(|| {
                    u64::from(bytes.next().unwrap_or(0)) << (kind >> 4)
                })))
            }
            5 => Some(OptionValue::Text(name(bytes.next().unwrap_or(0)))),
            _ => Some(OptionValue::Other("Object".into())),
        };
        entries.push((key, value));
    }
    let options = match OptionObject::new("option", SMOOTH_KEYS, entries) {
        Ok(object) => object.smooth_options(),
        Err(e) => return assert!(!e.to_string().is_empty()),
    };
    let Ok(options) = options else { return };
    let cloud = small_cloud();
    let Ok(out) = crate::smooth(&cloud, &options) else {
        return;
    };
    assert_eq!(out.colors.len(), cloud.len(), "{options:?}");
    for (i, smoothed) in out.smoothed.iter().enumerate() {
        if !smoothed {
            assert_eq!(out.colors[i], cloud.colors[i], "point {i} {options:?}");
        }
    }
}

/// The numbers at the edges of the SPEC's ranges, and some beyond them.
fn edge_number(bytes: &mut impl Iterator<Item = u8>) -> f64 {
    const EDGES: &[f64] = &[
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        0.03,
        0.1,
        3.0,
        8.0,
        8.000000001,
        1e-300,
        5e-324,
        1e300,
        f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        4e9,
        9_007_199_254_740_991.0,
        9_007_199_254_740_992.0,
        1.5,
    ];
    EDGES[bytes.next().unwrap_or(0) as usize % EDGES.len()]
}

/// A filter, method or range name, or a near miss.
fn name(pick: u8) -> String {
    let names: Vec<&str> = Filter::ALL
        .iter()
        .map(|f| f.name())
        .chain(Method::ALL.iter().map(|m| m.name()))
        .chain(ColorRange::ALL.iter().map(|r| r.name()))
        .chain(["", "Mean", "bilateral ", "\u{0}"])
        .collect();
    names[pick as usize % names.len()].to_string()
}

/// A 6×5 organized frame, 1 cm apart, with a textured half, a flat half and
/// one invalid point.
fn small_cloud() -> PointCloud {
    let (w, h) = (6, 5);
    let positions = (0..w * h)
        .map(|i| match i {
            7 => [f32::NAN; 3],
            _ => [(i % w) as f32 * 0.01, (i / w) as f32 * 0.01, 1.0],
        })
        .collect();
    let colors = (0..w * h)
        .map(|i| match i % w < 3 {
            true => [
                (i * 37 % 256) as u8,
                (i * 91 % 256) as u8,
                (i * 13 % 256) as u8,
            ],
            false => [120, 130, 140],
        })
        .collect();
    PointCloud::new(positions, colors)
        .and_then(|c| c.with_grid(w, h))
        .expect("a valid frame")
}
