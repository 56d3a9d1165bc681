//! Cloud files: PLY, LAS/LAZ and PCD parsed from bytes and written back
//! with new colors, everything else kept.

use colorsmooth::ply::PlyFile;
use colorsmooth::{CloudFile, Encoding, PointCloud};
use js_sys::{Array, Float32Array, Object, Uint8Array};
use wasm_bindgen::prelude::*;

use crate::convert::{
    JsResult, bytes_arg, colors_arg, fail, flat_colors, js_error, positions_arg, set,
};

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
    /// True for a COPC file (a LAZ whose octree and hierarchy are kept).
    #[wasm_bindgen(getter)]
    pub fn copc(&self) -> bool {
        matches!(&self.inner, CloudFile::Las(las) if las.is_copc())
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
    let rewrite = match smoothed {
        Some(mask) if mask.length() as usize != colors.len() => {
            return fail(format!(
                "smoothed has {} flags for {} points",
                mask.length(),
                colors.len()
            ));
        }
        Some(mask) => mask.to_vec().into_iter().map(|f| f != 0).collect(),
        None => cloud
            .inner
            .cloud()
            .changed_points(&colors)
            .map_err(js_error)?,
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
