//! Functional scenes for the task benchmark (paper Fig. 9): one door handle, drawer pull or
//! kettle of random dimensions near the table center, turned by up to ±30° about the vertical,
//! among primitive clutter from the ordinary generator, seen by a camera on the functional side.

use std::f64::consts::FRAC_PI_2;

use grasp_core::error::Result;
use grasp_core::math::parry::query;
use grasp_core::math::{Point, Pose, Real, Rotation, Vector};
use grasp_core::rng::SplitMix64;
use grasp_core::scene::description::{Camera, Scene};
use grasp_core::scene::shape::{Label, SceneObject};
use grasp_core::task::FunctionalTruth;
use grasp_core::task::{FunctionalKind, FunctionalObject, TaskFrame};

use crate::scene::generate::{GeneratorConfig, generate, look_at};

/// Largest turn of the functional object away from facing the camera side (rad): beyond it the
/// lever or pull is seen edge-on.
pub const MAX_OBJECT_YAW: Real = std::f64::consts::FRAC_PI_6;

/// A generated functional scene and what the task benchmark needs to judge grasps in it.
#[derive(Debug, Clone)]
pub struct FunctionalScene {
    pub scene: Scene,
    pub object: FunctionalObject,
    /// Pose of the object frame in the scene (table) frame.
    pub object_pose: Pose,
    /// The task frame in the scene frame.
    pub task: TaskFrame,
    /// Labels of the object's parts, in `object.parts` order.
    pub part_labels: Vec<Label>,
}

impl FunctionalScene {
    /// Labels of the parts a task-valid grasp may hold.
    pub fn functional_labels(&self) -> Vec<Label> {
        self.object
            .functional_parts()
            .map(|i| self.part_labels[i])
            .collect()
    }

    /// The truth the task's grasps are judged against, in the camera frame.
    pub fn truth(&self) -> FunctionalTruth {
        let to_camera = self.scene.camera.pose.inverse();
        FunctionalTruth {
            kind: self.object.kind,
            object_pose: to_camera * self.object_pose,
            task_frame: self.task.transformed(&to_camera),
            parts: self
                .object
                .parts
                .iter()
                .zip(&self.part_labels)
                .map(|(p, l)| (p.name.to_owned(), *l, p.functional))
                .collect(),
        }
    }
}

/// The functional scene of `seed`: deterministic like [`generate`]. `config.objects` is the
/// clutter drawn around the object (clutter that would overlap the object is left out).
pub fn generate_functional(
    seed: u64,
    kind: FunctionalKind,
    config: &GeneratorConfig,
) -> Result<FunctionalScene> {
    build(seed, kind, config, false)
}

/// [`generate_functional`] with the part profiles drawn as well (flat or round lever, rose or
/// backplate, round or flat bar, flat or round grip: [`FunctionalObject::random_with_profiles`]);
/// everything else is the same scene.
pub fn generate_functional_varied(
    seed: u64,
    kind: FunctionalKind,
    config: &GeneratorConfig,
) -> Result<FunctionalScene> {
    build(seed, kind, config, true)
}

fn build(
    seed: u64,
    kind: FunctionalKind,
    config: &GeneratorConfig,
    varied: bool,
) -> Result<FunctionalScene> {
    let mut rng = SplitMix64::new(seed ^ 0x5eed_f00c_7a11_0000);
    let object = if varied {
        let mut profiles = SplitMix64::new(seed ^ 0x9e0f_11e5_0000_0000);
        FunctionalObject::random_with_profiles(kind, &mut rng, &mut profiles)?
    } else {
        FunctionalObject::random(kind, &mut rng)?
    };
    let yaw = rng.range(-MAX_OBJECT_YAW, MAX_OBJECT_YAW);
    // Set back from the table center (+y) so that clutter can stand in front of it.
    let object_pose = Pose::from_parts(
        Vector::new(rng.range(-0.05, 0.05), rng.range(0.02, 0.08), 0.0).into(),
        Rotation::from_axis_angle(&Vector::z_axis(), yaw),
    );
    let clutter = generate(seed, config)?;
    let placed = object.place(&object_pose, 1);
    let mut objects: Vec<SceneObject> = placed.clone();
    for mut o in clutter.objects {
        let clear = placed.iter().all(|p| {
            query::distance(&p.pose, p.shape.as_shape(), &o.pose, o.shape.as_shape())
                .is_ok_and(|d| d >= config.clearance)
        });
        if clear {
            o.label = objects.len() as Label + 1;
            o.name = format!("{}_{}", o.shape.kind(), o.label);
            objects.push(o);
        }
    }
    let task = object.task.transformed(&object_pose);
    let camera = Camera::simulated_sensor(camera_pose(&mut rng, config, &task.origin));
    let part_labels = placed.iter().map(|p| p.label).collect();
    Ok(FunctionalScene {
        scene: Scene {
            objects,
            camera,
            ..clutter
        },
        object,
        object_pose,
        task,
        part_labels,
    })
}

/// A camera on the −y side at the config's elevation and distance, aimed at the task origin (the
/// handle), so the functional part is in the middle of the image.
fn camera_pose(rng: &mut SplitMix64, config: &GeneratorConfig, target: &Point) -> Pose {
    let elevation = rng
        .range(config.elevation_deg.0, config.elevation_deg.1)
        .to_radians();
    let distance = rng.range(config.distance.0, config.distance.1);
    let azimuth = -FRAC_PI_2
        + rng
            .range(-config.max_yaw_deg, config.max_yaw_deg)
            .to_radians();
    let offset = Vector::new(
        elevation.cos() * azimuth.cos(),
        elevation.cos() * azimuth.sin(),
        elevation.sin(),
    ) * distance;
    look_at(&(target + offset), target)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::noise::NoiseLevel;
    use crate::scene::render::render;

    #[test]
    fn the_functional_part_is_seen_and_nothing_overlaps() {
        let config = GeneratorConfig {
            objects: (1, 4),
            ..GeneratorConfig::default()
        };
        for (i, kind) in FunctionalKind::ALL.into_iter().enumerate() {
            let fs = generate_functional(40 + i as u64, kind, &config).unwrap();
            fs.scene.validate().unwrap();
            let same = generate_functional(40 + i as u64, kind, &config).unwrap();
            assert_eq!(
                fs.scene.to_json(None),
                same.scene.to_json(None),
                "deterministic"
            );
            let n = fs.part_labels.len();
            for a in &fs.scene.objects[n..] {
                for b in &fs.scene.objects[..n] {
                    let d =
                        query::distance(&a.pose, a.shape.as_shape(), &b.pose, b.shape.as_shape())
                            .unwrap();
                    assert!(
                        d >= config.clearance - 1e-9,
                        "{} touches {}",
                        a.name,
                        b.name
                    );
                }
            }
            let frame = render(&fs.scene, NoiseLevel::None, 0).unwrap();
            let cloud = frame.back_project();
            let functional = fs.functional_labels();
            let seen = cloud
                .labels
                .iter()
                .filter(|l| l.is_some_and(|l| functional.contains(&l)))
                .count();
            assert!(
                seen > 200,
                "{kind:?}: only {seen} pixels of the functional part"
            );
        }
    }
}
