//! Occlusion series (the paper's Fig. 10: latency and quality at 0/25/50/75 % occlusion): for a
//! scene and a target object, variants in which an occluder hides a given share of the target's
//! visible surface, measured in rendered pixels of the target without and with the occluder.
//!
//! The occluder is a thin plate facing the camera, floating between the camera and the target (a
//! table-standing box cannot hide the top of an object seen from 80° elevation). It is centred on
//! the line of sight to the target's bounding box at a fraction of the target's distance, sized
//! to cover the target's bounding sphere, and slid sideways along the image's x axis: the hidden
//! share falls monotonically from about all to none as it slides, so a bisection on the offset
//! finds each level. The search evaluates only the target's pixels (does the plate come before
//! the target on that pixel's ray?), which is what a full re-render would change; the achieved
//! loss is then measured on a full render of the variant. A plate that would meet the table or
//! another object is moved to another depth fraction.

use grasp_core::error::{Error, Result};
use grasp_core::math::parry::query::Ray;
use grasp_core::math::{Point, Pose, Real, Vector};
use grasp_core::scene::description::Scene;
use grasp_core::scene::shape::{Label, ObjectShape, SceneObject};

use crate::scene::noise::NoiseLevel;
use crate::scene::render::{DepthFrame, render};

/// The paper's occlusion levels (Fig. 10).
pub const OCCLUSION_LEVELS: [Real; 4] = [0.0, 0.25, 0.5, 0.75];

/// Largest accepted difference between the achieved and the asked loss (5 points).
pub const LOSS_TOLERANCE: Real = 0.05;

/// Depth fractions (of the target's distance) tried for the plate, in order.
const DEPTH_FRACTIONS: [Real; 5] = [0.5, 0.4, 0.6, 0.3, 0.7];

/// Half thickness of the plate (m).
const PLATE_HALF_THICKNESS: Real = 0.0025;

/// Smallest gap (m) between the plate and the table or another object.
const PLATE_CLEARANCE: Real = 0.005;

/// Bisection steps on the offset: 2⁻⁴⁰ of the range, far below a pixel.
const BISECTION_STEPS: usize = 40;

/// One variant of an occlusion series.
#[derive(Debug, Clone)]
pub struct OcclusionVariant {
    /// The asked share of the target's visible pixels hidden (0..1).
    pub level: Real,
    /// The share measured on the variant's full render.
    pub achieved: Real,
    /// The scene with the occluder (the input scene itself at level 0).
    pub scene: Scene,
    /// The occluder's label (`None` at level 0).
    pub occluder: Option<Label>,
}

/// The target's pixels of a frame: (row-major index) for each pixel labeled `target`.
fn target_pixels(frame: &DepthFrame, target: Label) -> Vec<usize> {
    (0..frame.labels.len())
        .filter(|&i| frame.labels[i] == Some(target))
        .collect()
}

/// Share of the target's pixels in `base` that are not the target's in `occluded`.
pub fn visible_loss(base: &DepthFrame, occluded: &DepthFrame, target: Label) -> Result<Real> {
    let pixels = target_pixels(base, target);
    if pixels.is_empty() {
        return Err(Error::invalid(
            "occlusion target",
            format!("object {target} is not visible"),
        ));
    }
    let lost = pixels
        .iter()
        .filter(|&&i| occluded.labels.get(i).copied().flatten() != Some(target))
        .count();
    Ok(lost as Real / pixels.len() as Real)
}

/// Variants of `scene` hiding each of `levels` (shares in [0, 0.95]) of the target's visible
/// pixels, each within [`LOSS_TOLERANCE`].
pub fn occlusion_series(
    scene: &Scene,
    target: Label,
    levels: &[Real],
) -> Result<Vec<OcclusionVariant>> {
    if let Some(l) = levels.iter().find(|l| !(0.0..=0.95).contains(*l)) {
        return Err(Error::invalid(
            "occlusion level",
            format!("must be within [0, 0.95], got {l}"),
        ));
    }
    let object = scene.object(target).ok_or_else(|| Error::NotFound {
        what: "occlusion target",
        id: target.to_string(),
    })?;
    let base = render(scene, NoiseLevel::None, 0)?;
    let pixels = target_pixels(&base, target);
    if pixels.is_empty() {
        return Err(Error::invalid(
            "occlusion target",
            format!("object {target} is not visible"),
        ));
    }
    let camera = &scene.camera;
    let w = camera.width as usize;
    // The target's rays (camera frame) and the distance to the target along each.
    let rays: Vec<(Vector, Real)> = pixels
        .iter()
        .map(|&i| {
            let dir = camera
                .pixel_direction((i % w) as Real, (i / w) as Real)
                .normalize();
            (dir, base.depth[i] / dir.z)
        })
        .collect();
    let to_camera = camera.pose.inverse();
    let bounds = object.shape.aabb(&(to_camera * object.pose));
    let (center, radius) = (bounds.center(), bounds.half_extents().norm());
    let distance = center.coords.norm();
    if distance <= 2.0 * radius {
        return Err(Error::invalid(
            "occlusion target",
            format!("object {target} is too close to the camera to occlude"),
        ));
    }
    let occluder_label = scene.objects.iter().map(|o| o.label).max().unwrap_or(0) + 1;
    levels
        .iter()
        .map(|&level| {
            if level == 0.0 {
                return Ok(OcclusionVariant {
                    level,
                    achieved: 0.0,
                    scene: scene.clone(),
                    occluder: None,
                });
            }
            for fraction in DEPTH_FRACTIONS {
                let plate = Plate::new(&center, radius, distance, fraction)?;
                let offset = plate.search(&rays, level);
                let pose_in_scene = camera.pose * plate.pose(offset);
                if !plate.is_clear(scene, &pose_in_scene)? {
                    continue;
                }
                let mut variant = scene.clone();
                variant.objects.push(SceneObject {
                    label: occluder_label,
                    name: format!("occluder_{occluder_label}"),
                    shape: plate.shape.clone(),
                    pose: pose_in_scene,
                });
                let achieved =
                    visible_loss(&base, &render(&variant, NoiseLevel::None, 0)?, target)?;
                if (achieved - level).abs() <= LOSS_TOLERANCE {
                    return Ok(OcclusionVariant {
                        level,
                        achieved,
                        scene: variant,
                        occluder: Some(occluder_label),
                    });
                }
            }
            Err(Error::invalid(
                "occlusion level",
                format!(
                    "no occluder placement hides {level} of object {target} within {LOSS_TOLERANCE}"
                ),
            ))
        })
        .collect()
}

