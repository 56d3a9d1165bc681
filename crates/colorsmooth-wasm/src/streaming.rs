//! Files larger than memory (SPEC §10) from JavaScript: the core's run
//! within a memory budget over JS file handles — the input read by offset
//! (a `Blob` through `FileReaderSync` in a worker, an `fs` descriptor in
//! Node), the output and the scratch space's files read and written by
//! offset (the origin-private file system's sync access handles, `fs`).
//! The same core code as `colorsmooth smooth --memory`, so the same bytes.
//! `smoothWithinBudget` runs it whole in this instance; `BudgetRun` takes
//! it a step at a time so that its tiles can be smoothed by
//! `smoothBucket` in other instances (the browser's workers), several at
//! once.
//!
//! A handle is `{ size(), read(offset, length) → Uint8Array }` (or
//! `readInto(offset, target) → bytes read`, filling `target`), and for the
//! output and scratch files also `write(offset, bytes)`, `truncate(length)`
//! and optionally `flush()` and `close()` (called on scratch files when the
//! core is done with them; the caller closes its input and output). The
//! `bytes` written and the `target` read into are views of one buffer a
//! file reuses, valid during the call only (copy them to keep them): a
//! pass over gigabytes makes no garbage of a megabyte a call. A
//! scratch space is `{ create(name), open(name) → handle, size(name),
//! remove(name), locate?(name) }`. The
//! core's readers hand their source between threads (`Send + Sync`); a
//! wasm instance has one thread, so each handle is kept in this thread's
//! registry and the core holds its index.

use std::cell::RefCell;
use std::io::{Read, Seek, SeekFrom, Write};

use colorsmooth::{BudgetReport, MemoryBudget, Pass, Sample, Scratch, ScratchFile};
use js_sys::{Array, Float32Array, Float64Array, Function, Object, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;

use crate::convert::{JsResult, fail, js_error, set, smooth_options, type_name};
use crate::metrics::quality_object;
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

/// Writes gathered before one call to the JS handle: each call crosses
/// into JS, and a private file system write has a cost of its own (about
/// a millisecond in an incognito profile, whatever its size). The output
/// gathers a megabyte; a scratch file, of which a bucketing pass holds up
/// to 200 open, the core's own buffer's 64 KiB.
const OUTPUT_GATHER: usize = 1 << 20;
const SCRATCH_GATHER: usize = 64 << 10;

/// A file the core reads and writes, standing for a JS handle.
#[derive(Debug)]
struct JsFile {
    id: usize,
    position: u64,
    /// Bytes written at `position` onwards, not yet handed to JS.
    pending: Vec<u8>,
    /// The JS buffer writes and reads go through, reused.
    exchange: Option<Uint8Array>,
    /// How many bytes are gathered before a write is handed over.
    gather: usize,
    /// Closed when dropped: a scratch file (the caller closes its input
    /// and output).
    owned: bool,
}

impl JsFile {
    fn new(handle: JsValue, owned: bool) -> Self {
        JsFile {
            id: register(handle),
            position: 0,
            pending: Vec::new(),
            exchange: None,
            gather: if owned { SCRATCH_GATHER } else { OUTPUT_GATHER },
            owned,
        }
    }

    fn size(&mut self) -> std::io::Result<u64> {
        self.hand_over()?;
        number(call(&handle(self.id), "size", &[])?, "size()")
    }

    /// The first `length` bytes of the JS buffer this file's calls reuse
    /// (grown when too small).
    fn exchange(&mut self, length: usize) -> Uint8Array {
        let buffer = match self.exchange.take() {
            Some(b) if b.length() as usize >= length => b,
            _ => Uint8Array::new_with_length(length.max(self.gather) as u32),
        };
        let view = buffer.subarray(0, length as u32);
        self.exchange = Some(buffer);
        view
    }

    /// Hands the gathered writes to JS.
    fn hand_over(&mut self) -> std::io::Result<()> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let at = self.position as f64;
        let view = self.exchange(self.pending.len());
        view.copy_from(&self.pending);
        call(&handle(self.id), "write", &[at.into(), view.into()])?;
        self.position += self.pending.len() as u64;
        self.pending.clear();
        Ok(())
    }
}

