//! Training-data shards (models/NETWORK_CONTRACT.md, "Training data shards"): a directory of
//! `.npy` files holding M samples, plus `meta.json`. A shard is written to a hidden temporary
//! directory and renamed into place, so a reader never sees a half-written shard.

use std::path::{Path, PathBuf};

use grasp_core::error::{Error, Result};
use grasp_core::network::input::NetworkInput;
use grasp_core::network::npy;

use crate::training::labels::PointLabels;

/// One training sample: the network input and its labels.
#[derive(Debug, Clone)]
pub struct TrainingSample {
    pub input: NetworkInput,
    pub labels: PointLabels,
    /// The scene seed and view it came from (for meta.json).
    pub scene_seed: u64,
    pub view: usize,
}

/// Accumulates samples of one shape (N, S1, S2, K1, K2, G) and writes them as a shard.
#[derive(Debug, Default)]
pub struct ShardBuffer {
    samples: Vec<TrainingSample>,
}

fn to_i32(v: &[u32]) -> Vec<i32> {
    // Indices are < 2^16 (indexing::MAX_POINTS), far inside i32.
    v.iter().map(|&i| i as i32).collect()
}

impl ShardBuffer {
    pub fn push(&mut self, sample: TrainingSample) -> Result<()> {
        if let Some(first) = self.samples.first() {
            let a = &first.input.indices;
            let b = &sample.input.indices;
            if (a.n, a.k1, a.k2, first.labels.g) != (b.n, b.k1, b.k2, sample.labels.g) {
                return Err(Error::invalid(
                    "training sample",
                    "every sample of a shard must have the same N, K1, K2 and G",
                ));
            }
        }
        self.samples.push(sample);
        Ok(())
    }

    pub fn len(&self) -> usize {
        self.samples.len()
    }

    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Seeds and views of the buffered samples, in order.
    pub fn origins(&self) -> Vec<(u64, usize)> {
        self.samples
            .iter()
            .map(|s| (s.scene_seed, s.view))
            .collect()
    }

    /// Writes the buffered samples as `dir` (which must not exist) with `meta` as meta.json, and
    /// empties the buffer. Returns the number of samples written.
    pub fn write(&mut self, dir: &Path, meta: &serde_json::Value) -> Result<usize> {
        let Some(first) = self.samples.first() else {
            return Ok(0);
        };
        let ix = &first.input.indices;
        let (m, n, s1, s2, k1, k2, g) = (
            self.samples.len(),
            ix.n,
            ix.s1,
            ix.s2,
            ix.k1,
            ix.k2,
            first.labels.g,
        );
        let name = dir
            .file_name()
            .and_then(|s| s.to_str())
            .ok_or_else(|| Error::invalid("shard directory", dir.display().to_string()))?;
        let tmp: PathBuf = dir.with_file_name(format!(".{name}.tmp"));
        let io = |e: std::io::Error, p: &Path| Error::Internal(format!("{}: {e}", p.display()));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(|e| io(e, &tmp))?;
        }
        std::fs::create_dir_all(&tmp).map_err(|e| io(e, &tmp))?;

