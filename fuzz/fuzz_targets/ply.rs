//! The PLY reader on arbitrary bytes: an error or a cloud within the limits, never a panic or an
//! allocation beyond them.
#![no_main]

use grasp_core::cloud::io::{DecodeLimits, ply};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let limits = DecodeLimits::default();
    if let Ok(cloud) = ply::decode(bytes, &limits) {
        assert!(cloud.points.len() <= limits.max_points);
    }
});