impl Drop for JsFile {
    fn drop(&mut self) {
        let _ = self.hand_over();
        // The private file system removes only closed files.
        if self.owned {
            let _ = call_if_any(&handle(self.id), "close", &[]);
        }
        release(self.id);
    }
}

impl Read for JsFile {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.hand_over()?;
        let at = self.position as f64;
        let target = self.exchange(buf.len());
        if let Some(filled) = call_if_any(
            &handle(self.id),
            "readInto",
            &[at.into(), target.clone().into()],
        ) {
            let n = (number(filled?, "readInto()")? as usize).min(buf.len());
            target.subarray(0, n as u32).copy_to(&mut buf[..n]);
            self.position += n as u64;
            return Ok(n);
        }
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
        self.pending.extend_from_slice(buf);
        if self.pending.len() >= self.gather {
            self.hand_over()?;
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.hand_over()?;
        call_if_any(&handle(self.id), "flush", &[]).map_or(Ok(()), |r| r.map(|_| ()))
    }
}

impl Seek for JsFile {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        self.hand_over()?;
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
        self.hand_over()?;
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
    fn open_source(&self, name: &str) -> colorsmooth::Result<Box<dyn colorsmooth::io::Source>> {
        let handle = call(&self.space, "open", &[name.into()]).map_err(|e| self.error(name, e))?;
        Ok(Box::new(JsFile::new(handle, true)))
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

/// The budget object `{ memory, tileSize?, workers?, sample? }`
/// (`workers`: the tile workers that smooth tiles elsewhere, at once,
/// default 1, read where the caller smooths them elsewhere; `sample`: the
/// points kept for a viewer, default none).
fn budget_arg(value: &JsValue, read_workers: bool) -> JsResult<MemoryBudget> {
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
    let mut budget = MemoryBudget::new(bytes, tile_size);
    // An instance decodes with one thread: a LAZ is decoded once, its
    // records kept for the later passes.
    budget.decode_once = true;
    let sample = get("sample");
    budget.sample = match sample.as_f64() {
        _ if sample.is_undefined() => 0,
        Some(k) if (0.0..=1e8).contains(&k) && k.fract() == 0.0 => k as usize,
        _ => {
            return fail(format!(
                "budget.sample must be a whole number of points from 0 to 100,000,000, got {}",
                type_name(&sample)
            ));
        }
    };
    let workers = get("workers");
    if read_workers {
        budget.tile_workers = match workers.as_f64() {
            _ if workers.is_undefined() => 1,
            Some(w) if w >= 1.0 && w.fract() == 0.0 && w <= 1024.0 => w as usize,
            _ => {
                return fail(format!(
                    "budget.workers must be a whole number of workers from 1 to 1024, got {}",
                    type_name(&workers)
                ));
            }
        };
    }
    Ok(budget)
}

fn pass_name(pass: Pass) -> &'static str {
    match pass {
        Pass::Scanning => "scanning",
        Pass::Bucketing => "bucketing",
        Pass::Smoothing => "smoothing",
        Pass::Writing => "writing",
        Pass::ReadingReference => "reference",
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
    set(&o, "plannedTempBytes", report.planned_temp_bytes as f64);
    let optional = |v: Option<f64>| v.map_or(JsValue::NULL, JsValue::from);
    set(
        &o,
        "estimatedNeighbours",
        optional(report.estimated_neighbours),
    );
    set(&o, "proposedRadius", optional(report.proposed_radius));
    set(
        &o,
        "quality",
        (report.quality.as_ref()).map_or(JsValue::NULL, |q| quality_object(q).into()),
    );
    set(
        &o,
        "againstReference",
        (report.against_reference.as_ref()).map_or(JsValue::NULL, |r| {
            let scores = Object::new();
            set(&scores, "input", quality_object(&r.input));
            set(&scores, "output", quality_object(&r.output));
            scores.into()
        }),
    );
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
    set(
        &o,
        "sample",
        (report.sample.as_ref()).map_or(JsValue::NULL, |s| sample_object(s).into()),
    );
    o
}

/// A viewer's sample as `{ points, indices, positions, before, after }`:
/// of how many points, their indices in the file (`Float64Array`), their
/// positions (`Float32Array` x y z …) and colors (`Uint8Array` r g b …;
/// `after` null until the output is written).
fn sample_object(sample: &Sample) -> Object {
    let o = Object::new();
    set(&o, "points", sample.points as f64);
    let indices: Vec<f64> = sample.indices.iter().map(|&i| i as f64).collect();
    set(&o, "indices", Float64Array::from(&indices[..]));
    set(
        &o,
        "positions",
        Float32Array::from(sample.positions.as_flattened()),
    );
    set(&o, "before", Uint8Array::from(sample.before.as_flattened()));
    let after: JsValue = if sample.after.is_empty() && !sample.before.is_empty() {
        JsValue::NULL
    } else {
        Uint8Array::from(sample.after.as_flattened()).into()
    };
    set(&o, "after", after);
    o
}

/// Smooths the cloud file read through `input` (LAS, LAZ, COPC, binary
/// PLY or binary PCD) into `output` within `budget` (`{ memory: bytes,
/// tileSize? }`), its buckets and results in `scratch`: the bytes
/// `colorsmooth smooth IN OUT --memory` writes. `progress(pass, done,
/// total)` is told each pass's points ("scanning", "bucketing",
/// "smoothing", "writing", "reference"). The input and the output are
/// scored against the file read through `reference`, if given (the same
/// points). Gives the run's report.
#[wasm_bindgen(js_name = smoothWithinBudget)]
pub fn smooth_within_budget(
    input: JsValue,
    output: JsValue,
    scratch: JsValue,
    options: JsValue,
    budget: JsValue,
    progress: Option<Function>,
    reference: JsValue,
) -> JsResult<Object> {
    let options = smooth_options(&options)?;
    let budget = budget_arg(&budget, false)?;
    let reference = (!reference.is_undefined() && !reference.is_null())
        .then(|| input_arg(reference, "reference"))
        .transpose()?;
    let mut sink = JsFile::new(output, false);
    let report = colorsmooth::smooth_within_budget(
        input_arg(input, "input")?,
        &mut sink,
        &options,
        &budget,
        &JsScratch { space: scratch },
        reference,
        &told(&progress),
    )
    .map_err(js_error)?;
    flushed(sink)?;
    Ok(report_object(&report))
}

/// A LAZ or COPC read through `input` split into at most `parts` ranges
/// of whole chunks, `[firstPoint, points]` each, for as many workers to
/// decode with `decodeRange`; null if it is not compressed or its chunks
/// cannot be decoded apart (then the run decodes it itself).
#[wasm_bindgen(js_name = decodeRanges)]
pub fn decode_ranges(input: JsValue, parts: usize) -> JsResult<JsValue> {
    let ranges =
        colorsmooth::io::stream::PointStream::decode_ranges(input_arg(input, "input")?, parts)
            .map_err(js_error)?;
    Ok(ranges.map_or(JsValue::NULL, |ranges| {
        let pairs: Array = (ranges.iter())
            .map(|&(first, points)| {
                JsValue::from(Array::of2(&(first as f64).into(), &(points as f64).into()))
            })
            .collect();
        pairs.into()
    }))
}

/// Decodes `points` records from point `firstPoint` (a range of
/// `decodeRanges`) of the LAZ read through `input` into `output`, plainly;
/// `progress(done)` is told the points done. The ranges' outputs, in
/// order, are the records a `BudgetRun` takes as decoded elsewhere.
#[wasm_bindgen(js_name = decodeRange)]
pub fn decode_range(
    input: JsValue,
    first_point: f64,
    points: f64,
    output: JsValue,
    progress: Option<Function>,
) -> JsResult<()> {
    let whole = |v: f64, what: &str| match v >= 0.0 && v.fract() == 0.0 {
        true => Ok(v as u64),
        false => fail(format!("{what} must be a whole number, got {v}")),
    };
    let (first, points) = (whole(first_point, "firstPoint")?, whole(points, "points")?);
    let stream =
        colorsmooth::io::las::LasStream::framed(input_arg(input, "input")?).map_err(js_error)?;
    let mut sink = JsFile::new(output, false);
    stream
        .decode_range(first, points, &mut sink, &mut |done| {
            if let Some(f) = &progress {
                let _ = f.call1(&JsValue::NULL, &(done as f64).into());
            }
        })
        .map_err(js_error)?;
    flushed(sink)
}

/// The output's last gathered writes handed to its handle, and flushed.
fn flushed(mut sink: JsFile) -> JsResult<()> {
    (sink.flush()).map_err(|e| JsError::new(&format!("the output: {e}")))
}

/// The stepwise run, unless it is finished.
fn unfinished(run: &mut Option<colorsmooth::BudgetRun>) -> JsResult<&mut colorsmooth::BudgetRun> {
    run.as_mut()
        .ok_or_else(|| JsError::new("the run is finished"))
}

/// An input handle as the core's input, named by its `name` if it has
/// one, else `unnamed`.
fn input_arg(input: JsValue, unnamed: &str) -> JsResult<colorsmooth::io::Input> {
    let name = Reflect::get(&input, &"name".into())
        .ok()
        .and_then(|n| n.as_string())
        .unwrap_or_else(|| unnamed.into());
    colorsmooth::io::Input::new(name, Box::new(JsFile::new(input, false))).map_err(js_error)
}

/// The core's progress as calls of `progress(pass, done, total)`.
fn told(progress: &Option<Function>) -> impl Fn(Pass, u64, u64) + Sync + '_ {
    move |pass: Pass, done: u64, total: u64| {
        if let Some(f) = progress {
            let _ = f.call3(
                &JsValue::NULL,
                &pass_name(pass).into(),
                &(done as f64).into(),
                &(total as f64).into(),
            );
        }
    }
}

/// A run within a memory budget a step at a time (the core's
/// `BudgetRun`): `new BudgetRun(input, scratch, options, { memory,
/// tileSize?, workers?, sample? }, progress?, decoded?)` scans the input
/// (a LAZ's records read from `decoded` if given: the `decodeRange`
/// outputs of its `decodeRanges`, in order) and plans tiles for `workers`
/// smoothed at once; for each group `g < groups`,
/// `bucketGroup(g)` gives its buckets (`{ name, members, own, key }`),
/// each smoothed by `smoothBucket` (anywhere, from the bucket's bytes)
/// and given back in order with `addTile(k, colors)`; `finish(output)`
/// writes the output: `smoothWithinBudget`'s bytes.
#[wasm_bindgen(js_name = BudgetRun)]
pub struct StepwiseRun {
    run: Option<colorsmooth::BudgetRun>,
    scratch: JsScratch,
    progress: Option<Function>,
    buckets: Vec<colorsmooth::Bucket>,
}

#[wasm_bindgen(js_class = BudgetRun)]
impl StepwiseRun {
    #[wasm_bindgen(constructor)]
    pub fn new(
        input: JsValue,
        scratch: JsValue,
        options: JsValue,
        budget: JsValue,
        progress: Option<Function>,
        decoded: JsValue,
    ) -> JsResult<StepwiseRun> {
        let options = smooth_options(&options)?;
        let budget = budget_arg(&budget, true)?;
        let scratch = JsScratch { space: scratch };
        let decoded = (!decoded.is_undefined() && !decoded.is_null())
            .then(|| input_arg(decoded, "the decoded records"))
            .transpose()?;
        let run = colorsmooth::BudgetRun::open(
            input_arg(input, "input")?,
            decoded,
            &options,
            &budget,
            &scratch,
            &told(&progress),
        )
        .map_err(js_error)?;
        Ok(StepwiseRun {
            run: Some(run),
            scratch,
            progress,
            buckets: Vec::new(),
        })
    }

