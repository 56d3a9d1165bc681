//! LAS/LAZ and PCD files written by other tools (laspy, PCL — see the READMEs
//! beside the fixtures): the same cloud as the PLY they came from, the same
//! smoothed colors as the PLY path, and every other byte kept.

use colorsmooth::io::pcd::DataKind;
use colorsmooth::{CloudFile, Encoding, Error, Filter, Method, PointCloud, SmoothOptions, smooth};

fn fixture(path: &str) -> Vec<u8> {
    std::fs::read(format!(
        "{}/tests/fixtures/{path}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn parse(path: &str) -> CloudFile {
    CloudFile::parse(&fixture(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Same positions: identical bits where valid, the same invalid points.
fn same_positions(a: &PointCloud, b: &PointCloud) {
    assert_eq!(a.len(), b.len());
    for (p, q) in a.positions.iter().zip(&b.positions) {
        assert_eq!(
            colorsmooth::is_valid_position(p),
            colorsmooth::is_valid_position(q)
        );
        if colorsmooth::is_valid_position(p) {
            assert_eq!(p.map(f32::to_bits), q.map(f32::to_bits));
        }
    }
}

/// Same points: the same positions and colors.
fn same_points(a: &PointCloud, b: &PointCloud) {
    same_positions(a, b);
    assert_eq!(a.colors, b.colors);
}

/// The PLY's cloud with the LAS file's levels: the PLY holds the same 16-bit
/// values, which SPEC §9 reads as round(v·255/65535) in a PLY and as v >> 8
/// in a LAS file of full-scale values.
fn with_levels_of(ply: &PointCloud, las: &CloudFile) -> PointCloud {
    PointCloud {
        colors: las.cloud().colors.clone(),
        ..ply.clone()
    }
}

fn options() -> SmoothOptions {
    SmoothOptions::new(Filter::Bilateral, Method::Discrimination)
        .with_radius(0.06)
        .with_threshold(5.0)
}

const PCL_FILES: [(&str, Encoding); 3] = [
    ("pcl/frame_ascii.pcd", Encoding::Ascii),
    ("pcl/frame_binary.pcd", Encoding::Binary),
    (
        "pcl/frame_binary_compressed.pcd",
        Encoding::BinaryCompressed,
    ),
];

#[test]
fn pcl_files_of_every_kind_hold_the_cloud_of_their_ply() {
    let source = parse("pcl/source.ply");
    for (path, encoding) in PCL_FILES {
        let file = parse(path);
        assert_eq!(
            (file.container(), file.encoding()),
            ("PCD", encoding),
            "{path}"
        );
        same_points(file.cloud(), source.cloud());
        assert_eq!(
            file.cloud().grid,
            source.cloud().grid,
            "{path}: organized 32×24"
        );
        assert_eq!(file.cloud().valid_count(), 768 - 80);
    }
}

#[test]
fn pcd_smooths_like_ply_and_keeps_every_other_byte() {
    let mut source = parse("pcl/source.ply");
    let want = smooth(source.cloud(), &options()).unwrap();
    assert!(want.stats.smoothed > 100);
    source.set_colors(&want.colors, &want.smoothed).unwrap();
    for (path, encoding) in PCL_FILES {
        let bytes = fixture(path);
        let mut file = CloudFile::parse(&bytes).unwrap();
        // Unchanged, binary comes back byte for byte; ascii (our shortest
        // round-trip numbers, not PCL's 9 digits) and binary_compressed (our
        // own LZF) with the same values.
        let again = file.to_bytes(None).unwrap();
        if encoding == Encoding::Binary {
            assert!(again == bytes, "{path}: binary written back differs");
        }
        same_points(CloudFile::parse(&again).unwrap().cloud(), file.cloud());
        let out = smooth(file.cloud(), &options()).unwrap();
        assert_eq!(out.colors, want.colors, "{path}");
        file.set_colors(&out.colors, &out.smoothed).unwrap();
        for kind in [
            Encoding::Ascii,
            Encoding::Binary,
            Encoding::BinaryCompressed,
        ] {
            let written = CloudFile::parse(&file.to_bytes(Some(kind)).unwrap()).unwrap();
            assert_eq!(written.encoding(), kind);
            same_points(written.cloud(), source.cloud());
            let CloudFile::Pcd(pcd) = &written else {
                panic!("{path} is PCD")
            };
            assert_eq!(pcd.field_names(), ["x", "y", "z", "rgb"]);
        }
    }
}

#[test]
fn pcd_ascii_output_stores_a_float_rgb_as_pcl_does() {
    let file = parse("pcl/frame_binary.pcd");
    let text = String::from_utf8(file.to_bytes(Some(Encoding::Ascii)).unwrap()).unwrap();
    assert!(text.contains("\nTYPE F F F U\n"), "{text:.300}");
    assert!(text.contains("\nDATA ascii\n"));
    // PCL's own ascii conversion of the same file, value for value.
    let pcl = String::from_utf8(fixture("pcl/frame_ascii.pcd")).unwrap();
    let values = |t: &str| -> Vec<String> {
        t.split("DATA ascii\n")
            .nth(1)
            .unwrap()
            .split_ascii_whitespace()
            .map(str::to_string)
            .collect()
    };
    let (ours, theirs) = (values(&text), values(&pcl));
    assert_eq!(ours.len(), theirs.len());
    for (a, b) in ours.iter().zip(&theirs) {
        match (a.parse::<f64>(), b.parse::<f64>()) {
            (Ok(x), Ok(y)) if x.is_nan() => assert!(y.is_nan()),
            (Ok(x), Ok(y)) => assert_eq!(x as f32, y as f32, "{a} vs {b}"),
            _ => panic!("{a} / {b}"),
        }
    }
}

#[test]
fn pcd_rgba_and_other_fields_are_kept() {
    let text = "# written by hand\nVERSION .7\nFIELDS x y z rgba normal_x _ label\nSIZE 4 4 4 4 4 1 2\nTYPE F F F U F U I\nCOUNT 1 1 1 1 1 3 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 1 2148144158 0.5 1 2 3 -7\n0.01 0 1 4280824380 0.5 4 5 6 8\nnan nan nan 0 0 0 0 0 0\n";
    let mut file = CloudFile::parse(text.as_bytes()).unwrap();
    assert_eq!(
        file.cloud().colors,
        vec![[10, 20, 30], [40, 50, 60], [0, 0, 0]]
    );
    assert_eq!(file.cloud().valid_count(), 2);
    let out = smooth(
        file.cloud(),
        &SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.02),
    )
    .unwrap();
    file.set_colors(&out.colors, &out.smoothed).unwrap();
    let written = String::from_utf8(file.to_bytes(None).unwrap()).unwrap();
    // Alpha bytes 0x80 and 0xff kept, r g b averaged (25, 35, 45).
    assert!(written.ends_with("DATA ascii\n0 0 1 2149131053 0.5 1 2 3 -7\n0.01 0 1 4279837485 0.5 4 5 6 8\nnan nan nan 0 0 0 0 0 0\n"), "{written}");
    assert!(
        written.starts_with("# written by hand\nVERSION .7\nFIELDS x y z rgba normal_x _ label\n")
    );
    let binary = CloudFile::parse(&file.to_bytes(Some(Encoding::Binary)).unwrap()).unwrap();
    assert_eq!(
        String::from_utf8(binary.to_bytes(Some(Encoding::Ascii)).unwrap()).unwrap(),
        written
    );
    let CloudFile::Pcd(pcd) = binary else {
        panic!()
    };
    assert_eq!(pcd.kind(), DataKind::Binary);
}

const LAS_FILES: [(&str, Encoding, (u8, u8), u8); 4] = [
    ("las/scan_1_2_format2.las", Encoding::Las, (1, 2), 2),
    ("las/scan_1_2_format3.laz", Encoding::Laz, (1, 2), 3),
    ("las/scan_1_4_format7.las", Encoding::Las, (1, 4), 7),
    ("las/scan_1_4_format8.laz", Encoding::Laz, (1, 4), 8),
];

#[test]
fn laspy_files_hold_the_cloud_of_their_ply_from_a_local_origin() {
    let ply = parse("las/scan.ply");
    assert_eq!(ply.origin(), [500000.0, 4500000.0, 119.0]);
    for (path, encoding, version, format) in LAS_FILES {
        let file = parse(path);
        assert_eq!(
            (file.container(), file.encoding()),
            ("LAS", encoding),
            "{path}"
        );
        let CloudFile::Las(las) = &file else { panic!() };
        assert_eq!(
            (las.version(), las.point_format()),
            (version, format),
            "{path}"
        );
        assert_eq!(file.origin(), ply.origin(), "{path}");
        same_positions(file.cloud(), ply.cloud());
        // laspy's values are L·257 ± 100: full scale, read as v >> 8.
        assert_eq!(
            las.color_levels(),
            colorsmooth::WideLevels::Times257,
            "{path}"
        );
        let values = |r: &[u8]| {
            [0, 1, 2]
                .map(|k| u16::from_le_bytes([r[rgb_at(las) + 2 * k], r[rgb_at(las) + 2 * k + 1]]))
        };
        let want: Vec<[u8; 3]> = (las.records().chunks(las.record_length()))
            .map(|r| values(r).map(|v| (v >> 8) as u8))
            .collect();
        assert_eq!(file.cloud().colors, want, "{path}");
        // 2 cm spacing survives: at UTM coordinates a plain f32 would round to 0.5 m.
        let p = &file.cloud().positions;
        assert!((p[1][0] - p[0][0] - 0.02).abs() < 1e-5, "{:?}", &p[..2]);
    }
}

#[test]
fn las_and_laz_smooth_like_ply_and_keep_everything_else() {
    let ply = parse("las/scan.ply");
    for (path, encoding, _, _) in LAS_FILES {
        let bytes = fixture(path);
        let mut file = CloudFile::parse(&bytes).unwrap();
        let want = smooth(&with_levels_of(ply.cloud(), &file), &options()).unwrap();
        assert!(want.stats.smoothed > 100);
        let out = smooth(file.cloud(), &options()).unwrap();
        assert_eq!(out.colors, want.colors, "{path}");
        file.set_colors(&out.colors, &out.smoothed).unwrap();
        let written = file.to_bytes(None).unwrap();
        assert_eq!(CloudFile::parse(&written).unwrap().encoding(), encoding);
        kept_but_colors(path, &bytes, &written, &out.smoothed, &out.colors);
    }
}

#[test]
fn a_laz_tile_written_by_liblas_comes_back_with_only_its_colors_changed() {
    let bytes = fixture("potree/lion_r25.laz");
    let mut file = CloudFile::parse(&bytes).unwrap();
    let CloudFile::Las(las) = &file else { panic!() };
    assert_eq!(
        (las.version(), las.point_format(), file.cloud().len()),
        ((1, 2), 2, 6333)
    );
    let out = smooth(file.cloud(), &SmoothOptions::default().with_radius(0.05)).unwrap();
    assert!(out.stats.smoothed > 6000);
    file.set_colors(&out.colors, &out.smoothed).unwrap();
    let written = file.to_bytes(None).unwrap();
    kept_but_colors(
        "potree/lion_r25.laz",
        &bytes,
        &written,
        &out.smoothed,
        &out.colors,
    );
}

/// Where RGB sits in the file's records.
fn rgb_at(las: &colorsmooth::io::las::LasFile) -> usize {
    match las.point_format() {
        2 => 20,
        3 => 28,
        _ => 30,
    }
}

/// `written` is `original` but for the RGB of the smoothed points whose
/// level changed (written in the file's own convention, SPEC §9): every
/// other record byte, the header and VLRs (LAZ: but the EVLR offset), the
/// EVLRs.
fn kept_but_colors(
    path: &str,
    original: &[u8],
    written: &[u8],
    smoothed: &[bool],
    colors: &[[u8; 3]],
) {
    let (CloudFile::Las(before), CloudFile::Las(after)) = (
        CloudFile::parse(original).unwrap(),
        CloudFile::parse(written).unwrap(),
    ) else {
        panic!("{path}: LAS in and out")
    };
    assert_eq!(before.is_compressed(), after.is_compressed());
    assert_eq!(after.cloud().colors, colors, "{path}");
    let len = before.record_length();
    let rgb = rgb_at(&before);
    let wide = before.color_levels();
    assert_eq!(
        after.color_levels(),
        wide,
        "{path}: the convention survives"
    );
    for (i, (a, b)) in before
        .records()
        .chunks(len)
        .zip(after.records().chunks(len))
        .enumerate()
    {
        assert_eq!(a[..rgb], b[..rgb], "{path} point {i}");
        assert_eq!(a[rgb + 6..], b[rgb + 6..], "{path} point {i}");
        let level = |r: &[u8], k: usize| u16::from_le_bytes([r[rgb + 2 * k], r[rgb + 2 * k + 1]]);
        for (k, &c) in colors[i].iter().enumerate() {
            let want = match smoothed[i] {
                true => wide.rewrite(level(a, k), c),
                false => level(a, k),
            };
            assert_eq!(level(b, k), want, "{path} point {i}");
        }
    }
    let data_start = u32::from_le_bytes(original[96..100].try_into().unwrap()) as usize;
    let head_differs: Vec<usize> = (0..data_start)
        .filter(|&k| original[k] != written[k])
        .collect();
    if before.is_compressed() {
        assert!(
            head_differs.iter().all(|k| (235..243).contains(k)),
            "{path}: {head_differs:?}"
        );
    } else {
        assert_eq!(written.len(), original.len());
        assert!(head_differs.is_empty(), "{path}: {head_differs:?}");
    }
    let has = |b: &[u8], text: &[u8]| b.windows(text.len()).any(|w| w == text);
    assert_eq!(
        has(written, b"after the points"),
        has(original, b"after the points"),
        "{path}: the EVLR"
    );
    assert_eq!(
        has(written, b"kept as it is"),
        has(original, b"kept as it is"),
        "{path}: the VLR"
    );
}

#[test]
fn files_colorsmooth_cannot_use_are_refused_by_name() {
    let err = |bytes: &[u8]| CloudFile::parse(bytes).unwrap_err().to_string();
    assert_eq!(
        err(b"OFF\n3 1 0\n"),
        "not a point cloud file colorsmooth reads: expected PLY (`ply`), LAS/LAZ (`LASF`) or PCD (`# .PCD`, `VERSION` or `FIELDS`) at the start, found \"OFF\""
    );
    // LAS point format 1 has no colors.
    let mut las = fixture("las/scan_1_2_format2.las");
    las[104] = 1;
    assert_eq!(
        err(&las),
        "LAS file has no colors: expected a point format with RGB (2, 3, 5, 7, 8 or 10)"
    );
    let las = fixture("las/scan_1_2_format2.las");
    assert!(
        err(&las[..las.len() - 5]).contains("truncated at byte offset"),
        "{}",
        err(&las[..las.len() - 5])
    );
    assert!(err(&las[..100]).starts_with("LAS file: the file has 100 bytes"));
    let laz = fixture("las/scan_1_2_format3.laz");
    assert!(
        err(&laz[..laz.len() - 200]).starts_with("LAS file: LAZ point data:"),
        "{}",
        err(&laz[..laz.len() - 200])
    );
    // PCD without colors, a cut body, a corrupt LZF stream.
    assert_eq!(
        err(b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n0 0 0\n"),
        "PCD file has no colors: expected a packed `rgb` or `rgba` field, or `r g b` / `red green blue` fields"
    );
    let binary = fixture("pcl/frame_binary.pcd");
    let header_end = binary
        .windows(12)
        .position(|w| w == b"DATA binary\n")
        .unwrap()
        + 12;
    assert_eq!(
        err(&binary[..header_end + 100]),
        format!(
            "PCD body at byte offset {header_end}: the header declares 768 points of 16 bytes but the body holds only 100 bytes"
        )
    );
    let mut compressed = fixture("pcl/frame_binary_compressed.pcd");
    let at = compressed
        .windows(23)
        .position(|w| w == b"DATA binary_compressed\n")
        .unwrap()
        + 23
        + 8;
    compressed[at..at + 40].fill(0xff);
    assert!(
        err(&compressed).contains("the LZF stream is corrupt"),
        "{}",
        err(&compressed)
    );
    assert_eq!(
        err(b"FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 2\nPOINTS 2\nDATA ascii\n0 0 0 1\n0 0 zero 1\n"),
        "PCD line 8: \"zero\" is not a valid F 4 (field `z`)"
    );
    // An encoding of another container.
    let file = parse("pcl/frame_binary.pcd");
    assert_eq!(
        file.to_bytes(Some(Encoding::BinaryBigEndian)).unwrap_err(),
        Error::WrongEncoding {
            container: "PCD",
            encoding: "binary_big_endian",
            expected: "ascii, binary or binary_compressed"
        }
    );
    let laz = parse("las/scan_1_2_format3.laz");
    assert_eq!(
        laz.to_bytes(Some(Encoding::Las)).unwrap_err().to_string(),
        "LAS files are written as laz (LAZ in, LAZ out); `las` is not one of them"
    );
}

/// A LAS 1.2 file of point format 2 (scale 0.01, offset 0) with `points`
/// (x, y, z in hundredths) and the header minima `minimum`.
fn tiny_las(points: &[[i32; 3]], minimum: [f64; 3]) -> Vec<u8> {
    let mut head = vec![0u8; 227];
    head[..4].copy_from_slice(b"LASF");
    (head[24], head[25]) = (1, 2);
    head[94..96].copy_from_slice(&227u16.to_le_bytes());
    head[96..100].copy_from_slice(&227u32.to_le_bytes());
    head[104] = 2;
    head[105..107].copy_from_slice(&26u16.to_le_bytes());
    head[107..111].copy_from_slice(&(points.len() as u32).to_le_bytes());
    for k in 0..3 {
        head[131 + 8 * k..139 + 8 * k].copy_from_slice(&0.01f64.to_le_bytes());
        head[187 + 16 * k..195 + 16 * k].copy_from_slice(&minimum[k].to_le_bytes());
    }
    for p in points {
        let mut record = [0u8; 26];
        for k in 0..3 {
            record[4 * k..4 * k + 4].copy_from_slice(&p[k].to_le_bytes());
        }
        record[20..26].copy_from_slice(&[10, 0, 20, 0, 30, 0]);
        head.extend_from_slice(&record);
    }
    head
}

/// SPEC §11: a LAS-family file's origin is ⌊the header's minimum⌋, not a
/// scan of its points (the SPEC's case: a header z-minimum of −2.03 and
/// points from −1.99 give o_z = −3, where revision 3 gave −2), the same for
/// the whole reader and the streamed one; a non-finite minimum is refused
/// naming the axis.
#[test]
fn a_las_origin_comes_from_its_header_minimum() {
    let points = [[150, 250, -199], [160, 260, -150]];
    let bytes = tiny_las(&points, [1.2, 2.5, -2.03]);
    let file = CloudFile::parse(&bytes).unwrap();
    assert_eq!(file.origin(), [1.0, 2.0, -3.0]);
    assert_eq!(
        file.cloud().positions[0],
        [
            (1.5f64 - 1.0) as f32,
            (2.5f64 - 2.0) as f32,
            (-1.99f64 + 3.0) as f32
        ]
    );
    let streamed = colorsmooth::io::stream::PointStream::open(
        colorsmooth::io::Input::new("tiny.las", Box::new(std::io::Cursor::new(bytes))).unwrap(),
        &mut |_, _| {},
        colorsmooth::io::stream::Decoding::EachPass,
    )
    .unwrap();
    assert_eq!(streamed.decisions().origin, [1.0, 2.0, -3.0]);
    let broken = tiny_las(&points, [1.2, f64::NAN, -2.03]);
    let e = CloudFile::parse(&broken).unwrap_err().to_string();
    assert!(e.contains("the header's minimum y is NaN"), "{e}");
}
