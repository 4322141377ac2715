//! Precision–recall curves over a pooled set of scenes (the task benchmark's Fig. 9): the score
//! threshold sweeps the returned grasps of every scene at once; at each threshold, precision is
//! the share of the grasps scoring at least that much which succeed, and recall the share of all
//! scenes' ground-truth grasps covered by such a successful grasp ([`metrics::covers`]: the same
//! object, within 2 cm and 30°, symmetry-aware, the coverage rule of DESIGN.md §7).
//!
//! Summaries follow PASCAL VOC (Everingham et al., IJCV 2010, §4.2): the interpolated precision
//! at recall r is the largest precision at any threshold reaching recall ≥ r, and AP is the area
//! under that interpolated curve, Σ (r_i − r_{i−1}) · p_interp(r_i) over the curve's points.

use grasp_core::eval::ground_truth::GroundTruthGrasp;
use grasp_core::eval::metrics::{self, MetricsConfig};
use grasp_core::grasp::Grasp;
use grasp_core::math::Real;
use grasp_core::scene::Label;

/// One scene's returned grasps reduced to what the curve needs.
#[derive(Debug, Clone, PartialEq)]
pub struct ScoredScene {
    /// (score, success) per returned grasp.
    pub grasps: Vec<(Real, bool)>,
    /// Per ground-truth grasp, the highest score of a successful returned grasp covering it.
    pub covered_at: Vec<Option<Real>>,
}

/// NaN scores rank last, as in [`metrics::rank`].
fn key(score: Real) -> Real {
    if score.is_nan() {
        Real::NEG_INFINITY
    } else {
        score
    }
}

impl ScoredScene {
    /// `success[i]` and `object[i]` (the object grasped, when known) belong to `grasps[i]`.
    pub fn new(
        grasps: &[Grasp],
        success: &[bool],
        object: &[Option<Label>],
        ground_truth: &[GroundTruthGrasp],
        config: &MetricsConfig,
    ) -> Self {
        let covered_at = ground_truth
            .iter()
            .map(|gt| {
                grasps
                    .iter()
                    .zip(success.iter().zip(object))
                    .filter(|(g, (s, o))| **s && metrics::covers(config, g, **o, gt))
                    .map(|(g, _)| key(g.score))
                    .reduce(Real::max)
            })
            .collect();
        Self {
            grasps: grasps
                .iter()
                .zip(success)
                .map(|(g, s)| (key(g.score), *s))
                .collect(),
            covered_at,
        }
    }
}

/// The curve at one threshold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrPoint {
    pub threshold: Real,
    /// Grasps scoring ≥ the threshold, and the successful ones among them.
    pub returned: usize,
    pub successes: usize,
    pub precision: Real,
    /// 0 when the scenes have no ground truth.
    pub recall: Real,
}

/// The pooled curve: one point per distinct score, thresholds descending.
#[derive(Debug, Clone, PartialEq)]
pub struct PrCurve {
    pub points: Vec<PrPoint>,
    /// Ground-truth grasps over all scenes (the recall denominator).
    pub ground_truth: usize,
}

impl PrCurve {
    pub fn new(scenes: &[ScoredScene]) -> Self {
        let mut grasps: Vec<(Real, bool)> = scenes
            .iter()
            .flat_map(|s| s.grasps.iter().copied())
            .collect();
        grasps.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut covers: Vec<Real> = scenes
            .iter()
            .flat_map(|s| s.covered_at.iter().flatten().copied())
            .collect();
        covers.sort_by(|a, b| b.total_cmp(a));
        let ground_truth: usize = scenes.iter().map(|s| s.covered_at.len()).sum();
        let mut points = Vec::new();
        let (mut returned, mut successes, mut covered) = (0, 0, 0);
        let mut i = 0;
        while i < grasps.len() {
            let threshold = grasps[i].0;
            while i < grasps.len() && grasps[i].0 == threshold {
                returned += 1;
                successes += usize::from(grasps[i].1);
                i += 1;
            }
            while covered < covers.len() && covers[covered] >= threshold {
                covered += 1;
            }
            points.push(PrPoint {
                threshold,
                returned,
                successes,
                precision: successes as Real / returned as Real,
                recall: if ground_truth == 0 {
                    0.0
                } else {
                    covered as Real / ground_truth as Real
                },
            });
        }
        Self {
            points,
            ground_truth,
        }
    }

    /// The recall of the whole returned lists.
    pub fn max_recall(&self) -> Real {
        self.points.last().map_or(0.0, |p| p.recall)
    }

    /// The interpolated precision at `recall`: the best precision of any threshold reaching
    /// it; `None` when no threshold does (or there is no ground truth).
    pub fn precision_at_recall(&self, recall: Real) -> Option<Real> {
        if self.ground_truth == 0 {
            return None;
        }
        self.points
            .iter()
            .filter(|p| p.recall >= recall)
            .map(|p| p.precision)
            .reduce(Real::max)
    }

