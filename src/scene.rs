//! Synthetic Kinect-like scenes with ground truth (SPEC §7).
//!
//! A tiny ray caster: a pinhole camera looks down +z at a few planes, boxes
//! and spheres with procedural textures (uniform walls, stripes, checkers,
//! gradients, small high-contrast details). Each pixel with depth is
//! back-projected; pixels without depth (the IR shadow a Kinect leaves left of
//! near objects) are NaN points. The colors are the clean ground truth.
//!
//! Each scene also comes `-natural`: the same geometry with its flat colors
//! modulated by a fractal texture whose amplitude falls as 1/f (the spectrum
//! of natural images), and lit by a point light so that shading varies across
//! every surface. Piecewise-constant colors favour edge-preserving filters;
//! the natural variants are the fairer test of the paper's claims.

use glam::DVec3;

use crate::cloud::PointCloud;
use crate::error::{Error, Result};
use crate::rng::SplitMix64;

/// A pinhole camera (SPEC §7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Image columns.
    pub width: usize,
    /// Image rows.
    pub height: usize,
    /// Focal length in pixels, x.
    pub fx: f64,
    /// Focal length in pixels, y.
    pub fy: f64,
    /// Principal point, x.
    pub cx: f64,
    /// Principal point, y.
    pub cy: f64,
}

impl Camera {
    /// The 640×480 Kinect camera: fx = fy = 525, cx = 319.5, cy = 239.5.
    pub fn kinect() -> Self {
        Camera::with_size(640, 480)
    }

    /// The Kinect camera scaled to another image size (same field of view).
    pub fn with_size(width: usize, height: usize) -> Self {
        Camera {
            width,
            height,
            fx: 525.0 * width as f64 / 640.0,
            fy: 525.0 * height as f64 / 480.0,
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
        }
    }

    /// Pixel coordinates of a point in front of the camera.
    pub fn project(&self, p: &[f32; 3]) -> Option<(f64, f64)> {
        let (x, y, z) = (p[0] as f64, p[1] as f64, p[2] as f64);
        (z > 0.0).then(|| (self.fx * x / z + self.cx, self.fy * y / z + self.cy))
    }
}

/// The names and one-line descriptions of the built-in scenes.
pub const SCENES: &[(&str, &str)] = &[
    (
        "kinect",
        "the benchmark frame: striped back wall, checker floor, a blue box with a logo, IR shadow",
    ),
    (
        "office",
        "uniform walls, a poster, a desk with a laptop whose lid carries a logo",
    ),
    (
        "room",
        "a textured room: checker floor, striped walls, gradient wall, plain ceiling",
    ),
    (
        "depths",
        "spheres and boxes at 1 to 3.5 m, with dots and stripes, in front of a plain wall",
    ),
    (
        "kinect-natural",
        "the kinect scene with 1/f fractal texture on every surface and point-light shading",
    ),
    (
        "office-natural",
        "the office scene with 1/f fractal texture on every surface and point-light shading",
    ),
    (
        "room-natural",
        "the room scene with 1/f fractal texture on every surface and point-light shading",
    ),
];

/// The suffix that gives a scene natural texture and shading.
const NATURAL: &str = "-natural";

type Rgb = [u8; 3];
type Texture = Box<dyn Fn(DVec3, usize) -> Rgb + Sync>;

enum Shape {
    /// `p[axis] = value`, optionally limited to a rectangle `lo..hi` (all axes).
    Plane {
        axis: usize,
        value: f64,
        lo: DVec3,
        hi: DVec3,
    },
    /// Axis-aligned box.
    Cuboid { lo: DVec3, hi: DVec3 },
    /// Sphere.
    Ball { center: DVec3, radius: f64 },
}

struct Surface {
    shape: Shape,
    /// Color at a hit point; the second argument is the hit face's axis.
    texture: Texture,
    /// A near object that leaves an IR shadow on the surfaces behind it.
    casts_shadow: bool,
}

