use proptest::prelude::*;

use super::*;

fn limits() -> DecodeLimits {
    DecodeLimits::default()
}

fn sample_points() -> (Vec<Point>, Vec<Vector>) {
    let points = vec![
        Point::new(0.1, -0.2, 0.7),
        Point::new(-1.5, 2.25, 3.0e-3),
        Point::new(123.456, -0.0, 1e-7),
    ];
    let normals = vec![Vector::z(), Vector::new(0.6, 0.0, -0.8), -Vector::x()];
    (points, normals)
}

fn parse_err(bytes: &[u8]) -> String {
    match decode(bytes, &limits()) {
        Err(e @ Error::Parse { .. }) => e.to_string(),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn round_trips_binary_and_ascii_with_and_without_normals() {
    let (points, normals) = sample_points();
    let f32ed = |p: &Point| p.map(|v| v as f32 as f64);
    let expected: Vec<Point> = points.iter().map(f32ed).collect();
    for with_normals in [false, true] {
        let n = with_normals.then_some(normals.as_slice());
        for bytes in [encode_binary(&points, n), encode_ascii(&points, n)] {
            let raw = decode(&bytes, &limits()).unwrap();
            assert_eq!(raw.points, expected);
            assert_eq!(raw.normals.is_some(), with_normals);
            if let Some(got) = raw.normals {
                let want: Vec<Vector> =
                    normals.iter().map(|v| v.map(|c| c as f32 as f64)).collect();
                assert_eq!(got, want);
            }
        }
    }
}

/// Header of a cloud with extra fields around x y z: rgb (U 4), a 3-bin histogram (F 4 × 3),
/// x y z as doubles, intensity (U 2), normals as floats.
fn rich_header(points: usize, data: &str) -> String {
    format!(
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION .7\n\
         FIELDS rgb hist x y z intensity normal_x normal_y normal_z\n\
         SIZE 4 4 8 8 8 2 4 4 4\nTYPE U F F F F U F F F\nCOUNT 1 3 1 1 1 1 1 1 1\n\
         WIDTH {points}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {points}\nDATA {data}\n"
    )
}

/// One point of the rich layout as (field bytes) in field order.
fn rich_fields(i: usize) -> Vec<Vec<u8>> {
    let f = i as f64;
    vec![
        0x00ff_8040u32.to_le_bytes().to_vec(),
        [1.0f32, 2.0, 3.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect(),
        (0.5 + f).to_le_bytes().to_vec(),
        (-0.25 * f).to_le_bytes().to_vec(),
        (1.0 + f / 8.0).to_le_bytes().to_vec(),
        700u16.to_le_bytes().to_vec(),
        0.0f32.to_le_bytes().to_vec(),
        1.0f32.to_le_bytes().to_vec(),
        0.0f32.to_le_bytes().to_vec(),
    ]
}

fn rich_expected(n: usize) -> Vec<Point> {
    (0..n)
        .map(|i| {
            let f = i as f64;
            Point::new(0.5 + f, -0.25 * f, 1.0 + f / 8.0)
        })
        .collect()
}

fn rich_binary(n: usize) -> Vec<u8> {
    let mut out = rich_header(n, "binary").into_bytes();
    for i in 0..n {
        out.extend(rich_fields(i).concat());
    }
    out
}

fn rich_compressed(n: usize) -> Vec<u8> {
    let per_point: Vec<Vec<Vec<u8>>> = (0..n).map(rich_fields).collect();
    let mut soa = Vec::new();
    for f in 0..9 {
        for point in &per_point {
            soa.extend_from_slice(&point[f]);
        }
    }
    let packed = lzf::compress(&soa);
    let mut out = rich_header(n, "binary_compressed").into_bytes();
    out.extend((packed.len() as u32).to_le_bytes());
    out.extend((soa.len() as u32).to_le_bytes());
    out.extend(packed);
    out
}

#[test]
fn binary_and_compressed_skip_extra_fields() {
    for bytes in [rich_binary(50), rich_compressed(50)] {
        let raw = decode(&bytes, &limits()).unwrap();
        assert_eq!(raw.points, rich_expected(50));
        assert!(raw.normals.unwrap().iter().all(|n| *n == Vector::y()));
    }
}

#[test]
fn ascii_with_extra_fields_and_comments() {
    let text = rich_header(2, "ascii")
        + "# a comment line is not data\n4286611584 1 2 3 0.5 -0 1 700 0 1 0\n\
           0 0 0 0 1.5 -0.25 1.125 65535 nan nan nan\n";
    let text = text.replacen("# a comment line is not data\n", "", 1);
    let raw = decode(text.as_bytes(), &limits()).unwrap();
    assert_eq!(raw.points, rich_expected(2));
    let normals = raw.normals.unwrap();
    assert_eq!(normals[0], Vector::y());
    assert!(normals[1].x.is_nan());
}

#[test]
fn organized_cloud_keeps_nan_points() {
    let header = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\n\
                  HEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\n";
    let ascii = format!("{header}DATA ascii\n0 0 1\nnan nan nan\n1 0 1\nnan nan nan\n");
    let mut binary = format!("{header}DATA binary\n").into_bytes();
    for v in [
        0.0f32,
        0.0,
        1.0,
        f32::NAN,
        f32::NAN,
        f32::NAN,
        1.0,
        0.0,
        1.0,
    ] {
        binary.extend(v.to_le_bytes());
    }
    binary.extend([f32::NAN; 3].iter().flat_map(|v| v.to_le_bytes()));
    for bytes in [ascii.into_bytes(), binary] {
        let raw = decode(&bytes, &limits()).unwrap();
        assert_eq!(raw.points.len(), 4);
        assert_eq!(raw.points[0], Point::new(0.0, 0.0, 1.0));
        assert!(raw.points[1].iter().all(|v| v.is_nan()));
        assert_eq!(raw.points[2], Point::new(1.0, 0.0, 1.0));
        assert!(raw.points[3].iter().all(|v| v.is_nan()));
    }
}

#[test]
fn truncation_and_absurd_counts_are_refused() {
    let full = encode_binary(&sample_points().0, None);
    let err = parse_err(&full[..full.len() - 5]);
    assert!(
        err.contains("3 points × 12 bytes = 36 bytes declared, 31 bytes follow"),
        "{err}"
    );
    let huge = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100000\nHEIGHT 100000\nDATA binary\n";
    assert!(matches!(
        decode(huge.as_bytes(), &limits()),
        Err(Error::TooManyPoints {
            count: 10_000_000_000,
            ..
        })
    ));
    let unlimited = DecodeLimits {
        max_points: usize::MAX,
        max_pixels: 1,
    };
    assert!(
        parse_err_with(huge.as_bytes(), &unlimited)
            .contains("120000000000 bytes declared, 0 bytes follow")
    );
    let ascii = huge.replace("binary", "ascii") + "1 2 3\n";
    assert!(
        parse_err_with(ascii.as_bytes(), &unlimited)
            .contains("10000000000 points declared, the body ends after 1")
    );
    let compressed = huge.replace("DATA binary", "DATA binary_compressed");
    let mut bytes = compressed.into_bytes();
    bytes.extend(100u32.to_le_bytes());
    bytes.extend(u32::MAX.to_le_bytes());
    assert!(
        parse_err_with(&bytes, &unlimited)
            .contains("declares 4294967295 uncompressed bytes, the header implies 120000000000")
    );
    let mut lying = rich_compressed(4);
    let at = lying.len() - rich_compressed_body_len(4);
    lying[at..at + 4].copy_from_slice(&10_000u32.to_le_bytes());
    assert!(parse_err(&lying).contains("10000 compressed bytes declared"));
    let overflow =
        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 18446744073709551615\nHEIGHT 2\nDATA ascii\n";
    assert!(parse_err(overflow.as_bytes()).contains("does not equal POINTS"));
}

fn rich_compressed_body_len(n: usize) -> usize {
    rich_compressed(n).len() - rich_header(n, "binary_compressed").len()
}

fn parse_err_with(bytes: &[u8], limits: &DecodeLimits) -> String {
    match decode(bytes, limits) {
        Err(e @ Error::Parse { .. }) => e.to_string(),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn malformed_headers_and_lines_are_explained() {
    let ok = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n";
    assert!(decode(format!("{ok}1 2 3\n").as_bytes(), &limits()).is_ok());
    let cases = [
        (
            ok.replace("POINTS 1", "POINTS 2"),
            "does not equal POINTS 2",
        ),
        (ok.replace("SIZE 4 4 4", "SIZE 4 4"), "3 FIELDS but 2 SIZE"),
        (
            ok.replace("TYPE F F F", "TYPE F F U"),
            "field `z` must be TYPE F",
        ),
        (
            ok.replace("SIZE 4 4 4", "SIZE 4 4 2"),
            "has TYPE F with SIZE 2",
        ),
        (ok.replace("COUNT 1 1 1", "COUNT 1 1 0"), "COUNT `0`"),
        (ok.replace("FIELDS x y z", "FIELDS x y w"), "no `z` field"),
        (ok.replace("FIELDS x y z", "FIELDS x y x"), "declared twice"),
        (ok.replace("WIDTH 1", "WIDTH -1"), "non-negative integer"),
        (ok.replace("WIDTH 1\n", ""), "no WIDTH line"),
        (
            ok.replace("DATA ascii", "DATA binary_lz4"),
            "expected ascii, binary",
        ),
        (
            ok.replace("HEIGHT 1", "HEIGHT 1\nCOLOR 3"),
            "unknown header keyword",
        ),
        (ok.replace("DATA ascii\n", ""), "truncated header"),
        (
            format!("{ok}1 2\n"),
            "body line 1: 2 values given, the fields declare 3",
        ),
        (format!("{ok}1 2 3 4\n"), "4 values given"),
        (format!("{ok}1 two 3\n"), "`two` is not a valid"),
        (
            ok.replace("FIELDS x y z", "FIELDS x y z normal_x")
                .replace("SIZE 4 4 4", "SIZE 4 4 4 4")
                .replace("TYPE F F F", "TYPE F F F F")
                .replace("COUNT 1 1 1", "COUNT 1 1 1 1"),
            "not all of normal_x",
        ),
    ];
    for (text, needle) in cases {
        let err = parse_err(text.as_bytes());
        assert!(err.contains(needle), "{text:?}: {err}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = decode(&bytes, &limits());
        let mut with_header = rich_header(3, "binary_compressed").into_bytes();
        with_header.extend_from_slice(&bytes);
        let _ = decode(&with_header, &limits());
    }

    #[test]
    fn truncated_or_mutated_files_never_panic(
        which in 0usize..4,
        cut in any::<prop::sample::Index>(),
        flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..4),
    ) {
        let (points, normals) = sample_points();
        let mut bytes = match which {
            0 => encode_binary(&points, Some(&normals)),
            1 => encode_ascii(&points, None),
            2 => rich_compressed(20),
            _ => rich_binary(5),
        };
        for (at, value) in flips {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        let len = cut.index(bytes.len() + 1);
        let tiny = DecodeLimits { max_points: 4, max_pixels: 4 };
        let _ = decode(&bytes[..len], &limits());
        let _ = decode(&bytes[..len], &tiny);
    }
}

proptest! {
    /// Any declared size, with no point limit, is checked against the bytes present: a huge one
    /// fails fast instead of allocating (an allocation of that size would abort the test).
    #[test]
    fn declared_counts_are_bounded_by_the_data(
        width in prop_oneof![0u32..3, any::<u32>()],
        height in 1u32..4,
        data in 0usize..3,
    ) {
        let data = ["ascii", "binary", "binary_compressed"][data];
        let mut bytes = format!(
            "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH {width}\nHEIGHT {height}\nDATA {data}\n"
        ).into_bytes();
        match data {
            "ascii" => bytes.extend_from_slice(b"1 2 3\n4 5 6\n"),
            "binary" => bytes.extend_from_slice(&[0; 24]),
            _ => {
                let points = u64::from(width) * u64::from(height);
                let packed = lzf::compress(&[0; 12]);
                bytes.extend((packed.len() as u32).to_le_bytes());
                bytes.extend(((points * 12) as u32).to_le_bytes());
                bytes.extend(packed);
            }
        }
        let unlimited = DecodeLimits { max_points: usize::MAX, max_pixels: 1 };
        let points = u64::from(width) * u64::from(height);
        let result = decode(&bytes, &unlimited);
        let fits = match data {
            "binary_compressed" => points == 1,
            _ => points <= 2,
        };
        prop_assert_eq!(result.is_ok(), fits, "{:?}", result);
    }
}

/// A `binary_compressed` cloud of `n` points with fields x y z and a `w` of `width` floats, its
/// LZF stream made of back references (as a decompression bomb would be).
fn wide_compressed(points: &[Point], width: usize) -> Vec<u8> {
    let n = points.len();
    let mut soa = Vec::new();
    for axis in 0..3 {
        for p in points {
            soa.extend((p[axis] as f32).to_le_bytes());
        }
    }
    soa.resize(soa.len() + n * 4 * width, 0);
    let packed = lzf::compress(&soa);
    let mut out = format!(
        "VERSION 0.7\nFIELDS x y z w\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 {width}\n\
         WIDTH {n}\nHEIGHT 1\nPOINTS {n}\nDATA binary_compressed\n"
    )
    .into_bytes();
    out.extend((packed.len() as u32).to_le_bytes());
    out.extend((soa.len() as u32).to_le_bytes());
    out.extend(packed);
    out
}

#[test]
fn a_wide_record_bomb_is_refused_before_decompressing() {
    // 1 000 points declaring a 1 MiB record each: ~12 MB of LZF back references that would
    // expand to 1 GB. Built directly (the test compressor would take minutes on 1 GB).
    let (n, width) = (1000usize, 262_144usize);
    let expanded = n * (12 + 4 * width);
    let mut stream = vec![0u8, 0u8];
    let mut remaining = expanded - 1;
    while remaining > 0 {
        let run = remaining.min(264);
        if run < 3 {
            stream.push((run - 1) as u8);
            stream.extend(std::iter::repeat_n(0, run));
        } else if run - 2 >= 7 {
            stream.extend([7 << 5, (run - 2 - 7) as u8, 0]);
        } else {
            stream.extend([((run - 2) << 5) as u8, 0]);
        }
        remaining -= run;
    }
    let mut bytes = format!(
        "VERSION 0.7\nFIELDS x y z w\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 {width}\n\
         WIDTH {n}\nHEIGHT 1\nPOINTS {n}\nDATA binary_compressed\n"
    )
    .into_bytes();
    bytes.extend((stream.len() as u32).to_le_bytes());
    bytes.extend((expanded as u32).to_le_bytes());
    bytes.extend(stream);
    let err = parse_err(&bytes);
    assert!(
        err.contains("record of 1048588 bytes is wider than the 2048"),
        "{err}"
    );
}

#[test]
fn decompressed_bytes_are_bounded_by_the_point_limit() {
    let points: Vec<Point> = (0..100)
        .map(|i| Point::new(i as f64 * 0.01, -0.5, 1.0 + i as f64 * 1e-3))
        .collect();
    // 100 points × (12 + 400) bytes = 41 200 bytes: over 100 × 256, within 1 000 × 256.
    let bytes = wide_compressed(&points, 100);
    let tight = DecodeLimits {
        max_points: 100,
        ..limits()
    };
    let err = parse_err_with(&bytes, &tight);
    assert!(
        err.contains("100 points × 412 bytes = 41200 decompressed bytes exceed the 25600"),
        "{err}"
    );
    let roomy = DecodeLimits {
        max_points: 1000,
        ..limits()
    };
    let raw = decode(&bytes, &roomy).unwrap();
    let f32ed: Vec<Point> = points.iter().map(|p| p.map(|v| v as f32 as f64)).collect();
    assert_eq!(raw.points, f32ed);
}

#[test]
fn compressed_fields_spanning_many_flushes_decode_exactly() {
    // 30 000 points: each coordinate block is 120 kB, so blocks straddle the decoder's flushes.
    let points: Vec<Point> = (0..30_000)
        .map(|i| {
            let t = i as f64;
            Point::new((t * 0.37).sin(), (t * 0.11).cos(), 0.5 + (t % 97.0) * 1e-3)
        })
        .collect();
    let bytes = wide_compressed(&points, 2);
    let raw = decode(&bytes, &limits()).unwrap();
    let f32ed: Vec<Point> = points.iter().map(|p| p.map(|v| v as f32 as f64)).collect();
    assert_eq!(raw.points, f32ed);
}
