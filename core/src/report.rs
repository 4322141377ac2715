//! What every stage reports besides its result: why candidates were dropped and how long each
//! stage took. It sits below the planners, the constraints, the ranking, registration and the
//! pipeline, which all count rejections or record timings.

use std::collections::BTreeMap;
use std::time::Instant;

use crate::grasp::Grasp;
use crate::math::Real;

crate::named_enum! {
    /// Why a candidate was not returned. Every candidate that is dropped is counted under one reason.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
    pub enum RejectReason: "reject reason" {
        /// Fingers or palm closer than ε to observed points outside the closing region.
        CollisionCloud = "collision_cloud",
        /// Fingers or palm closer than ε to the table plane (or below it).
        CollisionTable = "collision_table",
        /// Fingers or palm closer than ε to a declared obstacle box.
        CollisionObstacle = "collision_obstacle",
        /// The palm would sit in space the camera could not see, behind an observed surface (likely
        /// inside the unobserved back of an object).
        CollisionHidden = "collision_hidden",
        /// The palm would enter a registered object model (its geometry stands in for the
        /// unobserved space the model hides).
        CollisionModel = "collision_model",
        /// No observed point between the pads.
        NoContact = "no_contact",
        /// The points between the pads are wider than the gripper opens.
        TooWide = "too_wide",
        /// A pad would touch a surface facing away from it (the contact condition n·s > 0 fails).
        ContactNormal = "contact_normal",
        /// The contacts are outside the friction cone of the closing direction.
        NotAntipodal = "not_antipodal",
        /// The grasp's force direction is θ_max or more from the task's (eq. 2.13).
        TaskDirection = "task_direction",
        /// The torque about the task's rotation axis, τ = F·R, is below τ_min (eq. 2.13).
        TaskTorque = "task_torque",
        /// The grasp does not hold the registered model's functional part (the lever, the bar,
        /// the handle).
        TaskPart = "task_part",
        /// A near-duplicate of a better grasp (non-maximum suppression).
        Duplicate = "duplicate",
        /// The UR5 cannot put its TCP on the grasp or on its pre-grasp (out of reach or outside the
        /// joint limits).
        Unreachable = "unreachable",
        /// Feasible, but not among the `max_grasps` best.
        BelowTopK = "below_top_k",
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

/// A candidate dropped by a filter, for `return_rejected`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RejectedGrasp {
    pub grasp: Grasp,
    pub reason: RejectReason,
}

/// At most this many rejected candidates are returned per reason (`return_rejected`): enough to
/// see what a filter refuses, and a bounded response (15 reasons × 16 = 240 grasps at most)
/// whatever the candidate count.
pub const MAX_REJECTED_PER_REASON: usize = 16;

/// Collects rejected candidates, first [`MAX_REJECTED_PER_REASON`] of each reason in pipeline
/// order, when enabled.
#[derive(Debug, Default)]
pub struct RejectedLog {
    enabled: bool,
    kept: Rejections,
    grasps: Vec<RejectedGrasp>,
}

impl RejectedLog {
    pub fn new(enabled: bool) -> Self {
        Self {
            enabled,
            ..Self::default()
        }
    }

    pub fn enabled(&self) -> bool {
        self.enabled
    }

    pub fn push(&mut self, grasp: &Grasp, reason: RejectReason) {
        if self.enabled && self.kept.get(reason) < MAX_REJECTED_PER_REASON {
            self.kept.add(reason);
            self.grasps.push(RejectedGrasp {
                grasp: *grasp,
                reason,
            });
        }
    }

    pub fn into_grasps(self) -> Vec<RejectedGrasp> {
        self.grasps
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pose;

    #[test]
    fn the_log_keeps_the_first_of_each_reason() {
        let g = Grasp {
            pose: Pose::identity(),
            width: 0.02,
            score: 0.5,
        };
        let mut off = RejectedLog::new(false);
        off.push(&g, RejectReason::TaskPart);
        assert!(off.into_grasps().is_empty());
        let mut log = RejectedLog::new(true);
        for _ in 0..MAX_REJECTED_PER_REASON + 5 {
            log.push(&g, RejectReason::TaskPart);
        }
        log.push(&g, RejectReason::TaskTorque);
        let kept = log.into_grasps();
        assert_eq!(kept.len(), MAX_REJECTED_PER_REASON + 1);
        assert_eq!(kept.last().unwrap().reason, RejectReason::TaskTorque);
    }
}
