use proptest::prelude::*;

use super::*;

fn limits() -> DecodeLimits {
    DecodeLimits::default()
}

fn f32_image(depth: &[f32], width: u32, height: u32, intrinsics: Intrinsics) -> DepthImage {
    DepthImage::pinhole(
        DepthEncoding::F32,
        depth.iter().flat_map(|d| d.to_le_bytes()).collect(),
        width,
        height,
        intrinsics,
        1.0,
    )
}

fn png_image(data: Vec<u8>, width: u32, height: u32) -> DepthImage {
    DepthImage::pinhole(
        DepthEncoding::Png16,
        data,
        width,
        height,
        Intrinsics::SIMULATED_SENSOR,
        0.001,
    )
}

/// A PNG of another sample format, for the refusal tests.
fn png_of(width: u32, height: u32, color: png::ColorType, depth: png::BitDepth) -> Vec<u8> {
    let samples = color.samples() * (depth as usize).div_ceil(8);
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(color);
    encoder.set_depth(depth);
    let mut writer = encoder.write_header().unwrap();
    writer
        .write_image_data(&vec![7; width as usize * height as usize * samples])
        .unwrap();
    writer.finish().unwrap();
    out
}

#[test]
fn back_projects_a_known_pixel() {
    let k = Intrinsics {
        fx: 2.0,
        fy: 4.0,
        cx: 1.5,
        cy: 1.0,
    };
    let mut depth = vec![0.0f32; 4 * 3];
    // Column u = 3, row v = 2 at 2 m: x = (3 - 1.5) · 2 / 2, y = (2 - 1) · 2 / 4.
    depth[2 * 4 + 3] = 2.0;
    let raw = decode(&f32_image(&depth, 4, 3, k), &limits()).unwrap();
    assert_eq!(raw.points.len(), 12);
    assert_eq!(raw.points[11], Point::new(1.5, 0.5, 2.0));
    assert!(raw.points[..11].iter().all(|p| p.x.is_nan()));
    // The principal point of the default camera looks straight down +z.
    let mut depth = vec![0.0f32; 640 * 480];
    depth[240 * 640 + 320] = 0.75;
    let raw = decode(
        &f32_image(&depth, 640, 480, Intrinsics::SIMULATED_SENSOR),
        &limits(),
    )
    .unwrap();
    assert_eq!(raw.points[240 * 640 + 320], Point::new(0.0, 0.0, 0.75));
}

#[test]
fn invalid_depths_become_nan_points() {
    let k = Intrinsics::SIMULATED_SENSOR;
    let depth = [0.0, -1.0, f32::NAN, f32::INFINITY, 1.0, f32::MAX];
    let mut image = f32_image(&depth, 3, 2, k);
    // f32::MAX × 1e300 overflows to Inf: also invalid.
    image.depth_scale = 1e300;
    let raw = decode(&image, &limits()).unwrap();
    let valid: Vec<bool> = raw.points.iter().map(|p| p.z.is_finite()).collect();
    assert_eq!(valid, [false, false, false, false, true, false]);
}

#[test]
fn png16_round_trip_in_millimeters() {
    let (w, h) = (5u32, 4u32);
    let depth: Vec<f32> = (0..w * h).map(|i| 0.3 + 0.0137 * i as f32).collect();
    let mut with_holes = depth.clone();
    with_holes[3] = 0.0;
    with_holes[7] = f32::NAN;
    with_holes[8] = 70.0; // beyond 65.535 m at 1 mm per unit
    with_holes[9] = -2.0;
    let bytes = encode_png16(&with_holes, w, h, 0.001).unwrap();
    let raw = decode(&png_image(bytes, w, h), &limits()).unwrap();
    for (i, p) in raw.points.iter().enumerate() {
        if [3, 7, 8, 9].contains(&i) {
            assert!(p.z.is_nan(), "pixel {i}: {p:?}");
        } else {
            // Quantized to 1 mm: within half a unit.
            assert!(
                (p.z - f64::from(depth[i])).abs() <= 0.0005 + 1e-9,
                "pixel {i}: {p:?}"
            );
            let u = (i % w as usize) as f64;
            assert!((p.x - (u - 320.0) * p.z / 615.0).abs() < 1e-12);
        }
    }
}

