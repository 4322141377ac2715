//! The functional example scenes shipped in `examples/functional/` (one per task, written by
//! `sim/examples/make_functional_examples.rs`): a [`generate_functional`] scene rendered at
//! normal light, its cloud cropped and subsampled, the scene's ground truth, and the truth the
//! task needs, [`FunctionalTruth`]: the object's true pose, its true task frame and which labels
//! are its (functional) parts, all in the camera frame.
//!
//! Files per task `<t>`: `<t>.ply` (binary f32 cloud, camera frame), `<t>.json` (the
//! `graspd-scene/1` ground truth, camera frame), `<t>.task.json` ([`TRUTH_FORMAT`]).
//!
//! [`FunctionalTruth`]: grasp_core::scene::FunctionalTruth
//! [`TRUTH_FORMAT`]: grasp_core::task::TRUTH_FORMAT

use grasp_core::cloud::io::ply;
use grasp_core::error::{Error, Result};
use grasp_core::math::{Point, Real};
use grasp_core::rng::SplitMix64;
use grasp_core::scene::json::CloudRecord;
use grasp_core::scene::shape::Label;
use grasp_core::task::FunctionalKind;

use crate::scene::functional_scene::generate_functional;
use crate::scene::generate::GeneratorConfig;
use crate::scene::noise::NoiseLevel;
use crate::scene::render::render;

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
/// The task benchmark (`sim/examples/task_benchmark.rs`) draws its cameras from the same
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
        // Part of the committed files, checked byte for byte against the generator: the
        // path stays the one they were written from.
        processing: format!(
            "generate_functional(seed {seed}) rendered 640x480 by \
             core/examples/make_functional_examples.rs; kept points with table-frame z in \
             [-0.01, 0.6] m within {CROP_MARGIN} m of an object's footprint ({cropped} of \
             {rendered}); uniform subsample to at most {MAX_EXAMPLE_POINTS} (seed \
             {subsample_seed}), image order kept; binary little-endian float32 x y z"
        ),
    };
    let truth = fs.truth();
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

#[cfg(test)]
mod tests {
    use super::*;

    const SHIPPED: [(FunctionalKind, &[u8], &str, &str); 3] = [
        (
            FunctionalKind::DoorHandle,
            include_bytes!("../../../examples/functional/door_handle.ply"),
            include_str!("../../../examples/functional/door_handle.json"),
            include_str!("../../../examples/functional/door_handle.task.json"),
        ),
        (
            FunctionalKind::DrawerPull,
            include_bytes!("../../../examples/functional/drawer_pull.ply"),
            include_str!("../../../examples/functional/drawer_pull.json"),
            include_str!("../../../examples/functional/drawer_pull.task.json"),
        ),
        (
            FunctionalKind::KettleHandle,
            include_bytes!("../../../examples/functional/kettle_handle.ply"),
            include_str!("../../../examples/functional/kettle_handle.json"),
            include_str!("../../../examples/functional/kettle_handle.task.json"),
        ),
    ];

    #[test]
    fn shipped_functional_examples_are_what_the_generator_writes() {
        for (kind, ply, scene, truth) in SHIPPED {
            let files = build_example(kind).unwrap();
            let name = kind.as_str();
            let stale = format!(
                "examples/functional/{name}.* are stale: rerun `cargo run -p grasp-sim --example \
                 make_functional_examples --release -- --out examples/functional`"
            );
            assert!(files.ply == ply, "{stale}");
            assert!(files.scene_json == scene, "{stale}");
            assert!(files.truth_json == truth, "{stale}");
        }
    }
}