    /// The report so far (the plan's figures once open).
    pub fn report(&mut self) -> JsResult<Object> {
        Ok(report_object(unfinished(&mut self.run)?.report()))
    }

    /// The viewer's sample before the run (`{ points, positions, before,
    /// after: null }`), or null if none was asked for.
    pub fn sample(&mut self) -> JsResult<JsValue> {
        let sample = unfinished(&mut self.run)?.sample();
        Ok(sample.map_or(JsValue::NULL, |s| sample_object(s).into()))
    }

    /// Scores the input and the output against the file read through
    /// `reference` (the same points): the report's `againstReference`.
    /// Before `finish`.
    #[wasm_bindgen(js_name = compareWith)]
    pub fn compare_with(&mut self, reference: JsValue) -> JsResult<()> {
        let reference = input_arg(reference, "reference")?;
        let (scratch, progress) = (&self.scratch, &self.progress);
        let run = unfinished(&mut self.run)?;
        (run.compare_with(reference, scratch, &told(progress))).map_err(js_error)
    }

    /// Bucketing passes (groups of tiles).
    #[wasm_bindgen(getter)]
    pub fn groups(&mut self) -> JsResult<usize> {
        Ok(unfinished(&mut self.run)?.report().groups)
    }

    /// Buckets group `group`: its buckets, `{ name, members, own, key }`.
    #[wasm_bindgen(js_name = bucketGroup)]
    pub fn bucket_group(&mut self, group: usize) -> JsResult<Array> {
        let (scratch, progress) = (&self.scratch, &self.progress);
        let run = unfinished(&mut self.run)?;
        self.buckets = (run.bucket_group(group, scratch, &told(progress))).map_err(js_error)?;
        Ok(buckets_array(&self.buckets, 1))
    }

