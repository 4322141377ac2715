//! Depth images back-projected through a pinhole camera into a camera-frame cloud.
//!
//! Pixel (u, v) is column u, row v, with pixel centers at integer coordinates (the OpenCV and
//! Open3D convention, in which cx, cy are given). A depth z in meters maps to the camera optical
//! frame (+z forward, +x right, +y down; DESIGN.md §1) by the pinhole model
//! x = (u - cx) z / fx, y = (v - cy) z / fy.
//! With lens distortion (`sensor_msgs/CameraInfo`'s D), (x, y) are the undistorted normalized
//! coordinates of the pixel instead ([`Distortion`]). Depth is along the optical axis, as REP 118
//! defines it for ROS depth images.
//! Pixels without a valid depth (0, negative, NaN, Inf) become NaN points, so that the later
//! sanitize step drops and counts them and an organized image keeps its row-major layout.

use std::io::Cursor;

use crate::cloud::RawCloud;
use crate::cloud::io::distortion::Distortion;
use crate::cloud::io::scalar::{Endian, Scalar};
use crate::cloud::io::{DecodeLimits, check_point_count};
use crate::error::{Error, Result};
use crate::math::{Point, Real};

/// Pinhole intrinsics in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    pub fx: Real,
    pub fy: Real,
    pub cx: Real,
    pub cy: Real,
}

impl Intrinsics {
    /// The simulated sensor of DESIGN.md §8: 640×480, fx = fy = 615, cx = 320, cy = 240.
    pub const SIMULATED_SENSOR: Intrinsics = Intrinsics {
        fx: 615.0,
        fy: 615.0,
        cx: 320.0,
        cy: 240.0,
    };
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DepthEncoding {
    /// A 16-bit grayscale PNG; depth in meters = value × `depth_scale` (0.001 for millimeters).
    Png16,
    /// Raw 16-bit unsigned depth, the `16UC1` of `sensor_msgs/Image`, row-major.
    Mono16,
    /// Raw f32 depth, the `32FC1` of `sensor_msgs/Image`, row-major.
    F32,
}

impl DepthEncoding {
    /// Meters per stored unit when the request does not say: millimeters for 16-bit depth and
    /// meters for float depth, as REP 118 defines ROS depth images.
    pub fn default_depth_scale(self) -> Real {
        match self {
            DepthEncoding::Png16 | DepthEncoding::Mono16 => 0.001,
            DepthEncoding::F32 => 1.0,
        }
    }

