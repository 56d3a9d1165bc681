//! Colors as clients hold them (SPEC §9): sRGB levels as sensors and files
//! write them, or linear-sRGB values as three.js keeps vertex colors.
//!
//! The filters always work on sRGB levels 0..255. [`ClientColors`] turns what
//! a client handed over (bytes, 16-bit or float values, in either color
//! space) into levels, and the filtered levels back into the client's own
//! representation. The transfer functions use three.js's own constants
//! (`ColorManagement`'s `SRGBToLinear` / `LinearToSRGB`), so a value converted
//! here equals the one three.js computes; `libm` keeps native and wasm
//! bit-identical.

use crate::error::{Error, Result};
use crate::options::named_enum;

named_enum!(
    /// The color space of a client's color values.
    ColorSpace, "color space", {
    /// Gamma-encoded sRGB: the levels a sensor or a file holds.
    Srgb => "srgb",
    /// Linear-sRGB, as three.js holds vertex colors (its working color space).
    SrgbLinear => "srgb-linear",
});

/// The sRGB decoding function (sRGB value in 0..1 → linear), as three.js computes it.
pub fn srgb_to_linear(c: f64) -> f64 {
    if c < 0.04045 {
        c * 0.0773993808
    } else {
        libm::pow(c * 0.9478672986 + 0.0521327014, 2.4)
    }
}

/// The sRGB encoding function (linear value in 0..1 → sRGB), as three.js computes it.
pub fn linear_to_srgb(c: f64) -> f64 {
    if c < 0.0031308 {
        c * 12.92
    } else {
        1.055 * libm::pow(c, 0.41666) - 0.055
    }
}

/// The level of a value on the unit scale (0..1) in `space`:
/// round(clamp(v, 0, 1)·255) after encoding linear values to sRGB.
pub fn level_of_unit(v: f64, space: ColorSpace) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let srgb = match space {
        ColorSpace::Srgb => v,
        ColorSpace::SrgbLinear => linear_to_srgb(v),
    };
    (srgb.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// SPEC §9's 16-bit rule: level = round(v·255/65535) (PLY ushort, LAS RGB).
pub(crate) fn level_of_u16(v: u16) -> u8 {
    (v as f64 * 255.0 / 65535.0).round() as u8
}

/// A level as a 16-bit value, level·257 (the inverse of [`level_of_u16`]).
pub(crate) fn u16_of_level(level: u8) -> u16 {
    level as u16 * 257
}

named_enum!(
    /// How a file's 16-bit color values hold 8-bit levels, decided once from
    /// every R, G and B value of the file (SPEC §9, revision 3, for LAS RGB and
    /// PCD's U2 color fields).
    WideLevels, "color convention", {
    /// No value exceeds 255: the values are the levels (PDAL's and libLAS's
    /// test data, many converters).
    EightBit => "8-bit",
    /// Every nonzero value is a multiple of 256: v = L·256 (`L << 8`).
    Times256 => "x256",
    /// Anything else: full scale, v = L·257 (read as v >> 8).
    Times257 => "x257",
});

/// [`WideLevels::of`] a file's values seen a record at a time, for readers
/// that stream the file instead of holding it.
#[derive(Debug, Clone, Copy)]
pub struct WideLevelsScan {
    max: u16,
    multiples_of_256: bool,
}

impl Default for WideLevelsScan {
    fn default() -> Self {
        WideLevelsScan {
            max: 0,
            multiples_of_256: true,
        }
    }
}

impl WideLevelsScan {
    /// Takes one record's R, G, B values into account.
    pub fn add(&mut self, rgb: [u16; 3]) {
        rgb.into_iter().for_each(|v| self.take(v));
    }

    fn take(&mut self, v: u16) {
        self.max = self.max.max(v);
        self.multiples_of_256 &= v.is_multiple_of(256);
    }

    /// The convention of every value seen.
    pub fn decide(&self) -> WideLevels {
        match (self.max <= 255, self.multiples_of_256) {
            (true, _) => WideLevels::EightBit,
            (false, true) => WideLevels::Times256,
            (false, false) => WideLevels::Times257,
        }
    }
}

impl WideLevels {
    /// The convention of a file whose color values are `values`.
    pub fn of(values: impl IntoIterator<Item = u16>) -> Self {
        let mut scan = WideLevelsScan::default();
        values.into_iter().for_each(|v| scan.take(v));
        scan.decide()
    }

    /// The level a value holds.
    pub fn level(self, v: u16) -> u8 {
        match self {
            WideLevels::EightBit => v as u8,
            _ => (v >> 8) as u8,
        }
    }

    /// What replaces the value `old` when its level becomes `level`: `old`
    /// itself when the level did not change, else the level written in
    /// the file's convention.
    pub fn rewrite(self, old: u16, level: u8) -> u16 {
        match (self.level(old) == level, self) {
            (true, _) => old,
            (false, WideLevels::EightBit) => level as u16,
            (false, WideLevels::Times256) => (level as u16) << 8,
            (false, WideLevels::Times257) => level as u16 * 257,
        }
    }
}

/// A level as a value on the unit scale in `space` (decoded to linear for
/// [`ColorSpace::SrgbLinear`]).
pub fn unit_of_level(level: u8, space: ColorSpace) -> f64 {
    let v = level as f64 / 255.0;
    match space {
        ColorSpace::Srgb => v,
        ColorSpace::SrgbLinear => srgb_to_linear(v),
    }
}

/// Per-point color values in a client's own representation, three per point.
#[derive(Debug, Clone, PartialEq)]
pub enum ColorValues {
    /// 8-bit values: levels (sRGB), or normalized linear values v/255.
    U8(Vec<u8>),
    /// 16-bit normalized values v/65535.
    U16(Vec<u16>),
    /// Floats on the unit scale.
    F32(Vec<f32>),
}

/// Where a three.js color attribute (`BufferAttribute` or
/// `InterleavedBufferAttribute`) keeps its colors in its typed array: the
/// first value's index, the values between points, the point count, and
/// whether integer values are normalized (read as v/max).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AttributeLayout {
    /// Index of the first point's red value.
    pub offset: usize,
    /// Values from one point's red to the next point's.
    pub stride: usize,
    /// Number of points.
    pub count: usize,
    /// Integers are normalized (three.js's `normalized`).
    pub normalized: bool,
}

