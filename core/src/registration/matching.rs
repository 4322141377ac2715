//! PPF matching (Drost et al. 2010 §3.3–3.4; the paper's Stage 1, pseudocode lines 7–12): every
//! k-th sampled scene point is a reference; it is paired with the scene points within the model
//! diameter, each pair's quantized feature (eq. 2.8) is looked up in the model table, and every
//! model pair found votes for (model reference point, α) in a per-reference accumulator. The
//! peaks become pose candidates, which are clustered and scored by eq. 2.9.

use super::cluster::{Candidate, cluster_poses};
use super::feature::{Feature, local_frame, pair_angle, pose_from_vote};
use super::ppf::PpfModel;
use super::sampling::voxel_subsample;
use crate::cloud::PointCloud;
use crate::cloud::index::PointIndex;
use crate::error::{Error, Result};
use crate::math::{Pose, Real, UnitVector};
use crate::rng::SplitMix64;

/// Scene clouds larger than this are refused before any work (the pipeline's decode limits
/// are lower; this guards direct callers).
pub const MAX_SCENE_POINTS: usize = 2_000_000;
/// Fewest scene points accepted: PPF needs pairs, ICP needs 3 correspondences.
pub const MIN_SCENE_POINTS: usize = 3;

/// How a scene is matched against a [`PpfModel`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PpfMatchConfig {
    /// Every `reference_step`-th sampled scene point is a reference point. Drost uses 1/5 of the
    /// scene points (§4: "every fifth"); a reference on the object finds the pose on its own.
    pub reference_step: usize,
    /// Also vote through the nearer neighbor bins of each feature component (see
    /// [`super::feature::Quantizer::keys`]): up to 16 lookups per pair instead of 1. Off by
    /// default: on the test lever and box it changed nothing (10/10 poses within 2° / 5 mm
    /// either way) and tripled the voting time on the box, whose coplanar pairs fill huge bins.
    pub spread_votes: bool,
    /// Accumulator peaks kept per reference point (Drost keeps 1; a few more help when the
    /// object is partly symmetric and the best cell of one reference is a twin pose).
    pub peaks_per_reference: usize,
    /// Two poses join one cluster when the model centroid moves less than this fraction of
    /// the model diameter between them (Drost §3.4 clusters by translation and rotation).
    pub cluster_translation: Real,
    /// ... and their rotations differ by less than this angle (rad): two angle steps (24°).
    pub cluster_rotation: Real,
    /// The matching tolerance coefficient ε of eq. 2.9 (paper Fig. 7b: 0.6), as a fraction of
    /// the sampling distance: see [`super::cluster`] for the score it defines.
    pub epsilon: Real,
    /// How many clusters (most votes first) are scored by eq. 2.9.
    pub rescore: usize,
    /// How many hypotheses are returned, best score first.
    pub top_n: usize,
    /// A known "up" of the object (see [`Upright`]): votes for poses that tip it over are
    /// dropped before clustering.
    pub upright: Option<Upright>,
}

/// The prior that an object stands on a known support plane (a table, the floor under a door):
/// its model axis `model_up` must map within `max_tilt` of the scene's `scene_up` (the table
/// normal). A single view of a nearly symmetric object cannot tell it from its upside-down twin:
/// the twin fits the seen surface as well and its wrong side is the unseen one (on the benchmark's
/// kettle views the flipped pose scored 0.40 against the true pose's 0.38). The support plane can.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Upright {
    pub model_up: UnitVector,
    pub scene_up: UnitVector,
    /// Largest tilt (rad) between the posed `model_up` and `scene_up`.
    pub max_tilt: Real,
}

impl Default for PpfMatchConfig {
    fn default() -> Self {
        Self {
            reference_step: 5,
            spread_votes: false,
            peaks_per_reference: 3,
            cluster_translation: 0.1,
            cluster_rotation: 2.0 * std::f64::consts::TAU / 30.0,
            epsilon: 0.6,
            rescore: 30,
            top_n: 5,
            upright: None,
        }
    }
}

impl PpfMatchConfig {
    pub fn validate(&self) -> Result<()> {
        let positive = |v: Real| v.is_finite() && v > 0.0;
        if self.reference_step == 0 || self.peaks_per_reference == 0 || self.top_n == 0 {
            return Err(Error::invalid(
                "ppf",
                format!(
                    "reference_step ({}), peaks_per_reference ({}) and top_n ({}) must be positive",
                    self.reference_step, self.peaks_per_reference, self.top_n
                ),
            ));
        }
        if !(positive(self.cluster_translation)
            && positive(self.cluster_rotation)
            && positive(self.epsilon))
        {
            return Err(Error::invalid(
                "ppf",
                format!(
                    "cluster_translation ({}), cluster_rotation ({}) and epsilon ({}) must be \
                     positive",
                    self.cluster_translation, self.cluster_rotation, self.epsilon
                ),
            ));
        }
        if let Some(u) = &self.upright
            && !(u.max_tilt.is_finite() && u.max_tilt > 0.0)
        {
            return Err(Error::invalid(
                "ppf upright",
                format!("max_tilt must be positive, got {}", u.max_tilt),
            ));
        }
        Ok(())
    }
}

/// A pose of the model in the scene (maps model coordinates to scene coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseHypothesis {
    pub pose: Pose,
    /// Summed votes of the cluster (Drost §3.4).
    pub votes: u32,
    /// Eq. 2.9: the number of sampled scene points matched by the posed model.
    pub score: usize,
}

/// The scene's sampled oriented points and their index, shared by voting and scoring.
pub(crate) struct SampledScene {
    pub points: Vec<crate::math::Point>,
    pub normals: Vec<crate::math::Vector>,
    pub index: PointIndex,
}

