//! Test data: the synthetic scenes and the noise models (SPEC §6).

use colorsmooth::{PointCloud, SCENES};
use js_sys::{Array, Float32Array, Object, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;

use crate::convert::{
    JsResult, colors_arg, flat_colors, js_error, option_object, option_value, positions_arg, set,
};
use crate::option_object::{NOISE_KEYS, OptionObject};

/// `addNoise(positions, colors, { kind, sigma, rho, a, b, c, seed, width, height })`:
/// new colors (SPEC §6); width and height mark an organized cloud (vignetting).
#[wasm_bindgen(js_name = addNoise)]
pub fn add_noise(positions: JsValue, colors: JsValue, options: JsValue) -> JsResult<Uint8Array> {
    let o = option_object(&options, "noise option", NOISE_KEYS)?;
    let noise = o.noise().map_err(js_error)?;
    let mut cloud = PointCloud::new(positions_arg(&positions)?, colors_arg(&colors, "colors")?)
        .map_err(js_error)?;
    if let (Some(w), Some(h)) = (
        o.integer("width").map_err(js_error)?,
        o.integer("height").map_err(js_error)?,
    ) {
        cloud = cloud.with_grid(w as usize, h as usize).map_err(js_error)?;
    }
    let seed = o.noise_seed().map_err(js_error)?;
    Ok(flat_colors(
        &colorsmooth::add_noise(&cloud, noise, seed).map_err(js_error)?,
    ))
}

/// `makeScene(name, width, height, seed?, { depthNoise, noise }?)`: a synthetic
/// frame, `{ positions, colors, cleanColors, width, height }`; `colors` carry
/// the noise when one is given (`noise` takes addNoise's options).
#[wasm_bindgen(js_name = makeScene)]
pub fn make_scene(
    name: String,
    width: u32,
    height: u32,
    seed: JsValue,
    options: JsValue,
) -> JsResult<Object> {
    let seed = OptionObject::new("scene", &["seed"], [("seed".into(), option_value(seed))])
        .and_then(|o| o.integer("seed"))
        .map_err(js_error)?
        .unwrap_or(0);
    let o = option_object(&options, "scene option", &["depthNoise", "noise"])?;
    let depth_noise = o.boolean("depthNoise").map_err(js_error)?.unwrap_or(false);
    let cloud = colorsmooth::make_scene(&name, width as usize, height as usize, depth_noise, seed)
        .map_err(js_error)?;
    // The object's own `noise` key, itself an options object.
    let noise = Reflect::get(&options, &"noise".into()).unwrap_or(JsValue::UNDEFINED);
    let colors = if noise.is_undefined() || noise.is_null() {
        cloud.colors.clone()
    } else {
        let n = option_object(&noise, "noise option", NOISE_KEYS)?;
        let (noise, seed) = (
            n.noise().map_err(js_error)?,
            n.noise_seed().map_err(js_error)?,
        );
        colorsmooth::add_noise(&cloud, noise, seed).map_err(js_error)?
    };
    let out = Object::new();
    set(
        &out,
        "positions",
        Float32Array::from(cloud.positions.as_flattened()),
    );
    set(&out, "colors", flat_colors(&colors));
    set(&out, "cleanColors", flat_colors(&cloud.colors));
    set(&out, "width", width);
    set(&out, "height", height);
    Ok(out)
}

/// `scenes()`: `[{ name, description }]` of the built-in scenes.
#[wasm_bindgen]
pub fn scenes() -> Array {
    SCENES
        .iter()
        .map(|(name, description)| {
            let o = Object::new();
            set(&o, "name", *name);
            set(&o, "description", *description);
            JsValue::from(o)
        })
        .collect()
}
