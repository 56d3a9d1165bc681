//! Files larger than memory (SPEC §10) from JavaScript: the core's run
//! within a memory budget over JS file handles — the input read by offset
//! (a `Blob` through `FileReaderSync` in a worker, an `fs` descriptor in
//! Node), the output and the scratch space's files read and written by
//! offset (the origin-private file system's sync access handles, `fs`).
//! The same core code as `colorsmooth smooth --memory`, so the same bytes.
//!
//! A handle is `{ size(), read(offset, length) → Uint8Array }`, and for the
//! output and scratch files also `write(offset, bytes)`, `truncate(length)`
//! and optionally `flush()` and `close()` (called on scratch files when the
//! core is done with them; the caller closes its input and output). A
//! scratch space is `{ create(name), open(name) → handle, size(name),
//! remove(name), locate?(name) }`. The
//! core's readers hand their source between threads (`Send + Sync`); a
//! wasm instance has one thread, so each handle is kept in this thread's
//! registry and the core holds its index.

use std::cell::RefCell;
use std::io::{Read, Seek, SeekFrom, Write};

use colorsmooth::{BudgetReport, MemoryBudget, Pass, Scratch, ScratchFile};
use js_sys::{Array, Function, Object, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;

use crate::convert::{JsResult, fail, js_error, set, smooth_options, type_name};
use crate::smoothing::stats_object;

thread_local! {
    /// The JS handles the core's files stand for, by index.
    static HANDLES: RefCell<Vec<Option<JsValue>>> = const { RefCell::new(Vec::new()) };
}

/// Keeps `handle` in the registry: its index.
fn register(handle: JsValue) -> usize {
    HANDLES.with(|slots| {
        let mut slots = slots.borrow_mut();
        match slots.iter().position(Option::is_none) {
            Some(free) => {
                slots[free] = Some(handle);
                free
            }
            None => {
                slots.push(Some(handle));
                slots.len() - 1
            }
        }
    })
}

fn handle(id: usize) -> JsValue {
    HANDLES
        .with(|slots| slots.borrow().get(id).cloned().flatten())
        .unwrap_or(JsValue::UNDEFINED)
}

fn release(id: usize) {
    HANDLES.with(|slots| {
        if let Some(slot) = slots.borrow_mut().get_mut(id) {
            *slot = None;
        }
    });
}

/// What a thrown JS value says.
fn message(thrown: &JsValue) -> String {
    Reflect::get(thrown, &"message".into())
        .ok()
        .and_then(|m| m.as_string())
        .or_else(|| thrown.as_string())
        .unwrap_or_else(|| type_name(thrown))
}

/// Calls `object.method(...args)`; `None` when it has no such method.
fn call_if_any(
    object: &JsValue,
    method: &str,
    args: &[JsValue],
) -> Option<std::io::Result<JsValue>> {
    let function = Reflect::get(object, &method.into())
        .ok()?
        .dyn_into::<Function>()
        .ok()?;
    let args: Array = args.iter().collect();
    Some(
        function
            .apply(object, &args)
            .map_err(|e| std::io::Error::other(message(&e))),
    )
}

/// Calls `object.method(...args)`, which must exist.
fn call(object: &JsValue, method: &str, args: &[JsValue]) -> std::io::Result<JsValue> {
    call_if_any(object, method, args).unwrap_or_else(|| {
        Err(std::io::Error::other(format!(
            "the handle has no `{method}` method"
        )))
    })
}

fn number(value: JsValue, what: &str) -> std::io::Result<u64> {
    match value.as_f64() {
        Some(v) if v >= 0.0 && v.fract() == 0.0 => Ok(v as u64),
        _ => Err(std::io::Error::other(format!(
            "{what} must give a whole number of bytes, gave {}",
            type_name(&value)
        ))),
    }
}

/// A file the core reads and writes, standing for a JS handle.
#[derive(Debug)]
struct JsFile {
    id: usize,
    position: u64,
    /// Closed when dropped: a scratch file (the caller closes its input
    /// and output).
    owned: bool,
}

impl JsFile {
    fn new(handle: JsValue, owned: bool) -> Self {
        JsFile {
            id: register(handle),
            position: 0,
            owned,
        }
    }

    fn size(&self) -> std::io::Result<u64> {
        number(call(&handle(self.id), "size", &[])?, "size()")
    }
}

impl Drop for JsFile {
    fn drop(&mut self) {
        // The private file system removes only closed files.
        if self.owned {
            let _ = call_if_any(&handle(self.id), "close", &[]);
        }
        release(self.id);
    }
}

impl Read for JsFile {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let at = self.position as f64;
        let got = call(
            &handle(self.id),
            "read",
            &[at.into(), (buf.len() as f64).into()],
        )?;
        let bytes = got.dyn_into::<Uint8Array>().map_err(|v| {
            std::io::Error::other(format!(
                "read() must give a Uint8Array, gave {}",
                type_name(&v)
            ))
        })?;
        let n = (bytes.length() as usize).min(buf.len());
        bytes.subarray(0, n as u32).copy_to(&mut buf[..n]);
        self.position += n as u64;
        Ok(n)
    }
}

impl Write for JsFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let at = self.position as f64;
        call(
            &handle(self.id),
            "write",
            &[at.into(), Uint8Array::from(buf).into()],
        )?;
        self.position += buf.len() as u64;
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        call_if_any(&handle(self.id), "flush", &[]).map_or(Ok(()), |r| r.map(|_| ()))
    }
}

