//! Real files from PDAL's and las-rs's test data (`tests/fixtures/lidar`,
//! with their licences): each smoothed with the colors the PLY path gives on
//! the same levels, read back in its own convention (SPEC §9 revision 3),
//! every other dimension, VLR and EVLR kept; a COPC's hierarchy walked and
//! checked against the new chunks.

use colorsmooth::io::las::LasFile;
use colorsmooth::ply::{Format, PlyFile};
use colorsmooth::{CloudFile, Encoding, Error, Filter, Method, SmoothOptions, WideLevels, smooth};

fn fixture(name: &str) -> Vec<u8> {
    let path = format!("{}/tests/fixtures/lidar/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The colored LAS/LAZ/COPC files, the convention their values are in,
/// whether they are COPC, and a radius that gives their points about ten
/// neighbours (the autzen extracts hold a point every 100 feet or so,
/// sample_c a few per foot).
const LAS_FILES: [(&str, WideLevels, bool, f64); 11] = [
    (
        "pdal-1.2-with-color.las",
        WideLevels::EightBit,
        false,
        AUTZEN,
    ),
    ("pdal-interesting.las", WideLevels::EightBit, false, AUTZEN),
    ("pdal-sample_c_thin.las", WideLevels::Times256, false, 3.0),
    ("pdal-extrabytes.las", WideLevels::EightBit, false, AUTZEN),
    (
        "pdal-laszip-generated.laz",
        WideLevels::EightBit,
        false,
        AUTZEN,
    ),
    (
        "pdal-liblas-generated.laz",
        WideLevels::EightBit,
        false,
        AUTZEN,
    ),
    (
        "pdal-1.2-with-color.copc.laz",
        WideLevels::EightBit,
        true,
        AUTZEN,
    ),
    (
        "pdal-autzen_clip_native.copc.laz",
        WideLevels::Times256,
        true,
        20.0,
    ),
    ("las-rs-autzen.copc.laz", WideLevels::Times256, true, 400.0),
    ("las-rs-extrabytes.laz", WideLevels::EightBit, false, AUTZEN),
    // The same file with every color value v written as v·257 (full scale),
    // as a converter that scales 8-bit levels properly writes it.
    (
        "pdal-1.2-with-color.las+257",
        WideLevels::Times257,
        false,
        AUTZEN,
    ),
];

const AUTZEN: f64 = 150.0;

/// A bilateral with a σc that lets colors mix.
fn options(radius: f64) -> SmoothOptions {
    SmoothOptions::new(Filter::Bilateral, Method::Original)
        .with_radius(radius)
        .with_sigma_c(25.0)
}

fn las_bytes(name: &str) -> Vec<u8> {
    match name.strip_suffix("+257") {
        None => fixture(name),
        Some(base) => {
            let mut bytes = fixture(base);
            let las = las_of(&CloudFile::parse(&bytes).unwrap());
            let start = u32::from_le_bytes(bytes[96..100].try_into().unwrap()) as usize;
            for i in 0..las.cloud().len() {
                let at = start + i * las.record_length() + rgb_at(&las);
                for k in 0..3 {
                    let v = u16_at(&bytes, at + 2 * k) * 257;
                    bytes[at + 2 * k..at + 2 * k + 2].copy_from_slice(&v.to_le_bytes());
                }
            }
            bytes
        }
    }
}

fn las_of(file: &CloudFile) -> LasFile {
    match file {
        CloudFile::Las(las) => las.clone(),
        _ => panic!("a LAS file"),
    }
}

fn rgb_at(las: &LasFile) -> usize {
    match las.point_format() {
        2 => 20,
        3 | 5 => 28,
        _ => 30,
    }
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
}

#[test]
fn real_las_laz_and_copc_files_smooth_like_the_ply_path_and_keep_everything_else() {
    for (name, convention, copc, radius) in LAS_FILES {
        let bytes = las_bytes(name);
        let mut file = CloudFile::parse(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        let before = las_of(&file);
        assert_eq!(before.color_levels(), convention, "{name}");
        assert_eq!(before.is_copc(), copc, "{name}");
        // The levels are the values (8-bit) or their high bytes.
        let rgb = rgb_at(&before);
        for (record, color) in before
            .records()
            .chunks(before.record_length())
            .zip(&file.cloud().colors)
        {
            let values = [0, 1, 2].map(|k| u16_at(record, rgb + 2 * k));
            let levels = match convention {
                WideLevels::EightBit => values.map(|v| v as u8),
                _ => values.map(|v| (v >> 8) as u8),
            };
            assert_eq!(&levels, color, "{name}");
        }
        if let Some(base) = name.strip_suffix("+257") {
            let eight_bit = CloudFile::parse(&fixture(base)).unwrap();
            assert_eq!(
                file.cloud().colors,
                eight_bit.cloud().colors,
                "{name}: the same levels"
            );
        }
        let out = smooth(file.cloud(), &options(radius)).unwrap();
        let changed = (out.colors.iter().zip(&file.cloud().colors))
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            changed * 4 > file.cloud().len(),
            "{name}: {changed} colors changed"
        );
        // The PLY path on the same levels gives the same colors.
        let ply = PlyFile::from_cloud(file.cloud(), "the same cloud");
        let ply = CloudFile::parse(&ply.to_bytes(Format::BinaryLittleEndian)).unwrap();
        assert_eq!(
            smooth(ply.cloud(), &options(radius)).unwrap().colors,
            out.colors,
            "{name}"
        );

        file.set_colors(&out.colors, &out.smoothed).unwrap();
        let written = file.to_bytes(None).unwrap();
        let back = CloudFile::parse(&written).unwrap_or_else(|e| panic!("{name} written: {e}"));
        let after = las_of(&back);
        assert_eq!(back.cloud().colors, out.colors, "{name}");
        assert_eq!(back.cloud().positions, file.cloud().positions, "{name}");
        assert_eq!(
            after.color_levels(),
            convention,
            "{name}: the convention survives"
        );
        assert_eq!(back.encoding(), file.encoding(), "{name}");
        // Every record byte but the colors, each new value in the file's convention.
        for (i, (a, b)) in (before.records().chunks(before.record_length()))
            .zip(after.records().chunks(after.record_length()))
            .enumerate()
        {
            assert_eq!(
                (&a[..rgb], &a[rgb + 6..]),
                (&b[..rgb], &b[rgb + 6..]),
                "{name} point {i}"
            );
            for k in 0..3 {
                let (old, new) = (u16_at(a, rgb + 2 * k), u16_at(b, rgb + 2 * k));
                let want = match out.smoothed[i] {
                    true => convention.rewrite(old, out.colors[i][k]),
                    false => old,
                };
                assert_eq!(new, want, "{name} point {i} band {k}");
            }
        }
        // The header and VLRs: only the EVLR start (LAS 1.4 LAZ) and a COPC's
        // root page offset may move.
        let data_start = u32::from_le_bytes(bytes[96..100].try_into().unwrap()) as usize;
        let root = copc_info(&bytes).map(|info| info + 40);
        let moved: Vec<usize> = (0..data_start)
            .filter(|&k| bytes[k] != written[k])
            .collect();
        assert!(
            moved
                .iter()
                .all(|&k| (235..243).contains(&k) || root.is_some_and(|r| (r..r + 8).contains(&k))),
            "{name}: header bytes {moved:?} changed"
        );
        if file.encoding() == Encoding::Las {
            assert_eq!(written.len(), bytes.len(), "{name}");
        }
        if copc {
            let (old, new) = (hierarchy(&bytes), hierarchy(&written));
            assert_eq!(
                old.iter().map(|n| (n.0, n.3)).collect::<Vec<_>>(),
                new.iter().map(|n| (n.0, n.3)).collect::<Vec<_>>(),
                "{name}: the same nodes with the same point counts"
            );
            chunks_follow_the_hierarchy(name, &written, &new);
        }
    }
}

/// A hierarchy node: its key, chunk offset, byte size and point count.
type Node = ([i32; 4], u64, i32, i32);

/// Where the COPC info VLR's payload starts, if there is one.
fn copc_info(bytes: &[u8]) -> Option<usize> {
    let (header, vlrs) = (
        u16_at(bytes, 94) as usize,
        u32::from_le_bytes(bytes[100..104].try_into().unwrap()),
    );
    let mut at = header;
    for _ in 0..vlrs {
        let len = u16_at(bytes, at + 20) as usize;
        if &bytes[at + 2..at + 7] == b"copc\0" && u16_at(bytes, at + 18) == 1 {
            return Some(at + 54);
        }
        at += 54 + len;
    }
    None
}

/// Every node with points, in page order, walked from the info VLR's root
/// page: our own reading of the COPC spec, independent of the writer's.
fn hierarchy(bytes: &[u8]) -> Vec<Node> {
    let info = copc_info(bytes).expect("a COPC info VLR");
    let mut pages = vec![(u64_at(bytes, info + 40), u64_at(bytes, info + 48))];
    let mut nodes = Vec::new();
    while let Some((offset, size)) = pages.pop() {
        let page = &bytes[offset as usize..(offset + size) as usize];
        for e in page.chunks_exact(32) {
            let key = [0, 4, 8, 12].map(|k| i32::from_le_bytes(e[k..k + 4].try_into().unwrap()));
            let offset = u64_at(e, 16);
            let size = i32::from_le_bytes(e[24..28].try_into().unwrap());
            let points = i32::from_le_bytes(e[28..32].try_into().unwrap());
            match points {
                -1 => pages.push((offset, size as u64)),
                0 => {}
                _ => nodes.push((key, offset, size, points)),
            }
        }
    }
    nodes
}

/// The nodes' chunks tile the point data in file order, one after another
/// from just past the chunk table offset, holding every point; the chunk
/// table says the same.
fn chunks_follow_the_hierarchy(name: &str, bytes: &[u8], nodes: &[Node]) {
    let data_start = u32::from_le_bytes(bytes[96..100].try_into().unwrap()) as u64;
    let mut by_offset = nodes.to_vec();
    by_offset.sort_by_key(|n| n.1);
    let mut next = data_start + 8;
    for (key, offset, size, _) in &by_offset {
        assert_eq!(*offset, next, "{name}: node {key:?}");
        next += *size as u64;
    }
    let table = u64_at(bytes, data_start as usize);
    assert_eq!(
        next, table,
        "{name}: the chunks end where the chunk table starts"
    );
    let count = u64_at(bytes, 247);
    assert_eq!(
        by_offset.iter().map(|n| n.3 as u64).sum::<u64>(),
        count,
        "{name}"
    );
    let chunks = u32::from_le_bytes(
        bytes[table as usize + 4..table as usize + 8]
            .try_into()
            .unwrap(),
    );
    assert_eq!(chunks as usize, nodes.len(), "{name}: one chunk per node");
}

#[test]
fn a_copc_whose_hierarchy_does_not_describe_its_chunks_is_refused() {
    let bytes = fixture("pdal-1.2-with-color.copc.laz");
    let nodes = hierarchy(&bytes);
    let info = copc_info(&bytes).unwrap();
    let root = u64_at(&bytes, info + 40) as usize;
    // The root page's first entry with points, its byte size off by one.
    let first = (0..u64_at(&bytes, info + 48) as usize / 32)
        .map(|k| root + 32 * k)
        .find(|&at| i32::from_le_bytes(bytes[at + 28..at + 32].try_into().unwrap()) > 0)
        .unwrap();
    let mut broken = bytes.clone();
    broken[first + 24] ^= 1;
    let err = CloudFile::parse(&broken).unwrap_err().to_string();
    assert!(
        err.contains("COPC hierarchy") && err.contains("not rewritten"),
        "{err}"
    );
    // A root page outside the file.
    let mut broken = bytes.clone();
    broken[info + 40..info + 48].copy_from_slice(&(bytes.len() as u64 + 64).to_le_bytes());
    let err = CloudFile::parse(&broken).unwrap_err().to_string();
    assert!(
        err.contains("neither among the VLRs nor the EVLRs"),
        "{err}"
    );
    // The laszip VLR's chunk size (u32 at 12 of its payload) made fixed:
    // no longer one chunk per node.
    let laszip = (0..bytes.len() - 16)
        .find(|&k| &bytes[k..k + 14] == b"laszip encoded")
        .unwrap()
        + 52;
    let mut broken = bytes.clone();
    broken[laszip + 12..laszip + 16].copy_from_slice(&50_000u32.to_le_bytes());
    let err = CloudFile::parse(&broken).unwrap_err().to_string();
    assert!(err.contains("chunks are of fixed size"), "{err}");
    assert!(nodes.len() > 10);
}

#[test]
fn pdal_s_pcd_reads_and_writes_back() {
    let bytes = fixture("pdal-autzen-utm.pcd");
    let mut file = CloudFile::parse(&bytes).unwrap();
    let CloudFile::Pcd(pcd) = &file else {
        panic!("PCD")
    };
    assert_eq!(pcd.field_names()[..3], ["X", "Y", "Z"]);
    assert_eq!(file.cloud().len(), 1065);
    // F 8 UTM positions from a local origin; the U 2 colors are 8-bit values.
    assert_eq!(file.origin()[..2], [493994.0, 4877429.0]);
    let las = CloudFile::parse(&fixture("pdal-1.2-with-color.las")).unwrap();
    let mut theirs = las.cloud().colors.clone();
    let mut ours = file.cloud().colors.clone();
    theirs.sort();
    ours.sort();
    assert_eq!(
        ours, theirs,
        "the same points' colors as PDAL's LAS of them"
    );
    // Unchanged, it comes back byte for byte.
    assert!(file.to_bytes(None).unwrap() == bytes);
    let out = smooth(file.cloud(), &options(AUTZEN)).unwrap();
    file.set_colors(&out.colors, &out.smoothed).unwrap();
    for kind in [
        Encoding::Binary,
        Encoding::Ascii,
        Encoding::BinaryCompressed,
    ] {
        let written = file.to_bytes(Some(kind)).unwrap();
        let back = CloudFile::parse(&written).unwrap();
        assert_eq!(back.cloud().colors, out.colors, "{kind}");
        assert_eq!(back.origin(), file.origin(), "{kind}");
        assert_eq!(back.cloud().positions, file.cloud().positions, "{kind}");
    }
    // Binary: only the three U 2 color fields of smoothed points changed.
    let written = file.to_bytes(None).unwrap();
    assert_eq!(written.len(), bytes.len());
    let body = bytes
        .windows(12)
        .position(|w| w == b"DATA binary\n")
        .unwrap()
        + 12;
    for (k, (a, b)) in bytes
        .iter()
        .zip(&written)
        .enumerate()
        .filter(|(_, (a, b))| a != b)
    {
        let field = (k - body) % 52;
        assert!(
            (46..52).contains(&field),
            "byte {k} ({a} → {b}) is not a color"
        );
    }
}

#[test]
fn pcd_field_names_match_without_regard_to_case_and_separate_colors_keep_their_type() {
    let text = "VERSION .7\nFIELDS X y Z R G B\nSIZE 8 4 4 1 1 1\nTYPE F F F U U U\nCOUNT 1 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n500000.5 0 1 10 20 30\n500000.51 0 1 30 40 50\n";
    let mut file = CloudFile::parse(text.as_bytes()).unwrap();
    assert_eq!(file.cloud().colors, vec![[10, 20, 30], [30, 40, 50]]);
    assert_eq!(file.origin(), [500000.0, 0.0, 0.0]);
    let mean = SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.05);
    let out = smooth(file.cloud(), &mean).unwrap();
    file.set_colors(&out.colors, &out.smoothed).unwrap();
    let written = String::from_utf8(file.to_bytes(None).unwrap()).unwrap();
    assert!(
        written.ends_with("500000.5 0 1 20 30 40\n500000.51 0 1 20 30 40\n"),
        "{written}"
    );
    let mixed = text.replace("SIZE 8 4 4 1 1 1", "SIZE 8 4 4 1 2 1");
    let err = CloudFile::parse(mixed.as_bytes()).unwrap_err().to_string();
    assert!(
        err.contains(
            "color field `G` is U 2 × 1, expected U 1 or U 2 (COUNT 1) like the other two"
        ),
        "{err}"
    );
}

#[test]
fn a_las_file_without_colors_is_refused_by_name() {
    let err = CloudFile::parse(&fixture("las-rs-autzen.las")).unwrap_err();
    assert!(matches!(err, Error::NoColors { .. }), "{err}");
    assert_eq!(
        err.to_string(),
        "LAS file has no colors: expected a point format with RGB (2, 3, 5, 7, 8 or 10)"
    );
}

/// What natively compressing LAZ a chunk per thread relies on: fixed-size
/// chunks compressed in parallel are the bytes of the sequential
/// compressor (each chunk starts afresh), fed in batches that cut chunks.
#[cfg(not(target_arch = "wasm32"))]
#[test]
fn laz_chunks_compressed_in_parallel_are_the_sequential_bytes() {
    use std::io::Cursor;
    let las = LasFile::parse(&fixture("pdal-laszip-generated.laz")).unwrap();
    let records = las.records();
    for chunk in [100, 257, 5000] {
        let vlr = laz::LazVlrBuilder::default()
            .with_point_format(las.point_format(), 0)
            .unwrap()
            .with_fixed_chunk_size(chunk)
            .build();
        let mut sequential = Cursor::new(Vec::new());
        let mut c = laz::LasZipCompressor::new(&mut sequential, vlr.clone()).unwrap();
        c.compress_many(records).unwrap();
        c.done().unwrap();
        drop(c);
        let mut parallel = Cursor::new(Vec::new());
        let mut p = laz::ParLasZipCompressor::new(&mut parallel, vlr).unwrap();
        for batch in records.chunks(300 * las.record_length()) {
            p.compress_many(batch).unwrap();
        }
        p.done().unwrap();
        drop(p);
        assert!(sequential.get_ref().len() > 1000);
        assert!(
            sequential.into_inner() == parallel.into_inner(),
            "chunks of {chunk}"
        );
    }
}

/// A source that counts the bytes read from it.
struct Counted {
    bytes: std::io::Cursor<Vec<u8>>,
    read: std::sync::Arc<std::sync::atomic::AtomicU64>,
}

impl std::io::Read for Counted {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = std::io::Read::read(&mut self.bytes, buf)?;
        (self.read).fetch_add(n as u64, std::sync::atomic::Ordering::Relaxed);
        Ok(n)
    }
}