/// A camera-facing plate on the line of sight to the target (camera frame).
struct Plate {
    shape: ObjectShape,
    /// Plate center at offset 0.
    center: Point,
    /// Offset (m) along camera x beyond which the plate hides nothing.
    max_offset: Real,
}

impl Plate {
    fn new(target: &Point, radius: Real, distance: Real, fraction: Real) -> Result<Self> {
        // The target's bounding sphere subtends a half angle below radius / (distance − radius);
        // a plate of that half angle (plus 20 %) at depth fraction·distance covers it.
        let half = 1.2 * fraction * distance * radius / (distance - radius);
        Ok(Self {
            shape: ObjectShape::cuboid(Vector::new(half, half, PLATE_HALF_THICKNESS))?,
            center: Point::from(target.coords * fraction),
            max_offset: 2.0 * half,
        })
    }

    fn pose(&self, offset: Real) -> Pose {
        Pose::translation(self.center.x + offset, self.center.y, self.center.z)
    }

    /// Share of the target rays the plate at `offset` hits before the target.
    fn loss(&self, rays: &[(Vector, Real)], offset: Real) -> Real {
        let pose = self.pose(offset);
        let hidden = rays
            .iter()
            .filter(|(dir, t)| {
                self.shape
                    .cast_ray(&pose, &Ray::new(Point::origin(), *dir), *t)
                    .is_some_and(|(toi, _)| toi < *t)
            })
            .count();
        hidden as Real / rays.len() as Real
    }

    /// The offset whose loss is nearest `level` by bisection (the loss falls as it grows).
    fn search(&self, rays: &[(Vector, Real)], level: Real) -> Real {
        let (mut lo, mut hi) = (0.0, self.max_offset);
        let mut best = (Real::INFINITY, 0.0);
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            let loss = self.loss(rays, mid);
            if (loss - level).abs() < best.0 {
                best = ((loss - level).abs(), mid);
            }
            if loss > level {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        best.1
    }

    /// Whether the plate placed at `pose` (scene frame) keeps its clearance from the table and
    /// every object.
    fn is_clear(&self, scene: &Scene, pose: &Pose) -> Result<bool> {
        let slab = ObjectShape::Box(scene.table.slab());
        if self
            .shape
            .distance_to(pose, &slab, &scene.table.slab_pose())?
            < PLATE_CLEARANCE
        {
            return Ok(false);
        }
        for o in &scene.objects {
            if self.shape.distance_to(pose, &o.shape, &o.pose)? < PLATE_CLEARANCE {
                return Ok(false);
            }
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::generate::{GeneratorConfig, generate};

    #[test]
    fn series_reach_each_level_within_five_points() {
        let config = GeneratorConfig {
            objects: (3, 3),
            ..GeneratorConfig::default()
        };
        let mut checked = 0;
        for seed in [1, 2, 3] {
            let scene = generate(seed, &config).unwrap();
            let target = scene.objects[0].label;
            let series = occlusion_series(&scene, target, &OCCLUSION_LEVELS).unwrap();
            assert_eq!(series.len(), 4);
            let base = render(&scene, NoiseLevel::None, 0).unwrap();
            for v in &series {
                assert!(
                    (v.achieved - v.level).abs() <= LOSS_TOLERANCE,
                    "{} vs {}",
                    v.achieved,
                    v.level
                );
                // Re-measured independently on a fresh render of the variant.
                let measured = visible_loss(
                    &base,
                    &render(&v.scene, NoiseLevel::None, 0).unwrap(),
                    target,
                )
                .unwrap();
                assert_eq!(measured, v.achieved);
                assert_eq!(
                    v.scene.objects.len(),
                    scene.objects.len() + v.occluder.is_some() as usize
                );
                assert!(v.scene.validate().is_ok());
                checked += 1;
            }
            let achieved: Vec<Real> = series.iter().map(|v| v.achieved).collect();
            eprintln!("seed {seed}: achieved losses {achieved:?}");
            assert_eq!(series[0].achieved, 0.0);
            assert!(series[3].achieved > series[1].achieved);
        }
        assert_eq!(checked, 12);
        let scene = generate(1, &config).unwrap();
        assert!(occlusion_series(&scene, 99, &OCCLUSION_LEVELS).is_err());
        assert!(occlusion_series(&scene, 1, &[1.0]).is_err());
    }
}
