//! Smoothing: the whole cloud in one call, a prepared [`JsSmoother`] for
//! ranges of points (the workers' unit), the lattice's slabs for workers,
//! the entropy map, and the core's defaults and rules for every front end.

use std::ops::Range;

use colorsmooth::{
    ColorRange, Filter, OptionKind, SMOOTH_OPTIONS, Setting, SmoothOutput, SmoothStats, Smoother,
    StatsSum,
};
use js_sys::{Array, Float32Array, Object, Uint8Array};
use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::convert::{
    JsResult, colors_arg, fail, flat_colors, js_error, positions_arg, set, smooth_options,
};
use crate::three_colors::{JsColorInput, client_output};

/// A run's counts and times as JS sees them (numbers; `seeds` null unless batch).
#[derive(serde::Serialize, serde::Deserialize)]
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
pub(crate) fn output_object(out: &SmoothOutput, colors: JsValue) -> Object {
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
    set(&o, "stats", stats_object(&out.stats));
    o
}

pub(crate) fn stats_object(s: &SmoothStats) -> JsValue {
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
    (stats.serialize(&serde_wasm_bindgen::Serializer::new().serialize_missing_as_null(true)))
        .unwrap_or(JsValue::NULL)
}

fn stats_of(value: JsValue, what: &str) -> JsResult<SmoothStats> {
    let s: JsStats = serde_wasm_bindgen::from_value(value)
        .map_err(|e| JsError::new(&format!("{what} is not a run's stats: {e}")))?;
    let count = |v: f64| v.max(0.0) as usize;
    Ok(SmoothStats {
        points: count(s.points),
        valid: count(s.valid),
        smoothed: count(s.smoothed),
        seeds: s.seeds.map(count),
        neighbors_visited: s.neighbors_visited.max(0.0) as u64,
        estimated_pairs: s.estimated_pairs.max(0.0) as u64,
        index_ms: s.index_ms,
        filter_ms: s.filter_ms,
    })
}

/// `addStats(total, part, how)`: the core's one sum of a run's statistics
/// (`SmoothStats::add`): 'ranges' for consecutive ranges of one run,
/// 'workers' for ranges run at once (times the longest), 'tiles' for tiles
/// of one cloud.
#[wasm_bindgen(js_name = addStats)]
pub fn add_stats(total: JsValue, part: JsValue, how: &str) -> JsResult<JsValue> {
    let how = match how {
        "ranges" => StatsSum::Ranges,
        "workers" => StatsSum::Workers,
        "tiles" => StatsSum::Tiles,
        _ => {
            return fail(format!(
                "unknown stats sum {how:?}; expected ranges, workers or tiles"
            ));
        }
    };
    let mut total = stats_of(total, "total")?;
    total.add(&stats_of(part, "part")?, how);
    Ok(stats_object(&total))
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
        self.run_ranges(&[start, end])
    }

    /// `runRanges(ranges: Uint32Array)`: smooths the points of each
    /// `start, end` pair (end exclusive) in turn, their outputs one after
    /// another in one object, as `run` gives one range's.
    #[wasm_bindgen(js_name = runRanges)]
    pub fn run_ranges(&self, ranges: &[u32]) -> JsResult<Object> {
        if !ranges.len().is_multiple_of(2) {
            return fail(format!(
                "ranges has {} values, not start, end pairs",
                ranges.len()
            ));
        }
        let ranges: Vec<Range<usize>> = (ranges.chunks_exact(2))
            .map(|pair| pair[0] as usize..pair[1] as usize)
            .collect();
        if let Some(bad) = (ranges.iter()).find(|r| r.start > r.end || r.end > self.inner.len()) {
            return fail(format!(
                "range {}..{} is outside the cloud of {} points",
                bad.start,
                bad.end,
                self.inner.len()
            ));
        }
        let out = self.inner.run_ranges(&ranges, &|_| {});
        Ok(output_object(&out, flat_colors(&out.colors).into()))
    }
}

