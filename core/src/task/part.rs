//! The third condition of the task filter (eq. 2.13, DESIGN.md §4 stage 11): the grasp holds the
//! functional part (the lever, not the door leaf; the bar, not the cabinet; the handle grip, not
//! the kettle body), judged against the registered model's part labels placed in the cloud frame.

use crate::math::{Point, Pose, Real, UnitVector, Vector};
use crate::scene::shape::ObjectShape;
use crate::task::FunctionalObject;

/// How far (m) a pad contact may lie from the registered functional part and still be on it.
///
/// The sum of what separates an observed contact from the model's surface when the grasp does
/// hold the part: the registration error the model library is held to (5 mm, DESIGN.md §6), the
/// contact patch's own offset (the mean of the points within the scene filter's 3 mm contact
/// band, at normal-light noise σ = 1.5 mm), rounded up to 1 cm. It stays below the gaps a
/// grasp beside the part would have to close: the lever and the bar stand 45–60 and 25–35 mm off
/// their leaf and cabinet (`task::functional`), and the kettle's grip bar 40–50 mm off its body.
/// What it does not cover is a real object larger than the nominal model: a contact on the
/// last centimeters of a 14 cm lever registered as the nominal 12 cm one counts as off the part,
/// a refusal, never a false acceptance.
pub const PART_TOLERANCE: Real = 0.01;

/// The functional parts of a registered object, in the cloud frame.
#[derive(Debug, Clone)]
pub struct PartGeometry {
    parts: Vec<(&'static str, ObjectShape, Pose)>,
    tolerance: Real,
}

impl PartGeometry {
    /// The functional parts of `object` (object frame) placed by `pose` (object → cloud).
    pub fn new(object: &FunctionalObject, pose: &Pose) -> Self {
        let parts = object
            .functional_parts()
            .map(|i| {
                let p = &object.parts[i];
                (p.name, p.shape.clone(), pose * p.pose)
            })
            .collect();
        Self {
            parts,
            tolerance: PART_TOLERANCE,
        }
    }

    pub fn with_tolerance(self, tolerance: Real) -> Self {
        Self { tolerance, ..self }
    }

    pub fn tolerance(&self) -> Real {
        self.tolerance
    }

    /// Names of the functional parts (`lever`, `bar`, `handle`).
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.parts.iter().map(|(name, _, _)| *name)
    }

    /// Distance (m) from `p` to the nearest functional part (0 inside).
    pub fn distance(&self, p: &Point) -> Real {
        self.parts
            .iter()
            .map(|(_, shape, pose)| shape.distance_to_point(pose, p))
            .fold(Real::INFINITY, Real::min)
    }

    /// The long axis of the functional part, cloud frame, when there is one part and it is
    /// elongated (a side at least twice each other: the drawer's bar, the kettle's grip, the
    /// lever); `None` otherwise.
    pub fn long_axis(&self) -> Option<UnitVector> {
        let [(_, shape, pose)] = self.parts.as_slice() else {
            return None;
        };
        let half = match shape {
            // parry's cylinders run along local y.
            ObjectShape::Cylinder(c) => Vector::new(c.radius, c.half_height, c.radius),
            ObjectShape::Box(c) => c.half_extents,
            _ => return None,
        };
        let long = half.imax();
        let elongated = (0..3).all(|k| k == long || half[long] >= 2.0 * half[k]);
        elongated.then(|| UnitVector::new_normalize(pose.rotation * Vector::ith(long, 1.0)))
    }

    /// The closing axis nearest `closing` that puts the pads flat on the functional part's
    /// faces, cloud frame: a box's face normal, or for a cylinder the direction ⟂ its axis.
    /// `None` with several functional parts or another shape. A pad a few degrees off a face
    /// of a part 12–20 mm across touches it first at its opposite ends, where force closure
    /// needs μ ≈ 1; the registered part's faces are known to the registration's error (a
    /// degree), its observed normals only to their blend with the neighbouring faces.
    pub fn face_axis(&self, closing: &Vector) -> Option<UnitVector> {
        let [(_, shape, pose)] = self.parts.as_slice() else {
            return None;
        };
        let axes = [0, 1, 2].map(|k| pose.rotation * Vector::ith(k, 1.0));
        let along = match shape {
            ObjectShape::Box(_) => {
                let k = (0..3).max_by(|&a, &b| {
                    axes[a]
                        .dot(closing)
                        .abs()
                        .total_cmp(&axes[b].dot(closing).abs())
                })?;
                axes[k]
            }
            // parry's cylinders run along local y.
            ObjectShape::Cylinder(_) => closing - axes[1] * axes[1].dot(closing),
            _ => return None,
        };
        UnitVector::try_new(along, 1e-6)
    }

