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
    use colorsmooth::NeighborhoodQueries;
    let mut cloud = make_scene("kinect", 32, 24, false, 0).unwrap();
    cloud.colors = add_noise(&cloud, Noise::Gaussian { sigma: 20.0 }, 4).unwrap();
    let r = 0.2;
    let exact = |range| {
        SmoothOptions::new(Filter::Bilateral, Method::Original)
            .with_radius(r)
            .with_range(range)
            .with_sigma_s(r / 3.0)
            .with_sigma_c(10.0)
    };
    let gaussian = SmoothOptions::new(Filter::Gaussian, Method::Original)
        .with_radius(r)
        .with_sigma_s(r / 3.0);
    let lattice = |range| {
        SmoothOptions::new(Filter::Lattice, Method::Original)
            .with_radius(r)
            .with_range(range)
            .with_sigma_c(10.0)
    };
    let filtered = |options: SmoothOptions| {
        let queries = NeighborhoodQueries::new(&cloud, &options).unwrap();
        let mut cursor = queries.cursor();
        (0..cloud.len())
            .step_by(7)
            .map(|i| {
                cursor.entropy_within(i, r);
                cursor.filtered().unwrap()
            })
            .collect::<Vec<_>>()
    };
    let rgb = filtered(exact(ColorRange::Rgb));
    assert_eq!(filtered(lattice(ColorRange::Rgb)), rgb);
    assert_eq!(filtered(lattice(ColorRange::None)), filtered(gaussian));
    assert_ne!(
        rgb,
        filtered(exact(ColorRange::Band)),
        "the rgb and band bilaterals differ somewhere"
    );
}

/// The 160×120 frame with Gaussian noise σ = 10, and lattice options.
fn noisy_frame() -> colorsmooth::PointCloud {
    let mut cloud = make_scene("kinect", 160, 120, false, 0).unwrap();
    cloud.colors = add_noise(&cloud, Noise::Gaussian { sigma: 10.0 }, 1).unwrap();
    cloud
}

#[test]
fn slabs_with_the_lattice_halo_give_the_whole_lattice_bit_for_bit() {
    // What ColorSmoother's workers do: each smooths its slab as a cloud of its own.
    // r = 0.03: a halo of 3.5–4.3 cm on a frame 3.6 m wide, so the slabs are real.
    // The frame as it is, then with its width along y and along z, so that each
    // axis's halo is the one cut.
    let frame = noisy_frame();
    for (swap, method, range) in [
        ((0, 0), Method::Original, ColorRange::Rgb),
        ((0, 0), Method::Original, ColorRange::None),
        ((0, 1), Method::Original, ColorRange::Rgb),
        ((0, 2), Method::Original, ColorRange::Rgb),
        ((0, 2), Method::Original, ColorRange::None),
    ] {
        let mut cloud = frame.clone();
        for p in &mut cloud.positions {
            p.swap(swap.0, swap.1);
        }
        let o = SmoothOptions::new(Filter::Lattice, method)
            .with_radius(0.03)
            .with_sigma_c(10.0)
            .with_range(range);
        let whole = smooth(&cloud, &o).unwrap();
        let halo = colorsmooth::lattice_halo(&o).unwrap();
        let differing = |halo: [f64; 3]| {
            let mut differ = 0;
            for slab in colorsmooth::slabs_for_workers(&cloud.positions, 3, halo) {
                assert!(slab.members.len() < cloud.len() * 2 / 3, "real slabs");
                let part = colorsmooth::PointCloud::new(
                    slab.members
                        .iter()
                        .map(|&i| cloud.positions[i as usize])
                        .collect(),
                    slab.members
                        .iter()
                        .map(|&i| cloud.colors[i as usize])
                        .collect(),
                )
                .unwrap();
                let out = smooth(&part, &o).unwrap();
                for (at, i) in slab
                    .owned
                    .iter()
                    .flat_map(|run| run.clone())
                    .map(|at| (at, slab.members[at] as usize))
                {
                    differ += usize::from(out.colors[at] != whole.colors[i]);
                }
            }
            differ
        };
        let case = format!("{method} {range}, axes {swap:?} swapped");
        assert_eq!(differing(halo), 0, "{case}: slabs with the halo");
        // The halo is needed: with a tenth of it, points near the cuts change.
        let tenth = differing(halo.map(|h| h / 10.0));
        eprintln!("{case}: {tenth} differ with a tenth of the halo");
        assert!(tenth > 0, "{case}: a tenth of the halo");
    }
}

#[test]
fn the_thread_count_never_changes_the_lattice() {
    // More threads, more slabs (one per thread, natively): the same bits.
    let cloud = noisy_frame();
    let pool = |k| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .build()
            .unwrap()
    };
    for method in [Method::Original, Method::Discrimination, Method::Batch] {
        let o = SmoothOptions::new(Filter::Lattice, method)
            .with_radius(0.03)
            .with_sigma_c(10.0);
        let one = pool(1).install(|| smooth(&cloud, &o).unwrap());
        for k in [2, 3, 4] {
            let many = pool(k).install(|| smooth(&cloud, &o).unwrap());
            assert_eq!(many.colors, one.colors, "{method}, {k} threads");
        }
    }
}
