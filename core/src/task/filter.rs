//! The task stages of `/plan` after the task is placed ([`crate::task::locate`]): the
//! task filter of eq. 2.13 between the scene filter and the selection, the final score, and the
//! log of rejected candidates.

use crate::cloud::fps;
use crate::constraints::known::KnownObject;
use crate::constraints::scene::Accepted;
use crate::error::Result;
use crate::grasp::Grasp;
use crate::math::{Point, Pose, Real, UnitVector, Vector};
use crate::report::{RejectReason, RejectedLog, Rejections};
use crate::rng::SplitMix64;
use crate::task::TaskFrame;
use crate::task::TaskKind;
use crate::task::{ForceAxis, TaskAssessment, TaskDescriptor, TaskFailure, assess};
use crate::task::{PART_TOLERANCE, PartGeometry};

crate::named_enum! {
    /// Where the task frame of a plan came from.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum FrameSource: "task frame source" {
        /// The request's explicit `frame`.
        Request = "request",
        /// The registered object model's task frame.
        Registration = "registration",
    }
}

/// The registration `/plan` ran for the task.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectRegistration {
    pub model_id: String,
    /// Model → cloud frame (the response's `object_pose`).
    pub pose: Pose,
    pub fitness: Real,
    pub rmse: Real,
    pub iterations: usize,
    pub converged: bool,
    /// The functional part's own refinement ([`crate::task::locate`]): the pose the task frame
    /// and the part labels were placed with, and its fitness; `None` when it did not run.
    pub part_pose: Option<Pose>,
    pub part_fitness: Option<Real>,
}

/// What the response says about the task of a functional plan.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskReport {
    pub kind: TaskKind,
    /// The task frame used, in the cloud frame; `None` when none could be placed (then no grasp
    /// is returned while the task constraints are on).
    pub frame: Option<TaskFrame>,
    pub source: Option<FrameSource>,
    /// Present whenever registration ran, trusted or not.
    pub registration: Option<ObjectRegistration>,
    /// Why `frame` is `None`.
    pub unresolved: Option<String>,
}

/// The task in the cloud frame: what eq. 2.13 checks each grasp against.
#[derive(Debug, Clone)]
pub struct TaskGeometry {
    pub descriptor: TaskDescriptor,
    pub frame: TaskFrame,
    /// The registered model's functional parts; `None` for a frame given by the request, which
    /// carries no part labels (the part test is then not made).
    pub parts: Option<PartGeometry>,
    /// The whole registered object in the cloud frame, the scene filter's known geometry
    /// ([`crate::constraints::known`]); `None` for a frame given by the request.
    pub known: Option<KnownObject>,
    /// The direction from the functional part towards what it is mounted on (the lever's leaf,
    /// the bar's cabinet, the grip's kettle body), cloud frame: the side a hand reaches the part
    /// from is the other one. `None` for a frame given by the request.
    pub mount_direction: Option<UnitVector>,
}

impl TaskGeometry {
    /// Eq. 2.13 for one grasp. `contacts` are the pads' contact points from the scene filter;
    /// without it (scene constraints switched off) the TCP origin, the midpoint between the
    /// pads, stands for both.
    pub fn assess(&self, grasp: &Grasp, contacts: Option<[Point; 2]>) -> TaskAssessment {
        let contacts = contacts.unwrap_or_else(|| [grasp.position(); 2]);
        let on_part = self.parts.as_ref().is_none_or(|p| p.holds(&contacts));
        assess(grasp, &self.descriptor, &self.frame, on_part)
    }
}

/// The final ranking score of a task-valid grasp: the scene filter's score (the candidate's
/// score times its stability term, [`crate::constraints::scene::check_near`]) scaled by
/// 0.5 + 0.5·feasibility, feasibility being 1 at f_j = f_req falling to 0 at θ_max
/// ([`TaskAssessment::feasibility`]).
///
/// Why this form: a grasp that passed eq. 2.13 is valid for the task whatever its angle, so the
/// task term only reorders valid grasps and never more than halves a score; a multiplicative
/// term keeps the result in [0, 1] and keeps a poorly held grasp (stability near 0) low however
/// well it is aligned, which an additive mix would not.
pub fn task_score(score: Real, feasibility: Real) -> Real {
    (score * (0.5 + 0.5 * feasibility.clamp(0.0, 1.0))).clamp(0.0, 1.0)
}

/// The reason a task failure is counted under.
pub fn reject_reason(failure: TaskFailure) -> RejectReason {
    match failure {
        TaskFailure::Direction => RejectReason::TaskDirection,
        TaskFailure::Torque => RejectReason::TaskTorque,
        TaskFailure::Part => RejectReason::TaskPart,
    }
}

/// Object points within this distance (m) of the registered functional part are where the
/// geometric planner samples its contacts for a functional task: the part tolerance plus a
/// finger's thickness, so that contacts on every visible face of the part and on its edges are
/// in, and the mount (25 mm or more away) is out.
pub const FOCUS_RADIUS: Real = PART_TOLERANCE + 0.01;

/// The contact samples of the geometric planner for a functional task: farthest point sampling
/// of up to `n` of the object points within [`FOCUS_RADIUS`] of the registered functional
/// part, instead of the whole scene's. The planner's contact budget (1024) spread over a door
/// leaf leaves 20–40 contacts on the lever, too few for the grasps the task needs; the scene
/// filter still checks every candidate against the whole cloud. `None` when the task has no
/// part geometry or fewer than 3 points lie near it.
pub fn focus_samples(
    geometry: &TaskGeometry,
    points: &[Point],
    n: usize,
    rng: &mut SplitMix64,
) -> Result<Option<Vec<usize>>> {
    let Some(parts) = &geometry.parts else {
        return Ok(None);
    };
    let near: Vec<usize> = (0..points.len())
        .filter(|&i| parts.distance(&points[i]) <= FOCUS_RADIUS)
        .collect();
    if near.len() < 3 {
        return Ok(None);
    }
    let subset: Vec<Point> = near.iter().map(|&i| points[i]).collect();
    let first = rng.below(subset.len());
    let chosen = fps::farthest_point_sampling(&subset, n, first)?;
    Ok(Some(chosen.into_iter().map(|k| near[k]).collect()))
}

