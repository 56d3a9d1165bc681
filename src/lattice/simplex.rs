//! The lattice's geometry: a point's feature lifted onto the hyperplane,
//! the simplex around it and its barycentric weights, and how far a value
//! can travel along each feature (the slabs' halo).

/// Where one point sits in the lattice: the remainder-0 point its simplex
/// starts from, the ranks that order the simplex's vertices, and the
/// point's barycentric weight on each vertex.
#[derive(Clone, Copy)]
pub(super) struct Simplex<const D1: usize> {
    pub(super) origin: [i32; D1],
    pub(super) rank: [i32; D1],
    pub(super) weights: [f32; D1],
}

impl<const D1: usize> Simplex<D1> {
    /// Vertex r's key (its first d coordinates; the last is implied): the
    /// origin plus the canonical simplex's r-th vertex, ordered by rank.
    pub(super) fn keys<const D: usize>(&self) -> [[i32; D]; D1] {
        let d = D as i32;
        std::array::from_fn(|r| {
            let r = r as i32;
            std::array::from_fn(|k| {
                self.origin[k]
                    + if self.rank[k] <= d - r {
                        r
                    } else {
                        r - (d + 1)
                    }
            })
        })
    }

    /// The lattice direction from vertex r to vertex r + 1: the coordinate
    /// of rank d − r loses d, every other gains 1 (the blur's steps).
    pub(super) fn directions(&self) -> [usize; D1] {
        let mut by_rank = [0usize; D1];
        for (k, &rank) in self.rank.iter().enumerate() {
            by_rank[rank as usize] = k;
        }
        std::array::from_fn(|r| by_rank[D1 - 1 - r])
    }
}

/// How far apart along feature `feature` (0-based: x, y, z first), in
/// sigmas, two points can be and still affect each other's output, in a
/// lattice of any dimension; a little more, for f32 rounding. `elevate`
/// maps feature i + 1 onto the unit column w = (1, …, 1, −(i + 1), 0, …) /
/// √((i + 1)(i + 2)) (i + 1 ones), scaled by `deviation`, so the feature's
/// difference between two points is w · (the difference of their elevated
/// positions) / deviation. A point lies in its simplex, whose vertices
/// differ by (d + 1) 1_S − |S| 1 for subsets S: along w it is at most
/// (d + 1) ‖w‖₁ / 2 from each vertex it splats onto or slices from. The
/// d + 1 blur passes move a value at most one step ±((d + 1) e_j − 1) along
/// each direction j: at most (d + 1) ‖w‖₁ along w. In all 2 (d + 1) ‖w‖₁,
/// and deviation = (d + 1) √(2/3): 2 ‖w‖₁ / √(2/3), whatever d is — 3.46 σ
/// for x, 4.00 for y, 4.24 for z; features scaled by α reach 1/α as far
/// ([`LatticeScale::reach`](super::LatticeScale::reach)). (The vertices a blur path passes through
/// exist, in the whole lattice, through points within the same bound.)
pub(crate) fn reach_along_in_sigmas(feature: usize) -> f64 {
    let i = (feature + 1) as f64;
    let l1 = 2.0 * i / (i * (i + 1.0)).sqrt();
    2.0 * l1 / (2.0f64 / 3.0).sqrt() * 1.01
}

/// A feature vector lifted onto the lattice's hyperplane (d + 1
/// coordinates summing to 0).
pub(super) fn elevate<const D: usize, const D1: usize>(feature: &[f32; D]) -> [f32; D1] {
    // The blur's [1 2 1] passes make a Gaussian of deviation √(2/3)(d+1) in
    // lattice units: features in sigmas (times α, `LatticeScale`) are
    // scaled to it.
    let deviation = D1 as f32 * (2.0f32 / 3.0).sqrt();
    let mut elevated = [0.0f32; D1];
    let mut sum = 0.0f32;
    for i in (1..=D).rev() {
        let scaled = feature[i - 1] * deviation / ((i * (i + 1)) as f32).sqrt();
        elevated[i] = sum - i as f32 * scaled;
        sum += scaled;
    }
    elevated[0] = sum;
    elevated
}

/// Lifts a feature vector onto the lattice's hyperplane and finds the
/// simplex around it (the reference algorithm of Adams et al., in f32).
pub(super) fn embed<const D: usize, const D1: usize>(feature: &[f32; D]) -> Simplex<D1> {
    let d = D as i32;
    let elevated = elevate::<D, D1>(feature);

    // The nearest remainder-0 lattice point, then the simplex's ordering.
    let down = 1.0 / (d + 1) as f32;
    let mut greedy = [0i32; D1];
    let mut excess = 0i32;
    for i in 0..D1 {
        let rounded = round_half_away(elevated[i] * down);
        greedy[i] = rounded * (d + 1);
        excess += rounded;
    }
    let mut rank = [0i32; D1];
    for i in 0..D {
        let di = elevated[i] - greedy[i] as f32;
        for j in i + 1..D1 {
            let before = (di < elevated[j] - greedy[j] as f32) as i32;
            rank[i] += before;
            rank[j] += 1 - before;
        }
    }
    // Back onto the hyperplane (coordinates summing to 0): with excess > 0
    // the coordinates of the `excess` highest ranks wrap down by d + 1,
    // with excess < 0 the lowest wrap up (in arithmetic, not branches: the
    // excess and the ranks vary from point to point).
    for i in 0..D1 {
        let falls = excess > 0 && rank[i] >= d + 1 - excess;
        let rises = excess < 0 && rank[i] < -excess;
        let wrap = (d + 1) * (i32::from(rises) - i32::from(falls));
        greedy[i] += wrap;
        rank[i] += excess + wrap;
    }

    // d + 2 of them (the last folds into the first); d ≤ 6.
    let mut barycentric = [0.0f32; 8];
    for i in 0..D1 {
        let delta = (elevated[i] - greedy[i] as f32) * down;
        barycentric[(d - rank[i]) as usize] += delta;
        barycentric[(d + 1 - rank[i]) as usize] -= delta;
    }
    barycentric[0] += 1.0 + barycentric[D1];

    Simplex {
        origin: greedy,
        rank,
        weights: std::array::from_fn(|r| barycentric[r]),
    }
}

/// `x.round() as i32` (halves away from zero, saturating) without the
/// library call that `round` is on baseline x86-64 and wasm, nor a branch:
/// the fraction x − trunc(x) is exact in f32, and every point's embedding
/// calls it d + 1 times.
pub(super) fn round_half_away(x: f32) -> i32 {
    let whole = x as i32;
    let fraction = x - whole as f32;
    let (up, down) = (fraction >= 0.5, fraction <= -0.5);
    whole
        .saturating_add(i32::from(up))
        .saturating_sub(i32::from(down))
}