    /// The stored sample of a raw encoding; `None` for a PNG.
    fn raw_sample(self) -> Option<Scalar> {
        match self {
            DepthEncoding::Png16 => None,
            DepthEncoding::Mono16 => Some(Scalar::U16),
            DepthEncoding::F32 => Some(Scalar::F32),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct DepthImage {
    pub encoding: DepthEncoding,
    pub data: Vec<u8>,
    pub width: u32,
    pub height: u32,
    pub intrinsics: Intrinsics,
    pub distortion: Distortion,
    /// Meters per stored unit.
    pub depth_scale: Real,
    /// Byte order of a raw encoding's samples (a PNG's are big-endian by its own definition).
    pub big_endian: bool,
    /// Bytes per row of a raw encoding (the `step` of `sensor_msgs/Image`); 0 for rows without
    /// padding.
    pub row_step: u32,
}

impl DepthImage {
    /// An image without lens distortion, packed rows and little-endian raw samples.
    pub fn pinhole(
        encoding: DepthEncoding,
        data: Vec<u8>,
        width: u32,
        height: u32,
        intrinsics: Intrinsics,
        depth_scale: Real,
    ) -> Self {
        Self {
            encoding,
            data,
            width,
            height,
            intrinsics,
            distortion: Distortion::None,
            depth_scale,
            big_endian: false,
            row_step: 0,
        }
    }
}

/// Back-projects a depth image into a row-major cloud (one point per pixel, NaN where invalid).
pub fn decode(image: &DepthImage, limits: &DecodeLimits) -> Result<RawCloud> {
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
    check_intrinsics(intrinsics)?;
    check_depth_scale(*depth_scale)?;
    let pixels = pixel_count(*width, *height);
    check_pixel_count("depth image", pixels, limits)?;
    check_point_count("depth image", pixels, limits)?;
    let stored: Vec<f64> = match encoding.raw_sample() {
        None => decode_png16(data, *width, *height, limits)?,
        Some(sample) => {
            let endian = if *big_endian {
                Endian::Big
            } else {
                Endian::Little
            };
            decode_raw(data, *width, *height, *row_step, sample, endian)?
        }
    };
    let Intrinsics { fx, fy, cx, cy } = *intrinsics;
    let w = *width as usize;
    let points = stored
        .iter()
        .enumerate()
        .map(|(i, &value)| {
            let z = value * depth_scale;
            if !(value > 0.0 && z.is_finite()) {
                return Point::new(Real::NAN, Real::NAN, Real::NAN);
            }
            let (u, v) = ((i % w) as Real, (i / w) as Real);
            if *distortion == Distortion::None {
                return Point::new((u - cx) * z / fx, (v - cy) * z / fy, z);
            }
            match distortion.undistort((u - cx) / fx, (v - cy) / fy) {
                Some((x, y)) => Point::new(x * z, y * z, z),
                None => Point::new(Real::NAN, Real::NAN, Real::NAN),
            }
        })
        .collect();
    Ok(RawCloud {
        points,
        normals: None,
    })
}

fn pixel_count(width: u32, height: u32) -> usize {
    usize::try_from(u64::from(width) * u64::from(height)).unwrap_or(usize::MAX)
}

fn check_pixel_count(what: &'static str, pixels: usize, limits: &DecodeLimits) -> Result<()> {
    if pixels > limits.max_pixels {
        return Err(Error::TooManyPoints {
            what,
            count: pixels,
            limit: limits.max_pixels,
        });
    }
    Ok(())
}

fn check_intrinsics(k: &Intrinsics) -> Result<()> {
    let Intrinsics { fx, fy, cx, cy } = *k;
    if !([fx, fy, cx, cy].iter().all(|v| v.is_finite()) && fx > 0.0 && fy > 0.0) {
        return Err(Error::invalid(
            "intrinsics",
            format!(
                "fx = {fx}, fy = {fy}, cx = {cx}, cy = {cy}: all must be finite, fx and fy > 0"
            ),
        ));
    }
    Ok(())
}

fn check_depth_scale(depth_scale: Real) -> Result<()> {
    if !(depth_scale.is_finite() && depth_scale > 0.0) {
        return Err(Error::invalid(
            "depth_scale",
            format!("{depth_scale}: must be finite and > 0"),
        ));
    }
    Ok(())
}

fn png_error(e: png::DecodingError) -> Error {
    Error::parse("depth png", e.to_string())
}

/// Stored 16-bit values of a grayscale PNG, after checking its header against the limits and the
/// request's size (so no pixel buffer is allocated for a refused image).
fn decode_png16(data: &[u8], width: u32, height: u32, limits: &DecodeLimits) -> Result<Vec<f64>> {
    let mut decoder = png::Decoder::new(Cursor::new(data));
    let info = decoder.read_header_info().map_err(png_error)?;
    let (png_width, png_height) = (info.width, info.height);
    check_pixel_count("depth png", pixel_count(png_width, png_height), limits)?;
    if (info.bit_depth, info.color_type) != (png::BitDepth::Sixteen, png::ColorType::Grayscale) {
        return Err(Error::Unsupported {
            what: format!(
                "a depth png with {}-bit {:?} samples",
                info.bit_depth as u8, info.color_type
            ),
            reason: "depth must be a 16-bit grayscale png".into(),
        });
    }
    if (png_width, png_height) != (width, height) {
        return Err(Error::invalid(
            "depth",
            format!("the png is {png_width}×{png_height} but the request says {width}×{height}"),
        ));
    }
    let mut reader = decoder.read_info().map_err(png_error)?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| Error::parse("depth png", "image size overflows"))?;
    let mut buf = vec![0u8; size];
    let frame = reader.next_frame(&mut buf).map_err(png_error)?;
    let line = frame.line_size;
    let row_bytes = width as usize * 2;
    // PNG stores 16-bit samples big-endian.
    Ok(buf
        .chunks_exact(line)
        .take(height as usize)
        .flat_map(|row| row[..row_bytes].chunks_exact(2))
        .map(|b| f64::from(u16::from_be_bytes([b[0], b[1]])))
        .collect())
}

/// Samples of a raw image, row-major, after checking `data` holds exactly `height` rows of
/// `row_step` bytes (0: `width` samples, no padding), as `sensor_msgs/Image` lays them out.
fn decode_raw(
    data: &[u8],
    width: u32,
    height: u32,
    row_step: u32,
    sample: Scalar,
    endian: Endian,
) -> Result<Vec<f64>> {
    let what = match sample {
        Scalar::U16 => "depth 16UC1",
        _ => "depth 32FC1",
    };
    let size = sample.size();
    let packed = u64::from(width) * size as u64;
    let step = if row_step == 0 {
        packed
    } else {
        u64::from(row_step)
    };
    if step < packed {
        return Err(Error::parse(
            what,
            format!("step {step} is less than width {width} × {size} bytes"),
        ));
    }
    let expected = step * u64::from(height);
    if data.len() as u64 != expected {
        return Err(Error::parse(
            what,
            format!(
                "{} bytes for a {width}×{height} image; expected {expected} ({height} rows of {step} bytes)",
                data.len()
            ),
        ));
    }
    if expected == 0 {
        return Ok(Vec::new());
    }
    // Every row holds `width` whole samples (checked above), so the reads cannot fail.
    Ok(data
        .chunks_exact(step as usize)
        .flat_map(|row| row[..packed as usize].chunks_exact(size))
        .map(|b| sample.read(b, endian).unwrap_or(f64::NAN))
        .collect())
}

/// Encodes a row-major depth map in meters as a 16-bit grayscale PNG of `meters / depth_scale`
/// (rounded). Invalid depths (NaN, Inf, <= 0) and depths beyond 65535 × `depth_scale` are stored
/// as 0, the "no reading" value of 16-bit depth sensors.
pub fn encode_png16(
    depth_m: &[f32],
    width: u32,
    height: u32,
    depth_scale: Real,
) -> Result<Vec<u8>> {
    check_depth_scale(depth_scale)?;
    if width == 0 || height == 0 || depth_m.len() != pixel_count(width, height) {
        return Err(Error::invalid(
            "depth",
            format!(
                "{} values for a {width}×{height} image (both sides must be > 0)",
                depth_m.len()
            ),
        ));
    }
    let samples: Vec<u8> = depth_m
        .iter()
        .map(|&d| {
            let stored = (f64::from(d) / depth_scale).round();
            if d.is_finite() && (1.0..=f64::from(u16::MAX)).contains(&stored) {
                stored as u16
            } else {
                0
            }
        })
        .flat_map(u16::to_be_bytes)
        .collect();
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Sixteen);
    // Noisy depth compresses poorly: the strongest setting, for files that get committed.
    encoder.set_compression(png::Compression::High);
    let internal = |e: png::EncodingError| Error::Internal(format!("png encoding failed: {e}"));
    let mut writer = encoder.write_header().map_err(internal)?;
    writer.write_image_data(&samples).map_err(internal)?;
    writer.finish().map_err(internal)?;
    Ok(out)
}

#[cfg(test)]
#[path = "depth_tests.rs"]
mod tests;
