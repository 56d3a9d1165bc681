//! A corpus of malformed files, made by helpers here: each must give its
//! error kind and say where (line or byte offset); and legal but unusual
//! files, which must read correctly.

use colorsmooth::{CloudFile, Error};

const XYZ_RGB: &str = "property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n";

/// A PLY header: `format`, a vertex element of `n` points with `XYZ_RGB`, and `extra` lines before end_header.
fn header(format: &str, n: &str, extra: &str) -> String {
    format!("ply\nformat {format} 1.0\nelement vertex {n}\n{XYZ_RGB}{extra}end_header\n")
}

/// One binary little-endian record of XYZ_RGB.
fn record(p: [f32; 3], c: [u8; 3]) -> Vec<u8> {
    let mut r: Vec<u8> = p.iter().flat_map(|v| v.to_le_bytes()).collect();
    r.extend_from_slice(&c);
    r
}

fn cat(a: impl AsRef<[u8]>, b: impl AsRef<[u8]>) -> Vec<u8> {
    [a.as_ref(), b.as_ref()].concat()
}

fn error(bytes: &[u8]) -> Error {
    CloudFile::parse(bytes).expect_err("a malformed file must be refused")
}

/// (case, file, is the error of the expected kind, text its message must contain)
type Case = (&'static str, Vec<u8>, fn(&Error) -> bool, String);

fn ply_cases() -> Vec<Case> {
    let two = cat(
        header("binary_little_endian", "2", ""),
        [record([0.0; 3], [1, 2, 3]), record([1.0; 3], [4, 5, 6])].concat(),
    );
    let body_start = header("binary_little_endian", "2", "").len();
    let mut cases: Vec<Case> = vec![
        ("bad magic", b"plx\nformat ascii 1.0\n".to_vec(), |e| matches!(e, Error::UnknownFileFormat { .. }), "found \"plx\"".into()),
        ("magic only", b"ply".to_vec(), |e| matches!(e, Error::BadMagic { .. }), "first line must be `ply`".into()),
        ("empty file", Vec::new(), |e| matches!(e, Error::UnknownFileFormat { .. }), "found \"\"".into()),
        ("missing end_header", header("ascii", "1", "").replace("end_header\n", "").into_bytes(), |e| matches!(e, Error::BadHeader { .. }), "line 10: the header has no `end_header` line".into()),
        ("duplicate property", header("ascii", "1", "property float x\n").into_bytes(), |e| matches!(e, Error::BadHeader { .. }), "line 10: property `x` declared twice".into()),
        ("list in the vertex element", header("ascii", "1", "property list uchar int idx\n").into_bytes(), |e| matches!(e, Error::ListInVertex { .. }), "`idx`".into()),
        ("unknown type", header("ascii", "1", "property float16 w\n").into_bytes(), |e| matches!(e, Error::UnknownPropertyType { .. }), "line 10: unknown property type \"float16\"".into()),
        ("count that overflows", header("ascii", "99999999999999999999999", "").into_bytes(), |e| matches!(e, Error::BadHeader { .. }), "line 3: element count \"99999999999999999999999\"".into()),
        ("10^12 vertices in 1 KB", cat(header("binary_little_endian", "1000000000000", ""), vec![0u8; 900]), |e| matches!(e, Error::DeclaredTooLarge { .. }), "declares 1000000000000 `vertex` records".into()),
        ("unknown format", header("binary_middle_endian", "1", "").into_bytes(), |e| matches!(e, Error::UnknownFormat { .. }), "line 2".into()),
        ("format version 2.0", b"ply\nformat ascii 2.0\nend_header\n".to_vec(), |e| matches!(e, Error::UnknownFormat { .. }), "line 2: unknown format \"ascii 2.0\"".into()),
        ("property before element", b"ply\nformat ascii 1.0\nproperty float x\nend_header\n".to_vec(), |e| matches!(e, Error::BadHeader { .. }), "line 3: `property` before any `element`".into()),
        ("element without count", b"ply\nformat ascii 1.0\nelement vertex\nend_header\n".to_vec(), |e| matches!(e, Error::BadHeader { .. }), "line 3: expected `element NAME COUNT`".into()),
        ("property without name", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float\nend_header\n".to_vec(), |e| matches!(e, Error::BadHeader { .. }), "line 4: expected `property TYPE NAME`".into()),
        ("float list count", header("ascii", "1", "element face 0\nproperty list float int idx\n").into_bytes(), |e| matches!(e, Error::BadHeader { .. }), "line 11: list count type float".into()),
        ("unknown keyword", header("ascii", "1", "colour red\n").into_bytes(), |e| matches!(e, Error::BadHeader { .. }), "line 10: unknown header keyword \"colour\"".into()),
        ("no format line", b"ply\nelement vertex 0\nend_header\n".to_vec(), |e| matches!(e, Error::BadHeader { .. }), "line 3: `end_header` before any `format` line".into()),
        ("no vertex element", b"ply\nformat ascii 1.0\nelement face 0\nend_header\n".to_vec(), |e| matches!(e, Error::MissingVertexElement), "no `vertex` element".into()),
        ("no z", b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n".to_vec(), |e| matches!(e, Error::MissingPosition { axis: "z" }), "no `z`".into()),
        ("no colors", b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n".to_vec(), |e| matches!(e, Error::MissingColor), "no colors".into()),
        ("int colors", header("ascii", "0", "").replace("uchar red", "int red").into_bytes(), |e| matches!(e, Error::UnsupportedPropertyType { .. }), "`red` has type int".into()),
        ("uchar positions", header("ascii", "0", "").replace("float x", "uchar x").into_bytes(), |e| matches!(e, Error::UnsupportedPropertyType { .. }), "`x` has type uchar, expected float or double".into()),
        ("ascii token not a number", cat(header("ascii", "1", ""), "0 0 abc 1 2 3\n"), |e| matches!(e, Error::BadAsciiToken { .. }), "line 11: \"abc\" is not a valid float".into()),
        ("ascii huge color", cat(header("ascii", "1", ""), "0 0 0 300 2 3\n"), |e| matches!(e, Error::BadAsciiToken { .. }), "line 11: \"300\" is not a valid uchar".into()),
        ("ascii huge integer", cat(header("ascii", "1", "property int id\n"), "0 0 0 1 2 3 99999999999\n"), |e| matches!(e, Error::BadAsciiToken { .. }), "line 12: \"99999999999\" is not a valid int".into()),
        ("ascii values missing", cat(header("ascii", "2", ""), "0.0000000000 0.0000000000 0.0000000000 1 2 3\n0 0\n"), |e| matches!(e, Error::Truncated { .. }), "element `vertex` needs more data".into()),
        ("negative list count", cat(header("ascii", "1", "element face 1\nproperty list char int idx\n"), "0 0 0 1 2 3\n-1\n"), |e| matches!(e, Error::BadListCount { .. }), "at line 14: negative list count".into()),
        ("trailing bytes", cat(&two, b"junk"), |e| matches!(e, Error::TrailingData { .. }), format!("byte offset {}", body_start + 30)),
        ("NaN float color", cat(header("ascii", "1", "").replace("uchar red", "float red"), "0 0 0 nan 0 0\n"), |e| matches!(e, Error::NanColor { .. }), "vertex 0: color `red` is NaN".into()),
        ("non-text property line", cat(header("ascii", "0", "").replace("end_header\n", ""), b"property float \xff\xfe\nend_header\n"), |e| matches!(e, Error::BadHeader { .. }), "line 10: the header line is not text".into()),
    ];
    // Truncation at every byte of the last binary record.
    for cut in 1..=15 {
        cases.push((
            "binary record cut short",
            two[..two.len() - cut].to_vec(),
            |e| matches!(e, Error::DeclaredTooLarge { .. } | Error::Truncated { .. }),
            format!("byte offset {}", two.len() - cut),
        ));
    }
    cases
}

fn pcd_cases() -> Vec<Case> {
    let h = |data: &str, points: usize| {
        format!(
            "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH {points}\nHEIGHT 1\nPOINTS {points}\nDATA {data}\n"
        )
    };
    vec![
        (
            "PCD without DATA",
            b"FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nWIDTH 1\n".to_vec(),
            |e| matches!(e, Error::BadPcd { .. }),
            "header line 5: the header ends before its `DATA` line".into(),
        ),
        (
            "PCD unknown TYPE",
            h("ascii", 1)
                .replace("TYPE F F F U", "TYPE F F F Q")
                .into_bytes(),
            |e| matches!(e, Error::BadPcd { .. }),
            "header line 3: unknown TYPE \"Q\"".into(),
        ),
        (
            "PCD FIELDS and SIZE disagree",
            h("ascii", 1)
                .replace("SIZE 4 4 4 4", "SIZE 4 4 4")
                .into_bytes(),
            |e| matches!(e, Error::BadPcd { .. }),
            "4 FIELDS but 3 SIZE".into(),
        ),
        (
            "PCD WIDTH × HEIGHT is not POINTS",
            h("ascii", 2).replace("POINTS 2", "POINTS 3").into_bytes(),
            |e| matches!(e, Error::BadPcd { .. }),
            "WIDTH 2 × HEIGHT 1 is not POINTS 3".into(),
        ),
        (
            "PCD float of 2 bytes",
            h("ascii", 1)
                .replace("SIZE 4 4 4 4", "SIZE 2 4 4 4")
                .into_bytes(),
            |e| matches!(e, Error::BadPcd { .. }),
            "field `x` has TYPE F SIZE 2".into(),
        ),
        (
            "PCD binary cut short",
            cat(h("binary", 2), vec![0u8; 20]),
            |e| matches!(e, Error::BadPcd { .. }),
            "the header declares 2 points of 16 bytes but the body holds only 20 bytes".into(),
        ),
        (
            "PCD binary with trailing data",
            cat(h("binary", 1), [vec![0u8; 16], b"x".to_vec()].concat()),
            |e| matches!(e, Error::BadPcd { .. }),
            "trailing data after the last point".into(),
        ),
        (
            "PCD compressed sizes wrong",
            cat(
                h("binary_compressed", 1),
                [8u32.to_le_bytes(), 99u32.to_le_bytes()].concat(),
            ),
            |e| matches!(e, Error::BadPcd { .. }),
            "uncompressed size 99 is not 1 points × 16 bytes".into(),
        ),
        (
            "PCD ascii bad value",
            cat(h("ascii", 1), "0 0 x 0\n"),
            |e| matches!(e, Error::BadPcd { .. }),
            "line 9: \"x\" is not a valid F 4 (field `z`)".into(),
        ),
        (
            "PCD ascii values missing",
            cat(h("ascii", 2), "0.000000 0.000000 0.000000 0\n0 0\n"),
            |e| matches!(e, Error::BadPcd { .. }),
            "the data ends at point 1 of 2".into(),
        ),
        (
            "PCD x as an integer",
            h("ascii", 1)
                .replace("TYPE F F F U", "TYPE I F F U")
                .into_bytes(),
            |e| matches!(e, Error::BadPcd { .. }),
            "field `x` is I 4 × 1, expected a float".into(),
        ),
    ]
}

fn las_cases() -> Vec<Case> {
    let mut header = vec![0u8; 227];
    header[..4].copy_from_slice(b"LASF");
    header[24] = 1;
    header[25] = 2;
    header[94..96].copy_from_slice(&227u16.to_le_bytes());
    header[96..100].copy_from_slice(&227u32.to_le_bytes());
    header[104] = 2;
    header[105..107].copy_from_slice(&26u16.to_le_bytes());
    header[107..111].copy_from_slice(&10u32.to_le_bytes());
    let with = |at: usize, bytes: &[u8]| {
        let mut h = header.clone();
        h[at..at + bytes.len()].copy_from_slice(bytes);
        h
    };
    vec![
        (
            "LAS version 2.0",
            with(24, &[2, 0]),
            |e| matches!(e, Error::BadLas { .. }),
            "version 2.0".into(),
        ),
        (
            "LAS header size below 227",
            with(94, &100u16.to_le_bytes()),
            |e| matches!(e, Error::BadLas { .. }),
            "header size 100".into(),
        ),
        (
            "LAS records shorter than the format",
            with(105, &20u16.to_le_bytes()),
            |e| matches!(e, Error::BadLas { .. }),
            "point format 2 needs records of at least 26 bytes".into(),
        ),
        (
            "LAS points missing",
            cat(&header, vec![0u8; 26 * 3]),
            |e| matches!(e, Error::BadLas { .. }),
            "truncated at byte offset 305".into(),
        ),
        (
            "LAZ without its VLR",
            with(104, &[0x82]),
            |e| matches!(e, Error::BadLas { .. }),
            "compressed (LAZ) but no laszip VLR".into(),
        ),
    ]
}

#[test]
fn malformed_files_name_their_error_and_where_it_is() {
    let cases: Vec<Case> = [ply_cases(), pcd_cases(), las_cases()].concat();
    assert!(cases.len() >= 30, "{} cases", cases.len());
    let wrong: Vec<String> = cases
        .iter()
        .filter_map(|(name, bytes, kind, location)| {
            let e = error(bytes);
            (!kind(&e) || !e.to_string().contains(location.as_str()))
                .then(|| format!("{name}: {e} [{e:?}] (expected it to say {location:?})"))
        })
        .collect();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn a_header_of_megabytes_of_comments_reads() {
    let comments = "comment a writer that says a great deal about itself\n".repeat(200_000);
    let bytes = cat(
        header("binary_little_endian", "1", "")
            .replace("end_header\n", &format!("{comments}end_header\n")),
        record([0.0, 0.0, 1.0], [9, 8, 7]),
    );
    assert!(bytes.len() > 10_000_000);
    let file = CloudFile::parse(&bytes).unwrap();
    assert_eq!(file.cloud().colors, [[9, 8, 7]]);
    assert_eq!(file.to_bytes(None).unwrap(), bytes);
}

#[test]
fn legal_but_unusual_files_read_correctly() {
    // Elements before and after the vertex element, comments between
    // properties, zero-length lists, a Latin-1 comment, CRLF header lines,
    // NaN and infinite positions (invalid points), huge ascii floats.
    let text = "ply\r\nformat ascii 1.0\r\ncomment cr\u{e9}\u{e9} par un scanner\r\nelement camera 1\r\nproperty float f\r\nelement vertex 4\r\nproperty float x\r\ncomment between properties\r\nproperty float y\r\nproperty float z\r\nproperty uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\nelement face 2\r\nproperty list uchar int vertex_indices\r\nend_header\r\n525.5\n0 0 1 10 20 30\nnan nan nan 0 0 0\ninf 0 1 1 1 1\n1e400 0 1 2 2 2\n0\n3 0 1 3\n";
    let bytes: Vec<u8> = text.chars().map(|c| c as u32 as u8).collect();
    let file = CloudFile::parse(&bytes).unwrap();
    let cloud = file.cloud();
    assert_eq!(cloud.len(), 4);
    assert_eq!(cloud.valid_count(), 1);
    assert_eq!(cloud.colors[0], [10, 20, 30]);
    let CloudFile::Ply(ply) = &file else { panic!() };
    let names: Vec<_> = ply
        .elements()
        .iter()
        .map(|e| (e.name.as_str(), e.count))
        .collect();
    assert_eq!(names, [("camera", 1), ("vertex", 4), ("face", 2)]);
    // Written back: the Latin-1 comment byte for byte.
    let out = file.to_bytes(None).unwrap();
    assert!(out.windows(9).any(|w| w == b"cr\xe9\xe9 par "));
    // Zero vertices is a cloud of nothing, not an error.
    let empty = CloudFile::parse(header("ascii", "0", "").as_bytes()).unwrap();
    assert!(empty.cloud().is_empty());
}

#[test]
fn an_opaque_packed_float_color_survives_ascii() {
    // 0xff801020 as a float is a NaN: ascii writes it as `uint rgb`.
    let head = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty float rgb\nend_header\n";
    let mut bytes = head.as_bytes().to_vec();
    for v in [0f32, 0.0, 1.0] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    bytes.extend_from_slice(&0xff80_1020u32.to_le_bytes());
    let file = CloudFile::parse(&bytes).unwrap();
    assert_eq!(file.cloud().colors, [[0x80, 0x10, 0x20]]);
    let ascii = file.to_bytes(Some(colorsmooth::Encoding::Ascii)).unwrap();
    let text = String::from_utf8(ascii.clone()).unwrap();
    assert!(
        text.contains("property uint rgb\n") && text.ends_with(" 4286582816\n"),
        "{text}"
    );
    assert_eq!(
        CloudFile::parse(&ascii).unwrap().cloud().colors,
        [[0x80, 0x10, 0x20]]
    );
}
