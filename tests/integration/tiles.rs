//! Tiles (SPEC §10): for every filter and every method but batch, the tiled
//! run is the whole run bit for bit, over random clouds, random tile sides
//! (smaller and larger than the radius) and random parameters; batch in one
//! tile is batch, and in many follows the per-tile rule.

use colorsmooth::{
    Filter, Method, Noise, PointCloud, SmoothOptions, SmoothOutput, SplitMix64, add_noise,
    make_scene, plan_tiles, smooth, smooth_in_tiles, tile_halo, tile_of,
};

/// Everything a run gives per point, as bits.
fn per_point(out: &SmoothOutput) -> Vec<([u8; 3], bool, u64, u64)> {
    (0..out.colors.len())
        .map(|i| {
            let entropy = if out.entropy[i].is_nan() {
                u64::MAX
            } else {
                out.entropy[i].to_bits()
            };
            (
                out.colors[i],
                out.smoothed[i],
                out.radius[i].to_bits(),
                entropy,
            )
        })
        .collect()
}

/// A noisy frame with depth noise and holes, or a random box of points.
fn cloud(rng: &mut SplitMix64, k: usize) -> PointCloud {
    let mut cloud = match k % 2 {
        0 => make_scene("kinect-natural", 48, 36, true, k as u64).unwrap(),
        _ => {
            let n = 900;
            let positions = (0..n)
                .map(|_| match rng.next_f64() < 0.03 {
                    true => [f32::NAN; 3],
                    false => [0, 1, 2].map(|_| (rng.next_f64() * 0.6 - 0.3) as f32),
                })
                .collect();
            let colors = (0..n)
                .map(|_| [0, 1, 2].map(|_| (rng.next_u64() % 256) as u8))
                .collect();
            PointCloud::new(positions, colors).unwrap()
        }
    };
    cloud.colors = add_noise(&cloud, Noise::Gaussian { sigma: 12.0 }, k as u64).unwrap();
    cloud
}

#[test]
fn tiled_runs_equal_the_whole_run_bit_for_bit_for_every_filter_and_local_method() {
    let mut rng = SplitMix64::new(10);
    let filters = [
        Filter::Mean,
        Filter::Gaussian,
        Filter::Bilateral,
        Filter::Median,
        Filter::Lattice,
    ];
    let methods = [Method::Original, Method::Discrimination, Method::Variation];
    let mut tiled_runs = 0;
    for case in 0..30 {
        let cloud = cloud(&mut rng, case);
        let filter = filters[case % filters.len()];
        let method = methods[(case / filters.len()) % methods.len()];
        let radius = 0.02 + 0.06 * rng.next_f64();
        let options = SmoothOptions::new(filter, method)
            .with_radius(radius)
            .with_threshold(2.0 + 5.0 * rng.next_f64())
            .with_sigma_c(3.0 + 20.0 * rng.next_f64());
        let whole = smooth(&cloud, &options).unwrap();
        // Sides from a third of the radius to larger than the cloud.
        for side in [radius / 3.0, 0.03 + 0.4 * rng.next_f64(), 5.0] {
            let tiled = smooth_in_tiles(&cloud, &options, side, &|_| {}).unwrap();
            assert!(
                per_point(&tiled) == per_point(&whole),
                "case {case}: {filter} {method} r {radius} T {side}"
            );
            assert_eq!(tiled.stats.smoothed, whole.stats.smoothed);
            tiled_runs += 1;
        }
    }
    assert_eq!(tiled_runs, 90);
}

#[test]
fn a_tenth_of_the_halo_is_not_enough() {
    // The halo is what makes tiles exact: with a tenth of it, points near
    // the tiles' edges change. (Tiles planned by hand with the short halo.)
    let mut rng = SplitMix64::new(3);
    let cloud = cloud(&mut rng, 0);
    let options = SmoothOptions::new(Filter::Gaussian, Method::Original).with_radius(0.06);
    let whole = smooth(&cloud, &options).unwrap();
    let tiles = plan_tiles(&cloud.positions, 0.1, tile_halo(&options) / 10.0).unwrap();
    let mut differ = 0;
    for tile in &tiles {
        let part = PointCloud::new(
            tile.members
                .iter()
                .map(|&m| cloud.positions[m as usize])
                .collect(),
            tile.members
                .iter()
                .map(|&m| cloud.colors[m as usize])
                .collect(),
        )
        .unwrap();
        let out = smooth(&part, &options).unwrap();
        for (k, &m) in tile
            .members
            .iter()
            .enumerate()
            .filter(|&(k, _)| tile.own[k])
        {
            differ += usize::from(out.colors[k] != whole.colors[m as usize]);
        }
    }
    assert!(differ > 10, "{differ} points changed");
}

