//! Field parsers both transports share: the REST shapes and the `grasp.v1` messages carry
//! poses, points, planes, obstacles, the robot and the gripper overrides as the same numbers, and
//! each becomes a domain value (or an InvalidArgument naming the field) here.

use grasp_core::cloud::io::{CameraInfo, CloudInput, Distortion, Intrinsics};
use grasp_core::geometry::{Aabb, OrientedBox, Plane};
use grasp_core::grasp::Grasp;
use grasp_core::gripper::{GripperGeometry, GripperOverrides};
use grasp_core::math::{Point, Pose, Real, Vector, pose_from_row_major};
use grasp_core::pipeline as core;
use grasp_core::robot::DEFAULT_RETURNED_RATE_HZ;
use grasp_core::scene::{Obstacle, TABLE_LABEL};
use grasp_core::{Error, Result};

same_fields! {
    {
        max_width,
        finger_thickness,
        finger_depth,
        finger_length,
        finger_tip_z,
        palm_thickness,
        mass,
    }
    crate::rest::Gripper => GripperOverrides,
}

/// The request's gripper: the default geometry with the fields the request sets replaced
/// (ranges are [`GripperGeometry::validate`]'s).
pub fn override_gripper(gripper: &mut GripperGeometry, overrides: Option<GripperOverrides>) {
    if let Some(o) = overrides {
        o.apply(gripper);
    }
}

fn exactly<const N: usize>(field: &str, values: &[Real]) -> Result<[Real; N]> {
    values
        .try_into()
        .map_err(|_| Error::invalid(field, format!("needs {N} numbers, got {}", values.len())))
}

/// A rigid pose from 16 row-major numbers.
pub fn pose(field: &str, values: &[Real]) -> Result<Pose> {
    let m = exactly::<16>(field, values)?;
    pose_from_row_major(&m).ok_or_else(|| {
        Error::invalid(
            field,
            format!(
                "not a rigid transform (rotation block must be orthonormal with determinant +1 \
                 and the last row 0 0 0 1, to within {}): {m:?}",
                grasp_core::math::RIGID_TOLERANCE
            ),
        )
    })
}

/// A finite point from 3 numbers.
pub fn point(field: &str, values: &[Real]) -> Result<Point> {
    let [x, y, z] = exactly::<3>(field, values)?;
    if ![x, y, z].iter().all(|v| v.is_finite()) {
        return Err(Error::invalid(
            field,
            format!("must be finite, got {values:?}"),
        ));
    }
    Ok(Point::new(x, y, z))
}

/// Explicit points of the cloud field `field`, with one normal each or none.
pub fn points_with_normals(
    field: &str,
    points: Vec<Point>,
    normals: Option<Vec<Vector>>,
) -> Result<CloudInput> {
    if let Some(n) = &normals
        && n.len() != points.len()
    {
        return Err(Error::invalid(
            format!("{field}.normals"),
            format!(
                "needs one normal per point ({} points), got {}",
                points.len(),
                n.len()
            ),
        ));
    }
    Ok(CloudInput::Points { points, normals })
}

/// A depth image's pinhole and lens: its own fx, fy, cx, cy (no distortion), or its
/// CameraInfo's K and D; exactly one of them (`field` names the depth image).
pub fn depth_lens(
    field: &str,
    pinhole: Option<Intrinsics>,
    camera_info: Option<&CameraInfo>,
    width: u32,
    height: u32,
) -> Result<(Intrinsics, Distortion)> {
    match (pinhole, camera_info) {
        (Some(k), None) => Ok((k, Distortion::None)),
        (None, Some(info)) => info.lens(width, height).map_err(|e| match e {
            Error::InvalidArgument { field: f, reason } => {
                Error::invalid(format!("{field}.{f}"), reason)
            }
            other => other,
        }),
        (Some(_), Some(_)) => Err(Error::invalid(
            field,
            "give fx, fy, cx, cy or camera_info, not both",
        )),
        (None, None) => Err(Error::invalid(
            field,
            "needs its intrinsics: fx, fy, cx, cy, or camera_info",
        )),
    }
}

