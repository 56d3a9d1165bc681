//! SPEC §3.1's lattice against the exact filter it approximates: the
//! `range = "rgb"` bilateral with σs = r/3 (and the Gaussian for `range =
//! "none"`), on a noisy synthetic frame, and beside the clean scene.

use colorsmooth::{
    ColorRange, Filter, Method, Noise, SmoothOptions, add_noise, make_scene, quality_of_colors,
    smooth,
};

#[test]
fn the_lattice_is_within_reach_of_the_exact_filters_it_approximates() {
    let clean = make_scene("kinect", 160, 120, false, 0).unwrap();
    let mut noisy = clean.clone();
    noisy.colors = add_noise(&clean, Noise::Gaussian { sigma: 10.0 }, 1).unwrap();
    let valid = |i: usize| colorsmooth::is_valid_position(&clean.positions[i]);
    let r = 0.11;
    for (range, exact_filter) in [
        (ColorRange::Rgb, Filter::Bilateral),
        (ColorRange::None, Filter::Gaussian),
    ] {
        let lattice = SmoothOptions::new(Filter::Lattice, Method::Original)
            .with_radius(r)
            .with_sigma_c(10.0)
            .with_range(range);
        let exact = SmoothOptions::new(exact_filter, Method::Original)
            .with_radius(r)
            .with_sigma_s(r / 3.0)
            .with_sigma_c(10.0)
            .with_range(ColorRange::Rgb);
        let (a, b) = (
            smooth(&noisy, &lattice).unwrap(),
            smooth(&noisy, &exact).unwrap(),
        );
        let agreement = quality_of_colors(&b.colors, &a.colors, valid).unwrap().uqi;
        let lattice_q = quality_of_colors(&clean.colors, &a.colors, valid)
            .unwrap()
            .uqi;
        let exact_q = quality_of_colors(&clean.colors, &b.colors, valid)
            .unwrap()
            .uqi;
        assert!(
            agreement >= 0.98,
            "{range}: UQI(lattice, exact) = {agreement}"
        );
        // Issue 13's bar for the bilateral; the Gaussian without a cut at r
        // (and a kernel about 5 % wider) blurs a little more: 0.914 vs 0.921.
        let bar = if range == ColorRange::Rgb {
            0.005
        } else {
            0.01
        };
        assert!(
            lattice_q >= exact_q - bar,
            "{range}: against the clean scene {lattice_q} vs exact {exact_q}"
        );
    }
}

#[test]
fn the_lattice_refuses_the_band_range_and_the_bilateral_refuses_none() {
    let cloud = make_scene("kinect", 32, 24, false, 0).unwrap();
    let band = SmoothOptions::new(Filter::Lattice, Method::Original).with_range(ColorRange::Band);
    let err = smooth(&cloud, &band).unwrap_err().to_string();
    assert!(err.contains("the lattice takes rgb or none"), "{err}");
    let none = SmoothOptions::new(Filter::Bilateral, Method::Original).with_range(ColorRange::None);
    let err = smooth(&cloud, &none).unwrap_err().to_string();
    assert!(err.contains("the bilateral takes band or rgb"), "{err}");
    // The lattice's default range is rgb.
    assert_eq!(
        SmoothOptions::new(Filter::Lattice, Method::Batch).range,
        ColorRange::Rgb
    );
}

#[test]
fn the_kernel_asked_for_the_lattice_over_one_neighbourhood_gives_what_it_approximates() {
    use colorsmooth::{IndexKind, Kernel, NeighborIndex, Neighborhood, Scratch};
    let clean = make_scene("kinect", 32, 24, false, 0).unwrap();
    let colors = add_noise(&clean, Noise::Gaussian { sigma: 20.0 }, 4).unwrap();
    let index =
        NeighborIndex::build(&clean.positions[..], &colors[..], IndexKind::Grid, 0.2).unwrap();
    let (mut neighbors, mut scratch) = (Neighborhood::default(), Scratch::default());
    let r = 0.2;
    let exact = |range| {
        Kernel::new(
            &SmoothOptions::new(Filter::Bilateral, Method::Original)
                .with_range(range)
                .with_sigma_s(r / 3.0)
                .with_sigma_c(10.0),
        )
    };
    let gaussian =
        Kernel::new(&SmoothOptions::new(Filter::Gaussian, Method::Original).with_sigma_s(r / 3.0));
    let lattice = |range| {
        Kernel::new(
            &SmoothOptions::new(Filter::Lattice, Method::Original)
                .with_range(range)
                .with_sigma_c(10.0),
        )
    };
    let mut differ = 0;
    for i in (0..clean.len()).step_by(7) {
        index.within(i, r, &mut neighbors);
        let mut at = |k: &Kernel| k.apply(colors[i], &neighbors, &colors, r, &mut scratch);
        let rgb = at(&exact(ColorRange::Rgb));
        assert_eq!(at(&lattice(ColorRange::Rgb)), rgb);
        assert_eq!(at(&lattice(ColorRange::None)), at(&gaussian));
        differ += usize::from(rgb != at(&exact(ColorRange::Band)));
    }
    assert!(differ > 0, "the rgb and band bilaterals differ somewhere");
}
