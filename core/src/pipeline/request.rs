//! The domain form of a `/plan` request, its defaults and its validation.

use crate::cloud::io::{CloudInput, DecodeLimits};
use crate::error::{Error, Result};
use crate::geometry::{Aabb, OrientedBox, Plane};
use crate::gripper::GripperGeometry;
use crate::math::{Point, Real};
use crate::pipeline::{Header, MAX_TRAJECTORY_RATE_BUDGET, RobotRequest};
use crate::task::{TaskKind, TaskParams, resolve_task};

crate::named_enum! {
    /// Which candidate generator runs.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub enum PlannerKind: "planner" {
        /// The planner that works for the task, chosen by the server ([`PlannerKind::resolve`]).
        Auto = "auto",
        /// The learned planner (optimized Contact-GraspNet); falls back to `Geometric` when the
        /// server runs without a network.
        Network = "network",
        /// The GPD-style geometric baseline.
        Geometric = "geometric",
    }
}

impl PlannerKind {
    /// The planner that runs: `Auto` is the network for picking and the geometric planner for a
    /// functional task, whose task-directed hands ([`crate::task::task_approaches`]) the
    /// network has no counterpart for; the shipped network was trained on table-top objects
    /// only and returns almost no task grasp on doors, drawers and kettles (docs/TASKS.md).
    pub fn resolve(self, functional: bool) -> PlannerKind {
        match self {
            PlannerKind::Auto if functional => PlannerKind::Geometric,
            PlannerKind::Auto => PlannerKind::Network,
            other => other,
        }
    }
}

/// The largest gripper–obstacle clearance ε accepted (m).
pub const MAX_CLEARANCE: Real = 0.1;

/// One `/plan` call, in domain types.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRequest {
    pub cloud: CloudInput,
    /// The cloud's frame and time, echoed in the response.
    pub header: Header,
    pub task: TaskKind,
    /// The task's parameters beyond its kind (all unset for `pick`).
    pub task_params: TaskParams,
    /// How many grasps to return at most (1..=[`Limits::max_grasps`]).
    pub max_grasps: usize,
    pub planner: PlannerKind,
    /// Points kept by farthest point sampling (paper eq. 2.5: 1024; 512 and 720 work too).
    pub num_points: usize,
    /// Seed of every random choice, so the same request gives the same answer.
    pub seed: u64,
    pub gripper: GripperGeometry,
    /// Boxes the gripper must keep clear of, in the cloud's frame.
    pub obstacles: Vec<OrientedBox>,
    /// Points outside this box are dropped before anything else.
    pub workspace: Option<Aabb>,
    /// The table plane when the caller knows it; otherwise RANSAC estimates it.
    pub table: Option<Plane>,
    /// The camera center in the cloud's frame: normals are oriented towards it.
    pub viewpoint: Point,
    /// Minimum gripper–obstacle clearance ε of eq. 2.12 (m).
    pub clearance: Real,
    /// The robot every returned grasp must be reachable by.
    pub robot: RobotRequest,
    /// Energy as the ranking's tie-breaker: among returned grasps whose scores lie within
    /// [`crate::ranking::ENERGY_TIE_TOLERANCE`] of each other, lower energy (eq. 3.2) first
    /// (the rule: [`crate::ranking::prefer_low_energy`]). Default off: score order.
    pub prefer_low_energy: bool,
    /// Return the rejected candidates (pose, width, reason), at most
    /// [`crate::pipeline::MAX_REJECTED_PER_REASON`] per reason; default off.
    pub return_rejected: bool,
    /// When the plan must have finished: checked between the stages, so that a plan past it
    /// stops within one stage and frees its slot ([`crate::Error::DeadlineExceeded`]). Not a
    /// wire field: the server sets it from its request timeout. `None`: no deadline.
    pub deadline: Option<std::time::Instant>,
}

