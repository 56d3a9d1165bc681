//! Fixed-radius neighbourhoods S(i, r) of SPEC §2, built once per cloud.
//!
//! `S(i, r) = { j valid : d²(i, j) ≤ r²·(1 + 1e-9) }` with d² in f64 from the
//! f32 coordinates. Two indexes answer the same query behind [`NeighborIndex`]:
//! a uniform grid of sorted cells (the default: fixed-radius queries on
//! surface-like clouds touch few cells, each row trimmed to the sphere's
//! chord, and the neighbours come out in one fixed order, so sums are the
//! same on every target) and kiddo's k-d tree.
//! Both find candidates with a slightly enlarged bound and decide membership
//! with the exact f64 test, so they return the same sets.

use std::borrow::Cow;

use crate::cloud::{check_same_length, is_valid_position};
use crate::error::Result;

mod grid;
mod neighborhood;

use grid::Grid;
pub use neighborhood::{Neighbor, Neighborhood, squared_bound, squared_distance};

thread_local! {
    /// The k-d tree's members of one fold.
    static MEMBERS: std::cell::RefCell<Neighborhood> = std::cell::RefCell::new(Neighborhood::default());
}

/// Which spatial structure answers the queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IndexKind {
    /// Uniform grid of sorted cells (default; faster for fixed radii).
    #[default]
    Grid,
    /// kiddo's immutable k-d tree.
    KdTree,
}

/// A spatial index over the valid points of one cloud.
pub struct NeighborIndex {
    positions: Vec<[f32; 3]>,
    colors: Vec<[u8; 3]>,
    inner: Inner,
}

enum Inner {
    Grid(Grid),
    /// No structure: a query scans every point (for runs that ask none).
    Scan,
    KdTree {
        tree: kiddo::ImmutableKdTree<f32, 3>,
        valid: Vec<u32>,
    },
}

