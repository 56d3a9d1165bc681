//! The body of the `smooth_options` fuzz target in `fuzz/`, public so that
//! the stable test suite replays the fuzzer's corpus through exactly the
//! same code (`tests/fuzz_replay.rs`). It returns quietly on an error value
//! and panics only on a bug.

use colorsmooth::{ColorRange, Filter, Method, PointCloud};

use crate::option_object::{OptionObject, OptionValue, smooth_keys};

/// Any bytes decoded into the options object a JS caller could pass to
/// `smooth` (known and unknown keys, values of every JS type, the numbers
/// that sit on the edges of the SPEC's ranges), read by
/// [`OptionObject::smooth_options`] as the wasm binding reads it; options
/// that are accepted smooth a small cloud, which must give an error value or
/// one result per point with every unsmoothed point's color unchanged.
pub fn smooth_options(data: &[u8]) {
    let mut bytes = data.iter().copied();
    let mut entries = Vec::new();
    let keys = smooth_keys();
    while let (Some(key), Some(kind)) = (bytes.next(), bytes.next()) {
        let key = match keys.get(key as usize % (keys.len() + 2)) {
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
    let options = match OptionObject::new("option", &keys, entries) {
        Ok(object) => object.smooth_options(),
        Err(e) => return assert!(!e.to_string().is_empty()),
    };
    let Ok(options) = options else { return };
    let cloud = small_cloud();
    let Ok(out) = colorsmooth::smooth(&cloud, &options) else {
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
