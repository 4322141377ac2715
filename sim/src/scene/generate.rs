//! Procedural tabletop scenes, deterministic from a `u64` seed: 1–8 objects (primitives, YCB
//! meshes of one split, or a mix: [`ObjectSource`]) in stable resting poses, not touching each
//! other, and a camera looking at the table center (DESIGN.md §8). A YCB
//! object rests on one of its stable hull faces drawn by the face's probability
//! ([`crate::scene::resting`]), at a uniform random yaw and position.
//!
//! Scenes are built in the table frame (top surface at z = 0, +z up). Object sizes are chosen
//! so that most objects fit the default gripper opening (0.085 m) across at least one axis with
//! margin (≤ 0.075 m), and a fraction is too wide on one axis (0.10–0.16 m) so that the planner
//! must pick the narrow direction.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use grasp_core::error::{Error, Result};
use grasp_core::math::{Point, Pose, Real, Rotation, Vector, na};
use grasp_core::rng::SplitMix64;
use grasp_core::scene::description::{Camera, Scene, SceneFrame, Table};
use grasp_core::scene::shape::{Label, ObjectShape, SceneObject};
use grasp_core::scene::ycb::Split;

use crate::scene::resting;
use crate::scene::ycb::YcbLibrary;

/// Where the generator's objects come from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObjectSource {
    /// Procedural boxes, cylinders, spheres and capsules (needs no library).
    Primitives,
    /// YCB meshes of one split only (needs a [`YcbLibrary`] of that split).
    Ycb(Split),
    /// Each object a YCB mesh of `split` with probability `ycb_fraction`, else a primitive.
    Mixed { split: Split, ycb_fraction: Real },
}

impl ObjectSource {
    fn split(&self) -> Option<Split> {
        match *self {
            ObjectSource::Primitives => None,
            ObjectSource::Ycb(split) | ObjectSource::Mixed { split, .. } => Some(split),
        }
    }
}

/// Knobs of the generator; the defaults are the benchmark's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneratorConfig {
    /// Inclusive range of the number of objects drawn (fewer are placed when no free spot is
    /// found within [`PLACEMENT_TRIES`]).
    pub objects: (usize, usize),
    /// Half size (x, y) of the table area object centers are drawn from (m).
    pub placement_half_extents: (Real, Real),
    /// Smallest gap between two objects (m).
    pub clearance: Real,
    /// Probability that an object is too wide for the gripper on one axis.
    pub wide_fraction: Real,
    /// Camera elevation above the table plane (degrees), distance to the table center (m), and
    /// the largest yaw of the camera around the table's vertical axis away from the front view
    /// (degrees).
    pub elevation_deg: (Real, Real),
    pub distance: (Real, Real),
    pub max_yaw_deg: Real,
    /// Primitives by default; YCB sources need [`generate_with`] and a library of their split.
    pub source: ObjectSource,
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        Self {
            objects: (1, 8),
            // The 0.5 m camera at 80° elevation sees ±0.26 × ±0.19 m of the table: objects stay
            // in view at every sampled camera.
            placement_half_extents: (0.16, 0.12),
            clearance: 0.01,
            wide_fraction: 0.2,
            elevation_deg: (30.0, 80.0),
            distance: (0.5, 0.9),
            max_yaw_deg: 15.0,
            source: ObjectSource::Primitives,
        }
    }
}

/// Draws per object before giving up on it.
pub const PLACEMENT_TRIES: usize = 100;

/// The table: 1.0 × 0.8 m, 4 cm thick, larger than the view of the closest camera.
pub const TABLE_HALF_EXTENTS: [Real; 3] = [0.5, 0.4, 0.02];

impl GeneratorConfig {
    fn validate(&self) -> Result<()> {
        let ok = self.objects.0 >= 1
            && self.objects.0 <= self.objects.1
            && self.objects.1 <= 64
            && self.placement_half_extents.0 > 0.0
            && self.placement_half_extents.0 <= TABLE_HALF_EXTENTS[0]
            && self.placement_half_extents.1 > 0.0
            && self.placement_half_extents.1 <= TABLE_HALF_EXTENTS[1]
            && self.clearance >= 0.0
            && (0.0..=1.0).contains(&self.wide_fraction)
            && 0.0 < self.elevation_deg.0
            && self.elevation_deg.0 <= self.elevation_deg.1
            && self.elevation_deg.1 < 90.0
            && 0.0 < self.distance.0
            && self.distance.0 <= self.distance.1
            && (0.0..=180.0).contains(&self.max_yaw_deg)
            && match self.source {
                ObjectSource::Mixed { ycb_fraction, .. } => (0.0..=1.0).contains(&ycb_fraction),
                _ => true,
            };
        if !ok {
            return Err(Error::invalid(
                "generator config",
                format!("out of range: {self:?}"),
            ));
        }
        Ok(())
    }
}

