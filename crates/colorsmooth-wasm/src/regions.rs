//! Parts of a cloud (SPEC §11) for viewers that stream: given points (a
//! node the viewer holds, with its neighbours as halo) and the helpers that
//! put a file's f64 coordinates and 16-bit colors into the run's frame
//! and levels, and the new levels back into the file's values.

use colorsmooth::{WideLevels, WideLevelsScan};
use js_sys::{Float32Array, Float64Array, Object, Uint16Array};
use wasm_bindgen::prelude::*;

use crate::convert::{
    JsResult, colors_arg, fail, flat_colors, js_error, positions_arg, set, smooth_options, triples,
    type_name,
};
use crate::smoothing::output_object;

fn convention_arg(name: &str) -> JsResult<WideLevels> {
    name.parse().map_err(js_error)
}

fn values_arg(value: &JsValue, name: &str) -> JsResult<Vec<[u16; 3]>> {
    let Some(array) = value.dyn_ref::<Uint16Array>() else {
        return fail(format!(
            "{name} must be a Uint16Array (r, g, b per point), got {}",
            type_name(value)
        ));
    };
    let len = array.length() as usize;
    if !len.is_multiple_of(3) {
        return fail(format!(
            "{name} has {len} values, not a multiple of 3 (r, g, b per point)"
        ));
    }
    triples(len, |flat| array.copy_to(flat))
}

/// `smoothOwn(positions, colors, ownCount, options?)`: the first `ownCount`
/// points are the caller's own, the rest their halo; each own point gets
/// the whole run's result over all of them (SPEC §11). Returns the own
/// points' `colors` (levels), `smoothed`, `radius`, `entropy` and `stats`.
#[wasm_bindgen(js_name = smoothOwn)]
pub fn smooth_own(
    positions: JsValue,
    colors: JsValue,
    own_count: u32,
    options: JsValue,
) -> JsResult<Object> {
    let options = smooth_options(&options)?;
    let (positions, colors) = (positions_arg(&positions)?, colors_arg(&colors, "colors")?);
    let out = colorsmooth::smooth_own(positions, colors, own_count as usize, &options)
        .map_err(js_error)?;
    let levels = flat_colors(&out.colors);
    Ok(output_object(&out, levels.into()))
}

/// `givenPoints(coordinates, origin, values, convention)`: a file's points
/// as `smoothOwn` takes them — `positions` (Float32Array, each coordinate
/// less `origin` narrowed as the readers narrow it) and `colors` (levels of
/// the 16-bit `values` in the file's `convention`: '8-bit', 'x256' or
/// 'x257').
#[wasm_bindgen(js_name = givenPoints)]
pub fn given_points(
    coordinates: &Float64Array,
    origin: &Float64Array,
    values: JsValue,
    convention: &str,
) -> JsResult<Object> {
    let wide = convention_arg(convention)?;
    let positions = local_positions(coordinates, origin)?;
    let values = values_arg(&values, "values")?;
    if 3 * values.len() != positions.length() as usize {
        return fail(format!(
            "{} points of coordinates but {} of values",
            positions.length() / 3,
            values.len()
        ));
    }
    let levels: Vec<[u8; 3]> = (values.iter()).map(|v| v.map(|v| wide.level(v))).collect();
    let o = Object::new();
    set(&o, "positions", positions);
    set(&o, "colors", flat_colors(&levels));
    Ok(o)
}

/// `localPositions(coordinates, origin)`: f64 coordinates in a run's frame,
/// each less `origin` and narrowed to f32 as the readers narrow it — a
/// viewer's Float64 positions (loaders.gl's `fp64`) as `smoothOwn` takes
/// them.
#[wasm_bindgen(js_name = localPositions)]
pub fn local_positions(
    coordinates: &Float64Array,
    origin: &Float64Array,
) -> JsResult<Float32Array> {
    if origin.length() != 3 {
        return fail(format!(
            "origin has {} values, not 3 (x, y, z)",
            origin.length()
        ));
    }
    let len = coordinates.length() as usize;
    if !len.is_multiple_of(3) {
        return fail(format!(
            "coordinates has {len} values, not a multiple of 3 (x, y, z per point)"
        ));
    }
    let coordinates = triples(len, |flat| coordinates.copy_to(flat))?;
    let origin = [0, 1, 2].map(|k| origin.get_index(k));
    let positions = colorsmooth::local_positions(&coordinates, origin);
    Ok(Float32Array::from(positions.as_flattened()))
}

/// `storedValues(levels, values, convention)`: the 16-bit values a file in
/// `convention` stores for new `levels`, each band's old value kept where
/// its level did not change (as the whole run writes them).
#[wasm_bindgen(js_name = storedValues)]
pub fn stored_values(levels: JsValue, values: JsValue, convention: &str) -> JsResult<Uint16Array> {
    let wide = convention_arg(convention)?;
    let (levels, values) = (
        colors_arg(&levels, "levels")?,
        values_arg(&values, "values")?,
    );
    if levels.len() != values.len() {
        return fail(format!(
            "{} points of levels but {} of values",
            levels.len(),
            values.len()
        ));
    }
    let stored: Vec<[u16; 3]> = (levels.iter().zip(&values))
        .map(|(l, v)| [0, 1, 2].map(|b| wide.rewrite(v[b], l[b])))
        .collect();
    Ok(Uint16Array::from(stored.as_flattened()))
}

/// `colorConvention(values)`: how 16-bit `values` hold levels, decided
/// from all of them as SPEC §9 decides a file's ('8-bit', 'x256' or
/// 'x257'); only a whole file's values give the whole run's.
#[wasm_bindgen(js_name = colorConvention)]
pub fn color_convention(values: JsValue) -> JsResult<String> {
    let mut scan = WideLevelsScan::default();
    values_arg(&values, "values")?
        .into_iter()
        .for_each(|v| scan.add(v));
    Ok(scan.decide().name().to_string())
}

/// `haloAlong(options?)`: how far from a point, along x, y and z, the
/// points its result depends on may lie (SPEC §11's halo per axis): what a
/// viewer gathers around its own points for `smoothOwn`.
#[wasm_bindgen(js_name = haloAlong)]
pub fn halo_along(options: JsValue) -> JsResult<Float64Array> {
    let options = smooth_options(&options)?;
    Ok(Float64Array::from(&colorsmooth::halo_along(&options)[..]))
}
