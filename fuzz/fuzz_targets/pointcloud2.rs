//! The PointCloud2 reader on arbitrary layouts (sizes, steps, byte order, field offsets and
//! datatypes) and data.
#![no_main]

use grasp_core::cloud::io::{DecodeLimits, PointCloud2, PointField, pointcloud2};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((head, bytes)) = data.split_first_chunk::<15>() else {
        return;
    };
    let u16_at = |i: usize| u32::from(u16::from_le_bytes([head[i], head[i + 1]]));
    let fields = ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(k, name)| PointField::new(name, u32::from(head[9 + 2 * k]), head[10 + 2 * k], 1))
        .collect();
    let cloud = PointCloud2 {
        fields,
        width: u16_at(0),
        height: u16_at(2),
        point_step: u16_at(4),
        row_step: u16_at(6),
        is_bigendian: head[8] & 1 != 0,
        is_dense: false,
        data: bytes.to_vec(),
    };
    let limits = DecodeLimits::default();
    if let Ok(raw) = pointcloud2::decode(&cloud, &limits) {
        assert_eq!(
            raw.points.len() as u64,
            u64::from(cloud.width) * u64::from(cloud.height)
        );
    }
});