#[test]
fn refuses_other_png_formats_and_sizes() {
    let err = decode(
        &png_image(
            png_of(4, 4, png::ColorType::Grayscale, png::BitDepth::Eight),
            4,
            4,
        ),
        &limits(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::Unsupported { .. }));
    assert!(err.to_string().contains("8-bit Grayscale"), "{err}");
    let err = decode(
        &png_image(
            png_of(4, 4, png::ColorType::Rgb, png::BitDepth::Sixteen),
            4,
            4,
        ),
        &limits(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("16-bit Rgb"), "{err}");
    let png = encode_png16(&[1.0; 6], 3, 2, 0.001).unwrap();
    let err = decode(&png_image(png, 2, 3), &limits()).unwrap_err();
    assert!(
        err.to_string()
            .contains("the png is 3×2 but the request says 2×3"),
        "{err}"
    );
    let err = decode(&png_image(b"not a png".to_vec(), 2, 3), &limits()).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Parse {
                format: "depth png",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn pixel_limits_apply_to_request_and_png_header() {
    let small = DecodeLimits {
        max_points: 1000,
        max_pixels: 50,
    };
    let err = decode(&png_image(Vec::new(), 10, 10), &small).unwrap_err();
    assert!(
        matches!(
            err,
            Error::TooManyPoints {
                count: 100,
                limit: 50,
                ..
            }
        ),
        "{err}"
    );
    // The request claims 5×5, the png header 100×100: refused from the header, before decoding.
    let png = encode_png16(&vec![1.0; 100 * 100], 100, 100, 0.001).unwrap();
    let err = decode(&png_image(png, 5, 5), &small).unwrap_err();
    assert!(
        matches!(
            err,
            Error::TooManyPoints {
                what: "depth png",
                count: 10_000,
                ..
            }
        ),
        "{err}"
    );
    let huge = f32_image(&[], u32::MAX, u32::MAX, Intrinsics::SIMULATED_SENSOR);
    assert!(matches!(
        decode(&huge, &limits()),
        Err(Error::TooManyPoints { .. })
    ));
}

/// 16-bit samples as `sensor_msgs/Image` carries them: `row_pad` bytes after each row.
fn mono16_image(
    values: &[u16],
    width: u32,
    height: u32,
    big_endian: bool,
    row_pad: u32,
) -> DepthImage {
    let step = width * 2 + row_pad;
    let mut data = Vec::new();
    for row in values.chunks(width as usize) {
        for v in row {
            data.extend(if big_endian {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            });
        }
        data.extend(std::iter::repeat_n(0xEE, row_pad as usize));
    }
    DepthImage {
        big_endian,
        row_step: if row_pad == 0 { 0 } else { step },
        ..DepthImage::pinhole(
            DepthEncoding::Mono16,
            data,
            width,
            height,
            Intrinsics::SIMULATED_SENSOR,
            0.001,
        )
    }
}

#[test]
fn raw_16uc1_in_either_byte_order_and_padded_rows_reads_as_the_png() {
    let (w, h) = (5u32, 4u32);
    let depth_m: Vec<f32> = (0..w * h)
        .map(|i| if i == 6 { 0.0 } else { 0.4 + 0.011 * i as f32 })
        .collect();
    let millimeters: Vec<u16> = depth_m
        .iter()
        .map(|d| (f64::from(*d) * 1000.0).round() as u16)
        .collect();
    let png = decode(
        &png_image(encode_png16(&depth_m, w, h, 0.001).unwrap(), w, h),
        &limits(),
    )
    .unwrap();
    for (big_endian, pad) in [(false, 0), (true, 0), (false, 6), (true, 3)] {
        let raw = decode(
            &mono16_image(&millimeters, w, h, big_endian, pad),
            &limits(),
        )
        .unwrap();
        assert_eq!(raw.points.len(), png.points.len());
        for (a, b) in raw.points.iter().zip(&png.points) {
            assert!(a == b || (a.z.is_nan() && b.z.is_nan()), "{a:?} vs {b:?}");
        }
    }
    let mut short = mono16_image(&millimeters, w, h, false, 4);
    short.row_step = 9;
    let err = decode(&short, &limits()).unwrap_err().to_string();
    assert!(
        err.contains("step 9 is less than width 5 × 2 bytes"),
        "{err}"
    );
    let mut truncated = mono16_image(&millimeters, w, h, false, 0);
    truncated.data.pop();
    let err = decode(&truncated, &limits()).unwrap_err().to_string();
    assert!(
        err.contains("39 bytes for a 5×4 image; expected 40"),
        "{err}"
    );
}

#[test]
fn big_endian_32fc1_reads_as_little_endian() {
    let depth: Vec<f32> = (0..6).map(|i| 0.5 + 0.1 * i as f32).collect();
    let k = Intrinsics::SIMULATED_SENSOR;
    let little = decode(&f32_image(&depth, 3, 2, k), &limits()).unwrap();
    let big = DepthImage {
        data: depth.iter().flat_map(|d| d.to_be_bytes()).collect(),
        big_endian: true,
        ..f32_image(&depth, 3, 2, k)
    };
    assert_eq!(decode(&big, &limits()).unwrap().points, little.points);
}

#[test]
fn distorted_pixels_reproject_onto_themselves() {
    let k = Intrinsics::SIMULATED_SENSOR;
    let distortion = Distortion::PlumbBob([0.12, -0.3, 0.002, -0.001, 0.1]);
    let (w, h) = (64u32, 48u32);
    let depth = vec![0.8f32; (w * h) as usize];
    let image = DepthImage {
        distortion,
        intrinsics: Intrinsics {
            fx: 61.5,
            fy: 61.5,
            cx: 32.0,
            cy: 24.0,
        },
        ..f32_image(&depth, w, h, k)
    };
    let raw = decode(&image, &limits()).unwrap();
    let Intrinsics { fx, fy, cx, cy } = image.intrinsics;
    let mut moved = 0.0f64;
    for (i, p) in raw.points.iter().enumerate() {
        assert!((p.z - 0.8).abs() < 1e-6);
        let (xd, yd) = distortion.distort(p.x / p.z, p.y / p.z);
        let (u, v) = ((i % w as usize) as f64, (i / w as usize) as f64);
        assert!(
            (xd * fx + cx - u).abs() < 1e-4 && (yd * fy + cy - v).abs() < 1e-4,
            "pixel {i}"
        );
        moved = moved.max(((p.x / p.z) * fx + cx - u).abs());
    }
    // The lens bends the corner rays of this 64 × 48 image by about half a pixel (0.45 measured):
    // the model did something.
    assert!(moved > 0.3, "{moved}");
}

#[test]
fn validates_f32_length_intrinsics_and_scale() {
    let k = Intrinsics::SIMULATED_SENSOR;
    let mut image = f32_image(&[1.0; 6], 3, 2, k);
    image.data.pop();
    let err = decode(&image, &limits()).unwrap_err().to_string();
    assert!(
        err.contains("23 bytes for a 3×2 image; expected 24"),
        "{err}"
    );
    for bad in [
        Intrinsics { fx: 0.0, ..k },
        Intrinsics { fy: -1.0, ..k },
        Intrinsics { cx: f64::NAN, ..k },
        Intrinsics {
            cy: f64::INFINITY,
            ..k
        },
    ] {
        let err = decode(&f32_image(&[1.0], 1, 1, bad), &limits()).unwrap_err();
        assert!(
            matches!(err, Error::InvalidArgument { ref field, .. } if field == "intrinsics"),
            "{err}"
        );
    }
    for scale in [0.0, -0.001, f64::NAN] {
        let mut image = f32_image(&[1.0], 1, 1, k);
        image.depth_scale = scale;
        assert!(decode(&image, &limits()).is_err());
        assert!(encode_png16(&[1.0], 1, 1, scale).is_err());
    }
    assert!(encode_png16(&[1.0; 3], 2, 2, 0.001).is_err());
    assert!(encode_png16(&[], 0, 0, 0.001).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn arbitrary_data_never_panics(
        data in proptest::collection::vec(any::<u8>(), 0..400),
        width in 0u32..12,
        height in 0u32..12,
    ) {
        for encoding in [DepthEncoding::Png16, DepthEncoding::Mono16, DepthEncoding::F32] {
            let image = DepthImage { encoding, data: data.clone(), ..png_image(Vec::new(), width, height) };
            if let Ok(raw) = decode(&image, &limits()) {
                prop_assert_eq!(raw.points.len(), (width * height) as usize);
            }
        }
    }

    #[test]
    fn mutated_pngs_never_panic(
        cut in any::<prop::sample::Index>(),
        flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..4),
    ) {
        let depth: Vec<f32> = (0..64).map(|i| 0.5 + i as f32 * 0.01).collect();
        let mut bytes = encode_png16(&depth, 8, 8, 0.001).unwrap();
        for (at, value) in flips {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        let len = cut.index(bytes.len() + 1);
        bytes.truncate(len);
        let _ = decode(&png_image(bytes, 8, 8), &limits());
    }
}
