//! Neighbourhood color entropy (SPEC §4, the paper's eq. 9–10).
//!
//! `H_b = −Σ p log2 p` with `p = n_v/n` is evaluated as `(T(n) − Σ_v T(n_v)) / n`
//! with `T(c) = c·log2 c`, and `Σ_v T(n_v)` is kept up to date as points join,
//! so an entropy costs O(1) however many levels are present and the variation
//! method's 20 radii cost one pass over the neighbours (shell by shell, from
//! the inside out).
//! A set seen once (discrimination, the entropy view) is counted first and
//! summed over its levels after ([`Histogram::entropy_of`]).
//! Rounding differs from the literal sum by ~1e-13 at most, far inside the
//! 1e-9 margin of "below t"; `log2` is libm's, so every target agrees bit for bit.

use crate::neighbors::Neighborhood;

/// SPEC §4: "H is below t" means `H < t − 1e-9`.
#[inline]
pub fn is_below(h: f64, threshold: f64) -> bool {
    h < threshold - 1e-9
}

/// Per-band level counts of a growing set of points and their running
/// `Σ T(n_v)`.
#[derive(Clone)]
pub struct Histogram {
    counts: [[u32; 256]; 3],
    n: u32,
    sums: [f64; 3],
    /// `T(c) = c·log2 c` for c = 0, 1, …, grown on demand.
    table: Vec<f64>,
}

impl Default for Histogram {
    fn default() -> Self {
        Histogram {
            counts: [[0; 256]; 3],
            n: 0,
            sums: [0.0; 3],
            table: vec![0.0, 0.0],
        }
    }
}

impl Histogram {
    /// Extends `table` to cover counts up to `n`.
    fn grow_to(&mut self, n: usize) {
        while self.table.len() <= n {
            let c = self.table.len() as f64;
            self.table.push(c * libm::log2(c));
        }
    }

    /// Counts one color.
    #[inline(always)]
    pub fn add(&mut self, c: [u8; 3]) {
        if self.table.len() <= self.n as usize + 1 {
            self.grow_to(self.n as usize + 1);
        }
        for ((counts, sum), &v) in self.counts.iter_mut().zip(&mut self.sums).zip(&c) {
            let k = counts[v as usize] as usize;
            *sum += self.table[k + 1] - self.table[k];
            counts[v as usize] += 1;
        }
        self.n += 1;
    }

    /// Removes every color still counted (the caller lists them) and resets
    /// the sums exactly, so the next set starts from a clean zero.
    pub fn clear_after(&mut self, counted: impl IntoIterator<Item = [u8; 3]>) {
        for c in counted {
            for (counts, &v) in self.counts.iter_mut().zip(&c) {
                counts[v as usize] -= 1;
            }
        }
        self.n = 0;
        self.sums = [0.0; 3];
    }

    /// `H = (H_r + H_g + H_b) / 3` in bits; 0 for an empty set.
    pub fn entropy(&self) -> f64 {
        self.entropy_from(self.n, self.sums)
    }

    fn entropy_from(&self, n: u32, sums: [f64; 3]) -> f64 {
        if n == 0 {
            return 0.0;
        }
        let t = self.table[n as usize];
        let band = |sum: f64| ((t - sum) / n as f64).max(0.0);
        ((band(sums[0]) + band(sums[1])) + band(sums[2])) / 3.0
    }

    /// The entropy of a set of colors seen once (the histogram must be
    /// empty), without the running sums: count them all, then one more pass
    /// adds `T(n_v)` at each level's first appearance and zeroes its count
    /// (later ones add `T(0)` = 0), which leaves the histogram empty again.
    /// Branch-free, with no chain of dependent additions per member.
    pub fn entropy_of<I>(&mut self, colors: I) -> f64
    where
        I: Iterator<Item = [u8; 3]> + Clone,
    {
        let mut n = 0u32;
        for c in colors.clone() {
            for (counts, &v) in self.counts.iter_mut().zip(&c) {
                counts[v as usize] += 1;
            }
            n += 1;
        }
        self.grow_to(n as usize);
        let mut sums = [0.0f64; 3];
        for c in colors {
            for ((counts, sum), &v) in self.counts.iter_mut().zip(&mut sums).zip(&c) {
                *sum += self.table[counts[v as usize] as usize];
                counts[v as usize] = 0;
            }
        }
        self.entropy_from(n, sums)
    }
}

/// The entropy of the colors of a neighbourhood; leaves `histogram` empty.
pub fn neighborhood_entropy(
    neighbors: &Neighborhood,
    colors: &[[u8; 3]],
    histogram: &mut Histogram,
) -> f64 {
    histogram.entropy_of(neighbors.indices().iter().map(|&j| colors[j as usize]))
}
