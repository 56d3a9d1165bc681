//! The run within a memory budget (SPEC §10 on one machine) on a LAZ large
//! enough that every streamed pass spans many batches and chunks (and an
//! uncompressed LAS): the whole run's bytes, in tiles, for the exact
//! filters, a method and the lattice.

use std::io::Cursor;

use colorsmooth::{
    CloudFile, Filter, Folder, MemoryBudget, Method, Pass, SmoothOptions, smooth,
    smooth_within_budget,
};

/// A LAS 1.2 file, or a LAZ one (chunks of 50,000), of point format 3 with
/// `n` points on a jittered 5 cm grid, striped noisy colors in the ×257
/// convention.
fn large_las(n: u32, compressed: bool) -> Vec<u8> {
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let side = (n as f64).sqrt().ceil() as u32;
    let mut records = Vec::with_capacity(n as usize * 34);
    for i in 0..n {
        let (gx, gy) = (i % side, i / side);
        let mut record = [0u8; 34];
        let x = gx as i32 * 50 + (next() % 20) as i32 - 10;
        let y = gy as i32 * 50 + (next() % 20) as i32 - 10;
        let z = ((gx as f64 / 7.0).sin() * 300.0) as i32;
        for (k, v) in [x, y, z].iter().enumerate() {
            record[4 * k..4 * k + 4].copy_from_slice(&v.to_le_bytes());
        }
        let stripe = if (gx / 20) % 2 == 0 { 60 } else { 170 };
        for (b, base) in [stripe, 120, 200 - stripe / 2].iter().enumerate() {
            let level = (base + (next() % 40) as u32).min(255) as u16 * 257;
            record[28 + 2 * b..30 + 2 * b].copy_from_slice(&level.to_le_bytes());
        }
        records.extend_from_slice(&record);
    }
    let extent = side as f64 * 0.05;
    let bounds = [[-0.01, extent], [-0.01, extent], [-0.3, 0.3]];
    crate::support::las_file(3, &records, compressed.then_some(50_000), bounds)
}

