//! Hand-built scenes of exact shapes: a camera facing a table, a table-frame scene with boxes on
//! it, prisms and channels; and grasps on them.

use std::f64::consts::PI;

use crate::cloud::io::Intrinsics;
use crate::grasp::Grasp;
use crate::math::{Point, Pose, Real, Rotation, Vector};
use crate::scene::description::{Camera, Scene, SceneFrame, Table};
use crate::scene::mesh::volume_and_centroid;
use crate::scene::shape::{ObjectShape, SceneObject};

/// A camera-frame scene whose table top faces the camera at depth `table_depth`, with a camera
/// of `width`×`height` pixels (the default focal lengths, principal point at the image center).
pub fn facing_table(table_depth: Real, width: u32, height: u32) -> Scene {
    // Rx(π) turns the table normal (+z) towards the camera (−z).
    let top = Pose::from_parts(
        Vector::new(0.0, 0.0, table_depth).into(),
        Rotation::from_axis_angle(&Vector::x_axis(), std::f64::consts::PI),
    );
    Scene {
        frame: SceneFrame::Camera,
        seed: 0,
        table: Table {
            pose: top,
            half_extents: Vector::new(2.0, 2.0, 0.02),
        },
        objects: Vec::new(),
        camera: Camera {
            pose: Pose::identity(),
            width,
            height,
            intrinsics: Intrinsics {
                cx: width as Real / 2.0,
                cy: height as Real / 2.0,
                ..Intrinsics::SIMULATED_SENSOR
            },
        },
    }
}

/// A scene object named after its shape kind and label.
pub fn object(label: u32, shape: ObjectShape, pose: Pose) -> SceneObject {
    SceneObject {
        label,
        name: format!("{}_{label}", shape.kind()),
        shape,
        pose,
    }
}

/// A closed prism: the polygon `ring` of the (x, z) plane (listed counter-clockwise in (x, z)),
/// extruded over y ∈ [−half_depth, half_depth], its two caps triangulated by `caps` (index
/// triples into `ring`, counter-clockwise in (x, z)). Faces are turned outward by the sign of the
/// enclosed volume.
pub fn prism(ring: &[(Real, Real)], caps: &[[u32; 3]], half_depth: Real) -> ObjectShape {
    let n = ring.len() as u32;
    let mut vertices: Vec<Point> = ring
        .iter()
        .map(|&(x, z)| Point::new(x, half_depth, z))
        .collect();
    vertices.extend(ring.iter().map(|&(x, z)| Point::new(x, -half_depth, z)));
    let mut faces: Vec<[u32; 3]> = caps.to_vec();
    faces.extend(caps.iter().map(|&[a, b, c]| [c + n, b + n, a + n]));
    for i in 0..n {
        let j = (i + 1) % n;
        faces.push([j, i, i + n]);
        faces.push([j, i + n, j + n]);
    }
    if volume_and_centroid(&vertices, &faces).is_none() {
        for f in &mut faces {
            f.swap(1, 2);
        }
    }
    ObjectShape::mesh(vertices, faces).unwrap()
}

/// A U-shaped channel standing open side up: outer width 2·`half_width` along x, walls and floor
/// `wall` thick, `height` tall (z from 0), `2·half_depth` deep along y. Non-convex: the slot
/// between the walls is outside the solid but inside its convex hull.
pub fn u_channel(half_width: Real, wall: Real, height: Real, half_depth: Real) -> ObjectShape {
    let (a, t, h) = (half_width, wall, height);
    // The floor's top edge carries the walls' inner corners and the points (±a, t) on the outer
    // sides, so that the caps split into a floor and two walls without T-junctions.
    let ring = [
        (-a, 0.0),   // 0
        (a, 0.0),    // 1
        (a, t),      // 2
        (a, h),      // 3
        (a - t, h),  // 4
        (a - t, t),  // 5
        (-a + t, t), // 6
        (-a + t, h), // 7
        (-a, h),     // 8
        (-a, t),     // 9
    ];
    let caps = [
        // floor: 0 1 2 5 6 9
        [0, 1, 2],
        [0, 2, 5],
        [0, 5, 6],
        [0, 6, 9],
        // right wall: 5 2 3 4
        [5, 2, 3],
        [5, 3, 4],
        // left wall: 9 6 7 8
        [9, 6, 7],
        [9, 7, 8],
    ];
    prism(&ring, &caps, half_depth)
}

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
