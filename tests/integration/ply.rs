//! PLY: round trips of every format, property types, unchanged extras, and
//! one test per error class with its location.

use colorsmooth::ply::{Format, PlyFile};
use colorsmooth::{Error, Filter, Method, PointCloud, SmoothOptions, smooth};

fn file(header: &str, body: &[u8]) -> Vec<u8> {
    let mut bytes = header.as_bytes().to_vec();
    bytes.extend_from_slice(body);
    bytes
}

fn le(values: &[&dyn ToLe]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le()).collect()
}

trait ToLe {
    fn to_le(&self) -> Vec<u8>;
}
macro_rules! to_le {
    ($($t:ty),*) => { $(impl ToLe for $t { fn to_le(&self) -> Vec<u8> { self.to_le_bytes().to_vec() } })* };
}
to_le!(u8, i8, u16, i16, u32, i32, f32, f64);

fn sample_cloud() -> PointCloud {
    PointCloud::new(
        vec![
            [0.0, 0.0, 1.0],
            [0.01, 0.0, 1.0],
            [f32::NAN, f32::NAN, f32::NAN],
            [0.0, 0.01, 1.0],
            [1e-7, -2.5, 3.25],
        ],
        vec![
            [10, 20, 30],
            [40, 50, 60],
            [0, 0, 0],
            [255, 128, 1],
            [9, 8, 7],
        ],
    )
    .unwrap()
    .with_grid(5, 1)
    .unwrap()
}

