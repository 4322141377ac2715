//! Voxel-grid downsampling (DESIGN.md §4 stage 4). The paper voxelizes the input cloud into a
//! grid V(x, y, z) = Σ_i [⌊(p_i − o)/r⌋ = (x, y, z)]·f_i (eq. 2.1); here every occupied cell of
//! resolution r keeps one point, the centroid of the points that fall into it, which evens out
//! the camera's distance-dependent density before farthest point sampling.
//!
//! Cells are grouped by sorting packed cell keys rather than by hashing: O(N log N) whatever
//! the input, so a crafted cloud cannot force hash collisions.

use crate::cloud::PointCloud;
use crate::error::{Error, Result};
use crate::math::{Point, Real, Vector};
use rayon::prelude::*;

/// Bits per axis of a packed cell key: 3 × 21 bits fit a `u64`.
const AXIS_BITS: u32 = 21;
const AXIS_CELLS: i64 = 1 << AXIS_BITS;

/// One point per occupied voxel of edge `voxel` (m): the centroid of the cell's points, with the
/// average of their normals (re-normalized) when the cloud has normals. Cells are anchored at the
/// frame origin (o = 0 in eq. 2.1), so a point's cell does not depend on the rest of the cloud.
///
/// Output order is deterministic: cells appear in the order of their first input point.
/// Errors when `voxel` is not a positive finite length, or when the cloud spans more than
/// 2^21 cells on an axis.
pub fn voxel_downsample(cloud: &PointCloud, voxel: Real) -> Result<PointCloud> {
    if !(voxel.is_finite() && voxel > 0.0) {
        return Err(Error::invalid(
            "voxel",
            format!("size must be a positive finite length, got {voxel} m"),
        ));
    }
    let points = cloud.points();
    // Point indices travel as u32 through the sort.
    if points.len() > u32::MAX as usize {
        return Err(Error::TooManyPoints {
            what: "the voxel grid input",
            count: points.len(),
            limit: u32::MAX as usize,
        });
    }
    let cells: Vec<[i64; 3]> = points
        .iter()
        .map(|p| [cell(p.x, voxel), cell(p.y, voxel), cell(p.z, voxel)])
        .collect();
    let mut lo = [i64::MAX; 3];
    let mut hi = [i64::MIN; 3];
    for c in &cells {
        for a in 0..3 {
            lo[a] = lo[a].min(c[a]);
            hi[a] = hi[a].max(c[a]);
        }
    }
    if let Some(a) = (0..3).find(|&a| hi[a].saturating_sub(lo[a]) >= AXIS_CELLS) {
        return Err(Error::invalid(
            "voxel",
            format!(
                "the cloud spans {:.3} m on axis {a}, more than {AXIS_CELLS} voxels of {voxel} m",
                (hi[a].saturating_sub(lo[a])) as Real * voxel
            ),
        ));
    }
    // (packed cell key, point index): unique pairs, so the unstable sort is deterministic and
    // puts each cell's points in input order, in parallel as sequentially.
    let mut keyed: Vec<(u64, u32)> = cells
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let key = (0..3).fold(0u64, |k, a| (k << AXIS_BITS) | (c[a] - lo[a]) as u64);
            (key, i as u32)
        })
        .collect();
    keyed.par_sort_unstable();

    // Runs of equal keys are the occupied cells; `first` is the cell's first input index.
    let mut runs: Vec<(u32, usize, usize)> = Vec::new();
    let mut start = 0;
    while start < keyed.len() {
        let key = keyed[start].0;
        let mut end = start + 1;
        while end < keyed.len() && keyed[end].0 == key {
            end += 1;
        }
        runs.push((keyed[start].1, start, end));
        start = end;
    }
    runs.sort_unstable_by_key(|r| r.0);

    let normals = cloud.normals();
    let mut out_points = Vec::with_capacity(runs.len());
    let mut out_normals = normals.map(|_| Vec::with_capacity(runs.len()));
    for &(first, start, end) in &runs {
        let members = &keyed[start..end];
        let sum = members
            .iter()
            .fold(Vector::zeros(), |s, &(_, i)| s + points[i as usize].coords);
        out_points.push(Point::from(sum / members.len() as Real));
        if let (Some(normals), Some(out)) = (normals, out_normals.as_mut()) {
            let sum = members
                .iter()
                .fold(Vector::zeros(), |s, &(_, i)| s + normals[i as usize]);
            // Opposite normals in one cell (a thin wall seen from both sides) cancel out: keep
            // the first point's normal rather than an arbitrary direction.
            let norm = sum.norm();
            out.push(if norm > 1e-6 * members.len() as Real {
                sum / norm
            } else {
                normals[first as usize]
            });
        }
    }
    let out = PointCloud::new(out_points)?;
    match out_normals {
        Some(n) => out.with_normals(n),
        None => Ok(out),
    }
}