impl AttributeLayout {
    /// The r, g, b of each of the `count` points out of the attribute's
    /// whole array, in its value type. Integers must be normalized: three.js
    /// reads them as linear values otherwise, not as 0..1.
    pub fn select(&self, all: ColorValues) -> Result<ColorValues> {
        if !self.normalized && !matches!(all, ColorValues::F32(_)) {
            return Err(Error::BadColorAttribute {
                message: "holds integers but is not normalized: three.js reads them as linear values, not 0..1".into(),
            });
        }
        let len = all.len();
        let last = (self.count.checked_sub(1))
            .and_then(|k| k.checked_mul(self.stride))
            .and_then(|v| v.checked_add(self.offset + 2));
        if self.count > 0 && last.is_none_or(|last| last >= len) {
            return Err(Error::BadColorAttribute {
                message: format!(
                    "declares {} items but its array holds {len} values",
                    self.count
                ),
            });
        }
        let indices =
            (0..self.count).flat_map(|k| (0..3).map(move |b| self.offset + k * self.stride + b));
        Ok(match all {
            ColorValues::U8(v) => ColorValues::U8(indices.map(|i| v[i]).collect()),
            ColorValues::U16(v) => ColorValues::U16(indices.map(|i| v[i]).collect()),
            ColorValues::F32(v) => ColorValues::F32(indices.map(|i| v[i]).collect()),
        })
    }
}

