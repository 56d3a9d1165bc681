//! SPEC §11's set of files, as a survey delivered in tiles: real files cut
//! into parts (by boxes, by ranges of their records; LAS beside LAZ, COPC
//! parts too) smooth as one set to the colors of one run over all their
//! points, each part written back as the file the whole run would write
//! for its points; files in other coordinate systems are refused by name.

use colorsmooth::io::las::{LasFile, LasStream};
use colorsmooth::io::{Input, Sink};
use colorsmooth::{
    CloudFile, Error, Filter, Folder, MemoryBudget, Method, PointCloud, SmoothOptions,
    local_positions, smooth, smooth_in_tiles, smooth_set_within_budget,
};

fn fixture(name: &str) -> Vec<u8> {
    let path = format!("{}/tests/fixtures/lidar/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn las_of(bytes: &[u8]) -> LasFile {
    match CloudFile::parse(bytes).unwrap() {
        CloudFile::Las(las) => las,
        _ => panic!("a LAS file"),
    }
}

fn input(name: &str, bytes: Vec<u8>) -> Input {
    Input::new(name, Box::new(std::io::Cursor::new(bytes))).unwrap()
}

/// Each record's coordinates, scaled by the header.
fn coordinates(bytes: &[u8], las: &LasFile) -> Vec<[f64; 3]> {
    let f64_at = |at: usize| f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
    let i32_at = |r: &[u8], at: usize| i32::from_le_bytes(r[at..at + 4].try_into().unwrap());
    (las.records().chunks_exact(las.record_length()))
        .map(|r| {
            [0, 1, 2].map(|k| i32_at(r, 4 * k) as f64 * f64_at(131 + 8 * k) + f64_at(155 + 8 * k))
        })
        .collect()
}

/// Each of the files `names` (the same points), framed for writing parts
/// and parsed.
fn sources(names: &[&str]) -> Vec<(LasStream, LasFile)> {
    (names.iter())
        .map(|name| {
            let bytes = fixture(name);
            (
                LasStream::framed(input(name, bytes.clone())).unwrap(),
                las_of(&bytes),
            )
        })
        .collect()
}

/// The file of the records `indices` of `las`, written by `writer` (a
/// LAS or a LAZ of the same points): a plain file of their own.
fn part(writer: &LasStream, las: &LasFile, indices: &[usize]) -> Vec<u8> {
    let length = las.record_length();
    let records: Vec<u8> = (indices.iter())
        .flat_map(|&i| las.records()[i * length..(i + 1) * length].iter().copied())
        .collect();
    let mut out = std::io::Cursor::new(Vec::new());
    writer.write_records(&records, &mut out).unwrap();
    out.into_inner()
}

/// How a file is cut: 2 × 2 boxes (split off the middle, so that no
/// point lies on a cut), or three ranges of its records in order.
fn cuts(points: &[[f64; 3]]) -> [Vec<Vec<usize>>; 2] {
    let (lo, hi) = (0..2).fold(([f64::MAX; 2], [f64::MIN; 2]), |(lo, hi), k| {
        let values = points.iter().map(|p| p[k]);
        let (mut l, mut h) = (lo, hi);
        l[k] = values.clone().fold(f64::MAX, f64::min);
        h[k] = values.fold(f64::MIN, f64::max);
        (l, h)
    });
    let cut = [0, 1].map(|k| lo[k] + 0.4713 * (hi[k] - lo[k]));
    let mut boxes = vec![Vec::new(); 4];
    for (i, p) in points.iter().enumerate() {
        boxes[usize::from(p[0] >= cut[0]) + 2 * usize::from(p[1] >= cut[1])].push(i);
    }
    let n = points.len();
    let ranges = [0..n / 3, n / 3..n * 2 / 3, n * 2 / 3..n]
        .map(|r| r.collect())
        .to_vec();
    [boxes, ranges]
}

/// Smooths `parts` as a set with `options` in tiles of `side`, each part
/// written to memory: the outputs' bytes.
fn smooth_set(parts: &[(String, Vec<u8>)], options: &SmoothOptions, side: f64) -> Vec<Vec<u8>> {
    let dir = std::env::temp_dir().join(format!("colorsmooth-survey-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let inputs = (parts.iter())
        .map(|(name, bytes)| input(name, bytes.clone()))
        .collect();
    let mut outs: Vec<std::io::Cursor<Vec<u8>>> = parts
        .iter()
        .map(|_| std::io::Cursor::new(Vec::new()))
        .collect();
    let mut sinks: Vec<&mut dyn Sink> = outs.iter_mut().map(|o| o as &mut dyn Sink).collect();
    let budget = MemoryBudget::new(1 << 30, Some(side));
    smooth_set_within_budget(
        inputs,
        &mut sinks,
        false,
        options,
        &budget,
        &Folder(dir.clone()),
        &|_, _, _| {},
    )
    .unwrap();
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert!(
        left.is_empty(),
        "the run leaves nothing in its scratch folder"
    );
    std::fs::remove_dir_all(&dir).unwrap();
    outs.into_iter().map(|o| o.into_inner()).collect()
}

#[test]
fn a_real_file_cut_into_parts_smooths_as_a_set_to_one_run_over_all_its_points() {
    // Files of the same points, whose parts a set mixes: autzen's extract
    // as a LAS, a LAZ and a LAS with extra bytes; a COPC with 16-bit colors
    // (×256); a LAS with ×256 colors.
    let autzen = [
        "pdal-1.2-with-color.las",
        "pdal-laszip-generated.laz",
        "pdal-extrabytes.las",
    ];
    for (names, radius) in [
        (&autzen[..], 150.0),
        (&["pdal-autzen_clip_native.copc.laz"][..], 20.0),
        (&["pdal-sample_c_thin.las"][..], 3.0),
    ] {
        let name = names[0];
        let sources = sources(names);
        let bytes = fixture(name);
        let las = las_of(&bytes);
        let points = coordinates(&bytes, &las);
        let extent = (0..2)
            .map(|k| {
                let v = points.iter().map(|p| p[k]);
                v.clone().fold(f64::MIN, f64::max) - v.fold(f64::MAX, f64::min)
            })
            .fold(0.0, f64::max);
        for (cut, parts) in cuts(&points).into_iter().enumerate() {
            let files: Vec<(String, Vec<u8>)> = (parts.iter().enumerate())
                .map(|(k, indices)| {
                    let (writer, file) = &sources[k % sources.len()];
                    (format!("{name} part {k}"), part(writer, file, indices))
                })
                .collect();
            // One origin for the set: ⌊the least header minimum⌋.
            let origin = (files.iter()).fold([f64::MAX; 3], |o, (_, b)| {
                let own = las_of(b).origin();
                [0, 1, 2].map(|k| o[k].min(own[k]))
            });
            let cloud =
                PointCloud::new(local_positions(&points, origin), las.cloud().colors.clone())
                    .unwrap();
            let side = extent / 2.7;
            let mut methods = vec![
                SmoothOptions::new(Filter::Bilateral, Method::Original)
                    .with_radius(radius)
                    .with_sigma_c(25.0),
                SmoothOptions::new(Filter::Gaussian, Method::Discrimination).with_radius(radius),
                SmoothOptions::new(Filter::Gaussian, Method::Variation).with_radius(radius),
                SmoothOptions::new(Filter::Lattice, Method::Original).with_radius(radius),
            ];
            if cut == 1 {
                // Parts in the file's order: batch's walk is the file's.
                methods.push(SmoothOptions::new(Filter::Mean, Method::Batch).with_radius(radius));
            }
            for options in methods {
                let what = format!(
                    "{name}, cut {cut}, {:?} {:?}",
                    options.filter, options.method
                );
                let whole = match options.method {
                    Method::Batch => smooth_in_tiles(&cloud, &options, side, &|_| {}).unwrap(),
                    _ => smooth(&cloud, &options).unwrap(),
                };
                assert!(
                    whole.smoothed.iter().any(|&s| s),
                    "{what}: something smoothed"
                );
                let outputs = smooth_set(&files, &options, side);
                for (k, (indices, out)) in parts.iter().zip(&outputs).enumerate() {
                    // The part as the whole run writes its points.
                    let (writer, file) = &sources[k % sources.len()];
                    let mut smoothed = file.clone();
                    smoothed.set_colors(&whole.colors, &whole.smoothed).unwrap();
                    let expected = part(writer, &smoothed, indices);
                    assert!(out == &expected, "{what}: part {k}'s bytes");
                }
            }
        }
    }
}

#[test]
fn files_in_other_coordinate_systems_or_frames_are_refused_by_name() {
    let named = fixture("pdal-1.2-with-color.copc.laz");
    let unnamed = fixture("pdal-1.2-with-color.las");
    let mut gray = unnamed.clone();
    gray[104] = 1; // point format 1: no colors
    let system = colorsmooth::io::las::coordinate_system(&input("copc", named.clone())).unwrap();
    // A compound system (NAD83 / Oregon LCC + NAVD88) names no code of its own.
    assert!(
        system
            .wkt
            .as_ref()
            .is_some_and(|w| w.starts_with("COMPD_CS")),
        "{system:?}"
    );
    assert_eq!(system.epsg, None);
    let options = SmoothOptions::new(Filter::Mean, Method::Original).with_radius(150.0);
    let dir = std::env::temp_dir().join(format!("colorsmooth-survey-crs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let budget = MemoryBudget::new(1 << 30, None);
    let run = |inputs: Vec<Input>, any: bool| {
        let mut outs: Vec<std::io::Cursor<Vec<u8>>> = inputs
            .iter()
            .map(|_| std::io::Cursor::new(Vec::new()))
            .collect();
        let mut sinks: Vec<&mut dyn Sink> = outs.iter_mut().map(|o| o as &mut dyn Sink).collect();
        smooth_set_within_budget(
            inputs,
            &mut sinks,
            any,
            &options,
            &budget,
            &Folder(dir.clone()),
            &|_, _, _| {},
        )
    };
    let both = || {
        vec![
            input("named.laz", named.clone()),
            input("unnamed.las", unnamed.clone()),
        ]
    };
    let e = run(both(), false).unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, Error::NotOneSet { .. }), "{e}");
    for part in [
        "named.laz",
        "unnamed.las",
        "COMPD_CS",
        "no coordinate system",
        "--any-crs",
    ] {
        assert!(text.contains(part), "{text}: names {part}");
    }
    // Taken as they are when asked.
    run(both(), true).unwrap();
    // A file without colors is named.
    let ply = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n".to_vec();
    let e = run(
        vec![
            input("colored.las", unnamed.clone()),
            input("gray.ply", ply),
        ],
        false,
    )
    .unwrap_err();
    assert!(
        matches!(&e, Error::InFile { file, .. } if file == "gray.ply"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The survey's jobs (plan from headers, a bucket job per file, the tile
/// jobs, a write job per file), run here one after the other as a cluster
/// would run them, give each part the bytes of the one run over all the
/// points; a plan from a job's memory, and a file whose points leave its
/// header's bounds.
#[test]
fn a_survey_s_jobs_give_the_one_run_s_files_and_refuse_points_outside_a_header() {
    use colorsmooth::{
        JobSize, bucket_survey_file, plan_survey, run_survey_tile, write_survey_file,
    };
    let names = [
        "pdal-1.2-with-color.las",
        "pdal-laszip-generated.laz",
        "pdal-extrabytes.las",
    ];
    let sources = sources(&names);
    let bytes = fixture(names[0]);
    let las = las_of(&bytes);
    let points = coordinates(&bytes, &las);
    let dir = std::env::temp_dir().join(format!("colorsmooth-survey-jobs-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("work")).unwrap();
    let [boxes, _] = cuts(&points);
    let paths: Vec<std::path::PathBuf> = (boxes.iter().enumerate())
        .map(|(k, indices)| {
            let (writer, file) = &sources[k % sources.len()];
            let path = dir.join(format!(
                "part{k}.{}",
                if k % 3 == 1 { "laz" } else { "las" }
            ));
            std::fs::write(&path, part(writer, file, indices)).unwrap();
            path
        })
        .collect();
    let origin = (paths.iter()).fold([f64::MAX; 3], |o, p| {
        let own = las_of(&std::fs::read(p).unwrap()).origin();
        [0, 1, 2].map(|k| o[k].min(own[k]))
    });
    let cloud =
        PointCloud::new(local_positions(&points, origin), las.cloud().colors.clone()).unwrap();
    for (options, size) in [
        (
            SmoothOptions::new(Filter::Gaussian, Method::Variation).with_radius(150.0),
            JobSize::Side(500.0),
        ),
        (
            SmoothOptions::new(Filter::Lattice, Method::Original).with_radius(150.0),
            JobSize::Memory((64 << 20) + 400 * 160),
        ),
    ] {
        let plan = plan_survey(&paths, &options, size, &dir.join("work"), false, false).unwrap();
        assert_eq!(plan.points, points.len() as u64);
        assert_eq!(plan.origin, origin, "the least header minimum");
        assert!(plan.tiles.len() > 1, "{} tiles", plan.tiles.len());
        for k in 0..paths.len() {
            let done = bucket_survey_file(&plan, k, &|_, _, _| {}).unwrap();
            let text = serde_json::to_string(&done).unwrap();
            std::fs::write(
                plan.work.join(colorsmooth::SurveyPlan::bucketed_name(k)),
                text,
            )
            .unwrap();
        }
        for t in 0..plan.tiles.len() {
            let colors = run_survey_tile(&plan, t).unwrap();
            let bytes = colorsmooth::survey_tile_bytes(&plan, t, &colors);
            std::fs::write(plan.work.join(colorsmooth::SurveyPlan::tile_name(t)), bytes).unwrap();
        }
        let whole = smooth(&cloud, &options).unwrap();
        let scratch = dir.join("scratch");
        std::fs::create_dir_all(&scratch).unwrap();
        for (k, indices) in boxes.iter().enumerate() {
            let mut out = std::io::Cursor::new(Vec::new());
            write_survey_file(&plan, k, &mut out, &Folder(scratch.clone()), &|_, _, _| {}).unwrap();
            let (writer, file) = &sources[k % sources.len()];
            let mut smoothed = file.clone();
            smoothed.set_colors(&whole.colors, &whole.smoothed).unwrap();
            let what = format!("{:?}, part {k}", options.filter);
            assert!(
                out.into_inner() == part(writer, &smoothed, indices),
                "{what}: bytes"
            );
        }
        assert_eq!(
            std::fs::read_dir(&scratch).unwrap().count(),
            0,
            "the write leaves nothing"
        );
        // A tile job before its files' bucket jobs is named.
        std::fs::remove_file(plan.work.join(colorsmooth::SurveyPlan::bucketed_name(0))).unwrap();
        let e = run_survey_tile(&plan, plan.files[0].buckets[0]).unwrap_err();
        assert!(e.to_string().contains("has its bucket job run?"), "{e}");
    }
    // A header whose bounds are tighter than its points: refused by name.
    let mut tight = std::fs::read(&paths[0]).unwrap();
    let max_x = f64::from_le_bytes(tight[179..187].try_into().unwrap());
    let min_x = f64::from_le_bytes(tight[187..195].try_into().unwrap());
    // Half a foot in from its farthest point: within the halo of its own
    // tile, so only the scan's check against the header finds it.
    assert!(max_x - min_x > 1.0);
    tight[179..187].copy_from_slice(&(max_x - 0.5).to_le_bytes());
    std::fs::write(&paths[0], tight).unwrap();
    let options = SmoothOptions::new(Filter::Mean, Method::Original).with_radius(150.0);
    let plan = plan_survey(
        &paths,
        &options,
        JobSize::Side(500.0),
        &dir.join("work"),
        false,
        false,
    )
    .unwrap();
    let e = bucket_survey_file(&plan, 0, &|_, _, _| {}).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("part0.las") && text.contains("outside its header's bounds"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
