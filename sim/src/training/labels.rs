//! Per-point training labels from ground-truth grasps (models/NETWORK_CONTRACT.md; the paper's
//! eqs. 2.3–2.4 train on them): a point is positive when it lies within the contact radius of a
//! contact of a successful ground-truth grasp, and carries up to G of those grasps as pose
//! targets (base point, orientation, width), as Contact-GraspNet labels points by nearby
//! contacts (Sundermeyer et al. 2021 §III-B).
//!
//! The contacts are where the evaluator's closing simulation stops the pads ([`Verdict`]'s
//! contacts): the evaluator is reused, never re-implemented.
//!
//! [`Verdict`]: grasp_core::eval::Verdict

use grasp_core::cloud::index::PointIndex;
use grasp_core::error::Result;
use grasp_core::eval::{Evaluator, GroundTruthGrasp};
use grasp_core::grasp::Grasp;
use grasp_core::gripper::GripperGeometry;
use grasp_core::math::{Point, Pose, Real};

/// A successful ground-truth grasp and the two points its pads touch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelGrasp {
    pub grasp: Grasp,
    /// Left pad, right pad.
    pub contacts: [Point; 2],
    pub quality_mu: Real,
}

impl LabelGrasp {
    /// The same grasp with its pose and contacts mapped by `pose` (e.g. into a camera frame).
    pub fn transformed(&self, pose: &Pose) -> Self {
        Self {
            grasp: Grasp {
                pose: pose * self.grasp.pose,
                ..self.grasp
            },
            contacts: self.contacts.map(|c| pose * c),
            quality_mu: self.quality_mu,
        }
    }
}

