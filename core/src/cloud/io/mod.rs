//! Readers for the wire formats of a cloud. Every reader takes untrusted bytes and returns an
//! error (never a panic, never an allocation sized by an unchecked header) on malformed input.

pub mod camera_info;
pub mod depth;
pub mod distortion;
pub mod f32_blob;
pub mod lzf;
pub mod pcd;
pub mod ply;
pub mod pointcloud2;
mod scalar;
mod text;

use crate::cloud::RawCloud;
use crate::error::Result;
use crate::math::{Point, Vector};

pub use camera_info::CameraInfo;
pub use depth::{DepthEncoding, DepthImage, Intrinsics};
pub use distortion::Distortion;
pub use pointcloud2::{PointCloud2, PointField};

/// Size limits applied while decoding, before any large allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DecodeLimits {
    /// Most points a cloud may have (declared or decoded).
    pub max_points: usize,
    /// Most pixels a depth image may have.
    pub max_pixels: usize,
}

impl Default for DecodeLimits {
    fn default() -> Self {
        Self {
            max_points: 2_000_000,
            max_pixels: 4096 * 4096,
        }
    }
}

/// A cloud as it arrives in a request, already unwrapped from JSON/base64/protobuf by the edge.
#[derive(Debug, Clone, PartialEq)]
pub enum CloudInput {
    /// Explicit points (JSON arrays), with a normal per point or none.
    Points {
        points: Vec<Point>,
        normals: Option<Vec<Vector>>,
    },
    /// Little-endian f32 x,y,z,x,y,z,... bytes.
    F32Blob(Vec<u8>),
    Ply(Vec<u8>),
    Pcd(Vec<u8>),
    /// A ROS `sensor_msgs/PointCloud2`.
    PointCloud2(PointCloud2),
    Depth(DepthImage),
}

impl CloudInput {
    /// Explicit points without normals.
    pub fn points(points: Vec<Point>) -> Self {
        CloudInput::Points {
            points,
            normals: None,
        }
    }

    /// Decodes into a raw cloud (which may still contain NaN/Inf; see `PointCloud::sanitize`).
    pub fn decode(&self, limits: &DecodeLimits) -> Result<RawCloud> {
        match self {
            CloudInput::Points { points, normals } => {
                check_point_count("cloud", points.len(), limits)?;
                Ok(RawCloud {
                    points: points.clone(),
                    normals: normals.clone(),
                })
            }
            CloudInput::F32Blob(bytes) => f32_blob::decode(bytes, limits),
            CloudInput::Ply(bytes) => ply::decode(bytes, limits),
            CloudInput::Pcd(bytes) => pcd::decode(bytes, limits),
            CloudInput::PointCloud2(cloud) => pointcloud2::decode(cloud, limits),
            CloudInput::Depth(image) => depth::decode(image, limits),
        }
    }
}

/// Errors with `TooManyPoints` when `count` exceeds the limit.
pub fn check_point_count(what: &'static str, count: usize, limits: &DecodeLimits) -> Result<()> {
    if count > limits.max_points {
        return Err(crate::Error::TooManyPoints {
            what,
            count,
            limit: limits.max_points,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_input_kind_decodes_the_same_points() {
        let points = vec![Point::new(0.25, -0.5, 1.0), Point::new(1.0, 2.0, 0.5)];
        let normals = vec![Vector::z(); 2];
        let inputs = [
            CloudInput::points(points.clone()),
            CloudInput::PointCloud2(pointcloud2::encode_xyzrgb(&points, 2, 1).unwrap()),
            CloudInput::F32Blob(f32_blob::encode(&points)),
            CloudInput::Ply(ply::encode_binary_le(&points, Some(&normals))),
            CloudInput::Ply(ply::encode_ascii(&points, None)),
            CloudInput::Pcd(pcd::encode_binary(&points, Some(&normals))),
            CloudInput::Pcd(pcd::encode_ascii(&points, None)),
        ];
        for input in &inputs {
            assert_eq!(
                input.decode(&DecodeLimits::default()).unwrap().points,
                points
            );
        }
        let one = DecodeLimits {
            max_points: 1,
            max_pixels: 1,
        };
        for input in &inputs {
            assert!(matches!(
                input.decode(&one),
                Err(crate::Error::TooManyPoints { count: 2, .. })
            ));
        }
    }
}