/// `latticeSlabs(positions, options, count)`: how a lattice run splits over
/// `count` workers so that each gives its points' colors bit for bit
/// (`crate::slab`): an array of `{ members: Uint32Array, owned: Uint32Array,
/// runs: Uint32Array }` (the points a worker needs, ascending; the start, end
/// pairs of its own among them; the members as j, i, len triples for
/// members[j + k] = i + k, which the caller copies whole), or null when
/// `options` cannot be split (another filter, or the batch method).
#[wasm_bindgen(js_name = latticeSlabs)]
pub fn lattice_slabs(positions: JsValue, options: JsValue, count: u32) -> JsResult<JsValue> {
    let options = smooth_options(&options)?;
    let Some(halo) = colorsmooth::lattice_halo(&options) else {
        return Ok(JsValue::NULL);
    };
    let positions = positions_arg(&positions)?;
    let slabs = colorsmooth::slabs_for_workers(&positions, count as usize, halo);
    let out = Array::new();
    for slab in &slabs {
        let o = Object::new();
        set(&o, "members", js_sys::Uint32Array::from(&slab.members[..]));
        let runs: Vec<u32> = (slab.member_runs().into_iter())
            .flat_map(|(j, i, len)| [j as u32, i, len as u32])
            .collect();
        set(&o, "runs", js_sys::Uint32Array::from(&runs[..]));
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

/// An option's value in JS: a string, a number, or null.
fn setting_value(setting: &Setting) -> JsValue {
    match setting {
        Setting::Name(name) => name.into(),
        Setting::Number(v) => (*v).into(),
        Setting::Integer(v) => (*v as f64).into(),
        Setting::Unset => JsValue::NULL,
    }
}

/// `defaultOptions()`: SPEC's defaults by JS name, the same object every
/// front end shows (the core's table).
#[wasm_bindgen(js_name = defaultOptions)]
pub fn default_options() -> Object {
    let o = Object::new();
    for option in SMOOTH_OPTIONS {
        set(
            &o,
            &option.js_name(),
            setting_value(&option.default_setting()),
        );
    }
    o
}

/// `optionTable()`: the core's table of smoothing options, one object each
/// — `{ name, key, flag, kind, choices, range, help, default }` — from
/// which a page builds its controls.
#[wasm_bindgen(js_name = optionTable)]
pub fn option_table() -> Array {
    (SMOOTH_OPTIONS.iter())
        .map(|option| {
            let o = Object::new();
            set(&o, "name", option.js_name());
            set(&o, "key", option.key);
            set(&o, "flag", format!("--{}", option.flag()));
            let (kind, choices) = match option.kind {
                OptionKind::Name(names) => (
                    "name",
                    names
                        .iter()
                        .map(|&n| JsValue::from(n))
                        .collect::<Array>()
                        .into(),
                ),
                OptionKind::Number => ("number", JsValue::NULL),
                OptionKind::OptionalNumber => ("optionalNumber", JsValue::NULL),
                OptionKind::Integer => ("integer", JsValue::NULL),
            };
            set(&o, "kind", kind);
            set(&o, "choices", choices);
            set(&o, "range", option.range);
            set(&o, "help", option.help);
            set(&o, "default", setting_value(&option.default_setting()));
            JsValue::from(o)
        })
        .collect()
}

/// `entropyMap(positions, colors, radius)`: H(S(i, r)) per point, NaN for invalid points.
#[wasm_bindgen(js_name = entropyMap)]
pub fn entropy_map(positions: JsValue, colors: JsValue, radius: f64) -> JsResult<Float32Array> {
    let map = colorsmooth::entropy_map(
        &positions_arg(&positions)?,
        &colors_arg(&colors, "colors")?,
        radius,
    )
    .map_err(js_error)?;
    Ok(Float32Array::from(
        &map.iter().map(|&h| h as f32).collect::<Vec<_>>()[..],
    ))
}

/// `defaultNoise()`: SPEC §6's noise defaults, `{ sigma, rho, a, b, c, seed }`.
#[wasm_bindgen(js_name = defaultNoise)]
pub fn default_noise() -> Object {
    let d = colorsmooth::NOISE_DEFAULTS;
    let o = Object::new();
    set(&o, "sigma", d.sigma);
    set(&o, "rho", d.rho);
    set(&o, "a", d.a);
    set(&o, "b", d.b);
    set(&o, "c", d.c);
    set(&o, "seed", d.seed as f64);
    o
}

/// `defaultSigmaS(filter, radius)`: σs when none is given (the radius; a
/// third of it for the lattice).
#[wasm_bindgen(js_name = defaultSigmaS)]
pub fn default_sigma_s(filter: String, radius: f64) -> JsResult<f64> {
    let filter: Filter = filter.parse().map_err(js_error)?;
    Ok(colorsmooth::default_sigma_s(filter, radius))
}

/// `radiusForNeighbours(positions, neighbours)`: the radius that would give
/// a point about that many neighbours, were the valid points spread evenly
/// over their x–y extent; null for fewer than two or a flat extent (the
/// hint for a radius that finds none).
#[wasm_bindgen(js_name = radiusForNeighbours)]
pub fn radius_for_neighbours(positions: JsValue, neighbours: f64) -> JsResult<Option<f64>> {
    let positions = crate::convert::positions_arg(&positions)?;
    Ok(colorsmooth::radius_for_neighbours(&positions, neighbours))
}

/// `rangesFor(filter)`: the ranges the filter takes, its default first.
#[wasm_bindgen(js_name = rangesFor)]
pub fn ranges_for(filter: String) -> JsResult<Array> {
    let filter: Filter = filter.parse().map_err(js_error)?;
    let default = ColorRange::default_for(filter);
    let others = (ColorRange::taken_by(filter).iter()).filter(|&&r| r != default);
    Ok(std::iter::once(&default)
        .chain(others)
        .map(|r| JsValue::from(r.name()))
        .collect())
}

/// `validPoints(positions)`: 1 for each point whose x, y and z are finite
/// (SPEC §1), else 0.
#[wasm_bindgen(js_name = validPoints)]
pub fn valid_points(positions: &Float32Array) -> Uint8Array {
    let flat = positions.to_vec();
    let valid: Vec<u8> = (flat.chunks_exact(3))
        .map(|p| u8::from(colorsmooth::is_valid_position(&[p[0], p[1], p[2]])))
        .collect();
    Uint8Array::from(&valid[..])
}

/// `viridis(steps)`: the colormap of every picture, sampled at `steps`
/// evenly spaced points of [0, 1], r g b per sample.
#[wasm_bindgen]
pub fn viridis(steps: u32) -> Uint8Array {
    let last = f64::from(steps.max(2) - 1);
    let table: Vec<u8> = (0..steps)
        .flat_map(|k| colorsmooth::viridis(f64::from(k) / last))
        .collect();
    Uint8Array::from(&table[..])
}
