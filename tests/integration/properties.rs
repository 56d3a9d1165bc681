//! Invariants over random clouds (proptest with a fixed seed).

use colorsmooth::{
    Filter, IndexKind, Method, PointCloud, SmoothOptions, Smoother, is_valid_position, smooth,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn runner(cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
    )
}

/// Clouds of up to 60 points in a 0.2 m box, some invalid, with colors of few or many levels.
fn clouds() -> impl Strategy<Value = PointCloud> {
    (1usize..60).prop_flat_map(|n| {
        (
            proptest::collection::vec(
                prop_oneof![9 => proptest::array::uniform3(0.0f32..0.2), 1 => Just([f32::NAN, 0.0, 0.0])],
                n,
            ),
            proptest::collection::vec(proptest::array::uniform3(0u8..=255), n),
        )
            .prop_map(|(p, c)| PointCloud::new(p, c).unwrap())
    })
}

fn options() -> impl Strategy<Value = SmoothOptions> {
    (
        proptest::sample::select(Filter::ALL),
        proptest::sample::select(Method::ALL),
        0.01f64..0.15,
        0.0f64..=8.0,
        any::<u64>(),
        any::<bool>(),
    )
        .prop_map(|(f, m, r, t, seed, rgb)| {
            let o = SmoothOptions::new(f, m)
                .with_radius(r)
                .with_threshold(t)
                .with_seed(seed);
            if rgb {
                o.with_range(colorsmooth::ColorRange::Rgb)
            } else {
                o
            }
        })
}

