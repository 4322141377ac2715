use proptest::prelude::*;

use super::*;

fn limits() -> DecodeLimits {
    DecodeLimits::default()
}

fn parse_reason(e: Error) -> String {
    match e {
        Error::Parse { reason, .. } => reason,
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn organized_xyzrgb_keeps_its_nan_holes_in_row_major_order() {
    let mut points: Vec<Point> = (0..12)
        .map(|i| Point::new(i as f64 * 0.25, -(i as f64), 1.0 + i as f64 * 0.5))
        .collect();
    points[5] = Point::new(f64::NAN, f64::NAN, f64::NAN);
    let cloud = encode_xyzrgb(&points, 4, 3).unwrap();
    assert!(!cloud.is_dense);
    assert_eq!(cloud.data.len(), 12 * 32);
    let raw = decode(&cloud, &limits()).unwrap();
    assert_eq!(raw.normals, None);
    for (got, want) in raw.points.iter().zip(&points) {
        if want.x.is_nan() {
            assert!(got.iter().all(|v| v.is_nan()));
        } else {
            assert_eq!(got, want);
        }
    }
}

/// A big-endian record with FLOAT64 coordinates at odd offsets, an INT16 field between them,
/// row padding and normals.
fn big_endian_cloud(points: &[Point], normals: &[Vector]) -> PointCloud2 {
    let point_step = 56u32;
    let width = points.len() as u32;
    let row_step = point_step * width + 7;
    let mut data = vec![0u8; row_step as usize];
    for (i, (p, n)) in points.iter().zip(normals).enumerate() {
        let r = &mut data[i * point_step as usize..][..point_step as usize];
        r[1..9].copy_from_slice(&p.x.to_be_bytes());
        r[9..11].copy_from_slice(&(-7i16).to_be_bytes());
        r[11..19].copy_from_slice(&p.y.to_be_bytes());
        r[19..27].copy_from_slice(&p.z.to_be_bytes());
        for (k, v) in n.iter().enumerate() {
            r[28 + 4 * k..][..4].copy_from_slice(&(*v as f32).to_be_bytes());
        }
    }
    PointCloud2 {
        fields: vec![
            PointField::new("intensity", 9, 3, 1),
            PointField::new("z", 19, FLOAT64, 1),
            PointField::new("x", 1, FLOAT64, 1),
            PointField::new("y", 11, FLOAT64, 1),
            PointField::new("normal_x", 28, FLOAT32, 1),
            PointField::new("normal_y", 32, FLOAT32, 1),
            PointField::new("normal_z", 36, FLOAT32, 1),
        ],
        width,
        height: 1,
        point_step,
        row_step,
        is_bigendian: true,
        is_dense: true,
        data,
    }
}

#[test]
fn fields_at_any_offset_type_and_byte_order_with_normals() {
    let points = vec![Point::new(0.1, -0.2, 0.7), Point::new(1e-3, 2.5, 0.9)];
    let normals = vec![Vector::new(0.0, 0.0, -1.0), Vector::new(0.6, 0.0, 0.8)];
    let raw = decode(&big_endian_cloud(&points, &normals), &limits()).unwrap();
    assert_eq!(raw.points, points);
    let got = raw.normals.unwrap();
    for (g, w) in got.iter().zip(&normals) {
        assert!((g - w).norm() < 1e-7, "{g} vs {w}");
    }
}

#[test]
fn malformed_layouts_are_parse_errors() {
    let points = vec![Point::new(0.1, -0.2, 0.7); 3];
    let good = encode_xyzrgb(&points, 3, 1).unwrap();
    let no_z = PointCloud2 {
        fields: good.fields[..2].to_vec(),
        ..good.clone()
    };
    assert!(
        parse_reason(decode(&no_z, &limits()).unwrap_err()).contains("needs fields x, y and z")
    );
    let mut twice = good.clone();
    twice.fields.push(PointField::new("x", 12, FLOAT32, 1));
    assert!(parse_reason(decode(&twice, &limits()).unwrap_err()).contains("appears twice"));
    let mut bad_type = good.clone();
    bad_type.fields[0].datatype = 9;
    assert!(parse_reason(decode(&bad_type, &limits()).unwrap_err()).contains("datatype 9"));
    let mut outside = good.clone();
    outside.fields[2].offset = 30;
    assert!(parse_reason(decode(&outside, &limits()).unwrap_err()).contains("does not fit"));
    let mut short_row = good.clone();
    short_row.row_step = 95;
    assert!(parse_reason(decode(&short_row, &limits()).unwrap_err()).contains("row_step 95"));
    let mut truncated = good.clone();
    truncated.data.pop();
    assert!(parse_reason(decode(&truncated, &limits()).unwrap_err()).contains("95 data bytes"));
    let mut zero_count = good;
    zero_count.fields[1].count = 0;
    assert!(parse_reason(decode(&zero_count, &limits()).unwrap_err()).contains("count 0"));
}

#[test]
fn the_declared_size_is_limited_before_any_allocation() {
    let cloud = PointCloud2 {
        fields: vec![PointField::new("x", 0, FLOAT32, 1)],
        width: u32::MAX,
        height: u32::MAX,
        point_step: 12,
        row_step: 12,
        is_bigendian: false,
        is_dense: true,
        data: Vec::new(),
    };
    assert!(matches!(
        decode(&cloud, &limits()),
        Err(Error::TooManyPoints { .. })
    ));
    let empty = PointCloud2 {
        width: 0,
        height: 5,
        row_step: 0,
        ..cloud
    };
    assert!(decode(&empty, &limits()).unwrap().points.is_empty());
}

proptest! {
    /// Every padded layout of FLOAT32 or FLOAT64 coordinates decodes to the values written.
    #[test]
    fn any_padded_layout_round_trips(
        xyz in prop::collection::vec(prop::array::uniform3(-10.0f64..10.0), 1..20),
        lead in 0u32..9,
        wide in any::<bool>(),
        row_pad in 0u32..5,
        big in any::<bool>(),
    ) {
        let size = if wide { 8 } else { 4 };
        let point_step = lead + 3 * size + 3;
        let width = xyz.len() as u32;
        let row_step = point_step * width + row_pad;
        let mut data = vec![0xAAu8; row_step as usize];
        for (i, p) in xyz.iter().enumerate() {
            for (k, v) in p.iter().enumerate() {
                let at = i * point_step as usize + (lead + k as u32 * size) as usize;
                let bytes = match (wide, big) {
                    (true, true) => v.to_be_bytes().to_vec(),
                    (true, false) => v.to_le_bytes().to_vec(),
                    (false, true) => (*v as f32).to_be_bytes().to_vec(),
                    (false, false) => (*v as f32).to_le_bytes().to_vec(),
                };
                data[at..at + size as usize].copy_from_slice(&bytes);
            }
        }
        let datatype = if wide { FLOAT64 } else { FLOAT32 };
        let cloud = PointCloud2 {
            fields: ["x", "y", "z"]
                .iter()
                .enumerate()
                .map(|(k, n)| PointField::new(n, lead + k as u32 * size, datatype, 1))
                .collect(),
            width,
            height: 1,
            point_step,
            row_step,
            is_bigendian: big,
            is_dense: true,
            data,
        };
        let raw = decode(&cloud, &limits()).unwrap();
        for (got, want) in raw.points.iter().zip(&xyz) {
            for k in 0..3 {
                let want = if wide { want[k] } else { want[k] as f32 as f64 };
                prop_assert_eq!(got[k], want);
            }
        }
    }
}