    /// The jobs that bucket group `group` over `parts` workers, a range of
    /// records each (for `bucketPart`), or null where the input's records
    /// do not read by ranges (a LAS-family file: `bucketGroup` then).
    #[wasm_bindgen(js_name = bucketingJobs)]
    pub fn bucketing_jobs(&mut self, group: usize, parts: usize) -> JsResult<JsValue> {
        let run = unfinished(&mut self.run)?;
        match run.bucketing_jobs(group, parts) {
            None => Ok(JsValue::NULL),
            Some(jobs) => {
                serde_wasm_bindgen::to_value(&jobs).map_err(|e| JsError::new(&e.to_string()))
            }
        }
    }

    /// Takes in group `group` bucketed apart: the counts `bucketPart` gave
    /// for each of its jobs, in order, their part files in the scratch
    /// space. Its buckets, as `bucketGroup` gives them, each with `parts`:
    /// the files whose bytes, in order, are its bucket's.
    #[wasm_bindgen(js_name = addBucketed)]
    pub fn add_bucketed(&mut self, group: usize, counts: Vec<JsValue>) -> JsResult<Array> {
        let parts = (counts.into_iter())
            .map(serde_wasm_bindgen::from_value::<colorsmooth::GroupCounts>)
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| JsError::new(&format!("bucketing counts: {e}")))?;
        let scratch = &self.scratch;
        let run = unfinished(&mut self.run)?;
        self.buckets = (run.add_bucketed(group, &parts, scratch)).map_err(js_error)?;
        Ok(buckets_array(&self.buckets, parts.len()))
    }

