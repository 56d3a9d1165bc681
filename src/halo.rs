//! How far a point's answer reaches (SPEC §10's halo): the one rule that
//! both the tiles of a run within a budget and the lattice's slabs over
//! threads and workers cut by, so that a piece's own points come out as in
//! the whole run.

use crate::lattice::LatticeScale;
use crate::options::{Filter, SmoothOptions};

/// How far from a point, along x, y and z, the points its result depends
/// on may lie: R for the exact filters (the sphere), and for the lattice
/// the larger of R and its reach along that axis for σs at R.
pub fn halo_along(options: &SmoothOptions) -> [f64; 3] {
    let big_r = options.radius;
    match options.filter {
        Filter::Lattice => {
            (LatticeScale::CHOSEN.reach(options.sigma_s_at(big_r))).map(|reach| reach.max(big_r))
        }
        _ => [big_r; 3],
    }
}