#[test]
fn length_is_kept_and_invalid_points_untouched() {
    runner(200)
        .run(&(clouds(), options()), |(cloud, o)| {
            let out = smooth(&cloud, &o).unwrap();
            prop_assert_eq!(out.colors.len(), cloud.len());
            prop_assert_eq!(out.smoothed.len(), cloud.len());
            for i in 0..cloud.len() {
                if !colorsmooth::is_valid_position(&cloud.positions[i]) || !out.smoothed[i] {
                    prop_assert_eq!(out.colors[i], cloud.colors[i]);
                    prop_assert_eq!(out.radius[i], 0.0);
                }
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn a_constant_cloud_stays_constant() {
    runner(200)
        .run(
            &(clouds(), options(), proptest::array::uniform3(0u8..=255)),
            |(mut cloud, o, c)| {
                cloud.colors.iter_mut().for_each(|x| *x = c);
                let out = smooth(&cloud, &o).unwrap();
                prop_assert!(out.colors.iter().all(|&x| x == c));
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn discrimination_with_threshold_zero_changes_nothing() {
    runner(100)
        .run(&(clouds(), options()), |(cloud, o)| {
            let o = SmoothOptions {
                method: Method::Discrimination,
                threshold: 0.0,
                ..o
            };
            let out = smooth(&cloud, &o).unwrap();
            prop_assert_eq!(&out.colors, &cloud.colors);
            prop_assert_eq!(out.stats.smoothed, 0);
            Ok(())
        })
        .unwrap();
}

#[test]
fn batch_smooths_every_valid_point_exactly_once_with_a_walk_radius() {
    runner(150)
        .run(&(clouds(), options()), |(cloud, o)| {
            let o = SmoothOptions {
                method: Method::Batch,
                ..o
            };
            let out = smooth(&cloud, &o).unwrap();
            let radii: Vec<f64> = (0..20).map(|k| o.radius * (20 - k) as f64 / 20.0).collect();
            for i in 0..cloud.len() {
                let valid = colorsmooth::is_valid_position(&cloud.positions[i]);
                prop_assert_eq!(out.smoothed[i], valid);
                prop_assert!(!valid || radii.contains(&out.radius[i]));
            }
            prop_assert_eq!(out.stats.smoothed, cloud.valid_count());
            prop_assert!(out.stats.seeds.unwrap() <= cloud.valid_count());
            Ok(())
        })
        .unwrap();
}

#[test]
fn thread_count_and_index_never_change_the_output() {
    let pools: Vec<rayon::ThreadPool> = [1, 2, 3]
        .iter()
        .map(|&k| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .unwrap()
        })
        .collect();
    // Clouds larger than one work block, so several threads really share them.
    let big = (5000usize..9000).prop_flat_map(|n| {
        (
            proptest::collection::vec(proptest::array::uniform3(0.0f32..1.0), n),
            proptest::collection::vec(proptest::array::uniform3(0u8..=255), n),
        )
            .prop_map(|(p, c)| PointCloud::new(p, c).unwrap())
    });
    runner(6)
        .run(&(big, options()), |(cloud, o)| {
            let radius = o.radius * 0.5;
            let o = o.with_radius(radius);
            let results: Vec<_> = pools
                .iter()
                .map(|pool| pool.install(|| smooth(&cloud, &o).unwrap()))
                .collect();
            for r in &results[1..] {
                prop_assert_eq!(&r.colors, &results[0].colors);
                prop_assert_eq!(&r.smoothed, &results[0].smoothed);
                prop_assert_eq!(&r.radius, &results[0].radius);
            }
            let kd = Smoother::with_index(
                &cloud.positions,
                &cloud.colors,
                o.clone(),
                IndexKind::KdTree,
            )
            .unwrap();
            let kd = kd.run(0..cloud.len(), &|_| {});
            // Mean and median are exact; weighted sums may differ only in neighbour order (last bits).
            if matches!(o.filter, Filter::Mean | Filter::Median) {
                prop_assert_eq!(&kd.colors, &results[0].colors);
            }
            prop_assert_eq!(&kd.smoothed, &results[0].smoothed);
            Ok(())
        })
        .unwrap();
}

#[test]
fn ranges_are_slices_of_the_whole_run() {
    runner(30)
        .run(&(clouds(), options(), 0usize..60), |(cloud, o, cut)| {
            let s = Smoother::new(&cloud.positions, &cloud.colors, o).unwrap();
            let whole = s.run(0..cloud.len(), &|_| {});
            let cut = cut.min(cloud.len());
            let (a, b) = (s.run(0..cut, &|_| {}), s.run(cut..cloud.len(), &|_| {}));
            prop_assert_eq!([a.colors, b.colors].concat(), whole.colors);
            prop_assert_eq!([a.radius, b.radius].concat(), whole.radius);
            Ok(())
        })
        .unwrap();
}

/// The items of `ranges` of `items`, one range after another.
fn in_turn<T: Clone>(items: &[T], ranges: &[std::ops::Range<usize>]) -> Vec<T> {
    ranges
        .iter()
        .flat_map(|r| items[r.clone()].to_vec())
        .collect()
}

#[test]
fn a_run_of_several_ranges_is_their_slices_of_the_whole_run_in_turn() {
    // Ranges out of order, empty, overlapping: each is read where it lies.
    runner(30)
        .run(
            &(clouds(), options(), 0usize..60, 0usize..60),
            |(cloud, o, a, b)| {
                let s = Smoother::new(&cloud.positions, &cloud.colors, o).unwrap();
                let whole = s.run(0..cloud.len(), &|_| {});
                let n = cloud.len();
                let (a, b) = (a.min(n), b.min(n));
                let (low, high) = (a.min(b), a.max(b));
                let ranges = [high..n, 0..high, low..low, low..high];
                let done = std::sync::atomic::AtomicUsize::new(0);
                let count = |k: usize| {
                    done.fetch_add(k, std::sync::atomic::Ordering::Relaxed);
                };
                let got = s.run_ranges(&ranges, &count);
                let smoothed = got.smoothed.iter().filter(|&&f| f).count();
                prop_assert_eq!(got.stats.smoothed, smoothed);
                prop_assert_eq!(got.colors, in_turn(&whole.colors, &ranges));
                prop_assert_eq!(got.smoothed, in_turn(&whole.smoothed, &ranges));
                prop_assert_eq!(got.radius, in_turn(&whole.radius, &ranges));
                let points: Vec<usize> = ranges.iter().flat_map(|r| r.clone()).collect();
                prop_assert_eq!(got.stats.points, points.len());
                prop_assert_eq!(done.into_inner(), points.len());
                let valid = points
                    .iter()
                    .filter(|&&i| is_valid_position(&cloud.positions[i]));
                prop_assert_eq!(got.stats.valid, valid.count());
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn a_threshold_sweep_equals_separate_runs() {
    let thresholds = [0.0, 1.5, 3.0, 4.0, 4.5, 5.5, 8.0];
    runner(60)
        .run(&(clouds(), options()), |(cloud, o)| {
            let sweep =
                colorsmooth::sweep_thresholds(&cloud.positions, &cloud.colors, &o, &thresholds)
                    .unwrap();
            prop_assert_eq!(sweep.len(), thresholds.len());
            for (&t, got) in thresholds.iter().zip(&sweep) {
                let want = smooth(&cloud, &o.clone().with_threshold(t)).unwrap();
                prop_assert_eq!(&got.colors, &want.colors, "t = {}", t);
                prop_assert_eq!(&got.smoothed, &want.smoothed);
                prop_assert_eq!(&got.radius, &want.radius);
                let bits = |v: &[f64]| v.iter().map(|h| h.to_bits()).collect::<Vec<_>>();
                prop_assert_eq!(bits(&got.entropy), bits(&want.entropy));
                prop_assert_eq!(got.stats.smoothed, want.stats.smoothed);
                prop_assert_eq!(got.stats.seeds, want.stats.seeds);
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn a_sweep_over_filters_equals_separate_runs() {
    let thresholds = [0.0, 3.0, 4.5, 8.0];
    runner(40)
        .run(&(clouds(), options()), |(cloud, o)| {
            let with = |filter, sigma_c| SmoothOptions {
                filter,
                sigma_c,
                ..o.clone()
            };
            let filters = [
                with(Filter::Mean, o.sigma_c),
                with(Filter::Gaussian, o.sigma_c),
                with(Filter::Bilateral, o.sigma_c),
                with(Filter::Bilateral, 20.0),
                with(Filter::Median, o.sigma_c),
            ];
            let sweep =
                colorsmooth::sweep_filters(&cloud.positions, &cloud.colors, &filters, &thresholds)
                    .unwrap();
            prop_assert_eq!(sweep.len(), filters.len());
            for (f, runs) in filters.iter().zip(&sweep) {
                for (&t, got) in thresholds.iter().zip(runs) {
                    let want = smooth(&cloud, &f.clone().with_threshold(t)).unwrap();
                    prop_assert_eq!(&got.colors, &want.colors, "{} t = {}", f.filter, t);
                    prop_assert_eq!(&got.smoothed, &want.smoothed);
                    prop_assert_eq!(&got.radius, &want.radius);
                    prop_assert_eq!(got.stats.seeds, want.stats.seeds);
                }
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn a_sweep_over_filters_refuses_options_that_cannot_share_a_query() {
    let cloud = colorsmooth::make_scene("kinect", 16, 12, false, 0).unwrap();
    let base = SmoothOptions::new(Filter::Mean, Method::Variation).with_radius(0.05);
    for other in [
        base.clone().with_radius(0.07),
        SmoothOptions::new(Filter::Mean, Method::Batch).with_radius(0.05),
        SmoothOptions::new(Filter::Lattice, Method::Variation).with_radius(0.05),
    ] {
        let err = colorsmooth::sweep_filters(
            &cloud.positions,
            &cloud.colors,
            &[base.clone(), other],
            &[4.0],
        )
        .unwrap_err();
        assert!(err.to_string().contains("one method, radius"), "{err}");
    }
}

#[test]
fn the_parallel_batch_walk_equals_the_serial_one() {
    // Enough seeds for many windows, some of them wasted: on one thread the
    // walk goes seed by seed, on two it works windows out ahead.
    let mut cloud = colorsmooth::make_scene("kinect", 160, 120, false, 0).unwrap();
    cloud.colors =
        colorsmooth::add_noise(&cloud, colorsmooth::Noise::Gaussian { sigma: 10.0 }, 3).unwrap();
    let pool = |k| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .build()
            .unwrap()
    };
    for (radius, threshold) in [(0.02, 4.0), (0.06, 4.5), (0.12, 3.0)] {
        let o = SmoothOptions::new(Filter::Mean, Method::Batch)
            .with_radius(radius)
            .with_threshold(threshold);
        let one = pool(1).install(|| smooth(&cloud, &o).unwrap());
        let two = pool(2).install(|| smooth(&cloud, &o).unwrap());
        assert!(
            one.stats.seeds.unwrap() > 100,
            "r {radius}: {:?}",
            one.stats.seeds
        );
        assert_eq!(one.stats.seeds, two.stats.seeds, "r {radius}");
        assert_eq!(one.radius, two.radius, "r {radius}");
        assert_eq!(one.colors, two.colors, "r {radius}");
        assert_eq!(
            one.entropy.iter().map(|h| h.to_bits()).collect::<Vec<_>>(),
            two.entropy.iter().map(|h| h.to_bits()).collect::<Vec<_>>()
        );
    }
}