/// Generates the scene of `seed`: the same seed and config give the same scene bit for bit.
/// Primitives only; a YCB source is an error here (use [`generate_with`]).
pub fn generate(seed: u64, config: &GeneratorConfig) -> Result<Scene> {
    generate_with(seed, config, None)
}

/// [`generate`] with the YCB library a YCB source draws from; it must hold the config's split.
/// With [`ObjectSource::Primitives`] the library is not used and the scene equals `generate`'s.
pub fn generate_with(
    seed: u64,
    config: &GeneratorConfig,
    library: Option<&YcbLibrary>,
) -> Result<Scene> {
    config.validate()?;
    let library = match (config.source.split(), library) {
        (None, _) => None,
        (Some(split), Some(lib)) if lib.split() == split && !lib.objects().is_empty() => Some(lib),
        (Some(split), other) => {
            return Err(Error::invalid(
                "generator config",
                format!(
                    "object source {:?} needs a YCB library of the {} split, got {}",
                    config.source,
                    split.as_str(),
                    other.map_or("none".into(), |l| format!(
                        "the {} split",
                        l.split().as_str()
                    ))
                ),
            ));
        }
    };
    let mut rng = SplitMix64::new(seed);
    let mut camera_rng = rng.fork();
    let mut object_rng = rng.fork();
    let table = Table {
        pose: Pose::identity(),
        half_extents: Vector::from(TABLE_HALF_EXTENTS),
    };
    let count = config.objects.0 + object_rng.below(config.objects.1 - config.objects.0 + 1);
    let mut objects: Vec<SceneObject> = Vec::with_capacity(count);
    for _ in 0..count {
        let label = objects.len() as Label + 1;
        let ycb = match (config.source, library) {
            (ObjectSource::Ycb(_), Some(lib)) => Some(lib),
            (ObjectSource::Mixed { ycb_fraction, .. }, Some(lib))
                if object_rng.uniform() < ycb_fraction =>
            {
                Some(lib)
            }
            _ => None,
        };
        let (shape, resting, kind) = match ycb {
            Some(lib) => {
                let o = &lib.objects()[object_rng.below(lib.objects().len())];
                let r = resting::draw(&o.resting, &mut object_rng)
                    .expect("library objects have stable poses");
                (o.shape.clone(), r.placed(0.0, 0.0, 0.0), o.name.clone())
            }
            None => {
                let (shape, resting) = draw_shape(&mut object_rng, config.wide_fraction)?;
                let kind = shape.kind().to_string();
                (shape, resting, kind)
            }
        };
        for _ in 0..PLACEMENT_TRIES {
            let (hx, hy) = config.placement_half_extents;
            let yaw = Rotation::from_axis_angle(&Vector::z_axis(), object_rng.range(0.0, TAU));
            let x = object_rng.range(-hx, hx);
            let y = object_rng.range(-hy, hy);
            let pose = Pose::from_parts(Vector::new(x, y, 0.0).into(), yaw) * resting;
            if is_free(&shape, &pose, &objects, config.clearance)? {
                objects.push(SceneObject {
                    label,
                    name: format!("{kind}_{label}"),
                    shape,
                    pose,
                });
                break;
            }
        }
    }
    let camera = Camera::simulated_sensor(draw_camera_pose(&mut camera_rng, config));
    Ok(Scene {
        frame: SceneFrame::Table,
        seed,
        table,
        objects,
        camera,
    })
}

