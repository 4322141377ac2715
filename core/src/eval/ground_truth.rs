//! Antipodal ground-truth grasps for a scene of known shapes (GraspNet-1Billion's annotation
//! recipe, Fang et al. CVPR 2020 §3.2, reduced to primitives): sample surface points, pair each
//! with the opposite surface point along its inward normal, keep pairs inside the friction cone,
//! then try `rotations` approach directions about the closing axis at each of `depths`, and keep
//! the grasps the evaluator's own closing simulation accepts. Deterministic from the seed.
//!
//! Surface points come from rays cast at the object from uniformly random directions and offsets
//! (isotropic random lines); their density is proportional to |cos| of the incidence angle times
//! the area, not uniform over the surface, which only changes where grasps are sampled, not
//! whether they are valid.

use std::f64::consts::TAU;

use crate::error::{Error, Result};
use crate::eval::closing::Evaluator;
use crate::eval::force_closure;
use crate::eval::verdict::Contact;
use crate::grasp::Grasp;
use crate::math::parry::query::Ray;
use crate::math::{Point, Pose, Real, Rotation, UnitVector, Vector, na};
use crate::rng::SplitMix64;
use crate::scene::{Label, SceneObject};

#[derive(Debug, Clone, PartialEq)]
pub struct GroundTruthConfig {
    /// Surface points sampled on each object: rays are cast until this many hit it, at most
    /// [`RAYS_PER_SAMPLE`] times as many rays.
    pub samples_per_object: usize,
    /// Approach directions per contact pair, evenly spaced about the closing axis (GraspNet: 12).
    pub rotations: usize,
    /// Offsets (m) of the TCP past the contact midpoint along the approach: the contacts sit
    /// `depth` behind the pad centers. The pads span z ∈ [−0.035, 0.010] with the default gripper.
    pub depths: Vec<Real>,
    /// Friction coefficient of the antipodal pre-filter (the success threshold's 0.8).
    pub friction: Real,
}

impl Default for GroundTruthConfig {
    fn default() -> Self {
        Self {
            samples_per_object: 64,
            rotations: 12,
            depths: vec![0.0, 0.01, 0.02],
            friction: 0.8,
        }
    }
}

/// Rays cast per wanted surface sample at most. The rays' disc covers the object's bounding
/// sphere, so a thin or elongated object is hit by a small share of them (measured: 13 of 64
/// rays on a 5.7 × 17 cm capsule, 5 of 64 on the YCB marbles); counting hits rather than rays
/// keeps the sample density per object independent of its shape.
pub const RAYS_PER_SAMPLE: usize = 8;

/// Upper bounds that keep one call's work bounded (≈ 10⁷ closing simulations at most).
const MAX_SAMPLES: usize = 100_000;
const MAX_ROTATIONS: usize = 360;
const MAX_DEPTHS: usize = 16;

impl GroundTruthConfig {
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_SAMPLES).contains(&self.samples_per_object)
            || !(1..=MAX_ROTATIONS).contains(&self.rotations)
            || !(1..=MAX_DEPTHS).contains(&self.depths.len())
        {
            return Err(Error::invalid(
                "ground_truth",
                format!(
                    "samples_per_object must be in 1..={MAX_SAMPLES}, rotations in \
                     1..={MAX_ROTATIONS} and 1..={MAX_DEPTHS} depths, got {}, {}, {}",
                    self.samples_per_object,
                    self.rotations,
                    self.depths.len()
                ),
            ));
        }
        if let Some(d) = self
            .depths
            .iter()
            .find(|d| !(d.is_finite() && d.abs() <= 0.1))
        {
            return Err(Error::invalid(
                "ground_truth.depths",
                format!("depths must be finite and within ±0.1 m, got {d}"),
            ));
        }
        if !(self.friction.is_finite() && self.friction > 0.0) {
            return Err(Error::invalid(
                "ground_truth.friction",
                format!("must be positive, got {}", self.friction),
            ));
        }
        Ok(())
    }
}

/// A grasp the closing simulation accepts, with the object it holds and its quality.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundTruthGrasp {
    pub grasp: Grasp,
    pub object_label: Label,
    /// The smallest GraspNet μ at which force closure holds (≤ the success threshold).
    pub quality_mu: Real,
}

/// Ground-truth grasps for every object of the evaluator's scene, in object order.
pub fn sample(
    evaluator: &Evaluator,
    config: &GroundTruthConfig,
    seed: u64,
) -> Result<Vec<GroundTruthGrasp>> {
    sample_objects(evaluator, |_| true, config, seed)
}

/// [`sample`] for the objects whose label `wanted` accepts (the task benchmark's functional
/// parts); the others are skipped but still draw their seed, so an object's grasps are the
/// same as in [`sample`]. The evaluator still closes against every object.
pub fn sample_objects(
    evaluator: &Evaluator,
    wanted: impl Fn(Label) -> bool,
    config: &GroundTruthConfig,
    seed: u64,
) -> Result<Vec<GroundTruthGrasp>> {
    config.validate()?;
    let mut rng = SplitMix64::new(seed);
    let mut out = Vec::new();
    for object in evaluator.objects() {
        let mut object_rng = rng.fork();
        if wanted(object.label) {
            sample_object(evaluator, object, config, &mut object_rng, &mut out)?;
        }
    }
    Ok(out)
}

