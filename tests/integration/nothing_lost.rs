//! Nothing lost, as properties over random files: PLY and PCD clouds with
//! random extra properties, fields and elements, smoothed; every byte
//! outside the smoothed points' color values is unchanged.

use colorsmooth::{CloudFile, Filter, Method, SmoothOptions, smooth};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn runner() -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases: 64,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[11; 32]),
    )
}

const TYPES: [(&str, usize); 8] = [
    ("char", 1),
    ("uchar", 1),
    ("short", 2),
    ("ushort", 2),
    ("int", 4),
    ("uint", 4),
    ("float", 4),
    ("double", 8),
];

/// Points in a 0.1 m box with colors, extra vertex properties (type index,
/// bytes per point) placed before and after the colors, and face lists.
#[derive(Debug, Clone)]
struct RandomFile {
    positions: Vec<[f32; 3]>,
    colors: Vec<[u8; 3]>,
    before: Vec<(usize, Vec<u8>)>,
    after: Vec<(usize, Vec<u8>)>,
    faces: Vec<Vec<i32>>,
}

fn random_files() -> impl Strategy<Value = RandomFile> {
    (2usize..40).prop_flat_map(|n| {
        let extra = || {
            proptest::collection::vec(
                (0usize..8).prop_flat_map(move |t| {
                    (
                        Just(t),
                        proptest::collection::vec(any::<u8>(), n * TYPES[t].1),
                    )
                }),
                0..3,
            )
        };
        (
            proptest::collection::vec(proptest::array::uniform3(0.0f32..0.1), n),
            proptest::collection::vec(proptest::array::uniform3(any::<u8>()), n),
            extra(),
            extra(),
            proptest::collection::vec(proptest::collection::vec(0i32..40, 0..5), 0..4),
        )
            .prop_map(|(positions, colors, before, after, faces)| RandomFile {
                positions,
                colors,
                before,
                after,
                faces,
            })
    })
}

fn ply_bytes(f: &RandomFile) -> Vec<u8> {
    let n = f.positions.len();
    let mut header =
        format!("ply\nformat binary_little_endian 1.0\ncomment random\nelement vertex {n}\n");
    let props = |extra: &[(usize, Vec<u8>)], tag: &str| -> String {
        extra
            .iter()
            .enumerate()
            .map(|(k, (t, _))| format!("property {} {tag}{k}\n", TYPES[*t].0))
            .collect()
    };
    header += &props(&f.before, "b");
    header += "property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n";
    header += &props(&f.after, "a");
    header += &format!(
        "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        f.faces.len()
    );
    let mut out = header.into_bytes();
    for i in 0..n {
        for (t, bytes) in &f.before {
            let size = TYPES[*t].1;
            out.extend_from_slice(&bytes[i * size..(i + 1) * size]);
        }
        for v in f.positions[i] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&f.colors[i]);
        for (t, bytes) in &f.after {
            let size = TYPES[*t].1;
            out.extend_from_slice(&bytes[i * size..(i + 1) * size]);
        }
    }
    for face in &f.faces {
        out.push(face.len() as u8);
        for v in face {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// The PCD of the same points: an `rgb` uint field between random extra fields.
fn pcd_bytes(f: &RandomFile) -> Vec<u8> {
    let n = f.positions.len();
    let kind = |t: usize| match TYPES[t].0 {
        "char" | "short" | "int" => "I",
        "float" | "double" => "F",
        _ => "U",
    };
    let (mut names, mut sizes, mut types) = (Vec::new(), Vec::new(), Vec::new());
    for (k, (t, _)) in f.before.iter().enumerate() {
        names.push(format!("b{k}"));
        sizes.push(TYPES[*t].1.to_string());
        types.push(kind(*t).to_string());
    }
    for name in ["x", "y", "z", "rgb"] {
        names.push(name.into());
        sizes.push("4".into());
        types.push(if name == "rgb" { "U" } else { "F" }.into());
    }
    for (k, (t, _)) in f.after.iter().enumerate() {
        names.push(format!("a{k}"));
        sizes.push(TYPES[*t].1.to_string());
        types.push(kind(*t).to_string());
    }
    let mut out = format!(
        "# .PCD v0.7\nVERSION 0.7\nFIELDS {}\nSIZE {}\nTYPE {}\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n",
        names.join(" "), sizes.join(" "), types.join(" ")
    )
    .into_bytes();
    for i in 0..n {
        for (t, bytes) in &f.before {
            out.extend_from_slice(&bytes[i * TYPES[*t].1..(i + 1) * TYPES[*t].1]);
        }
        for v in f.positions[i] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        let [r, g, b] = f.colors[i];
        out.extend_from_slice(
            &(0xff00_0000u32 | (r as u32) << 16 | (g as u32) << 8 | b as u32).to_le_bytes(),
        );
        for (t, bytes) in &f.after {
            out.extend_from_slice(&bytes[i * TYPES[*t].1..(i + 1) * TYPES[*t].1]);
        }
    }
    out
}

/// Smooths the file; returns the input, the output and, per point, whether
/// it was smoothed and the byte offset and width of each color value.
fn smoothed(bytes: Vec<u8>) -> (Vec<u8>, Vec<u8>, Vec<bool>) {
    let mut file = CloudFile::parse(&bytes).unwrap();
    let out = smooth(
        file.cloud(),
        &SmoothOptions::new(Filter::Mean, Method::Original).with_radius(0.03),
    )
    .unwrap();
    file.set_colors(&out.colors, &out.smoothed).unwrap();
    (bytes, file.to_bytes(None).unwrap(), out.smoothed)
}

#[test]
fn every_byte_but_the_smoothed_colors_is_kept() {
    runner()
        .run(&random_files(), |f| {
            let n = f.positions.len();
            let extra = |e: &[(usize, Vec<u8>)]| e.iter().map(|(t, _)| TYPES[*t].1).sum::<usize>();
            let (before, after) = (extra(&f.before), extra(&f.after));
            for (bytes, stride, color_at, color_len, header) in [
                (ply_bytes(&f), before + 15 + after, before + 12, 3, 0),
                (pcd_bytes(&f), before + 16 + after, before + 12, 3, 1),
            ] {
                let head = bytes.len()
                    - if header == 0 {
                        n * stride + f.faces.iter().map(|v| 1 + 4 * v.len()).sum::<usize>()
                    } else {
                        n * stride
                    };
                let (input, output, smoothed) = smoothed(bytes);
                prop_assert_eq!(input.len(), output.len());
                prop_assert_eq!(&input[..head], &output[..head]);
                for (k, (a, b)) in input[head..].iter().zip(&output[head..]).enumerate() {
                    let point = k / stride;
                    let in_color =
                        point < n && (color_at..color_at + color_len).contains(&(k % stride));
                    if !(in_color && smoothed[point]) {
                        prop_assert_eq!(a, b, "byte {} of the body (point {})", k, point);
                    }
                }
            }
            Ok(())
        })
        .unwrap();
}
