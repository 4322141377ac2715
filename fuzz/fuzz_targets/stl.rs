//! The STL reader (binary or ASCII) on arbitrary bytes.
#![no_main]

use grasp_core::scene::stl::{self, StlLimits};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let limits = StlLimits::default();
    if let Ok(triangles) = stl::parse(bytes, &limits) {
        assert!(triangles.faces.len() <= limits.max_triangles);
    }
});