impl PlanRequest {
    /// A pick request with the defaults of DESIGN.md §4.
    pub fn new(cloud: CloudInput) -> Self {
        Self {
            cloud,
            header: Header::default(),
            task: TaskKind::Pick,
            task_params: TaskParams::default(),
            max_grasps: 10,
            planner: PlannerKind::Auto,
            num_points: 1024,
            seed: 0,
            gripper: GripperGeometry::default(),
            obstacles: Vec::new(),
            workspace: None,
            table: None,
            viewpoint: Point::origin(),
            clearance: 0.005,
            robot: RobotRequest::default(),
            prefer_low_energy: false,
            return_rejected: false,
            deadline: None,
        }
    }

    /// Checks every field against its documented range.
    pub fn validate(&self, limits: &Limits) -> Result<()> {
        if self.max_grasps == 0 || self.max_grasps > limits.max_grasps {
            return Err(Error::invalid(
                "max_grasps",
                format!(
                    "must be in 1..={}, got {}",
                    limits.max_grasps, self.max_grasps
                ),
            ));
        }
        if !(limits.min_sample_points..=limits.max_sample_points).contains(&self.num_points) {
            return Err(Error::invalid(
                "num_points",
                format!(
                    "must be in {}..={}, got {}",
                    limits.min_sample_points, limits.max_sample_points, self.num_points
                ),
            ));
        }
        if self.obstacles.len() > limits.max_obstacles {
            return Err(Error::invalid(
                "obstacles",
                format!(
                    "at most {} boxes, got {}",
                    limits.max_obstacles,
                    self.obstacles.len()
                ),
            ));
        }
        if !(self.clearance.is_finite() && (0.0..=MAX_CLEARANCE).contains(&self.clearance)) {
            return Err(Error::invalid(
                "clearance",
                format!("must be in [0, {MAX_CLEARANCE}] m, got {}", self.clearance),
            ));
        }
        if !self.viewpoint.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid("viewpoint", "must be finite"));
        }
        self.header.validate()?;
        self.robot.validate()?;
        resolve_task(self.task, &self.task_params)?;
        if let Some(rate) = self.robot.trajectory_rate_hz {
            let load = rate * self.max_grasps as Real;
            if load > MAX_TRAJECTORY_RATE_BUDGET {
                return Err(Error::invalid(
                    "robot.trajectory_rate_hz",
                    format!(
                        "{rate} Hz for up to {} grasps is {load} samples per second of motion; \
                         at most {MAX_TRAJECTORY_RATE_BUDGET} (lower the rate or max_grasps)",
                        self.max_grasps
                    ),
                ));
            }
        }
        self.gripper.validate()
    }
}

/// Documented request limits (README "Limits").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    pub decode: DecodeLimits,
    pub max_grasps: usize,
    pub min_sample_points: usize,
    pub max_sample_points: usize,
    pub max_obstacles: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            decode: DecodeLimits::default(),
            max_grasps: 100,
            min_sample_points: 64,
            max_sample_points: 8192,
            max_obstacles: 256,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_rejects_out_of_range_fields() {
        let limits = Limits::default();
        let mut r = PlanRequest::new(CloudInput::points(vec![Point::origin()]));
        assert!(r.validate(&limits).is_ok());
        r.max_grasps = 0;
        assert!(r.validate(&limits).is_err());
        r.max_grasps = 10;
        r.num_points = 10;
        assert!(r.validate(&limits).is_err());
        r.num_points = 720;
        r.clearance = -1.0;
        assert!(r.validate(&limits).is_err());
        r.clearance = 0.005;
        // Trajectories: 1 kHz for 5 grasps fits the budget, for 6 it does not.
        r.robot.trajectory_rate_hz = Some(1000.0);
        r.max_grasps = 5;
        assert!(r.validate(&limits).is_ok());
        r.max_grasps = 6;
        let msg = r.validate(&limits).unwrap_err().to_string();
        assert!(
            msg.contains("trajectory_rate_hz") && msg.contains("6000"),
            "{msg}"
        );
    }
}
