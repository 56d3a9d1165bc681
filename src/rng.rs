//! SplitMix64, the one random generator of colorsmooth (SPEC §5.3).
//!
//! The batch method's visiting order must be reproducible by any
//! implementation, so it is fixed to SplitMix64 + Fisher–Yates; the noise
//! models reuse the same generator so that one seed means one result on
//! every target.

/// The SplitMix64 generator of SPEC §5.3.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate (Box–Muller, libm so every target agrees).
    pub fn next_normal(&mut self) -> f64 {
        let u1 = 1.0 - self.next_f64(); // (0, 1]: log is finite
        let u2 = self.next_f64();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * std::f64::consts::PI * u2)
    }
}

/// The batch visiting order: Fisher–Yates over `0..n` driven by SplitMix64(seed).
pub fn visiting_order(n: usize, seed: u64) -> Vec<u32> {
    shuffled((0..n as u32).collect(), seed)
}

/// `perm` (`0..n`) in the batch visiting order of `seed`: Fisher–Yates
/// driven by SplitMix64(seed), for a caller that allocated it itself.
pub(crate) fn shuffled(mut perm: Vec<u32>, seed: u64) -> Vec<u32> {
    let n = perm.len();
    let mut rng = SplitMix64::new(seed);
    for i in (1..n).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        perm.swap(i, j);
    }
    perm
}
