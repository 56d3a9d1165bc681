//! Neighbourhood color entropy (SPEC §4, the paper's eq. 9–10).
//!
//! The entropy is written literally, `−Σ p·log2 p` over the levels in
//! increasing order with `p = n_v / n`, so that dyadic cases (a 50/50 split,
//! sixteen equal levels) come out exact; `log2` is libm's on every target so
//! native and wasm agree bit for bit.

use crate::neighbors::Neighbor;

/// SPEC §4: "H is below t" means `H < t − 1e-9`.
#[inline]
pub fn is_below(h: f64, threshold: f64) -> bool {
    h < threshold - 1e-9
}

/// Per-band level counts of a set of points, updated as points join or leave.
#[derive(Clone)]
pub struct Histogram {
    counts: [[u32; 256]; 3],
    n: u32,
}

impl Default for Histogram {
    fn default() -> Self {
        Histogram {
            counts: [[0; 256]; 3],
            n: 0,
        }
    }
}

impl Histogram {
    /// Empties the histogram.
    pub fn clear(&mut self) {
        self.counts = [[0; 256]; 3];
        self.n = 0;
    }

    /// Counts one color.
    #[inline]
    pub fn add(&mut self, c: [u8; 3]) {
        for (counts, &v) in self.counts.iter_mut().zip(&c) {
            counts[v as usize] += 1;
        }
        self.n += 1;
    }

    /// Uncounts one color that was added before.
    #[inline]
    pub fn remove(&mut self, c: [u8; 3]) {
        for (counts, &v) in self.counts.iter_mut().zip(&c) {
            counts[v as usize] -= 1;
        }
        self.n -= 1;
    }

    /// `H = (H_r + H_g + H_b) / 3` in bits; 0 for an empty set.
    pub fn entropy(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let n = self.n as f64;
        let band = |counts: &[u32; 256]| {
            let mut sum = 0.0;
            for &c in counts.iter().filter(|&&c| c > 0) {
                let p = c as f64 / n;
                sum += p * libm::log2(p);
            }
            -sum
        };
        ((band(&self.counts[0]) + band(&self.counts[1])) + band(&self.counts[2])) / 3.0
    }
}

/// The entropy of the colors of a neighbourhood.
pub fn neighborhood_entropy(
    neighbors: &[Neighbor],
    colors: &[[u8; 3]],
    histogram: &mut Histogram,
) -> f64 {
    histogram.clear();
    for n in neighbors {
        histogram.add(colors[n.index as usize]);
    }
    histogram.entropy()
}
