//! Hand-computed cases for every formula of SPEC.md, on clouds of 3–6 points.

use colorsmooth::{
    ColorRange, Error, Filter, Method, PointCloud, SmoothOptions, SplitMix64, quality, smooth,
    visiting_order,
};

use crate::support::line;

fn run(cloud: &PointCloud, options: SmoothOptions) -> colorsmooth::SmoothOutput {
    smooth(cloud, &options).unwrap()
}

fn reds(out: &colorsmooth::SmoothOutput) -> Vec<u8> {
    out.colors.iter().map(|c| c[0]).collect()
}

#[test]
fn mean_over_a_line_rounds_half_away_from_zero() {
    // x = 0, 0.5, 1 with r = 0.5: ends see two points, the middle three.
    // (10 + 21) / 2 = 15.5 -> 16;  (10 + 21 + 40) / 3 = 23.67 -> 24;  (21 + 40) / 2 = 30.5 -> 31.
    let cloud = line(&[0.0, 0.5, 1.0], &[10, 21, 40]);
    let out = run(
        &cloud,
        SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.5),
    );
    assert_eq!(reds(&out), vec![16, 24, 31]);
    assert_eq!(out.smoothed, vec![true; 3]);
    assert_eq!(out.radius, vec![0.5; 3]);
    assert!(out.entropy.iter().all(|h| h.is_nan()));
}

#[test]
fn a_point_at_exactly_r_is_inside_and_one_just_outside_the_margin_is_not() {
    // d = 0.5 exactly (representable), and the next f32 after 0.5: d² = 0.25·(1 + 2.4e-7).
    let after_half = f32::from_bits(0.5f32.to_bits() + 1);
    let cloud = line(&[0.0, 0.5, -after_half], &[0, 100, 200]);
    let out = run(
        &cloud,
        SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.5),
    );
    // Point 0 sees itself and x = 0.5 only: (0 + 100) / 2 = 50.
    assert_eq!(out.colors[0], [50; 3]);
    // Radii a hair below 0.5: within the 1e-9 margin the boundary point stays in, beyond it it leaves.
    let inside = run(
        &cloud,
        SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.5 * (1.0 - 1e-10)),
    );
    assert_eq!(inside.colors[0], [50; 3]);
    let outside = run(
        &cloud,
        SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.5 * (1.0 - 1e-9)),
    );
    assert_eq!(outside.colors[0], [0; 3]);
}

#[test]
fn gaussian_weights_by_distance() {
    // σs = r = 0.5, d² = 0.25: w = exp(−0.25 / 0.5) = exp(−0.5) = 0.60653.
    // (100 + 200·0.60653) / 1.60653 = 137.754 -> 138 at x = 0; symmetric 162.246 -> 162 at x = 0.5.
    let cloud = line(&[0.0, 0.5], &[100, 200]);
    let out = run(
        &cloud,
        SmoothOptions::new(Filter::Gaussian, Method::Original).with_radius(0.5),
    );
    assert_eq!(reds(&out), vec![138, 162]);
    // An explicit σs = 0.25: w = exp(−0.25 / 0.125) = exp(−2) = 0.135335; (100 + 27.067) / 1.135335 = 111.92 -> 112.
    let narrow = run(
        &cloud,
        SmoothOptions::new(Filter::Gaussian, Method::Original)
            .with_radius(0.5)
            .with_sigma_s(0.25),
    );
    assert_eq!(reds(&narrow), vec![112, 188]);
}

