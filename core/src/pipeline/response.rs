//! The domain form of a `/plan` response: grasps, rejection counts, stage timings, statistics.

use std::collections::BTreeMap;
use std::time::Instant;

use crate::constraints::task::TaskAssessment;
use crate::geometry::Plane;
use crate::grasp::Grasp;
use crate::math::{Point, Real};
use crate::pipeline::{RejectedGrasp, RobotPlan, TaskReport};

/// Why a candidate was not returned. Every candidate that is dropped is counted under one reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RejectReason {
    /// Fingers or palm closer than ε to observed points outside the closing region.
    CollisionCloud,
    /// Fingers or palm closer than ε to the table plane (or below it).
    CollisionTable,
    /// Fingers or palm closer than ε to a declared obstacle box.
    CollisionObstacle,
    /// The palm would sit in space the camera could not see, behind an observed surface (likely
    /// inside the unobserved back of an object).
    CollisionHidden,
    /// No observed point between the pads.
    NoContact,
    /// The points between the pads are wider than the gripper opens.
    TooWide,
    /// A pad would touch a surface facing away from it (the contact condition n·s > 0 fails).
    ContactNormal,
    /// The contacts are outside the friction cone of the closing direction.
    NotAntipodal,
    /// The grasp's force direction is θ_max or more from the task's (eq. 2.13).
    TaskDirection,
    /// The torque about the task's rotation axis, τ = F·R, is below τ_min (eq. 2.13).
    TaskTorque,
    /// The grasp does not hold the registered model's functional part (the lever, the bar,
    /// the handle).
    TaskPart,
    /// A near-duplicate of a better grasp (non-maximum suppression).
    Duplicate,
    /// The UR5 cannot put its TCP on the grasp or on its pre-grasp (out of reach or outside the
    /// joint limits).
    Unreachable,
    /// Feasible, but not among the `max_grasps` best.
    BelowTopK,
}

impl RejectReason {
    pub const ALL: [RejectReason; 14] = [
        RejectReason::CollisionCloud,
        RejectReason::CollisionTable,
        RejectReason::CollisionObstacle,
        RejectReason::CollisionHidden,
        RejectReason::NoContact,
        RejectReason::TooWide,
        RejectReason::ContactNormal,
        RejectReason::NotAntipodal,
        RejectReason::TaskDirection,
        RejectReason::TaskTorque,
        RejectReason::TaskPart,
        RejectReason::Duplicate,
        RejectReason::Unreachable,
        RejectReason::BelowTopK,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            RejectReason::CollisionCloud => "collision_cloud",
            RejectReason::CollisionTable => "collision_table",
            RejectReason::CollisionObstacle => "collision_obstacle",
            RejectReason::CollisionHidden => "collision_hidden",
            RejectReason::NoContact => "no_contact",
            RejectReason::TooWide => "too_wide",
            RejectReason::ContactNormal => "contact_normal",
            RejectReason::NotAntipodal => "not_antipodal",
            RejectReason::TaskDirection => "task_direction",
            RejectReason::TaskTorque => "task_torque",
            RejectReason::TaskPart => "task_part",
            RejectReason::Duplicate => "duplicate",
            RejectReason::Unreachable => "unreachable",
            RejectReason::BelowTopK => "below_top_k",
        }
    }
}

/// Counts of rejected candidates by reason.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Rejections(BTreeMap<RejectReason, usize>);

impl Rejections {
    pub fn add(&mut self, reason: RejectReason) {
        self.add_n(reason, 1);
    }

    pub fn add_n(&mut self, reason: RejectReason, n: usize) {
        if n > 0 {
            *self.0.entry(reason).or_default() += n;
        }
    }

    pub fn get(&self, reason: RejectReason) -> usize {
        self.0.get(&reason).copied().unwrap_or(0)
    }

    pub fn total(&self) -> usize {
        self.0.values().sum()
    }

    pub fn iter(&self) -> impl Iterator<Item = (RejectReason, usize)> + '_ {
        self.0.iter().map(|(r, n)| (*r, *n))
    }

    pub fn merge(&mut self, other: &Rejections) {
        for (r, n) in other.iter() {
            self.add_n(r, n);
        }
    }
}

/// Wall-clock time per pipeline stage, in execution order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Timings(Vec<(&'static str, Real)>);

impl Timings {
    /// Runs `f` and records its duration under `stage`.
    pub fn measure<T>(&mut self, stage: &'static str, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        self.record(stage, start.elapsed().as_secs_f64() * 1e3);
        out
    }

    pub fn record(&mut self, stage: &'static str, ms: Real) {
        self.0.push((stage, ms));
    }

    /// Total milliseconds recorded under `stage`, if it ran.
    pub fn get(&self, stage: &str) -> Option<Real> {
        let mut ms = self
            .0
            .iter()
            .filter(|(s, _)| *s == stage)
            .map(|(_, ms)| ms)
            .peekable();
        ms.peek()?;
        Some(ms.sum())
    }

    /// (stage, milliseconds) pairs.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, Real)> + '_ {
        self.0.iter().copied()
    }

    pub fn total_ms(&self) -> Real {
        self.0.iter().map(|(_, ms)| ms).sum()
    }
}

/// How many points each preprocessing stage kept.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CloudStats {
    pub input_points: usize,
    pub dropped_non_finite: usize,
    pub after_crop: usize,
    pub table_inliers: usize,
    pub after_voxel: usize,
    /// Points sampled by FPS (the planner's input; the paper's N).
    pub points_used: usize,
}

/// Which planner produced the grasps.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelInfo {
    pub name: String,
    pub version: String,
    /// Learned parameters (0 for the geometric planner).
    pub params: u64,
    /// True when the request asked for the network planner and the geometric planner answered
    /// because no network is loaded.
    pub fallback: bool,
}

/// A returned grasp with the derived quantities the API reports.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedGrasp {
    pub grasp: Grasp,
    /// The paper's grasp base point (center of the palm face).
    pub base_point: Point,
    /// The UR5's joint solution, energy and duration for this grasp; `None` only where no robot
    /// check ran.
    pub robot: Option<RobotPlan>,
    /// How the grasp meets the task (eq. 2.13); `None` for `pick` or where no task frame was
    /// placed.
    pub task: Option<TaskAssessment>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PlanResponse {
    /// Best first.
    pub grasps: Vec<PlannedGrasp>,
    pub rejected: Rejections,
    /// Candidates generated before filtering.
    pub candidates: usize,
    pub cloud: CloudStats,
    /// The table plane used by the scene constraints, if any was found or given.
    pub table: Option<Plane>,
    pub timings: Timings,
    pub model: ModelInfo,
    /// The task frame used and where it came from; `None` for `pick`.
    pub task: Option<TaskReport>,
    /// Rejected candidates with their reasons, when the request asked (`return_rejected`).
    pub rejected_grasps: Vec<RejectedGrasp>,
}
