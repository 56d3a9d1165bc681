//! Golden vectors shared by the native and the wasm runs.
//!
//! A small generated scene (96×72 with depth noise, NaN holes and color
//! noise) is smoothed with every filter × method × a few parameter sets; the
//! SHA-256 of the outputs, the counts and the UQI, global and windowed (as f64 bits), must equal
//! `tests/golden/parity.json` bit for bit — natively (`cargo test`) and in
//! wasm on Node (`cargo test --target wasm32-unknown-unknown --test parity`).
//! `REGENERATE_GOLDEN=1 cargo test --test parity` rewrites the file natively.

use colorsmooth::{
    ColorRange, Filter, Method, Noise, PointCloud, SmoothOptions, add_noise, make_scene, quality,
    smooth, windowed_quality_of_colors,
};
use serde_json::{Value, json};
use sha2::{Digest, Sha256};

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

const GOLDEN: &str = include_str!("golden/parity.json");

fn sha256(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn f64_bytes(values: &[f64]) -> Vec<u8> {
    values
        .iter()
        .flat_map(|v| v.to_bits().to_le_bytes())
        .collect()
}

/// The clean scene and its noisy colors.
fn input() -> (PointCloud, PointCloud) {
    let mut clean = make_scene("kinect", 96, 72, true, 3).unwrap();
    for i in (0..clean.len()).step_by(37) {
        clean.positions[i] = [f32::NAN; 3];
    }
    let mut noisy = clean.clone();
    noisy.colors = add_noise(&clean, Noise::Gaussian { sigma: 12.0 }, 1).unwrap();
    let mut noisy_sp = noisy.clone();
    noisy_sp.colors = add_noise(&noisy, Noise::SaltPepper { rho: 0.03 }, 2).unwrap();
    (clean, noisy_sp)
}

fn cases() -> Vec<SmoothOptions> {
    let mut cases = Vec::new();
    for &method in Method::ALL {
        for &filter in Filter::ALL {
            cases.push(SmoothOptions::new(filter, method).with_radius(0.08));
            cases.push(
                SmoothOptions::new(filter, method)
                    .with_radius(0.15)
                    .with_threshold(5.5)
                    .with_sigma_c(12.0)
                    .with_range(ColorRange::Rgb)
                    .with_seed(7),
            );
        }
    }
    cases.push(
        SmoothOptions::new(Filter::Gaussian, Method::Variation)
            .with_radius(0.12)
            .with_sigma_s(0.03),
    );
    cases.push(
        SmoothOptions::new(Filter::Bilateral, Method::Batch)
            .with_radius(0.12)
            .with_sigma_s(0.05)
            .with_seed(3),
    );
    cases
}

fn describe(o: &SmoothOptions) -> String {
    format!(
        "{} {} r={} t={} sigma_s={:?} sigma_c={} range={} seed={}",
        o.filter, o.method, o.radius, o.threshold, o.sigma_s, o.sigma_c, o.range, o.seed
    )
}

fn compute() -> Value {
    let (clean, noisy) = input();
    let positions: Vec<u8> = clean
        .positions
        .iter()
        .flat_map(|p| p.iter().flat_map(|v| v.to_le_bytes()))
        .collect();
    let results: Vec<Value> = cases()
        .iter()
        .map(|o| {
            let out = smooth(&noisy, o).unwrap();
            let mut result = noisy.clone();
            result.colors = out.colors.clone();
            let q = quality(&clean, &result).unwrap();
            // Over every window: the holes leave no complete window otherwise.
            let all = vec![true; clean.len()];
            let grid = clean.grid.unwrap();
            let windowed =
                windowed_quality_of_colors(&clean.colors, &out.colors, &all, grid).unwrap();
            json!({
                "case": describe(o),
                "options": {
                    "filter": o.filter.name(), "method": o.method.name(), "radius": o.radius, "sigmaS": o.sigma_s,
                    "sigmaC": o.sigma_c, "range": o.range.name(), "threshold": o.threshold, "seed": o.seed,
                },
                "colors_sha256": sha256(out.colors.as_flattened()),
                "radius_sha256": sha256(&f64_bytes(&out.radius)),
                "entropy_sha256": sha256(&f64_bytes(&out.entropy)),
                "smoothed": out.stats.smoothed,
                "seeds": out.stats.seeds,
                "neighbors_visited": out.stats.neighbors_visited,
                "uqi": q.uqi,
                "uqi_bits": format!("{:016x}", q.uqi.to_bits()),
                "uqi_windowed": windowed.uqi,
                "uqi_windowed_bits": format!("{:016x}", windowed.uqi.to_bits()),
            })
        })
        .collect();
    json!({
        "input": {
            "scene": "kinect 96x72, depth noise seed 3, every 37th point NaN, gaussian sigma 12 seed 1, salt-pepper rho 0.03 seed 2",
            "positions_sha256": sha256(&positions),
            "clean_sha256": sha256(clean.colors.as_flattened()),
            "noisy_sha256": sha256(noisy.colors.as_flattened()),
            "valid": clean.valid_count(),
        },
        "cases": results,
    })
}

#[test]
fn outputs_match_the_golden_vectors_bit_for_bit() {
    let got = compute();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("REGENERATE_GOLDEN").is_some() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/parity.json");
        std::fs::write(path, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
        return;
    }
    let want: Value = serde_json::from_str(GOLDEN).unwrap();
    assert_eq!(got["input"], want["input"], "the generated input differs");
    let (got, want) = (
        got["cases"].as_array().unwrap(),
        want["cases"].as_array().unwrap(),
    );
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g, w, "case {}", w["case"]);
    }
}