    /// Takes in bucket `k` of the current group's colors (`smoothBucket`'s
    /// bytes); its bucket must be removed from the scratch space already.
    #[wasm_bindgen(js_name = addTile)]
    pub fn add_tile(&mut self, k: usize, colors: &[u8]) -> JsResult<()> {
        let tile = colorsmooth::TileColors::from_bytes(colors).map_err(js_error)?;
        let (scratch, progress) = (&self.scratch, &self.progress);
        let Some(bucket) = self.buckets.get(k) else {
            return fail(format!(
                "bucket {k} is not one of the group's {}",
                self.buckets.len()
            ));
        };
        let run = unfinished(&mut self.run)?;
        (run.add_tile(bucket, &tile, scratch, &told(progress))).map_err(js_error)
    }

    /// Writes the output through the handle `output`: the run's report.
    pub fn finish(&mut self, output: JsValue) -> JsResult<Object> {
        let Some(run) = self.run.take() else {
            return fail("the run is finished".into());
        };
        let mut sink = JsFile::new(output, false);
        let report =
            (run.finish(&mut sink, &self.scratch, &told(&self.progress))).map_err(js_error)?;
        flushed(sink)?;
        Ok(report_object(&report))
    }
}

/// A group's buckets as `{ name, members, own, key, parts }` (`parts`: the
/// files that hold each one's bytes, in order, when `parts` workers
/// bucketed it).
fn buckets_array(buckets: &[colorsmooth::Bucket], parts: usize) -> Array {
    (buckets.iter())
        .map(|b| {
            let o = Object::new();
            set(&o, "name", b.name.as_str());
            set(&o, "members", b.members as f64);
            set(&o, "own", b.own as f64);
            let key: Array = b.key.iter().map(|&k| JsValue::from(k as f64)).collect();
            set(&o, "key", key);
            let files: Array = (colorsmooth::part_names(&b.name, parts).into_iter())
                .map(JsValue::from)
                .collect();
            set(&o, "parts", files);
            JsValue::from(o)
        })
        .collect()
}

