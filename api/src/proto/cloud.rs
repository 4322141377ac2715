//! The `Cloud` message: wire → domain (named after the request field it came in, `cloud` or
//! `model_cloud`) and domain → wire (for clients and `/evaluate`'s REST request).

use grasp_core::cloud::io::{
    self as io, CameraInfo, CloudInput, DepthEncoding, DepthImage, Distortion, Intrinsics,
};
use grasp_core::math::{Point, Real, Vector};
use grasp_core::{Error, Result};

use crate::fields;
use crate::pb;

impl TryFrom<pb::Cloud> for CloudInput {
    type Error = Error;

    fn try_from(value: pb::Cloud) -> Result<Self> {
        cloud_input("cloud", value)
    }
}

/// The cloud of the request field `field`, named so in its errors.
pub fn cloud_input(field: &str, value: pb::Cloud) -> Result<CloudInput> {
    let pb::Cloud { data } = value;
    use pb::cloud::Data;
    match data {
        None => Err(Error::invalid(
            field,
            "set exactly one of points, points_f32, ply, pcd, depth, pointcloud2",
        )),
        Some(Data::Points(pb::Points { xyz_m, normals })) => {
            let points = triples(&format!("{field}.points.xyz_m"), &xyz_m)?
                .into_iter()
                .map(Point::from)
                .collect();
            let normals = (!normals.is_empty())
                .then(|| triples(&format!("{field}.points.normals"), &normals))
                .transpose()?
                .map(|n| n.into_iter().map(Vector::from).collect());
            fields::points_with_normals(&format!("{field}.points"), points, normals)
        }
        Some(Data::PointsF32(bytes)) => Ok(CloudInput::F32Blob(bytes)),
        Some(Data::Ply(bytes)) => Ok(CloudInput::Ply(bytes)),
        Some(Data::Pcd(bytes)) => Ok(CloudInput::Pcd(bytes)),
        Some(Data::Pointcloud2(cloud)) => pointcloud2(field, cloud).map(CloudInput::PointCloud2),
        Some(Data::Depth(depth)) => depth_image(field, depth).map(CloudInput::Depth),
    }
}

/// x, y, z triples of a packed f32 array. Non-finite values pass: the pipeline drops and counts
/// them.
fn triples(field: &str, xyz: &[f32]) -> Result<Vec<[Real; 3]>> {
    if !xyz.len().is_multiple_of(3) {
        return Err(Error::invalid(
            field,
            format!("needs x, y, z triples, got {} numbers", xyz.len()),
        ));
    }
    Ok(xyz
        .chunks_exact(3)
        .map(|c| [Real::from(c[0]), Real::from(c[1]), Real::from(c[2])])
        .collect())
}

fn pointcloud2(field: &str, cloud: pb::PointCloud2) -> Result<io::PointCloud2> {
    let pb::PointCloud2 {
        fields,
        width,
        height,
        point_step,
        row_step,
        is_bigendian,
        is_dense,
        data,
    } = cloud;
    let fields = fields
        .into_iter()
        .enumerate()
        .map(
            |(
                i,
                pb::PointField {
                    name,
                    offset,
                    datatype,
                    count,
                },
            )| {
                let datatype = u8::try_from(datatype).map_err(|_| {
                    Error::invalid(
                        format!("{field}.pointcloud2.fields[{i}].datatype"),
                        format!("{datatype}; ROS defines 1 (INT8) to 8 (FLOAT64)"),
                    )
                })?;
                Ok(io::PointField::new(&name, offset, datatype, count.max(1)))
            },
        )
        .collect::<Result<_>>()?;
    Ok(io::PointCloud2 {
        fields,
        width,
        height,
        point_step,
        row_step,
        is_bigendian,
        is_dense,
        data,
    })
}

