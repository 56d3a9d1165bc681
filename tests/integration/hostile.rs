//! Hostile files through every reader path (issue 40): the whole run, the
//! run within a memory budget (a LAZ decoded at every pass, as natively,
//! once, as in wasm, or apart by ranges of chunks, as over the browser's
//! workers) and a tile plan give each file the same
//! outcome — the same message for a file refused (chunk, byte offset and
//! counts as the whole reader names them), the same bytes for one read —
//! and none aborts on a count that would ask for gigabytes.

use std::io::Cursor;
use std::path::Path;

use colorsmooth::{
    CloudFile, Filter, Folder, JobSize, MemoryBudget, Method, SmoothOptions, merge_jobs, plan_jobs,
    run_job, smooth, smooth_within_budget,
};

/// A LAZ of point format `format` (3, or 7: layered chunks) with `n`
/// points on a grid in chunks of `chunk` points, noisy 16-bit colors.
fn laz(format: u8, n: u32, chunk: u32) -> Vec<u8> {
    let length: u16 = if format == 3 { 34 } else { 36 };
    let rgb_at = if format == 3 { 28 } else { 30 };
    let side = (n as f64).sqrt().ceil() as u32;
    let mut records = Vec::new();
    for i in 0..n {
        let mut record = vec![0u8; length as usize];
        let (x, y) = ((i % side) as i32 * 20, (i / side) as i32 * 20);
        let z = ((i % 7) * 3) as i32;
        for (k, v) in [x, y, z].iter().enumerate() {
            record[4 * k..4 * k + 4].copy_from_slice(&v.to_le_bytes());
        }
        if format == 7 {
            record[14] = 0x11; // one return of one
        }
        for b in 0..3 {
            let level = ((i * 37 + b * 91) % 200 + 30) as u16 * 257;
            record[rgb_at + 2 * b as usize..rgb_at + 2 + 2 * b as usize]
                .copy_from_slice(&level.to_le_bytes());
        }
        records.extend_from_slice(&record);
    }
    let extent = side as f64 * 0.02;
    let bounds = [[0.0, extent], [0.0, extent], [0.0, 0.02]];
    crate::support::las_file(format, &records, Some(chunk), bounds)
}

/// Where a LAZ's chunk table is, and its entries' byte counts (fixed-size
/// chunks: a count of points is not stored).
fn chunk_table(bytes: &[u8]) -> (usize, Vec<u64>) {
    let data_start = u32::from_le_bytes(bytes[96..100].try_into().unwrap()) as usize;
    let table = i64::from_le_bytes(bytes[data_start..data_start + 8].try_into().unwrap()) as usize;
    let entries = u32::from_le_bytes(bytes[table + 4..table + 8].try_into().unwrap());
    let read = laz::laszip::ChunkTable::read(&mut Cursor::new(&bytes[table..]), false).unwrap();
    let sizes: Vec<u64> = read.as_ref().iter().map(|e| e.byte_count).collect();
    assert_eq!(sizes.len(), entries as usize);
    (table, sizes)
}

/// The laszip VLR of a LAZ with one VLR.
fn laszip_vlr(bytes: &[u8]) -> laz::LazVlr {
    let header_size = u16::from_le_bytes(bytes[94..96].try_into().unwrap()) as usize;
    let len = u16::from_le_bytes(
        bytes[header_size + 20..header_size + 22]
            .try_into()
            .unwrap(),
    ) as usize;
    laz::LazVlr::from_buffer(&bytes[header_size + 54..header_size + 54 + len]).unwrap()
}

/// `bytes` with its chunk table written again with `sizes`.
fn with_chunk_sizes(bytes: &[u8], sizes: &[u64]) -> Vec<u8> {
    let (table, _) = chunk_table(bytes);
    let mut out = bytes[..table].to_vec();
    let mut t = laz::laszip::ChunkTable::default();
    for &s in sizes {
        t.push(laz::laszip::ChunkTableEntry {
            point_count: 0,
            byte_count: s,
        });
    }
    t.write_to(&mut out, &laszip_vlr(bytes)).unwrap();
    out
}