#[test]
fn bilateral_per_band_and_rgb() {
    // Two points at the same place: spatial weight 1. σc = 10, 2σc² = 200.
    // red: |Δ| = 10, w = exp(−100/200) = 0.60653: (100 + 110·0.60653)/1.60653 = 103.775 -> 104.
    // green: Δ = 0, w = 1: (100 + 100)/2 = 100.  blue: Δ = 50, w = exp(−12.5) = 3.7e-6: 100.0002 -> 100.
    let cloud = PointCloud::new(
        vec![[0.0; 3], [0.0; 3]],
        vec![[100, 100, 100], [110, 100, 150]],
    )
    .unwrap();
    let band = run(
        &cloud,
        SmoothOptions::new(Filter::Bilateral, Method::Original)
            .with_radius(0.1)
            .with_sigma_c(10.0),
    );
    assert_eq!(band.colors[0], [104, 100, 100]);
    // Seen from the second point: red (110 + 100·0.60653)/1.60653 = 106.225 -> 106; blue 149.9998 -> 150.
    assert_eq!(band.colors[1], [106, 100, 150]);
    // rgb: |Δ|² = 100 + 0 + 2500, one weight exp(−13) = 2.26e-6 for all bands: each point keeps its color.
    let rgb = run(
        &cloud,
        SmoothOptions::new(Filter::Bilateral, Method::Original)
            .with_radius(0.1)
            .with_sigma_c(10.0)
            .with_range(ColorRange::Rgb),
    );
    assert_eq!(rgb.colors, vec![[100, 100, 100], [110, 100, 150]]);
    // With σc = 100 (2σc² = 20000): w = exp(−0.13) = 0.878095; red (100 + 110·0.878)/1.878 = 104.675 -> 105,
    // blue (100 + 150·0.878)/1.878 = 123.376 -> 123.
    let wide = run(
        &cloud,
        SmoothOptions::new(Filter::Bilateral, Method::Original)
            .with_radius(0.1)
            .with_sigma_c(100.0)
            .with_range(ColorRange::Rgb),
    );
    assert_eq!(wide.colors[0], [105, 100, 123]);
}

#[test]
fn median_is_the_lower_median() {
    // Four points together: red 5, 1, 9, 3 -> sorted 1 3 5 9, index ⌊3/2⌋ = 1 -> 3.
    let cloud = PointCloud::new(
        vec![[0.0; 3]; 4],
        vec![[5, 200, 0], [1, 100, 0], [9, 0, 255], [3, 50, 255]],
    )
    .unwrap();
    let out = run(
        &cloud,
        SmoothOptions::new(Filter::Median, Method::Original).with_radius(0.01),
    );
    // green 0 50 100 200 -> 50; blue 0 0 255 255 -> 0.
    assert_eq!(out.colors, vec![[3, 50, 0]; 4]);
}

#[test]
fn an_entropy_exactly_at_the_threshold_is_not_below() {
    // Two colors differing in every band: each band a 50/50 split, H = 1 exactly.
    let cloud = line(&[0.0, 0.1], &[0, 255]);
    let at = run(
        &cloud,
        SmoothOptions::new(Filter::Mean, Method::Discrimination)
            .with_radius(0.5)
            .with_threshold(1.0),
    );
    assert_eq!(at.entropy, vec![1.0, 1.0]);
    assert_eq!(at.smoothed, vec![false, false]);
    assert_eq!(reds(&at), vec![0, 255]);
    let above = run(
        &cloud,
        SmoothOptions::new(Filter::Mean, Method::Discrimination)
            .with_radius(0.5)
            .with_threshold(1.0000001),
    );
    assert_eq!(above.smoothed, vec![true, true]);
    assert_eq!(reds(&above), vec![128, 128]); // 127.5 rounds away from zero
}

#[test]
fn entropy_of_three_levels_is_log2_3() {
    let cloud = line(&[0.0, 0.1, 0.2], &[1, 2, 3]);
    let out = run(
        &cloud,
        SmoothOptions::new(Filter::Mean, Method::Discrimination)
            .with_radius(1.0)
            .with_threshold(8.0),
    );
    for h in out.entropy {
        assert!((h - 3f64.log2()).abs() < 1e-15, "{h}");
    }
}

#[test]
fn invalid_points_pass_through_every_filter_and_method() {
    let positions = vec![
        [0.0, 0.0, 0.0],
        [f32::NAN, 0.0, 0.0],
        [0.01, 0.0, 0.0],
        [0.0, f32::INFINITY, 0.0],
    ];
    let colors = vec![[10, 20, 30], [7, 8, 9], [50, 60, 70], [1, 2, 3]];
    let cloud = PointCloud::new(positions, colors).unwrap();
    for &filter in Filter::ALL {
        for &method in Method::ALL {
            let out = run(
                &cloud,
                SmoothOptions::new(filter, method)
                    .with_radius(0.1)
                    .with_threshold(8.0),
            );
            assert_eq!(out.colors[1], [7, 8, 9], "{filter} {method}");
            assert_eq!(out.colors[3], [1, 2, 3], "{filter} {method}");
            assert_eq!((out.smoothed[1], out.radius[1]), (false, 0.0));
            assert!(out.entropy[1].is_nan() && out.entropy[3].is_nan());
            assert!(out.smoothed[0] && out.smoothed[2], "{filter} {method}");
            assert_eq!(out.stats.valid, 2);
        }
    }
}