fn depth_image(field: &str, depth: pb::DepthImage) -> Result<DepthImage> {
    let pb::DepthImage {
        data,
        width,
        height,
        fx,
        fy,
        cx,
        cy,
        depth_scale,
        is_bigendian,
        step,
        camera_info,
    } = depth;
    let field = format!("{field}.depth");
    use pb::depth_image::Data as Depth;
    let (encoding, data) = match data {
        Some(Depth::Png16(bytes)) => (DepthEncoding::Png16, bytes),
        Some(Depth::Mono16(bytes)) => (DepthEncoding::Mono16, bytes),
        Some(Depth::F32(bytes)) => (DepthEncoding::F32, bytes),
        None => {
            return Err(Error::invalid(
                &field,
                "set exactly one of png16, mono16, f32",
            ));
        }
    };
    // proto3 has no null: a pinhole of zeros is unset (a real one has fx, fy > 0).
    let pinhole = ([fx, fy, cx, cy] != [0.0; 4]).then_some(Intrinsics { fx, fy, cx, cy });
    let camera_info = camera_info
        .map(
            |pb::CameraInfo {
                 width,
                 height,
                 distortion_model,
                 d,
                 k,
             }| {
                let k = <[Real; 9]>::try_from(k).map_err(|k| {
                    Error::invalid(
                        format!("{field}.camera_info.k"),
                        format!("needs 9 numbers, got {}", k.len()),
                    )
                })?;
                Ok(CameraInfo {
                    width,
                    height,
                    distortion_model,
                    d,
                    k,
                })
            },
        )
        .transpose()?;
    let (intrinsics, distortion) =
        fields::depth_lens(&field, pinhole, camera_info.as_ref(), width, height)?;
    if encoding == DepthEncoding::Png16 && (is_bigendian || step != 0) {
        return Err(Error::invalid(
            &field,
            "is_bigendian and step describe raw samples (mono16, f32), not a PNG",
        ));
    }
    Ok(DepthImage {
        distortion,
        big_endian: is_bigendian,
        row_step: step,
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

/// The wire form of a cloud input (explicit points as f32, the contract's precision).
pub fn pb_cloud(cloud: &CloudInput) -> pb::Cloud {
    use pb::cloud::Data;
    let packed =
        |v: &[Vector]| -> Vec<f32> { v.iter().flat_map(|p| p.iter().map(|&c| c as f32)).collect() };
    let data = match cloud {
        CloudInput::Points { points, normals } => Data::Points(pb::Points {
            xyz_m: points
                .iter()
                .flat_map(|p| p.coords.iter().map(|&v| v as f32))
                .collect(),
            normals: normals.as_deref().map(packed).unwrap_or_default(),
        }),
        CloudInput::F32Blob(bytes) => Data::PointsF32(bytes.clone()),
        CloudInput::Ply(bytes) => Data::Ply(bytes.clone()),
        CloudInput::Pcd(bytes) => Data::Pcd(bytes.clone()),
        CloudInput::PointCloud2(cloud) => Data::Pointcloud2(pb_pointcloud2(cloud)),
        CloudInput::Depth(image) => Data::Depth(pb_depth(image)),
    };
    pb::Cloud { data: Some(data) }
}

fn pb_pointcloud2(cloud: &io::PointCloud2) -> pb::PointCloud2 {
    let io::PointCloud2 {
        fields,
        width,
        height,
        point_step,
        row_step,
        is_bigendian,
        is_dense,
        data,
    } = cloud;
    pb::PointCloud2 {
        fields: fields
            .iter()
            .map(|f| pb::PointField {
                name: f.name.clone(),
                offset: f.offset,
                datatype: u32::from(f.datatype),
                count: f.count,
            })
            .collect(),
        width: *width,
        height: *height,
        point_step: *point_step,
        row_step: *row_step,
        is_bigendian: *is_bigendian,
        is_dense: *is_dense,
        data: data.clone(),
    }
}

fn pb_depth(image: &DepthImage) -> pb::DepthImage {
    let DepthImage {
        encoding,
        data,
        width,
        height,
        intrinsics,
        distortion,
        depth_scale,
        big_endian,
        row_step,
    } = image;
    use pb::depth_image::Data as Depth;
    let data = Some(match encoding {
        DepthEncoding::Png16 => Depth::Png16(data.clone()),
        DepthEncoding::Mono16 => Depth::Mono16(data.clone()),
        DepthEncoding::F32 => Depth::F32(data.clone()),
    });
    let Intrinsics { fx, fy, cx, cy } = *intrinsics;
    // A lens travels as the CameraInfo it came in as; a plain pinhole as fx, fy, cx, cy.
    let (distortion_model, d) = match distortion {
        Distortion::None => ("", Vec::new()),
        Distortion::PlumbBob(c) => ("plumb_bob", c.to_vec()),
        Distortion::RationalPolynomial(c) => ("rational_polynomial", c.to_vec()),
    };
    let (pinhole, camera_info) = if d.is_empty() {
        ([fx, fy, cx, cy], None)
    } else {
        (
            [0.0; 4],
            Some(pb::CameraInfo {
                width: *width,
                height: *height,
                distortion_model: distortion_model.into(),
                d,
                k: vec![fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
            }),
        )
    };
    let [fx, fy, cx, cy] = pinhole;
    pb::DepthImage {
        data,
        width: *width,
        height: *height,
        fx,
        fy,
        cx,
        cy,
        depth_scale: Some(*depth_scale),
        is_bigendian: *big_endian,
        step: *row_step,
        camera_info,
    }
}