/// A primitive and its resting pose on the plane z = 0 before the random yaw and position.
fn draw_shape(rng: &mut SplitMix64, wide_fraction: Real) -> Result<(ObjectShape, Pose)> {
    let wide = rng.uniform() < wide_fraction;
    let lift =
        |h: Real, rotation: Rotation| Pose::from_parts(Vector::new(0.0, 0.0, h).into(), rotation);
    // Cylinder and capsule axes are local y: Rx(π/2) stands them up, Rz(π/2) lays them down.
    let upright = Rotation::from_axis_angle(&Vector::x_axis(), FRAC_PI_2);
    let on_side = Rotation::from_axis_angle(&Vector::z_axis(), FRAC_PI_2);
    let kind = rng.below(100);
    Ok(if kind < 35 {
        let mut half = Vector::new(
            rng.range(0.015, 0.0375),
            rng.range(0.015, 0.0375),
            rng.range(0.015, 0.07),
        );
        if wide {
            half[rng.below(3)] = rng.range(0.05, 0.08);
        }
        // Any of the six faces down: the box rests on it with its center at that half extent.
        let face = rng.below(6);
        let down =
            [Vector::x(), Vector::y(), Vector::z()][face % 3] * if face < 3 { -1.0 } else { 1.0 };
        let rotation = Rotation::rotation_between(&down, &-Vector::z())
            .unwrap_or_else(|| Rotation::from_axis_angle(&Vector::x_axis(), PI));
        let shape = ObjectShape::cuboid(half)?;
        (shape, lift(half[face % 3], rotation))
    } else if kind < 65 {
        let (radius, half_height) = if wide {
            // A wide flat disc: graspable only across its height.
            (rng.range(0.05, 0.065), rng.range(0.02, 0.035))
        } else {
            (rng.range(0.02, 0.0375), rng.range(0.03, 0.09))
        };
        let shape = ObjectShape::cylinder(radius, half_height)?;
        if rng.uniform() < 0.6 {
            (shape, lift(half_height, upright))
        } else {
            (shape, lift(radius, on_side))
        }
    } else if kind < 80 {
        let radius = rng.range(0.02, 0.0375);
        // A ball is stable in any orientation.
        let rotation = Rotation::from_scaled_axis(rng.unit_vector() * rng.range(0.0, PI));
        (ObjectShape::sphere(radius)?, lift(radius, rotation))
    } else {
        let radius = rng.range(0.015, 0.03);
        let half_height = rng.range(0.02, 0.06);
        (
            ObjectShape::capsule(radius, half_height)?,
            lift(radius, on_side),
        )
    })
}

