//! The quality index (SPEC §8): global and windowed UQI over the points
//! with finite positions.

use colorsmooth::check_same_length;
use js_sys::{Array, Object};
use wasm_bindgen::prelude::*;

use crate::convert::{JsResult, colors_arg, js_error, positions_arg, set};

/// `uqi(reference, other, positions?)`: `{ uqi, bands, mse, psnr, n }` over the
/// points with finite positions (all points when no positions are given).
#[wasm_bindgen]
pub fn uqi(reference: JsValue, other: JsValue, positions: JsValue) -> JsResult<Object> {
    let (reference, other, valid) = scored_colors(&reference, &other, &positions)?;
    let q = colorsmooth::quality_of_colors(&reference, &other, |i| valid[i]).map_err(js_error)?;
    Ok(quality_object(&q))
}

/// `{ uqi, bands, mse, psnr, n }`.
pub(crate) fn quality_object(q: &colorsmooth::Quality) -> Object {
    let o = index_object(q.uqi, q.bands);
    set(&o, "mse", q.mse);
    set(&o, "psnr", q.psnr);
    set(&o, "n", q.n as f64);
    o
}

/// `windowedUqi(reference, other, positions?, width, height)`: `{ uqi, bands,
/// windows }`, the mean Q over the 8×8 windows of an organized cloud whose
/// points all have finite positions (all points count when no positions are
/// given; SPEC §8).
#[wasm_bindgen(js_name = windowedUqi)]
pub fn windowed_uqi(
    reference: JsValue,
    other: JsValue,
    positions: JsValue,
    width: u32,
    height: u32,
) -> JsResult<Object> {
    let (reference, other, valid) = scored_colors(&reference, &other, &positions)?;
    let grid = colorsmooth::GridSize {
        width: width as usize,
        height: height as usize,
    };
    let q = colorsmooth::windowed_quality_of_colors(&reference, &other, &valid, grid)
        .map_err(js_error)?;
    let o = index_object(q.uqi, q.bands);
    set(&o, "windows", q.windows as f64);
    Ok(o)
}

/// A metric's reference colors, other colors and which points count.
type ScoredColors = (Vec<[u8; 3]>, Vec<[u8; 3]>, Vec<bool>);

/// The two color arrays a metric compares and which points count: those with
/// finite positions (all when no positions are given).
fn scored_colors(
    reference: &JsValue,
    other: &JsValue,
    positions: &JsValue,
) -> JsResult<ScoredColors> {
    let reference = colors_arg(reference, "reference")?;
    let other = colors_arg(other, "other")?;
    let n = reference.len();
    if positions.is_undefined() || positions.is_null() {
        return Ok((reference, other, vec![true; n]));
    }
    let p = positions_arg(positions)?;
    check_same_length(p.len(), n).map_err(js_error)?;
    let valid = p.iter().map(colorsmooth::is_valid_position).collect();
    Ok((reference, other, valid))
}

/// `{ uqi, bands }`, the part both forms of the index share.
fn index_object(uqi: f64, bands: [f64; 3]) -> Object {
    let o = Object::new();
    set(&o, "uqi", uqi);
    set(
        &o,
        "bands",
        bands.iter().map(|&b| JsValue::from(b)).collect::<Array>(),
    );
    o
}