fn same_cloud(a: &PointCloud, b: &PointCloud) {
    let bits = |c: &PointCloud| {
        c.positions
            .iter()
            .map(|p| p.map(f32::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(a), bits(b));
    assert_eq!(a.colors, b.colors);
    assert_eq!(a.grid, b.grid);
}

#[test]
fn round_trips_in_all_three_formats() {
    let ply = PlyFile::from_cloud(&sample_cloud(), "round trip");
    let le_bytes = ply.to_bytes(Format::BinaryLittleEndian);
    for format in Format::ALL.iter().copied() {
        let bytes = ply.to_bytes(format);
        let back = PlyFile::parse(&bytes).unwrap();
        assert_eq!(back.format(), format);
        same_cloud(back.cloud(), &sample_cloud());
        // And back to little endian: byte-identical to the original.
        assert_eq!(
            back.to_bytes(Format::BinaryLittleEndian),
            le_bytes,
            "{format}"
        );
    }
}

#[test]
fn double_positions_are_narrowed_and_written_back_untouched() {
    let header = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
    let x = 0.1f64 + 1e-12; // not representable in f32: must come back bit for bit
    let body = [
        le(&[&x, &0.0f64, &1.0f64, &10u8, &10u8, &10u8]),
        le(&[&0.1f64, &0.0f64, &1.0f64, &30u8, &30u8, &30u8]),
    ]
    .concat();
    let bytes = file(header, &body);
    let mut ply = PlyFile::parse(&bytes).unwrap();
    // SPEC §9: each double axis relative to ⌊its minimum⌋ (here 0, 0, 1).
    assert_eq!(ply.origin(), [0.0, 0.0, 1.0]);
    assert_eq!(ply.cloud().positions[0], [x as f32, 0.0, 0.0]);
    let out = smooth(
        ply.cloud(),
        &SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.05),
    )
    .unwrap();
    assert_eq!(out.colors, vec![[20; 3]; 2]);
    ply.set_colors(&out.colors, &out.smoothed).unwrap();
    let written = ply.to_bytes(Format::BinaryLittleEndian);
    let expected = [
        le(&[&x, &0.0f64, &1.0f64, &20u8, &20u8, &20u8]),
        le(&[&0.1f64, &0.0f64, &1.0f64, &20u8, &20u8, &20u8]),
    ]
    .concat();
    assert_eq!(written, file(header, &expected));
}

#[test]
fn ushort_and_float_colors_convert_both_ways() {
    let header = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty ushort red\nproperty float green\nproperty double blue\nend_header\n";
    let be = |v: &[&[u8]]| v.concat();
    let body = be(&[
        &0f32.to_be_bytes(),
        &0f32.to_be_bytes(),
        &0f32.to_be_bytes(),
        &65535u16.to_be_bytes(),
        &0.5f32.to_be_bytes(),
        &1.5f64.to_be_bytes(),
        &9f32.to_be_bytes(),
        &0f32.to_be_bytes(),
        &0f32.to_be_bytes(),
        &32767u16.to_be_bytes(),
        &(-0.2f32).to_be_bytes(),
        &0.25f64.to_be_bytes(),
        &0f32.to_be_bytes(),
        &9f32.to_be_bytes(),
        &0f32.to_be_bytes(),
        &257u16.to_be_bytes(),
        &1.0f32.to_be_bytes(),
        &0.0f64.to_be_bytes(),
    ]);
    let mut ply = PlyFile::parse(&file(header, &body)).unwrap();
    // ushort: round(v·255/65535): 65535 -> 255, 32767 -> 127.498 -> 127, 257 -> 1.
    // float/double: round(clamp(v, 0, 1)·255): 0.5 -> 127.5 -> 128, 1.5 -> 255, −0.2 -> 0, 0.25 -> 63.75 -> 64.
    assert_eq!(
        ply.cloud().colors,
        vec![[255, 128, 255], [127, 0, 64], [1, 255, 0]]
    );
    // Only the first point is rewritten: ushort as v·257, float as v/255, double as v/255.
    ply.set_colors(&[[2, 51, 255], [0, 0, 0], [0, 0, 0]], &[true, false, false])
        .unwrap();
    let back = ply.to_bytes(Format::BinaryBigEndian);
    let expected = [
        be(&[
            &0f32.to_be_bytes(),
            &0f32.to_be_bytes(),
            &0f32.to_be_bytes(),
            &514u16.to_be_bytes(),
            &(51f32 / 255.0).to_be_bytes(),
            &1.0f64.to_be_bytes(),
        ]),
        body[26..].to_vec(),
    ]
    .concat();
    assert_eq!(back, file(header, &expected));
}

#[test]
fn the_three_color_name_families() {
    for names in [
        ["red", "green", "blue"],
        ["diffuse_red", "diffuse_green", "diffuse_blue"],
        ["r", "g", "b"],
    ] {
        let header = format!(
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty uchar {}\nproperty uint8 {}\nproperty uchar {}\nend_header\n",
            names[0], names[1], names[2]
        );
        let ply = PlyFile::parse(&file(&header, b"1 2 3 4 5 6\n")).unwrap();
        assert_eq!(ply.cloud().colors, vec![[4, 5, 6]], "{names:?}");
    }
}

/// A file with normals, alpha, a face element with a list, comments and obj_info.
fn rich_file(format: &str) -> Vec<u8> {
    let header = format!(
        "ply\nformat {format} 1.0\ncomment made by a test\nobj_info scanner test\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\nelement face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\ncomment trailing comment\nend_header\n"
    );
    let vertex = |x: f32, y: f32, c: u8| {
        le(&[
            &x,
            &y,
            &1.0f32,
            &0.0f32,
            &0.0f32,
            &-1.0f32,
            &c,
            &(c / 2),
            &(255 - c),
            &200u8,
        ])
    };
    let body = [
        vertex(0.0, 0.0, 10),
        vertex(0.01, 0.0, 20),
        vertex(0.0, 0.01, 30),
        vertex(0.01, 0.01, 40),
        le(&[&3u8, &0i32, &1i32, &2i32, &7u8]),
        le(&[&4u8, &0i32, &1i32, &3i32, &2i32, &9u8]),
    ]
    .concat();
    file(&header, &body)
}

#[test]
fn taking_the_buffer_reads_the_same_file_in_every_format() {
    let little = rich_file("binary_little_endian");
    let ply = PlyFile::parse(&little).unwrap();
    for format in [
        Format::BinaryLittleEndian,
        Format::BinaryBigEndian,
        Format::Ascii,
    ] {
        let bytes = ply.to_bytes(format);
        let owned = PlyFile::parse_owned(bytes.clone()).unwrap();
        // The vertices (112 of the body's 141 bytes) were left in the buffer.
        assert_eq!(owned.to_bytes(format), bytes, "{format}");
        assert_eq!(
            owned.to_bytes(Format::BinaryLittleEndian),
            little,
            "{format}"
        );
        assert_eq!(owned.cloud().colors, ply.cloud().colors, "{format}");
    }
    let truncated = little[..little.len() - 3].to_vec();
    assert_eq!(
        PlyFile::parse_owned(truncated.clone()).unwrap_err(),
        PlyFile::parse(&truncated).unwrap_err()
    );
}

#[test]
fn extras_and_faces_are_byte_identical_after_a_filter() {
    let input = rich_file("binary_little_endian");
    let mut ply = PlyFile::parse(&input).unwrap();
    assert_eq!(
        ply.elements()
            .iter()
            .map(|e| (e.name.as_str(), e.count))
            .collect::<Vec<_>>(),
        [("vertex", 4), ("face", 2)]
    );
    let out = smooth(
        ply.cloud(),
        &SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.5),
    )
    .unwrap();
    // All four see each other: red (10+20+30+40)/4 = 25, green (5+10+15+20)/4 = 12.5 -> 13, blue 230.
    assert_eq!(out.colors, vec![[25, 13, 230]; 4]);
    ply.set_colors(&out.colors, &out.smoothed).unwrap();
    let output = ply.to_bytes(ply.format());
    assert_eq!(output.len(), input.len());
    let body = input
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    assert_eq!(output[..body], input[..body], "header");
    for v in 0..4 {
        let at = body + v * 28;
        assert_eq!(
            output[at..at + 24],
            input[at..at + 24],
            "position and normal of vertex {v}"
        );
        assert_eq!(output[at + 24..at + 27], [25, 13, 230]);
        assert_eq!(output[at + 27], 200, "alpha");
    }
    assert_eq!(output[body + 4 * 28..], input[body + 4 * 28..], "faces");
    // The same through ascii and big endian and back.
    for format in [Format::Ascii, Format::BinaryBigEndian] {
        let there = PlyFile::parse(&ply.to_bytes(format)).unwrap();
        assert_eq!(
            there.to_bytes(Format::BinaryLittleEndian),
            output,
            "{format}"
        );
    }
}

