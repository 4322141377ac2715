//! PPF model description (Drost, Ulrich, Navab, Ilic, "Model Globally, Match Locally", CVPR 2010;
//! the paper's Stage 1, pseudocode lines 1–6): the model is subsampled, and every ordered pair of
//! sampled points is stored in a hash table under its quantized feature (eq. 2.8), together with
//! its reference point and its angle α_m about the reference normal. Built once per model and
//! shared read-only (`Send + Sync`) between requests.

use std::collections::HashMap;

use super::feature::{Feature, Quantizer, local_frame, pair_angle};
use super::sampling::{OrientedPoints, bounding_diagonal, voxel_subsample};
use crate::cloud::PointCloud;
use crate::error::{Error, Result};
use crate::math::{Point, Pose, Real};

/// Input model clouds larger than this are refused: the server caches models, and a model that
/// large is a mistake (a scene sent as a model); subsampling would make it fit anyway.
pub const MAX_MODEL_POINTS: usize = 1_000_000;
/// Sampled model points at most. The table holds n·(n−1) entries of 8 bytes (16 more each
/// while they are sorted during the build): 2000 points are 32 MB (96 MB peak). With the
/// default τ_d = 0.05 the test box has 668 samples and the lever 334; more than 2000 means a
/// long thin model or a too small `sampling_step`.
pub const MAX_SAMPLED_MODEL_POINTS: usize = 2000;
/// Fewest sampled model points: below this the votes cannot single out a pose.
pub const MIN_SAMPLED_MODEL_POINTS: usize = 8;

/// How a model is described.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PpfConfig {
    /// Sampling distance and distance quantization step relative to the model diameter: Drost's
    /// τ_d, 0.05 in his experiments (§4). Smaller is more precise and quadratically slower.
    pub sampling_step: Real,
    /// Number of angle bins over a full turn: Drost's n_angle = 30, i.e. 12° steps. The same
    /// step quantizes the three feature angles (over [0, π]: 15 bins) and the vote angle α.
    pub angle_bins: u32,
    /// Feature bins holding more than this share of all model pairs are not voted through.
    /// Such bins are the coplanar pairs of flat faces: they fit every plane of the scene, so
    /// they say little about the pose (Birdal & Ilic 2015 down-weight votes by bin frequency for
    /// this reason) and they dominate the cost: a wall behind a box made 4·10⁹ votes, 6 s.
    /// 1.0 disables the cap.
    pub max_bin_share: Real,
}

impl Default for PpfConfig {
    fn default() -> Self {
        Self {
            sampling_step: 0.05,
            angle_bins: 30,
            max_bin_share: 0.005,
        }
    }
}

/// One entry of the table: the model reference point and α_m of the pair (Drost §3.3).
/// α_m is stored as f32: its ~1e-7 rad resolution is 10⁶ times finer than the 12° vote bin, and
/// it halves the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Entry {
    pub reference: u32,
    pub alpha: f32,
}

/// A model ready for matching.
#[derive(Debug, Clone)]
pub struct PpfModel {
    pub(crate) sampled: OrientedPoints,
    /// Local frame T_g of each sampled point (Drost §3.3).
    pub(crate) frames: Vec<Pose>,
    pub(crate) quantizer: Quantizer,
    pub(crate) angle_bins: u32,
    diameter: Real,
    centroid: Point,
    /// key -> range of `entries`.
    table: HashMap<u64, (u32, u32)>,
    entries: Vec<Entry>,
    /// Bins longer than this are skipped by [`Self::lookup`] (see [`PpfConfig::max_bin_share`]).
    max_bin_len: u32,
}