#[test]
fn splitmix64_and_the_batch_order_match_spec() {
    let mut rng = SplitMix64::new(0);
    assert_eq!(
        [rng.next_u64(), rng.next_u64(), rng.next_u64()],
        [0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, 0x06c45d188009454f]
    );
    assert_eq!(visiting_order(5, 0), vec![2, 3, 1, 4, 0]);
    // N = 3: j = 0xe220… % 3 = 1 swaps 2↔1, then j = 0x6e78… % 2 = 0 swaps 1↔0.
    assert_eq!(visiting_order(3, 0), vec![2, 0, 1]);
}

/// A at 0 (gray 10), B at 0.5 (20), C at 0.97 (255); R = 1, mean filter, t = 1.5.
fn walk_cloud() -> PointCloud {
    line(&[0.0, 0.5, 0.97], &[10, 20, 255])
}

#[test]
fn variation_radius_walked_by_hand() {
    // r_k = 1·(20 − k)/20. Every point sees all three at R (three levels, H = log2 3 = 1.585 ≥ 1.5).
    // A: at r_1 = 0.95 C (0.97) leaves: {10, 20}, H = 1 < 1.5 -> r* = 0.95, mean 15.
    // B: A (0.5) and C (0.47) stay until r_11 = 0.45: {20}, H = 0 -> r* = 0.45, color 20.
    // C: at r_1 = 0.95 A leaves: {20, 255}, H = 1 -> r* = 0.95, mean 137.5 -> 138.
    let out = run(
        &walk_cloud(),
        SmoothOptions::new(Filter::Mean, Method::Variation)
            .with_radius(1.0)
            .with_threshold(1.5),
    );
    assert_eq!(out.radius, vec![0.95, 0.45, 0.95]);
    assert_eq!(out.entropy, vec![1.0, 0.0, 1.0]);
    assert_eq!(reds(&out), vec![15, 20, 138]);
}

#[test]
fn variation_falls_back_to_r19_when_no_radius_is_uniform_enough() {
    // Two points 1e-3 apart, H = 1 at every radius, t = 0.5: r* = r_19 = R/20 = 0.05, still holding both.
    let cloud = line(&[0.0, 0.001], &[0, 255]);
    let out = run(
        &cloud,
        SmoothOptions::new(Filter::Mean, Method::Variation)
            .with_radius(1.0)
            .with_threshold(0.5),
    );
    assert_eq!(out.radius, vec![0.05, 0.05]);
    assert_eq!(out.entropy, vec![1.0, 1.0]);
    assert_eq!(reds(&out), vec![128, 128]);
}

#[test]
fn batch_patch_walked_by_hand() {
    // Order [2, 0, 1]. Seed C: r* = 0.95 ≥ R/2 so R_proc = 0.5: patch {B (0.47), C}, both at r = 0.95:
    // C over {B, C} = 137.5 -> 138; B over {A, B, C} = 285/3 = 95. Seed A: r* = 0.95, patch {A} (B visited):
    // A over {A, B} = 15. Entropies: each patch gets its seed's H at r* (1 for both seeds).
    let out = run(
        &walk_cloud(),
        SmoothOptions::new(Filter::Mean, Method::Batch)
            .with_radius(1.0)
            .with_threshold(1.5),
    );
    assert_eq!(reds(&out), vec![15, 95, 138]);
    assert_eq!(out.radius, vec![0.95; 3]);
    assert_eq!(out.entropy, vec![1.0; 3]);
    assert_eq!(out.stats.seeds, Some(2));
}