impl std::io::Seek for Counted {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        std::io::Seek::seek(&mut self.bytes, to)
    }
}

/// A LAS record's scaled coordinates, by the header's scales and offsets.
fn coordinates_of(header: &[u8], record: &[u8]) -> [f64; 3] {
    let f64_at = |at: usize| f64::from_le_bytes(header[at..at + 8].try_into().unwrap());
    [0, 1, 2].map(|k| {
        let raw = i32::from_le_bytes(record[4 * k..4 * k + 4].try_into().unwrap());
        f64::from(raw) * f64_at(131 + 8 * k) + f64_at(155 + 8 * k)
    })
}

/// SPEC §11's reads by bounds: a COPC's nodes (every depth, in hierarchy
/// order) cover its points once; those whose cubes meet a box hold every
/// point of the box, and reading them reads only their chunks besides the
/// frame; a node whose points lie outside its cube is named.
#[test]
fn the_copc_nodes_that_meet_a_box_hold_its_points_and_only_they_are_read() {
    use colorsmooth::io::{Input, las::LasStream};
    for name in [
        "pdal-1.2-with-color.copc.laz",
        "pdal-autzen_clip_native.copc.laz",
        "las-rs-autzen.copc.laz",
    ] {
        let bytes = fixture(name);
        let counter = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
        let source = Counted {
            bytes: std::io::Cursor::new(bytes.clone()),
            read: counter.clone(),
        };
        let stream = LasStream::framed(Input::new(name, Box::new(source)).unwrap()).unwrap();
        let framed = counter.load(std::sync::atomic::Ordering::Relaxed);
        let nodes = stream.copc_nodes().expect("a COPC's nodes");
        // Every point once: the nodes' ranges tile the file's points.
        let mut ranges: Vec<(u64, u64)> = nodes.iter().map(|n| (n.first, n.points)).collect();
        ranges.sort();
        let mut next = 0;
        for (first, points) in ranges {
            assert_eq!(first, next, "{name}");
            next += points;
        }
        assert_eq!(next, stream.points(), "{name}");
        // The file's points, by index, from the whole-file order.
        let mut every = Vec::new();
        stream
            .for_each_batch(&mut |_, records| {
                every.extend(
                    records
                        .chunks_exact(stream.record_length())
                        .map(|r| coordinates_of(&bytes, r)),
                );
                Ok(())
            })
            .unwrap();
        // The header's bounds: max x, min x, max y, min y, max z, min z.
        let header_f64 = |at: usize| f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
        let (max, min) = (
            [179, 195, 211].map(header_f64),
            [187, 203, 219].map(header_f64),
        );
        assert_eq!(
            stream.copc_nodes_meeting(min, max).unwrap().len(),
            nodes.len(),
            "{name}"
        );
        // A box over a quarter of x and y, every z: its points are all in
        // the nodes that meet it, whose reading reads their chunks only.
        let span = |k: usize| max[k] - min[k];
        let box_min = [min[0] + 0.3 * span(0), min[1] + 0.3 * span(1), min[2] - 1.0];
        let box_max = [
            min[0] + 0.55 * span(0),
            min[1] + 0.55 * span(1),
            max[2] + 1.0,
        ];
        let inside = |c: &[f64; 3]| (0..3).all(|k| box_min[k] <= c[k] && c[k] <= box_max[k]);
        let expected: Vec<u64> = (0..every.len() as u64)
            .filter(|&i| inside(&every[i as usize]))
            .collect();
        assert!(!expected.is_empty(), "{name}: the box holds points");
        counter.store(0, std::sync::atomic::Ordering::Relaxed);
        let meeting = stream.copc_nodes_meeting(box_min, box_max).unwrap();
        let mut found = Vec::new();
        for node in &meeting {
            let mut records = Vec::new();
            stream.read_copc_node(node, &mut records).unwrap();
            assert_eq!(
                records.len() as u64,
                node.points * stream.record_length() as u64
            );
            for (i, record) in records.chunks_exact(stream.record_length()).enumerate() {
                let c = coordinates_of(&bytes, record);
                assert_eq!(
                    c,
                    every[(node.first + i as u64) as usize],
                    "{name}: the file's point"
                );
                if inside(&c) {
                    found.push(node.first + i as u64);
                }
            }
        }
        found.sort();
        assert_eq!(found, expected, "{name}: the box's points");
        let read = counter.load(std::sync::atomic::Ordering::Relaxed);
        eprintln!(
            "{name}: {} of {} nodes meet the box, {read} bytes read for them ({framed} to frame the file of {})",
            meeting.len(),
            nodes.len(),
            bytes.len()
        );
        if meeting.len() < nodes.len() {
            assert!(
                read + framed < bytes.len() as u64,
                "{name}: {read} + {framed} bytes read"
            );
        }
    }
    // The root cube moved away from the points (the info VLR's center x):
    // the node read names the node and the point outside it.
    let mut bytes = fixture("pdal-1.2-with-color.copc.laz");
    let info = copc_info(&bytes).unwrap();
    let center = f64::from_le_bytes(bytes[info..info + 8].try_into().unwrap());
    bytes[info..info + 8].copy_from_slice(&(center + 1e6).to_le_bytes());
    let stream =
        LasStream::framed(Input::new("moved", Box::new(std::io::Cursor::new(bytes))).unwrap())
            .unwrap();
    let node = stream.copc_nodes().unwrap()[0];
    let e = stream
        .read_copc_node(&node, &mut Vec::new())
        .unwrap_err()
        .to_string();
    assert!(e.contains("COPC node 0-0-0-0 holds a point at ("), "{e}");
    assert!(e.contains("outside its cube from ("), "{e}");
}