impl NeighborIndex {
    /// Builds the index over the points and their colors (as many colors
    /// as positions, else an error); `radius_hint` is the largest radius
    /// that will be asked (the grid's cells are half of it), ignored by the
    /// k-d tree. Vectors given by value are kept without a copy.
    pub fn build<'a>(
        positions: impl Into<Cow<'a, [[f32; 3]]>>,
        colors: impl Into<Cow<'a, [[u8; 3]]>>,
        kind: IndexKind,
        radius_hint: f64,
    ) -> Result<Self> {
        let (positions, colors) = (positions.into().into_owned(), colors.into().into_owned());
        check_same_length(positions.len(), colors.len())?;
        let inner = match kind {
            IndexKind::Grid => Inner::Grid(Grid::build(&positions, &colors, radius_hint)),
            IndexKind::KdTree => {
                let valid: Vec<u32> = (0..positions.len() as u32)
                    .filter(|&i| is_valid_position(&positions[i as usize]))
                    .collect();
                let points: Vec<[f32; 3]> = valid.iter().map(|&i| positions[i as usize]).collect();
                // kiddo refuses only an empty slice; an empty cloud has no queries.
                let tree = kiddo::ImmutableKdTree::new_from_slice(if points.is_empty() {
                    &[[0.0; 3]]
                } else {
                    &points
                })
                .expect("a non-empty slice always builds");
                Inner::KdTree { tree, valid }
            }
        };
        Ok(NeighborIndex {
            positions,
            colors,
            inner,
        })
    }

    /// The points without a spatial structure, for runs that make no query
    /// (the lattice's original method): a query would scan every point.
    pub fn unindexed<'a>(
        positions: impl Into<Cow<'a, [[f32; 3]]>>,
        colors: impl Into<Cow<'a, [[u8; 3]]>>,
    ) -> Result<Self> {
        // Taken when given, copied side by side when lent.
        fn owned<T: Copy + Default + Send + Sync>(items: Cow<'_, [T]>) -> Vec<T> {
            match items {
                Cow::Owned(items) => items,
                Cow::Borrowed(items) => crate::parallel::copied(items),
            }
        }
        let (positions, colors) = (owned(positions.into()), owned(colors.into()));
        check_same_length(positions.len(), colors.len())?;
        Ok(NeighborIndex {
            positions,
            colors,
            inner: Inner::Scan,
        })
    }

    /// The positions the index was built over.
    pub fn positions(&self) -> &[[f32; 3]] {
        &self.positions
    }

    /// The colors the index was built over.
    pub fn colors(&self) -> &[[u8; 3]] {
        &self.colors
    }

    /// Folds `step(acc, inside, levels)` over S(center, r) and returns its
    /// size; `center` must be a valid point. The grid passes every candidate
    /// of its runs straight from its sorted columns, `inside` 1 for the
    /// members and 0 for the others (a branch-free loop that vectorizes, for
    /// sums that do not care about order); the k-d tree passes its members.
    #[inline]
    pub fn fold_levels<A>(
        &self,
        center: usize,
        r: f64,
        acc: &mut A,
        step: impl Fn(&mut A, u32, [u8; 3]),
    ) -> u32 {
        match &self.inner {
            Inner::Grid(grid) => grid.fold_levels(&self.positions[center], r, acc, step),
            Inner::KdTree { .. } | Inner::Scan => MEMBERS.with_borrow_mut(|members| {
                self.within(center, r, members);
                for &j in members.indices() {
                    step(acc, 1, self.colors[j as usize]);
                }
                members.len() as u32
            }),
        }
    }

    /// The neighbour pairs a run at radius `r` will visit, estimated without
    /// running it (SPEC §9's work budget): per occupied grid cell, its points
    /// times the candidates a query from the cell's centre would test. The
    /// candidates include the points just outside the sphere, so this is the
    /// distance tests the grid will make (about 1.6 members on surfaces).
    /// Cheap: a query from at most 4,096 occupied cells, scaled
    /// to the cloud; the k-d tree is estimated through a grid built for the
    /// purpose.
    pub fn estimated_pairs(&self, r: f64) -> u64 {
        match &self.inner {
            Inner::Grid(grid) => grid.candidate_pairs(r),
            Inner::KdTree { .. } | Inner::Scan => {
                Grid::build(&self.positions, &self.colors, r).candidate_pairs(r)
            }
        }
    }

    /// Fills `out` with S(center, r); `center` must be a valid point.
    pub fn within(&self, center: usize, r: f64, out: &mut Neighborhood) {
        out.clear();
        let p = self.positions[center];
        let bound = squared_bound(r);
        match &self.inner {
            Inner::Grid(grid) => grid.within(&p, r, bound, out),
            Inner::Scan => {
                for n in brute_force_within(&self.positions, center, r) {
                    out.push(n);
                }
            }
            Inner::KdTree { tree, valid } => {
                if valid.is_empty() {
                    return;
                }
                // Enlarged f32 bound for candidates; the f64 test decides.
                let coarse = (bound * (1.0 + 1e-5)) as f32;
                tree.query(&p)
                    .within::<kiddo::SquaredEuclidean<f32>>(coarse)
                    .unsorted()
                    .visit(|item| {
                        let index = valid[item.item as usize];
                        let d2 = squared_distance(&p, &self.positions[index as usize]);
                        if d2 <= bound {
                            out.push(Neighbor { index, d2 });
                        }
                    });
            }
        }
    }
}

/// S(center, r) by scanning every point: the reference the indexes are tested against.
pub fn brute_force_within(positions: &[[f32; 3]], center: usize, r: f64) -> Vec<Neighbor> {
    let p = positions[center];
    let bound = squared_bound(r);
    (0..positions.len())
        .filter(|&j| is_valid_position(&positions[j]))
        .map(|j| Neighbor {
            index: j as u32,
            d2: squared_distance(&p, &positions[j]),
        })
        .filter(|n| n.d2 <= bound)
        .collect()
}

#[cfg(test)]
mod tests;
