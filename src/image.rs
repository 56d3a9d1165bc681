//! Pictures of clouds as PNG, with no image dependency: an organized cloud
//! is already an image; any other cloud is projected through a pinhole camera
//! with a depth buffer. Used by `colorsmooth render` for docs and reports.

use crate::cloud::{PointCloud, is_valid_position};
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

    /// The image as a PNG file (8-bit RGB, stored deflate blocks).
    pub fn to_png(&self) -> Vec<u8> {
        let mut raw = Vec::with_capacity(self.height * (1 + 3 * self.width));
        for row in self.pixels.chunks(self.width.max(1)).take(self.height) {
            raw.push(0); // filter: none
            raw.extend(row.iter().flatten());
        }
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        let mut ihdr = Vec::new();
        ihdr.extend_from_slice(&(self.width as u32).to_be_bytes());
        ihdr.extend_from_slice(&(self.height as u32).to_be_bytes());
        ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
        chunk(&mut png, b"IHDR", &ihdr);
        chunk(&mut png, b"IDAT", &zlib_stored(&raw));
        chunk(&mut png, b"IEND", &[]);
        png
    }
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    let start = out.len();
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    let crc = crc32(&out[start..]);
    out.extend_from_slice(&crc.to_be_bytes());
}

/// A zlib stream of uncompressed deflate blocks.
fn zlib_stored(data: &[u8]) -> Vec<u8> {
    let mut out = vec![0x78, 0x01];
    let blocks: Vec<&[u8]> = if data.is_empty() {
        vec![&[]]
    } else {
        data.chunks(65535).collect()
    };
    for (k, block) in blocks.iter().enumerate() {
        out.push((k + 1 == blocks.len()) as u8);
        let len = block.len() as u16;
        out.extend_from_slice(&len.to_le_bytes());
        out.extend_from_slice(&(!len).to_le_bytes());
        out.extend_from_slice(block);
    }
    let (mut a, mut b) = (1u32, 0u32);
    for &x in data {
        a = (a + x as u32) % 65521;
        b = (b + a) % 65521;
    }
    out.extend_from_slice(&((b << 16) | a).to_be_bytes());
    out
}

fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &x in data {
        crc ^= x as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}