    /// Area under the interpolated curve (VOC AP); 0 without ground truth.
    pub fn ap(&self) -> Real {
        let mut area = 0.0;
        let mut previous = 0.0;
        for (i, p) in self.points.iter().enumerate() {
            if p.recall > previous {
                let best = self.points[i..]
                    .iter()
                    .map(|q| q.precision)
                    .fold(0.0, Real::max);
                area += (p.recall - previous) * best;
                previous = p.recall;
            }
        }
        area
    }

    /// (recall, precision) at the thresholds where recall grows, with the first point: the
    /// vertices of the curve's plot.
    pub fn vertices(&self) -> Vec<(Real, Real)> {
        let mut out: Vec<(Real, Real)> = Vec::new();
        let mut previous = Real::NEG_INFINITY;
        for p in &self.points {
            if p.recall > previous {
                out.push((p.recall, p.precision));
                previous = p.recall;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::math::{Pose, Rotation, Vector};

    fn grasp(x: Real, score: Real) -> Grasp {
        Grasp {
            pose: Pose::translation(x, 0.0, 0.0),
            width: 0.03,
            score,
        }
    }

    fn gt(x: Real) -> GroundTruthGrasp {
        GroundTruthGrasp {
            grasp: grasp(x, 1.0),
            object_label: 1,
            quality_mu: 0.4,
        }
    }

    #[test]
    fn the_curve_counts_by_threshold_and_covers_by_the_metrics_rule() {
        let config = MetricsConfig::default();
        // Ground truth at x = 0, 0.1, 0.2, 0.3. The best grasp covers x = 0, a failed one lies
        // on x = 0.1, a weaker success covers 0.2, a success on another object lies on 0.3.
        let truth = [gt(0.0), gt(0.1), gt(0.2), gt(0.3)];
        let grasps = [
            grasp(0.005, 0.9),
            grasp(0.1, 0.8),
            grasp(0.21, 0.5),
            grasp(0.3, 0.4),
        ];
        let scene = ScoredScene::new(
            &grasps,
            &[true, false, true, true],
            &[Some(1), Some(1), Some(1), Some(2)],
            &truth,
            &config,
        );
        assert_eq!(scene.covered_at, vec![Some(0.9), None, Some(0.5), None]);
        let curve = PrCurve::new(&[scene]);
        let pr: Vec<(Real, Real)> = curve
            .points
            .iter()
            .map(|p| (p.precision, p.recall))
            .collect();
        assert_eq!(
            pr,
            vec![(1.0, 0.25), (0.5, 0.25), (2.0 / 3.0, 0.5), (0.75, 0.5)]
        );
        assert_eq!(curve.max_recall(), 0.5);
        // Interpolated: the best precision at recall ≥ 0.5 is 0.75, at ≥ 0.25 it is 1.
        assert_eq!(curve.precision_at_recall(0.5), Some(0.75));
        assert_eq!(curve.precision_at_recall(0.2), Some(1.0));
        assert_eq!(curve.precision_at_recall(0.6), None);
        assert!((curve.ap() - (0.25 * 1.0 + 0.25 * 0.75)).abs() < 1e-12);
        assert_eq!(curve.vertices(), vec![(0.25, 1.0), (0.5, 2.0 / 3.0)]);
    }

    #[test]
    fn scenes_pool_and_a_turned_grasp_does_not_cover() {
        let config = MetricsConfig::default();
        let mut turned = grasp(0.0, 0.7);
        turned.pose.rotation = Rotation::from_axis_angle(&Vector::x_axis(), 1.0);
        let a = ScoredScene::new(&[turned], &[true], &[Some(1)], &[gt(0.0)], &config);
        assert_eq!(a.covered_at, vec![None]);
        // T·Rz(π) is the same grasp.
        let flipped = grasp(0.0, 0.6).flipped();
        let b = ScoredScene::new(&[flipped], &[true], &[Some(1)], &[gt(0.0)], &config);
        assert_eq!(b.covered_at, vec![Some(0.6)]);
        let curve = PrCurve::new(&[a, b]);
        assert_eq!(curve.ground_truth, 2);
        assert_eq!(curve.points.len(), 2);
        assert_eq!(curve.points[1].recall, 0.5);
        assert_eq!(curve.points[1].precision, 1.0);
        // No ground truth at all: recall 0 and no precision at any recall.
        let empty = PrCurve::new(&[ScoredScene::new(
            &[grasp(0.0, 0.5)],
            &[true],
            &[Some(1)],
            &[],
            &config,
        )]);
        assert_eq!(empty.precision_at_recall(0.0), None);
        assert_eq!(empty.ap(), 0.0);
    }
}
