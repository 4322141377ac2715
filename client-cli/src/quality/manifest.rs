//! The benchmark set's files as the runner reads them (`graspd-benchmark/1`, written by
//! `sim/examples/make_benchmark_set.rs`): the manifest, and per scene its scene file, its
//! ground truth and its depth PNGs.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Deserialize;
use serde_json::Value;

pub const FORMAT: &str = "graspd-benchmark/1";

#[derive(Debug, Deserialize)]
pub struct Manifest {
    pub format: String,
    pub name: String,
    pub entries: Vec<Entry>,
}

/// One render of one scene: what `/plan` gets and what `/evaluate` scores against.
#[derive(Debug, Clone, Deserialize)]
pub struct Entry {
    pub id: String,
    pub scene_id: String,
    /// `ycb`, `procedural` or `occlusion`.
    pub group: String,
    pub scene: String,
    pub ground_truth: String,
    pub objects: usize,
    /// `normal`, `low_light` or `high_light`.
    pub noise: String,
    pub depth: DepthEntry,
    pub camera_to_base: Vec<f64>,
    #[serde(default)]
    pub occlusion: Option<Occlusion>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct DepthEntry {
    pub file: String,
    pub intrinsics: Intrinsics,
    pub depth_scale: f64,
}

#[derive(Debug, Clone, Copy, Deserialize)]
pub struct Intrinsics {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}

#[derive(Debug, Clone, Copy, Deserialize)]
pub struct Occlusion {
    /// The asked share of the target's visible pixels hidden.
    pub level: f64,
    /// The share the render achieved.
    pub achieved: f64,
}

/// The set on disk: the manifest and the files it names, read once each.
#[derive(Debug)]
pub struct BenchmarkSet {
    pub dir: PathBuf,
    pub manifest: Manifest,
    json_cache: HashMap<String, Value>,
}

impl BenchmarkSet {
    pub fn open(dir: &Path) -> Result<Self> {
        let path = dir.join("manifest.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let manifest: Manifest = serde_json::from_str(&text)
            .with_context(|| format!("{} is not a benchmark manifest", path.display()))?;
        if manifest.format != FORMAT {
            bail!(
                "{}: format `{}`, expected `{FORMAT}`",
                path.display(),
                manifest.format
            );
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            manifest,
            json_cache: HashMap::new(),
        })
    }

    /// A JSON file of the set (scene or ground truth), parsed once.
    pub fn json(&mut self, name: &str) -> Result<&Value> {
        if !self.json_cache.contains_key(name) {
            let path = self.dir.join(name);
            let bytes =
                std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
            let value: Value = serde_json::from_slice(&bytes)
                .with_context(|| format!("{} is not JSON", path.display()))?;
            self.json_cache.insert(name.to_owned(), value);
        }
        Ok(&self.json_cache[name])
    }

    pub fn bytes(&self, name: &str) -> Result<Vec<u8>> {
        let path = self.dir.join(name);
        std::fs::read(&path).with_context(|| format!("reading {}", path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::scene_from;

    /// The committed set is whole: every file an entry names exists, every scene file becomes
    /// an `/evaluate` scene, and the ground truth holds the count the manifest states.
    #[test]
    fn the_committed_set_is_complete_and_readable() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../benchmarks/quality-v1");
        let mut set = BenchmarkSet::open(&dir).unwrap();
        let entries = set.manifest.entries.clone();
        assert!(entries.len() >= 60, "{} renders", entries.len());
        for group in ["ycb", "procedural", "occlusion"] {
            assert!(
                entries.iter().any(|e| e.group == group),
                "no {group} render"
            );
        }
        for e in &entries {
            let png = set.bytes(&e.depth.file).unwrap();
            assert_eq!(&png[1..4], b"PNG", "{}", e.depth.file);
            assert_eq!(e.camera_to_base.len(), 16, "{}", e.id);
            let scene = scene_from(set.json(&e.scene).unwrap()).unwrap();
            assert!(scene.objects.len() >= e.objects, "{}", e.id);
            let gt = set.json(&e.ground_truth).unwrap()["grasps"]
                .as_array()
                .map_or(0, Vec::len);
            let stated = set.json(&e.ground_truth).unwrap()["objects"]
                .as_object()
                .unwrap()
                .values()
                .map(|o| o["kept"].as_u64().unwrap() as usize)
                .sum::<usize>();
            assert_eq!(gt, stated, "{}", e.ground_truth);
        }
    }
}
