//! The raw blob format: little-endian f32 x, y, z triples, nothing else.

use crate::cloud::RawCloud;
use crate::cloud::io::{DecodeLimits, check_point_count};
use crate::error::{Error, Result};
use crate::math::Point;

const POINT_BYTES: usize = 12;

/// Decodes little-endian f32 x, y, z triples (NaN/Inf kept; see `PointCloud::sanitize`).
pub fn decode(bytes: &[u8], limits: &DecodeLimits) -> Result<RawCloud> {
    if !bytes.len().is_multiple_of(POINT_BYTES) {
        return Err(Error::parse(
            "f32 blob",
            format!(
                "{} bytes is not a multiple of 12 (x, y, z as little-endian f32)",
                bytes.len()
            ),
        ));
    }
    let count = bytes.len() / POINT_BYTES;
    check_point_count("f32 blob", count, limits)?;
    let value = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64;
    let points = bytes
        .chunks_exact(POINT_BYTES)
        .map(|c| Point::new(value(&c[0..4]), value(&c[4..8]), value(&c[8..12])))
        .collect();
    Ok(RawCloud {
        points,
        normals: None,
    })
}

/// Encodes points as the blob `decode` reads (each coordinate rounded to f32).
pub fn encode(points: &[Point]) -> Vec<u8> {
    points
        .iter()
        .flat_map(|p| [p.x, p.y, p.z])
        .flat_map(|v| (v as f32).to_le_bytes())
        .collect()
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    #[test]
    fn round_trip_keeps_nan() {
        let points = vec![
            Point::new(0.5, -1.25, 3.0),
            Point::new(f64::NAN, 0.0, f64::INFINITY),
        ];
        let raw = decode(&encode(&points), &DecodeLimits::default()).unwrap();
        assert_eq!(raw.points[0], points[0]);
        assert!(raw.points[1].x.is_nan() && raw.points[1].z == f64::INFINITY);
        assert!(raw.normals.is_none());
    }

    #[test]
    fn length_must_be_a_multiple_of_12() {
        let err = decode(&[0; 13], &DecodeLimits::default()).unwrap_err();
        assert!(matches!(err, Error::Parse { .. }));
        assert!(err.to_string().contains("13 bytes"), "{err}");
        assert!(
            decode(&[], &DecodeLimits::default())
                .unwrap()
                .points
                .is_empty()
        );
    }

    #[test]
    fn point_limit_applies() {
        let limits = DecodeLimits {
            max_points: 2,
            max_pixels: 0,
        };
        assert!(decode(&[0; 24], &limits).is_ok());
        assert!(matches!(
            decode(&[0; 36], &limits),
            Err(Error::TooManyPoints {
                count: 3,
                limit: 2,
                ..
            })
        ));
    }

    proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..256)) {
            match decode(&bytes, &DecodeLimits::default()) {
                Ok(raw) => prop_assert_eq!(raw.points.len() * 12, bytes.len()),
                Err(_) => prop_assert!(bytes.len() % 12 != 0),
            }
        }
    }
}
