//! ROS `sensor_msgs/PointCloud2`: records of `point_step` bytes, `row_step` bytes per row, each
//! field at its own offset with its own type, in either byte order.
//!
//! x, y, z are read at any offset and of any of the eight ROS datatypes (and normal_x, normal_y,
//! normal_z when all three are present, as PCL's `PointNormal` publishes them); every other field
//! (rgb, intensity, ring, padding) is skipped. An organized cloud (height > 1) is returned
//! row-major with its NaN holes kept as NaN points, so the sanitize step drops and counts them;
//! `is_dense` is informational only, as in ROS, and is not trusted.

use crate::cloud::RawCloud;
use crate::cloud::io::scalar::{Endian, Scalar};
use crate::cloud::io::{DecodeLimits, check_point_count};
use crate::error::{Error, Result};
use crate::math::{Point, Vector};

const FORMAT: &str = "pointcloud2";

/// One `sensor_msgs/PointField`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PointField {
    pub name: String,
    /// Byte offset of the field within a point record.
    pub offset: u32,
    /// ROS datatype code: INT8 = 1, UINT8 = 2, INT16 = 3, UINT16 = 4, INT32 = 5, UINT32 = 6,
    /// FLOAT32 = 7, FLOAT64 = 8.
    pub datatype: u8,
    /// Elements in the field (1 for a coordinate).
    pub count: u32,
}

impl PointField {
    pub fn new(name: &str, offset: u32, datatype: u8, count: u32) -> Self {
        Self {
            name: name.to_owned(),
            offset,
            datatype,
            count,
        }
    }
}

/// The fields of a `sensor_msgs/PointCloud2` message that carry the cloud (the header's frame and
/// stamp travel beside it in the request).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PointCloud2 {
    pub fields: Vec<PointField>,
    /// Points per row; for an unorganized cloud, the point count (with `height` 1).
    pub width: u32,
    /// Rows; 1 for an unorganized cloud.
    pub height: u32,
    /// Bytes per point record.
    pub point_step: u32,
    /// Bytes per row (at least `width × point_step`).
    pub row_step: u32,
    pub is_bigendian: bool,
    pub is_dense: bool,
    /// `row_step × height` bytes.
    pub data: Vec<u8>,
}

/// ROS datatype codes of `sensor_msgs/PointField`.
pub const FLOAT32: u8 = 7;
pub const FLOAT64: u8 = 8;

/// A field that is read: its type and its offset in the record.
#[derive(Debug, Clone, Copy)]
struct Slot {
    scalar: Scalar,
    offset: usize,
}

/// Decodes the points (and normals when the cloud has all three normal fields).
pub fn decode(cloud: &PointCloud2, limits: &DecodeLimits) -> Result<RawCloud> {
    let PointCloud2 {
        fields,
        width,
        height,
        point_step,
        row_step,
        is_bigendian,
        data,
        ..
    } = cloud;
    let count = u64::from(*width) * u64::from(*height);
    check_point_count(
        "pointcloud2",
        usize::try_from(count).unwrap_or(usize::MAX),
        limits,
    )?;
    if count == 0 {
        // Nothing to read (and a zero row_step to step by): the sanitize step reports the empty
        // cloud.
        return Ok(RawCloud {
            points: Vec::new(),
            normals: None,
        });
    }
    let point_step = *point_step as usize;
    let xyz = [
        slot(fields, "x", point_step)?,
        slot(fields, "y", point_step)?,
        slot(fields, "z", point_step)?,
    ];
    let [xyz_x, xyz_y, xyz_z] = xyz;
    let (Some(x), Some(y), Some(z)) = (xyz_x, xyz_y, xyz_z) else {
        let names: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
        return Err(Error::parse(
            FORMAT,
            format!("needs fields x, y and z; has [{}]", names.join(", ")),
        ));
    };
    let normal = [
        slot(fields, "normal_x", point_step)?,
        slot(fields, "normal_y", point_step)?,
        slot(fields, "normal_z", point_step)?,
    ];
    let normal = match normal {
        [Some(a), Some(b), Some(c)] => Some([a, b, c]),
        _ => None,
    };
    let min_row = u64::from(*width) * point_step as u64;
    if u64::from(*row_step) < min_row {
        return Err(Error::parse(
            FORMAT,
            format!("row_step {row_step} is less than width {width} × point_step {point_step}"),
        ));
    }
    let expected = u64::from(*row_step) * u64::from(*height);
    if data.len() as u64 != expected {
        return Err(Error::parse(
            FORMAT,
            format!(
                "{} data bytes; row_step {row_step} × height {height} = {expected}",
                data.len()
            ),
        ));
    }
    let endian = if *is_bigendian {
        Endian::Big
    } else {
        Endian::Little
    };
    // Every record lies inside `data` (checked above) and every slot inside its record (checked
    // by `slot`), so the reads cannot fail.
    let read = |record: &[u8], s: Slot| {
        s.scalar
            .read(&record[s.offset..], endian)
            .unwrap_or(f64::NAN)
    };
    let records = || {
        data.chunks_exact(*row_step as usize)
            .flat_map(|row| row[..min_row as usize].chunks_exact(point_step))
            .take(count as usize)
    };
    let points = records()
        .map(|r| Point::new(read(r, x), read(r, y), read(r, z)))
        .collect();
    let normals = normal.map(|[a, b, c]| {
        records()
            .map(|r| Vector::new(read(r, a), read(r, b), read(r, c)))
            .collect()
    });
    Ok(RawCloud { points, normals })
}

