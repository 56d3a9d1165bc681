//! Pictures of clouds as PNG (compressed by the `png` crate): an organized
//! cloud is already an image; any other cloud is projected through a pinhole
//! camera with a depth buffer. Used by `colorsmooth render` for docs and reports.

use crate::cloud::{PointCloud, is_valid_position};
use crate::error::{Error, Result};
use crate::scene::Camera;

/// An RGB raster.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Row-major pixels.
    pub pixels: Vec<[u8; 3]>,
}

/// Background of pixels no point lands on.
const BACKGROUND: [u8; 3] = [24, 24, 28];

impl Image {
    /// An unorganized cloud seen through a camera fitted to it: a pinhole at
    /// the origin looking down +z when most points are in front of it (camera
    /// frame data), else an orthographic view along the axis of least extent.
    pub fn of_unorganized(
        cloud: &PointCloud,
        colors: &[[u8; 3]],
        width: usize,
        height: usize,
    ) -> Image {
        let valid: Vec<usize> = (0..cloud.len())
            .filter(|&i| is_valid_position(&cloud.positions[i]))
            .collect();
        let in_front = valid
            .iter()
            .filter(|&&i| cloud.positions[i][2] > 0.0)
            .count();
        let mut extent = [(f64::INFINITY, f64::NEG_INFINITY); 3];
        for &i in &valid {
            for (a, e) in extent.iter_mut().enumerate() {
                let v = cloud.positions[i][a] as f64;
                *e = (e.0.min(v), e.1.max(v));
            }
        }
        let perspective = in_front * 2 > valid.len();
        // Image axes (u, v) and the depth axis.
        let (ua, va, da) = if perspective {
            (0, 1, 2)
        } else {
            let thinnest = (0..3)
                .min_by(|&a, &b| {
                    (extent[a].1 - extent[a].0).total_cmp(&(extent[b].1 - extent[b].0))
                })
                .unwrap_or(2);
            match thinnest {
                0 => (1, 2, 0),
                1 => (0, 2, 1),
                _ => (0, 1, 2),
            }
        };
        let project = |p: &[f32; 3]| -> (f64, f64, f64) {
            let (u, v, d) = (p[ua] as f64, p[va] as f64, p[da] as f64);
            if perspective {
                (u / d, v / d, d)
            } else {
                (u, -v, d)
            }
        };
        let mut lo = (f64::INFINITY, f64::INFINITY);
        let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for &i in &valid {
            let p = &cloud.positions[i];
            if perspective && p[2] <= 0.0 {
                continue;
            }
            let (u, v, _) = project(p);
            lo = (lo.0.min(u), lo.1.min(v));
            hi = (hi.0.max(u), hi.1.max(v));
        }
        let scale = ((width - 1) as f64 / (hi.0 - lo.0)).min((height - 1) as f64 / (hi.1 - lo.1));
        let (ox, oy) = (
            (width as f64 - (hi.0 - lo.0) * scale) / 2.0,
            (height as f64 - (hi.1 - lo.1) * scale) / 2.0,
        );
        let mut depth = vec![f64::INFINITY; width * height];
        let mut pixels = vec![BACKGROUND; width * height];
        for &i in &valid {
            let p = &cloud.positions[i];
            if perspective && p[2] <= 0.0 {
                continue;
            }
            let (u, v, d) = project(p);
            let (x, y) = (
                ((u - lo.0) * scale + ox) as usize,
                ((v - lo.1) * scale + oy) as usize,
            );
            // Nearest wins: the pinhole looks down +z; the orthographic viewer sits at +∞.
            let near = if perspective { d } else { -d };
            if x < width && y < height && near < depth[y * width + x] {
                depth[y * width + x] = near;
                pixels[y * width + x] = colors[i];
            }
        }
        Image {
            width,
            height,
            pixels,
        }
    }

    /// The cloud seen as an image, each point painted `colors[i]`: its own
    /// grid when organized, else projected through `camera` (nearest point wins).
    pub fn of_cloud(cloud: &PointCloud, colors: &[[u8; 3]], camera: &Camera) -> Image {
        if let Some(g) = cloud.grid {
            let pixels = (0..cloud.len())
                .map(|i| {
                    if is_valid_position(&cloud.positions[i]) {
                        colors[i]
                    } else {
                        BACKGROUND
                    }
                })
                .collect();
            return Image {
                width: g.width,
                height: g.height,
                pixels,
            };
        }
        let (w, h) = (camera.width, camera.height);
        let mut depth = vec![f32::INFINITY; w * h];
        let mut pixels = vec![BACKGROUND; w * h];
        for (p, c) in cloud.positions.iter().zip(colors) {
            let Some((u, v)) = camera.project(p).filter(|_| is_valid_position(p)) else {
                continue;
            };
            let (u, v) = (u.round(), v.round());
            if u < 0.0 || v < 0.0 || u >= w as f64 || v >= h as f64 {
                continue;
            }
            let k = v as usize * w + u as usize;
            if p[2] < depth[k] {
                depth[k] = p[2];
                pixels[k] = *c;
            }
        }
        Image {
            width: w,
            height: h,
            pixels,
        }
    }

    /// Images side by side, top-aligned.
    pub fn beside(images: &[Image]) -> Image {
        let width = images.iter().map(|i| i.width).sum();
        let height = images.iter().map(|i| i.height).max().unwrap_or(0);
        let mut pixels = vec![BACKGROUND; width * height];
        let mut x0 = 0;
        for im in images {
            for y in 0..im.height {
                pixels[y * width + x0..y * width + x0 + im.width]
                    .copy_from_slice(&im.pixels[y * im.width..(y + 1) * im.width]);
            }
            x0 += im.width;
        }
        Image {
            width,
            height,
            pixels,
        }
    }

    /// The image as a PNG file (8-bit RGB, deflate-compressed, adaptive filters).
    pub fn to_png(&self) -> Result<Vec<u8>> {
        if self.width == 0 || self.height == 0 {
            return Err(Error::invalid(
                "image size",
                format!("{}×{}", self.width, self.height),
                "a PNG needs at least one pixel",
            ));
        }
        let failed = |e: png::EncodingError| Error::Io {
            path: "PNG encoder".into(),
            message: e.to_string(),
        };
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, self.width as u32, self.height as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::High);
        encoder.set_filter(png::Filter::Adaptive);
        let mut writer = encoder.write_header().map_err(failed)?;
        writer
            .write_image_data(self.pixels.as_flattened())
            .map_err(failed)?;
        writer.finish().map_err(failed)?;
        Ok(out)
    }
}

/// A viridis-like color for t in [0, 1]; gray for NaN.
pub fn viridis(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    if t.is_nan() {
        return [70, 70, 78];
    }
    let x = t.clamp(0.0, 1.0) * 4.0;
    let k = (x as usize).min(3);
    let f = x - k as f64;
    std::array::from_fn(|b| (STOPS[k][b] + (STOPS[k + 1][b] - STOPS[k][b]) * f).round() as u8)
}
