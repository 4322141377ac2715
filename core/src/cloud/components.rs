//! Euclidean connected components of a cloud (Rusu 2009, "Semantic 3D Object Maps", §4.2:
//! Euclidean cluster extraction): two points are linked when they are closer than a radius, and
//! the components of that graph are the clusters. Used to drop the speckle that a plane split
//! leaves above a noisy table: with depth noise growing as z² (σ ≈ 6 mm at 1 m under low light,
//! `grasp_sim::scene::noise`), a fixed 8 mm table margin keeps a tenth or more of the far table
//! points, scattered so thinly that they form small components, while a surface sampled at the
//! voxel size is one large component.

use super::PointCloud;
use super::index::PointIndex;
use crate::error::{Error, Result};
use crate::math::{Point, Real};

/// Component label of every point (labels 0, 1, ... in order of first appearance) and the size
/// of each component.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Components {
    pub labels: Vec<usize>,
    pub sizes: Vec<usize>,
}

/// Labels the components of the `radius` graph of `points` (breadth-first search over radius
/// queries: O(n · neighbors · log n)).
pub fn connected_components(points: &[Point], index: &PointIndex, radius: Real) -> Components {
    const UNSEEN: usize = usize::MAX;
    let mut labels = vec![UNSEEN; points.len()];
    let mut sizes = Vec::new();
    let mut queue = Vec::new();
    for seed in 0..points.len() {
        if labels[seed] != UNSEEN {
            continue;
        }
        let label = sizes.len();
        labels[seed] = label;
        queue.clear();
        queue.push(seed);
        let mut size = 0;
        while let Some(i) = queue.pop() {
            size += 1;
            for n in index.within(&points[i], radius) {
                if labels[n.index] == UNSEEN {
                    labels[n.index] = label;
                    queue.push(n.index);
                }
            }
        }
        sizes.push(size);
    }
    Components { labels, sizes }
}

/// What [`drop_small_components`] kept.
#[derive(Debug, Clone)]
pub struct ComponentFilter {
    /// `None` when every component was too small.
    pub kept: Option<PointCloud>,
    pub components: usize,
    pub dropped_points: usize,
}

/// Keeps the points of the components of at least `min_points` points (normals follow).
pub fn drop_small_components(
    cloud: &PointCloud,
    radius: Real,
    min_points: usize,
) -> Result<ComponentFilter> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(Error::invalid(
            "component radius",
            format!("must be a positive length, got {radius} m"),
        ));
    }
    let index = PointIndex::new(cloud.points())
        .ok_or_else(|| Error::Internal("a PointCloud is never empty".into()))?;
    let c = connected_components(cloud.points(), &index, radius);
    let keep: Vec<usize> = (0..cloud.len())
        .filter(|&i| c.sizes[c.labels[i]] >= min_points)
        .collect();
    Ok(ComponentFilter {
        dropped_points: cloud.len() - keep.len(),
        components: c.sizes.len(),
        kept: cloud.select(&keep),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// Oracle: union-find over all pairs.
    fn brute_force(points: &[Point], radius: Real) -> Vec<usize> {
        let mut parent: Vec<usize> = (0..points.len()).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for i in 0..points.len() {
            for j in 0..i {
                if (points[i] - points[j]).norm() <= radius {
                    let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                    parent[a] = b;
                }
            }
        }
        (0..points.len()).map(|i| root(&mut parent, i)).collect()
    }

    #[test]
    fn matches_a_brute_force_union_find() {
        let mut rng = SplitMix64::new(3);
        let points: Vec<Point> = (0..400)
            .map(|_| Point::new(rng.uniform(), rng.uniform(), 0.1 * rng.uniform()))
            .collect();
        let index = PointIndex::new(&points).unwrap();
        let radius = 0.04;
        let got = connected_components(&points, &index, radius);
        let want = brute_force(&points, radius);
        assert_eq!(got.sizes.iter().sum::<usize>(), points.len());
        for i in 0..points.len() {
            for j in 0..i {
                assert_eq!(
                    got.labels[i] == got.labels[j],
                    want[i] == want[j],
                    "{i} {j}"
                );
            }
        }
        assert!(got.sizes.len() > 1 && got.sizes.len() < points.len());
    }

    #[test]
    fn a_dense_patch_survives_and_speckle_does_not() {
        let mut rng = SplitMix64::new(4);
        // A 10 cm square sampled every 3 mm, plus 200 points scattered over a metre.
        let mut points: Vec<Point> = (0..34)
            .flat_map(|i| {
                (0..34).map(move |j| Point::new(i as Real * 0.003, j as Real * 0.003, 0.5))
            })
            .collect();
        let patch = points.len();
        points.extend((0..200).map(|_| {
            Point::new(
                rng.range(0.2, 1.2),
                rng.range(-0.5, 0.5),
                rng.range(0.4, 0.6),
            )
        }));
        let cloud = PointCloud::new(points).unwrap();
        let f = drop_small_components(&cloud, 0.006, 20).unwrap();
        assert_eq!(f.kept.unwrap().len(), patch);
        assert_eq!(f.dropped_points, 200);
        assert!(drop_small_components(&cloud, 0.0, 20).is_err());
        assert!(
            drop_small_components(&cloud, 0.006, 10_000)
                .unwrap()
                .kept
                .is_none()
        );
    }
}
