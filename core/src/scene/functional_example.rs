//! The functional example scenes shipped in `examples/functional/` (one per task, written by
//! `core/examples/make_functional_examples.rs`): a [`generate_functional`] scene rendered at
//! normal light, its cloud cropped and subsampled, the scene's ground truth, and the truth the
//! task needs, [`FunctionalTruth`]: the object's true pose, its true task frame and which labels
//! are its (functional) parts, all in the camera frame.
//!
//! Files per task `<t>`: `<t>.ply` (binary f32 cloud, camera frame), `<t>.json` (the
//! `graspd-scene/1` ground truth, camera frame), `<t>.task.json` ([`TRUTH_FORMAT`]).

use serde::{Deserialize, Serialize};

use crate::cloud::io::ply;
use crate::error::{Error, Result};
use crate::math::{Point, Pose, Real, UnitVector, Vector, pose_from_row_major, pose_to_row_major};
use crate::rng::SplitMix64;
use crate::scene::functional::{FunctionalKind, TaskFrame};
use crate::scene::functional_scene::{FunctionalScene, generate_functional};
use crate::scene::generate::GeneratorConfig;
use crate::scene::json::CloudRecord;
use crate::scene::noise::NoiseLevel;
use crate::scene::render::render;
use crate::scene::shape::Label;

/// The value of a truth file's `format` field.
pub const TRUTH_FORMAT: &str = "graspd-task-truth/1";

/// Points kept per example cloud: three examples of 30 000 binary f32 points are 1.08 MB.
pub const MAX_EXAMPLE_POINTS: usize = 30_000;

/// Margin (m) kept of the table around each object's footprint.
const CROP_MARGIN: Real = 0.45;

/// The example's seeds: the scene (object dimensions, pose, clutter, camera), the sensor noise,
/// the subsample.
fn seeds(kind: FunctionalKind) -> (u64, u64, u64) {
    match kind {
        FunctionalKind::DoorHandle => (101, 201, 301),
        FunctionalKind::DrawerPull => (102, 202, 302),
        FunctionalKind::KettleHandle => (103, 203, 303),
    }
}

