//! SPEC §9's color spaces: linear-sRGB values to levels and back, as three.js
//! converts them, and nothing lost for values whose level did not change.

use colorsmooth::{
    ClientColors, ColorSpace, ColorValues, level_of_unit, linear_to_srgb, srgb_to_linear,
    unit_of_level,
};

#[test]
fn every_level_survives_the_round_trip_through_linear() {
    for level in 0..=255u8 {
        let linear = unit_of_level(level, ColorSpace::SrgbLinear);
        assert_eq!(level_of_unit(linear, ColorSpace::SrgbLinear), level);
        // Through an f32, as a Float32Array holds it.
        assert_eq!(
            level_of_unit(linear as f32 as f64, ColorSpace::SrgbLinear),
            level
        );
    }
}

#[test]
fn the_transfer_functions_take_three_js_constants() {
    // Hand-computed from three.js's ColorManagement: below the knee a line,
    // above it ((c + 0.055) / 1.055)^2.4 and 1.055·c^0.41666 − 0.055.
    assert_eq!(srgb_to_linear(0.04), 0.04 * 0.0773993808);
    assert_eq!(linear_to_srgb(0.003), 0.003 * 12.92);
    assert!((srgb_to_linear(0.5) - 0.214_041_140_471_588_2).abs() < 1e-15);
    assert!((linear_to_srgb(0.214_041_140_471_588_2) - 0.5).abs() < 2e-5);
    assert_eq!(level_of_unit(0.5, ColorSpace::SrgbLinear), 188);
    assert_eq!(level_of_unit(0.5, ColorSpace::Srgb), 128);
    // Out of range and the ends.
    assert_eq!(level_of_unit(-0.2, ColorSpace::SrgbLinear), 0);
    assert_eq!(level_of_unit(1.7, ColorSpace::SrgbLinear), 255);
    assert_eq!(unit_of_level(255, ColorSpace::Srgb), 1.0);
}

#[test]
fn values_are_handed_back_in_their_own_representation() {
    // Two points of normalized Uint8 linear values (three.js's PLYLoader).
    let linear = ClientColors::new(
        ColorValues::U8(vec![254, 55, 0, 10, 10, 10]),
        ColorSpace::SrgbLinear,
    )
    .unwrap();
    let levels = linear.levels();
    assert_eq!(levels, [[255, 128, 0], [56, 56, 56]]);
    // Point 0 smoothed: red's level unchanged, so 254 stays 254 (not 255);
    // green and blue changed, rounded as three.js rounds (round(v·255)).
    // Point 1 not smoothed keeps its bytes whatever the levels say.
    let out = linear
        .with_levels(&[[255, 140, 30], [0, 0, 0]], &[true, false])
        .unwrap();
    assert_eq!(out, ColorValues::U8(vec![254, 67, 3, 10, 10, 10]));
    // 16-bit sRGB follows the PLY ushort rule both ways.
    let wide =
        ClientColors::new(ColorValues::U16(vec![0, 32896, 65535]), ColorSpace::Srgb).unwrap();
    assert_eq!(wide.levels(), [[0, 128, 255]]);
    assert_eq!(
        wide.with_levels(&[[1, 128, 254]], &[true]).unwrap(),
        ColorValues::U16(vec![257, 32896, 65278])
    );
    // Float32 sRGB: a changed level is written as level/255, the rest kept bit for bit.
    let float =
        ClientColors::new(ColorValues::F32(vec![0.5, 0.25, 0.75]), ColorSpace::Srgb).unwrap();
    assert_eq!(
        float.with_levels(&[[128, 200, 191]], &[true]).unwrap(),
        ColorValues::F32(vec![0.5, 200.0 / 255.0, 0.75])
    );
}

#[test]
fn bad_client_colors_are_named() {
    let err = ClientColors::new(ColorValues::F32(vec![0.0; 4]), ColorSpace::Srgb).unwrap_err();
    assert_eq!(
        err.to_string(),
        "length mismatch: 4 color values, not a multiple of 3 (r, g, b per point)"
    );
    let nan = ClientColors::new(ColorValues::F32(vec![0.0, f32::NAN, 0.0]), ColorSpace::Srgb);
    assert_eq!(
        nan.unwrap_err().to_string(),
        "invalid parameter colors = NaN at index 1: color values must be numbers"
    );
    let ok = ClientColors::new(ColorValues::U8(vec![1, 2, 3]), ColorSpace::Srgb).unwrap();
    assert!(
        ok.with_levels(&[], &[])
            .unwrap_err()
            .to_string()
            .contains("0 levels and 0 flags for 1 colors")
    );
}