impl ColorValues {
    /// Number of values (three per point).
    pub fn len(&self) -> usize {
        match self {
            ColorValues::U8(v) => v.len(),
            ColorValues::U16(v) => v.len(),
            ColorValues::F32(v) => v.len(),
        }
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A client's colors and their color space: converted to levels for the
/// filters (once, when made), and the filtered levels converted back to the
/// same representation.
#[derive(Debug, Clone, PartialEq)]
pub struct ClientColors {
    /// The values as handed over.
    pub values: ColorValues,
    /// Their color space.
    pub space: ColorSpace,
    levels: Vec<[u8; 3]>,
}

impl ClientColors {
    /// Colors in `space`; the value count must be a multiple of 3, and a
    /// NaN float is an error naming its index.
    pub fn new(values: ColorValues, space: ColorSpace) -> Result<Self> {
        if !values.len().is_multiple_of(3) {
            return Err(Error::LengthMismatch {
                what: format!(
                    "{} color values, not a multiple of 3 (r, g, b per point)",
                    values.len()
                ),
            });
        }
        let levels = levels_of(&values, space)?;
        Ok(ClientColors {
            values,
            space,
            levels,
        })
    }

    /// Number of points.
    pub fn points(&self) -> usize {
        self.values.len() / 3
    }

    /// The sRGB levels the filters work on.
    pub fn levels(&self) -> &[[u8; 3]] {
        &self.levels
    }

    /// The values with the points flagged in `rewrite` replaced by `levels`,
    /// each converted to this representation (8-bit linear values rounded as
    /// three.js rounds a normalized attribute, `round(v·255)`). Every other
    /// value — of a point not flagged, or whose level did not change — is
    /// kept exactly, so nothing is lost to the round trip through levels.
    pub fn with_levels(&self, levels: &[[u8; 3]], rewrite: &[bool]) -> Result<ColorValues> {
        let space = self.space;
        let mut values = self.values.clone();
        match &mut values {
            ColorValues::U8(v) => match space {
                ColorSpace::Srgb => {
                    // Each value is its level: a flagged point takes its new
                    // levels whole, with no comparison a value at a time
                    // (which, half the levels changing, mispredicted).
                    self.check_levels(levels, rewrite)?;
                    for ((value, level), _) in (v.as_chunks_mut::<3>().0.iter_mut().zip(levels))
                        .zip(rewrite)
                        .filter(|&(_, &flag)| flag)
                    {
                        *value = *level;
                    }
                }
                ColorSpace::SrgbLinear => self.for_each_changed(levels, rewrite, |i, level| {
                    v[i] = (unit_of_level(level, space) * 255.0).round() as u8;
                })?,
            },
            ColorValues::U16(v) => self.for_each_changed(levels, rewrite, |i, level| {
                v[i] = match space {
                    ColorSpace::Srgb => u16_of_level(level),
                    ColorSpace::SrgbLinear => {
                        (unit_of_level(level, space) * 65535.0).round() as u16
                    }
                };
            })?,
            ColorValues::F32(v) => *v = self.floats_with_levels(levels, rewrite)?,
        }
        Ok(values)
    }

    /// Float values on the unit scale of this color space: `levels` where a
    /// flagged point's level changed, the originals (converted exactly) elsewhere.
    pub fn floats_with_levels(&self, levels: &[[u8; 3]], rewrite: &[bool]) -> Result<Vec<f32>> {
        let mut floats: Vec<f32> = match &self.values {
            ColorValues::U8(v) => v.iter().map(|&u| u as f32 / 255.0).collect(),
            ColorValues::U16(v) => v.iter().map(|&u| u as f32 / 65535.0).collect(),
            ColorValues::F32(v) => v.clone(),
        };
        let space = self.space;
        self.for_each_changed(levels, rewrite, |i, level| {
            floats[i] = unit_float(level, space)
        })?;
        Ok(floats)
    }

    /// `rewrite(value index, new level)` for each value of a point set in
    /// `flagged` whose level differs from the input's: the originals stay
    /// and only these change. A plain walk over the points, so that the main
    /// thread's last step (the page's workers' levels back in the client's
    /// representation) stays short.
    fn for_each_changed(
        &self,
        levels: &[[u8; 3]],
        flagged: &[bool],
        mut rewrite: impl FnMut(usize, u8),
    ) -> Result<()> {
        self.check_levels(levels, flagged)?;
        for (p, ((new, old), &flag)) in levels.iter().zip(&self.levels).zip(flagged).enumerate() {
            if flag && new != old {
                for c in 0..3 {
                    if new[c] != old[c] {
                        rewrite(3 * p + c, new[c]);
                    }
                }
            }
        }
        Ok(())
    }

    /// A level and a flag for each of the colors, or the error naming the counts.
    fn check_levels(&self, levels: &[[u8; 3]], flagged: &[bool]) -> Result<()> {
        let n = self.points();
        if levels.len() != n || flagged.len() != n {
            return Err(Error::LengthMismatch {
                what: format!(
                    "{} levels and {} flags for {n} colors",
                    levels.len(),
                    flagged.len()
                ),
            });
        }
        Ok(())
    }
}

/// The sRGB levels of `values` read in `space`.
fn levels_of(values: &ColorValues, space: ColorSpace) -> Result<Vec<[u8; 3]>> {
    let flat: Vec<u8> = match values {
        ColorValues::U8(v) => match space {
            ColorSpace::Srgb => v.clone(),
            ColorSpace::SrgbLinear => v
                .iter()
                .map(|&u| level_of_unit(u as f64 / 255.0, space))
                .collect(),
        },
        ColorValues::U16(v) => v
            .iter()
            .map(|&u| match space {
                // SPEC §9's ushort rule, as for PLY files.
                ColorSpace::Srgb => level_of_u16(u),
                ColorSpace::SrgbLinear => level_of_unit(u as f64 / 65535.0, space),
            })
            .collect(),
        ColorValues::F32(v) => {
            if let Some(i) = v.iter().position(|x| x.is_nan()) {
                return Err(Error::invalid(
                    "colors",
                    format!("NaN at index {i}"),
                    "color values must be numbers",
                ));
            }
            v.iter().map(|&x| level_of_unit(x as f64, space)).collect()
        }
    };
    Ok(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// A level as an f32 on the unit scale: v/255 in f32 for sRGB (as the PLY
/// float rule writes it), the decoded linear value rounded to f32 otherwise.
fn unit_float(level: u8, space: ColorSpace) -> f32 {
    match space {
        ColorSpace::Srgb => level as f32 / 255.0,
        ColorSpace::SrgbLinear => srgb_to_linear(level as f64 / 255.0) as f32,
    }
}
