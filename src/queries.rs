//! Per-point neighbourhood queries: the entropy of S(i, r) and the filter's
//! new color over it, for any point and any radius up to the one the index
//! was built for. What a study needs to run a method another way than
//! [`smooth`](crate::smooth) does — the variation method read literally, a
//! query per radius, say — without the core's index and kernels.
//!
//! ```
//! use colorsmooth::{Filter, Method, NeighborhoodQueries, PointCloud, SmoothOptions};
//!
//! let cloud = PointCloud::new(
//!     vec![[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.5, 0.0, 0.0]],
//!     vec![[10, 10, 10], [30, 30, 30], [200, 200, 200]],
//! )?;
//! let options = SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.05);
//! let queries = NeighborhoodQueries::new(&cloud, &options)?;
//! let mut cursor = queries.cursor();
//! // Point 0 sees itself and point 1: two colors, one bit.
//! assert_eq!(cursor.entropy_within(0, 0.05), 1.0);
//! assert_eq!(cursor.filtered(), Some([20, 20, 20]));
//! # Ok::<(), colorsmooth::Error>(())
//! ```

use crate::cloud::PointCloud;
use crate::entropy::{Histogram, neighborhood_entropy};
use crate::error::Result;
use crate::filter::{Kernel, Scratch};
use crate::neighbors::{IndexKind, NeighborIndex, Neighborhood};
use crate::options::SmoothOptions;

/// A cloud indexed for queries up to `options.radius`, with `options`' filter.
pub struct NeighborhoodQueries<'a> {
    index: NeighborIndex,
    kernel: Kernel,
    colors: &'a [[u8; 3]],
}

impl<'a> NeighborhoodQueries<'a> {
    /// Indexes `cloud` (the default index) for radii up to `options.radius`.
    pub fn new(cloud: &'a PointCloud, options: &SmoothOptions) -> Result<Self> {
        options.validate()?;
        let index = NeighborIndex::build(
            &cloud.positions[..],
            &cloud.colors[..],
            IndexKind::default(),
            options.radius,
        )?;
        Ok(NeighborhoodQueries {
            index,
            kernel: Kernel::new(options),
            colors: &cloud.colors,
        })
    }

    /// A cursor with its own buffers: one per thread.
    pub fn cursor(&self) -> QueryCursor<'_, 'a> {
        QueryCursor {
            queries: self,
            neighbors: Neighborhood::default(),
            histogram: Histogram::default(),
            scratch: Scratch::default(),
            gathered: None,
        }
    }
}

/// Queries one point at a time, reusing its buffers (no allocation per query).
pub struct QueryCursor<'q, 'a> {
    queries: &'q NeighborhoodQueries<'a>,
    neighbors: Neighborhood,
    histogram: Histogram,
    scratch: Scratch,
    /// The point and radius of the neighbourhood last gathered.
    gathered: Option<(usize, f64)>,
}

impl QueryCursor<'_, '_> {
    /// Gathers S(i, r) — the valid points within `radius` of point `i`,
    /// itself included (SPEC §2) — and returns its entropy in bits (§4).
    pub fn entropy_within(&mut self, i: usize, radius: f64) -> f64 {
        self.queries.index.within(i, radius, &mut self.neighbors);
        self.gathered = Some((i, radius));
        neighborhood_entropy(&self.neighbors, self.queries.colors, &mut self.histogram)
    }

    /// The filter's new color of the point last gathered, over its
    /// neighbourhood (§3); `None` before the first gathering.
    pub fn filtered(&mut self) -> Option<[u8; 3]> {
        let (i, radius) = self.gathered?;
        let colors = self.queries.colors;
        let kernel = &self.queries.kernel;
        Some(kernel.apply(
            colors[i],
            &self.neighbors,
            colors,
            radius,
            &mut self.scratch,
        ))
    }
}