impl Seek for JsFile {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        let (base, delta) = match to {
            SeekFrom::Start(at) => (at, 0),
            SeekFrom::End(delta) => (self.size()?, delta),
            SeekFrom::Current(delta) => (self.position, delta),
        };
        self.position = base
            .checked_add_signed(delta)
            .ok_or_else(|| std::io::Error::other("a seek before the file's start"))?;
        Ok(self.position)
    }
}

impl ScratchFile for JsFile {
    fn set_len(&mut self, len: u64) -> std::io::Result<()> {
        call(&handle(self.id), "truncate", &[(len as f64).into()]).map(|_| ())
    }
}

/// A JS scratch space: files by name.
struct JsScratch {
    space: JsValue,
}

impl JsScratch {
    fn file(&self, method: &str, name: &str) -> colorsmooth::Result<Box<dyn ScratchFile + '_>> {
        let handle = call(&self.space, method, &[name.into()]).map_err(|e| self.error(name, e))?;
        Ok(Box::new(JsFile::new(handle, true)))
    }
}

impl Scratch for JsScratch {
    fn create(&self, name: &str) -> colorsmooth::Result<Box<dyn ScratchFile + '_>> {
        self.file("create", name)
    }
    fn open(&self, name: &str) -> colorsmooth::Result<Box<dyn ScratchFile + '_>> {
        self.file("open", name)
    }
    fn len(&self, name: &str) -> colorsmooth::Result<u64> {
        call(&self.space, "size", &[name.into()])
            .and_then(|v| number(v, "size(name)"))
            .map_err(|e| self.error(name, e))
    }
    fn remove(&self, name: &str) -> colorsmooth::Result<()> {
        call(&self.space, "remove", &[name.into()])
            .map(|_| ())
            .map_err(|e| self.error(name, e))
    }
    fn locate(&self, name: &str) -> String {
        call_if_any(&self.space, "locate", &[name.into()])
            .and_then(|r| r.ok()?.as_string())
            .unwrap_or_else(|| format!("scratch:{name}"))
    }
}

/// The budget object `{ memory, tileSize? }`.
fn budget_arg(value: &JsValue) -> JsResult<MemoryBudget> {
    let get = |key: &str| Reflect::get(value, &key.into()).unwrap_or(JsValue::UNDEFINED);
    let bytes = match get("memory").as_f64() {
        Some(v) if v.is_finite() && v >= 1.0 => v as u64,
        _ => {
            return fail(format!(
                "budget.memory must be the memory budget in bytes (a number ≥ 1), got {}",
                type_name(&get("memory"))
            ));
        }
    };
    let tile = get("tileSize");
    let tile_size = match (tile.is_undefined() || tile.is_null(), tile.as_f64()) {
        (true, _) => None,
        (false, Some(side)) => Some(side),
        (false, None) => {
            return fail(format!(
                "budget.tileSize must be a number, got {}",
                type_name(&tile)
            ));
        }
    };
    Ok(MemoryBudget { bytes, tile_size })
}

fn pass_name(pass: Pass) -> &'static str {
    match pass {
        Pass::Scanning => "scanning",
        Pass::Bucketing => "bucketing",
        Pass::Smoothing => "smoothing",
        Pass::Writing => "writing",
    }
}

fn report_object(report: &BudgetReport) -> Object {
    let o = Object::new();
    set(&o, "stats", stats_object(&report.stats));
    set(&o, "tiles", report.tiles as f64);
    set(&o, "groups", report.groups as f64);
    set(&o, "tileSize", report.tile_size);
    set(&o, "largestTile", report.largest_tile as f64);
    set(&o, "plannedBytes", report.planned_bytes as f64);
    set(&o, "tempBytes", report.temp_bytes as f64);
    set(
        &o,
        "meanRadius",
        report.mean_radius.map_or(JsValue::NULL, JsValue::from),
    );
    set(
        &o,
        "meanEntropy",
        report.mean_entropy.map_or(JsValue::NULL, JsValue::from),
    );
    set(&o, "format", report.encoding.name());
    o
}

/// Smooths the cloud file read through `input` (LAS, LAZ, COPC, binary
/// PLY or binary PCD) into `output` within `budget` (`{ memory: bytes,
/// tileSize? }`), its buckets and results in `scratch`: the bytes
/// `colorsmooth smooth IN OUT --memory` writes. `progress(pass, done,
/// total)` is told each pass's points ("scanning", "bucketing",
/// "smoothing", "writing"). Gives the run's report.
#[wasm_bindgen(js_name = smoothWithinBudget)]
pub fn smooth_within_budget(
    input: JsValue,
    output: JsValue,
    scratch: JsValue,
    options: JsValue,
    budget: JsValue,
    progress: Option<Function>,
) -> JsResult<Object> {
    let options = smooth_options(&options)?;
    let budget = budget_arg(&budget)?;
    let name = Reflect::get(&input, &"name".into())
        .ok()
        .and_then(|n| n.as_string())
        .unwrap_or_else(|| "input".into());
    let source =
        colorsmooth::io::Input::new(name, Box::new(JsFile::new(input, false))).map_err(js_error)?;
    let mut sink = JsFile::new(output, false);
    let told = |pass: Pass, done: u64, total: u64| {
        if let Some(f) = &progress {
            let _ = f.call3(
                &JsValue::NULL,
                &pass_name(pass).into(),
                &(done as f64).into(),
                &(total as f64).into(),
            );
        }
    };
    let report = colorsmooth::smooth_within_budget(
        source,
        &mut sink,
        &options,
        &budget,
        &JsScratch { space: scratch },
        &told,
    )
    .map_err(js_error)?;
    Ok(report_object(&report))
}