fn sample_object(
    evaluator: &Evaluator,
    object: &SceneObject,
    config: &GroundTruthConfig,
    rng: &mut SplitMix64,
    out: &mut Vec<GroundTruthGrasp>,
) -> Result<()> {
    let max_width = evaluator.gripper().max_width;
    let aabb = object.shape.aabb(&object.pose);
    let center = aabb.center();
    // Every chord of the object is shorter than the box diagonal.
    let reach = 2.0 * aabb.half_extents().norm() + 0.01;
    let mut hits = 0;
    for _ in 0..config.samples_per_object * RAYS_PER_SAMPLE {
        if hits == config.samples_per_object {
            break;
        }
        let Some((p, n)) = surface_sample(object, &center, reach, rng) else {
            continue;
        };
        hits += 1;
        for (q, n_far) in opposites(object, &p, &n, reach) {
            let width = (q - p).norm();
            if width < 1e-3 || width >= max_width {
                continue;
            }
            let contacts = [(p, n), (q, n_far)].map(|(point, normal)| Contact {
                point,
                normal: UnitVector::new_normalize(normal),
                object: Some(object.label),
            });
            if !force_closure::holds(&contacts, config.friction) {
                continue;
            }
            try_pair(evaluator, object, config, rng, (p, q), width, out)?;
        }
    }
    Ok(())
}

/// The surface points opposite `p` along −n, with their outward normals: where the line leaves
/// the solid (on a non-convex mesh the other side of the wall through p: a cup's wall) and, when
/// different, the far side of the whole object along the line (across the cup), which the
/// jaws also close on.
fn opposites(object: &SceneObject, p: &Point, n: &Vector, reach: Real) -> Vec<(Point, Vector)> {
    let mut out = Vec::with_capacity(2);
    if let Some((t, n_exit)) = object.shape.exit(&object.pose, p, &-n, reach) {
        out.push((p - n * t, n_exit));
    }
    let from_far_side = Ray::new(p - n * reach, *n);
    if let Some((t, n_far)) = object.shape.cast_ray(&object.pose, &from_far_side, reach) {
        let q = from_far_side.point_at(t);
        if out.iter().all(|(e, _)| (e - q).norm() > 1e-4) && (q - p).norm() > 1e-4 {
            out.push((q, n_far));
        }
    }
    out
}

/// The grasps of one antipodal pair the closing simulation accepts: `rotations` approaches
/// about the closing axis at each depth.
fn try_pair(
    evaluator: &Evaluator,
    object: &SceneObject,
    config: &GroundTruthConfig,
    rng: &mut SplitMix64,
    (p, q): (Point, Point),
    width: Real,
    out: &mut Vec<GroundTruthGrasp>,
) -> Result<()> {
    let closing = UnitVector::new_normalize(q - p);
    let reference = UnitVector::new_normalize(any_perpendicular(&closing));
    let phase = rng.range(0.0, TAU);
    let mid = na::center(&p, &q);
    for r in 0..config.rotations {
        let angle = phase + TAU * r as Real / config.rotations as Real;
        let approach = Rotation::from_axis_angle(&closing, angle) * reference.into_inner();
        let y = approach.cross(&closing);
        let rotation = Rotation::from_matrix(&na::Matrix3::from_columns(&[
            closing.into_inner(),
            y,
            approach,
        ]));
        for &depth in &config.depths {
            let grasp = Grasp {
                pose: Pose::from_parts((mid.coords + approach * depth).into(), rotation),
                width,
                score: 1.0,
            };
            let v = evaluator.evaluate(&grasp)?;
            if v.success && v.object == Some(object.label) {
                out.push(GroundTruthGrasp {
                    grasp,
                    object_label: object.label,
                    quality_mu: v.quality_mu.unwrap_or(config.friction),
                });
            }
        }
    }
    Ok(())
}

/// A surface point and its outward normal, from a ray aimed at the object along a random
/// direction through a random point of the disc of radius `reach` / 2 around `center`.
fn surface_sample(
    object: &SceneObject,
    center: &Point,
    reach: Real,
    rng: &mut SplitMix64,
) -> Option<(Point, Vector)> {
    let dir = rng.unit_vector();
    let e1 = any_perpendicular(&dir).normalize();
    let e2 = dir.cross(&e1);
    let r = 0.5 * reach * rng.uniform().sqrt();
    let phi = rng.range(0.0, TAU);
    let origin = center - dir * reach + (e1 * phi.cos() + e2 * phi.sin()) * r;
    let (t, n) = object
        .shape
        .cast_ray(&object.pose, &Ray::new(origin, dir), 2.0 * reach)?;
    (t > 0.0 && n.norm() > 0.5).then(|| (origin + dir * t, n))
}

/// A vector perpendicular to `v` (not normalized), from the axis least aligned with it.
fn any_perpendicular(v: &Vector) -> Vector {
    let a = v.abs();
    let axis = if a.x <= a.y && a.x <= a.z {
        Vector::x()
    } else if a.y <= a.z {
        Vector::y()
    } else {
        Vector::z()
    };
    v.cross(&axis)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_configs_are_rejected() {
        let bad = GroundTruthConfig {
            rotations: 0,
            ..GroundTruthConfig::default()
        };
        assert!(bad.validate().is_err());
        let bad = GroundTruthConfig {
            depths: vec![Real::NAN],
            ..GroundTruthConfig::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("depths"));
    }
}