#[test]
fn a_budget_run_over_many_batches_and_chunks_writes_the_whole_run_s_file() {
    let dir = std::env::temp_dir().join(format!("colorsmooth-streamed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("large.laz");
    for (compressed, options) in [
        (
            true,
            SmoothOptions::new(Filter::Bilateral, Method::Original).with_radius(0.08),
        ),
        (
            true,
            SmoothOptions::new(Filter::Lattice, Method::Original).with_radius(0.12),
        ),
        (
            false,
            SmoothOptions::new(Filter::Gaussian, Method::Variation).with_radius(0.1),
        ),
    ] {
        let bytes = large_las(600_000, compressed);
        std::fs::write(&input, &bytes).unwrap();
        let mut whole = CloudFile::parse(&bytes).unwrap();
        let out = smooth(whole.cloud(), &options).unwrap();
        assert!(out.stats.smoothed > 100_000);
        whole.set_colors(&out.colors, &out.smoothed).unwrap();
        let expected = whole.to_bytes(None).unwrap();
        let path = dir.join("budget.laz");
        let mut file = std::fs::File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(&path)
            .unwrap();
        let budget = MemoryBudget::new(160 << 20, None);
        let passes = std::sync::Mutex::new(Vec::new());
        let progress = |pass: Pass, _: u64, _: u64| passes.lock().unwrap().push(pass);
        let report = smooth_within_budget(
            colorsmooth::io::Input::open(&input).unwrap(),
            &mut file,
            &options,
            &budget,
            &Folder(dir.clone()),
            None,
            &progress,
        )
        .unwrap();
        drop(file);
        assert!(report.tiles > 1, "{report:?}");
        assert!(report.planned_bytes <= 160 << 20, "{report:?}");
        assert_eq!(report.stats.smoothed, out.stats.smoothed);
        assert!(
            std::fs::read(&path).unwrap() == expected,
            "{:?}",
            options.filter
        );
        let passes = passes.into_inner().unwrap();
        for pass in [Pass::Bucketing, Pass::Smoothing, Pass::Writing] {
            assert!(passes.contains(&pass), "{pass:?} reported");
        }
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .filter(|n| n != "large.laz" && n != "budget.laz")
            .collect();
        assert!(left.is_empty(), "temporary files left: {left:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A `width` × `height` Kinect-like scene, clean, and as a big-endian
/// binary PLY with Gaussian noise (σ 12, seed `seed`) on its colors.
fn noisy_scene_ply(width: usize, height: usize, seed: u64) -> (colorsmooth::PointCloud, Vec<u8>) {
    let cloud = colorsmooth::make_scene("kinect", width, height, false, 0).unwrap();
    let noisy =
        colorsmooth::add_noise(&cloud, colorsmooth::Noise::Gaussian { sigma: 12.0 }, seed).unwrap();
    let mut ply = colorsmooth::ply::PlyFile::from_cloud(&cloud, "scene");
    ply.set_colors(&noisy, &vec![true; noisy.len()]).unwrap();
    (
        cloud,
        ply.to_bytes(colorsmooth::ply::Format::BinaryBigEndian),
    )
}

/// Readers over `Read + Seek` and storage behind the trait: a LAZ and a
/// binary PLY streamed from buffers in memory, their buckets and results
/// in memory, into a buffer — the whole run's bytes, and nothing left in
/// the scratch space; the scores, the estimate and the viewer's sample are
/// the whole run's.
#[test]
fn a_budget_run_streams_from_and_to_buffers_with_its_buckets_in_memory() {
    let (cloud, ply) = noisy_scene_ply(160, 120, 3);
    // The noisy scene's reference is the clean one, in another encoding.
    let clean = colorsmooth::ply::PlyFile::from_cloud(&cloud, "clean")
        .to_bytes(colorsmooth::ply::Format::BinaryLittleEndian);
    let options = SmoothOptions::new(Filter::Bilateral, Method::Variation).with_radius(0.06);
    for (input, reference) in [(large_las(120_000, true), None), (ply, Some(clean))] {
        let mut whole = CloudFile::parse(&input).unwrap();
        let before = whole.cloud().clone();
        let out = smooth(whole.cloud(), &options).unwrap();
        whole.set_colors(&out.colors, &out.smoothed).unwrap();
        // The LAS's reference is the whole run's output: the output scores 1.
        let reference = reference.unwrap_or_else(|| whole.to_bytes(None).unwrap());
        let held_reference = CloudFile::parse(&reference).unwrap().cloud().clone();
        let scratch = crate::support::MemoryScratch::default();
        let mut output = Cursor::new(Vec::new());
        let source =
            colorsmooth::io::Input::new("buffer", Box::new(Cursor::new(input.clone()))).unwrap();
        let budget = MemoryBudget {
            sample: 3000,
            ..MemoryBudget::new(64 << 20, Some(0.5))
        };
        let report = smooth_within_budget(
            source,
            &mut output,
            &options,
            &budget,
            &scratch,
            Some(
                colorsmooth::io::Input::new("reference", Box::new(Cursor::new(reference))).unwrap(),
            ),
            &|_, _, _| {},
        )
        .unwrap();
        assert!(report.tiles > 1, "{report:?}");
        assert!(output.into_inner() == whole.to_bytes(None).unwrap());
        // The viewer's sample: valid points of the file, ascending, as the
        // whole-file reader gives them, before and after.
        let sample = report.sample.as_ref().unwrap();
        let valid = before.valid_count();
        assert_eq!(sample.points, before.len() as u64);
        let kept = sample.indices.len();
        let expected = 3000.0 * valid as f64 / before.len() as f64;
        assert!(
            (kept as f64 - expected).abs() < 0.1 * expected,
            "{kept} of {valid}"
        );
        assert!(sample.indices.windows(2).all(|w| w[0] < w[1]));
        assert_eq!((sample.before.len(), sample.after.len()), (kept, kept));
        for (k, &i) in sample.indices.iter().enumerate() {
            let i = i as usize;
            assert_eq!(sample.positions[k], before.positions[i]);
            assert_eq!(sample.before[k], before.colors[i]);
            assert_eq!(sample.after[k], whole.cloud().colors[i]);
        }
        let changed = (sample.before.iter().zip(&sample.after)).filter(|(b, a)| b != a);
        assert!(changed.count() > kept / 2);
        // Uniform over the file: each tenth of it holds about a tenth.
        let n = before.len() as u64;
        for tenth in 0..10 {
            let within = (sample.indices.iter())
                .filter(|&&i| i * 10 / n == tenth)
                .count() as f64;
            assert!(
                (within - kept as f64 / 10.0).abs() < 0.25 * kept as f64 / 10.0,
                "{tenth}: {within} of {kept}"
            );
        }
        assert!(scratch.files.lock().unwrap().is_empty());
        // Scored over every point in the write pass: the whole run's score.
        let (streamed, held) = (
            report.quality.unwrap(),
            colorsmooth::quality(&before, whole.cloud()).unwrap(),
        );
        assert_eq!(
            (streamed.n, streamed.mse, streamed.psnr),
            (held.n, held.mse, held.psnr)
        );
        assert!(
            (streamed.uqi - held.uqi).abs() < 1e-12,
            "{streamed:?} against {held:?}"
        );
        let scored = report.against_reference.unwrap();
        for (streamed, cloud) in [(scored.input, &before), (scored.output, whole.cloud())] {
            let held = colorsmooth::quality(&held_reference, cloud).unwrap();
            assert_eq!((streamed.n, streamed.mse), (held.n, held.mse));
            assert!(
                (streamed.uqi - held.uqi).abs() < 1e-12,
                "{streamed:?} against {held:?}"
            );
        }
        assert!(scored.output.uqi > scored.input.uqi, "{scored:?}");
        // A reference of other points is refused by name, and nothing is left.
        let scratch = crate::support::MemoryScratch::default();
        let e = smooth_within_budget(
            colorsmooth::io::Input::new("buffer", Box::new(Cursor::new(input.clone()))).unwrap(),
            &mut Cursor::new(Vec::new()),
            &options,
            &budget,
            &scratch,
            Some(
                colorsmooth::io::Input::new(
                    "other.laz",
                    Box::new(Cursor::new(large_las(500, true))),
                )
                .unwrap(),
            ),
            &|_, _, _| {},
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("the reference other.laz has 500 points and the input"),
            "{e}"
        );
        assert!(scratch.files.lock().unwrap().is_empty());
        // The estimate before the run: a radius that finds neighbours, and a proposal.
        assert!(report.estimated_neighbours.unwrap() > 2.0, "{report:?}");
        assert!(report.proposed_radius.unwrap() > 0.0, "{report:?}");
    }
}

/// A full disk at any point of a run within a budget (the buckets, the
/// results) is an error naming the file, and leaves nothing in the scratch
/// space: fault injection through the storage trait.
#[test]
fn a_full_scratch_space_at_any_point_fails_the_run_and_leaves_nothing() {
    let bytes = large_las(60_000, true);
    let options = SmoothOptions::new(Filter::Gaussian, Method::Variation).with_radius(0.1);
    // Also with the scan's decoded records kept (a third file to fill).
    for decode_once in [false, true] {
        let budget = MemoryBudget {
            decode_once,
            ..MemoryBudget::new(64 << 20, Some(0.6))
        };
        let run = |scratch: &crate::support::MemoryScratch| {
            let source =
                colorsmooth::io::Input::new("buffer", Box::new(Cursor::new(bytes.clone())))?;
            smooth_within_budget(
                source,
                &mut Cursor::new(Vec::new()),
                &options,
                &budget,
                scratch,
                None,
                &|_, _, _| {},
            )
        };
        let roomy = crate::support::MemoryScratch::default();
        let report = run(&roomy).unwrap();
        assert!(report.tiles > 4, "{report:?}");
        assert!(roomy.files.lock().unwrap().is_empty());
        let needed = report.temp_bytes as usize;
        for capacity in [0, 100, 70_000, needed / 3, needed / 2, needed * 9 / 10] {
            let full = crate::support::MemoryScratch::full_after(capacity);
            let e = run(&full).expect_err("a full disk fails the run");
            assert!(e.to_string().contains("no space left"), "{capacity}: {e}");
            assert!(
                e.to_string().contains("memory:"),
                "{capacity}: the file is named: {e}"
            );
            let left: Vec<String> = full.files.lock().unwrap().keys().cloned().collect();
            assert!(left.is_empty(), "{decode_once} {capacity}: left {left:?}");
        }
    }
}

/// The run a step at a time, as the browser's workers take it: each
/// bucket's bytes moved to another scratch space (another instance),
/// smoothed there, its colors sent back as bytes — the bytes and figures of
/// `smooth_within_budget`; several tiles at once share the budget (smaller
/// tiles, the same bytes); colors that are not a tile's are refused.
#[test]
fn a_run_whose_tiles_are_smoothed_elsewhere_gives_the_same_bytes() {
    use colorsmooth::io::{las::LasStream, stream::PointStream};
    use colorsmooth::{BatchOrder, BudgetRun, Scratch, TileColors, smooth_bucket};
    use std::io::Read;
    let input = large_las(120_000, true);
    let options = SmoothOptions::new(Filter::Bilateral, Method::Discrimination).with_radius(0.08);
    let source =
        || colorsmooth::io::Input::new("buffer", Box::new(Cursor::new(input.clone()))).unwrap();
    let budget = MemoryBudget::new(100 << 20, None);
    let (mut direct, scratch) = (
        Cursor::new(Vec::new()),
        crate::support::MemoryScratch::default(),
    );
    let whole = smooth_within_budget(
        source(),
        &mut direct,
        &options,
        &budget,
        &scratch,
        None,
        &|_, _, _| {},
    )
    .unwrap();
    // A LAZ's records decoded elsewhere, a range of chunks by each of `parts`.
    let decoded_in = |parts: usize| {
        let ranges = PointStream::decode_ranges(source(), parts)
            .unwrap()
            .unwrap();
        let mut records = Vec::new();
        for &(first, points) in &ranges {
            assert_eq!(
                first as usize * 34,
                records.len(),
                "{ranges:?} follow one another"
            );
            (LasStream::framed(source()).unwrap())
                .decode_range(first, points, &mut records, &mut |_| {})
                .unwrap();
        }
        assert_eq!(ranges.len(), parts, "{ranges:?}");
        colorsmooth::io::Input::new("decoded", Box::new(Cursor::new(records))).unwrap()
    };
    let stepwise = |tile_workers: usize, decode_once: bool, decoded: Option<usize>| {
        let budget = MemoryBudget {
            tile_workers,
            decode_once,
            ..budget.clone()
        };
        let scratch = crate::support::MemoryScratch::default();
        let decoded = decoded.map(decoded_in);
        let mut run = BudgetRun::open(
            source(),
            decoded,
            &options,
            &budget,
            &scratch,
            &|_, _, _| {},
        )
        .unwrap();
        let order = BatchOrder::for_points(run.report().stats.points as u64, &options).unwrap();
        for group in 0..run.report().groups {
            let buckets = run.bucket_group(group, &scratch, &|_, _, _| {}).unwrap();
            for bucket in &buckets {
                let mut bytes = Vec::new();
                (scratch.open(&bucket.name).unwrap())
                    .read_to_end(&mut bytes)
                    .unwrap();
                scratch.remove(&bucket.name).unwrap();
                let tile = smoothed_elsewhere(&bucket.name, bytes, &options, order.as_ref());
                run.add_tile(bucket, &tile, &scratch, &|_, _, _| {})
                    .unwrap();
            }
        }
        let mut out = Cursor::new(Vec::new());
        let report = run.finish(&mut out, &scratch, &|_, _, _| {}).unwrap();
        assert!(scratch.files.lock().unwrap().is_empty());
        (out.into_inner(), report)
    };
    let (one, report) = stepwise(0, false, None);
    assert!(
        one == direct.get_ref()[..],
        "one tile at a time: smooth_within_budget's bytes"
    );
    let untimed = |mut r: colorsmooth::BudgetReport| {
        (r.stats.index_ms, r.stats.filter_ms) = (0.0, 0.0);
        r
    };
    assert_eq!(untimed(report), untimed(whole.clone()), "the same figures");
    let (two, shared) = stepwise(2, false, None);
    assert!(two == direct.get_ref()[..], "two at once: the same bytes");
    // The scan's decoded records kept for the later passes: the same
    // bytes, the records' size more temporary space, none left after.
    let (once, decoded) = stepwise(2, true, None);
    assert!(once == direct.get_ref()[..], "decoded once: the same bytes");
    assert_eq!(
        decoded.temp_bytes,
        shared.temp_bytes + 120_000 * 34,
        "{decoded:?}"
    );
    // Decoded elsewhere, three ranges of chunks (the browser's workers):
    // the same bytes, the records counted as temporary space.
    let (apart, elsewhere) = stepwise(2, false, Some(3));
    assert!(
        apart == direct.get_ref()[..],
        "decoded apart: the same bytes"
    );
    assert_eq!(elsewhere.temp_bytes, decoded.temp_bytes, "{elsewhere:?}");
    assert!(
        shared.tile_size < whole.tile_size && shared.tiles > whole.tiles,
        "{shared:?} against {whole:?}"
    );
    assert!(shared.planned_bytes <= 100 << 20, "{shared:?}");
    for r in [&whole, &shared] {
        assert!(
            r.planned_temp_bytes >= r.temp_bytes,
            "the planned disk bounds the used: {r:?}"
        );
    }

    // Colors that are not the tile's — another tile's, a point moved — are
    // refused before they are written.
    let scratch = crate::support::MemoryScratch::default();
    let mut run =
        BudgetRun::open(source(), None, &options, &budget, &scratch, &|_, _, _| {}).unwrap();
    let buckets = run.bucket_group(0, &scratch, &|_, _, _| {}).unwrap();
    let tile = smooth_bucket(&scratch, &buckets[0].name, &options, None).unwrap();
    let mut moved = tile.clone();
    *moved.indices.last_mut().unwrap() += 1;
    for (bucket, colors) in [(&buckets[1], &tile), (&buckets[0], &moved)] {
        let e = run
            .add_tile(bucket, colors, &scratch, &|_, _, _| {})
            .unwrap_err();
        assert!(e.to_string().contains("that are not its"), "{e}");
    }
    run.add_tile(&buckets[0], &tile, &scratch, &|_, _, _| {})
        .unwrap();
    run.abandon(&scratch);
    assert!(scratch.files.lock().unwrap().is_empty());

    let e = TileColors::from_bytes(b"CSCOLOR1 not a tile").unwrap_err();
    assert!(e.to_string().contains("not a tile's colors"), "{e}");
    let mut cut = TileColors {
        indices: vec![3],
        colors: vec![[1, 2, 3]],
        smoothed: vec![true],
        radius: vec![0.1],
        entropy: vec![f64::NAN],
        ..TileColors::default()
    }
    .to_bytes();
    cut.pop();
    let e = TileColors::from_bytes(&cut).unwrap_err();
    assert!(e.to_string().contains("not 1 records of 28"), "{e}");
}

/// A COPC's chunks (its octree's nodes, of variable size) decoded a range
/// at a time from each range's first point are its records decoded in
/// order; records of the wrong size are refused by name.
#[test]
fn a_copc_decoded_by_ranges_of_its_nodes_gives_its_records() {
    use colorsmooth::io::{Input, las::LasStream, stream::PointStream};
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let copc = std::fs::read(fixtures.join("lidar/pdal-1.2-with-color.copc.laz")).unwrap();
    let source = || Input::new("a.copc.laz", Box::new(Cursor::new(copc.clone()))).unwrap();
    let stream = LasStream::framed(source()).unwrap();
    let mut in_order = Vec::new();
    (stream.for_each_batch(&mut |_, records| {
        in_order.extend_from_slice(records);
        Ok(())
    }))
    .unwrap();
    for parts in [1, 2, 3, 5] {
        let ranges = PointStream::decode_ranges(source(), parts)
            .unwrap()
            .unwrap();
        assert!(
            ranges.len() <= parts && (parts == 1 || ranges.len() > 1),
            "{parts}: {ranges:?}"
        );
        let mut apart = Vec::new();
        for (first, points) in ranges {
            stream
                .decode_range(first, points, &mut apart, &mut |_| {})
                .unwrap();
        }
        assert!(apart == in_order, "{parts} ranges");
    }
    let e = refused_records(source(), &in_order[..in_order.len() - 1]);
    assert!(
        e.contains("the records decoded elsewhere (short) hold"),
        "{e}"
    );
    let e = stream
        .decode_range(1000, 100, &mut Vec::new(), &mut |_| {})
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("points 1000 to 1100 are past its 1065 points"),
        "{e}"
    );
}

/// The error of a run over `input` given `records` as its decoded records;
/// nothing is left in its scratch space.
fn refused_records(input: colorsmooth::io::Input, records: &[u8]) -> String {
    let records =
        colorsmooth::io::Input::new("short", Box::new(Cursor::new(records.to_vec()))).unwrap();
    let options = SmoothOptions::new(Filter::Gaussian, Method::Original).with_radius(100.0);
    let scratch = crate::support::MemoryScratch::default();
    let run = colorsmooth::BudgetRun::open(
        input,
        Some(records),
        &options,
        &MemoryBudget::new(64 << 20, None),
        &scratch,
        &|_, _, _| {},
    );
    assert!(scratch.files.lock().unwrap().is_empty());
    run.err().expect("refused").to_string()
}

/// A binary PLY's group bucketed apart, a range of records per part (as
/// the browser's tile workers bucket it): the parts' files in order are
/// the single pass's buckets, and the run writes the same bytes.
#[test]
fn a_group_bucketed_apart_by_ranges_of_records_gives_the_single_pass_s_buckets() {
    use colorsmooth::{BatchOrder, BudgetRun, Scratch, bucket_part, part_names};
    use std::io::Read;
    let (_, ply) = noisy_scene_ply(120, 90, 5);
    let options = SmoothOptions::new(Filter::Bilateral, Method::Variation).with_radius(0.06);
    let source =
        || colorsmooth::io::Input::new("scene.ply", Box::new(Cursor::new(ply.clone()))).unwrap();
    let budget = MemoryBudget {
        tile_workers: 3,
        ..MemoryBudget::new(256 << 20, Some(0.4))
    };
    let single = crate::support::MemoryScratch::default();
    let mut direct = Cursor::new(Vec::new());
    smooth_within_budget(
        source(),
        &mut direct,
        &options,
        &budget,
        &single,
        None,
        &|_, _, _| {},
    )
    .unwrap();
    let scratch = crate::support::MemoryScratch::default();
    let mut run =
        BudgetRun::open(source(), None, &options, &budget, &scratch, &|_, _, _| {}).unwrap();
    assert!(run.bucketing_jobs(0, 1).is_none(), "one part is no split");
    let order = BatchOrder::for_points(run.report().stats.points as u64, &options).unwrap();
    let read = |name: &str| {
        let mut bytes = Vec::new();
        scratch.open(name).unwrap().read_to_end(&mut bytes).unwrap();
        bytes
    };
    let mut tiles = 0;
    for group in 0..run.report().groups {
        let jobs = run
            .bucketing_jobs(group, 3)
            .expect("a PLY buckets by ranges");
        assert_eq!(
            jobs.iter().map(|j| j.count).sum::<u64>(),
            run.report().stats.points as u64
        );
        let counts: Vec<_> = (jobs.iter())
            .map(|job| bucket_part(source(), job, &scratch, &|_, _, _| {}).unwrap())
            .collect();
        let buckets = run.add_bucketed(group, &counts, &scratch).unwrap();
        assert!(buckets.len() > 1, "{buckets:?}");
        for bucket in &buckets {
            let bytes: Vec<u8> = part_names(&bucket.name, 3)
                .iter()
                .flat_map(|n| read(n))
                .collect();
            for name in part_names(&bucket.name, 3) {
                scratch.remove(&name).unwrap();
            }
            let tile = smoothed_elsewhere(&bucket.name, bytes, &options, order.as_ref());
            run.add_tile(bucket, &tile, &scratch, &|_, _, _| {})
                .unwrap();
            tiles += 1;
        }
    }
    let mut out = Cursor::new(Vec::new());
    let report = run.finish(&mut out, &scratch, &|_, _, _| {}).unwrap();
    assert!(
        out.into_inner() == direct.into_inner(),
        "the single pass's bytes"
    );
    assert_eq!(report.tiles, tiles);
    assert!(
        scratch.files.lock().unwrap().is_empty(),
        "{:?}",
        scratch.files.lock().unwrap().keys()
    );
}

/// A bucket's `bytes` smoothed in a scratch space of its own, as another
/// instance smooths it, its colors passed back as bytes.
fn smoothed_elsewhere(
    name: &str,
    bytes: Vec<u8>,
    options: &SmoothOptions,
    order: Option<&colorsmooth::BatchOrder>,
) -> colorsmooth::TileColors {
    let elsewhere = crate::support::MemoryScratch::default();
    elsewhere
        .files
        .lock()
        .unwrap()
        .insert(name.to_string(), bytes);
    let colors = colorsmooth::smooth_bucket(&elsewhere, name, options, order).unwrap();
    colorsmooth::TileColors::from_bytes(&colors.to_bytes()).unwrap()
}