/// Runs the evaluator's closing simulation on each ground-truth grasp again to get its contacts;
/// grasps that no longer succeed (none do, the sampler kept only successes) are dropped.
pub fn label_grasps(evaluator: &Evaluator, gt: &[GroundTruthGrasp]) -> Result<Vec<LabelGrasp>> {
    let mut out = Vec::with_capacity(gt.len());
    for g in gt {
        let v = evaluator.evaluate(&g.grasp)?;
        if let (true, Some(contacts)) = (v.success, v.contacts) {
            out.push(LabelGrasp {
                grasp: g.grasp,
                contacts: contacts.map(|c| c.point),
                quality_mu: g.quality_mu,
            });
        }
    }
    Ok(out)
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelConfig {
    /// A point within this distance (m) of a contact is positive (contract: 5 mm, about two
    /// sensor σ and the 3 mm voxel).
    pub contact_radius: Real,
    /// Label grasps kept per point (contract G = 4).
    pub grasps_per_point: usize,
}

impl Default for LabelConfig {
    fn default() -> Self {
        Self {
            contact_radius: 0.005,
            grasps_per_point: 4,
        }
    }
}

/// Row-major label tensors of one sample (shapes in the contract).
#[derive(Debug, Clone, PartialEq)]
pub struct PointLabels {
    pub g: usize,
    /// [N]: 1 for a positive point.
    pub score: Vec<u8>,
    /// [N]: valid label grasps (0 for a negative point).
    pub count: Vec<u8>,
    /// [N, G, 3]: base points, centered frame; [N, G, 4] quaternions (w, x, y, z); [N, G] widths.
    pub base: Vec<f32>,
    pub quat: Vec<f32>,
    pub width: Vec<f32>,
}

impl PointLabels {
    pub fn positives(&self) -> usize {
        self.score.iter().filter(|s| **s == 1).count()
    }
}

/// Labels `points` (camera frame, the network input's order) with `grasps` (same frame).
///
/// Of the grasps with a contact within the radius, the G best are kept: most aligned approach
/// with the camera's line of sight to the point first (a grasp from the seen side; the scene
/// filter rejects palms in unseen space), then lowest μ, then the grasp order; fewer than G are
/// padded by repeating them in that order.
pub fn label_points(
    points: &[Point],
    centroid: &Point,
    viewpoint: &Point,
    grasps: &[LabelGrasp],
    gripper: &GripperGeometry,
    config: &LabelConfig,
) -> PointLabels {
    let (n, g) = (points.len(), config.grasps_per_point);
    let mut labels = PointLabels {
        g,
        score: vec![0; n],
        count: vec![0; n],
        base: vec![0.0; n * g * 3],
        quat: vec![0.0; n * g * 4],
        width: vec![0.0; n * g],
    };
    let contacts: Vec<Point> = grasps.iter().flat_map(|l| l.contacts).collect();
    let Some(index) = PointIndex::new(&contacts) else {
        return labels;
    };
    for (i, p) in points.iter().enumerate() {
        let mut near: Vec<usize> = index
            .within(p, config.contact_radius)
            .iter()
            .map(|nb| nb.index / 2)
            .collect();
        near.sort_unstable();
        near.dedup();
        if near.is_empty() {
            continue;
        }
        let sight = (p - viewpoint).normalize();
        let key = |j: usize| {
            let approach = grasps[j].grasp.pose.rotation * grasp_core::math::Vector::z();
            (-approach.dot(&sight), grasps[j].quality_mu, j)
        };
        near.sort_by(|&a, &b| {
            let (ka, kb) = (key(a), key(b));
            ka.0.total_cmp(&kb.0)
                .then(ka.1.total_cmp(&kb.1))
                .then(ka.2.cmp(&kb.2))
        });
        near.truncate(g);
        labels.score[i] = 1;
        labels.count[i] = near.len() as u8;
        for slot in 0..g {
            let l = &grasps[near[slot % near.len()]];
            let at = i * g + slot;
            let base = l.grasp.base_point(gripper) - centroid;
            let q = l.grasp.pose.rotation.quaternion();
            labels.base[at * 3..at * 3 + 3].copy_from_slice(&base.map(|v| v as f32).data.0[0]);
            labels.quat[at * 4..at * 4 + 4]
                .copy_from_slice(&[q.w as f32, q.i as f32, q.j as f32, q.k as f32]);
            labels.width[at] = l.grasp.width as f32;
        }
    }
    labels
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{GeneratorConfig, generate};
    use grasp_core::eval::{EvalConfig, GroundTruthConfig, ground_truth};
    use grasp_core::math::{Rotation, Vector};

    fn grasp_at(x: Real, approach_tilt: Real, mu: Real) -> LabelGrasp {
        let rotation = Rotation::from_axis_angle(&Vector::y_axis(), approach_tilt);
        let pose = Pose::from_parts(Vector::new(x, 0.0, 1.0).into(), rotation);
        LabelGrasp {
            grasp: Grasp {
                pose,
                width: 0.04,
                score: 1.0,
            },
            contacts: [
                pose * Point::new(-0.02, 0.0, 0.0),
                pose * Point::new(0.02, 0.0, 0.0),
            ],
            quality_mu: mu,
        }
    }

    #[test]
    fn points_near_contacts_are_positive_and_best_aligned_grasps_come_first() {
        // Three grasps share the contact near (−0.02, 0, 1); the camera at the origin looks
        // along +z, so the untilted grasp is the best aligned.
        let grasps = [
            grasp_at(0.0, 0.3, 0.2),
            grasp_at(0.0, 0.0, 0.6),
            grasp_at(0.0, -0.1, 0.2),
            grasp_at(0.5, 0.0, 0.2),
        ];
        let points = [
            Point::new(-0.02, 0.0, 1.002),
            Point::new(0.0, 0.0, 1.0),
            Point::new(0.52, 0.0, 1.0),
        ];
        let centroid = Point::new(0.1, 0.0, 1.0);
        let gripper = GripperGeometry::default();
        let l = label_points(
            &points,
            &centroid,
            &Point::origin(),
            &grasps,
            &gripper,
            &LabelConfig::default(),
        );
        assert_eq!(l.score, vec![1, 0, 1]);
        assert_eq!(l.count, vec![3, 0, 1]);
        // Point 0: grasp 1 (tilt 0), then grasp 2 (tilt −0.1), then grasp 0 (0.3), then repeat.
        let w = |slot: usize| l.quat[slot * 4];
        let want = |j: usize| grasps[j].grasp.pose.rotation.quaternion().w as f32;
        assert_eq!(
            [w(0), w(1), w(2), w(3)],
            [want(1), want(2), want(0), want(1)]
        );
        let b = grasps[1].grasp.base_point(&gripper) - centroid;
        assert!((l.base[0] - b.x as f32).abs() < 1e-7 && (l.base[2] - b.z as f32).abs() < 1e-7);
        assert_eq!(l.width[0], 0.04);
        assert!(l.base[4 * 3..8 * 3].iter().all(|v| *v == 0.0));
        assert_eq!(l.positives(), 2);
    }

    #[test]
    fn evaluator_contacts_lie_between_the_pads_of_real_ground_truth() {
        let config = GeneratorConfig {
            objects: (2, 2),
            wide_fraction: 0.0,
            ..GeneratorConfig::default()
        };
        let scene = generate(1_000_003, &config).unwrap();
        let gripper = GripperGeometry::default();
        let e = Evaluator::new(&scene, gripper, EvalConfig::default()).unwrap();
        let small = GroundTruthConfig {
            samples_per_object: 8,
            ..GroundTruthConfig::default()
        };
        let gt = ground_truth::sample(&e, &small, 1).unwrap();
        let labeled = label_grasps(&e, &gt).unwrap();
        assert_eq!(labeled.len(), gt.len());
        assert!(!labeled.is_empty());
        for l in &labeled {
            for c in l.contacts {
                let local = l.grasp.pose.inverse() * c;
                assert!(local.x.abs() <= l.grasp.width / 2.0 + 0.002, "{local:?}");
                assert!((-0.036..=0.011).contains(&local.z), "{local:?}");
            }
        }
        // Mapping to the camera frame moves contacts with the grasp.
        let to_camera = scene.camera.pose.inverse();
        let moved = labeled[0].transformed(&to_camera);
        let local = moved.grasp.pose.inverse() * moved.contacts[0];
        let before = labeled[0].grasp.pose.inverse() * labeled[0].contacts[0];
        assert!((local - before).norm() < 1e-9);
    }
}