/// Obstacle `index`: its center pose and full edge lengths (m).
pub fn obstacle(index: usize, pose: Pose, size: Vector) -> Result<OrientedBox> {
    OrientedBox::new(pose, size / 2.0).map_err(|e| match e {
        Error::InvalidArgument { reason, .. } => {
            Error::invalid(format!("obstacles[{index}].size"), reason)
        }
        other => other,
    })
}

/// The request's robot fields as both transports carry them (unset = `None` / `false`).
#[derive(Debug, Clone, Default)]
pub struct RobotFields<'a> {
    pub camera_to_base: Option<Pose>,
    pub joint_state: Option<&'a [Real]>,
    pub tcp_offset: Option<Real>,
    pub return_trajectory: bool,
    pub trajectory_rate_hz: Option<Real>,
    pub enabled: Option<bool>,
    /// Empty or unset keeps `base_link`.
    pub base_frame_id: Option<String>,
}

/// The request's robot from its optional wire fields (unset keeps the default); range
/// checks are [`core::RobotRequest::validate`]'s.
pub fn robot(fields: RobotFields<'_>) -> Result<core::RobotRequest> {
    let RobotFields {
        camera_to_base,
        joint_state,
        tcp_offset,
        return_trajectory,
        trajectory_rate_hz,
        enabled,
        base_frame_id,
    } = fields;
    let mut robot = core::RobotRequest::default();
    if let Some(on) = enabled {
        robot.enabled = on;
    }
    if let Some(name) = base_frame_id.filter(|n| !n.is_empty()) {
        robot.base_frame_id = name;
    }
    if let Some(pose) = camera_to_base {
        robot.camera_to_base = pose;
    }
    if let Some(q) = joint_state {
        robot.joint_state = exactly::<6>("robot.joint_state", q)?;
    }
    robot.tcp_offset = tcp_offset;
    robot.trajectory_rate_hz = match (return_trajectory, trajectory_rate_hz) {
        (true, rate) => Some(rate.unwrap_or(DEFAULT_RETURNED_RATE_HZ)),
        (false, None) => None,
        (false, Some(rate)) => {
            return Err(Error::invalid(
                "robot.trajectory_rate_hz",
                format!("{rate} Hz given without robot.return_trajectory = true"),
            ));
        }
    };
    Ok(robot)
}

/// The workspace crop box.
pub fn aabb(min: &[Real], max: &[Real]) -> Result<Aabb> {
    Aabb::new(point("workspace.min", min)?, point("workspace.max", max)?)
}

/// A plane n·p + d = 0 from its normal (3 numbers) and offset.
pub fn plane(field: &str, normal: &[Real], d: Real) -> Result<Plane> {
    let normal = point(&format!("{field}.normal"), normal)?;
    Plane::new(Vector::from(normal.coords), d)
}

/// A grasp from its pose (16 row-major numbers), width and score; ranges are the core's checks.
pub fn grasp(field: &str, pose_values: &[Real], width: Real, score: Real) -> Result<Grasp> {
    Ok(Grasp {
        pose: pose(&format!("{field}.pose"), pose_values)?,
        width,
        score,
    })
}

/// The label the API reports for what a collision hit (0 is the table).
pub fn obstacle_label(o: &Obstacle) -> u32 {
    match o {
        Obstacle::Table => TABLE_LABEL,
        Obstacle::Object(l) => *l,
    }
}

/// A friction coefficient or k as a map key: the shortest decimal that parses back to it.
pub fn key(v: impl std::fmt::Display) -> String {
    v.to_string()
}

/// A duration flag or environment value in seconds (`30`, `2.5`), as the server's and
/// grasp-cli's command lines take them.
pub fn parse_seconds(s: &str) -> std::result::Result<std::time::Duration, String> {
    let secs: f64 = s
        .parse()
        .map_err(|e| format!("`{s}` is not a number of seconds: {e}"))?;
    std::time::Duration::try_from_secs_f64(secs).map_err(|e| format!("`{s}` seconds: {e}"))
}