/// The hostile corpus: (name, file name, bytes).
fn corpus() -> Vec<(&'static str, &'static str, Vec<u8>)> {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut files = Vec::new();
    for format in [3u8, 7] {
        let good = laz(format, 12_000, 1_000);
        let (table, sizes) = chunk_table(&good);
        let named = |what: &'static str| match format {
            3 => what,
            _ => Box::leak(format!("{what} (format 7)").into_boxed_str()),
        };
        files.push((named("good"), "a.laz", good.clone()));
        let mut huge = good.clone();
        huge[table + 4..table + 8].copy_from_slice(&4_294_967_280u32.to_le_bytes());
        files.push((named("chunk table of 4294967280 chunks"), "a.laz", huge));
        let mut swapped = sizes.clone();
        swapped.swap(2, 3);
        files.push((
            named("chunk table with two entries swapped"),
            "a.laz",
            with_chunk_sizes(&good, &swapped),
        ));
        let mut shrunk = sizes.clone();
        shrunk[4] -= 10;
        files.push((
            named("chunk table with an entry shrunk"),
            "a.laz",
            with_chunk_sizes(&good, &shrunk),
        ));
        let mut shifted = sizes.clone();
        shifted.rotate_right(1);
        files.push((
            named("chunk table shifted"),
            "a.laz",
            with_chunk_sizes(&good, &shifted),
        ));
        let cut = good[..table * 6 / 10].to_vec();
        files.push((named("cut in its chunks"), "a.laz", cut));
        let mut more = good.clone();
        match format {
            3 => more[107..111].copy_from_slice(&12_500u32.to_le_bytes()),
            _ => more[247..255].copy_from_slice(&12_500u64.to_le_bytes()),
        }
        files.push((
            named("header declaring 500 points more than its chunks"),
            "a.laz",
            more,
        ));
        if format == 7 {
            let data_start = u32::from_le_bytes(good[96..100].try_into().unwrap()) as usize;
            let mut layer = good.clone();
            let first_layer = data_start + 8 + 36 + 4;
            layer[first_layer..first_layer + 4].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
            files.push((named("first layer of 0xFFFFFFF0 bytes"), "a.laz", layer));
        }
    }
    let las = std::fs::read(fixtures.join("las/scan_1_2_format2.las")).unwrap();
    files.push((
        "LAS cut in its points",
        "a.las",
        las[..las.len() - 100].to_vec(),
    ));
    let copc = std::fs::read(fixtures.join("lidar/pdal-1.2-with-color.copc.laz")).unwrap();
    let mut cut_copc = copc.clone();
    let data_start = u32::from_le_bytes(copc[96..100].try_into().unwrap()) as usize;
    cut_copc.drain(data_start + 3000..data_start + 3400);
    files.push(("COPC with a chunk cut", "a.copc.laz", cut_copc));
    let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
    files.push((
        "PLY of 100 vertices holding 60",
        "a.ply",
        [&ply[..], &vec![1u8; 60 * 15]].concat(),
    ));
    let pcd = b"VERSION .7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 100\nHEIGHT 1\nPOINTS 100\nDATA binary\n";
    files.push((
        "PCD of 100 points holding 60",
        "a.pcd",
        [&pcd[..], &vec![1u8; 60 * 16]].concat(),
    ));
    files
}

/// What a path gives a file: its bytes, or its error's message.
fn whole(bytes: &[u8], options: &SmoothOptions) -> Result<Vec<u8>, String> {
    let mut file = CloudFile::parse(bytes).map_err(|e| e.to_string())?;
    let out = smooth(file.cloud(), options).map_err(|e| e.to_string())?;
    file.set_colors(&out.colors, &out.smoothed)
        .map_err(|e| e.to_string())?;
    file.to_bytes(None).map_err(|e| e.to_string())
}

/// The run within a budget, a LAZ's records decoded once (as the binding
/// runs it) or at every pass.
fn within_budget(
    bytes: &[u8],
    options: &SmoothOptions,
    scratch: &Path,
    decode_once: bool,
) -> Result<Vec<u8>, String> {
    let input = colorsmooth::io::Input::new("input", Box::new(Cursor::new(bytes.to_vec())))
        .map_err(|e| e.to_string())?;
    let mut out = Cursor::new(Vec::new());
    let budget = MemoryBudget {
        decode_once,
        ..MemoryBudget::new(64 << 20, Some(0.6))
    };
    smooth_within_budget(
        input,
        &mut out,
        options,
        &budget,
        &Folder(scratch.into()),
        None,
        &|_, _, _| {},
    )
    .map_err(|e| e.to_string())?;
    Ok(out.into_inner())
}

