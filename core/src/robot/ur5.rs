//! The UR5 (CB3) robot model: kinematic DH table, joint limits, standby pose, tool offset and
//! the rigid-body parameters the inverse dynamics needs. Every number is overridable: build the
//! default with [`RobotModel::ur5`] and change fields, then call [`RobotModel::validate`].
//!
//! Sources:
//! - DH table, link masses and centers of mass: Universal Robots, "DH Parameters for calculations
//!   of kinematics and dynamics" (support article, UR5 CB3 row; the same kinematic numbers are
//!   the "UR5 serie 3" table of the CB3 user manual). The masses are the ones reproduced from that
//!   page by Corke's Robotics Toolbox (`rtb.models.DH.UR5`, which cites it) except for that
//!   model's two typos (d1 = 0.089459 and m6 = 0.1897 there; the page has 0.089159 and 0.1879).
//!   Note: ROS-Industrial's `ur_description` uses 2.275 kg for the forearm instead of 2.33.
//! - Inertias: the page gives none for the UR5. We use the solid-cylinder model of ROS-Industrial
//!   `universal_robot/ur_description/config/ur5/physical_parameters.yaml` (radius and length per
//!   link: shoulder 0.075 × 0.178, upper arm 0.06 × 0.425, forearm 0.06 × 0.39225, wrist 1
//!   0.06 × 0.095, wrist 2 0.06 × 0.085, wrist 3 0.0375 × 0.0305), about each link's center of
//!   mass, with the cylinder axis along the link's long direction in its DH frame (see
//!   [`ur5_links`]).
//! - Gripper: DESIGN.md §2 (Robotiq 2F-85-like, 0.925 kg, TCP 0.145 m along the flange z axis).

use crate::error::{Error, Result};
use crate::math::{Pose, Real, Vector, na};
use crate::robot::dh::DhLink;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// A joint vector (rad).
pub type Joints = [Real; 6];
pub type Matrix3 = na::Matrix3<Real>;

/// Mass properties of one rigid body, expressed in its DH frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkInertia {
    /// Mass (kg).
    pub mass: Real,
    /// Center of mass in the link's DH frame (m).
    pub com: Vector,
    /// Inertia tensor about the center of mass, in the link's DH frame axes (kg·m²).
    pub inertia: Matrix3,
}

impl LinkInertia {
    /// A solid cylinder of radius `r` and length `l` whose axis is the DH frame axis `axis`
    /// (0 = x, 1 = y, 2 = z): I_axis = m r²/2, I_transverse = m (3 r² + l²)/12.
    pub fn cylinder(mass: Real, com: Vector, radius: Real, length: Real, axis: usize) -> Self {
        let axial = 0.5 * mass * radius * radius;
        let transverse = mass * (3.0 * radius * radius + length * length) / 12.0;
        let mut diagonal = Vector::repeat(transverse);
        diagonal[axis.min(2)] = axial;
        Self {
            mass,
            com,
            inertia: Matrix3::from_diagonal(&diagonal),
        }
    }

    /// A point mass (zero inertia about its own center).
    pub fn point(mass: Real, com: Vector) -> Self {
        Self {
            mass,
            com,
            inertia: Matrix3::zeros(),
        }
    }

    /// The single rigid body made of `self` and `other` rigidly joined (both in the same frame):
    /// combined center of mass and the parallel-axis theorem for the inertia.
    pub fn combined(&self, other: &LinkInertia) -> LinkInertia {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return LinkInertia::point(0.0, Vector::zeros());
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shifted = |body: &LinkInertia| {
            let r = body.com - com;
            body.inertia + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * body.mass
        };
        LinkInertia {
            mass,
            com,
            inertia: shifted(self) + shifted(other),
        }
    }
}

/// Everything the kinematics, the trajectory generator and the dynamics need about the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    pub dh: [DhLink; 6],
    /// Lower joint limits (rad).
    pub joint_min: Joints,
    /// Upper joint limits (rad).
    pub joint_max: Joints,
    /// Largest joint speed the trajectories may use (rad/s).
    pub max_joint_speed: Real,
    /// Largest joint acceleration the trajectories may use (rad/s²).
    pub max_joint_acceleration: Real,
    /// The joint state a pick starts from.
    pub standby: Joints,
    /// Pose of the tool center point in the flange (DH frame 6).
    pub flange_to_tcp: Pose,
    /// Mass properties of links 1..6 in their DH frames (without the tool).
    pub links: [LinkInertia; 6],
    /// The tool (gripper) carried by link 6, in the flange frame.
    pub payload: LinkInertia,
    /// Gravitational acceleration in the base frame (m/s²).
    pub gravity: Vector,
}

/// UR5 standby pose (DESIGN.md §3): (π, −π/2, π/2, −π/2, −π/2, 0), the tool pointing down
/// 0.29 m above (0.49, 0.11): over the workspace the default camera looks at (a table at +x,
/// z ≈ 0.05). UR's customary (0, −π/2, π/2, −π/2, −π/2, 0) is the same pose turned by π about
/// the base and holds the tool over −x, so that every pick would first swing the arm half a turn.
pub const UR5_STANDBY: Joints = [PI, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0];

