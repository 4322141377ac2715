//! Procedural functional objects for the task benchmark and the registration model library: a
//! door panel with a lever handle, a cabinet with a drawer bar pull, a kettle with a handle
//! (DESIGN.md §8; the paper's §2.3 tasks). Each has varied dimensions and part profiles (flat
//! or round lever, rose or backplate, round or flat bar, flat or round grip) drawn from a seed,
//! named parts (which one is the functional part), and a known task frame. The nominal object
//! (the model library's) has the first profile of each, as do [`FunctionalObject::random`]'s.
//!
//! Object frame: the table frame of the object's footprint (z up, origin on the table surface
//! under the object), the functional side facing −y, which is where the benchmark's cameras
//! stand (`generate::draw_camera_pose`).

use std::f64::consts::FRAC_PI_2;

use crate::error::Result;
use crate::math::{Point, Pose, Real, Rotation, Vector};
use crate::rng::SplitMix64;
use crate::scene::shape::{Label, ObjectShape, SceneObject};
use crate::task::{FunctionalKind, TaskFrame};

/// One rigid part of a functional object, posed in the object frame.
#[derive(Debug, Clone)]
pub struct FunctionalPart {
    /// Part name (`leaf`, `rose`, `lever`, `cabinet`, `post`, `bar`, `body`, `handle`, ...).
    pub name: &'static str,
    /// Whether a grasp on this part serves the task (the part test of DESIGN.md §4 stage 11).
    pub functional: bool,
    pub shape: ObjectShape,
    pub pose: Pose,
}

/// A functional object: its parts and its task frame, in the object frame.
#[derive(Debug, Clone)]
pub struct FunctionalObject {
    pub kind: FunctionalKind,
    pub parts: Vec<FunctionalPart>,
    pub task: TaskFrame,
}

impl FunctionalObject {
    /// The object with its nominal dimensions (the middle of every range): the one the model
    /// library ships for registration.
    pub fn nominal(kind: FunctionalKind) -> Result<Self> {
        Self::build(kind, &mut Dimensions::Nominal)
    }

    /// An object with dimensions drawn uniformly from the documented ranges, with the nominal
    /// part profiles.
    pub fn random(kind: FunctionalKind, rng: &mut SplitMix64) -> Result<Self> {
        Self::build(
            kind,
            &mut Dimensions::Random {
                sizes: rng,
                profiles: None,
            },
        )
    }

    /// [`FunctionalObject::random`] with the part profiles drawn too, from their own stream
    /// (`sizes` draws the same dimensions either way).
    pub fn random_with_profiles(
        kind: FunctionalKind,
        sizes: &mut SplitMix64,
        profiles: &mut SplitMix64,
    ) -> Result<Self> {
        Self::build(
            kind,
            &mut Dimensions::Random {
                sizes,
                profiles: Some(profiles),
            },
        )
    }

    fn build(kind: FunctionalKind, dims: &mut Dimensions) -> Result<Self> {
        match kind {
            FunctionalKind::DoorHandle => door_handle(dims),
            FunctionalKind::DrawerPull => drawer_pull(dims),
            FunctionalKind::KettleHandle => kettle_handle(dims),
        }
    }

    /// The parts as scene objects placed at `pose` (object frame → scene frame), labelled
    /// `first_label`, `first_label + 1`, ... and named `<task>/<part>`.
    pub fn place(&self, pose: &Pose, first_label: Label) -> Vec<SceneObject> {
        self.parts
            .iter()
            .zip(first_label..)
            .map(|(part, label)| SceneObject {
                label,
                name: format!("{}/{}", self.kind.as_str(), part.name),
                shape: part.shape.clone(),
                pose: pose * part.pose,
            })
            .collect()
    }

    /// Indices of the functional parts, in `parts` order.
    pub fn functional_parts(&self) -> impl Iterator<Item = usize> + '_ {
        self.parts
            .iter()
            .enumerate()
            .filter(|(_, p)| p.functional)
            .map(|(i, _)| i)
    }
}

/// Where the dimensions come from: the middle of each range, or a uniform draw; the part
/// profiles: the first of each, or a uniform draw from a stream of their own.
enum Dimensions<'a> {
    Nominal,
    Random {
        sizes: &'a mut SplitMix64,
        profiles: Option<&'a mut SplitMix64>,
    },
}

impl Dimensions<'_> {
    fn draw(&mut self, lo: Real, hi: Real) -> Real {
        match self {
            Dimensions::Nominal => 0.5 * (lo + hi),
            Dimensions::Random { sizes, .. } => sizes.range(lo, hi),
        }
    }

    /// A profile of a part (its cross-section), one of `n`.
    fn profile(&mut self, n: usize) -> usize {
        match self {
            Dimensions::Random {
                profiles: Some(rng),
                ..
            } => rng.below(n),
            _ => 0,
        }
    }
}

