//! The benchmark metrics of DESIGN.md §7 over the verdicts of a scene's returned grasps.
//!
//! Rank order: grasps sorted by score, descending (NaN last), ties kept in input order, as
//! GraspNet-1Billion ranks predictions. precision@k divides by k even when fewer than k grasps
//! were returned (GraspNet's convention: a missing grasp counts as a failure), so a planner
//! cannot score well by returning little. AP is GraspNet's: the mean over μ ∈ FRICTION_LEVELS and
//! k = 1..=`ap_max_k` of precision@k, where a grasp succeeds at μ when it closes on one object and
//! force closure holds at that μ.

use std::f64::consts::PI;

use crate::error::{Error, Result};
use crate::eval::force_closure::FRICTION_LEVELS;
use crate::eval::ground_truth::GroundTruthGrasp;
use crate::eval::verdict::Verdict;
use crate::grasp::{Grasp, center_distance, symmetric_angle};
use crate::math::Real;
use crate::scene::Label;

#[derive(Debug, Clone, PartialEq)]
pub struct MetricsConfig {
    /// The k of precision@k (DESIGN.md §7: 1, 5, 10, 25, 50).
    pub ks: Vec<usize>,
    /// AP averages precision@k over k = 1..=ap_max_k (GraspNet: 50).
    pub ap_max_k: usize,
    /// A ground-truth grasp is covered by a successful prediction within this center distance (m)
    /// and symmetric rotation angle (rad) (DESIGN.md §7: 2 cm, 30°).
    pub coverage_distance: Real,
    pub coverage_angle: Real,
    /// Two successful grasps on one object are distinct when their centers are more than this
    /// apart (m) or their rotations differ by more than this angle (rad) (1 cm, 15°).
    pub distinct_distance: Real,
    pub distinct_angle: Real,
    /// The k of precision@k that enters F1 (DESIGN.md §7: 10).
    pub f1_k: usize,
}

impl Default for MetricsConfig {
    fn default() -> Self {
        Self {
            ks: vec![1, 5, 10, 25, 50],
            ap_max_k: 50,
            coverage_distance: 0.02,
            coverage_angle: 30.0 * PI / 180.0,
            distinct_distance: 0.01,
            distinct_angle: 15.0 * PI / 180.0,
            f1_k: 10,
        }
    }
}