/// Default joint acceleration limit: URScript `movej`'s default a = 1.4 rad/s² (Universal
/// Robots, "The URScript Programming Language", CB3 3.x), a moderate value the real arm meets
/// comfortably with a payload.
pub const UR5_MAX_JOINT_ACCELERATION: Real = 1.4;

/// Standard gravity (m/s²), along the base −z axis.
pub const GRAVITY: Real = 9.81;

/// The UR5 CB3 standard DH table (UR's published table, DESIGN.md §3).
pub fn ur5_dh() -> [DhLink; 6] {
    [
        DhLink::new(0.0, FRAC_PI_2, 0.089159),
        DhLink::new(-0.425, 0.0, 0.0),
        DhLink::new(-0.39225, 0.0, 0.0),
        DhLink::new(0.0, FRAC_PI_2, 0.10915),
        DhLink::new(0.0, -FRAC_PI_2, 0.09465),
        DhLink::new(0.0, 0.0, 0.0823),
    ]
}

/// UR5 link masses and centers of mass (UR's published table) with the `ur_description`
/// cylinder inertias. Cylinder axes in the DH frames: link 1 along y1 (= z0, the base joint
/// axis), links 2 and 3 along x (the arm tubes), links 4 and 5 along y (= their own joint axes
/// z3 and z4), link 6 along z6.
pub fn ur5_links() -> [LinkInertia; 6] {
    [
        LinkInertia::cylinder(3.7, Vector::new(0.0, -0.02561, 0.00193), 0.075, 0.178, 1),
        LinkInertia::cylinder(8.393, Vector::new(0.2125, 0.0, 0.11336), 0.06, 0.425, 0),
        LinkInertia::cylinder(2.33, Vector::new(0.15, 0.0, 0.0265), 0.06, 0.39225, 0),
        LinkInertia::cylinder(1.219, Vector::new(0.0, -0.0018, 0.01634), 0.06, 0.095, 1),
        LinkInertia::cylinder(1.219, Vector::new(0.0, 0.0018, 0.01634), 0.06, 0.085, 1),
        LinkInertia::cylinder(0.1879, Vector::new(0.0, 0.0, -0.001159), 0.0375, 0.0305, 2),
    ]
}

/// Flange to TCP distance of the default gripper (DESIGN.md §2), m.
pub const DEFAULT_TCP_OFFSET: Real = 0.145;
/// Mass of the default gripper (Robotiq 2F-85 datasheet), kg.
pub const DEFAULT_GRIPPER_MASS: Real = 0.925;

impl RobotModel {
    /// The UR5 CB3 with the default gripper of DESIGN.md §2. The gripper is modelled as a point
    /// mass at the TCP: it puts the whole 0.925 kg at the far end of its 0.145 m, which bounds the
    /// real gripper's torques from above (its center of mass is nearer the flange).
    pub fn ur5() -> Self {
        Self {
            dh: ur5_dh(),
            joint_min: [-TAU; 6],
            joint_max: [TAU; 6],
            max_joint_speed: PI,
            max_joint_acceleration: UR5_MAX_JOINT_ACCELERATION,
            standby: UR5_STANDBY,
            flange_to_tcp: Pose::translation(0.0, 0.0, DEFAULT_TCP_OFFSET),
            links: ur5_links(),
            payload: LinkInertia::point(
                DEFAULT_GRIPPER_MASS,
                Vector::new(0.0, 0.0, DEFAULT_TCP_OFFSET),
            ),
            gravity: Vector::new(0.0, 0.0, -GRAVITY),
        }
    }

    /// Replaces the tool offset by a pure translation of `offset` m along the flange z axis,
    /// moving a point-mass payload that sat at the old TCP along with it.
    pub fn with_tcp_offset(mut self, offset: Real) -> Self {
        let old = self.flange_to_tcp.translation.vector;
        if self.payload.inertia == Matrix3::zeros() && (self.payload.com - old).norm() < 1e-12 {
            self.payload.com = Vector::new(0.0, 0.0, offset);
        }
        self.flange_to_tcp = Pose::translation(0.0, 0.0, offset);
        self
    }

    /// Mass properties of link 6 with the payload rigidly attached (the payload is given in the
    /// flange frame, which is DH frame 6).
    pub fn links_with_payload(&self) -> [LinkInertia; 6] {
        let mut links = self.links;
        links[5] = links[5].combined(&self.payload);
        links
    }