#[test]
fn an_ascii_file_with_crlf_and_blank_lines_reads() {
    let text = "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\nproperty uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\nend_header\r\n0 0 nan 1 2 3\r\n\r\n  1e-3\t2 3 4 5 6\r\n\r\n";
    let ply = PlyFile::parse(text.as_bytes()).unwrap();
    assert!(ply.cloud().positions[0][2].is_nan());
    assert_eq!(ply.cloud().positions[1], [0.001, 2.0, 3.0]);
    assert_eq!(ply.cloud().colors, vec![[1, 2, 3], [4, 5, 6]]);
}

#[test]
fn organized_size_comes_from_obj_info() {
    let cloud = sample_cloud();
    let ply = PlyFile::parse(&PlyFile::from_cloud(&cloud, "x").to_bytes(Format::Ascii)).unwrap();
    assert_eq!(ply.cloud().grid, cloud.grid);
    // W·H ≠ N: unorganized.
    let text = String::from_utf8(PlyFile::from_cloud(&cloud, "x").to_bytes(Format::Ascii))
        .unwrap()
        .replace("num_cols 5", "num_cols 4");
    assert_eq!(PlyFile::parse(text.as_bytes()).unwrap().cloud().grid, None);
}

const XYZRGB: &str = "property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n";

fn ascii(vertices: usize, body: &str) -> Vec<u8> {
    format!("ply\nformat ascii 1.0\nelement vertex {vertices}\n{XYZRGB}end_header\n{body}")
        .into_bytes()
}

fn error_of(bytes: &[u8]) -> Error {
    PlyFile::parse(bytes).expect_err("must fail")
}

