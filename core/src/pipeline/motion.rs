//! The straight gripper motions around a returned grasp, as MoveIt's pick pipeline takes them
//! (`moveit_msgs/Grasp`'s `pre_grasp_approach` and `post_grasp_retreat`).

use crate::geometry::Plane;
use crate::grasp::Grasp;
use crate::gripper::GripperGeometry;
use crate::math::{Pose, UnitVector, Vector};
use crate::pipeline::GripperTranslation;
use crate::robot::PickTrajectoryConfig;
use crate::task::TaskFrame;

/// The approach: along the gripper's +z, from the pre-grasp the robot check plans through
/// (`PickTrajectoryConfig::approach_distance` behind the grasp). At least the finger length:
/// from any nearer start the fingertips would already be inside the region they close around.
pub fn approach(grasp: &Grasp, gripper: &GripperGeometry) -> GripperTranslation {
    GripperTranslation {
        direction: UnitVector::new_normalize(grasp.approach()),
        desired_distance: PickTrajectoryConfig::default().approach_distance,
        min_distance: gripper.finger_length,
    }
}

/// The retreat: along `direction` as far as the approach came, at least the finger length so
/// that the fingertips clear the surface the object stood on or was held by.
pub fn retreat(direction: UnitVector, gripper: &GripperGeometry) -> GripperTranslation {
    GripperTranslation {
        direction,
        desired_distance: PickTrajectoryConfig::default().approach_distance,
        min_distance: gripper.finger_length,
    }
}

/// Where a grasped object goes first, in the cloud's frame: the task's force direction (the
/// lever pressed, the drawer pulled, the kettle lifted); for a pick, up: the table's normal
/// (it points to the side the objects stand on), else the robot base's +z.
pub fn retreat_direction(
    task_frame: Option<&TaskFrame>,
    table: Option<&Plane>,
    camera_to_base: &Pose,
) -> UnitVector {
    if let Some(frame) = task_frame {
        return frame.force_direction;
    }
    if let Some(table) = table {
        return table.normal;
    }
    UnitVector::new_normalize(camera_to_base.rotation.inverse() * Vector::z())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Point;
    use crate::pipeline::default_camera_to_base;
    use crate::task::task_frame;

    #[test]
    fn a_pick_retreats_up_and_a_task_along_its_force() {
        let camera = default_camera_to_base();
        // The default camera looks straight down: base up is the camera's −z.
        let up = retreat_direction(None, None, &camera);
        assert!((up.into_inner() + Vector::z()).norm() < 1e-12, "{up:?}");
        let table = Plane::new(Vector::new(0.0, -1.0, -1.0), 0.5).unwrap();
        let along_normal = retreat_direction(None, Some(&table), &camera);
        assert_eq!(along_normal, table.normal);
        let frame = task_frame(Point::origin(), Vector::new(0.0, 2.0, 0.0), None).unwrap();
        let pull = retreat_direction(Some(&frame), Some(&table), &camera);
        assert!((pull.into_inner() - Vector::y()).norm() < 1e-12);
    }

    #[test]
    fn the_approach_follows_the_gripper_z_from_the_checked_pre_grasp() {
        let grasp = Grasp {
            pose: Pose::rotation(Vector::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0)),
            width: 0.04,
            score: 1.0,
        };
        let gripper = GripperGeometry::default();
        let a = approach(&grasp, &gripper);
        assert!((a.direction.into_inner() - grasp.approach()).norm() < 1e-12);
        assert_eq!(a.desired_distance, 0.10);
        assert!(a.min_distance > 0.0 && a.min_distance <= a.desired_distance);
    }
}
