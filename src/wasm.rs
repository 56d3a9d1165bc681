//! The JavaScript boundary (wasm32 only): typed arrays and option objects in,
//! typed arrays and plain objects out, every core error as a JS `Error` with
//! the same message. No logic lives here beyond the conversions.

use js_sys::{Array, ArrayBuffer, Float32Array, Object, Reflect, Uint8Array, Uint16Array};
use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::cloud::check_same_length;
use crate::error::Error;
use crate::io::{CloudFile, Encoding};
use crate::options::SmoothOptions;
use crate::ply::PlyFile;
use crate::{
    ClientColors, ColorSpace, ColorValues, NOISE_KEYS, OptionObject, OptionValue, PointCloud,
    SCENES, SMOOTH_KEYS, SmoothOutput, Smoother,
};

type JsResult<T> = Result<T, JsError>;

fn js_error(e: Error) -> JsError {
    JsError::new(&e.to_string())
}

fn fail<T>(message: String) -> JsResult<T> {
    Err(JsError::new(&message))
}

/// The last resort: a panic (a bug) is reported on the console instead of
/// vanishing into "unreachable executed".
#[wasm_bindgen(start)]
fn start() {
    std::panic::set_hook(Box::new(|info| {
        web_sys::console::error_1(&format!("colorsmooth panicked: {info}").into())
    }));
}

fn type_name(v: &JsValue) -> String {
    if v.is_null() {
        return "null".into();
    }
    let t = v.js_typeof().as_string().unwrap_or_default();
    let constructor = || {
        let c = Reflect::get(v, &"constructor".into()).ok()?;
        Reflect::get(&c, &"name".into()).ok()?.as_string()
    };
    if t == "object"
        && let Some(name) = constructor()
    {
        return name;
    }
    t
}

fn positions_arg(value: &JsValue) -> JsResult<Vec<[f32; 3]>> {
    let Some(array) = value.dyn_ref::<Float32Array>() else {
        return fail(format!(
            "positions must be a Float32Array (x, y, z per point), got {}",
            type_name(value)
        ));
    };
    let len = array.length() as usize;
    if !len.is_multiple_of(3) {
        return fail(format!(
            "positions has {len} values, not a multiple of 3 (x, y, z per point)"
        ));
    }
    triples(len, |flat| array.copy_to(flat))
}

/// `len` values copied by `copy` straight into triples: a big cloud has no
/// second copy.
fn triples<T: Copy + Default>(len: usize, copy: impl FnOnce(&mut [T])) -> JsResult<Vec<[T; 3]>> {
    let mut out = Vec::new();
    crate::io::reserve(&mut out, len / 3).map_err(js_error)?;
    out.resize(len / 3, [T::default(); 3]);
    copy(out.as_flattened_mut());
    Ok(out)
}

