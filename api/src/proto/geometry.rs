//! The geometry_msgs-shaped messages (`Point`, `Vector3`, `Quaternion`, `Pose`) to and from the
//! core's math types. A request's geometry is checked here: finite coordinates, a unit
//! quaternion, both parts of a pose present; a response's is written as the core holds it.

use grasp_core::math::{Point, Pose, Real, Rotation, Vector, na};
use grasp_core::{Error, Result};

use crate::fields;
use crate::pb;

/// Largest |‖q‖² − 1| accepted for a request's quaternion before it is normalized: tf2's
/// `QUATERNION_NORMALIZATION_TOLERANCE` (buffer_core.cpp), so that what a ROS transform buffer
/// accepts, graspd accepts.
pub const QUATERNION_NORM_TOLERANCE: Real = 10e-3;

pub fn point_out(p: &Point) -> pb::Point {
    pb::Point {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

pub fn vector_out(v: &Vector) -> pb::Vector3 {
    pb::Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

pub fn pose_out(p: &Pose) -> pb::Pose {
    let q = p.rotation.quaternion();
    pb::Pose {
        position: Some(point_out(&p.translation.vector.into())),
        orientation: Some(pb::Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }),
    }
}

/// A required point: unset or non-finite is an InvalidArgument naming `field`.
pub fn point_in(field: &str, value: Option<pb::Point>) -> Result<Point> {
    let pb::Point { x, y, z } = value.ok_or_else(|| Error::invalid(field, "is required"))?;
    fields::point(field, &[x, y, z])
}

/// A required vector (a direction or an extent), finite.
pub fn vector_in(field: &str, value: Option<pb::Vector3>) -> Result<Vector> {
    let pb::Vector3 { x, y, z } = value.ok_or_else(|| Error::invalid(field, "is required"))?;
    fields::point(field, &[x, y, z]).map(|p| p.coords)
}

/// A required rigid pose: its position and a unit quaternion (x, y, z, w).
pub fn pose_in(field: &str, value: Option<pb::Pose>) -> Result<Pose> {
    let pb::Pose {
        position,
        orientation,
    } = value.ok_or_else(|| Error::invalid(field, "is required"))?;
    let position = point_in(&format!("{field}.position"), position)?;
    let field = format!("{field}.orientation");
    let pb::Quaternion { x, y, z, w } =
        orientation.ok_or_else(|| Error::invalid(&field, "is required"))?;
    let q = na::Quaternion::new(w, x, y, z);
    let norm_squared = q.norm_squared();
    if !norm_squared.is_finite() || (norm_squared - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err(Error::invalid(
            field,
            format!(
                "needs a unit quaternion (x, y, z, w), got ({x}, {y}, {z}, {w}) of norm {}",
                norm_squared.sqrt()
            ),
        ));
    }
    Ok(Pose::from_parts(
        na::Translation3::from(position.coords),
        Rotation::from_quaternion(q),
    ))
}

/// An optional pose: unset is `None`, set is checked as [`pose_in`].
pub fn optional_pose_in(field: &str, value: Option<pb::Pose>) -> Result<Option<Pose>> {
    value.map(|p| pose_in(field, Some(p))).transpose()
}

#[cfg(test)]
mod tests {
    use grasp_core::ErrorKind;
    use proptest::prelude::*;

    use super::*;

    fn quaternion(x: Real, y: Real, z: Real, w: Real) -> Option<pb::Pose> {
        Some(pb::Pose {
            position: Some(pb::Point {
                x: 0.1,
                y: 0.2,
                z: 0.3,
            }),
            orientation: Some(pb::Quaternion { x, y, z, w }),
        })
    }

    #[test]
    fn quaternions_are_x_y_z_w() {
        // 90° about z: (x, y, z, w) = (0, 0, sin 45°, cos 45°).
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let pose = pose_in("p", quaternion(0.0, 0.0, s, s)).unwrap();
        let x = pose.rotation * Vector::x();
        assert!((x - Vector::y()).norm() < 1e-12, "{x}");
        assert_eq!(pose.translation.vector, Vector::new(0.1, 0.2, 0.3));
    }

    #[test]
    fn near_unit_quaternions_are_normalized_and_others_refused() {
        let pose = pose_in("p", quaternion(0.0, 0.0, 0.0, 1.004)).unwrap();
        assert!((pose.rotation.quaternion().norm() - 1.0).abs() < 1e-12);
        for (q, what) in [
            ((0.0, 0.0, 0.0, 0.0), "zero"),
            ((0.0, 0.0, 0.0, 1.1), "too long"),
            ((Real::NAN, 0.0, 0.0, 1.0), "NaN"),
        ] {
            let e = pose_in("robot.camera_to_base", quaternion(q.0, q.1, q.2, q.3)).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::InvalidArgument, "{what}");
            assert_eq!(
                e.field(),
                Some("robot.camera_to_base.orientation"),
                "{what}"
            );
        }
    }

    #[test]
    fn missing_parts_name_the_field() {
        let e = pose_in("obstacles[2].pose", None).unwrap_err();
        assert_eq!(e.field(), Some("obstacles[2].pose"));
        let e = pose_in(
            "init_pose",
            Some(pb::Pose {
                position: None,
                orientation: Some(pb::Quaternion {
                    w: 1.0,
                    ..Default::default()
                }),
            }),
        )
        .unwrap_err();
        assert_eq!(e.field(), Some("init_pose.position"));
        let e = point_in(
            "viewpoint",
            Some(pb::Point {
                x: Real::INFINITY,
                y: 0.0,
                z: 0.0,
            }),
        )
        .unwrap_err();
        assert_eq!(e.field(), Some("viewpoint"));
    }

    proptest! {
        #[test]
        fn poses_survive_the_wire(
            t in prop::array::uniform3(-5.0..5.0f64),
            axis_angle in prop::array::uniform3(-3.0..3.0f64),
        ) {
            let pose = Pose::new(Vector::from(t), Vector::from(axis_angle));
            let back = pose_in("p", Some(pose_out(&pose))).unwrap();
            let d = pose.inverse() * back;
            prop_assert!(d.rotation.angle() < 1e-12);
            prop_assert!(d.translation.vector.norm() < 1e-12);
        }
    }
}
