//! Conversions every binding shares: JS values in (typed arrays, option
//! objects), JS errors out with the core's messages.

use colorsmooth::{Error, SmoothOptions};
use js_sys::{ArrayBuffer, Float32Array, Object, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;

use crate::option_object::{OptionObject, OptionValue, smooth_keys};

pub(crate) type JsResult<T> = Result<T, JsError>;

/// The error as JS sees it: its message naming options by their JS names.
pub(crate) fn js_error(e: Error) -> JsError {
    JsError::new(&e.naming_options(|o| o.js_name()))
}

pub(crate) fn fail<T>(message: String) -> JsResult<T> {
    Err(JsError::new(&message))
}

pub(crate) fn type_name(v: &JsValue) -> String {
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

pub(crate) fn positions_arg(value: &JsValue) -> JsResult<Vec<[f32; 3]>> {
    let Some(array) = value.dyn_ref::<Float32Array>() else {
        return fail(format!(
            "positions must be a Float32Array (x, y, z per point), got {}",
            type_name(value)
        ));
    };
    whole_triples("positions", array.length(), "x, y, z", |flat| {
        array.copy_to(flat)
    })
}

/// `len` values of the argument `name` checked to be whole triples (`each`:
/// "x, y, z" or "r, g, b"), then copied by `copy`.
pub(crate) fn whole_triples<T: Copy + Default>(
    name: &str,
    len: u32,
    each: &str,
    copy: impl FnOnce(&mut [T]),
) -> JsResult<Vec<[T; 3]>> {
    let len = len as usize;
    if !len.is_multiple_of(3) {
        return fail(format!(
            "{name} has {len} values, not a multiple of 3 ({each} per point)"
        ));
    }
    triples(len, copy)
}

/// `len` values copied by `copy` straight into triples: a big cloud has no
/// second copy.
pub(crate) fn triples<T: Copy + Default>(
    len: usize,
    copy: impl FnOnce(&mut [T]),
) -> JsResult<Vec<[T; 3]>> {
    let mut out = Vec::new();
    colorsmooth::io::reserve(&mut out, len / 3).map_err(js_error)?;
    out.resize(len / 3, [T::default(); 3]);
    copy(out.as_flattened_mut());
    Ok(out)
}

pub(crate) fn colors_arg(value: &JsValue, name: &str) -> JsResult<Vec<[u8; 3]>> {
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
    whole_triples(name, array.length(), "r, g, b", |flat| array.copy_to(flat))
}

pub(crate) fn bytes_arg(value: &JsValue) -> JsResult<Vec<u8>> {
    if let Some(a) = value.dyn_ref::<Uint8Array>() {
        Ok(a.to_vec())
    } else if let Some(b) = value.dyn_ref::<ArrayBuffer>() {
        Ok(Uint8Array::new(b).to_vec())
    } else {
        fail(format!(
            "cloud file bytes must be a Uint8Array or an ArrayBuffer, got {}",
            type_name(value)
        ))
    }
}

/// A JS value as the core's [`OptionValue`]; `None` for undefined and null.
pub(crate) fn option_value(value: JsValue) -> Option<OptionValue> {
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
pub(crate) fn option_object(
    value: &JsValue,
    what: &'static str,
    allowed: &[impl AsRef<str>],
) -> JsResult<OptionObject> {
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

pub(crate) fn smooth_options(value: &JsValue) -> JsResult<SmoothOptions> {
    option_object(value, "option", &smooth_keys())?
        .smooth_options()
        .map_err(js_error)
}

pub(crate) fn set(object: &Object, key: &str, value: impl Into<JsValue>) {
    // Reflect::set on a fresh plain object cannot fail.
    let _ = Reflect::set(object, &key.into(), &value.into());
}

pub(crate) fn flat_colors(colors: &[[u8; 3]]) -> Uint8Array {
    Uint8Array::from(colors.as_flattened())
}