#[test]
fn error_bad_magic() {
    assert!(matches!(
        error_of(b"PK\x03\x04 zip"),
        Error::BadMagic { .. }
    ));
    assert!(matches!(
        error_of(b"plyx\nformat ascii 1.0\n"),
        Error::BadMagic { .. }
    ));
    assert!(matches!(error_of(b""), Error::BadMagic { .. }));
}

#[test]
fn error_unknown_format() {
    let e = error_of(b"ply\nformat binary_middle_endian 1.0\nend_header\n");
    assert_eq!(
        e,
        Error::UnknownFormat {
            line: 2,
            format: "binary_middle_endian 1.0".into()
        }
    );
    assert!(e.to_string().contains("line 2"), "{e}");
    assert!(matches!(
        error_of(b"ply\nformat ascii 2.0\nend_header\n"),
        Error::UnknownFormat { line: 2, .. }
    ));
}

#[test]
fn error_unknown_property_type() {
    let e = error_of(
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty quad y\nend_header\n",
    );
    assert_eq!(
        e,
        Error::UnknownPropertyType {
            line: 5,
            type_name: "quad".into()
        }
    );
}

#[test]
fn error_missing_positions_or_colors() {
    let no_z = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n1 2 3 4 5\n";
    assert_eq!(error_of(no_z), Error::MissingPosition { axis: "z" });
    let no_blue = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nend_header\n1 2 3 4 5\n";
    assert_eq!(error_of(no_blue), Error::MissingColor);
    let no_vertex = b"ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
    assert_eq!(error_of(no_vertex), Error::MissingVertexElement);
    let int_color = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty int red\nproperty uchar green\nproperty uchar blue\nend_header\n1 2 3 4 5 6\n";
    assert!(
        matches!(error_of(int_color), Error::UnsupportedPropertyType { ref property, .. } if property == "red")
    );
}

#[test]
fn error_list_in_vertex() {
    let bytes = format!(
        "ply\nformat ascii 1.0\nelement vertex 1\n{XYZRGB}property list uchar int neighbours\nend_header\n1 2 3 4 5 6 0\n"
    );
    assert_eq!(
        error_of(bytes.as_bytes()),
        Error::ListInVertex {
            property: "neighbours".into()
        }
    );
}

#[test]
fn error_non_numeric_ascii_token_names_its_line() {
    // Header: 10 lines; the body's second line is line 12.
    let e = error_of(&ascii(2, "0 0 0 1 2 3\n0 0 zero 1 2 3\n"));
    match &e {
        Error::BadAsciiToken {
            line,
            token,
            property,
            ..
        } => assert_eq!(
            (*line, token.as_str(), property.as_str()),
            (12, "zero", "z")
        ),
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("line 12"), "{e}");
    // Out of range for the type is not a number of that type either.
    assert!(matches!(
        error_of(&ascii(1, "0 0 0 256 0 0\n")),
        Error::BadAsciiToken { line: 11, .. }
    ));
}

#[test]
fn error_truncated_body_names_the_byte_offset() {
    // Binary with a list element cut in the middle of a face.
    let input = rich_file("binary_little_endian");
    let cut = &input[..input.len() - 5];
    let e = error_of(cut);
    assert_eq!(
        e,
        Error::Truncated {
            offset: cut.len(),
            element: "face".into()
        }
    );
    assert!(
        e.to_string()
            .contains(&format!("byte offset {}", cut.len())),
        "{e}"
    );
    // Ascii: values run out.
    let short = ascii(2, "0.000 0.000 0.000 1 2 3\n0.5 0.5 0.5 1\n");
    assert_eq!(
        error_of(&short),
        Error::Truncated {
            offset: short.len(),
            element: "vertex".into()
        }
    );
}

