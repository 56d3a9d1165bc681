//! Parts of a cloud (SPEC §11) for viewers that stream: given points (a
//! node the viewer holds, with its neighbours as halo) and the helpers that
//! put a file's f64 coordinates and 16-bit colors into the run's frame
//! and levels, and the new levels back into the file's values; and a
//! COPC's regions, read by its nodes from pieces JS fetched.

use colorsmooth::io::{Input, Pieces};
use colorsmooth::{Region, RegionFile, WideLevels, WideLevelsScan};
use js_sys::{Array, Float32Array, Float64Array, Object, Uint8Array, Uint16Array};
use wasm_bindgen::prelude::*;

use crate::convert::{
    JsResult, colors_arg, fail, flat_colors, js_error, positions_arg, set, smooth_options,
    type_name, whole_triples,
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
    whole_triples(name, array.length(), "r, g, b", |flat| array.copy_to(flat))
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
    let coordinates = whole_triples("coordinates", coordinates.length(), "x, y, z", |flat| {
        coordinates.copy_to(flat)
    })?;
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

/// A COPC read by its nodes from pieces fetched beforehand (HTTP range
/// requests, `Blob` slices): the JS reader (`openCopc`, www/lib/copc-reader.js)
/// fetches what [`JsCopcFile::frame_pieces`] and
/// [`JsCopcFile::pieces_for`] name, and the core reads only those.
#[wasm_bindgen(js_name = CopcFile)]
pub struct JsCopcFile {
    file: RegionFile,
    pieces: Pieces,
}

fn byte_offset(v: f64, what: &str) -> JsResult<u64> {
    if v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v <= 9_007_199_254_740_992.0 {
        Ok(v as u64)
    } else {
        fail(format!("{what} must be a whole number of bytes, got {v}"))
    }
}

fn ranges_array(ranges: &[(u64, u64)]) -> Array {
    (ranges.iter())
        .map(|&(offset, length)| Array::of2(&(offset as f64).into(), &(length as f64).into()))
        .collect()
}

fn region_arg(region: &[f64]) -> JsResult<Region> {
    match region {
        [a, b, c, d, e, f] => Region::new([*a, *b, *c], [*d, *e, *f]).map_err(js_error),
        _ => fail(format!(
            "a region is 6 numbers (minx, miny, minz, maxx, maxy, maxz), got {}",
            region.len()
        )),
    }
}

fn corner(v: [f64; 3]) -> Float64Array {
    Float64Array::from(&v[..])
}

#[wasm_bindgen(js_class = CopcFile)]
impl JsCopcFile {
    /// `CopcFile.framePieces(first, size)`: the `[offset, length]` ranges
    /// a COPC of `size` bytes is framed from, given its first bytes (fetch
    /// any `first` does not hold, and ask again).
    #[wasm_bindgen(js_name = framePieces)]
    pub fn frame_pieces(first: &[u8], size: f64) -> JsResult<Array> {
        let size = byte_offset(size, "size")?;
        Ok(ranges_array(
            &RegionFile::frame_pieces(first, size).map_err(js_error)?,
        ))
    }

    /// `new CopcFile(name, size, pieces)`: the COPC named `name` (for
    /// messages) of `size` bytes, framed from `pieces`, an array of
    /// `[offset, Uint8Array]`.
    #[wasm_bindgen(constructor)]
    pub fn new(name: String, size: f64, pieces: Array) -> JsResult<JsCopcFile> {
        let held = Pieces::new(byte_offset(size, "size")?);
        for piece in pieces.iter() {
            let piece = Array::from(&piece);
            let offset = byte_offset(
                piece.get(0).as_f64().unwrap_or(f64::NAN),
                "a piece's offset",
            )?;
            let bytes = piece.get(1).dyn_into::<Uint8Array>().map_err(|v| {
                JsError::new(&format!(
                    "a piece's bytes must be a Uint8Array, got {}",
                    type_name(&v)
                ))
            })?;
            held.add(offset, bytes.to_vec()).map_err(js_error)?;
        }
        let input = Input::new(name, Box::new(held.clone())).map_err(js_error)?;
        Ok(JsCopcFile {
            file: RegionFile::open_by_nodes(input).map_err(js_error)?,
            pieces: held,
        })
    }

    /// The number of points.
    #[wasm_bindgen(getter)]
    pub fn points(&self) -> f64 {
        self.file.stream().points() as f64
    }

    /// The run's origin: ⌊the header's minimum⌋ (SPEC §11).
    #[wasm_bindgen(getter)]
    pub fn origin(&self) -> Float64Array {
        corner(self.file.origin())
    }

    /// The header's bounds, `{ min, max }` (Float64Array each).
    #[wasm_bindgen(getter)]
    pub fn bounds(&self) -> Object {
        let (b, o) = (self.file.bounds(), Object::new());
        set(&o, "min", corner(b.min));
        set(&o, "max", corner(b.max));
        o
    }

    /// The nodes that hold points, in hierarchy order: `{ key: 'd-x-y-z',
    /// points, offset, bytes, min, max }`.
    #[wasm_bindgen(getter)]
    pub fn nodes(&self) -> Array {
        let nodes = self.file.stream().copc_nodes().unwrap_or_default();
        (nodes.iter())
            .map(|n| {
                let o = Object::new();
                let [d, x, y, z] = n.key;
                set(&o, "key", format!("{d}-{x}-{y}-{z}"));
                set(&o, "points", n.points as f64);
                set(&o, "offset", n.offset as f64);
                set(&o, "bytes", n.bytes as f64);
                set(&o, "min", corner(n.min));
                set(&o, "max", corner(n.max));
                JsValue::from(o)
            })
            .collect()
    }

    /// `piecesFor(region, options?)`: the `[offset, length]` ranges a
    /// region (`[minx, miny, minz, maxx, maxy, maxz]`) reads: the chunks
    /// of the nodes that meet it grown by the halo.
    #[wasm_bindgen(js_name = piecesFor)]
    pub fn pieces_for(&self, region: &[f64], options: JsValue) -> JsResult<Array> {
        let (region, options) = (region_arg(region)?, smooth_options(&options)?);
        Ok(ranges_array(
            &self.file.pieces_for(&region, &options).unwrap_or_default(),
        ))
    }

    /// `addPiece(offset, bytes)`: bytes fetched from `offset`.
    #[wasm_bindgen(js_name = addPiece)]
    pub fn add_piece(&self, offset: f64, bytes: &[u8]) -> JsResult<()> {
        let offset = byte_offset(offset, "offset")?;
        self.pieces.add(offset, bytes.to_vec()).map_err(js_error)
    }

    /// `removePiece(offset)`: drops the piece fetched from `offset`.
    #[wasm_bindgen(js_name = removePiece)]
    pub fn remove_piece(&self, offset: f64) -> JsResult<()> {
        self.pieces.remove(byte_offset(offset, "offset")?);
        Ok(())
    }

    /// `nodePoints(index, convention?)`: the points of node `index` (of
    /// `nodes`), whose chunk must have been added, for a view: `positions`
    /// (Float32Array, relative to `origin`), `colors` (levels in the
    /// convention, decided from the node's values if none is given) and the
    /// `convention` used.
    #[wasm_bindgen(js_name = nodePoints)]
    pub fn node_points(&self, index: u32, convention: Option<String>) -> JsResult<Object> {
        let convention = convention.as_deref().map(convention_arg).transpose()?;
        let node = (self.file)
            .node_points(index as usize, convention)
            .map_err(js_error)?;
        let o = Object::new();
        set(
            &o,
            "positions",
            Float32Array::from(node.positions.as_flattened()),
        );
        set(&o, "colors", flat_colors(&node.levels));
        set(&o, "convention", node.convention.name());
        Ok(o)
    }

    /// `smoothRegion(region, options?, convention?, laz?)`: the region's
    /// points with the whole run's colors (SPEC §11), from the pieces of
    /// `piecesFor`: `coordinates` (Float64Array x y z as the file stores
    /// them), `values` (Uint16Array, the new colors as the file stores
    /// them), `levels` (Uint8Array), `before` (the levels before), `smoothed`, `indices` (each point's
    /// index in the file), `convention` (the one used: the given one, or
    /// decided from the points read), `haloPoints`, `nodesRead`, and with
    /// `laz` the region as a plain LAZ (`Uint8Array`).
    #[wasm_bindgen(js_name = smoothRegion)]
    pub fn smooth_region(
        &self,
        region: &[f64],
        options: JsValue,
        convention: Option<String>,
        laz: bool,
    ) -> JsResult<Object> {
        let (region, options) = (region_arg(region)?, smooth_options(&options)?);
        let convention = convention.as_deref().map(convention_arg).transpose()?;
        let points = self
            .file
            .smooth(&region, &options, convention)
            .map_err(js_error)?;
        let o = Object::new();
        set(
            &o,
            "coordinates",
            Float64Array::from(points.coordinates.as_flattened()),
        );
        set(
            &o,
            "values",
            Uint16Array::from(points.values.as_flattened()),
        );
        set(&o, "levels", flat_colors(&points.levels));
        set(&o, "before", flat_colors(&points.before));
        let smoothed: Vec<u8> = points.smoothed.iter().map(|&s| s as u8).collect();
        set(&o, "smoothed", Uint8Array::from(&smoothed[..]));
        let indices: Vec<f64> = points.indices.iter().map(|&i| i as f64).collect();
        set(&o, "indices", Float64Array::from(&indices[..]));
        set(&o, "convention", points.convention.name());
        set(&o, "haloPoints", points.halo_points as f64);
        set(
            &o,
            "nodesRead",
            points.read.copc_nodes.map_or(0.0, |n| n.0 as f64),
        );
        if laz {
            let mut out = std::io::Cursor::new(Vec::new());
            self.file.write(&points, &mut out).map_err(js_error)?;
            set(&o, "laz", Uint8Array::from(&out.get_ref()[..]));
        }
        Ok(o)
    }
}