    /// Whether both pad contacts lie within the tolerance of a functional part: one pad on the
    /// lever and the other on the leaf behind it is not a grasp of the lever.
    pub fn holds(&self, contacts: &[Point; 2]) -> bool {
        contacts.iter().all(|c| self.distance(c) <= self.tolerance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::Grasp;
    use crate::math::{Rotation, Vector, na};
    use crate::task::FunctionalKind;
    use crate::task::{TaskDescriptor, TaskFailure, assess};

    /// A grasp closing along `closing`, approaching along `approach`, centered at `at`.
    fn grasp(at: Point, closing: Vector, approach: Vector) -> Grasp {
        let y = approach.cross(&closing);
        let rotation = Rotation::from_matrix(&na::Matrix3::from_columns(&[closing, y, approach]));
        Grasp {
            pose: Pose::from_parts(at.coords.into(), rotation),
            width: 0.03,
            score: 1.0,
        }
    }

    #[test]
    fn a_grasp_on_the_door_leaf_fails_on_part_and_one_on_the_lever_passes() {
        let door = FunctionalObject::nominal(FunctionalKind::DoorHandle).unwrap();
        // Placed in a camera-like frame: turned and moved, so nothing holds by accident of axes.
        let pose = Pose::from_parts(
            Vector::new(0.1, -0.05, 0.7).into(),
            Rotation::from_euler_angles(-1.9, 0.2, 0.4),
        );
        let parts = PartGeometry::new(&door, &pose);
        assert_eq!(parts.names().collect::<Vec<_>>(), ["lever"]);
        let frame = door.task.transformed(&pose);
        let descriptor = TaskDescriptor::builtin(FunctionalKind::DoorHandle);
        let lever = door.parts.iter().find(|p| p.name == "lever").unwrap();
        let half = match &lever.shape {
            ObjectShape::Box(c) => c.half_extents,
            other => panic!("lever is a {}", other.kind()),
        };
        // Closing vertically across the lever near its free end, approaching the door (+y).
        let center = lever.pose * Point::new(-0.5 * half.x + 0.01, 0.0, 0.0);
        let on_lever = grasp(
            pose * center,
            pose.rotation * Vector::z(),
            pose.rotation * Vector::y(),
        );
        let contacts = [
            pose * (center - Vector::z() * half.z),
            pose * (center + Vector::z() * half.z),
        ];
        let ok = assess(&on_lever, &descriptor, &frame, parts.holds(&contacts));
        assert_eq!(ok.failure, None, "{ok:?}");
        // The same closing direction and lever arm on the leaf's free edge, pinching the leaf
        // from its side face to ... its other side: the direction and torque hold, the part
        // does not.
        let leaf = door.parts.iter().find(|p| p.name == "leaf").unwrap();
        let leaf_half = match &leaf.shape {
            ObjectShape::Box(c) => c.half_extents,
            other => panic!("leaf is a {}", other.kind()),
        };
        let edge = leaf.pose * Point::new(-leaf_half.x, 0.0, center.z - leaf.pose.translation.z);
        let on_leaf = grasp(
            pose * edge,
            pose.rotation * Vector::z(),
            pose.rotation * Vector::x(),
        );
        let leaf_contacts = [
            pose * (edge - Vector::z() * 0.01),
            pose * (edge + Vector::z() * 0.01),
        ];
        assert!(!parts.holds(&leaf_contacts));
        let bad = assess(&on_leaf, &descriptor, &frame, parts.holds(&leaf_contacts));
        assert_eq!(bad.failure, Some(TaskFailure::Part), "{bad:?}");
        // One pad on the lever and one on the leaf face behind it is not a grasp of the lever.
        let face = leaf.pose * Point::new(center.x - leaf.pose.translation.x, -leaf_half.y, 0.0);
        assert!(!parts.holds(&[contacts[0], pose * face]));
    }

    #[test]
    fn the_tolerance_is_a_distance_to_the_part_surface() {
        let drawer = FunctionalObject::nominal(FunctionalKind::DrawerPull).unwrap();
        let parts = PartGeometry::new(&drawer, &Pose::identity());
        let bar = drawer.parts.iter().find(|p| p.name == "bar").unwrap();
        let radius = match &bar.shape {
            ObjectShape::Cylinder(c) => c.radius,
            other => panic!("bar is a {}", other.kind()),
        };
        let axis_point = bar.pose * Point::origin();
        assert_eq!(parts.distance(&axis_point), 0.0);
        let just_in = axis_point + Vector::z() * (radius + PART_TOLERANCE - 1e-4);
        let just_out = axis_point + Vector::z() * (radius + PART_TOLERANCE + 1e-4);
        assert!(parts.holds(&[just_in, axis_point]));
        assert!(!parts.holds(&[just_out, axis_point]));
        let strict = parts.clone().with_tolerance(0.001);
        assert!(!strict.holds(&[just_in, axis_point]));
        // The bar runs along the drawer's x; the kettle's grip stands vertical.
        let along = parts.long_axis().unwrap();
        assert!(
            (along.dot(&Vector::x()).abs() - 1.0).abs() < 1e-12,
            "{along:?}"
        );
        // Across the bar: the closing direction made ⟂ its axis; the box grip: its face normal.
        let tilted = Vector::new(0.3, 0.0, 1.0);
        let across = parts.face_axis(&tilted).unwrap();
        assert!(
            (across.into_inner() - Vector::z()).norm() < 1e-9,
            "{across:?}"
        );
        let kettle = FunctionalObject::nominal(FunctionalKind::KettleHandle).unwrap();
        let grip = PartGeometry::new(&kettle, &Pose::identity());
        let face = grip.face_axis(&Vector::new(-1.0, 0.2, 0.1)).unwrap();
        assert!(
            (face.into_inner().abs() - Vector::x()).norm() < 1e-9,
            "{face:?}"
        );
        let along = grip.long_axis().unwrap();
        assert!(
            (along.dot(&Vector::z()).abs() - 1.0).abs() < 1e-12,
            "{along:?}"
        );
    }
}