#[test]
fn error_a_declaration_larger_than_the_file_is_refused_before_allocating() {
    // 4 billion vertices of 15 bytes would be 60 GB: refused from the header alone.
    let header = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n{XYZRGB}end_header\n"
    );
    let bytes = file(&header, &[0u8; 30]);
    match error_of(&bytes) {
        Error::DeclaredTooLarge {
            declared,
            needed,
            available,
            offset,
            ..
        } => {
            assert_eq!(
                (declared, needed, available, offset),
                (4_000_000_000, 60_000_000_000, 30, bytes.len())
            )
        }
        other => panic!("{other:?}"),
    }
    // A fixed-size binary body cut short is caught the same way, at its end.
    let full = PlyFile::from_cloud(&sample_cloud(), "").to_bytes(Format::BinaryLittleEndian);
    assert!(
        matches!(error_of(&full[..full.len() - 1]), Error::DeclaredTooLarge { offset, .. } if offset == full.len() - 1)
    );
    assert!(matches!(
        error_of(&ascii(1_000_000, "1 2 3 4 5 6\n")),
        Error::DeclaredTooLarge { .. }
    ));
}

#[test]
fn error_trailing_garbage() {
    let mut bytes = PlyFile::from_cloud(&sample_cloud(), "").to_bytes(Format::BinaryLittleEndian);
    let end = bytes.len();
    bytes.extend_from_slice(b"junk");
    assert_eq!(error_of(&bytes), Error::TrailingData { offset: end });
    let text = ascii(1, "1 2 3 4 5 6\n  \n 7\n");
    assert_eq!(
        error_of(&text),
        Error::TrailingData {
            offset: text.len() - 2
        }
    );
    // White space after the last element is fine.
    assert!(PlyFile::parse(&ascii(1, "1 2 3 4 5 6\n\n \t\n")).is_ok());
}

#[test]
fn error_nan_color_and_header_mistakes() {
    let header = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty float red\nproperty float green\nproperty float blue\nend_header\n";
    let e = error_of(&file(header, b"0 0 0 0 0 0\n0 0 0 0.5 nan 1\n"));
    assert_eq!(
        e,
        Error::NanColor {
            vertex: 1,
            property: "green".into()
        }
    );
    assert!(matches!(
        error_of(b"ply\nformat ascii 1.0\nelement vertex 1\n"),
        Error::BadHeader { .. }
    ));
    assert!(matches!(
        error_of(b"ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
        Error::BadHeader { line: 3, .. }
    ));
    assert!(matches!(
        error_of(b"ply\nformat ascii 1.0\nelement vertex -1\nend_header\n"),
        Error::BadHeader { line: 3, .. }
    ));
    assert!(matches!(
        error_of(b"ply\nformat ascii 1.0\nbogus\nend_header\n"),
        Error::BadHeader { line: 3, .. }
    ));
}

#[test]
fn set_colors_checks_lengths() {
    let mut ply = PlyFile::from_cloud(&sample_cloud(), "");
    assert!(matches!(
        ply.set_colors(&[[0; 3]], &[true]),
        Err(Error::LengthMismatch { .. })
    ));
}

/// A binary PLY of `cloud` with double positions moved by `shift`.
fn double_ply(cloud: &PointCloud, shift: [f64; 3]) -> Vec<u8> {
    let header = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
        cloud.len()
    );
    let mut body = Vec::new();
    for (p, c) in cloud.positions.iter().zip(&cloud.colors) {
        for k in 0..3 {
            body.extend_from_slice(&(p[k] as f64 + shift[k]).to_le_bytes());
        }
        body.extend_from_slice(c);
    }
    file(&header, &body)
}

