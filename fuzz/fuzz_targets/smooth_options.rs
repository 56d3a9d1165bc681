//! Any bytes as the options object a JS caller passes to `smooth`, read by
//! the same core code the wasm binding uses; accepted options smooth a small
//! frame.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    colorsmooth_wasm::fuzzing::smooth_options(data);
});
