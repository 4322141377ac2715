//! Task success as the Fig. 9 benchmark judges it: a returned grasp serves the
//! task when the evaluator's closing on the TRUE scene succeeds (collision-free, both pads on one
//! object, force closure at μ ≤ the threshold, DESIGN.md §7), that object is a TRUE functional
//! part (the lever, the bar, the kettle's grip), and eq. 2.13's direction and torque hold against
//! the TRUE task frame of the generated object, never the registered one the planner used.
//!
//! The scene is judged part by part: the generator's primitives (the lever, its neck, its rose, the
//! leaf) are separate objects, so the closing simulation's inside tests are exact on each; the
//! shipped union meshes of `models/objects/` overlap at the joints, where parry's pseudo-normal
//! inside test can be wrong (`scene::functional_model`). The parts are declared one rigid body
//! ([`Evaluator::with_rigid_groups`]): a pad meeting the drawer bar and its post in the same step
//! holds the pull, it is not wedged between two objects. A grasp succeeds for the task when both
//! pads' contacts lie on functional parts.
//!
//! The task ground truth is the evaluator's own antipodal sampler run on the functional parts
//! only, each sampled grasp kept when it passes the same judgement.

use grasp_core::error::Result;
use grasp_core::eval::closing::Evaluator;
use grasp_core::eval::ground_truth::{GroundTruthConfig, GroundTruthGrasp, sample_objects};
use grasp_core::eval::verdict::{EvalConfig, Verdict, VerdictReason};
use grasp_core::grasp::Grasp;
use grasp_core::gripper::GripperGeometry;
use grasp_core::scene::{Label, Scene};
use grasp_core::task::TaskFrame;
use grasp_core::task::{TaskAssessment, TaskDescriptor, TaskFailure, assess};

/// Why a grasp does or does not serve the task, first failure first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TaskOutcome {
    Ok,
    /// The evaluator's closing failed (collision, no contact, two objects, no force closure).
    Grasp(VerdictReason),
    /// It closed with force closure, but not on a functional part.
    OffPart,
    /// ∠(f_j, f_req) ≥ θ_max in the true frame.
    Direction,
    /// τ = F·R < τ_min about the true rotation axis.
    Torque,
}

impl TaskOutcome {
    pub fn as_str(self) -> &'static str {
        match self {
            TaskOutcome::Ok => "ok",
            TaskOutcome::Grasp(reason) => reason.as_str(),
            TaskOutcome::OffPart => "off_part",
            TaskOutcome::Direction => "task_direction",
            TaskOutcome::Torque => "task_torque",
        }
    }
}

/// The judgement of one grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskVerdict {
    pub verdict: Verdict,
    /// Eq. 2.13 in the true task frame (its `failure` includes the part test).
    pub assessment: TaskAssessment,
    pub outcome: TaskOutcome,
}

impl TaskVerdict {
    pub fn success(&self) -> bool {
        self.outcome == TaskOutcome::Ok
    }

    /// The evaluator's verdict with `success` replaced by the task success: what
    /// [`grasp_core::eval::metrics::compute`] ranks for the task's precision@k.
    pub fn as_task_verdict(&self) -> Verdict {
        Verdict {
            success: self.success(),
            ..self.verdict
        }
    }
}

/// The true scene, the task and its true frame, all in the grasps' frame.
#[derive(Debug)]
pub struct TaskJudge<'a> {
    evaluator: Evaluator<'a>,
    descriptor: TaskDescriptor,
    frame: TaskFrame,
    functional: Vec<Label>,
}

impl<'a> TaskJudge<'a> {
    /// `parts`: the labels of the functional object's parts (one rigid body); `functional`:
    /// those of its functional parts.
    pub fn new(
        scene: &'a Scene,
        descriptor: TaskDescriptor,
        frame: TaskFrame,
        (parts, functional): (Vec<Label>, Vec<Label>),
        gripper: GripperGeometry,
        config: EvalConfig,
    ) -> Result<Self> {
        descriptor.validate()?;
        Ok(Self {
            evaluator: Evaluator::new(scene, gripper, config)?.with_rigid_groups(&[parts]),
            descriptor,
            frame,
            functional,
        })
    }