fn colors_arg(value: &JsValue, name: &str) -> JsResult<Vec<[u8; 3]>> {
    let array = if let Some(a) = value.dyn_ref::<Uint8Array>() {
        a.clone()
    } else if let Some(a) = value.dyn_ref::<js_sys::Uint8ClampedArray>() {
        Uint8Array::new_with_byte_offset_and_length(&a.buffer(), a.byte_offset(), a.length())
    } else {
        return fail(format!(
            "{name} must be a Uint8Array (r, g, b per point), got {}",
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

fn bytes_arg(value: &JsValue) -> JsResult<Vec<u8>> {
    if let Some(a) = value.dyn_ref::<Uint8Array>() {
        Ok(a.to_vec())
    } else if let Some(b) = value.dyn_ref::<ArrayBuffer>() {
        Ok(Uint8Array::new(b).to_vec())
    } else {
        fail(format!(
            "PLY bytes must be a Uint8Array or an ArrayBuffer, got {}",
            type_name(value)
        ))
    }
}

/// Where a three.js color attribute keeps its values: the typed array, the
/// first value's index, the values per point.
struct AttributeLayout {
    array: JsValue,
    offset: usize,
    stride: usize,
    count: usize,
    normalized: bool,
}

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
/// fields its accessors read (`array`, `itemSize`, `data.stride`, `offset`).
fn attribute_layout(value: &JsValue) -> JsResult<Option<AttributeLayout>> {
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
    Ok(Some(AttributeLayout {
        array,
        offset,
        stride,
        count,
        normalized: flag(value, "normalized"),
    }))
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

/// The r, g, b of each of `layout.count` items, in the attribute's value type.
fn attribute_values(layout: &AttributeLayout) -> JsResult<ColorValues> {
    let all = color_values(&layout.array, "the color attribute's array")?;
    let pick = |len: usize| -> JsResult<Vec<usize>> {
        let last = layout
            .count
            .checked_sub(1)
            .map(|k| layout.offset + k * layout.stride + 2);
        if last.is_some_and(|last| last >= len) {
            return fail(format!(
                "the color attribute declares {} items but its array holds {len} values",
                layout.count
            ));
        }
        Ok((0..layout.count)
            .flat_map(|k| (0..3).map(move |b| layout.offset + k * layout.stride + b))
            .collect())
    };
    if !layout.normalized && !matches!(all, ColorValues::F32(_)) {
        return fail(
            "the color attribute holds integers but is not normalized: three.js reads them as linear values, not 0..1"
                .into(),
        );
    }
    Ok(match all {
        ColorValues::U8(v) => ColorValues::U8(pick(v.len())?.into_iter().map(|i| v[i]).collect()),
        ColorValues::U16(v) => ColorValues::U16(pick(v.len())?.into_iter().map(|i| v[i]).collect()),
        ColorValues::F32(v) => ColorValues::F32(pick(v.len())?.into_iter().map(|i| v[i]).collect()),
    })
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
fn client_colors(value: &JsValue, name: &str, space: Option<ColorSpace>) -> JsResult<ClientColors> {
    let (values, default) = match attribute_layout(value)? {
        Some(layout) => (attribute_values(&layout)?, ColorSpace::SrgbLinear),
        None => (color_values(value, name)?, ColorSpace::Srgb),
    };
    ClientColors::new(values, space.unwrap_or(default)).map_err(js_error)
}

/// The client's values with `levels` where `smoothed` is set, as a typed
/// array of the input's type (or Float32 with `output_float`).
fn client_output(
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
    colors: ClientColors,
    output_float: bool,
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

/// A JS value as the core's [`OptionValue`]; `None` for undefined and null.
fn option_value(value: JsValue) -> Option<OptionValue> {
    if value.is_undefined() || value.is_null() {
        return None;
    }
    Some(if let Some(b) = value.as_bool() {
        OptionValue::Bool(b)
    } else if let Some(n) = value.as_f64() {
        OptionValue::Number(n)
    } else if value.is_bigint() {
        OptionValue::BigInt(u64::try_from(value).ok())
    } else if let Some(s) = value.as_string() {
        OptionValue::Text(s)
    } else {
        OptionValue::Other(type_name(&value))
    })
}

/// A plain JS object (or undefined/null: every default) as an [`OptionObject`].
fn option_object(value: &JsValue, what: &'static str, allowed: &[&str]) -> JsResult<OptionObject> {
    if value.is_undefined() || value.is_null() {
        return Ok(OptionObject::empty(what));
    }
    if !value.is_object() || value.is_array() {
        return fail(format!(
            "{what} must be a plain object, got {}",
            type_name(value)
        ));
    }
    let object: &Object = value.unchecked_ref();
    let keys = Object::keys(object);
    let entries = keys.iter().map(|key| {
        let value = Reflect::get(object, &key).unwrap_or(JsValue::UNDEFINED);
        (key.as_string().unwrap_or_default(), option_value(value))
    });
    OptionObject::new(what, allowed, entries).map_err(js_error)
}

fn smooth_options(value: &JsValue) -> JsResult<SmoothOptions> {
    option_object(value, "option", SMOOTH_KEYS)?
        .smooth_options()
        .map_err(js_error)
}

fn set(object: &Object, key: &str, value: impl Into<JsValue>) {
    // Reflect::set on a fresh plain object cannot fail.
    let _ = Reflect::set(object, &key.into(), &value.into());
}

fn flat_colors(colors: &[[u8; 3]]) -> Uint8Array {
    Uint8Array::from(colors.as_flattened())
}

/// A run's counts and times as JS sees them (numbers; `seeds` null unless batch).
#[derive(serde::Serialize)]
#[serde(rename_all = "camelCase")]
struct JsStats {
    points: f64,
    valid: f64,
    smoothed: f64,
    seeds: Option<f64>,
    neighbors_visited: f64,
    estimated_pairs: f64,
    index_ms: f64,
    filter_ms: f64,
}

/// A run's result as JS sees it, with its colors already in the caller's
/// representation.
fn output_object(out: &SmoothOutput, colors: JsValue) -> Object {
    let o = Object::new();
    set(&o, "colors", colors);
    set(
        &o,
        "smoothed",
        Uint8Array::from(&out.smoothed.iter().map(|&s| s as u8).collect::<Vec<_>>()[..]),
    );
    set(
        &o,
        "radius",
        Float32Array::from(&out.radius.iter().map(|&r| r as f32).collect::<Vec<_>>()[..]),
    );
    set(
        &o,
        "entropy",
        Float32Array::from(&out.entropy.iter().map(|&h| h as f32).collect::<Vec<_>>()[..]),
    );
    let s = &out.stats;
    let stats = JsStats {
        points: s.points as f64,
        valid: s.valid as f64,
        smoothed: s.smoothed as f64,
        seeds: s.seeds.map(|n| n as f64),
        neighbors_visited: s.neighbors_visited as f64,
        estimated_pairs: s.estimated_pairs as f64,
        index_ms: s.index_ms,
        filter_ms: s.filter_ms,
    };
    let stats = stats
        .serialize(&serde_wasm_bindgen::Serializer::new().serialize_missing_as_null(true))
        .unwrap_or(JsValue::NULL);
    set(&o, "stats", stats);
    o
}

/// A cloud prepared for smoothing: the index is built once, then any index
/// range can be smoothed; the slices of a split equal the single run.
#[wasm_bindgen(js_name = Smoother)]
pub struct JsSmoother {
    inner: Smoother,
}

#[wasm_bindgen(js_class = Smoother)]
impl JsSmoother {
    /// `new Smoother(positions: Float32Array, colors: Uint8Array, options?)`.
    #[wasm_bindgen(constructor)]
    pub fn new(positions: JsValue, colors: JsValue, options: JsValue) -> JsResult<JsSmoother> {
        let options = smooth_options(&options)?;
        let (positions, colors) = (positions_arg(&positions)?, colors_arg(&colors, "colors")?);
        Ok(JsSmoother {
            inner: Smoother::new(positions, colors, options).map_err(js_error)?,
        })
    }

    /// Number of points.
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> u32 {
        self.inner.len() as u32
    }

    /// Smooths points `start..end` (end exclusive).
    pub fn run(&self, start: u32, end: u32) -> JsResult<Object> {
        if start > end || end as usize > self.inner.len() {
            return fail(format!(
                "range {start}..{end} is outside the cloud of {} points",
                self.inner.len()
            ));
        }
        let out = self.inner.run(start as usize..end as usize, &|_| {});
        Ok(output_object(&out, flat_colors(&out.colors).into()))
    }
}

/// `latticeSlabs(positions, options, count)`: how a lattice run splits over
/// `count` workers so that each gives its points' colors bit for bit
/// (`crate::slab`): an array of `{ members: Uint32Array, owned: Uint32Array }`
/// (the points a worker needs, ascending, and the start, end pairs of its own
/// among them), or null when `options` cannot be split (another filter, or
/// the batch method).
#[wasm_bindgen(js_name = latticeSlabs)]
pub fn lattice_slabs(positions: JsValue, options: JsValue, count: u32) -> JsResult<JsValue> {
    let options = smooth_options(&options)?;
    let Some(halo) = crate::lattice_halo(&options) else {
        return Ok(JsValue::NULL);
    };
    let positions = positions_arg(&positions)?;
    let slabs = crate::split_into_slabs(&positions, count as usize, halo);
    let out = Array::new();
    for slab in &slabs {
        let o = Object::new();
        set(&o, "members", js_sys::Uint32Array::from(&slab.members[..]));
        let owned: Vec<u32> = (slab.owned.iter())
            .flat_map(|run| [run.start as u32, run.end as u32])
            .collect();
        set(&o, "owned", js_sys::Uint32Array::from(&owned[..]));
        out.push(&o);
    }
    Ok(out.into())
}

/// `smooth(positions, colors, options?, control?)`: the whole cloud in one
/// call. `colors` may be a typed array or a three.js color attribute;
/// `control` is `{ colorSpace, outputFloat }`, and the colors come back in the
/// input's representation (Float32 with `outputFloat`).
#[wasm_bindgen]
pub fn smooth(
    positions: JsValue,
    colors: JsValue,
    options: JsValue,
    control: JsValue,
) -> JsResult<Object> {
    let options = smooth_options(&options)?;
    let input = JsColorInput::new(colors, control)?;
    let smoother = Smoother::new(positions_arg(&positions)?, input.colors.levels(), options)
        .map_err(js_error)?;
    let out = smoother.run(0..smoother.len(), &|_| {});
    let colors = client_output(
        &input.colors,
        &out.colors,
        &out.smoothed,
        input.output_float,
    )?;
    Ok(output_object(&out, colors))
}

/// A parsed cloud file (PLY, LAS/LAZ or PCD): its cloud, and everything else
/// it held for writing back.
#[wasm_bindgen(js_name = CloudFile)]
pub struct JsCloudFile {
    inner: CloudFile,
}

#[wasm_bindgen(js_class = CloudFile)]
impl JsCloudFile {
    /// Positions, x y z per point relative to `origin` (NaN for points without depth).
    #[wasm_bindgen(getter)]
    pub fn positions(&self) -> Float32Array {
        Float32Array::from(self.inner.cloud().positions.as_flattened())
    }
    /// Colors, r g b per point (sRGB levels).
    #[wasm_bindgen(getter)]
    pub fn colors(&self) -> Uint8Array {
        flat_colors(&self.inner.cloud().colors)
    }
    /// Number of points.
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> u32 {
        self.inner.cloud().len() as u32
    }
    /// Columns of an organized cloud.
    #[wasm_bindgen(getter)]
    pub fn width(&self) -> Option<u32> {
        self.inner.cloud().grid.map(|g| g.width as u32)
    }
    /// Rows of an organized cloud.
    #[wasm_bindgen(getter)]
    pub fn height(&self) -> Option<u32> {
        self.inner.cloud().grid.map(|g| g.height as u32)
    }
    /// "PLY", "LAS" or "PCD".
    #[wasm_bindgen(getter)]
    pub fn container(&self) -> String {
        self.inner.container().into()
    }
    /// The encoding read: "ascii", "binary_little_endian", "binary_big_endian"
    /// (PLY), "binary", "binary_compressed" (PCD), "las" or "laz".
    #[wasm_bindgen(getter)]
    pub fn format(&self) -> String {
        self.inner.encoding().name().to_string()
    }
    /// What was subtracted from each axis before narrowing to f32: `[x, y, z]`.
    #[wasm_bindgen(getter)]
    pub fn origin(&self) -> Array {
        self.inner
            .origin()
            .iter()
            .map(|&v| JsValue::from(v))
            .collect()
    }
    /// The elements: `[{ name, count, properties: [names] }]` (PLY's own; a
    /// PCD's fields as one `points` element; a LAS file's points).
    #[wasm_bindgen(getter)]
    pub fn elements(&self) -> Array {
        let element = |name: &str, count: usize, properties: Vec<&str>| {
            let o = Object::new();
            set(&o, "name", name);
            set(&o, "count", count as f64);
            set(
                &o,
                "properties",
                properties.into_iter().map(JsValue::from).collect::<Array>(),
            );
            JsValue::from(o)
        };
        match &self.inner {
            CloudFile::Ply(ply) => ply
                .elements()
                .iter()
                .map(|e| {
                    element(
                        &e.name,
                        e.count,
                        e.properties.iter().map(|p| p.name.as_str()).collect(),
                    )
                })
                .collect(),
            CloudFile::Pcd(pcd) => [element("points", pcd.cloud().len(), pcd.field_names())]
                .into_iter()
                .collect(),
            CloudFile::Las(las) => [element("points", las.cloud().len(), Vec::new())]
                .into_iter()
                .collect(),
        }
    }
}

/// `memoryBytes()`: the size of this instance's linear memory, which holds
/// every cloud it was given (and never shrinks).
#[wasm_bindgen(js_name = memoryBytes)]
pub fn memory_bytes() -> f64 {
    (core::arch::wasm32::memory_size::<0>() * 65536) as f64
}

/// `declaredPoints(bytes)`: the point count a PLY, LAS/LAZ or PCD header
/// declares, from the header alone (`bytes` may be the file's first bytes).
#[wasm_bindgen(js_name = declaredPoints)]
pub fn declared_points(bytes: JsValue) -> JsResult<f64> {
    Ok(CloudFile::declared_points(&bytes_arg(&bytes)?).map_err(js_error)? as f64)
}

/// `parseCloud(bytes)`: a PLY, LAS/LAZ or PCD file (recognised from its first
/// bytes) from a Uint8Array or an ArrayBuffer.
#[wasm_bindgen(js_name = parseCloud)]
pub fn parse_cloud(bytes: JsValue) -> JsResult<JsCloudFile> {
    Ok(JsCloudFile {
        inner: CloudFile::parse_owned(bytes_arg(&bytes)?).map_err(js_error)?,
    })
}

/// `parsePly(bytes)`: a PLY file (another format is an error).
#[wasm_bindgen(js_name = parsePly)]
pub fn parse_ply(bytes: JsValue) -> JsResult<JsCloudFile> {
    Ok(JsCloudFile {
        inner: CloudFile::Ply(PlyFile::parse(&bytes_arg(&bytes)?).map_err(js_error)?),
    })
}

/// `writeCloud(cloud, colors, format?, smoothed?)`: the file with new colors,
/// in its own container. Points flagged in `smoothed` (default: those whose
/// color changed) are rewritten in their own representation; all else keeps
/// its bytes.
#[wasm_bindgen(js_name = writeCloud)]
pub fn write_cloud(
    cloud: &JsCloudFile,
    colors: JsValue,
    format: Option<String>,
    smoothed: Option<Uint8Array>,
) -> JsResult<Uint8Array> {
    let colors = colors_arg(&colors, "colors")?;
    let original = &cloud.inner.cloud().colors;
    check_same_length(original.len(), colors.len()).map_err(js_error)?;
    let rewrite: Vec<bool> = match smoothed {
        Some(mask) if mask.length() as usize != colors.len() => {
            return fail(format!(
                "smoothed has {} flags for {} points",
                mask.length(),
                colors.len()
            ));
        }
        Some(mask) => mask.to_vec().into_iter().map(|f| f != 0).collect(),
        None => colors.iter().zip(original).map(|(a, b)| a != b).collect(),
    };
    let format = format
        .map(|f| f.parse::<Encoding>().map_err(js_error))
        .transpose()?;
    let mut file = cloud.inner.clone();
    file.set_colors(&colors, &rewrite).map_err(js_error)?;
    Ok(Uint8Array::from(
        &file.to_bytes(format).map_err(js_error)?[..],
    ))
}

/// `uqi(reference, other, positions?)`: `{ uqi, bands, mse, psnr, n }` over the
/// points with finite positions (all points when no positions are given).
#[wasm_bindgen]
pub fn uqi(reference: JsValue, other: JsValue, positions: JsValue) -> JsResult<Object> {
    let (reference, other, valid) = scored_colors(&reference, &other, &positions)?;
    let q = crate::quality_of_colors(&reference, &other, |i| valid[i]).map_err(js_error)?;
    let o = index_object(q.uqi, q.bands);
    set(&o, "mse", q.mse);
    set(&o, "psnr", q.psnr);
    set(&o, "n", q.n as f64);
    Ok(o)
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
    let grid = crate::GridSize {
        width: width as usize,
        height: height as usize,
    };
    let q =
        crate::windowed_quality_of_colors(&reference, &other, &valid, grid).map_err(js_error)?;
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
    let valid = p.iter().map(crate::is_valid_position).collect();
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
        &crate::add_noise(&cloud, noise, seed).map_err(js_error)?,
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
    let cloud = crate::make_scene(&name, width as usize, height as usize, depth_noise, seed)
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
        crate::add_noise(&cloud, noise, seed).map_err(js_error)?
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

/// `entropyMap(positions, colors, radius)`: H(S(i, r)) per point, NaN for invalid points.
#[wasm_bindgen(js_name = entropyMap)]
pub fn entropy_map(positions: JsValue, colors: JsValue, radius: f64) -> JsResult<Float32Array> {
    let map = crate::entropy_map(
        &positions_arg(&positions)?,
        &colors_arg(&colors, "colors")?,
        radius,
    )
    .map_err(js_error)?;
    Ok(Float32Array::from(
        &map.iter().map(|&h| h as f32).collect::<Vec<_>>()[..],
    ))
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

/// `defaultOptions()`: SPEC's defaults, the same object every front end shows.
#[wasm_bindgen(js_name = defaultOptions)]
pub fn default_options() -> Object {
    let d = SmoothOptions::default();
    let o = Object::new();
    set(&o, "filter", d.filter.name());
    set(&o, "method", d.method.name());
    set(&o, "radius", d.radius);
    set(&o, "sigmaS", JsValue::NULL);
    set(&o, "sigmaC", d.sigma_c);
    set(&o, "range", d.range.name());
    set(&o, "threshold", d.threshold);
    set(&o, "seed", d.seed as f64);
    set(&o, "maxPairs", d.max_pairs as f64);
    o
}

/// `plyFromCloud(positions, colors, width?, height?)`: a new binary PLY file
/// (float x y z, uchar red green blue; obj_info size when organized), as a
/// CloudFile ready for writeCloud.
#[wasm_bindgen(js_name = plyFromCloud)]
pub fn ply_from_cloud(
    positions: JsValue,
    colors: JsValue,
    width: Option<u32>,
    height: Option<u32>,
) -> JsResult<JsCloudFile> {
    let mut cloud = PointCloud::new(positions_arg(&positions)?, colors_arg(&colors, "colors")?)
        .map_err(js_error)?;
    if let (Some(w), Some(h)) = (width, height) {
        cloud = cloud.with_grid(w as usize, h as usize).map_err(js_error)?;
    }
    Ok(JsCloudFile {
        inner: CloudFile::Ply(PlyFile::from_cloud(&cloud, "colorsmooth")),
    })
}