/// Closing axes for the focused contacts that put the grasp's force axis on the task's
/// direction, for the geometric planner's [`crate::planner::generate_with_axes`]: its own
/// closing axis is the contact's normal, and on a bar seen from the front most normals face the
/// camera, so few of its hands close across the bar the way the task pushes or pulls it.
/// `closing`: x = f_req itself (the hands turn about it, approaching in the plane ⟂ f_req);
/// `pads` and `retract`: the contact normal made ⟂ f_req (y = f_req, resp. z = −f_req, then
/// lie in the plane the hands turn in), skipped where the normal runs along f_req; and made ⟂
/// the registered part's long axis too, where that is not f_req (the drawer's bar): kNN normals
/// on a 10–14 mm bar lean along it, and a closing axis 13–30° off perpendicular to a bar puts
/// the pads on its opposite ends, which fails force closure at μ = 0.8.
pub fn task_axes(
    geometry: &TaskGeometry,
    samples: &[usize],
    normals: &[Vector],
) -> Vec<(usize, UnitVector)> {
    let f = geometry.frame.force_direction;
    let across = geometry
        .parts
        .as_ref()
        .and_then(PartGeometry::long_axis)
        .and_then(|a| UnitVector::try_new(a.into_inner() - f.into_inner() * a.dot(&f), 1e-3));
    samples
        .iter()
        .filter_map(|&i| {
            let axis = match geometry.descriptor.force_axis {
                ForceAxis::Closing => Some(f),
                ForceAxis::Pads | ForceAxis::Retract => {
                    let n = normals.get(i)?;
                    let mut v = n - f.into_inner() * n.dot(&f);
                    if let Some(a) = across {
                        v -= a.into_inner() * v.dot(&a);
                    }
                    UnitVector::try_new(v, 1e-3)
                }
            };
            axis.map(|a| (i, a))
        })
        .collect()
}

/// Hands that reach the functional part from its free side, for the geometric planner's
/// [`crate::planner::generate_with_approaches`]: for each of [`task_axes`]' (contact, closing
/// axis) pairs, the approach towards the part's mount made ⟂ the closing axis (perpendicular
/// to the leaf for a lever, along the pull axis for a bar, radially in towards the body for a
/// kettle's grip), skipped where the closing axis runs within 30° of that direction (the
/// approach would be more than 60° off it). The
/// sampled turns about the closing axis come within half their 45° step of this approach at
/// best; a part that stands a few centimetres off a large surface leaves free space only about
/// it.
pub fn task_approaches(
    geometry: &TaskGeometry,
    axes: &[(usize, UnitVector)],
) -> Vec<(usize, UnitVector, UnitVector)> {
    let Some(m) = geometry.mount_direction else {
        return Vec::new();
    };
    axes.iter()
        .filter_map(|&(i, x)| {
            let z = m.into_inner() - x.into_inner() * x.dot(&m);
            UnitVector::try_new(z, MIN_APPROACH_SINE).map(|z| (i, x, z))
        })
        .collect()
}

/// Smallest sine between a closing axis and the mount direction for [`task_approaches`]:
/// sin 30°, an approach at most 60° off the mount direction.
const MIN_APPROACH_SINE: Real = 0.5;

/// Turns (rad) about the closing axis of the hands [`task_approaches`] asks for: the approach
/// towards the mount and 20° either side of it (the part's registered pose is good to a few
/// degrees, and a hand a little off the normal still passes between part and mount).
pub const TASK_APPROACH_TURNS: [Real; 3] = [
    -(20.0 as Real).to_radians(),
    0.0,
    (20.0 as Real).to_radians(),
];

/// The task filter (eq. 2.13) over the scene filter's survivors: failures are counted (and
/// logged), the rest get the [`task_score`]. `contacts_known` says whether `accepted` came from
/// the scene filter (whose contacts the part test uses) or are unchecked candidates.
pub fn task_filter(
    geometry: &TaskGeometry,
    accepted: Vec<Accepted>,
    contacts_known: bool,
    rejections: &mut Rejections,
    log: &mut RejectedLog,
) -> Vec<Accepted> {
    accepted
        .into_iter()
        .filter_map(|mut a| {
            let contacts = contacts_known.then(|| a.contacts.map(|c| c.point));
            let assessment = geometry.assess(&a.grasp, contacts);
            match assessment.failure {
                Some(failure) => {
                    let reason = reject_reason(failure);
                    rejections.add(reason);
                    log.push(&a.grasp, reason);
                    None
                }
                None => {
                    a.score = task_score(a.score, assessment.feasibility);
                    Some(a)
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_task_term_reorders_valid_grasps_without_more_than_halving_them() {
        assert_eq!(task_score(0.8, 1.0), 0.8);
        assert_eq!(task_score(0.8, 0.0), 0.4);
        assert!((task_score(0.8, 0.5) - 0.6).abs() < 1e-12);
        // Out-of-range feasibility is clamped, the result stays in [0, 1].
        assert_eq!(task_score(1.0, 3.0), 1.0);
        assert_eq!(task_score(0.0, 1.0), 0.0);
    }
}
