//! Hand-built table-frame scenes and grasps for the evaluator's tests.

use std::f64::consts::PI;

use crate::grasp::Grasp;
use crate::math::{Pose, Real, Rotation, Vector};
use crate::scene::{Camera, ObjectShape, Scene, SceneFrame, SceneObject, Table};

/// A table-frame scene (top at z = 0, +z up) with `objects` on it.
pub fn scene(objects: Vec<SceneObject>) -> Scene {
    Scene {
        frame: SceneFrame::Table,
        seed: 0,
        table: Table {
            pose: Pose::identity(),
            half_extents: Vector::new(0.5, 0.4, 0.02),
        },
        objects,
        camera: Camera::simulated_sensor(Pose::from_parts(
            Vector::new(0.0, 0.0, 0.6).into(),
            Rotation::from_axis_angle(&Vector::x_axis(), PI),
        )),
    }
}

pub fn object(label: u32, shape: ObjectShape, pose: Pose) -> SceneObject {
    SceneObject {
        label,
        name: format!("{}_{label}", shape.kind()),
        shape,
        pose,
    }
}

/// A box of half extents `h` resting on the table at (x, y).
pub fn box_on_table(label: u32, x: Real, y: Real, h: Vector) -> SceneObject {
    object(
        label,
        ObjectShape::cuboid(h).unwrap(),
        Pose::translation(x, y, h.z),
    )
}

/// A grasp approaching straight down (TCP +z = −Z) with its TCP at (x, y, z), closing along the
/// world x axis turned by `yaw` about Z.
pub fn top_down(x: Real, y: Real, z: Real, yaw: Real) -> Grasp {
    Grasp {
        pose: Pose::from_parts(
            Vector::new(x, y, z).into(),
            Rotation::from_axis_angle(&Vector::z_axis(), yaw)
                * Rotation::from_axis_angle(&Vector::x_axis(), PI),
        ),
        width: 0.05,
        score: 1.0,
    }
}