#[test]
fn a_scan_moved_by_a_million_metres_smooths_the_same() {
    // Positions on a 2^-16 m lattice, so that the shifted doubles are exact.
    let mut cloud = colorsmooth::make_scene("office", 64, 48, true, 2).unwrap();
    for p in &mut cloud.positions {
        *p = p.map(|v| (v * 65536.0).round() / 65536.0);
    }
    cloud.colors =
        colorsmooth::add_noise(&cloud, colorsmooth::Noise::Gaussian { sigma: 12.0 }, 4).unwrap();
    let options = SmoothOptions::new(Filter::Bilateral, Method::Original).with_radius(0.1);
    let here = PlyFile::parse(&double_ply(&cloud, [0.0; 3])).unwrap();
    let far = PlyFile::parse(&double_ply(&cloud, [1e6, 5e6, 0.0])).unwrap();
    assert_eq!(far.origin()[0] - here.origin()[0], 1e6);
    assert_eq!(far.origin()[1] - here.origin()[1], 5e6);
    let a = smooth(here.cloud(), &options).unwrap();
    let b = smooth(far.cloud(), &options).unwrap();
    assert!(a.stats.smoothed > 1000);
    assert_eq!(a.colors, b.colors);
    // Without the origin, f32 at 10⁶ / 5·10⁶ m has a spacing of 1/16 / 1/2 m:
    // the x-y footprint collapses onto a few lattice points.
    let collapsed: std::collections::HashSet<[u32; 2]> = cloud
        .positions
        .iter()
        .filter(|p| colorsmooth::is_valid_position(p))
        .map(|p| [(p[0] as f64 + 1e6) as f32, (p[1] as f64 + 5e6) as f32].map(f32::to_bits))
        .collect();
    assert!(
        collapsed.len() * 5 < cloud.valid_count(),
        "{} distinct",
        collapsed.len()
    );
}

/// A 3-point PLY whose colors are one packed property (`decl`) holding `values`.
fn packed_ply(format: Format, decl: &str, values: [u32; 3]) -> Vec<u8> {
    let header = |f: Format| {
        format!(
            "ply\nformat {f} 1.0\ncomment packed colors as PCL writes them\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n{decl}\nproperty float intensity\nend_header\n"
        )
    };
    let mut body = Vec::new();
    for (i, v) in values.iter().enumerate() {
        body.extend(le(&[&(0.01 * i as f32), &0f32, &1f32]));
        body.extend_from_slice(&v.to_le_bytes());
        body.extend(le(&[&0.5f32]));
    }
    let binary = file(&header(Format::BinaryLittleEndian), &body);
    if format == Format::BinaryLittleEndian {
        return binary;
    }
    PlyFile::parse(&binary).unwrap().to_bytes(format)
}

#[test]
fn packed_rgb_and_rgba_are_colors_written_back_packed_with_alpha_kept() {
    let values = [0x80_0a_14_1e, 0xff_28_32_3c, 0x01_46_50_5a];
    for decl in [
        "property float rgb",
        "property uint rgb",
        "property uint rgba",
        "property uint32 rgba",
    ] {
        for format in [
            Format::BinaryLittleEndian,
            Format::BinaryBigEndian,
            Format::Ascii,
        ] {
            let bytes = packed_ply(format, decl, values);
            let mut ply = PlyFile::parse(&bytes).unwrap();
            assert_eq!(
                ply.cloud().colors,
                vec![[10, 20, 30], [40, 50, 60], [70, 80, 90]],
                "{decl} {format}"
            );
            let out = smooth(
                ply.cloud(),
                &SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.015),
            )
            .unwrap();
            assert_eq!(out.colors, vec![[25, 35, 45], [40, 50, 60], [55, 65, 75]]);
            ply.set_colors(&out.colors, &out.smoothed).unwrap();
            let back = PlyFile::parse(&ply.to_bytes(Format::BinaryLittleEndian)).unwrap();
            let raw: Vec<u32> = back.elements()[0]
                .data()
                .chunks_exact(20)
                .map(|r| u32::from_le_bytes(r[12..16].try_into().unwrap()))
                .collect();
            assert_eq!(
                raw,
                vec![0x80_19_23_2d, 0xff_28_32_3c, 0x01_37_41_4b],
                "{decl} {format}"
            );
            // Everything else unchanged: the same file but for the colors.
            let unchanged = PlyFile::parse(&bytes).unwrap();
            assert_eq!(unchanged.to_bytes(format), bytes);
        }
    }
}

#[test]
fn a_packed_color_of_another_type_names_the_types_allowed() {
    let header = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty uchar rgb\nend_header\n";
    let err = PlyFile::parse(&file(header, b"0 0 0 7\n")).unwrap_err();
    assert_eq!(
        err.to_string(),
        "PLY vertex property `rgb` has type uchar, expected float or uint (packed 0x00RRGGBB)"
    );
}