impl MetricsConfig {
    pub fn validate(&self) -> Result<()> {
        let k_ok = |k: usize| (1..=10_000).contains(&k);
        if !self.ks.iter().all(|&k| k_ok(k)) || !k_ok(self.ap_max_k) || !k_ok(self.f1_k) {
            return Err(Error::invalid(
                "metrics.ks",
                format!(
                    "every k must be in 1..=10000, got ks {:?}, ap_max_k {}, f1_k {}",
                    self.ks, self.ap_max_k, self.f1_k
                ),
            ));
        }
        let tolerances = [
            ("coverage_distance", self.coverage_distance),
            ("coverage_angle", self.coverage_angle),
            ("distinct_distance", self.distinct_distance),
            ("distinct_angle", self.distinct_angle),
        ];
        for (name, v) in tolerances {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    format!("metrics.{name}"),
                    format!("must be finite and non-negative, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// Rotation error of successful predictions against the ground truth (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleError {
    pub mean: Real,
    pub median: Real,
    /// Successful predictions that had a ground-truth grasp on their object to compare with.
    pub count: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    pub grasps: usize,
    pub successes: usize,
    /// successes / grasps (0 for no grasps).
    pub success_rate: Real,
    /// (k, precision@k) for each configured k.
    pub precision_at: Vec<(usize, Real)>,
    pub ap: Real,
    /// (μ, mean over k of precision@k at μ): AP before averaging over μ.
    pub ap_per_mu: Vec<(Real, Real)>,
    /// Objects with at least one ground-truth grasp.
    pub graspable_objects: usize,
    /// Fraction of graspable objects with a successful grasp; `None` without ground truth.
    pub recall: Option<Real>,
    /// Harmonic mean of precision@`f1_k` and recall (0 when both are 0).
    pub f1: Option<Real>,
    pub coverage: Option<Real>,
    pub angle_error: Option<AngleError>,
    /// (object, mutually distinct successful grasps on it), by label.
    pub effective_grasps: Vec<(Label, usize)>,
    /// Distinct successful grasps per graspable object; `None` without ground truth.
    pub effective_grasps_mean: Option<Real>,
}

/// Indices of `grasps` by descending score, NaN last, stable.
pub fn rank(grasps: &[Grasp]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..grasps.len()).collect();
    let key = |i: usize| {
        let s = grasps[i].score;
        if s.is_nan() { Real::NEG_INFINITY } else { s }
    };
    order.sort_by(|&a, &b| key(b).total_cmp(&key(a)));
    order
}

/// Successes among the first k of `ranked`, divided by k.
fn precision_at(ranked: &[bool], k: usize) -> Real {
    ranked.iter().take(k).filter(|&&s| s).count() as Real / k as Real
}

/// Metrics of `grasps` (any order) with their `verdicts` (same order) against the scene's
/// `ground_truth` (may be empty: then recall, F1, coverage and angle error are `None`).
pub fn compute(
    grasps: &[Grasp],
    verdicts: &[Verdict],
    ground_truth: &[GroundTruthGrasp],
    config: &MetricsConfig,
) -> Result<Metrics> {
    config.validate()?;
    if grasps.len() != verdicts.len() {
        return Err(Error::invalid(
            "verdicts",
            format!("{} verdicts for {} grasps", verdicts.len(), grasps.len()),
        ));
    }
    let order = rank(grasps);
    let ranked: Vec<bool> = order.iter().map(|&i| verdicts[i].success).collect();
    let successes = ranked.iter().filter(|&&s| s).count();
    let precision = config
        .ks
        .iter()
        .map(|&k| (k, precision_at(&ranked, k)))
        .collect();
    let ap_per_mu: Vec<(Real, Real)> = FRICTION_LEVELS
        .iter()
        .map(|&mu| {
            let at_mu: Vec<bool> = order.iter().map(|&i| verdicts[i].succeeds_at(mu)).collect();
            let sum: Real = (1..=config.ap_max_k).map(|k| precision_at(&at_mu, k)).sum();
            (mu, sum / config.ap_max_k as Real)
        })
        .collect();
    let ap = ap_per_mu.iter().map(|m| m.1).sum::<Real>() / ap_per_mu.len() as Real;

    // Successful predictions in rank order, with their object.
    let good: Vec<(&Grasp, Option<Label>)> = order
        .iter()
        .filter(|&&i| verdicts[i].success)
        .map(|&i| (&grasps[i], verdicts[i].object))
        .collect();

    let mut graspable: Vec<Label> = ground_truth.iter().map(|g| g.object_label).collect();
    graspable.sort_unstable();
    graspable.dedup();
    let has_gt = !ground_truth.is_empty();
    let recall = has_gt.then(|| {
        let hit = graspable
            .iter()
            .filter(|&&o| good.iter().any(|g| g.1 == Some(o)))
            .count();
        hit as Real / graspable.len() as Real
    });
    let p_f1 = precision_at(&ranked, config.f1_k);
    let f1 = recall.map(|r| {
        if p_f1 + r > 0.0 {
            2.0 * p_f1 * r / (p_f1 + r)
        } else {
            0.0
        }
    });
    let coverage = has_gt.then(|| {
        let covered = ground_truth
            .iter()
            .filter(|gt| good.iter().any(|(g, o)| covers(config, g, *o, gt)))
            .count();
        covered as Real / ground_truth.len() as Real
    });
    let angle_error = has_gt
        .then(|| angle_errors(&good, ground_truth, config))
        .flatten();

    let effective_grasps = effective(&good, config);
    let effective_grasps_mean = (has_gt && !graspable.is_empty()).then(|| {
        let total: usize = effective_grasps
            .iter()
            .filter(|(o, _)| graspable.binary_search(o).is_ok())
            .map(|e| e.1)
            .sum();
        total as Real / graspable.len() as Real
    });

    Ok(Metrics {
        grasps: grasps.len(),
        successes,
        success_rate: if grasps.is_empty() {
            0.0
        } else {
            successes as Real / grasps.len() as Real
        },
        precision_at: precision,
        ap,
        ap_per_mu,
        graspable_objects: graspable.len(),
        recall,
        f1,
        coverage,
        angle_error,
        effective_grasps,
        effective_grasps_mean,
    })
}

/// Whether the successful prediction `grasp` on `object` (`None`: an unlabeled cloud, any object)
/// covers the ground-truth grasp `gt` (the coverage of DESIGN.md §7): the same object, centers
/// within `coverage_distance` and a symmetric rotation angle within `coverage_angle`. The one
/// matching rule of coverage here and of the task benchmark's recall (`grasp_sim::eval::pr_curve`).
pub fn covers(
    config: &MetricsConfig,
    grasp: &Grasp,
    object: Option<Label>,
    gt: &GroundTruthGrasp,
) -> bool {
    object.is_none_or(|o| o == gt.object_label)
        && center_distance(&grasp.pose, &gt.grasp.pose) <= config.coverage_distance
        && symmetric_angle(&grasp.pose, &gt.grasp.pose) <= config.coverage_angle
}

/// Per successful prediction, the symmetric rotation angle to its nearest ground-truth grasp on
/// the same object: the smallest angle among those within `coverage_distance` of its center, or,
/// when none is that close, the angle to the one with the nearest center.
fn angle_errors(
    good: &[(&Grasp, Option<Label>)],
    ground_truth: &[GroundTruthGrasp],
    config: &MetricsConfig,
) -> Option<AngleError> {
    let mut errors: Vec<Real> = Vec::new();
    for (g, object) in good {
        let mut within: Option<Real> = None;
        let mut nearest: Option<(Real, Real)> = None;
        for gt in ground_truth
            .iter()
            .filter(|gt| object.is_none_or(|o| o == gt.object_label))
        {
            let d = center_distance(&g.pose, &gt.grasp.pose);
            let a = symmetric_angle(&g.pose, &gt.grasp.pose);
            if d <= config.coverage_distance {
                within = Some(within.map_or(a, |w| w.min(a)));
            }
            if nearest.is_none_or(|(nd, _)| d < nd) {
                nearest = Some((d, a));
            }
        }
        if let Some(a) = within.or(nearest.map(|n| n.1)) {
            errors.push(a);
        }
    }
    if errors.is_empty() {
        return None;
    }
    errors.sort_by(|a, b| a.total_cmp(b));
    let n = errors.len();
    let median = if n % 2 == 1 {
        errors[n / 2]
    } else {
        0.5 * (errors[n / 2 - 1] + errors[n / 2])
    };
    Some(AngleError {
        mean: errors.iter().sum::<Real>() / n as Real,
        median,
        count: n,
    })
}

/// Greedy in rank order: a successful grasp counts when it is distinct from every grasp already
/// counted on its object (paper Fig. 8's effective grasp count). Unlabeled grasps are skipped.
fn effective(good: &[(&Grasp, Option<Label>)], config: &MetricsConfig) -> Vec<(Label, usize)> {
    let mut kept: Vec<(Label, Vec<&Grasp>)> = Vec::new();
    for (g, object) in good {
        let Some(o) = object else { continue };
        let slot = match kept.iter().position(|k| k.0 == *o) {
            Some(i) => i,
            None => {
                kept.push((*o, Vec::new()));
                kept.len() - 1
            }
        };
        let distinct = kept[slot].1.iter().all(|k| {
            center_distance(&g.pose, &k.pose) > config.distinct_distance
                || symmetric_angle(&g.pose, &k.pose) > config.distinct_angle
        });
        if distinct {
            kept[slot].1.push(g);
        }
    }
    let mut out: Vec<(Label, usize)> = kept.into_iter().map(|(o, v)| (o, v.len())).collect();
    out.sort_unstable();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::verdict::{ClosingOutcome, Contact, EvalConfig};
    use crate::math::{Point, Pose, Rotation, UnitVector, Vector};

    fn grasp(x: Real, yaw: Real, score: Real) -> Grasp {
        Grasp {
            pose: Pose::from_parts(
                Vector::new(x, 0.0, 0.0).into(),
                Rotation::from_axis_angle(&Vector::z_axis(), yaw),
            ),
            width: 0.04,
            score,
        }
    }

    /// A closed verdict on `object` whose right normal is tilted by `tilt_deg`.
    fn closed(object: Label, tilt_deg: Real) -> Verdict {
        let t = tilt_deg.to_radians();
        let c = |x: Real, n: Vector| Contact {
            point: Point::new(x, 0.0, 0.0),
            normal: UnitVector::new_normalize(n),
            object: Some(object),
        };
        let contacts = [
            c(-0.02, -Vector::x()),
            c(0.02, Vector::new(t.cos(), t.sin(), 0.0)),
        ];
        Verdict::from_closing(
            ClosingOutcome::Closed {
                contacts,
                width: 0.04,
            },
            &EvalConfig::default(),
        )
    }

    fn missed() -> Verdict {
        Verdict::from_closing(ClosingOutcome::NoContact, &EvalConfig::default())
    }

    fn gt(g: Grasp, object: Label) -> GroundTruthGrasp {
        GroundTruthGrasp {
            grasp: g,
            object_label: object,
            quality_mu: 0.2,
        }
    }

    fn p(m: &Metrics, k: usize) -> Real {
        m.precision_at.iter().find(|x| x.0 == k).unwrap().1
    }

    #[test]
    fn precision_divides_by_k_and_follows_the_scores() {
        let grasps = [
            grasp(0.0, 0.0, 0.2),
            grasp(0.1, 0.0, 0.9),
            grasp(0.2, 0.0, 0.5),
        ];
        let verdicts = [missed(), closed(1, 0.0), closed(1, 0.0)];
        let m = compute(&grasps, &verdicts, &[], &MetricsConfig::default()).unwrap();
        assert_eq!(p(&m, 1), 1.0);
        assert_eq!(p(&m, 5), 2.0 / 5.0);
        assert_eq!(p(&m, 10), 2.0 / 10.0);
        assert_eq!(m.successes, 2);
        assert_eq!((m.recall, m.f1, m.coverage), (None, None, None));
        let flipped_order = [missed(), closed(1, 0.0), closed(1, 0.0)];
        let worst_first = [
            grasp(0.0, 0.0, 0.9),
            grasp(0.1, 0.0, 0.2),
            grasp(0.2, 0.0, 0.5),
        ];
        let m = compute(&worst_first, &flipped_order, &[], &MetricsConfig::default()).unwrap();
        assert_eq!(p(&m, 1), 0.0);
        assert!(compute(&grasps, &verdicts[..2], &[], &MetricsConfig::default()).is_err());
    }

    #[test]
    fn ap_averages_precision_over_friction_and_k() {
        // tan 25° = 0.47: force closure from μ = 0.6 on, 4 of the 6 levels.
        let m = compute(
            &[grasp(0.0, 0.0, 1.0)],
            &[closed(1, 25.0)],
            &[],
            &MetricsConfig::default(),
        )
        .unwrap();
        let harmonic: Real = (1..=50).map(|k| 1.0 / k as Real).sum();
        assert!(
            (m.ap - 4.0 / 6.0 * harmonic / 50.0).abs() < 1e-12,
            "ap {}",
            m.ap
        );
        assert_eq!(m.ap_per_mu[0].1, 0.0);
    }

    #[test]
    fn recall_f1_coverage_and_angle_error() {
        let ground = [
            gt(grasp(0.0, 0.0, 1.0), 1),
            gt(grasp(0.5, 0.0, 1.0), 2),
            gt(grasp(0.5, 1.0, 1.0), 2),
        ];
        // One success on object 1, 1 cm and 10° from its ground truth.
        let m = compute(
            &[grasp(0.01, 10f64.to_radians(), 1.0)],
            &[closed(1, 0.0)],
            &ground,
            &MetricsConfig::default(),
        )
        .unwrap();
        assert_eq!(m.graspable_objects, 2);
        assert_eq!(m.recall, Some(0.5));
        let f1 = 2.0 * 0.1 * 0.5 / 0.6;
        assert!((m.f1.unwrap() - f1).abs() < 1e-12);
        assert!((m.coverage.unwrap() - 1.0 / 3.0).abs() < 1e-12);
        let e = m.angle_error.unwrap();
        assert!((e.mean - 10f64.to_radians()).abs() < 1e-9 && e.count == 1);
        assert_eq!(m.effective_grasps_mean, Some(0.5));
    }

    #[test]
    fn effective_grasps_count_distinct_poses_per_object() {
        let grasps = [
            grasp(0.0, 0.0, 1.0),
            grasp(0.005, 0.0, 0.9),                // 5 mm away: a duplicate
            grasp(0.0, std::f64::consts::PI, 0.8), // T·Rz(π): a duplicate
            grasp(0.0, 20f64.to_radians(), 0.7),   // 20° away: distinct
            grasp(0.03, 0.0, 0.6),                 // 3 cm away: distinct
            grasp(0.2, 0.0, 0.5),                  // another object
        ];
        let mut verdicts = vec![closed(1, 0.0); 5];
        verdicts.push(closed(2, 0.0));
        let m = compute(&grasps, &verdicts, &[], &MetricsConfig::default()).unwrap();
        assert_eq!(m.effective_grasps, vec![(1, 3), (2, 1)]);
    }
}