fn part(name: &'static str, functional: bool, shape: ObjectShape, pose: Pose) -> FunctionalPart {
    FunctionalPart {
        name,
        functional,
        shape,
        pose,
    }
}

fn at(x: Real, y: Real, z: Real) -> Pose {
    Pose::translation(x, y, z)
}

/// parry's cylinders run along local y; these turn them to run along x or z.
fn along_x(x: Real, y: Real, z: Real) -> Pose {
    Pose::from_parts(
        Vector::new(x, y, z).into(),
        Rotation::from_axis_angle(&Vector::z_axis(), FRAC_PI_2),
    )
}

fn along_z(x: Real, y: Real, z: Real) -> Pose {
    Pose::from_parts(
        Vector::new(x, y, z).into(),
        Rotation::from_axis_angle(&Vector::x_axis(), FRAC_PI_2),
    )
}

/// A door panel standing on the table with a lever handle on its −y face. Dimensions follow
/// residential lever sets (EN 1906-style: spindle height ~ half the panel here, lever 100–140 mm,
/// 45–60 mm projection from the leaf, 50–70 mm backset from the free edge).
fn door_handle(d: &mut Dimensions) -> Result<FunctionalObject> {
    let width = d.draw(0.30, 0.45);
    let thickness = d.draw(0.03, 0.04);
    let height = d.draw(0.35, 0.50);
    let backset = d.draw(0.05, 0.07);
    let projection = d.draw(0.045, 0.06);
    let lever_length = d.draw(0.10, 0.14);
    let lever_depth = d.draw(0.016, 0.02);
    let lever_height = d.draw(0.012, 0.018);
    let spindle_z = d.draw(0.45, 0.6) * height;
    // Lever sets come with a round rose or a rectangular backplate, and with flat or round
    // levers (EN 1906 covers both).
    let backplate = d.profile(2) == 1;
    let round_lever = d.profile(2) == 1;
    let face = -0.5 * thickness;
    // The spindle sits `backset` in from the free edge (+x); the lever points towards the hinge.
    let spindle_x = 0.5 * width - backset;
    let lever_y = face - projection + 0.5 * lever_depth;
    let parts = vec![
        part(
            "leaf",
            false,
            ObjectShape::cuboid(Vector::new(0.5 * width, 0.5 * thickness, 0.5 * height))?,
            at(0.0, 0.0, 0.5 * height),
        ),
        if backplate {
            // A 45 mm × 180 mm backplate, 8 mm proud of the leaf.
            part(
                "rose",
                false,
                ObjectShape::cuboid(Vector::new(0.0225, 0.004, 0.09))?,
                at(spindle_x, face - 0.004, spindle_z),
            )
        } else {
            part(
                "rose",
                false,
                ObjectShape::cylinder(0.025, 0.005)?,
                at(spindle_x, face - 0.005, spindle_z),
            )
        },
        part(
            "neck",
            false,
            ObjectShape::cylinder(0.009, 0.5 * projection)?,
            at(spindle_x, face - 0.5 * projection, spindle_z),
        ),
        if round_lever {
            part(
                "lever",
                true,
                ObjectShape::cylinder(0.5 * lever_depth, 0.5 * lever_length)?,
                along_x(spindle_x - 0.5 * lever_length + 0.009, lever_y, spindle_z),
            )
        } else {
            part(
                "lever",
                true,
                ObjectShape::cuboid(Vector::new(
                    0.5 * lever_length,
                    0.5 * lever_depth,
                    0.5 * lever_height,
                ))?,
                at(spindle_x - 0.5 * lever_length + 0.009, lever_y, spindle_z),
            )
        },
    ];
    Ok(FunctionalObject {
        kind: FunctionalKind::DoorHandle,
        parts,
        task: TaskFrame {
            origin: Point::new(spindle_x, face, spindle_z),
            // The spindle runs along the leaf's normal; pressing the lever down turns it.
            rotation_axis: Some(-Vector::y_axis()),
            force_direction: -Vector::z_axis(),
        },
    })
}

