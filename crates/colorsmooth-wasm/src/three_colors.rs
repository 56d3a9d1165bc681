//! Client colors: typed arrays (sRGB by default) and three.js color
//! attributes (linear-sRGB by default), handed over as levels and back in
//! the caller's own representation (SPEC §9).

use colorsmooth::{AttributeLayout, ClientColors, ColorSpace, ColorValues};
use js_sys::{Float32Array, Reflect, Uint8Array, Uint16Array};
use wasm_bindgen::prelude::*;

use crate::convert::{JsResult, colors_arg, fail, flat_colors, js_error, option_object, type_name};

fn flag(object: &JsValue, key: &str) -> bool {
    Reflect::get(object, &key.into()).is_ok_and(|v| v.is_truthy())
}

fn count_field(object: &JsValue, key: &str, what: &str) -> JsResult<usize> {
    let v = Reflect::get(object, &key.into())
        .ok()
        .and_then(|v| v.as_f64())
        .filter(|v| *v >= 0.0 && v.fract() == 0.0);
    v.map(|v| v as usize)
        .ok_or_else(|| JsError::new(&format!("{what} has no valid `{key}`")))
}

/// A `BufferAttribute` or `InterleavedBufferAttribute`, read through the
/// fields its accessors read (`array`, `itemSize`, `data.stride`, `offset`):
/// its typed array and the core's layout of the colors in it.
fn attribute_layout(value: &JsValue) -> JsResult<Option<(JsValue, AttributeLayout)>> {
    let interleaved = flag(value, "isInterleavedBufferAttribute");
    if !interleaved && !flag(value, "isBufferAttribute") {
        return Ok(None);
    }
    let what = "the color attribute";
    let item_size = count_field(value, "itemSize", what)?;
    if item_size < 3 {
        return fail(format!(
            "{what} has itemSize {item_size}; colors need 3 (rgb) or 4 (rgba)"
        ));
    }
    let count = count_field(value, "count", what)?;
    let (array, offset, stride) = if interleaved {
        let data = Reflect::get(value, &"data".into()).unwrap_or(JsValue::UNDEFINED);
        let array = Reflect::get(&data, &"array".into()).unwrap_or(JsValue::UNDEFINED);
        (
            array,
            count_field(value, "offset", what)?,
            count_field(&data, "stride", "the interleaved buffer")?,
        )
    } else {
        let array = Reflect::get(value, &"array".into()).unwrap_or(JsValue::UNDEFINED);
        (array, 0, item_size)
    };
    let layout = AttributeLayout {
        offset,
        stride,
        count,
        normalized: flag(value, "normalized"),
    };
    Ok(Some((array, layout)))
}

/// The values of a typed array of colors: Uint8 (or Uint8Clamped), Uint16 or Float32.
fn color_values(value: &JsValue, name: &str) -> JsResult<ColorValues> {
    if let Some(a) = value.dyn_ref::<Uint8Array>() {
        Ok(ColorValues::U8(a.to_vec()))
    } else if let Some(a) = value.dyn_ref::<js_sys::Uint8ClampedArray>() {
        Ok(ColorValues::U8(a.to_vec()))
    } else if let Some(a) = value.dyn_ref::<Uint16Array>() {
        Ok(ColorValues::U16(a.to_vec()))
    } else if let Some(a) = value.dyn_ref::<Float32Array>() {
        Ok(ColorValues::F32(a.to_vec()))
    } else {
        fail(format!(
            "{name} must be a Uint8Array, Uint16Array or Float32Array (r, g, b per point) or a three.js color attribute, got {}",
            type_name(value)
        ))
    }
}

/// How a run hands colors over and back: `{ colorSpace, outputFloat }`.
struct ColorControl {
    space: Option<ColorSpace>,
    output_float: bool,
}

const CONTROL_KEYS: &[&str] = &["colorSpace", "outputFloat"];

fn color_control(value: &JsValue) -> JsResult<ColorControl> {
    let o = option_object(value, "control", CONTROL_KEYS)?;
    Ok(ColorControl {
        space: o.name::<ColorSpace>("colorSpace").map_err(js_error)?,
        output_float: o.boolean("outputFloat").map_err(js_error)?.unwrap_or(false),
    })
}

/// A client's colors (SPEC §9): typed arrays default to sRGB, three.js
/// attributes to linear-sRGB (three.js's working color space).
pub(crate) fn client_colors(
    value: &JsValue,
    name: &str,
    space: Option<ColorSpace>,
) -> JsResult<ClientColors> {
    let (values, default) = match attribute_layout(value)? {
        Some((array, layout)) => (
            layout
                .select(color_values(&array, "the color attribute's array")?)
                .map_err(js_error)?,
            ColorSpace::SrgbLinear,
        ),
        None => (color_values(value, name)?, ColorSpace::Srgb),
    };
    ClientColors::new(values, space.unwrap_or(default)).map_err(js_error)
}

/// The client's values with `levels` where `smoothed` is set, as a typed
/// array of the input's type (or Float32 with `output_float`).
pub(crate) fn client_output(
    colors: &ClientColors,
    levels: &[[u8; 3]],
    smoothed: &[bool],
    output_float: bool,
) -> JsResult<JsValue> {
    if output_float {
        let floats = colors
            .floats_with_levels(levels, smoothed)
            .map_err(js_error)?;
        return Ok(Float32Array::from(&floats[..]).into());
    }
    Ok(
        match colors.with_levels(levels, smoothed).map_err(js_error)? {
            ColorValues::U8(v) => Uint8Array::from(&v[..]).into(),
            ColorValues::U16(v) => Uint16Array::from(&v[..]).into(),
            ColorValues::F32(v) => Float32Array::from(&v[..]).into(),
        },
    )
}

/// Colors held on the main thread while workers smooth their levels:
/// `new ColorInput(colors, control?)`, `.levels`, then `.finish(levels, smoothed)`.
#[wasm_bindgen(js_name = ColorInput)]
pub struct JsColorInput {
    pub(crate) colors: ClientColors,
    pub(crate) output_float: bool,
}

#[wasm_bindgen(js_class = ColorInput)]
impl JsColorInput {
    /// Reads `colors` (typed array or three.js attribute) in `control.colorSpace`.
    #[wasm_bindgen(constructor)]
    pub fn new(colors: JsValue, control: JsValue) -> JsResult<JsColorInput> {
        let control = color_control(&control)?;
        Ok(JsColorInput {
            colors: client_colors(&colors, "colors", control.space)?,
            output_float: control.output_float,
        })
    }

    /// Number of points.
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> u32 {
        self.colors.points() as u32
    }

    /// The color space the values are read in.
    #[wasm_bindgen(getter, js_name = colorSpace)]
    pub fn color_space(&self) -> String {
        self.colors.space.name().into()
    }

    /// The sRGB levels the filters work on, r g b per point.
    #[wasm_bindgen(getter)]
    pub fn levels(&self) -> Uint8Array {
        flat_colors(self.colors.levels())
    }

    /// The input's values with the smoothed points' new levels, in the
    /// input's representation (Float32 with `outputFloat`).
    pub fn finish(&self, levels: Uint8Array, smoothed: Uint8Array) -> JsResult<JsValue> {
        let levels = colors_arg(&levels.into(), "levels")?;
        let smoothed: Vec<bool> = smoothed.to_vec().into_iter().map(|f| f != 0).collect();
        client_output(&self.colors, &levels, &smoothed, self.output_float)
    }
}
