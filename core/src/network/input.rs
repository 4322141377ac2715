//! The network's input for one cloud: the FPS points (padded to N), centered, with normals and
//! the index tensors (models/NETWORK_CONTRACT.md). Serving and the training-data generator both
//! build it here from [`ObjectCloud`], the output of [`crate::pipeline::preprocess`].

use crate::error::{Error, Result};
use crate::math::{Point, Real, Vector};
use crate::network::indexing::{self, IndexingConfig, NetworkIndices};
use crate::view::ObjectCloud;

#[derive(Debug, Clone)]
pub struct NetworkInput {
    /// Camera-frame points in FPS order; when the object cloud has fewer than N points, its FPS
    /// order is repeated cyclically up to N (contract: fixed N, duplicates are harmless to the
    /// max-pools and are removed by NMS after decoding).
    pub points: Vec<Point>,
    pub normals: Vec<Vector>,
    /// Index of each point in the object cloud.
    pub source: Vec<usize>,
    /// The mean of `points`: `xyz` = points − centroid.
    pub centroid: Point,
    /// [N, 3] centered points and [N, 3] unit normals, f32 (the tensor boundary).
    pub xyz: Vec<f32>,
    pub normals_f32: Vec<f32>,
    pub indices: NetworkIndices,
}

impl NetworkInput {
    /// Builds the input of `n` points from a preprocessed object cloud.
    pub fn new(objects: &ObjectCloud, n: usize, config: &IndexingConfig) -> Result<Self> {
        Self::from_samples(objects, &objects.samples, n, config)
    }

    /// Builds the input from `samples`, indices into `objects.cloud` in FPS order
    /// (prefix-consistent), instead of the cloud's own FPS samples: a functional plan feeds the
    /// FPS of the points around the registered part (`pipeline::focus_samples`).
    pub fn from_samples(
        objects: &ObjectCloud,
        samples: &[usize],
        n: usize,
        config: &IndexingConfig,
    ) -> Result<Self> {
        let normals = objects.cloud.normals().ok_or_else(|| {
            Error::Internal("the network needs normals; preprocessing estimates them".into())
        })?;
        if samples.is_empty() {
            return Err(Error::Internal("no FPS samples for the network".into()));
        }
        if !(indexing::MIN_POINTS..=indexing::MAX_POINTS).contains(&n) {
            return Err(Error::invalid(
                "num_points",
                format!(
                    "the network needs {}..={} points, got {n}",
                    indexing::MIN_POINTS,
                    indexing::MAX_POINTS
                ),
            ));
        }
        let source: Vec<usize> = (0..n).map(|i| samples[i % samples.len()]).collect();
        let points: Vec<Point> = source.iter().map(|&i| objects.cloud.points()[i]).collect();
        let normals: Vec<Vector> = source.iter().map(|&i| normals[i]).collect();
        let centroid =
            Point::from(points.iter().map(|p| p.coords).sum::<Vector>() / points.len() as Real);
        let xyz = points
            .iter()
            .flat_map(|p| (p - centroid).iter().map(|v| *v as f32).collect::<Vec<_>>())
            .collect();
        let normals_f32 = normals
            .iter()
            .flat_map(|v| v.iter().map(|x| *x as f32).collect::<Vec<_>>())
            .collect();
        let indices = indexing::compute(&points, config)?;
        Ok(Self {
            points,
            normals,
            source,
            centroid,
            xyz,
            normals_f32,
            indices,
        })
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::PointCloud;
    use crate::cloud::index::PointIndex;
    use crate::rng::SplitMix64;

    fn objects(count: usize, samples: usize) -> ObjectCloud {
        let mut rng = SplitMix64::new(4);
        let points: Vec<Point> = (0..count)
            .map(|_| Point::new(rng.uniform(), rng.uniform(), 1.0 + rng.uniform()) * 0.1)
            .collect();
        let normals = vec![Vector::new(0.0, 0.0, -1.0); count];
        let index = PointIndex::new(&points).unwrap();
        let samples = crate::cloud::fps::farthest_point_sampling(&points, samples, 0).unwrap();
        ObjectCloud {
            cloud: PointCloud::new(points)
                .unwrap()
                .with_normals(normals)
                .unwrap(),
            index,
            samples,
        }
    }

    #[test]
    fn input_is_centered_and_padded_cyclically() {
        let o = objects(100, 100);
        let input = NetworkInput::new(&o, 128, &IndexingConfig::default()).unwrap();
        assert_eq!(input.len(), 128);
        assert_eq!(input.source[100], o.samples[0]);
        assert_eq!(input.source[..100], o.samples[..]);
        let mean: Vec<f32> = (0..3)
            .map(|k| input.xyz.iter().skip(k).step_by(3).sum::<f32>() / 128.0)
            .collect();
        assert!(mean.iter().all(|m| m.abs() < 1e-6), "{mean:?}");
        assert_eq!(input.normals_f32[2], -1.0);
        assert_eq!(input.indices.sa1_idx.len(), 64 * 16);
        assert!(NetworkInput::new(&o, 8, &IndexingConfig::default()).is_err());
    }
}
