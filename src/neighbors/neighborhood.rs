//! A neighbourhood's members and SPEC §2's distance and bound, which every
//! index and the brute-force reference share.

use std::ops::Range;

/// One member of a neighbourhood: its point index and squared distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbor {
    /// Index of the point in the cloud.
    pub index: u32,
    /// Squared distance to the query point (f64 from the f32 coordinates).
    pub d2: f64,
}

/// A neighbourhood as two columns, members in the index's order: the point
/// indices and the squared distances (kept apart so the weight and sum loops
/// read contiguous values, and the grid's scan can append branch-free).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Neighborhood {
    index: Vec<u32>,
    d2: Vec<f64>,
}

impl Neighborhood {
    /// Number of members.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// Removes every member.
    pub fn clear(&mut self) {
        self.index.clear();
        self.d2.clear();
    }

    /// Appends a member.
    pub fn push(&mut self, n: Neighbor) {
        self.index.push(n.index);
        self.d2.push(n.d2);
    }

    /// The members' point indices.
    pub fn indices(&self) -> &[u32] {
        &self.index
    }

    /// The members' squared distances.
    pub fn squared_distances(&self) -> &[f64] {
        &self.d2
    }

    /// The members in order.
    pub fn iter(&self) -> impl Iterator<Item = Neighbor> + '_ {
        self.index
            .iter()
            .zip(&self.d2)
            .map(|(&index, &d2)| Neighbor { index, d2 })
    }

    /// Appends the points of the `runs` of sorted columns whose squared
    /// distance from `q` is within `bound`, in order: every candidate is
    /// written and only members advance the end, since membership along a
    /// run is too irregular for the branch predictor.
    pub(super) fn extend_within(
        &mut self,
        q: [f64; 3],
        (xs, ys, zs): (&[f64], &[f64], &[f64]),
        order: &[u32],
        runs: &[Range<u32>],
        bound: f64,
    ) {
        let start = self.len();
        let candidates: usize = runs.iter().map(|r| r.len()).sum();
        self.index.resize(start + candidates, 0);
        self.d2.resize(start + candidates, 0.0);
        let (slots, distances) = (&mut self.index[start..], &mut self.d2[start..]);
        let mut end = 0;
        for run in runs {
            let run = run.start as usize..run.end as usize;
            let points = xs[run.clone()]
                .iter()
                .zip(&ys[run.clone()])
                .zip(&zs[run.clone()]);
            for (((x, y), z), &i) in points.zip(&order[run]) {
                let (dx, dy, dz) = (x - q[0], y - q[1], z - q[2]);
                let d2 = (dx * dx + dy * dy) + dz * dz;
                slots[end] = i;
                distances[end] = d2;
                end += (d2 <= bound) as usize;
            }
        }
        self.index.truncate(start + end);
        self.d2.truncate(start + end);
    }
}

impl Extend<Neighbor> for Neighborhood {
    fn extend<T: IntoIterator<Item = Neighbor>>(&mut self, members: T) {
        for n in members {
            self.push(n);
        }
    }
}

/// The inclusive squared bound of SPEC §2 for radius `r`.
#[inline]
pub fn squared_bound(r: f64) -> f64 {
    r * r * (1.0 + 1e-9)
}

/// Squared distance as SPEC §2 and the reference compute it.
#[inline]
pub fn squared_distance(a: &[f32; 3], b: &[f32; 3]) -> f64 {
    let dx = a[0] as f64 - b[0] as f64;
    let dy = a[1] as f64 - b[1] as f64;
    let dz = a[2] as f64 - b[2] as f64;
    (dx * dx + dy * dy) + dz * dz
}