    pub fn evaluator(&self) -> &Evaluator<'a> {
        &self.evaluator
    }

    fn is_functional(&self, label: Option<Label>) -> bool {
        label.is_some_and(|l| self.functional.contains(&l))
    }

    /// The judgement of `grasp`; an error only for a non-finite pose.
    pub fn judge(&self, grasp: &Grasp) -> Result<TaskVerdict> {
        let verdict = self.evaluator.evaluate(grasp)?;
        let on_part = verdict.success
            && verdict
                .contacts
                .is_some_and(|c| c.iter().all(|c| self.is_functional(c.object)));
        let assessment = assess(grasp, &self.descriptor, &self.frame, on_part);
        let outcome = if !verdict.success {
            TaskOutcome::Grasp(verdict.reason)
        } else {
            match assessment.failure {
                None => TaskOutcome::Ok,
                Some(TaskFailure::Part) => TaskOutcome::OffPart,
                Some(TaskFailure::Direction) => TaskOutcome::Direction,
                Some(TaskFailure::Torque) => TaskOutcome::Torque,
            }
        };
        Ok(TaskVerdict {
            verdict,
            assessment,
            outcome,
        })
    }

    /// Judgements in the order of `grasps`.
    pub fn judge_all(&self, grasps: &[Grasp]) -> Result<Vec<TaskVerdict>> {
        grasps.iter().map(|g| self.judge(g)).collect()
    }

    /// The task's ground truth: the antipodal sampler on the functional parts (every sampled
    /// grasp already closes on its part with force closure), kept where eq. 2.13 holds in the
    /// true frame.
    pub fn ground_truth(
        &self,
        config: &GroundTruthConfig,
        seed: u64,
    ) -> Result<Vec<GroundTruthGrasp>> {
        let sampled = sample_objects(
            &self.evaluator,
            |l| self.functional.contains(&l),
            config,
            seed,
        )?;
        Ok(sampled
            .into_iter()
            .filter(|g| {
                assess(&g.grasp, &self.descriptor, &self.frame, true)
                    .failure
                    .is_none()
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::math::{Pose, Rotation, Vector, na};
    use grasp_core::task::{FunctionalKind, FunctionalObject};
    use grasp_core::testing::{box_on_table, scene as on_table};

    /// The nominal door alone on a table, in the table frame; (all part labels, functional).
    fn door() -> (Scene, FunctionalObject, (Vec<Label>, Vec<Label>)) {
        let object = FunctionalObject::nominal(FunctionalKind::DoorHandle).unwrap();
        let objects = object.place(&Pose::identity(), 1);
        let parts = objects.iter().map(|o| o.label).collect();
        let functional = object.functional_parts().map(|i| i as Label + 1).collect();
        (on_table(objects), object, (parts, functional))
    }

    /// The door task's judge of [`door`]'s scene.
    fn door_judge<'a>(
        scene: &'a Scene,
        object: &FunctionalObject,
        labels: (Vec<Label>, Vec<Label>),
    ) -> TaskJudge<'a> {
        TaskJudge::new(
            scene,
            TaskDescriptor::builtin(FunctionalKind::DoorHandle),
            object.task,
            labels,
            GripperGeometry::default(),
            EvalConfig::default(),
        )
        .unwrap()
    }

    /// Closing along `closing`, approaching along `approach`, at `at`.
    fn grasp(at: Vector, closing: Vector, approach: Vector) -> Grasp {
        let y = approach.cross(&closing);
        let rotation = Rotation::from_matrix(&na::Matrix3::from_columns(&[closing, y, approach]));
        Grasp {
            pose: Pose::from_parts(at.into(), rotation),
            width: 0.03,
            score: 1.0,
        }
    }

    #[test]
    fn a_lever_grasp_serves_the_task_and_the_same_hand_turned_or_moved_does_not() {
        let (scene, object, labels) = door();
        let judge = door_judge(&scene, &object, labels);
        let lever = object.parts.iter().find(|p| p.name == "lever").unwrap();
        let far_end = lever.shape.aabb(&lever.pose).mins.x;
        // Vertical closing across the lever 2 cm in from its free end, approaching the door.
        let at = Vector::new(
            far_end + 0.02,
            lever.pose.translation.y,
            lever.pose.translation.z,
        );
        let good = judge.judge(&grasp(at, Vector::z(), Vector::y())).unwrap();
        assert_eq!(good.outcome, TaskOutcome::Ok, "{good:?}");
        // Closing along the lever's length from below: holds, but pushes sideways.
        let sideways = judge.judge(&grasp(at, Vector::y(), Vector::z())).unwrap();
        assert_ne!(sideways.outcome, TaskOutcome::Ok);
        // Near the spindle: on the lever, lever arm too short (or the neck is in the way).
        let spindle =
            object.task.origin.coords + Vector::new(-0.02, at.y - object.task.origin.y, 0.0);
        let near = judge
            .judge(&grasp(spindle, Vector::z(), Vector::y()))
            .unwrap();
        assert!(
            matches!(
                near.outcome,
                TaskOutcome::Torque | TaskOutcome::Grasp(VerdictReason::Collision)
            ),
            "{near:?}"
        );
        // Empty space in front of the lever closes on nothing.
        let air = judge
            .judge(&grasp(at - Vector::y() * 0.1, Vector::z(), Vector::y()))
            .unwrap();
        assert_eq!(air.outcome, TaskOutcome::Grasp(VerdictReason::NoContact));
    }

    #[test]
    fn task_ground_truth_lies_on_the_functional_part_and_passes_its_own_judgement() {
        let (scene, object, labels) = door();
        let functional = labels.1.clone();
        let judge = door_judge(&scene, &object, labels);
        let config = GroundTruthConfig {
            samples_per_object: 24,
            ..GroundTruthConfig::default()
        };
        let gt = judge.ground_truth(&config, 5).unwrap();
        assert!(gt.len() >= 10, "only {} task grasps", gt.len());
        for g in &gt {
            assert!(functional.contains(&g.object_label));
            assert_eq!(judge.judge(&g.grasp).unwrap().outcome, TaskOutcome::Ok);
        }
        // The unfiltered sample on the lever holds grasps the task refuses.
        let all =
            sample_objects(judge.evaluator(), |l| functional.contains(&l), &config, 5).unwrap();
        assert!(all.len() > gt.len(), "{} vs {}", all.len(), gt.len());
    }

    #[test]
    fn two_parts_of_one_body_touched_at_once_are_held_not_a_collision() {
        // Two 2 cm cubes side by side, touching: a top-down hand closing along y over their seam
        // meets both with each pad in the same step.
        let half = Vector::new(0.01, 0.01, 0.01);
        let scene = on_table(vec![
            box_on_table(1, -0.01, 0.0, half),
            box_on_table(2, 0.01, 0.0, half),
        ]);
        let hand = grasp(Vector::new(0.0, 0.0, 0.015), Vector::y(), -Vector::z());
        let config = EvalConfig::default();
        let plain = Evaluator::new(&scene, GripperGeometry::default(), config).unwrap();
        assert_eq!(
            plain.evaluate(&hand).unwrap().reason,
            VerdictReason::Collision
        );
        let rigid = Evaluator::new(&scene, GripperGeometry::default(), config)
            .unwrap()
            .with_rigid_groups(&[vec![1, 2]]);
        let v = rigid.evaluate(&hand).unwrap();
        assert!(v.success, "{v:?}");
        // Each pad's contact names the part met first in scene order.
        assert_eq!(v.contacts.unwrap().map(|c| c.object), [Some(1); 2]);
    }
}
