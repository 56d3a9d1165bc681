//! The one colormap of colorsmooth's pictures — the CLI's, the lab's and
//! the page's (through the package) — so that every picture of the same
//! entropy or radius has the same colors.

/// A viridis-like color for t in [0, 1]; gray for NaN.
pub fn viridis(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    if t.is_nan() {
        return [70, 70, 78];
    }
    let x = t.clamp(0.0, 1.0) * 4.0;
    let k = (x as usize).min(3);
    let f = x - k as f64;
    std::array::from_fn(|b| (STOPS[k][b] + (STOPS[k + 1][b] - STOPS[k][b]) * f).round() as u8)
}
