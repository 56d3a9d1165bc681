//! Pictures of clouds as PNG (compressed by the `png` crate): an organized
//! cloud is already an image; any other cloud is projected through a pinhole
//! camera with a depth buffer. Used by `colorsmooth render` and the lab's
//! reports; the core itself writes no pictures.

use colorsmooth::{Camera, Error, PointCloud, Result, is_valid_position};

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
            return Err(Error::InvalidParameter {
                name: "image size",
                value: format!("{}×{}", self.width, self.height),
                reason: "a PNG needs at least one pixel",
            });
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

/// An organized cloud as its own image; any other through a fitted camera, 640×480.
pub fn picture(cloud: &PointCloud, colors: &[[u8; 3]]) -> Image {
    match cloud.grid {
        Some(_) => Image::of_cloud(cloud, colors, &Camera::kinect()),
        None => Image::of_unorganized(cloud, colors, 640, 480),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_png_of_an_organized_cloud() {
        let cloud = PointCloud::new(
            vec![[0.0; 3], [f32::NAN; 3]],
            vec![[255, 0, 0], [0, 255, 0]],
        )
        .unwrap()
        .with_grid(2, 1)
        .unwrap();
        let png = Image::of_cloud(&cloud, &cloud.colors, &Camera::kinect())
            .to_png()
            .unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        // IHDR: 2×1, 8-bit RGB; its CRC and IEND's are the standard values.
        assert_eq!(
            &png[8..33],
            &b"\0\0\0\x0dIHDR\0\0\0\x02\0\0\0\x01\x08\x02\0\0\0\x7b\x40\xe8\xdd"[..]
        );
        assert_eq!(&png[png.len() - 12..], b"\0\0\0\0IEND\xae\x42\x60\x82");
        // Decoded: red, then the invalid point in the background color.
        let mut reader = png::Decoder::new(std::io::Cursor::new(&png))
            .read_info()
            .unwrap();
        let mut pixels = vec![0; 6];
        reader.next_frame(&mut pixels).unwrap();
        assert_eq!(pixels, [255, 0, 0, 24, 24, 28]);
        // Compressed: a flat 640×480 picture takes a few kilobytes, not 900 kB.
        let flat = Image {
            width: 640,
            height: 480,
            pixels: vec![[30, 60, 90]; 640 * 480],
        };
        assert!(flat.to_png().unwrap().len() < 4096);
        assert!(
            Image {
                width: 0,
                height: 3,
                pixels: vec![]
            }
            .to_png()
            .is_err()
        );
    }
}