/// SPEC §11's region of a file: the points in a closed box, each with the
/// whole run's record (colors and every other byte), computed over the box
/// and its halo only — a COPC by the nodes near the box — and written as a
/// plain LAS or LAZ that holds just them.
#[test]
fn a_region_s_points_get_the_whole_run_s_records_and_are_written_as_a_file_of_their_own() {
    use colorsmooth::{Region, RegionFile, io::Input};
    for (name, convention, copc, radius) in LAS_FILES {
        let bytes = las_bytes(name);
        let las = las_of(&CloudFile::parse(&bytes).unwrap());
        let length = las.record_length();
        let region_file = RegionFile::open(
            Input::new(name, Box::new(std::io::Cursor::new(bytes.clone()))).unwrap(),
        )
        .unwrap();
        assert_eq!(region_file.is_copc(), copc, "{name}");
        assert_eq!(region_file.origin(), las.origin(), "{name}");
        let bounds = region_file.bounds();
        let at = |k: usize, f: f64| bounds.min[k] + f * (bounds.max[k] - bounds.min[k]);
        // A box inside the cloud on every axis, and one around all of it.
        let inner = Region::new(
            [at(0, 0.3), at(1, 0.2), at(2, -0.01)],
            [at(0, 0.65), at(1, 0.7), at(2, 0.97)],
        )
        .unwrap();
        let around = Region::new(bounds.min.map(|v| v - 1.0), bounds.max.map(|v| v + 1.0)).unwrap();
        let coordinates: Vec<[f64; 3]> = (las.records().chunks_exact(length))
            .map(|r| coordinates_of(&bytes, r))
            .collect();
        for options in [
            options(radius),
            SmoothOptions::new(Filter::Lattice, Method::Original).with_radius(radius),
            SmoothOptions::new(Filter::Gaussian, Method::Variation).with_radius(radius),
        ] {
            let out = colorsmooth::smooth(las.cloud(), &options).unwrap();
            let mut whole = las.clone();
            whole.set_colors(&out.colors, &out.smoothed).unwrap();
            for region in [inner, around] {
                let what = format!(
                    "{name}, {:?} {:?}, {region:?}",
                    options.filter, options.method
                );
                let points = region_file.smooth(&region, &options, None).unwrap();
                assert_eq!(points.convention, convention, "{what}");
                let mut indices = points.indices.clone();
                indices.sort();
                let expected: Vec<u64> = (0..coordinates.len() as u64)
                    .filter(|&i| region.holds(coordinates[i as usize]))
                    .collect();
                assert!(!expected.is_empty(), "{what}: points in the box");
                assert_eq!(indices, expected, "{what}: the box's points");
                if !copc {
                    assert_eq!(points.indices, expected, "{what}: in file order");
                }
                for (j, &i) in points.indices.iter().enumerate() {
                    let i = i as usize;
                    assert_eq!(
                        &points.records[j * length..(j + 1) * length],
                        &whole.records()[i * length..(i + 1) * length],
                        "{what}: point {i}'s record"
                    );
                    assert_eq!(
                        points.levels[j], out.colors[i],
                        "{what}: point {i}'s levels"
                    );
                    assert_eq!(points.coordinates[j], coordinates[i], "{what}");
                }
                // Written as a file of its own: a plain LAS or LAZ of just
                // those records, read back as they are.
                let mut written = std::io::Cursor::new(Vec::new());
                region_file.write(&points, &mut written).unwrap();
                let back = las_of(&CloudFile::parse(written.get_ref()).unwrap());
                assert!(!back.is_copc(), "{what}");
                assert_eq!(back.is_compressed(), las.is_compressed(), "{what}");
                assert_eq!(back.records(), &points.records[..], "{what}");
            }
        }
    }
}