/// A cabinet with a bar pull on its −y front (furniture bar pulls: 96–160 mm hole spacing,
/// 10–14 mm bar, 25–35 mm standoff).
fn drawer_pull(d: &mut Dimensions) -> Result<FunctionalObject> {
    let width = d.draw(0.30, 0.45);
    let depth = d.draw(0.25, 0.35);
    let height = d.draw(0.15, 0.25);
    let bar_length = d.draw(0.10, 0.16);
    let bar_radius = d.draw(0.005, 0.007);
    let standoff = d.draw(0.025, 0.035);
    // Bar pulls are round or flat (rectangular) in section.
    let flat_bar = d.profile(2) == 1;
    let face = -0.5 * depth;
    let z = 0.5 * height;
    let bar_y = face - standoff;
    let post_x = 0.5 * bar_length - 0.012;
    let post = |x: Real| -> Result<FunctionalPart> {
        Ok(part(
            "post",
            false,
            ObjectShape::cylinder(0.005, 0.5 * standoff)?,
            at(x, face - 0.5 * standoff, z),
        ))
    };
    let parts = vec![
        part(
            "cabinet",
            false,
            ObjectShape::cuboid(Vector::new(0.5 * width, 0.5 * depth, 0.5 * height))?,
            at(0.0, 0.0, 0.5 * height),
        ),
        post(-post_x)?,
        post(post_x)?,
        if flat_bar {
            part(
                "bar",
                true,
                ObjectShape::cuboid(Vector::new(0.5 * bar_length, bar_radius, 1.5 * bar_radius))?,
                at(0.0, bar_y, z),
            )
        } else {
            part(
                "bar",
                true,
                ObjectShape::cylinder(bar_radius, 0.5 * bar_length)?,
                along_x(0.0, bar_y, z),
            )
        },
    ];
    Ok(FunctionalObject {
        kind: FunctionalKind::DrawerPull,
        parts,
        task: TaskFrame {
            origin: Point::new(0.0, bar_y, z),
            rotation_axis: None,
            // Pull the drawer out along the front's outward normal.
            force_direction: -Vector::y_axis(),
        },
    })
}

