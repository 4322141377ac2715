//! The one set of math types every crate of the workspace uses.
//!
//! `nalgebra` is re-exported so that dependants cannot drift to another version than the one
//! parry3d is built on (0.34).

pub use nalgebra as na;
pub use parry3d_f64 as parry;

/// Scalar type of all geometry. f32 is used only at the tensor and wire boundaries.
pub type Real = f64;
pub type Point = na::Point3<Real>;
pub type Vector = na::Vector3<Real>;
pub type UnitVector = na::Unit<Vector>;
pub type Rotation = na::UnitQuaternion<Real>;
/// A rigid transform (rotation + translation).
pub type Pose = na::Isometry3<Real>;

/// Row-major 4x4 homogeneous matrix of a pose (DESIGN.md §1: poses travel as 16 row-major numbers).
pub fn pose_to_row_major(pose: &Pose) -> [Real; 16] {
    let m = pose.to_homogeneous();
    let mut out = [0.0; 16];
    for r in 0..4 {
        for c in 0..4 {
            out[r * 4 + c] = m[(r, c)];
        }
    }
    out
}

/// Largest deviation from orthonormality accepted for the rotation block of an input pose.
pub const RIGID_TOLERANCE: Real = 1e-4;

/// Parses a row-major 4x4 matrix into a rigid pose; `None` when it is not a rigid transform
/// (non-finite, last row not (0, 0, 0, 1), rotation not orthonormal or a reflection).
pub fn pose_from_row_major(m: &[Real; 16]) -> Option<Pose> {
    if m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let bottom = [m[12], m[13], m[14], m[15]];
    if (bottom[0].abs() + bottom[1].abs() + bottom[2].abs() + (bottom[3] - 1.0).abs())
        > RIGID_TOLERANCE
    {
        return None;
    }
    let r = na::Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
    let orthogonality = (r.transpose() * r - na::Matrix3::identity()).abs().max();
    if orthogonality > RIGID_TOLERANCE || r.determinant() < 0.0 {
        return None;
    }
    let rotation = Rotation::from_matrix(&r);
    Some(Pose::from_parts(
        na::Translation3::new(m[3], m[7], m[11]),
        rotation,
    ))
}

/// Quaternion as (w, x, y, z), the order of the API.
pub fn quaternion_wxyz(rotation: &Rotation) -> [Real; 4] {
    let q = rotation.quaternion();
    [q.w, q.i, q.j, q.k]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_major_round_trip() {
        let pose = Pose::from_parts(
            na::Translation3::new(0.1, -0.2, 0.3),
            Rotation::from_euler_angles(0.3, -1.1, 2.0),
        );
        let back = pose_from_row_major(&pose_to_row_major(&pose)).unwrap();
        assert!((back.to_homogeneous() - pose.to_homogeneous()).abs().max() < 1e-12);
    }

    #[test]
    fn translation_is_the_last_column() {
        let pose = Pose::translation(1.0, 2.0, 3.0);
        let m = pose_to_row_major(&pose);
        assert_eq!([m[3], m[7], m[11]], [1.0, 2.0, 3.0]);
    }

    #[test]
    fn rejects_non_rigid_matrices() {
        let mut scaled = pose_to_row_major(&Pose::identity());
        scaled[0] = 2.0;
        assert!(pose_from_row_major(&scaled).is_none());
        let mut reflection = pose_to_row_major(&Pose::identity());
        reflection[0] = -1.0;
        assert!(pose_from_row_major(&reflection).is_none());
        let mut projective = pose_to_row_major(&Pose::identity());
        projective[12] = 0.5;
        assert!(pose_from_row_major(&projective).is_none());
        let mut nan = pose_to_row_major(&Pose::identity());
        nan[5] = Real::NAN;
        assert!(pose_from_row_major(&nan).is_none());
    }
}