/// SPEC §11's given points, as a viewer holds them: a COPC node's points
/// as its own, every point near its box from the other nodes as halo, in
/// the run's frame (f32 of x − o) — each own point gets the whole run's
/// colors.
#[test]
fn a_copc_node_given_with_its_neighbours_as_halo_gets_the_whole_run_s_colors() {
    use colorsmooth::io::{Input, las::LasStream};
    use colorsmooth::{halo_along, local_positions, smooth_own};
    for (name, convention, copc, radius) in LAS_FILES {
        if !copc {
            continue;
        }
        let bytes = las_bytes(name);
        let las = las_of(&CloudFile::parse(&bytes).unwrap());
        let stream = LasStream::framed(
            Input::new(name, Box::new(std::io::Cursor::new(bytes.clone()))).unwrap(),
        )
        .unwrap();
        let length = las.record_length();
        let origin = las.origin();
        let every: Vec<([f64; 3], [u8; 3])> = (las.records().chunks_exact(length))
            .zip(&las.cloud().colors)
            .map(|(r, &c)| (coordinates_of(&bytes, r), c))
            .collect();
        for options in [
            options(radius),
            SmoothOptions::new(Filter::Lattice, Method::Original).with_radius(radius),
        ] {
            let whole = colorsmooth::smooth(las.cloud(), &options).unwrap();
            let halo = halo_along(&options);
            for node in stream.copc_nodes().unwrap() {
                let mut records = Vec::new();
                stream.read_copc_node(&node, &mut records).unwrap();
                let own: Vec<u64> = (node.first..node.first + node.points).collect();
                let own_positions = local_positions(
                    &own.iter().map(|&i| every[i as usize].0).collect::<Vec<_>>(),
                    origin,
                );
                let (mut low, mut high) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
                for p in &own_positions {
                    for k in 0..3 {
                        low[k] = low[k].min(f64::from(p[k]) - halo[k]);
                        high[k] = high[k].max(f64::from(p[k]) + halo[k]);
                    }
                }
                let all_positions =
                    local_positions(&every.iter().map(|e| e.0).collect::<Vec<_>>(), origin);
                let near = |i: usize| {
                    (0..3).all(|k| {
                        low[k] <= f64::from(all_positions[i][k])
                            && f64::from(all_positions[i][k]) <= high[k]
                    })
                };
                let halo_points: Vec<usize> = (0..every.len())
                    .filter(|&i| {
                        !(node.first..node.first + node.points).contains(&(i as u64)) && near(i)
                    })
                    .collect();
                let members: Vec<usize> = (own.iter().map(|&i| i as usize))
                    .chain(halo_points.iter().copied())
                    .collect();
                let positions = members.iter().map(|&i| all_positions[i]).collect();
                let colors = members.iter().map(|&i| every[i].1).collect();
                assert_eq!(las.color_levels(), convention);
                let out = smooth_own(positions, colors, own.len(), &options).unwrap();
                assert_eq!(out.colors.len(), own.len());
                for (k, &i) in own.iter().enumerate() {
                    assert_eq!(
                        out.colors[k], whole.colors[i as usize],
                        "{name}, {:?}: node {:?}'s point {i}",
                        options.filter, node.key
                    );
                }
            }
        }
    }
    // batch is refused, and more own points than given.
    let batch = SmoothOptions::new(Filter::Bilateral, Method::Batch);
    let e = smooth_own(vec![[0.0; 3]], vec![[0; 3]], 1, &batch)
        .unwrap_err()
        .to_string();
    assert!(e.contains("batch") && e.contains("SPEC §11"), "{e}");
    let e = smooth_own(vec![[0.0; 3]], vec![[0; 3]], 2, &options(1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("2 own points of 1 given"), "{e}");
}

/// A COPC fetched in pieces, as a browser fetches it by range requests:
/// framed from its head, chunk table and hierarchy alone, then a region
/// from the chunks of the nodes it needs — the same points as the region
/// of the whole file, from a fraction of its bytes; a piece left out is
/// named by its offset.
#[test]
fn a_copc_fetched_in_pieces_gives_the_region_of_the_whole_file() {
    use colorsmooth::io::{Input, Pieces};
    use colorsmooth::{Region, RegionFile};
    for (name, _, copc, radius) in LAS_FILES {
        if !copc {
            continue;
        }
        let bytes = las_bytes(name);
        let len = bytes.len() as u64;
        let pieces = Pieces::new(len);
        let fetch = |(offset, length): (u64, u64)| {
            let piece = bytes[offset as usize..(offset + length) as usize].to_vec();
            pieces.add(offset, piece).unwrap();
            length
        };
        // The frame's pieces: the first kilobyte, then what it asks for.
        let mut first = 1024.min(len);
        let framed = loop {
            match RegionFile::frame_pieces(&bytes[..first as usize], len).unwrap()[..] {
                [(0, head)] => first = head,
                [head, rest] => break fetch(head) + fetch(rest),
                ref other => panic!("{name}: {other:?}"),
            }
        };
        let by_nodes =
            RegionFile::open_by_nodes(Input::new(name, Box::new(pieces.clone())).unwrap()).unwrap();
        let whole = RegionFile::open(
            Input::new(name, Box::new(std::io::Cursor::new(bytes.clone()))).unwrap(),
        )
        .unwrap();
        let b = whole.bounds();
        let at = |k: usize, f: f64| b.min[k] + f * (b.max[k] - b.min[k]);
        let region = Region::new(
            [at(0, 0.4), at(1, 0.4), b.min[2] - 1.0],
            [at(0, 0.6), at(1, 0.6), b.max[2] + 1.0],
        )
        .unwrap();
        let options = options(radius);
        // Without the nodes' chunks, the read names the bytes it lacks.
        let e = by_nodes
            .smooth(&region, &options, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("were not fetched"), "{name}: {e}");
        let wanted = by_nodes.pieces_for(&region, &options).unwrap();
        let nodes: u64 = wanted.iter().map(|&r| fetch(r)).sum();
        let points = by_nodes.smooth(&region, &options, None).unwrap();
        assert_eq!(
            points,
            whole.smooth(&region, &options, None).unwrap(),
            "{name}"
        );
        assert!(!points.indices.is_empty(), "{name}");
        eprintln!(
            "{name}: framed from {framed} bytes, the region's {} nodes {nodes} bytes, of {len}",
            wanted.len()
        );
        if wanted.len() < by_nodes.stream().copc_nodes().unwrap().len() {
            assert!(nodes < len - framed, "{name}: {nodes} bytes of nodes");
        }
    }
    // A file that is not a COPC is refused by name.
    let bytes = fixture("pdal-laszip-generated.laz");
    let pieces = Pieces::new(bytes.len() as u64);
    pieces.add(0, bytes.clone()).unwrap();
    let e = RegionFile::open_by_nodes(Input::new("plain.laz", Box::new(pieces)).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("plain.laz is not a COPC"), "{e}");
}

/// `colorsmooth copc`'s core: any cloud written as a COPC that the reader
/// frames (its hierarchy checked against the chunks), every point once —
/// a LAS input's coordinates and colors as they were — in an octree whose
/// leaves hold at most `LEAF_POINTS`.
#[test]
fn any_cloud_written_as_a_copc_holds_every_point_once_in_an_octree_the_reader_checks() {
    use colorsmooth::io::Input;
    use colorsmooth::io::las::{LEAF_POINTS, LasStream, write_copc};
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/");
    let as_copc = |name: &str, bytes: Vec<u8>| {
        let mut out = std::io::Cursor::new(Vec::new());
        let input = Input::new(name, Box::new(std::io::Cursor::new(bytes))).unwrap();
        let built = write_copc(input, &mut out, &|_, _, _| {}).unwrap();
        (built, out.into_inner())
    };
    for name in [
        "lidar/pdal-1.2-with-color.las",
        "lidar/pdal-sample_c_thin.las",
        "lidar/las-rs-extrabytes.laz",
        "lidar/pdal-1.2-with-color.copc.laz",
        "las/scan_1_2_format2.las",
        "las/scan_1_4_format8.laz",
        "las/scan.ply",
        "pcl/frame_binary.pcd",
    ] {
        let bytes = std::fs::read(format!("{root}{name}")).unwrap();
        let input = CloudFile::parse(&bytes).unwrap();
        let (built, copc) = as_copc(name, bytes.clone());
        let output = las_of(&CloudFile::parse(&copc).unwrap());
        assert!(output.is_copc(), "{name}");
        let valid = input.cloud().valid_count() as u64;
        assert_eq!(
            (built.points, built.points + built.left_out),
            (valid, input.cloud().len() as u64),
            "{name}"
        );
        // The same levels, and for a LAS input the same raw coordinates.
        let key = |xyz: [i32; 3], c: [u8; 3]| (xyz, c);
        let raw = |r: &[u8]| {
            [0, 1, 2].map(|k| i32::from_le_bytes(r[4 * k..4 * k + 4].try_into().unwrap()))
        };
        let mut after: Vec<_> = (output.records().chunks_exact(output.record_length()))
            .zip(&output.cloud().colors)
            .map(|(r, &c)| key(raw(r), c))
            .collect();
        after.sort();
        match &input {
            CloudFile::Las(las) => {
                let mut before: Vec<_> = (las.records().chunks_exact(las.record_length()))
                    .zip(&las.cloud().colors)
                    .map(|(r, &c)| key(raw(r), c))
                    .collect();
                before.sort();
                assert_eq!(before, after, "{name}: every point once");
            }
            _ => {
                let mut before: Vec<[u8; 3]> =
                    (input.cloud().colors.iter().zip(&input.cloud().positions))
                        .filter(|(_, p)| colorsmooth::is_valid_position(p))
                        .map(|(&c, _)| c)
                        .collect();
                let mut levels: Vec<[u8; 3]> = after.iter().map(|a| a.1).collect();
                before.sort();
                levels.sort();
                assert_eq!(before, levels, "{name}: every color once");
            }
        }
        let stream =
            LasStream::framed(Input::new(name, Box::new(std::io::Cursor::new(copc))).unwrap())
                .unwrap();
        let nodes = stream.copc_nodes().unwrap();
        assert_eq!(nodes.len(), built.nodes, "{name}");
        assert_eq!(
            nodes.iter().map(|n| n.points).sum::<u64>(),
            built.points,
            "{name}"
        );
    }
    // A Kinect-sized frame: an octree of several levels, leaves of at most
    // LEAF_POINTS, and its regions are the whole run's (SPEC §11).
    let frame = colorsmooth::make_scene("kinect", 640, 480, false, 0).unwrap();
    let ply = PlyFile::from_cloud(&frame, "a frame").to_bytes(Format::BinaryLittleEndian);
    let (built, copc) = as_copc("frame.ply", ply);
    assert!(built.depth >= 1 && built.nodes > 2, "{built:?}");
    let stream = LasStream::framed(
        Input::new("frame", Box::new(std::io::Cursor::new(copc.clone()))).unwrap(),
    )
    .unwrap();
    let nodes = stream.copc_nodes().unwrap();
    let keys: std::collections::HashSet<[i32; 4]> = nodes.iter().map(|n| n.key).collect();
    for node in &nodes {
        let [d, x, y, z] = node.key;
        let leaf = (0..8).all(|o| {
            !keys.contains(&[
                d + 1,
                2 * x + (o & 1),
                2 * y + ((o >> 1) & 1),
                2 * z + (o >> 2),
            ])
        });
        assert!(
            !leaf || node.points <= LEAF_POINTS as u64,
            "{:?}: {} points",
            node.key,
            node.points
        );
    }
    let options = options(0.02);
    let las = las_of(&CloudFile::parse(&copc).unwrap());
    let out = colorsmooth::smooth(las.cloud(), &options).unwrap();
    let mut whole = las.clone();
    whole.set_colors(&out.colors, &out.smoothed).unwrap();
    let file = colorsmooth::RegionFile::open(
        Input::new("frame", Box::new(std::io::Cursor::new(copc))).unwrap(),
    )
    .unwrap();
    let b = file.bounds();
    let at = |k: usize, f: f64| b.min[k] + f * (b.max[k] - b.min[k]);
    let region = colorsmooth::Region::new(
        [at(0, 0.1), at(1, 0.1), at(2, 0.0)],
        [at(0, 0.3), at(1, 0.35), at(2, 1.0)],
    )
    .unwrap();
    let points = file
        .smooth(&region, &options, Some(las.color_levels()))
        .unwrap();
    let length = las.record_length();
    let read = points.read.copc_nodes.unwrap().0;
    assert!(
        points.indices.len() > 1000 && read < nodes.len(),
        "{} points from {read} of {} nodes",
        points.indices.len(),
        nodes.len()
    );
    for (j, &i) in points.indices.iter().enumerate() {
        let i = i as usize;
        assert_eq!(
            &points.records[j * length..(j + 1) * length],
            &whole.records()[i * length..(i + 1) * length],
            "point {i}"
        );
    }
}