#[test]
fn the_plan_owns_every_valid_point_once_and_holds_its_halo() {
    let mut rng = SplitMix64::new(5);
    let cloud = cloud(&mut rng, 1);
    let (side, halo) = (0.07, 0.05);
    let tiles = plan_tiles(&cloud.positions, side, halo).unwrap();
    let mut owners = vec![0; cloud.len()];
    for tile in &tiles {
        assert!(tile.members.windows(2).all(|w| w[0] < w[1]), "ascending");
        for (&m, &own) in tile.members.iter().zip(&tile.own) {
            let p = cloud.positions[m as usize];
            if own {
                owners[m as usize] += 1;
                assert_eq!(tile_of(&p, side), tile.key);
            }
        }
        // Every valid point within the halo of the square is a member.
        let (x0, y0) = (tile.key[0] as f64 * side, tile.key[1] as f64 * side);
        for (i, p) in cloud
            .positions
            .iter()
            .enumerate()
            .filter(|(_, p)| colorsmooth::is_valid_position(p))
        {
            let inside = |v: f64, low: f64| v >= low - halo && v <= low + side + halo;
            if inside(p[0] as f64, x0) && inside(p[1] as f64, y0) {
                assert!(
                    tile.members.binary_search(&(i as u32)).is_ok(),
                    "point {i} in tile {:?}",
                    tile.key
                );
            }
        }
    }
    for (i, p) in cloud.positions.iter().enumerate() {
        assert_eq!(
            owners[i],
            usize::from(colorsmooth::is_valid_position(p)),
            "point {i}"
        );
    }
    assert!(plan_tiles(&cloud.positions, 0.0, halo).is_err());
    assert!(plan_tiles(&cloud.positions, f64::NAN, halo).is_err());
    // A side far below the halo is refused up front, not planned for hours.
    let err = plan_tiles(&cloud.positions, 1e-9, halo)
        .unwrap_err()
        .to_string();
    assert!(err.contains("too small for the halo"), "{err}");
}

#[test]
fn batch_in_one_tile_is_batch_and_in_many_follows_the_per_tile_rule() {
    // Flat regions with edges and light noise: radii that differ from patch to patch.
    let mut cloud = make_scene("kinect", 64, 48, false, 0).unwrap();
    cloud.colors = add_noise(&cloud, Noise::Gaussian { sigma: 2.0 }, 1).unwrap();
    let options = SmoothOptions::new(Filter::Bilateral, Method::Batch)
        .with_radius(0.06)
        .with_threshold(6.0)
        .with_seed(4);
    let whole = smooth(&cloud, &options).unwrap();
    let one = smooth_in_tiles(&cloud, &options, 100.0, &|_| {}).unwrap();
    assert!(
        per_point(&one) == per_point(&whole),
        "one tile is the whole walk"
    );
    assert_eq!(one.stats.seeds, whole.stats.seeds);
    let tiled = smooth_in_tiles(&cloud, &options, 0.05, &|_| {}).unwrap();
    assert!(
        per_point(&tiled) == per_point(&smooth_in_tiles(&cloud, &options, 0.05, &|_| {}).unwrap()),
        "deterministic"
    );
    // Where the patches' radii differ from seed to seed, the side changes the answer.
    let differs = [1.0, 2.0, 3.0, 4.0, 5.0, 7.0].into_iter().any(|t| {
        let o = options.clone().with_threshold(t);
        per_point(&smooth_in_tiles(&cloud, &o, 0.05, &|_| {}).unwrap())
            != per_point(&smooth(&cloud, &o).unwrap())
    });
    assert!(differs, "the side changes batch's answer");
    // Each tile walks only its own points: more seeds than one walk, every valid point visited.
    assert!(tiled.stats.seeds > whole.stats.seeds);
    assert_eq!(tiled.stats.valid, whole.stats.valid);
    let visited = (0..cloud.len())
        .filter(|&i| tiled.smoothed[i] || !tiled.entropy[i].is_nan())
        .count();
    assert_eq!(visited, cloud.valid_count());
}
