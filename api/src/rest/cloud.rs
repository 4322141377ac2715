//! The REST shapes of a cloud (`/plan`'s and `/evaluate`'s scene, `/register`'s scene and
//! model): explicit points, the f32 blob, PLY, PCD, a ROS `sensor_msgs/PointCloud2`, or a depth
//! image with its pinhole or its `sensor_msgs/CameraInfo`. Bytes travel as base64.

use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use grasp_core::cloud::io::{self as io, CloudInput, DepthEncoding, DepthImage, Intrinsics};
use grasp_core::{Error, Result};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::fields;

/// A cloud in the camera frame (a model cloud: in the model's frame): exactly one of `points`,
/// `points_b64`, `ply_b64`, `pcd_b64`, `pointcloud2`, `depth`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Cloud {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f64; 3]>>,
    /// One outward unit normal per entry of `points` (only with `points`); PLY, PCD and
    /// PointCloud2 carry theirs in their own fields.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normals: Option<Vec<[f64; 3]>>,
    /// Base64 of little-endian f32 x, y, z, x, y, z, ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points_b64: Option<String>,
    /// Base64 of a PLY file (ascii or binary).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ply_b64: Option<String>,
    /// Base64 of a PCD file (ascii or binary).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pcd_b64: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pointcloud2: Option<PointCloud2>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth: Option<Depth>,
}

/// A ROS `sensor_msgs/PointCloud2` (the message's fields, `data` as base64): x, y, z of any
/// datatype at any offset, other fields skipped, NaN holes of an organized cloud dropped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PointCloud2 {
    pub fields: Vec<PointField>,
    pub width: u32,
    pub height: u32,
    pub point_step: u32,
    pub row_step: u32,
    #[serde(default)]
    pub is_bigendian: bool,
    #[serde(default)]
    pub is_dense: bool,
    /// Base64 of `row_step × height` bytes.
    pub data_b64: String,
}

/// A `sensor_msgs/PointField`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PointField {
    pub name: String,
    pub offset: u32,
    /// INT8 = 1, UINT8 = 2, INT16 = 3, UINT16 = 4, INT32 = 5, UINT32 = 6, FLOAT32 = 7,
    /// FLOAT64 = 8.
    #[schema(minimum = 1, maximum = 8)]
    pub datatype: u8,
    #[serde(default = "one")]
    pub count: u32,
}

fn one() -> u32 {
    1
}

/// A depth image (exactly one of `png_b64`, `u16_b64`, `f32_b64`) with its pinhole (`fx`, `fy`,
/// `cx`, `cy`) or its `camera_info`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Depth {
    /// Base64 of a 16-bit grayscale PNG.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub png_b64: Option<String>,
    /// Base64 of raw 16-bit unsigned depth, row-major (ROS `16UC1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u16_b64: Option<String>,
    /// Base64 of raw f32 depth, row-major (ROS `32FC1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f32_b64: Option<String>,
    pub width: u32,
    pub height: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fx: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fy: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cx: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cy: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera_info: Option<CameraInfo>,
    /// Meters per stored unit; default 0.001 for 16-bit depth and 1 for f32 (REP 118).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_scale: Option<f64>,
    /// Byte order of raw samples (`u16_b64`, `f32_b64`); default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub is_bigendian: Option<bool>,
    /// Bytes per row of raw samples (`sensor_msgs/Image` step); default width × sample size.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<u32>,
}

/// The `sensor_msgs/CameraInfo` fields of a depth camera (ROS 2 names; ROS 1's `K` and `D` are
/// accepted too).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CameraInfo {
    /// The calibrated resolution; must be the image's when given.
    #[serde(default)]
    pub width: u32,
    #[serde(default)]
    pub height: u32,
    /// `plumb_bob` (5 coefficients), `rational_polynomial` (8), or empty for none.
    #[serde(default)]
    pub distortion_model: String,
    #[serde(default, alias = "D")]
    pub d: Vec<f64>,
    /// 3×3 row-major: fx 0 cx 0 fy cy 0 0 1.
    #[serde(alias = "K")]
    #[schema(min_items = 9, max_items = 9)]
    pub k: [f64; 9],
}

const CLOUD_FIELDS: &str = "points, points_b64, ply_b64, pcd_b64, pointcloud2, depth";

impl TryFrom<Cloud> for CloudInput {
    type Error = Error;

    fn try_from(value: Cloud) -> Result<Self> {
        cloud_input("cloud", value)
    }
}