/// The generator settings of the examples: one or two clutter objects, none too wide to grasp,
/// a camera 0.55–0.75 m away at the elevation a robot standing in front of the object would see
/// its functional part from. The door lever and the drawer bar are pressed and pulled with the
/// closing axis near vertical, so their camera sits low (20–28°): the scene filter accepts a pad
/// on an unobserved face only at a silhouette, with the closing axis within 30° of
/// perpendicular to the line of sight (`constraints::scene`). The kettle's grip is closed on
/// horizontally, which a camera at 35–50° sees edge-on.
/// The task benchmark (`core/examples/task_benchmark.rs`) draws its cameras from the same
/// ranges, for the same reason.
pub fn example_config(kind: FunctionalKind) -> GeneratorConfig {
    let elevation_deg = match kind {
        FunctionalKind::DoorHandle | FunctionalKind::DrawerPull => (20.0, 28.0),
        FunctionalKind::KettleHandle => (35.0, 50.0),
    };
    GeneratorConfig {
        objects: (1, 2),
        wide_fraction: 0.0,
        elevation_deg,
        distance: (0.55, 0.75),
        ..GeneratorConfig::default()
    }
}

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

    /// The truth of a generated scene, in its camera frame.
    pub fn of(fs: &FunctionalScene) -> Self {
        let to_camera = fs.scene.camera.pose.inverse();
        Self {
            kind: fs.object.kind,
            object_pose: to_camera * fs.object_pose,
            task_frame: fs.task.transformed(&to_camera),
            parts: fs
                .object
                .parts
                .iter()
                .zip(&fs.part_labels)
                .map(|(p, l)| (p.name.to_owned(), *l, p.functional))
                .collect(),
        }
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

/// One example's three files and a summary of what went into it.
#[derive(Debug, Clone)]
pub struct ExampleFiles {
    pub ply: Vec<u8>,
    pub scene_json: String,
    pub truth_json: String,
    /// Points per part / clutter object / table, for the generator's log.
    pub summary: Vec<(String, usize)>,
}

/// The example of `kind`, deterministic.
pub fn build_example(kind: FunctionalKind) -> Result<ExampleFiles> {
    let (seed, noise_seed, subsample_seed) = seeds(kind);
    let fs = generate_functional(seed, kind, &example_config(kind))?;
    let frame = render(&fs.scene, NoiseLevel::Normal, noise_seed)?;
    let cloud = frame.back_project();
    let rendered = cloud.points.len();
    let footprints: Vec<([Real; 2], [Real; 2])> = fs
        .scene
        .objects
        .iter()
        .map(|o| {
            let b = o.shape.aabb(&o.pose);
            (
                [b.mins.x - CROP_MARGIN, b.mins.y - CROP_MARGIN],
                [b.maxs.x + CROP_MARGIN, b.maxs.y + CROP_MARGIN],
            )
        })
        .collect();
    // Crop in the table frame: the table near the objects and everything up to 0.6 m above it
    // (the tallest door is 0.5 m).
    let kept: Vec<usize> = (0..rendered)
        .filter(|&i| {
            let p = fs.scene.camera.pose * cloud.points[i];
            let near =
                |(lo, hi): &([Real; 2], [Real; 2])| (0..2).all(|k| lo[k] <= p[k] && p[k] <= hi[k]);
            (-0.01..=0.6).contains(&p.z) && footprints.iter().any(near)
        })
        .collect();
    let cropped = kept.len();
    let kept = subsample(kept, MAX_EXAMPLE_POINTS, subsample_seed);
    let points: Vec<Point> = kept.iter().map(|&i| cloud.points[i]).collect();

    let mut summary = Vec::new();
    let count = |label: Option<Label>| kept.iter().filter(|&&i| cloud.labels[i] == label).count();
    for o in &fs.scene.objects {
        summary.push((o.name.clone(), count(Some(o.label))));
    }
    summary.push(("table".into(), count(Some(0))));
    for &label in &fs.functional_labels() {
        let n = count(Some(label));
        // A task whose functional part the camera barely sees makes a poor example.
        if n < 100 {
            return Err(Error::Internal(format!(
                "{} example: the functional part (label {label}) has only {n} points",
                kind.as_str()
            )));
        }
    }

    let record = CloudRecord {
        file: format!("{}.ply", kind.as_str()),
        frame: "camera".into(),
        noise: NoiseLevel::Normal.as_str().into(),
        noise_seed,
        points: points.len(),
        processing: format!(
            "generate_functional(seed {seed}) rendered 640x480 by \
             core/examples/make_functional_examples.rs; kept points with table-frame z in \
             [-0.01, 0.6] m within {CROP_MARGIN} m of an object's footprint ({cropped} of \
             {rendered}); uniform subsample to at most {MAX_EXAMPLE_POINTS} (seed \
             {subsample_seed}), image order kept; binary little-endian float32 x y z"
        ),
    };
    let truth = FunctionalTruth::of(&fs);
    Ok(ExampleFiles {
        ply: ply::encode_binary_le(&points, None),
        scene_json: fs.scene.in_camera_frame().to_json(Some(&record)),
        truth_json: truth.to_json(),
        summary,
    })
}

/// At most `max` of `indices`, chosen uniformly by a seeded partial Fisher–Yates shuffle, in
/// their original order (as the pick example's generator does).
fn subsample(mut indices: Vec<usize>, max: usize, seed: u64) -> Vec<usize> {
    if indices.len() <= max {
        return indices;
    }
    let mut rng = SplitMix64::new(seed);
    for i in 0..max {
        let j = i + rng.below(indices.len() - i);
        indices.swap(i, j);
    }
    indices.truncate(max);
    indices.sort_unstable();
    indices
}
