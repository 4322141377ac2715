//! The depth-image reader (16-bit PNG or raw f32) on arbitrary bytes and header fields.
#![no_main]

use grasp_core::cloud::io::{DecodeLimits, DepthEncoding, DepthImage, Intrinsics, depth};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((head, bytes)) = data.split_first_chunk::<5>() else {
        return;
    };
    let image = DepthImage {
        encoding: if head[0] & 1 == 0 {
            DepthEncoding::Png16
        } else {
            DepthEncoding::F32
        },
        data: bytes.to_vec(),
        width: u32::from(u16::from_le_bytes([head[1], head[2]])),
        height: u32::from(u16::from_le_bytes([head[3], head[4]])),
        intrinsics: Intrinsics::SIMULATED_SENSOR,
        depth_scale: 0.001,
    };
    let limits = DecodeLimits::default();
    if let Ok(cloud) = depth::decode(&image, &limits) {
        assert!(cloud.points.len() <= limits.max_pixels);
    }
});