/// The cloud of the request field `field` (`cloud`, `model_cloud`), named so in its errors.
pub fn cloud_input(field: &str, value: Cloud) -> Result<CloudInput> {
    let Cloud {
        points,
        normals,
        points_b64,
        ply_b64,
        pcd_b64,
        pointcloud2,
        depth,
    } = value;
    let given: Vec<&str> = [
        ("points", points.is_some()),
        ("points_b64", points_b64.is_some()),
        ("ply_b64", ply_b64.is_some()),
        ("pcd_b64", pcd_b64.is_some()),
        ("pointcloud2", pointcloud2.is_some()),
        ("depth", depth.is_some()),
    ]
    .into_iter()
    .filter_map(|(name, set)| set.then_some(name))
    .collect();
    if given.len() != 1 {
        let got = if given.is_empty() {
            "none".to_owned()
        } else {
            given.join(" and ")
        };
        return Err(Error::invalid(
            field,
            format!("needs exactly one of {CLOUD_FIELDS}; got {got}"),
        ));
    }
    let b64 = |name: &str, text: &str| decode_b64(&format!("{field}.{name}"), text);
    if normals.is_some() && points.is_none() {
        return Err(Error::invalid(
            format!("{field}.normals"),
            "goes with points (PLY, PCD and PointCloud2 carry their own normals)",
        ));
    }
    if let Some(points) = points {
        let normals = normals.map(|n| n.into_iter().map(Into::into).collect());
        let points = points.into_iter().map(Into::into).collect();
        return fields::points_with_normals(field, points, normals);
    }
    if let Some(text) = points_b64 {
        return Ok(CloudInput::F32Blob(b64("points_b64", &text)?));
    }
    if let Some(text) = ply_b64 {
        return Ok(CloudInput::Ply(b64("ply_b64", &text)?));
    }
    if let Some(text) = pcd_b64 {
        return Ok(CloudInput::Pcd(b64("pcd_b64", &text)?));
    }
    if let Some(cloud) = pointcloud2 {
        let PointCloud2 {
            fields,
            width,
            height,
            point_step,
            row_step,
            is_bigendian,
            is_dense,
            data_b64,
        } = cloud;
        return Ok(CloudInput::PointCloud2(io::PointCloud2 {
            fields: fields
                .into_iter()
                .map(|f| io::PointField::new(&f.name, f.offset, f.datatype, f.count))
                .collect(),
            width,
            height,
            point_step,
            row_step,
            is_bigendian,
            is_dense,
            data: b64("pointcloud2.data_b64", &data_b64)?,
        }));
    }
    let Some(depth) = depth else {
        return Err(Error::Internal(
            "cloud field count checked but none set".into(),
        ));
    };
    depth_image(field, depth).map(CloudInput::Depth)
}

fn depth_image(field: &str, depth: Depth) -> Result<DepthImage> {
    let Depth {
        png_b64,
        u16_b64,
        f32_b64,
        width,
        height,
        fx,
        fy,
        cx,
        cy,
        camera_info,
        depth_scale,
        is_bigendian,
        step,
    } = depth;
    let field = format!("{field}.depth");
    let images: Vec<(DepthEncoding, &str, String)> = [
        (DepthEncoding::Png16, "png_b64", png_b64),
        (DepthEncoding::Mono16, "u16_b64", u16_b64),
        (DepthEncoding::F32, "f32_b64", f32_b64),
    ]
    .into_iter()
    .filter_map(|(encoding, name, text)| text.map(|t| (encoding, name, t)))
    .collect();
    let [(encoding, name, text)] = <[_; 1]>::try_from(images).map_err(|given| {
        let names: Vec<&str> = given.iter().map(|(_, name, _)| *name).collect();
        Error::invalid(
            &field,
            format!(
                "needs exactly one of png_b64, u16_b64, f32_b64; got {}",
                if names.is_empty() {
                    "none".to_owned()
                } else {
                    names.join(" and ")
                }
            ),
        )
    })?;
    let pinhole = match (fx, fy, cx, cy) {
        (None, None, None, None) => None,
        (Some(fx), Some(fy), Some(cx), Some(cy)) => Some(Intrinsics { fx, fy, cx, cy }),
        _ => {
            return Err(Error::invalid(
                &field,
                "needs all of fx, fy, cx, cy, or none of them with camera_info",
            ));
        }
    };
    let camera_info = camera_info.map(
        |CameraInfo {
             width,
             height,
             distortion_model,
             d,
             k,
         }| io::CameraInfo {
            width,
            height,
            distortion_model,
            d,
            k,
        },
    );
    let (intrinsics, distortion) =
        fields::depth_lens(&field, pinhole, camera_info.as_ref(), width, height)?;
    let data = decode_b64(&format!("{field}.{name}"), &text)?;
    let raw = encoding != DepthEncoding::Png16;
    if !raw && (is_bigendian.is_some() || step.is_some()) {
        return Err(Error::invalid(
            &field,
            "is_bigendian and step describe raw samples (u16_b64, f32_b64), not a PNG",
        ));
    }
    Ok(DepthImage {
        distortion,
        big_endian: is_bigendian.unwrap_or(false),
        row_step: step.unwrap_or(0),
        ..DepthImage::pinhole(
            encoding,
            data,
            width,
            height,
            intrinsics,
            depth_scale.unwrap_or(encoding.default_depth_scale()),
        )
    })
}

fn decode_b64(field: &str, text: &str) -> Result<Vec<u8>> {
    BASE64
        .decode(text)
        .map_err(|e| Error::invalid(field, format!("is not valid base64: {e}")))
}