impl PpfModel {
    /// Subsamples `cloud` (which must carry normals) and builds the feature table.
    pub fn build(cloud: &PointCloud, config: &PpfConfig) -> Result<Self> {
        if cloud.len() > MAX_MODEL_POINTS {
            return Err(Error::TooManyPoints {
                what: "the registration model",
                count: cloud.len(),
                limit: MAX_MODEL_POINTS,
            });
        }
        if !(config.sampling_step.is_finite() && config.sampling_step > 0.0) {
            return Err(Error::invalid(
                "ppf.sampling_step",
                format!("must be positive, got {}", config.sampling_step),
            ));
        }
        if !(config.max_bin_share > 0.0 && config.max_bin_share <= 1.0) {
            return Err(Error::invalid(
                "ppf.max_bin_share",
                format!("must be in (0, 1], got {}", config.max_bin_share),
            ));
        }
        if !(4..=180).contains(&config.angle_bins) {
            return Err(Error::invalid(
                "ppf.angle_bins",
                format!("must be in 4..=180, got {}", config.angle_bins),
            ));
        }
        let normals = cloud.normals().ok_or_else(|| {
            Error::invalid(
                "model_cloud",
                "the registration model needs normals (PPF features use them)",
            )
        })?;
        let diameter = bounding_diagonal(cloud.points());
        if diameter.is_nan() || diameter <= 1e-9 {
            return Err(Error::invalid(
                "model_cloud",
                format!("the model has no extent (diameter {diameter} m)"),
            ));
        }
        let step = config.sampling_step * diameter;
        let sampled = voxel_subsample(cloud.points(), normals, step);
        if sampled.len() < MIN_SAMPLED_MODEL_POINTS {
            return Err(Error::invalid(
                "model_cloud",
                format!(
                    "the model has {} points after subsampling at {step:.4} m ({} input points), \
                     fewer than {MIN_SAMPLED_MODEL_POINTS}",
                    sampled.len(),
                    cloud.len()
                ),
            ));
        }
        if sampled.len() > MAX_SAMPLED_MODEL_POINTS {
            return Err(Error::TooManyPoints {
                what: "the subsampled registration model",
                count: sampled.len(),
                limit: MAX_SAMPLED_MODEL_POINTS,
            });
        }
        let quantizer = Quantizer {
            distance_step: step,
            angle_step: std::f64::consts::TAU / config.angle_bins as Real,
        };
        let frames: Vec<Pose> = sampled
            .points
            .iter()
            .zip(&sampled.normals)
            .map(|(p, n)| local_frame(p, n))
            .collect();
        let n = sampled.len();
        let mut keyed: Vec<(u64, Entry)> = Vec::with_capacity(n * (n - 1));
        let mut keys = Vec::with_capacity(1);
        for (r, frame) in frames.iter().enumerate() {
            let (pr, nr) = (&sampled.points[r], &sampled.normals[r]);
            for i in 0..n {
                if i == r {
                    continue;
                }
                let Some(f) = Feature::new(pr, nr, &sampled.points[i], &sampled.normals[i]) else {
                    continue;
                };
                quantizer.keys(&f, false, &mut keys);
                let alpha = pair_angle(frame, &sampled.points[i]) as f32;
                keyed.push((
                    keys[0],
                    Entry {
                        reference: r as u32,
                        alpha,
                    },
                ));
            }
        }
        keyed.sort_unstable_by_key(|(k, e)| (*k, e.reference));
        let mut table = HashMap::new();
        let mut entries = Vec::with_capacity(keyed.len());
        let mut start = 0usize;
        while start < keyed.len() {
            let key = keyed[start].0;
            let mut end = start;
            while end < keyed.len() && keyed[end].0 == key {
                entries.push(keyed[end].1);
                end += 1;
            }
            table.insert(key, (start as u32, (end - start) as u32));
            start = end;
        }
        let centroid = Point::from(
            sampled
                .points
                .iter()
                .map(|p| p.coords)
                .sum::<crate::math::Vector>()
                / n as Real,
        );
        Ok(Self {
            sampled,
            frames,
            quantizer,
            angle_bins: config.angle_bins,
            diameter,
            centroid,
            max_bin_len: (config.max_bin_share * entries.len() as Real).ceil() as u32,
            table,
            entries,
        })
    }

    /// The model pairs stored under `key`; empty when none, or (when `capped`) when the bin is
    /// one of the over-full ones skipped in voting.
    pub(crate) fn lookup(&self, key: u64, capped: bool) -> &[Entry] {
        match self.table.get(&key) {
            Some(&(start, len)) if !capped || len <= self.max_bin_len => {
                &self.entries[start as usize..(start + len) as usize]
            }
            _ => &[],
        }
    }

    /// Bounding-box diagonal of the input model (an upper bound of its diameter), m.
    pub fn diameter(&self) -> Real {
        self.diameter
    }

    /// Sampling distance = distance quantization step, m.
    pub fn sampling_distance(&self) -> Real {
        self.quantizer.distance_step
    }

    pub fn sampled_len(&self) -> usize {
        self.sampled.len()
    }

    pub fn sampled_points(&self) -> &[Point] {
        &self.sampled.points
    }

    pub fn sampled_normals(&self) -> &[crate::math::Vector] {
        &self.sampled.normals
    }

    /// Centroid of the sampled model points (used to compare poses in clustering).
    pub fn centroid(&self) -> Point {
        self.centroid
    }

    /// Number of stored pairs.
    pub fn pair_count(&self) -> usize {
        self.entries.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;
    use crate::testing;

    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn model_is_send_sync_and_stores_every_ordered_pair() {
        assert_send_sync::<PpfModel>();
        let cloud = testing::box_cloud([0.1, 0.07, 0.05], 2000, 1);
        let uncapped = PpfConfig {
            max_bin_share: 1.0,
            ..PpfConfig::default()
        };
        let model = PpfModel::build(&cloud, &uncapped).unwrap();
        let n = model.sampled_len();
        assert!(
            n >= MIN_SAMPLED_MODEL_POINTS && n < cloud.len(),
            "{n} samples"
        );
        assert_eq!(model.pair_count(), n * (n - 1));
        // Oracle: every pair is found under its own key with its own α.
        let q = model.quantizer;
        let (p, nn) = (&model.sampled.points, &model.sampled.normals);
        for (r, i) in [(0, 1), (3, n - 1), (n / 2, 7)] {
            let f = Feature::new(&p[r], &nn[r], &p[i], &nn[i]).unwrap();
            let alpha = pair_angle(&model.frames[r], &p[i]) as f32;
            let found = model.lookup(Quantizer::key(q.bins(&f)), true);
            assert!(found.contains(&Entry {
                reference: r as u32,
                alpha
            }));
        }
    }

    #[test]
    fn refuses_bad_models_with_the_numbers() {
        let no_normals = PointCloud::new(vec![Point::origin(), Point::new(1.0, 0.0, 0.0)]).unwrap();
        let err = PpfModel::build(&no_normals, &PpfConfig::default()).unwrap_err();
        assert!(err.to_string().contains("normals"), "{err}");
        let tiny = PointCloud::new(vec![Point::origin(), Point::new(0.1, 0.0, 0.0)])
            .unwrap()
            .with_normals(vec![Vector::z(), Vector::z()])
            .unwrap();
        let err = PpfModel::build(&tiny, &PpfConfig::default()).unwrap_err();
        assert!(err.to_string().contains("fewer than 8"), "{err}");
        let cloud = testing::box_cloud([0.1, 0.07, 0.05], 20000, 2);
        let fine = PpfConfig {
            sampling_step: 0.005,
            ..PpfConfig::default()
        };
        assert!(matches!(
            PpfModel::build(&cloud, &fine),
            Err(Error::TooManyPoints { .. })
        ));
    }
}
