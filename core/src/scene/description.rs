//! A synthetic scene: a table, objects on it and a depth camera, all expressed in one frame.
//!
//! The generator builds scenes in the table frame (table top at z = 0, +z up);
//! [`Scene::in_camera_frame`] re-expresses a scene in the camera's optical frame, which is the
//! frame of the rendered clouds and of the ground truth the tests and the evaluator compare with.

use crate::cloud::io::Intrinsics;
use crate::error::{Error, Result};
use crate::geometry::Plane;
use crate::math::parry::shape::Cuboid;
use crate::math::{Point, Pose, Real, UnitVector, Vector};
use crate::scene::shape::{Label, SceneObject, TABLE_LABEL};

crate::named_enum! {
    /// The frame a scene's poses are expressed in.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum SceneFrame: "scene frame" {
        /// Table top center at the origin, +z the table normal (the generator's frame).
        Table = "table",
        /// The camera's optical frame (+z forward, +x right, +y down); the camera pose is identity.
        Camera = "camera",
    }
}

/// A table: an infinite support plane for stability, and a finite slab for rendering and
/// collisions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table {
    /// Pose of the center of the top surface; its +z axis is the plane normal (pointing to the
    /// side the objects stand on).
    pub pose: Pose,
    /// Half size of the slab along the top frame's x and y, and half its thickness (z).
    pub half_extents: Vector,
}

impl Table {
    /// The top surface as a plane n·p + d = 0, n pointing to the objects (the `table` of
    /// `/evaluate`'s scene).
    pub fn plane(&self) -> Plane {
        let normal = UnitVector::new_normalize(self.pose.rotation * Vector::z());
        Plane::through(&Point::from(self.pose.translation.vector), normal)
    }

    /// Pose of the slab's center (half a thickness below the top surface).
    pub fn slab_pose(&self) -> Pose {
        self.pose * Pose::translation(0.0, 0.0, -self.half_extents.z)
    }

    pub fn slab(&self) -> Cuboid {
        Cuboid::new(self.half_extents)
    }
}

/// A pinhole depth camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Pose of the optical frame in the scene's frame (maps camera points into the scene frame).
    pub pose: Pose,
    pub width: u32,
    pub height: u32,
    pub intrinsics: Intrinsics,
}

impl Camera {
    /// The simulated sensor of DESIGN.md §8: 640×480, fx = fy = 615, cx = 320, cy = 240.
    pub fn simulated_sensor(pose: Pose) -> Self {
        Self {
            pose,
            width: 640,
            height: 480,
            intrinsics: Intrinsics::SIMULATED_SENSOR,
        }
    }

    /// Direction (camera frame, z = 1) of the ray through pixel column `u`, row `v`: the inverse
    /// of the pinhole projection u = fx·x/z + cx, v = fy·y/z + cy used by the depth reader.
    pub fn pixel_direction(&self, u: Real, v: Real) -> Vector {
        let k = &self.intrinsics;
        Vector::new((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0)
    }

    /// Pixel (u, v) a camera-frame point projects to; `None` behind or on the image plane.
    pub fn project(&self, p: &Point) -> Option<(Real, Real)> {
        if p.z <= 0.0 {
            return None;
        }
        let k = &self.intrinsics;
        Some((k.fx * p.x / p.z + k.cx, k.fy * p.y / p.z + k.cy))
    }

    fn validate(&self) -> Result<()> {
        let k = &self.intrinsics;
        let finite = [k.fx, k.fy, k.cx, k.cy].iter().all(|v| v.is_finite());
        if !finite || k.fx <= 0.0 || k.fy <= 0.0 {
            return Err(Error::invalid(
                "camera",
                format!("intrinsics must be finite with positive focal lengths, got {k:?}"),
            ));
        }
        // 4096² is the pixel limit of the depth reader (DecodeLimits::default).
        let pixels = self.width as u64 * self.height as u64;
        if self.width == 0 || self.height == 0 || pixels > 4096 * 4096 {
            return Err(Error::invalid(
                "camera",
                format!(
                    "image must be non-empty and at most 4096² pixels, got {}x{}",
                    self.width, self.height
                ),
            ));
        }
        Ok(())
    }
}

/// A scene with known geometry.
#[derive(Debug, Clone)]
pub struct Scene {
    pub frame: SceneFrame,
    /// The generator seed (0 for hand-built scenes).
    pub seed: u64,
    pub table: Table,
    pub objects: Vec<SceneObject>,
    pub camera: Camera,
}

impl Scene {
    /// Checks the invariants the renderer and the queries rely on: unique object labels ≥ 1, a
    /// usable camera, a table slab with positive finite half extents.
    pub fn validate(&self) -> Result<()> {
        self.camera.validate()?;
        let h = self.table.half_extents;
        if !h.iter().all(|v| v.is_finite() && *v > 0.0) {
            return Err(Error::invalid(
                "table",
                format!("half extents must be positive and finite, got {h:?}"),
            ));
        }
        let mut labels: Vec<Label> = self.objects.iter().map(|o| o.label).collect();
        labels.sort_unstable();
        if labels.first() == Some(&TABLE_LABEL) {
            return Err(Error::invalid(
                "scene objects",
                "object labels must be at least 1 (0 is the table)",
            ));
        }
        if let Some(w) = labels.windows(2).find(|w| w[0] == w[1]) {
            return Err(Error::invalid(
                "scene objects",
                format!("object label {} is used more than once", w[0]),
            ));
        }
        Ok(())
    }