/// Checks the scene and subsamples it at the model's sampling distance (Drost samples model
/// and scene alike).
pub(crate) fn sample_scene(model: &PpfModel, scene: &PointCloud) -> Result<SampledScene> {
    if scene.len() > MAX_SCENE_POINTS {
        return Err(Error::TooManyPoints {
            what: "the registration scene",
            count: scene.len(),
            limit: MAX_SCENE_POINTS,
        });
    }
    if scene.len() < MIN_SCENE_POINTS {
        return Err(Error::invalid(
            "cloud",
            format!(
                "the registration scene has {} points, fewer than {MIN_SCENE_POINTS}",
                scene.len()
            ),
        ));
    }
    let normals = scene.normals().ok_or_else(|| {
        Error::invalid(
            "cloud",
            "the registration scene needs normals (PPF features use them)",
        )
    })?;
    let sampled = voxel_subsample(scene.points(), normals, model.sampling_distance());
    let index = PointIndex::new(&sampled.points)
        .ok_or_else(|| Error::Internal("subsampling emptied a non-empty scene".into()))?;
    Ok(SampledScene {
        points: sampled.points,
        normals: sampled.normals,
        index,
    })
}

/// PPF matching: the `config.top_n` best clustered poses, best first; empty when no pair of the
/// scene matched the model at all. Errors for a scene without normals or of a refused size.
pub fn match_scene(
    model: &PpfModel,
    scene: &PointCloud,
    config: &PpfMatchConfig,
    rng: &mut SplitMix64,
) -> Result<Vec<PoseHypothesis>> {
    config.validate()?;
    let sampled = sample_scene(model, scene)?;
    let mut candidates = vote(model, &sampled, config, true, rng);
    if candidates.is_empty() {
        // Every scene pair fell into an over-full bin (a view of nothing but one face of a
        // door leaf, say): vote through them rather than return nothing. Slow, but only here.
        candidates = vote(model, &sampled, config, false, rng);
    }
    Ok(cluster_poses(model, &sampled, candidates, config))
}

/// Voting (pseudocode lines 8–11) and peak extraction (line 12) for every reference point.
fn vote(
    model: &PpfModel,
    scene: &SampledScene,
    config: &PpfMatchConfig,
    capped: bool,
    rng: &mut SplitMix64,
) -> Vec<Candidate> {
    let bins = model.angle_bins as usize;
    let step = model.quantizer.angle_step;
    let inverse_step = 1.0 / step;
    let mut accumulator = vec![0u32; model.sampled_len() * bins];
    let mut keys = Vec::with_capacity(16);
    let mut candidates = Vec::new();
    let mut peaks: Vec<(u32, usize)> = Vec::with_capacity(config.peaks_per_reference + 1);
    let first = rng.below(config.reference_step.min(scene.points.len()));
    for r in (first..scene.points.len()).step_by(config.reference_step) {
        let (sr, nr) = (&scene.points[r], &scene.normals[r]);
        let frame = local_frame(sr, nr);
        accumulator.fill(0);
        for neighbor in scene.index.within(sr, model.diameter()) {
            let i = neighbor.index;
            if i == r {
                continue;
            }
            let Some(f) = Feature::new(sr, nr, &scene.points[i], &scene.normals[i]) else {
                continue;
            };
            // α = α_s − α_m ∈ (−2π, 2π) and its bin over [−π, π): shifted by a full turn to stay
            // positive, floored by the cast and wrapped by subtraction. This is the innermost
            // loop of the whole registration (tens of millions of votes on boxy models), so
            // no division and no `rem_euclid` here.
            let shifted =
                (pair_angle(&frame, &scene.points[i]) + 3.0 * std::f64::consts::PI) * inverse_step;
            model.quantizer.keys(&f, config.spread_votes, &mut keys);
            for &key in &keys {
                for entry in model.lookup(key, capped) {
                    let mut bin = (shifted - entry.alpha as Real * inverse_step) as usize;
                    while bin >= bins {
                        bin -= bins;
                    }
                    accumulator[entry.reference as usize * bins + bin] += 1;
                }
            }
        }
        top_cells(&accumulator, config.peaks_per_reference, &mut peaks);
        for &(votes, cell) in &peaks {
            let (reference, bin) = (cell / bins, cell % bins);
            let alpha = -std::f64::consts::PI + (bin as Real + 0.5) * step;
            let pose = pose_from_vote(&model.frames[reference], &frame, alpha);
            if let Some(u) = &config.upright
                && (pose.rotation * u.model_up).dot(&u.scene_up) < u.max_tilt.cos()
            {
                continue;
            }
            candidates.push(Candidate { pose, votes });
        }
    }
    candidates
}

/// The `k` cells with the most votes (> 0), most first; ties keep the lower cell index.
fn top_cells(accumulator: &[u32], k: usize, out: &mut Vec<(u32, usize)>) {
    out.clear();
    for (cell, &votes) in accumulator.iter().enumerate() {
        if votes == 0 || (out.len() == k && votes <= out[k - 1].0) {
            continue;
        }
        let at = out.partition_point(|&(v, _)| v >= votes);
        out.insert(at, (votes, cell));
        out.truncate(k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_cells_matches_a_sort() {
        let mut rng = SplitMix64::new(4);
        let acc: Vec<u32> = (0..500).map(|_| rng.below(40) as u32).collect();
        let mut got = Vec::new();
        top_cells(&acc, 5, &mut got);
        let mut want: Vec<(u32, usize)> = acc
            .iter()
            .enumerate()
            .filter(|(_, v)| **v > 0)
            .map(|(i, v)| (*v, i))
            .collect();
        want.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
        want.truncate(5);
        assert_eq!(got, want);
        top_cells(&[0, 0, 0], 3, &mut got);
        assert!(got.is_empty());
    }
}