#[test]
fn batch_seed_with_small_radius_claims_a_wider_patch() {
    // Seed 1 first ([1, …] for some seed): r*(B) = 0.45 < R/2, R_proc = 1 − 0.45 = 0.55 takes all three,
    // each smoothed alone (0.45 holds only itself): colors unchanged, H = 0 everywhere.
    let seed = (0..1000u64)
        .find(|&s| visiting_order(3, s)[0] == 1)
        .unwrap();
    let out = run(
        &walk_cloud(),
        SmoothOptions::new(Filter::Mean, Method::Batch)
            .with_radius(1.0)
            .with_threshold(1.5)
            .with_seed(seed),
    );
    assert_eq!(reds(&out), vec![10, 20, 255]);
    assert_eq!(out.radius, vec![0.45; 3]);
    assert_eq!(out.entropy, vec![0.0; 3]);
    assert_eq!(out.stats.seeds, Some(1));
}

#[test]
fn uqi_by_hand() {
    // Reference red 1 2 3, other 2 4 6 (green and blue equal to red):
    // means 2 and 4, variances 1 and 4, covariance 2: Q = 4·2·2·4 / ((1 + 4)(4 + 16)) = 64/100 = 0.64.
    // MSE = (1 + 4 + 9)/3 = 14/3 on each band, pooled 14/3; PSNR = 10·log10(65025·3/14).
    let a = line(&[0.0, 1.0, 2.0], &[1, 2, 3]);
    let b = line(&[0.0, 1.0, 2.0], &[2, 4, 6]);
    let q = quality(&a, &b).unwrap();
    assert!(
        (q.uqi - 0.64).abs() < 1e-15 && q.bands.iter().all(|&v| (v - 0.64).abs() < 1e-15),
        "{q:?}"
    );
    assert!((q.mse - 14.0 / 3.0).abs() < 1e-12);
    assert!((q.psnr - 10.0 * (65025.0 * 3.0 / 14.0f64).log10()).abs() < 1e-12);
    assert_eq!(q.n, 3);
}

#[test]
fn uqi_with_a_zero_denominator() {
    // Constant identical bands: Q = 1; constant but different: Q = 0; MSE 0 -> PSNR infinite.
    let a = line(&[0.0, 1.0], &[7, 7]);
    let q = quality(&a, &a).unwrap();
    assert_eq!((q.uqi, q.mse, q.psnr), (1.0, 0.0, f64::INFINITY));
    let b = line(&[0.0, 1.0], &[9, 9]);
    assert_eq!(quality(&a, &b).unwrap().bands, [0.0; 3]);
    // All zeros on both sides: the means vanish too, still identical.
    let z = line(&[0.0, 1.0], &[0, 0]);
    assert_eq!(quality(&z, &z).unwrap().uqi, 1.0);
}

#[test]
fn uqi_needs_two_common_valid_points_and_equal_sizes() {
    let a = line(&[0.0, f32::NAN, 2.0], &[1, 2, 3]);
    let b = line(&[0.0, 1.0, f32::NAN], &[1, 2, 3]);
    assert_eq!(quality(&a, &b), Err(Error::TooFewPoints { valid: 1 }));
    let c = line(&[0.0, 1.0], &[1, 2]);
    assert!(matches!(quality(&a, &c), Err(Error::LengthMismatch { .. })));
}

#[test]
fn bad_parameters_name_themselves() {
    let cloud = line(&[0.0, 1.0], &[1, 2]);
    let cases: Vec<(SmoothOptions, &str)> = vec![
        (SmoothOptions::default().with_radius(0.0), "radius"),
        (SmoothOptions::default().with_radius(-1.0), "radius"),
        (SmoothOptions::default().with_radius(f64::NAN), "radius"),
        (
            SmoothOptions::default().with_radius(f64::INFINITY),
            "radius",
        ),
        (SmoothOptions::default().with_sigma_s(0.0), "sigma_s"),
        (SmoothOptions::default().with_sigma_c(-5.0), "sigma_c"),
        (
            SmoothOptions::new(Filter::Mean, Method::Original).with_threshold(8.5),
            "threshold",
        ),
        (
            SmoothOptions::new(Filter::Mean, Method::Original).with_threshold(-0.1),
            "threshold",
        ),
    ];
    for (options, name) in cases {
        match smooth(&cloud, &options) {
            Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    let mismatched = colorsmooth::Smoother::new(&[[0.0; 3]], &[], SmoothOptions::default());
    assert!(matches!(mismatched, Err(Error::LengthMismatch { .. })));
}