    pub fn object(&self, label: Label) -> Option<&SceneObject> {
        self.objects.iter().find(|o| o.label == label)
    }

    /// The same scene with every pose re-expressed in the camera's optical frame (the camera
    /// pose becomes the identity).
    pub fn in_camera_frame(&self) -> Scene {
        let to_camera = self.camera.pose.inverse();
        Scene {
            frame: SceneFrame::Camera,
            seed: self.seed,
            table: Table {
                pose: to_camera * self.table.pose,
                half_extents: self.table.half_extents,
            },
            objects: self
                .objects
                .iter()
                .map(|o| SceneObject {
                    pose: to_camera * o.pose,
                    ..o.clone()
                })
                .collect(),
            camera: Camera {
                pose: Pose::identity(),
                ..self.camera
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rotation;
    use crate::scene::shape::ObjectShape;

    fn scene() -> Scene {
        let camera_pose = Pose::from_parts(
            Vector::new(0.0, -0.3, 0.5).into(),
            Rotation::from_euler_angles(-2.5, 0.0, 0.1),
        );
        Scene {
            frame: SceneFrame::Table,
            seed: 0,
            table: Table {
                pose: Pose::identity(),
                half_extents: Vector::new(0.5, 0.4, 0.02),
            },
            objects: vec![SceneObject {
                label: 1,
                name: "ball".into(),
                shape: ObjectShape::sphere(0.03).unwrap(),
                pose: Pose::translation(0.05, 0.0, 0.03),
            }],
            camera: Camera::simulated_sensor(camera_pose),
        }
    }

    #[test]
    fn camera_frame_keeps_relative_geometry() {
        let s = scene();
        let c = s.in_camera_frame();
        assert_eq!(c.frame, SceneFrame::Camera);
        assert_eq!(c.camera.pose, Pose::identity());
        // The object's center lies 0.03 above the table plane in both frames.
        let center = Point::from(c.objects[0].pose.translation.vector);
        assert!((c.table.plane().signed_distance(&center) - 0.03).abs() < 1e-12);
        // And the camera sits on the positive side of the table plane.
        assert!(c.table.plane().signed_distance(&Point::origin()) > 0.0);
        let distance =
            |s: &Scene| (s.camera.pose.translation.vector - s.table.pose.translation.vector).norm();
        assert!((distance(&s) - distance(&c)).abs() < 1e-12);
    }

    #[test]
    fn validation_rejects_duplicate_and_table_labels() {
        let mut s = scene();
        assert!(s.validate().is_ok());
        let mut twin = s.objects[0].clone();
        twin.pose = Pose::translation(-0.1, 0.0, 0.03);
        s.objects.push(twin);
        assert!(s.validate().unwrap_err().to_string().contains("label 1"));
        s.objects.truncate(1);
        s.objects[0].label = TABLE_LABEL;
        assert!(s.validate().is_err());
    }

    #[test]
    fn projection_inverts_pixel_direction() {
        let cam = Camera::simulated_sensor(Pose::identity());
        let p = Point::from(cam.pixel_direction(100.0, 400.0) * 0.7);
        let (u, v) = cam.project(&p).unwrap();
        assert!((u - 100.0).abs() < 1e-9 && (v - 400.0).abs() < 1e-9);
        assert!(cam.project(&Point::new(0.0, 0.0, -1.0)).is_none());
    }
}
