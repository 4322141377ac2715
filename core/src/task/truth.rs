//! The ground truth of a functional scene, [`FunctionalTruth`]: the object's true pose, its true
//! task frame and which scene labels are its (functional) parts, all in the camera frame, and its
//! file form (`<t>.task.json` beside the shipped examples' `<t>.ply` and `<t>.json`,
//! [`TRUTH_FORMAT`]). Grasps planned on a generated scene are judged against it, never against
//! the registered frame the planner used.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::math::{Point, Pose, Real, UnitVector, Vector, pose_from_row_major, pose_to_row_major};
use crate::scene::shape::Label;
use crate::task::{FunctionalKind, TaskFrame};

/// The value of a truth file's `format` field.
pub const TRUTH_FORMAT: &str = "graspd-task-truth/1";

/// What the task benchmark and the tests judge a functional grasp against, camera frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionalTruth {
    pub kind: FunctionalKind,
    /// The true object frame → camera frame (the registered `object_pose` estimates it; the
    /// object's dimensions are drawn, so the nominal model never fits it exactly).
    pub object_pose: Pose,
    pub task_frame: TaskFrame,
    /// (part name, scene label, functional) in the object's part order.
    pub parts: Vec<(String, Label, bool)>,
}

impl FunctionalTruth {
    pub fn functional_labels(&self) -> Vec<Label> {
        self.parts
            .iter()
            .filter(|(_, _, f)| *f)
            .map(|(_, l, _)| *l)
            .collect()
    }

    pub fn to_json(&self) -> String {
        let t = &self.task_frame;
        let file = TruthFile {
            format: TRUTH_FORMAT.into(),
            task: self.kind.as_str().into(),
            frame: "camera".into(),
            object_pose: pose_to_row_major(&self.object_pose),
            task_frame: FrameDto {
                origin: t.origin.coords.into(),
                rotation_axis: t.rotation_axis.map(|a| a.into_inner().into()),
                force_direction: t.force_direction.into_inner().into(),
            },
            parts: self
                .parts
                .iter()
                .map(|(name, label, functional)| PartDto {
                    name: name.clone(),
                    label: *label,
                    functional: *functional,
                })
                .collect(),
        };
        let mut text = serde_json::to_string_pretty(&file).unwrap_or_default();
        text.push('\n');
        text
    }

    pub fn from_json(text: &str) -> Result<Self> {
        let file: TruthFile =
            serde_json::from_str(text).map_err(|e| Error::parse("task truth", e.to_string()))?;
        if file.format != TRUTH_FORMAT {
            return Err(Error::parse(
                "task truth",
                format!("format is `{}`, expected `{TRUTH_FORMAT}`", file.format),
            ));
        }
        let kind = FunctionalKind::ALL
            .into_iter()
            .find(|k| k.as_str() == file.task)
            .ok_or_else(|| Error::parse("task truth", format!("unknown task `{}`", file.task)))?;
        let object_pose = pose_from_row_major(&file.object_pose)
            .ok_or_else(|| Error::parse("task truth", "object_pose is not rigid"))?;
        let unit = |v: [Real; 3]| UnitVector::new_normalize(Vector::from(v));
        Ok(Self {
            kind,
            object_pose,
            task_frame: TaskFrame {
                origin: Point::from(file.task_frame.origin),
                rotation_axis: file.task_frame.rotation_axis.map(unit),
                force_direction: unit(file.task_frame.force_direction),
            },
            parts: file
                .parts
                .into_iter()
                .map(|p| (p.name, p.label, p.functional))
                .collect(),
        })
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TruthFile {
    format: String,
    task: String,
    frame: String,
    object_pose: [Real; 16],
    task_frame: FrameDto,
    parts: Vec<PartDto>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameDto {
    origin: [Real; 3],
    rotation_axis: Option<[Real; 3]>,
    force_direction: [Real; 3],
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartDto {
    name: String,
    label: Label,
    functional: bool,
}