        let s = &self.samples;
        let cat_f = |f: &dyn Fn(&TrainingSample) -> &[f32]| -> Vec<f32> {
            s.iter().flat_map(|x| f(x).iter().copied()).collect()
        };
        let cat_i = |f: &dyn Fn(&TrainingSample) -> &[u32]| -> Vec<i32> {
            s.iter().flat_map(|x| to_i32(f(x))).collect()
        };
        let cat_u = |f: &dyn Fn(&TrainingSample) -> &[u8]| -> Vec<u8> {
            s.iter().flat_map(|x| f(x).iter().copied()).collect()
        };
        let put_f =
            |file: &str, shape: &[usize], data: Vec<f32>| npy::write(&tmp.join(file), shape, &data);
        put_f("xyz.npy", &[m, n, 3], cat_f(&|x| &x.input.xyz))?;
        put_f("normals.npy", &[m, n, 3], cat_f(&|x| &x.input.normals_f32))?;
        put_f("fp2_w.npy", &[m, s1, 3], cat_f(&|x| &x.input.indices.fp2_w))?;
        put_f("fp1_w.npy", &[m, n, 3], cat_f(&|x| &x.input.indices.fp1_w))?;
        put_f("label_base.npy", &[m, n, g, 3], cat_f(&|x| &x.labels.base))?;
        put_f("label_quat.npy", &[m, n, g, 4], cat_f(&|x| &x.labels.quat))?;
        put_f("label_width.npy", &[m, n, g], cat_f(&|x| &x.labels.width))?;
        let put_i =
            |file: &str, shape: &[usize], data: Vec<i32>| npy::write(&tmp.join(file), shape, &data);
        put_i(
            "sa1_idx.npy",
            &[m, s1, k1],
            cat_i(&|x| &x.input.indices.sa1_idx),
        )?;
        put_i(
            "sa2_idx.npy",
            &[m, s2, k2],
            cat_i(&|x| &x.input.indices.sa2_idx),
        )?;
        put_i(
            "fp2_idx.npy",
            &[m, s1, 3],
            cat_i(&|x| &x.input.indices.fp2_idx),
        )?;
        put_i(
            "fp1_idx.npy",
            &[m, n, 3],
            cat_i(&|x| &x.input.indices.fp1_idx),
        )?;
        let put_u =
            |file: &str, shape: &[usize], data: Vec<u8>| npy::write(&tmp.join(file), shape, &data);
        put_u("label_score.npy", &[m, n], cat_u(&|x| &x.labels.score))?;
        put_u("label_count.npy", &[m, n], cat_u(&|x| &x.labels.count))?;
        let meta_path = tmp.join("meta.json");
        let text = serde_json::to_string_pretty(meta)
            .map_err(|e| Error::Internal(format!("meta.json: {e}")))?;
        std::fs::write(&meta_path, text).map_err(|e| io(e, &meta_path))?;
        std::fs::rename(&tmp, dir).map_err(|e| io(e, dir))?;
        self.samples.clear();
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::cloud::PointCloud;
    use grasp_core::cloud::index::PointIndex;
    use grasp_core::math::{Point, Vector};
    use grasp_core::network::indexing::IndexingConfig;
    use grasp_core::pipeline::ObjectCloud;
    use grasp_core::rng::SplitMix64;

    fn sample(seed: u64) -> TrainingSample {
        let mut rng = SplitMix64::new(seed);
        let points: Vec<Point> = (0..80)
            .map(|_| Point::new(rng.uniform(), rng.uniform(), 1.0) * 0.1)
            .collect();
        let objects = ObjectCloud {
            index: PointIndex::new(&points).unwrap(),
            samples: grasp_core::cloud::fps::farthest_point_sampling(&points, 64, 0).unwrap(),
            cloud: PointCloud::new(points)
                .unwrap()
                .with_normals(vec![Vector::z(); 80])
                .unwrap(),
        };
        let input = NetworkInput::new(&objects, 64, &IndexingConfig::default()).unwrap();
        let labels = PointLabels {
            g: 4,
            score: vec![1; 64],
            count: vec![2; 64],
            base: vec![0.5; 64 * 4 * 3],
            quat: vec![1.0; 64 * 4 * 4],
            width: vec![0.04; 64 * 4],
        };
        TrainingSample {
            input,
            labels,
            scene_seed: seed,
            view: 0,
        }
    }

    #[test]
    fn a_shard_round_trips_through_npy() {
        let root = std::env::temp_dir().join(format!("graspd-shard-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&root).unwrap();
        let mut buf = ShardBuffer::default();
        let (a, b) = (sample(1), sample(2));
        buf.push(a.clone()).unwrap();
        buf.push(b.clone()).unwrap();
        let dir = root.join("shard_00000");
        let meta = serde_json::json!({"contract_version": 2});
        assert_eq!(buf.write(&dir, &meta).unwrap(), 2);
        assert!(buf.is_empty());
        let read = |f: &str| std::fs::read(dir.join(f)).unwrap();
        let (shape, xyz) = npy::decode::<f32>(&read("xyz.npy")).unwrap();
        assert_eq!(shape, vec![2, 64, 3]);
        assert_eq!(xyz[..192], a.input.xyz[..]);
        assert_eq!(xyz[192..], b.input.xyz[..]);
        let (shape, sa1) = npy::decode::<i32>(&read("sa1_idx.npy")).unwrap();
        assert_eq!(shape, vec![2, 32, 16]);
        assert_eq!(sa1[512..], to_i32(&b.input.indices.sa1_idx)[..]);
        let (shape, _) = npy::decode::<f32>(&read("label_quat.npy")).unwrap();
        assert_eq!(shape, vec![2, 64, 4, 4]);
        let (_, count) = npy::decode::<u8>(&read("label_count.npy")).unwrap();
        assert!(count.iter().all(|c| *c == 2));
        assert!(read("meta.json").starts_with(b"{"));
        assert!(!root.join(".shard_00000.tmp").exists());
        std::fs::remove_dir_all(&root).unwrap();
    }
}
