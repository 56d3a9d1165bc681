//! The JavaScript binding of colorsmooth: typed arrays and option objects
//! in, typed arrays and plain objects out, every core error as a JS `Error`
//! with the core's message. Conversions only: every rule (defaults, the
//! three.js attribute layout, which points a writer rewrites) is the core's.
//!
//! By topic: `files` (parse and write cloud files), `smoothing` (the
//! filters, the workers' slabs, the defaults), `metrics` (UQI),
//! `three_colors` (client colors: typed arrays and three.js attributes),
//! `streaming` (files larger than memory, over JS file handles),
//! `regions` (parts of a cloud for viewers that stream: given points),
//! `scenes` (synthetic frames and noise). [`option_object`] reads an
//! options object's entries natively too, so the fuzzer and the tests reach
//! the same checks JavaScript gets.

pub mod fuzzing;
pub mod option_object;

#[cfg(target_arch = "wasm32")]
mod convert;
#[cfg(target_arch = "wasm32")]
pub mod files;
#[cfg(target_arch = "wasm32")]
pub mod metrics;
#[cfg(target_arch = "wasm32")]
pub mod regions;
#[cfg(target_arch = "wasm32")]
pub mod scenes;
#[cfg(target_arch = "wasm32")]
pub mod smoothing;
#[cfg(target_arch = "wasm32")]
pub mod streaming;
#[cfg(target_arch = "wasm32")]
pub mod three_colors;

/// The last resort: a panic (a bug) is reported on the console instead of
/// vanishing into "unreachable executed".
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen(start)]
fn start() {
    std::panic::set_hook(Box::new(|info| {
        web_sys::console::error_1(&format!("colorsmooth panicked: {info}").into())
    }));
}