/// The field called `name`, checked to fit in the record; `None` when the cloud has none.
fn slot(fields: &[PointField], name: &str, point_step: usize) -> Result<Option<Slot>> {
    let mut found = fields.iter().filter(|f| f.name == name);
    let Some(field) = found.next() else {
        return Ok(None);
    };
    if found.next().is_some() {
        return Err(Error::parse(FORMAT, format!("field {name} appears twice")));
    }
    let scalar = Scalar::from_ros_datatype(field.datatype).ok_or_else(|| {
        Error::parse(
            FORMAT,
            format!(
                "field {name} has datatype {}; ROS defines 1 (INT8) to 8 (FLOAT64)",
                field.datatype
            ),
        )
    })?;
    if field.count == 0 {
        return Err(Error::parse(FORMAT, format!("field {name} has count 0")));
    }
    let offset = field.offset as usize;
    if offset + scalar.size() > point_step {
        return Err(Error::parse(
            FORMAT,
            format!(
                "field {name} at offset {offset} with {} bytes does not fit in point_step {point_step}",
                scalar.size()
            ),
        ));
    }
    Ok(Some(Slot { scalar, offset }))
}

/// Records of PCL's `PointXYZRGB` as ROS publishes them: x, y, z as FLOAT32 at 0, 4 and 8, rgb
/// packed in a FLOAT32 at 16, 32 bytes per point (the padding of PCL's 16-byte alignment).
/// `points` are row-major, `width × height` of them; non-finite points stay NaN holes.
pub fn encode_xyzrgb(points: &[Point], width: u32, height: u32) -> Result<PointCloud2> {
    const POINT_STEP: u32 = 32;
    if points.len() as u64 != u64::from(width) * u64::from(height) {
        return Err(Error::invalid(
            "pointcloud2",
            format!("{} points for a {width}×{height} cloud", points.len()),
        ));
    }
    // A mid-grey 0x808080 in the low three bytes, the layout of PCL's packed rgb.
    let grey = f32::from_bits(0x0080_8080).to_le_bytes();
    let mut data = Vec::with_capacity(points.len() * POINT_STEP as usize);
    for p in points {
        let start = data.len();
        for v in [p.x, p.y, p.z] {
            data.extend_from_slice(&(v as f32).to_le_bytes());
        }
        data.extend_from_slice(&[0; 4]);
        data.extend_from_slice(&grey);
        data.resize(start + POINT_STEP as usize, 0);
    }
    let is_dense = points.iter().all(|p| p.iter().all(|v| v.is_finite()));
    Ok(PointCloud2 {
        fields: vec![
            PointField::new("x", 0, FLOAT32, 1),
            PointField::new("y", 4, FLOAT32, 1),
            PointField::new("z", 8, FLOAT32, 1),
            PointField::new("rgb", 16, FLOAT32, 1),
        ],
        width,
        height,
        point_step: POINT_STEP,
        row_step: POINT_STEP * width,
        is_bigendian: false,
        is_dense,
        data,
    })
}

#[cfg(test)]
#[path = "pointcloud2_tests.rs"]
mod tests;
