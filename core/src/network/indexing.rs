//! The neighborhood geometry of the network, computed in Rust and fed to the ONNX graph as
//! index tensors (models/NETWORK_CONTRACT.md, "Geometry computed in Rust"): ball-query neighbors
//! of the two set-abstraction levels (paper eq. 2.6, PointNet++'s grouping) and the 3-NN
//! inverse-distance interpolation of feature propagation (PointNet++ §3.4, Qi et al. 2017).
//!
//! The graph is then plain Gather/MatMul/Max, which tract runs well (in-graph indexing
//! measured 3.5–4.6× slower, DESIGN.md §5). The training-data generator calls the same function, so
//! training and serving group points identically.

use crate::cloud::index::{Neighbor, PointIndex};
use crate::error::{Error, Result};
use crate::math::{Point, Real};

/// Radii and neighbor counts of the two set-abstraction levels (contract defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndexingConfig {
    /// SA1 ball radius (m) and neighbors per centroid, over the N points.
    pub r1: Real,
    pub k1: usize,
    /// SA2 ball radius (m) and neighbors per centroid, over the S1 SA1 centroids.
    pub r2: Real,
    pub k2: usize,
}

impl Default for IndexingConfig {
    /// r1 = 2 cm spans about the width of a finger pad (22 mm) at the object surface; r2 = 4 cm
    /// half the gripper's 85 mm opening, the scale at which a grasp is decided.
    fn default() -> Self {
        Self {
            r1: 0.02,
            k1: 16,
            r2: 0.04,
            k2: 16,
        }
    }
}

/// Neighbors interpolated by feature propagation (PointNet++'s k = 3).
pub const FP_NEIGHBORS: usize = 3;

/// The guard of the inverse-distance weights (contract: 1 / (d + 1e-8)).
const FP_EPSILON: Real = 1e-8;

/// Smallest N: the coarsest level (N / 8 points) must hold the 3 interpolation neighbors.
pub const MIN_POINTS: usize = 8 * FP_NEIGHBORS;
/// Largest N (the request limit is far below; this bounds the allocation).
pub const MAX_POINTS: usize = 1 << 16;
/// Largest neighbor count per ball query.
pub const MAX_NEIGHBORS: usize = 128;

