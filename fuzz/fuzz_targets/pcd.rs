//! The PCD reader (ascii, binary, binary_compressed) on arbitrary bytes.
#![no_main]

use grasp_core::cloud::io::{DecodeLimits, pcd};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let limits = DecodeLimits::default();
    if let Ok(cloud) = pcd::decode(bytes, &limits) {
        assert!(cloud.points.len() <= limits.max_points);
    }
});