/// ⌊v / voxel⌋; the cast saturates for absurd ratios, which the span check then rejects.
fn cell(v: Real, voxel: Real) -> i64 {
    (v / voxel).floor() as i64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use proptest::prelude::*;
    use std::collections::HashSet;

    #[test]
    fn centroid_per_cell_in_first_occurrence_order() {
        let points = vec![
            Point::new(0.15, 0.0, 0.0),
            Point::new(0.01, 0.02, 0.03),
            Point::new(0.19, 0.05, 0.05),
            Point::new(0.03, 0.04, 0.05),
        ];
        let cloud = PointCloud::new(points).unwrap();
        let out = voxel_downsample(&cloud, 0.1).unwrap();
        assert_eq!(out.len(), 2);
        assert!((out.points()[0] - Point::new(0.17, 0.025, 0.025)).norm() < 1e-12);
        assert!((out.points()[1] - Point::new(0.02, 0.03, 0.04)).norm() < 1e-12);
    }

    #[test]
    fn negative_coordinates_use_floor_cells() {
        // -0.01 and 0.01 straddle the origin: two cells, not one (truncation would merge them).
        let cloud = PointCloud::new(vec![
            Point::new(-0.01, 0.0, 0.0),
            Point::new(0.01, 0.0, 0.0),
        ])
        .unwrap();
        assert_eq!(voxel_downsample(&cloud, 0.1).unwrap().len(), 2);
    }

    #[test]
    fn normals_are_averaged_and_renormalized() {
        let cloud = PointCloud::new(vec![Point::new(0.01, 0.0, 0.0), Point::new(0.02, 0.0, 0.0)])
            .unwrap()
            .with_normals(vec![Vector::x(), Vector::y()])
            .unwrap();
        let out = voxel_downsample(&cloud, 0.1).unwrap();
        let n = out.normals().unwrap()[0];
        assert!((n - Vector::new(1.0, 1.0, 0.0).normalize()).norm() < 1e-12);
        let opposite =
            PointCloud::new(vec![Point::new(0.01, 0.0, 0.0), Point::new(0.02, 0.0, 0.0)])
                .unwrap()
                .with_normals(vec![Vector::z(), -Vector::z()])
                .unwrap();
        let n = voxel_downsample(&opposite, 0.1).unwrap().normals().unwrap()[0];
        assert_eq!(n, Vector::z());
    }

    #[test]
    fn rejects_bad_voxel_sizes_and_huge_spans() {
        let cloud = PointCloud::new(vec![Point::origin(), Point::new(1e4, 0.0, 0.0)]).unwrap();
        for v in [0.0, -0.003, Real::NAN, Real::INFINITY] {
            assert!(voxel_downsample(&cloud, v).is_err(), "voxel {v}");
        }
        let err = voxel_downsample(&cloud, 0.001).unwrap_err().to_string();
        assert!(err.contains("10000.000 m"), "{err}");
        assert_eq!(voxel_downsample(&cloud, 0.01).unwrap().len(), 2);
    }

    #[test]
    fn output_is_deterministic() {
        let mut rng = SplitMix64::new(4);
        let points: Vec<Point> = (0..5000)
            .map(|_| Point::new(rng.uniform(), rng.uniform(), rng.uniform()))
            .collect();
        let cloud = PointCloud::new(points).unwrap();
        let a = voxel_downsample(&cloud, 0.05).unwrap();
        let b = voxel_downsample(&cloud, 0.05).unwrap();
        assert_eq!(a, b);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn one_point_per_voxel_and_centroids_inside(
            seed in any::<u64>(),
            n in 1usize..600,
            voxel in 0.005f64..0.3,
            offset in -2.0f64..2.0,
        ) {
            let mut rng = SplitMix64::new(seed);
            let points: Vec<Point> = (0..n)
                .map(|_| Point::new(
                    offset + rng.range(-0.5, 0.5),
                    rng.range(-0.5, 0.5),
                    offset + rng.range(0.0, 1.0),
                ))
                .collect();
            let cloud = PointCloud::new(points.clone()).unwrap();
            let out = voxel_downsample(&cloud, voxel).unwrap();
            let cell_of = |p: &Point| [cell(p.x, voxel), cell(p.y, voxel), cell(p.z, voxel)];
            // The occupied cells in first-occurrence order: output i must be the centroid of
            // cell i, so it must lie inside it and no cell may appear twice.
            let mut seen = HashSet::new();
            let order: Vec<[i64; 3]> = points.iter().map(cell_of).filter(|c| seen.insert(*c)).collect();
            prop_assert_eq!(out.len(), order.len());
            for (c, want) in out.points().iter().zip(&order) {
                for a in 0..3 {
                    // Allow one rounding ulp at a cell boundary.
                    let lo = want[a] as Real * voxel - 1e-12;
                    let hi = (want[a] + 1) as Real * voxel + 1e-12;
                    prop_assert!(c[a] >= lo && c[a] <= hi, "centroid {:?} outside voxel {:?}", c, want);
                }
            }
        }
    }
}
