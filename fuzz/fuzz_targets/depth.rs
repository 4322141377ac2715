//! The depth-image reader (16-bit PNG, raw 16UC1 or 32FC1 in either byte order, padded rows,
//! plumb_bob distortion) on arbitrary bytes and header fields.
#![no_main]

use grasp_core::cloud::io::{
    DecodeLimits, DepthEncoding, DepthImage, Distortion, Intrinsics, depth,
};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((head, bytes)) = data.split_first_chunk::<7>() else {
        return;
    };
    let image = DepthImage {
        encoding: match head[0] % 3 {
            0 => DepthEncoding::Png16,
            1 => DepthEncoding::Mono16,
            _ => DepthEncoding::F32,
        },
        data: bytes.to_vec(),
        width: u32::from(u16::from_le_bytes([head[1], head[2]])),
        height: u32::from(u16::from_le_bytes([head[3], head[4]])),
        intrinsics: Intrinsics::SIMULATED_SENSOR,
        distortion: if head[0] & 4 == 0 {
            Distortion::None
        } else {
            Distortion::PlumbBob([0.1, -0.25, 0.001, -0.0005, 0.1])
        },
        depth_scale: 0.001,
        big_endian: head[0] & 8 != 0,
        row_step: u32::from(u16::from_le_bytes([head[5], head[6]])),
    };
    let limits = DecodeLimits::default();
    if let Ok(cloud) = depth::decode(&image, &limits) {
        assert!(cloud.points.len() <= limits.max_pixels);
    }
});