/// A kettle: a vertical body, a loop handle on +x (grip bar 90–120 mm long with 40–50 mm of
/// finger clearance, the range of household kettles), a spout on −x and a lid knob.
fn kettle_handle(d: &mut Dimensions) -> Result<FunctionalObject> {
    let radius = d.draw(0.07, 0.09);
    let half_height = d.draw(0.07, 0.10);
    let grip_length = d.draw(0.09, 0.12);
    let clearance = d.draw(0.04, 0.05);
    // Kettle grips are moulded flat-sided or round.
    let round_grip = d.profile(2) == 1;
    let grip_x = radius + clearance + 0.01;
    let top = 2.0 * half_height - 0.015;
    let grip_z = top - 0.5 * grip_length;
    let link = |z: Real| -> Result<FunctionalPart> {
        // Horizontal links from the body wall out to the grip bar: part of the handle, but a
        // grasp there cannot enclose it, so they do not count as the functional part.
        let inner = radius - 0.01;
        Ok(part(
            "handle_link",
            false,
            ObjectShape::cuboid(Vector::new(0.5 * (grip_x - inner), 0.0125, 0.01))?,
            at(0.5 * (grip_x + inner), 0.0, z),
        ))
    };
    let parts = vec![
        part(
            "body",
            false,
            ObjectShape::cylinder(radius, half_height)?,
            along_z(0.0, 0.0, half_height),
        ),
        link(top)?,
        if round_grip {
            part(
                "handle",
                true,
                ObjectShape::cylinder(0.011, 0.5 * grip_length)?,
                along_z(grip_x, 0.0, grip_z),
            )
        } else {
            part(
                "handle",
                true,
                ObjectShape::cuboid(Vector::new(0.01, 0.0125, 0.5 * grip_length))?,
                at(grip_x, 0.0, grip_z),
            )
        },
        link(top - grip_length)?,
        part(
            "spout",
            false,
            ObjectShape::cylinder(0.012, 0.04)?,
            Pose::from_parts(
                Vector::new(-radius - 0.02, 0.0, 0.9 * half_height).into(),
                // Tilted 45° up and out of the body on −x.
                Rotation::from_axis_angle(&Vector::y_axis(), FRAC_PI_2 * 0.5)
                    * Rotation::from_axis_angle(&Vector::z_axis(), FRAC_PI_2),
            ),
        ),
        part(
            "knob",
            false,
            ObjectShape::sphere(0.015)?,
            at(0.0, 0.0, 2.0 * half_height + 0.01),
        ),
    ];
    Ok(FunctionalObject {
        kind: FunctionalKind::KettleHandle,
        parts,
        task: TaskFrame {
            origin: Point::new(grip_x, 0.0, grip_z),
            rotation_axis: None,
            // Lift straight up by the handle.
            force_direction: Vector::z_axis(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::parry::query;

    fn distance(a: &FunctionalPart, b: &FunctionalPart) -> Real {
        query::distance(&a.pose, a.shape.as_shape(), &b.pose, b.shape.as_shape()).unwrap()
    }

    #[test]
    fn every_object_stands_on_the_table_and_is_one_connected_piece() {
        let mut rng = SplitMix64::new(3);
        for kind in FunctionalKind::ALL {
            for _ in 0..50 {
                let object = FunctionalObject::random(kind, &mut rng).unwrap();
                let lowest = object
                    .parts
                    .iter()
                    .map(|p| p.shape.aabb(&p.pose).mins.z)
                    .fold(Real::INFINITY, Real::min);
                assert!(lowest.abs() < 1e-9, "{kind:?} lowest z {lowest}");
                // Connected: every part touches (within 0.5 mm) some other part.
                for (i, a) in object.parts.iter().enumerate() {
                    let nearest = object
                        .parts
                        .iter()
                        .enumerate()
                        .filter(|(j, _)| *j != i)
                        .map(|(_, b)| distance(a, b))
                        .fold(Real::INFINITY, Real::min);
                    assert!(
                        nearest < 5e-4,
                        "{kind:?} part {} floats {nearest} m",
                        a.name
                    );
                }
                assert!(object.functional_parts().count() >= 1);
            }
        }
    }

    #[test]
    fn drawn_profiles_stay_connected_and_keep_the_sizes_stream() {
        for kind in FunctionalKind::ALL {
            let (mut a, mut b) = (SplitMix64::new(9), SplitMix64::new(9));
            let mut profiles = SplitMix64::new(10);
            let mut kinds = std::collections::BTreeSet::new();
            for _ in 0..20 {
                let plain = FunctionalObject::random(kind, &mut a).unwrap();
                let varied =
                    FunctionalObject::random_with_profiles(kind, &mut b, &mut profiles).unwrap();
                assert_eq!(plain.task.origin, varied.task.origin, "{kind:?}");
                let f = varied.functional_parts().next().unwrap();
                kinds.insert(varied.parts[f].shape.kind());
                for (i, p) in varied.parts.iter().enumerate() {
                    let nearest = varied
                        .parts
                        .iter()
                        .enumerate()
                        .filter(|(j, _)| *j != i)
                        .map(|(_, q)| distance(p, q))
                        .fold(Real::INFINITY, Real::min);
                    assert!(nearest < 5e-4, "{kind:?} {} floats", p.name);
                }
            }
            assert_eq!(kinds.len(), 2, "{kind:?}: {kinds:?}");
        }
    }

    #[test]
    fn functional_parts_leave_room_for_the_default_gripper() {
        // The fingers (10 mm thick) must fit between the functional part and whatever it is
        // mounted on, or no grasp of the task exists.
        let finger = 0.010;
        for kind in FunctionalKind::ALL {
            let object = FunctionalObject::nominal(kind).unwrap();
            let mount = match kind {
                FunctionalKind::DoorHandle => "leaf",
                FunctionalKind::DrawerPull => "cabinet",
                FunctionalKind::KettleHandle => "body",
            };
            let mount = object.parts.iter().find(|p| p.name == mount).unwrap();
            for i in object.functional_parts() {
                let gap = distance(&object.parts[i], mount);
                assert!(
                    gap > finger,
                    "{kind:?}: {} is {gap} m from the mount",
                    object.parts[i].name
                );
            }
        }
    }

    #[test]
    fn task_frames_point_the_documented_way_and_move_with_the_object() {
        let door = FunctionalObject::nominal(FunctionalKind::DoorHandle).unwrap();
        let lever = door.parts.iter().find(|p| p.name == "lever").unwrap();
        // The lever's far end is 10–14 cm from the spindle axis: the lever arm of eq. 2.13.
        let far = lever.shape.aabb(&lever.pose).mins.x;
        let arm = door.task.origin.x - far;
        assert!((0.10..0.15).contains(&arm), "lever arm {arm}");
        assert_eq!(door.task.force_direction, -Vector::z_axis());

        let pose = Pose::from_parts(
            Vector::new(0.1, 0.2, 0.0).into(),
            Rotation::from_axis_angle(&Vector::z_axis(), FRAC_PI_2),
        );
        let moved = door.task.transformed(&pose);
        assert!((moved.rotation_axis.unwrap().into_inner() - Vector::x()).norm() < 1e-12);
        assert!((moved.origin - pose * door.task.origin).norm() < 1e-12);
        let placed = door.place(&pose, 5);
        assert_eq!(placed.len(), door.parts.len());
        assert_eq!(placed[3].label, 8);
        assert_eq!(placed[3].name, "door_handle/lever");
    }
}