fn is_free(
    shape: &ObjectShape,
    pose: &Pose,
    placed: &[SceneObject],
    clearance: Real,
) -> Result<bool> {
    let bounds = shape.aabb(pose);
    for other in placed {
        // The bounding boxes' gap bounds the shapes' distance from below: far pairs skip the
        // exact query (a mesh pair's costs a BVH traversal).
        let o = other.shape.aabb(&other.pose);
        let gap = (bounds.mins - o.maxs)
            .sup(&(o.mins - bounds.maxs))
            .sup(&Vector::zeros());
        if gap.norm() >= clearance {
            continue;
        }
        let d = grasp_core::geometry::shape_distance(
            pose,
            placement_proxy(shape),
            &other.pose,
            placement_proxy(&other.shape),
        )?;
        if d < clearance {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The convex shape the clearance is measured on: the shape itself for a primitive, the convex
/// hull for a mesh (GJK on hulls instead of mesh-to-mesh BVH distances per try: a 5-YCB-object
/// scene went from 31 s to 24 ms, `cargo bench --bench ycb`). The hull contains the mesh, so hull distances bound the true ones from
/// below and the clearance holds on the meshes too; objects are not placed inside another's hull
/// (nothing is set into a bowl).
fn placement_proxy(shape: &ObjectShape) -> &dyn grasp_core::math::parry::shape::Shape {
    match shape {
        ObjectShape::Mesh(m) => match m.convex_hull() {
            Some(hull) => hull,
            None => shape.as_shape(),
        },
        _ => shape.as_shape(),
    }
}

/// A camera on the front side (−y) of the table, yawed by at most `max_yaw_deg` around the
/// table's vertical axis, at the sampled elevation and distance, its optical axis through the
/// table center and its image rows parallel to the table (no roll).
pub fn draw_camera_pose(rng: &mut SplitMix64, config: &GeneratorConfig) -> Pose {
    let elevation = rng
        .range(config.elevation_deg.0, config.elevation_deg.1)
        .to_radians();
    let distance = rng.range(config.distance.0, config.distance.1);
    let yaw = rng
        .range(-config.max_yaw_deg, config.max_yaw_deg)
        .to_radians();
    let azimuth = -FRAC_PI_2 + yaw;
    let eye = Point::new(
        distance * elevation.cos() * azimuth.cos(),
        distance * elevation.cos() * azimuth.sin(),
        distance * elevation.sin(),
    );
    look_at(&eye, &Point::origin())
}

/// Optical-frame pose (+z towards `target`, +y down in the image, i.e. towards −z of the world
/// as far as the view allows) of a camera at `eye`; the elevation is below 90°, so the forward
/// axis is never parallel to the world's up.
pub fn look_at(eye: &Point, target: &Point) -> Pose {
    let forward = (target - eye).normalize();
    let up = Vector::z();
    let down = -(up - forward * up.dot(&forward)).normalize();
    // Optical frame: x = y × z (right = down × forward).
    let right = down.cross(&forward);
    let m = na::Matrix3::from_columns(&[right, down, forward]);
    let rotation = Rotation::from_rotation_matrix(&na::Rotation3::from_matrix_unchecked(m));
    Pose::from_parts(eye.coords.into(), rotation)
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::scene::shape::ObjectShape;
    use proptest::prelude::*;

    fn table_distance(scene: &Scene, o: &SceneObject) -> Real {
        ObjectShape::Box(scene.table.slab())
            .distance_to(&scene.table.slab_pose(), &o.shape, &o.pose)
            .unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn scenes_are_deterministic_resting_and_non_overlapping(seed in any::<u64>()) {
            let config = GeneratorConfig::default();
            let scene = generate(seed, &config).unwrap();
            let again = generate(seed, &config).unwrap();
            prop_assert_eq!(format!("{scene:?}"), format!("{again:?}"));
            prop_assert!(scene.validate().is_ok());
            prop_assert!((1..=8).contains(&scene.objects.len()));
            for (i, a) in scene.objects.iter().enumerate() {
                prop_assert_eq!(a.label as usize, i + 1);
                // Resting: touching the table top (exactly by the bounding box, within GJK's
                // tolerance by the distance), not sinking into it.
                let aabb = a.shape.aabb(&a.pose);
                prop_assert!(aabb.mins.z.abs() < 1e-9, "{} lowest z {}", a.name, aabb.mins.z);
                prop_assert!(table_distance(&scene, a) < 1e-6, "{} {:?} table distance {}", a.name, a.shape, table_distance(&scene, a));
                prop_assert!(aabb.maxs.x.abs() < TABLE_HALF_EXTENTS[0]);
                prop_assert!(aabb.maxs.y.abs() < TABLE_HALF_EXTENTS[1]);
                // Stable: a box lies on a face, a cylinder's axis is vertical or horizontal, a
                // capsule's axis horizontal.
                let axes = a.pose.rotation.to_rotation_matrix();
                let vertical = (0..3).filter(|&k| axes[(2, k)].abs() > 1.0 - 1e-12).count();
                let y_up = axes[(2, 1)].abs();
                match &a.shape {
                    ObjectShape::Box(_) => prop_assert_eq!(vertical, 1),
                    ObjectShape::Cylinder(_) => prop_assert!(!(1e-12..=1.0 - 1e-12).contains(&y_up)),
                    ObjectShape::Capsule(_) => prop_assert!(y_up < 1e-12),
                    ObjectShape::Sphere(_) | ObjectShape::Mesh(_) => {}
                }
                for b in &scene.objects[i + 1..] {
                    let d = a.shape.distance_to(&a.pose, &b.shape, &b.pose).unwrap();
                    prop_assert!(d >= config.clearance - 1e-9, "{} and {} are {d} apart", a.name, b.name);
                }
            }
            // Camera: elevation, distance, yaw in range; looking at the table center.
            let eye = scene.camera.pose.translation.vector;
            let distance = eye.norm();
            prop_assert!((0.5..=0.9).contains(&distance));
            let elevation = (eye.z / distance).asin().to_degrees();
            prop_assert!((30.0 - 1e-9..=80.0 + 1e-9).contains(&elevation));
            let yaw = eye.x.atan2(-eye.y).to_degrees();
            prop_assert!(yaw.abs() <= 15.0 + 1e-9);
            let forward = scene.camera.pose.rotation * Vector::z();
            prop_assert!((forward + eye / distance).norm() < 1e-12);
            // No roll: the image x axis is parallel to the table.
            prop_assert!((scene.camera.pose.rotation * Vector::x()).z.abs() < 1e-12);
        }
    }

    #[test]
    fn sizes_are_mostly_graspable_with_some_too_wide() {
        let (mut graspable, mut wide, mut total) = (0, 0, 0);
        for seed in 0..200 {
            for o in generate(seed, &GeneratorConfig::default()).unwrap().objects {
                let e = o.shape.as_shape().compute_local_aabb().extents();
                let mut dims = [e.x, e.y, e.z];
                dims.sort_by(Real::total_cmp);
                total += 1;
                // Fits the 0.085 m opening with margin across its narrowest axis.
                if dims[0] <= 0.075 + 1e-12 {
                    graspable += 1;
                }
                if dims[2] > 0.085 {
                    wide += 1;
                }
            }
        }
        assert_eq!(graspable, total);
        assert!(
            wide > total / 5 && wide < 4 * total / 5,
            "{wide} of {total} exceed the 0.085 m opening on one axis"
        );
    }

    #[test]
    fn camera_looks_at_the_table_center_with_image_down_towards_the_table() {
        let pose = look_at(&Point::new(0.0, -0.5, 0.5), &Point::origin());
        let center = pose.inverse_transform_point(&Point::origin());
        assert!(center.x.abs() < 1e-12 && center.y.abs() < 1e-12 && center.z > 0.0);
        // A point nearer the camera on the table (−y) appears lower in the image (+y).
        assert!(pose.inverse_transform_point(&Point::new(0.0, -0.1, 0.0)).y > 0.0);
        assert!(
            generate(
                1,
                &GeneratorConfig {
                    objects: (3, 2),
                    ..Default::default()
                }
            )
            .is_err()
        );
    }
}
