//! The whole-file decisions — the local origin (SPEC §9; for LAS, LAZ and
//! COPC ⌊the header's minimum⌋, §11) and the color convention (§9, over
//! all of a file's points) — that a tiled run makes once and keeps for
//! every tile (§10).

use crate::color_space::WideLevels;

/// What SPEC §9 decides from a whole file, of any format, and §10 keeps
/// for every tile: the local origin and the color convention.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FileDecisions {
    /// ⌊minimum⌋ of each scaled coordinate.
    pub origin: [f64; 3],
    /// How the RGB values hold levels.
    pub color_levels: WideLevels,
}

/// SPEC §9's local origin, ⌊min⌋ of the finite values of each axis (0 on
/// an axis without one), taken over points as they come.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LocalOrigin([f64; 3]);

impl Default for LocalOrigin {
    fn default() -> Self {
        LocalOrigin([f64::INFINITY; 3])
    }
}

impl LocalOrigin {
    pub(crate) fn add(&mut self, coordinates: [f64; 3]) {
        for (min, v) in self.0.iter_mut().zip(coordinates) {
            if v.is_finite() {
                *min = min.min(v);
            }
        }
    }

    pub(crate) fn origin(&self) -> [f64; 3] {
        self.0
            .map(|min| if min.is_finite() { min.floor() } else { 0.0 })
    }
}