    /// Checks every number: finite, limits ordered, positive speed/acceleration limits, positive
    /// masses, symmetric positive semi-definite inertias.
    pub fn validate(&self) -> Result<()> {
        let finite = |v: Real| v.is_finite();
        for (i, link) in self.dh.iter().enumerate() {
            if !(finite(link.a) && finite(link.alpha) && finite(link.d)) {
                return Err(Error::invalid(
                    format!("robot.dh[{i}]"),
                    format!("non-finite parameter: {link:?}"),
                ));
            }
        }
        for i in 0..6 {
            let (lo, hi) = (self.joint_min[i], self.joint_max[i]);
            if !(finite(lo) && finite(hi) && lo < hi) {
                return Err(Error::invalid(
                    format!("robot.joint_limits[{i}]"),
                    format!("need finite min < max, got [{lo}, {hi}]"),
                ));
            }
            if !finite(self.standby[i]) || self.standby[i] < lo || self.standby[i] > hi {
                return Err(Error::invalid(
                    format!("robot.standby[{i}]"),
                    format!("{} is outside the limits [{lo}, {hi}]", self.standby[i]),
                ));
            }
        }
        // The lower bounds keep trajectory lengths (and so their sample buffers) bounded.
        if !(finite(self.max_joint_speed) && self.max_joint_speed >= 1e-3) {
            return Err(Error::invalid(
                "robot.max_joint_speed",
                format!(
                    "need a finite value >= 0.001 rad/s, got {}",
                    self.max_joint_speed
                ),
            ));
        }
        if !(finite(self.max_joint_acceleration) && self.max_joint_acceleration >= 1e-3) {
            return Err(Error::invalid(
                "robot.max_joint_acceleration",
                format!(
                    "need a finite value >= 0.001 rad/s², got {}",
                    self.max_joint_acceleration
                ),
            ));
        }
        let tcp = self.flange_to_tcp.to_homogeneous();
        if tcp.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid("robot.tcp_offset", "non-finite pose"));
        }
        if self.gravity.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid("robot.gravity", "non-finite vector"));
        }
        let bodies = self
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (format!("robot.links[{i}]"), l));
        for (field, body) in bodies.chain(std::iter::once((
            "robot.payload".to_string(),
            &self.payload,
        ))) {
            check_body(&field, body)?;
        }
        Ok(())
    }
}

fn check_body(field: &str, body: &LinkInertia) -> Result<()> {
    if !(body.mass.is_finite() && body.mass >= 0.0) {
        return Err(Error::invalid(
            field,
            format!("mass must be finite and >= 0, got {}", body.mass),
        ));
    }
    if body
        .com
        .iter()
        .chain(body.inertia.iter())
        .any(|v| !v.is_finite())
    {
        return Err(Error::invalid(
            field,
            "non-finite center of mass or inertia",
        ));
    }
    let asymmetry = (body.inertia - body.inertia.transpose()).abs().max();
    let min_eigen = body.inertia.symmetric_eigenvalues().min();
    if asymmetry > 1e-12 || min_eigen < -1e-12 {
        return Err(Error::invalid(
            field,
            format!(
                "inertia must be symmetric positive semi-definite (asymmetry {asymmetry:e}, smallest eigenvalue {min_eigen:e})"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_model_is_valid() {
        RobotModel::ur5().validate().unwrap();
    }

    #[test]
    fn cylinder_inertia_matches_the_closed_form() {
        let c = LinkInertia::cylinder(2.0, Vector::zeros(), 0.1, 0.6, 0);
        assert!((c.inertia[(0, 0)] - 0.01).abs() < 1e-15);
        assert!((c.inertia[(1, 1)] - 2.0 * (0.03 + 0.36) / 12.0).abs() < 1e-15);
        assert_eq!(c.inertia[(1, 1)], c.inertia[(2, 2)]);
    }

    #[test]
    fn combining_two_points_gives_the_dumbbell_inertia() {
        let a = LinkInertia::point(1.0, Vector::new(-1.0, 0.0, 0.0));
        let b = LinkInertia::point(3.0, Vector::new(1.0, 0.0, 0.0));
        let c = a.combined(&b);
        assert_eq!(c.mass, 4.0);
        assert!((c.com - Vector::new(0.5, 0.0, 0.0)).norm() < 1e-15);
        // Reduced mass μ = 3/4 at separation 2: I = μ·4 = 3 about y and z, 0 about x.
        assert!(
            (c.inertia - Matrix3::from_diagonal(&Vector::new(0.0, 3.0, 3.0)))
                .abs()
                .max()
                < 1e-14
        );
    }

    #[test]
    fn tcp_offset_override_moves_the_point_payload() {
        let m = RobotModel::ur5().with_tcp_offset(0.2);
        assert_eq!(m.flange_to_tcp.translation.vector.z, 0.2);
        assert_eq!(m.payload.com.z, 0.2);
    }

    #[test]
    fn validation_rejects_bad_numbers_with_the_value() {
        let mut m = RobotModel::ur5();
        m.joint_min[2] = 1.0;
        m.joint_max[2] = -1.0;
        let msg = m.validate().unwrap_err().to_string();
        assert!(
            msg.contains("joint_limits[2]") && msg.contains("[1, -1]"),
            "{msg}"
        );

        let mut m = RobotModel::ur5();
        m.links[1].inertia[(0, 0)] = -1.0;
        assert!(m.validate().is_err());

        let mut m = RobotModel::ur5();
        m.max_joint_speed = 0.0;
        assert!(m.validate().is_err());
    }
}