const UNBOUNDED: (DVec3, DVec3) = (DVec3::NEG_INFINITY, DVec3::INFINITY);
const SHADOW_PIXELS: usize = 10;

impl Shape {
    /// Depth (= ray parameter, the ray being (a, b, 1)) and face axis of the nearest hit.
    fn hit(&self, d: DVec3) -> Option<(f64, usize)> {
        match self {
            Shape::Plane {
                axis,
                value,
                lo,
                hi,
            } => {
                let t = value / d[*axis];
                let p = d * t;
                (t > 0.0
                    && t.is_finite()
                    && (0..3).all(|k| k == *axis || (lo[k] <= p[k] && p[k] <= hi[k])))
                .then_some((t, *axis))
            }
            Shape::Cuboid { lo, hi } => {
                let (mut near, mut far, mut axis) = (f64::NEG_INFINITY, f64::INFINITY, 0);
                for k in 0..3 {
                    let (t1, t2) = (lo[k] / d[k], hi[k] / d[k]);
                    let (tmin, tmax) = (t1.min(t2), t1.max(t2));
                    let (tmin, tmax) = if d[k] == 0.0 {
                        if lo[k] <= 0.0 && 0.0 <= hi[k] {
                            (f64::NEG_INFINITY, f64::INFINITY)
                        } else {
                            return None;
                        }
                    } else {
                        (tmin, tmax)
                    };
                    if tmin > near {
                        near = tmin;
                        axis = k;
                    }
                    far = far.min(tmax);
                }
                (near <= far && near > 0.0).then_some((near, axis))
            }
            Shape::Ball { center, radius } => {
                let (dd, dc, cc) = (d.length_squared(), d.dot(*center), center.length_squared());
                let disc = dc * dc - dd * (cc - radius * radius);
                if disc < 0.0 {
                    return None;
                }
                let t = (dc - disc.sqrt()) / dd;
                (t > 0.0).then_some((t, 2))
            }
        }
    }
}

impl Shape {
    /// The unit normal at hit point `p` on face `face`, facing the camera.
    fn normal(&self, p: DVec3, face: usize) -> DVec3 {
        let n = match self {
            Shape::Ball { center, .. } => (p - *center).normalize(),
            Shape::Plane { .. } | Shape::Cuboid { .. } => {
                let mut n = DVec3::ZERO;
                n[face] = 1.0;
                n
            }
        };
        if n.dot(p) > 0.0 { -n } else { n }
    }
}

/// Where the natural scenes' point light hangs: above the camera, to its right.
const LIGHT: DVec3 = DVec3::new(0.8, -1.6, 0.4);