impl IndexingConfig {
    pub fn validate(&self) -> Result<()> {
        for (name, r, k) in [("r1/k1", self.r1, self.k1), ("r2/k2", self.r2, self.k2)] {
            if !(r.is_finite() && r > 0.0 && r <= 1.0 && (1..=MAX_NEIGHBORS).contains(&k)) {
                return Err(Error::invalid(
                    format!("network indexing {name}"),
                    format!(
                        "radius must be in (0, 1] m and k in 1..={MAX_NEIGHBORS}, got {r}, {k}"
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The level sizes for N points: S1 = N / 2, S2 = N / 8 (contract).
pub fn level_sizes(n: usize) -> (usize, usize) {
    (n / 2, n / 8)
}

/// Row-major index and weight tensors of one sample (plain indices, not batch-offset).
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkIndices {
    pub n: usize,
    pub s1: usize,
    pub s2: usize,
    pub k1: usize,
    pub k2: usize,
    /// [S1, K1] into the N points.
    pub sa1_idx: Vec<u32>,
    /// [S2, K2] into the S1 SA1 centroids.
    pub sa2_idx: Vec<u32>,
    /// [S1, 3] into the S2 SA2 centroids, and their weights.
    pub fp2_idx: Vec<u32>,
    pub fp2_w: Vec<f32>,
    /// [N, 3] into the S1 SA1 centroids, and their weights.
    pub fp1_idx: Vec<u32>,
    pub fp1_w: Vec<f32>,
}

/// Computes every index tensor for `points` in FPS order (prefix-consistent, so the SA1
/// centroids are points 0..S1 and the SA2 centroids points 0..S2). Translation-invariant:
/// centered or camera-frame points give the same indices up to rounding ties.
pub fn compute(points: &[Point], config: &IndexingConfig) -> Result<NetworkIndices> {
    config.validate()?;
    let n = points.len();
    if !(MIN_POINTS..=MAX_POINTS).contains(&n) {
        return Err(Error::invalid(
            "network input",
            format!("needs {MIN_POINTS}..={MAX_POINTS} points, got {n}"),
        ));
    }
    let (s1, s2) = level_sizes(n);
    let all = index_over(points)?;
    let level1 = index_over(&points[..s1])?;
    let level2 = index_over(&points[..s2])?;

    let sa1_idx = ball_query(&all, &points[..s1], config.r1, config.k1);
    let sa2_idx = ball_query(&level1, &points[..s2], config.r2, config.k2);
    let (fp2_idx, fp2_w) = interpolation(&level2, &points[..s1]);
    let (fp1_idx, fp1_w) = interpolation(&level1, points);
    Ok(NetworkIndices {
        n,
        s1,
        s2,
        k1: config.k1,
        k2: config.k2,
        sa1_idx,
        sa2_idx,
        fp2_idx,
        fp2_w,
        fp1_idx,
        fp1_w,
    })
}

fn index_over(points: &[Point]) -> Result<PointIndex> {
    PointIndex::new(points).ok_or_else(|| Error::Internal("network indexing of no points".into()))
}

/// Neighbors sorted by (distance, index): kiddo's order among equal distances is not part of
/// its contract, and training and serving must agree bit for bit.
fn canonical(mut neighbors: Vec<Neighbor>) -> Vec<Neighbor> {
    neighbors.sort_by(|a, b| {
        a.distance_squared
            .total_cmp(&b.distance_squared)
            .then(a.index.cmp(&b.index))
    });
    neighbors
}

/// For each centroid, up to `k` indexed points within `radius`, nearest first, padded by
/// repeating the nearest (eq. 2.6; PointNet++ pads with the first neighbor too).
fn ball_query(index: &PointIndex, centroids: &[Point], radius: Real, k: usize) -> Vec<u32> {
    let r2 = radius * radius;
    let mut out = Vec::with_capacity(centroids.len() * k);
    for c in centroids {
        let near = canonical(index.nearest(c, k));
        // The centroid is one of the indexed points, so the nearest is at distance 0.
        let first = near[0].index as u32;
        let inside = near.iter().take_while(|nb| nb.distance_squared <= r2);
        let start = out.len();
        out.extend(inside.map(|nb| nb.index as u32));
        out.resize(start + k, first);
    }
    out
}

/// For each query, its 3 nearest indexed points and the normalized inverse-distance weights.
fn interpolation(index: &PointIndex, queries: &[Point]) -> (Vec<u32>, Vec<f32>) {
    let mut idx = Vec::with_capacity(queries.len() * FP_NEIGHBORS);
    let mut w = Vec::with_capacity(queries.len() * FP_NEIGHBORS);
    for q in queries {
        let near = canonical(index.nearest(q, FP_NEIGHBORS));
        let inv: Vec<Real> = near
            .iter()
            .map(|nb| 1.0 / (nb.distance_squared.sqrt() + FP_EPSILON))
            .collect();
        let sum: Real = inv.iter().sum();
        idx.extend(near.iter().map(|nb| nb.index as u32));
        w.extend(inv.iter().map(|v| (v / sum) as f32));
    }
    (idx, w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use proptest::prelude::*;

    fn cloud(n: usize, seed: u64, scale: Real) -> Vec<Point> {
        let mut rng = SplitMix64::new(seed);
        (0..n)
            .map(|_| Point::new(rng.uniform(), rng.uniform(), rng.uniform()) * scale)
            .collect()
    }

    /// (index, squared distance) of every point, nearest first, ties by index.
    fn brute(points: &[Point], q: &Point) -> Vec<(usize, Real)> {
        let mut all: Vec<(usize, Real)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (p - q).norm_squared()))
            .collect();
        all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        all
    }

    fn brute_ball(points: &[Point], centroids: &[Point], r: Real, k: usize) -> Vec<u32> {
        let mut out = Vec::new();
        for c in centroids {
            let near = brute(points, c);
            let mut row: Vec<u32> = near
                .iter()
                .take(k)
                .filter(|(_, d)| *d <= r * r)
                .map(|(i, _)| *i as u32)
                .collect();
            row.resize(k, near[0].0 as u32);
            out.extend(row);
        }
        out
    }

    fn brute_interp(points: &[Point], queries: &[Point]) -> (Vec<u32>, Vec<f32>) {
        let (mut idx, mut w) = (Vec::new(), Vec::new());
        for q in queries {
            let near = &brute(points, q)[..3];
            let inv: Vec<Real> = near.iter().map(|(_, d)| 1.0 / (d.sqrt() + 1e-8)).collect();
            let s: Real = inv.iter().sum();
            idx.extend(near.iter().map(|(i, _)| *i as u32));
            w.extend(inv.iter().map(|v| (v / s) as f32));
        }
        (idx, w)
    }

    // Oracle test against linear scans: the contract's definitions, written the obvious way.
    #[test]
    fn indices_match_brute_force() {
        // 10 cm cube: the 2 cm / 4 cm balls hold a few to a few dozen points, so both the
        // radius cut and the padding are exercised.
        let points = cloud(256, 5, 0.1);
        let config = IndexingConfig::default();
        let got = compute(&points, &config).unwrap();
        let (s1, s2) = level_sizes(256);
        assert_eq!((got.s1, got.s2), (128, 32));
        assert_eq!(got.sa1_idx, brute_ball(&points, &points[..s1], 0.02, 16));
        assert_eq!(
            got.sa2_idx,
            brute_ball(&points[..s1], &points[..s2], 0.04, 16)
        );
        let padded = got.sa1_idx.chunks(16).filter(|r| r[15] == r[0]).count();
        assert!(padded > 0 && padded < s1, "{padded} of {s1} rows padded");
        let (i2, w2) = brute_interp(&points[..s2], &points[..s1]);
        assert_eq!(got.fp2_idx, i2);
        assert_close(&got.fp2_w, &w2);
        let (i1, w1) = brute_interp(&points[..s1], &points);
        assert_eq!(got.fp1_idx, i1);
        assert_close(&got.fp1_w, &w1);
    }

    fn assert_close(a: &[f32], b: &[f32]) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-6, "{x} vs {y}");
        }
    }

    #[test]
    fn a_centroid_interpolates_from_itself() {
        // Point i < S2 is its own nearest SA2 centroid: weight ≈ 1 on itself.
        let points = cloud(64, 9, 0.1);
        let got = compute(&points, &IndexingConfig::default()).unwrap();
        assert_eq!(got.fp1_idx[0], 0);
        assert!(got.fp1_w[0] > 0.999_999);
        assert_eq!(got.sa1_idx[16], 1);
    }

    #[test]
    fn bad_sizes_and_configs_are_errors() {
        let config = IndexingConfig::default();
        assert!(compute(&cloud(MIN_POINTS - 1, 1, 0.1), &config).is_err());
        let bad = IndexingConfig { k1: 0, ..config };
        assert!(compute(&cloud(64, 1, 0.1), &bad).is_err());
        let bad = IndexingConfig {
            r2: Real::NAN,
            ..config
        };
        assert!(bad.validate().unwrap_err().to_string().contains("r2"));
    }

    proptest! {
        #[test]
        fn every_index_is_in_range_and_neighbors_are_inside_the_ball(
            n in MIN_POINTS..300usize,
            seed in any::<u64>(),
            scale in 0.01..1.0f64,
            r1 in 0.005..0.1f64,
            k in 1..24usize,
        ) {
            let points = cloud(n, seed, scale);
            let config = IndexingConfig { r1, k1: k, r2: 2.0 * r1, k2: k };
            let got = compute(&points, &config).unwrap();
            let (s1, s2) = level_sizes(n);
            prop_assert_eq!(got.sa1_idx.len(), s1 * k);
            prop_assert_eq!(got.sa2_idx.len(), s2 * k);
            prop_assert_eq!(got.fp1_idx.len(), n * 3);
            prop_assert_eq!(got.fp2_idx.len(), s1 * 3);
            for (levels, idx, radius, rows) in [
                (&points[..], &got.sa1_idx, r1, s1),
                (&points[..s1], &got.sa2_idx, 2.0 * r1, s2),
            ] {
                for (c, row) in idx.chunks(k).enumerate() {
                    prop_assert!(c < rows);
                    for &i in row {
                        prop_assert!((i as usize) < levels.len());
                        let d = (levels[i as usize] - points[c]).norm();
                        prop_assert!(d <= radius + 1e-12, "neighbor at {} > {}", d, radius);
                    }
                }
            }
            prop_assert!(got.fp1_idx.iter().all(|&i| (i as usize) < s1));
            prop_assert!(got.fp2_idx.iter().all(|&i| (i as usize) < s2));
            for w in got.fp1_w.chunks(3).chain(got.fp2_w.chunks(3)) {
                prop_assert!(w.iter().all(|v| *v >= 0.0));
                prop_assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5);
            }
        }
    }
}