/// Buckets the records of `job` (one of `BudgetRun.bucketingJobs`) of the
/// input read through `input` into part files of `scratch` (their names
/// in the job's buckets' `parts`); `progress(pass, done, total)` is told
/// the records done. Its counts, for `BudgetRun.addBucketed`.
#[wasm_bindgen(js_name = bucketPart)]
pub fn bucket_part(
    input: JsValue,
    job: JsValue,
    scratch: JsValue,
    progress: Option<Function>,
) -> JsResult<JsValue> {
    let job: colorsmooth::BucketingJob = serde_wasm_bindgen::from_value(job)
        .map_err(|e| JsError::new(&format!("a bucketing job: {e}")))?;
    let scratch = JsScratch { space: scratch };
    let counts =
        colorsmooth::bucket_part(input_arg(input, "input")?, &job, &scratch, &told(&progress))
            .map_err(js_error)?;
    serde_wasm_bindgen::to_value(&counts).map_err(|e| JsError::new(&e.to_string()))
}

/// Smooths the tile whose bucket is `name` in `scratch` (a `BudgetRun`'s
/// bucket, its bytes anywhere) for a run over `points` points with
/// `options`: its colors as bytes, for `BudgetRun.addTile`.
#[wasm_bindgen(js_name = smoothBucket)]
pub fn smooth_bucket(
    scratch: JsValue,
    name: &str,
    options: JsValue,
    points: f64,
) -> JsResult<Uint8Array> {
    let options = smooth_options(&options)?;
    if !(points >= 0.0 && points.fract() == 0.0) {
        return fail(format!("points must be a whole number, got {points}"));
    }
    let order = colorsmooth::BatchOrder::for_points(points as u64, &options).map_err(js_error)?;
    let scratch = JsScratch { space: scratch };
    let tile =
        colorsmooth::smooth_bucket(&scratch, name, &options, order.as_ref()).map_err(js_error)?;
    Ok(Uint8Array::from(&tile.to_bytes()[..]))
}