/// A lattice value in [0, 1) for integer cell corner `c` of octave `octave`
/// in texture draw `texture` (draw 0 is the scenes' texture before draws existed).
fn lattice_value(c: [i64; 3], octave: u64, texture: u64) -> f64 {
    let mut rng = SplitMix64::new(
        (c[0] as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (c[1] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
            ^ (c[2] as u64).wrapping_mul(0x1656_67B1_9E37_79F9)
            ^ octave.wrapping_mul(0x27D4_EB2F_1656_67C5)
            ^ texture.wrapping_mul(0x9E6C_63D0_676A_9A99),
    );
    rng.next_f64()
}

/// Smoothly interpolated value noise in [0, 1) at `p` (cells of size 1).
fn value_noise(p: DVec3, octave: u64, texture: u64) -> f64 {
    let cell = p.floor();
    let t = (p - cell).to_array().map(|t| t * t * (3.0 - 2.0 * t));
    let base = cell.to_array().map(|c| c as i64);
    let mut sum = 0.0;
    for corner in 0..8 {
        let mut weight = 1.0;
        let mut c = base;
        for k in 0..3 {
            if corner >> k & 1 == 1 {
                c[k] += 1;
                weight *= t[k];
            } else {
                weight *= 1.0 - t[k];
            }
        }
        sum += weight * lattice_value(c, octave, texture);
    }
    sum
}

/// Fractal noise in about [−1, 1]: octaves from 60 cm down to 1 cm, each of
/// half the amplitude of the one before (an amplitude spectrum ∝ 1/f).
fn fractal(p: DVec3, channel: u64, texture: u64) -> f64 {
    const OCTAVES: u64 = 6;
    let (mut sum, mut amplitude, mut scale, mut total) = (0.0, 1.0, 1.0 / 0.6, 0.0);
    for octave in 0..OCTAVES {
        sum +=
            amplitude * (2.0 * value_noise(p * scale, channel * OCTAVES + octave, texture) - 1.0);
        total += amplitude;
        amplitude *= 0.5;
        scale *= 2.0;
    }
    2.0 * sum / total
}

/// A flat color made natural: 1/f texture in brightness (±35 %) and a little
/// in hue (±12 levels), then Lambertian shading from [`LIGHT`] with ambient light.
fn naturalize(flat: Rgb, p: DVec3, normal: DVec3, texture: u64) -> Rgb {
    let to_light = LIGHT - p;
    let falloff = 4.0 / (4.0 + to_light.length_squared());
    let shade = 0.35 + 1.1 * falloff * normal.dot(to_light.normalize()).max(0.0);
    let brightness = 1.0 + 0.35 * fractal(p, 0, texture);
    std::array::from_fn(|k| {
        let hue = 12.0 * fractal(p, 1 + k as u64, texture);
        ((flat[k] as f64 * brightness + hue) * shade)
            .round()
            .clamp(0.0, 255.0) as u8
    })
}

fn uniform(c: Rgb) -> Texture {
    Box::new(move |_, _| c)
}

/// Alternating bands of `period` metres along `axis`.
fn stripes(axis: usize, period: f64, offset: f64, a: Rgb, b: Rgb) -> Texture {
    Box::new(move |p, _| {
        if ((p[axis] + offset) / period).floor().rem_euclid(2.0) == 0.0 {
            a
        } else {
            b
        }
    })
}

/// A checkerboard of `period` metres over two axes.
fn checker(axes: [usize; 2], period: f64, a: Rgb, b: Rgb) -> Texture {
    Box::new(move |p, _| {
        if ((p[axes[0]] / period).floor() + (p[axes[1]] / period).floor()).rem_euclid(2.0) == 0.0 {
            a
        } else {
            b
        }
    })
}

fn lerp(a: Rgb, b: Rgb, t: f64) -> Rgb {
    let t = t.clamp(0.0, 1.0);
    std::array::from_fn(|k| (a[k] as f64 + (b[k] as f64 - a[k] as f64) * t).round() as u8)
}

fn plane(axis: usize, value: f64, texture: Texture) -> Surface {
    Surface {
        shape: Shape::Plane {
            axis,
            value,
            lo: UNBOUNDED.0,
            hi: UNBOUNDED.1,
        },
        texture,
        casts_shadow: false,
    }
}

fn inside(p: DVec3, lo: [f64; 2], hi: [f64; 2]) -> bool {
    lo[0] < p[0] && p[0] < hi[0] && lo[1] < p[1] && p[1] < hi[1]
}

fn kinect_scene() -> Vec<Surface> {
    let wall_stripes = stripes(0, 0.20, 2.0, [200, 60, 50], [230, 220, 200]);
    vec![
        plane(
            2,
            3.0,
            Box::new(move |p, f| {
                if p[1] < -0.55 {
                    [180, 180, 180]
                } else {
                    wall_stripes(p, f)
                }
            }),
        ),
        plane(1, 0.8, checker([0, 2], 0.30, [60, 60, 70], [200, 200, 190])),
        Surface {
            shape: Shape::Cuboid {
                lo: DVec3::new(0.10, 0.30, 1.50),
                hi: DVec3::new(0.60, 0.80, 2.00),
            },
            texture: Box::new(|p, face| match face {
                2 if inside(p, [0.21, 0.41], [0.33, 0.47]) => [245, 245, 245],
                2 if inside(p, [0.20, 0.40], [0.34, 0.48]) => [10, 10, 10],
                2 => [40, 80, 160],
                1 => [90, 130, 200],
                _ => [30, 60, 120],
            }),
            casts_shadow: true,
        },
    ]
}

fn office_scene() -> Vec<Surface> {
    let poster = |p: DVec3, _: usize| -> Rgb {
        // A landscape print: sky gradient, sun, hills and a striped field.
        let (u, v) = ((p[0] + 1.0) / 0.8, (p[1] + 0.9) / 0.7);
        if (u - 0.75).powi(2) + (v - 0.25).powi(2) < 0.01 {
            [250, 210, 60]
        } else if v < 0.55 - 0.1 * (u * 9.0).sin() {
            lerp([90, 150, 230], [200, 225, 250], v / 0.6)
        } else if ((u * 14.0).floor() as i64) % 2 == 0 {
            [60, 140, 60]
        } else {
            [120, 170, 70]
        }
    };
    vec![
        plane(2, 3.2, uniform([225, 220, 205])),
        plane(0, -1.6, uniform([200, 205, 210])),
        plane(1, 0.75, uniform([120, 110, 100])),
        Surface {
            shape: Shape::Plane {
                axis: 2,
                value: 3.19,
                lo: DVec3::new(-1.0, -0.9, 0.0),
                hi: DVec3::new(-0.2, -0.2, 9.0),
            },
            texture: Box::new(poster),
            casts_shadow: false,
        },
        Surface {
            shape: Shape::Cuboid {
                lo: DVec3::new(-0.2, 0.35, 1.6),
                hi: DVec3::new(0.9, 0.40, 2.3),
            },
            texture: Box::new(|_, face| {
                if face == 1 {
                    [150, 110, 70]
                } else {
                    [110, 80, 50]
                }
            }),
            casts_shadow: true,
        },
        Surface {
            shape: Shape::Cuboid {
                lo: DVec3::new(0.1, 0.33, 1.7),
                hi: DVec3::new(0.5, 0.35, 2.0),
            },
            texture: uniform([70, 70, 75]),
            casts_shadow: true,
        },
        Surface {
            shape: Shape::Cuboid {
                lo: DVec3::new(0.1, 0.05, 2.0),
                hi: DVec3::new(0.5, 0.33, 2.02),
            },
            texture: Box::new(|p, face| {
                let logo = (p[0] - 0.3).powi(2) + (p[1] - 0.19).powi(2);
                match face {
                    2 if logo < 0.03f64.powi(2) => [245, 245, 245],
                    2 if logo < 0.04f64.powi(2) => [200, 30, 40],
                    2 => [50, 50, 55],
                    _ => [35, 35, 40],
                }
            }),
            casts_shadow: true,
        },
    ]
}

fn room_scene() -> Vec<Surface> {
    vec![
        plane(
            2,
            3.5,
            stripes(0, 0.25, 0.0, [40, 90, 160], [235, 230, 215]),
        ),
        plane(1, 0.9, checker([0, 2], 0.25, [30, 30, 30], [220, 220, 220])),
        plane(1, -1.2, uniform([245, 245, 240])),
        plane(
            0,
            -1.5,
            stripes(1, 0.15, 0.0, [180, 70, 60], [240, 200, 120]),
        ),
        plane(
            0,
            1.5,
            Box::new(|p, _| lerp([60, 160, 90], [230, 240, 120], (p[2] - 0.5) / 3.0)),
        ),
    ]
}

fn depths_scene() -> Vec<Surface> {
    let object = |shape, texture| Surface {
        shape,
        texture,
        casts_shadow: true,
    };
    vec![
        plane(2, 4.0, uniform([190, 190, 185])),
        plane(1, 0.9, uniform([110, 100, 90])),
        object(
            Shape::Ball {
                center: DVec3::new(-0.45, 0.1, 1.0),
                radius: 0.18,
            },
            uniform([200, 40, 40]),
        ),
        object(
            Shape::Ball {
                center: DVec3::new(0.2, 0.0, 1.8),
                radius: 0.3,
            },
            Box::new(|p, _| {
                let (a, b) = ((p[0] * 30.0).rem_euclid(1.0), (p[1] * 30.0).rem_euclid(1.0));
                if (a - 0.5).powi(2) + (b - 0.5).powi(2) < 0.06 {
                    [250, 250, 250]
                } else {
                    [40, 150, 70]
                }
            }),
        ),
        object(
            Shape::Ball {
                center: DVec3::new(1.0, 0.3, 2.6),
                radius: 0.4,
            },
            uniform([230, 200, 40]),
        ),
        object(
            Shape::Cuboid {
                lo: DVec3::new(-0.9, 0.3, 1.3),
                hi: DVec3::new(-0.5, 0.9, 1.6),
            },
            checker([0, 1], 0.05, [20, 20, 60], [240, 240, 250]),
        ),
        object(
            Shape::Cuboid {
                lo: DVec3::new(-0.3, -0.6, 3.2),
                hi: DVec3::new(0.6, 0.9, 3.5),
            },
            stripes(1, 0.03, 0.0, [30, 30, 30], [200, 120, 40]),
        ),
    ]
}

/// Renders scene `name` at `width × height`; with `depth_noise`, depth gets the
/// Kinect axial noise `σz = 0.0012 + 0.0019·(z − 0.4)²` (seeded).
pub fn make_scene(
    name: &str,
    width: usize,
    height: usize,
    depth_noise: bool,
    seed: u64,
) -> Result<PointCloud> {
    make_scene_drawn(name, width, height, depth_noise, seed, 0)
}

/// [`make_scene`] with the `-natural` scenes' fractal texture drawn anew:
/// `texture` 0 is [`make_scene`]'s; every other value an independent draw
/// of the same statistics on the same geometry (flat scenes ignore it).
pub fn make_scene_drawn(
    name: &str,
    width: usize,
    height: usize,
    depth_noise: bool,
    seed: u64,
    texture: u64,
) -> Result<PointCloud> {
    let (base, natural) = match name.strip_suffix(NATURAL) {
        Some(base) if base != "depths" => (base, true),
        _ => (name, false),
    };
    let surfaces = match base {
        "kinect" => kinect_scene(),
        "office" => office_scene(),
        "room" => room_scene(),
        "depths" => depths_scene(),
        _ => {
            return Err(Error::UnknownName {
                what: "scene",
                name: name.to_string(),
                expected: SCENES.iter().map(|s| s.0).collect::<Vec<_>>().join(", "),
            });
        }
    };
    if width == 0 || height == 0 || width.checked_mul(height).is_none_or(|n| n > 1 << 28) {
        return Err(Error::invalid(
            "size",
            format!("{width}×{height}"),
            "width and height must be ≥ 1, at most 2^28 pixels",
        ));
    }
    let camera = Camera::with_size(width, height);
    let n = width * height;
    let mut depth = vec![f64::NAN; n];
    let mut colors = vec![[0u8; 3]; n];
    let mut caster = vec![false; n];
    for v in 0..height {
        for u in 0..width {
            let d = DVec3::new(
                (u as f64 - camera.cx) / camera.fx,
                (v as f64 - camera.cy) / camera.fy,
                1.0,
            );
            let nearest = surfaces
                .iter()
                .filter_map(|s| s.shape.hit(d).map(|(t, face)| (t, face, s)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((t, face, s)) = nearest {
                let i = v * width + u;
                depth[i] = t;
                let p = d * t;
                colors[i] = (s.texture)(p, face);
                if natural {
                    colors[i] = naturalize(colors[i], p, s.shape.normal(p, face), texture);
                }
                caster[i] = s.casts_shadow;
            }
        }
    }
    // The IR shadow: far pixels with a shadow-casting pixel just to their right.
    for v in 0..height {
        for u in 0..width {
            let i = v * width + u;
            if !caster[i] && (1..=SHADOW_PIXELS).any(|k| u + k < width && caster[i + k]) {
                depth[i] = f64::NAN;
                colors[i] = [0; 3];
            }
        }
    }
    let mut rng = SplitMix64::new(seed);
    let positions = (0..n)
        .map(|i| {
            let mut z = depth[i];
            if !z.is_finite() {
                return [f32::NAN; 3];
            }
            if depth_noise {
                z += (0.0012 + 0.0019 * (z - 0.4).powi(2)) * rng.next_normal();
            }
            let (u, v) = ((i % width) as f64, (i / width) as f64);
            [
                ((u - camera.cx) / camera.fx * z) as f32,
                ((v - camera.cy) / camera.fy * z) as f32,
                z as f32,
            ]
        })
        .collect();
    PointCloud::new(positions, colors)?.with_grid(width, height)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mean absolute difference of the green band between pixels `lag` apart in a row, over `rows`.
    fn mean_step(cloud: &PointCloud, lag: usize, rows: std::ops::Range<usize>) -> f64 {
        let w = cloud.grid.unwrap().width;
        let (mut sum, mut n) = (0.0, 0);
        for v in rows {
            for u in 0..w - lag {
                let (a, b) = (cloud.colors[v * w + u][1], cloud.colors[v * w + u + lag][1]);
                sum += (a as f64 - b as f64).abs();
                n += 1;
            }
        }
        sum / n as f64
    }

    #[test]
    fn natural_scenes_keep_the_geometry_and_texture_every_surface() {
        let flat = make_scene("kinect", 160, 120, true, 4).unwrap();
        let natural = make_scene("kinect-natural", 160, 120, true, 4).unwrap();
        assert_eq!(
            format!("{:?}", flat.positions),
            format!("{:?}", natural.positions)
        );
        // The top rows see the uniform grey upper wall: flat there, textured when natural.
        assert_eq!(mean_step(&flat, 1, 0..10), 0.0);
        let near = mean_step(&natural, 1, 0..10);
        let far = mean_step(&natural, 16, 0..10);
        assert!(near > 0.3, "{near}");
        // A 1/f texture varies more over longer distances, but far less than in proportion.
        assert!(far > 2.0 * near && far < 16.0 * near, "{near} {far}");
        assert_eq!(
            natural.colors,
            make_scene("kinect-natural", 160, 120, false, 9)
                .unwrap()
                .colors
        );
    }

    #[test]
    fn texture_draws_change_the_texture_not_its_statistics_or_the_geometry() {
        let first = make_scene("office-natural", 160, 120, true, 4).unwrap();
        let same = make_scene_drawn("office-natural", 160, 120, true, 4, 0).unwrap();
        assert_eq!(first.colors, same.colors);
        let other = make_scene_drawn("office-natural", 160, 120, true, 4, 7).unwrap();
        assert_eq!(
            format!("{:?}", first.positions),
            format!("{:?}", other.positions)
        );
        let differ = (first.colors.iter().zip(&other.colors))
            .filter(|(a, b)| a != b)
            .count();
        assert!(differ > first.len() / 2, "{differ} of {}", first.len());
        let (a, b) = (mean_step(&first, 1, 0..120), mean_step(&other, 1, 0..120));
        assert!((a - b).abs() < 0.2 * a, "{a} {b}");
        // Flat scenes have no texture to draw.
        let flat = make_scene_drawn("office", 160, 120, true, 4, 7).unwrap();
        assert_eq!(
            flat.colors,
            make_scene("office", 160, 120, true, 4).unwrap().colors
        );
    }

    #[test]
    fn unknown_scenes_are_named_errors() {
        let err = make_scene("depths-natural", 8, 8, false, 0).unwrap_err();
        assert!(err.to_string().contains("kinect-natural"), "{err}");
    }
}
