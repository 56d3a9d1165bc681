//! The fast neighbourhood indexes against a brute-force scan.

use super::*;
use crate::cloud::{PointCloud, is_valid_position};
use crate::rng::SplitMix64;

/// A random cloud in a box of side `side`, 5 % of its points invalid.
fn random_cloud(n: usize, side: f32, seed: u64) -> PointCloud {
    let mut rng = SplitMix64::new(seed);
    let positions = (0..n)
        .map(|_| {
            if rng.next_f64() < 0.05 {
                [f32::NAN, 0.0, 0.0]
            } else {
                [0, 1, 2].map(|_| rng.next_f64() as f32 * side)
            }
        })
        .collect();
    PointCloud::new(positions, vec![[0; 3]; n]).unwrap()
}

fn sorted(mut v: Vec<Neighbor>) -> Vec<(u32, u64)> {
    v.sort_by_key(|n| n.index);
    v.into_iter().map(|n| (n.index, n.d2.to_bits())).collect()
}

fn check(positions: &[[f32; 3]], kind: IndexKind, cell: f64, radii: &[f64]) {
    let index = NeighborIndex::build(positions, vec![[0; 3]; positions.len()], kind, cell).unwrap();
    check_index(&index, positions, &format!("{kind:?}"), radii);
}

fn check_index(index: &NeighborIndex, positions: &[[f32; 3]], kind: &str, radii: &[f64]) {
    let mut out = Neighborhood::default();
    for i in (0..positions.len()).filter(|&i| is_valid_position(&positions[i])) {
        for &r in radii {
            index.within(i, r, &mut out);
            assert_eq!(
                sorted(out.iter().collect()),
                sorted(brute_force_within(positions, i, r)),
                "{kind} point {i} r {r}"
            );
        }
    }
}

#[test]
fn grid_and_kdtree_equal_brute_force_on_random_clouds() {
    for seed in 0..4 {
        let cloud = random_cloud(700, 1.0, seed);
        for kind in [IndexKind::Grid, IndexKind::KdTree] {
            // Radii below, at and above the grid's cell size.
            check(&cloud.positions, kind, 0.1, &[0.02, 0.1, 0.17, 0.6]);
        }
    }
}

#[test]
fn an_unindexed_cloud_answers_by_scanning() {
    // What the lattice's original method builds: no structure, and queries still right.
    let cloud = random_cloud(300, 1.0, 5);
    let colors = vec![[0; 3]; cloud.positions.len()];
    let index = NeighborIndex::unindexed(&cloud.positions, colors).unwrap();
    check_index(&index, &cloud.positions, "unindexed", &[0.05, 0.3]);
    assert!(NeighborIndex::unindexed(&cloud.positions, vec![[0; 3]; 2]).is_err());
}

#[test]
fn regular_grids_keep_every_point_at_exactly_r() {
    // A 9×9×3 lattice of step 0.01 (not exactly representable): many pairs sit at distance r.
    let mut positions = Vec::new();
    for k in 0..3 {
        for j in 0..9 {
            for i in 0..9 {
                positions.push([i as f32 * 0.01, j as f32 * 0.01, 1.0 + k as f32 * 0.01]);
            }
        }
    }
    for kind in [IndexKind::Grid, IndexKind::KdTree] {
        check(&positions, kind, 0.01, &[0.01, 0.02, 0.03, 0.0141421356]);
    }
}

#[test]
fn a_cloud_far_from_the_origin_and_tiny_radii() {
    let cloud = random_cloud(300, 0.05, 9);
    let shifted: Vec<[f32; 3]> = cloud
        .positions
        .iter()
        .map(|p| [p[0] + 1000.0, p[1] - 500.0, p[2] + 3.0])
        .collect();
    for kind in [IndexKind::Grid, IndexKind::KdTree] {
        check(&shifted, kind, 0.001, &[0.0005, 0.004, 0.02]);
    }
}

#[test]
fn empty_and_all_invalid_clouds_build() {
    for kind in [IndexKind::Grid, IndexKind::KdTree] {
        NeighborIndex::build(&[], &[], kind, 0.1).unwrap();
        let index = NeighborIndex::build(
            &[[f32::NAN; 3], [0.0, f32::NAN, 0.0]],
            &[[0; 3]; 2],
            kind,
            0.1,
        )
        .unwrap();
        assert_eq!(index.positions().len(), 2);
        let mismatch = NeighborIndex::build(&[[0.0; 3]; 2], &[[0; 3]], kind, 0.1);
        let message = mismatch
            .err()
            .expect("two positions, one color")
            .to_string();
        assert!(message.contains("2 positions but 1 colors"), "{message}");
    }
}

#[test]
fn a_sparse_cloud_too_wide_for_fine_cells_still_answers_exactly() {
    // Two small clusters 2 km apart and a radius of 1 mm: cells of r/2 make
    // ~10^12 rows, so the grid keeps tables for the occupied rows only and
    // lists the occupied cells of each.
    let near = random_cloud(200, 0.01, 3);
    let far = random_cloud(200, 0.01, 4);
    let mut positions = near.positions.clone();
    positions.extend(
        far.positions
            .iter()
            .map(|p| [p[0] + 2000.0, p[1] - 1500.0, p[2] + 700.0]),
    );
    check(&positions, IndexKind::Grid, 0.001, &[0.0005, 0.001, 0.004]);
}

#[test]
fn a_sheet_folding_back_along_x_answers_exactly() {
    // z = sin(x): each (y, z) row of cells meets the sheet twice, far apart,
    // so rows list their few occupied cells; the crest's rows are dense.
    let mut positions = Vec::new();
    for j in 0..12 {
        for i in 0..160 {
            let x = i as f32 * 0.02;
            positions.push([x, j as f32 * 0.02, 0.3 * x.sin()]);
        }
    }
    check(&positions, IndexKind::Grid, 0.03, &[0.01, 0.02, 0.03, 0.05]);
}