/// The run within a budget over records decoded apart, two ranges of
/// chunks (as the browser's workers decode them; a LAZ whose chunks cannot
/// be decoded apart is decoded once, as the browser falls back to).
fn decoded_apart(bytes: &[u8], options: &SmoothOptions, dir: &Path) -> Result<Vec<u8>, String> {
    use colorsmooth::io::{Input, las::LasStream, stream::PointStream};
    let e = |e: colorsmooth::Error| e.to_string();
    let source = || Input::new("input", Box::new(Cursor::new(bytes.to_vec())));
    let Some(ranges) = PointStream::decode_ranges(source().map_err(e)?, 2).map_err(e)? else {
        return within_budget(bytes, options, dir, true);
    };
    let mut records = Vec::new();
    for (first, points) in ranges {
        (LasStream::framed(source().map_err(e)?).map_err(e)?)
            .decode_range(first, points, &mut records, &mut |_| {})
            .map_err(e)?;
    }
    let decoded = Input::new("decoded", Box::new(Cursor::new(records))).map_err(e)?;
    let budget = MemoryBudget::new(64 << 20, Some(0.6));
    let scratch = Folder(dir.into());
    let run = colorsmooth::BudgetRun::open(
        source().map_err(e)?,
        Some(decoded),
        options,
        &budget,
        &scratch,
        &|_, _, _| {},
    )
    .map_err(e)?;
    let mut out = Cursor::new(Vec::new());
    crate::support::smooth_here(run, &mut out, options, &scratch).map_err(e)?;
    Ok(out.into_inner())
}

fn planned(
    bytes: &[u8],
    name: &str,
    options: &SmoothOptions,
    dir: &Path,
) -> Result<Vec<u8>, String> {
    let input = dir.join(name);
    std::fs::write(&input, bytes).unwrap();
    let e = |e: colorsmooth::Error| e.to_string();
    let buckets = dir.join("buckets");
    std::fs::create_dir_all(&buckets).unwrap();
    let plan =
        plan_jobs(&input, options, JobSize::Side(0.6), &buckets, &|_, _, _| {}).map_err(e)?;
    let jobs = dir.join("jobs");
    std::fs::create_dir_all(&jobs).unwrap();
    for job in 0..plan.jobs.len() {
        let tile = run_job(&plan, job).map_err(e)?;
        std::fs::write(
            jobs.join(colorsmooth::job_file_name(job)),
            colorsmooth::job_file_bytes(&plan, job, &tile),
        )
        .unwrap();
    }
    let mut out = Cursor::new(Vec::new());
    merge_jobs(
        &plan,
        &jobs,
        &mut out,
        None,
        &Folder(dir.into()),
        &|_, _, _| {},
    )
    .map_err(e)?;
    Ok(out.into_inner())
}

/// An outcome, short: the message, or the bytes' length and a checksum.
fn show(outcome: &Result<Vec<u8>, String>) -> String {
    match outcome {
        Ok(bytes) => format!(
            "{} bytes, sum {}",
            bytes.len(),
            bytes.iter().map(|&b| b as u64).sum::<u64>()
        ),
        Err(message) => message.clone(),
    }
}

#[test]
fn hostile_files_get_one_outcome_on_every_reader_path() {
    let dir = std::env::temp_dir().join(format!("colorsmooth-hostile-{}", std::process::id()));
    let options = SmoothOptions::new(Filter::Gaussian, Method::Original).with_radius(0.05);
    let mut differ = Vec::new();
    for (name, file, bytes) in corpus() {
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let outcomes = [
            whole(&bytes, &options),
            within_budget(&bytes, &options, &dir, false),
            within_budget(&bytes, &options, &dir, true),
            planned(&bytes, file, &options, &dir),
            decoded_apart(&bytes, &options, &dir),
        ];
        let shown = outcomes.each_ref().map(show);
        eprintln!(
            "{name}:\n  whole:  {}\n  budget: {}\n  decoded once: {}\n  plan:   {}\n  decoded apart: {}",
            shown[0], shown[1], shown[2], shown[3], shown[4]
        );
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert!(
            left.iter().all(|n| n != "records.bin" && n != "colors.bin"),
            "{name}: left {left:?}"
        );
        if shown.iter().any(|s| s != &shown[0]) {
            differ.push(name);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(differ.is_empty(), "outcomes differ: {differ:?}");
}
