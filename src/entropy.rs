//! Neighbourhood color entropy (SPEC §4, the paper's eq. 9–10).
//!
//! `H_b = −Σ p log2 p` with `p = n_v/n` is evaluated as `(T(n) − Σ_v T(n_v)) / n`
//! with `T(c) = c·log2 c`, and `Σ_v T(n_v)` is kept up to date as points join
//! and leave, so an entropy costs O(1) however many levels are present and the
//! variation method's 19 shrinking radii cost one pass over the neighbours.
//! Rounding differs from the literal sum by ~1e-13 at most, far inside the
//! 1e-9 margin of "below t"; `log2` is libm's, so every target agrees bit for bit.

use crate::neighbors::Neighborhood;

/// SPEC §4: "H is below t" means `H < t − 1e-9`.
#[inline]
pub fn is_below(h: f64, threshold: f64) -> bool {
    h < threshold - 1e-9
}

/// Per-band level counts of a set of points and their running `Σ T(n_v)`.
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
    fn grow(&mut self) {
        while self.table.len() <= self.n as usize + 1 {
            let c = self.table.len() as f64;
            self.table.push(c * libm::log2(c));
        }
    }

    /// Counts one color.
    #[inline]
    pub fn add(&mut self, c: [u8; 3]) {
        if self.table.len() <= self.n as usize + 1 {
            self.grow();
        }
        for ((counts, sum), &v) in self.counts.iter_mut().zip(&mut self.sums).zip(&c) {
            let k = counts[v as usize] as usize;
            *sum += self.table[k + 1] - self.table[k];
            counts[v as usize] += 1;
        }
        self.n += 1;
    }

    /// Uncounts one color that was added before.
    #[inline]
    pub fn remove(&mut self, c: [u8; 3]) {
        for ((counts, sum), &v) in self.counts.iter_mut().zip(&mut self.sums).zip(&c) {
            let k = counts[v as usize] as usize;
            *sum -= self.table[k] - self.table[k - 1];
            counts[v as usize] -= 1;
        }
        self.n -= 1;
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

    /// Number of points counted.
    pub fn len(&self) -> u32 {
        self.n
    }

    /// True when nothing is counted.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// `H = (H_r + H_g + H_b) / 3` in bits; 0 for an empty set.
    pub fn entropy(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let n = self.n as f64;
        let t = self.table[self.n as usize];
        let band = |sum: f64| ((t - sum) / n).max(0.0);
        ((band(self.sums[0]) + band(self.sums[1])) + band(self.sums[2])) / 3.0
    }
}

/// The entropy of the colors of a neighbourhood; leaves `histogram` empty.
pub fn neighborhood_entropy(
    neighbors: &Neighborhood,
    colors: &[[u8; 3]],
    histogram: &mut Histogram,
) -> f64 {
    for &j in neighbors.indices() {
        histogram.add(colors[j as usize]);
    }
    let h = histogram.entropy();
    histogram.clear_after(neighbors.indices().iter().map(|&j| colors[j as usize]));
    h
}
