//! Writes the example scene shipped in the repository: `scene.ply` (the camera-frame cloud) and
//! `scene.json` (the ground truth in the camera frame) under `--out` (default `examples/`).
//!
//! `cargo run -p grasp-sim --example make_example_scene --release -- --out examples/`
//! regenerates both files bit for bit; `--check` compares instead of writing and exits with 1 on
//! any difference. `--full-frame FILE.ply` also writes the whole render, every valid pixel of
//! the 640×480 view back-projected (~250 000 points, not committed), the full-frame cloud of the
//! load benchmark (`scripts/bench-load.sh`).
//!
//! Recipe: generator seed [`SEED`] with five objects, none too wide for the gripper; render at
//! 640×480 with normal-light noise (seed [`NOISE_SEED`]); back-project; keep the points above the
//! table top (−1 cm … +30 cm, table frame) within [`CROP_MARGIN`] of an object's footprint;
//! subsample to at most [`MAX_POINTS`] by a seeded uniform choice of points kept in image order.

use std::path::PathBuf;
use std::process::ExitCode;

use grasp_core::cloud::io::ply;
use grasp_core::math::{Point, Real};
use grasp_core::rng::SplitMix64;
use grasp_core::scene::CloudRecord;
use grasp_sim::scene::{GeneratorConfig, NoiseLevel, generate, render};

#[path = "common/generated.rs"]
mod generated;

const SEED: u64 = 15;
const NOISE_SEED: u64 = 8;
const SUBSAMPLE_SEED: u64 = 9;
const OBJECTS: usize = 5;
/// Margin (m) around each object's footprint (table-frame bounding box) kept of the table.
const CROP_MARGIN: Real = 0.05;
const MAX_POINTS: usize = 30_000;
/// Fewest points per object in the final cloud: an object the camera barely sees would make a
/// poor example, so the program refuses to write such a scene.
const MIN_OBJECT_POINTS: usize = 300;

fn main() -> ExitCode {
    let mut out = PathBuf::from("examples");
    let mut check = false;
    let mut full_frame: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--out" => match args.next() {
                Some(dir) => out = PathBuf::from(dir),
                None => return fail("--out needs a directory"),
            },
            "--check" => check = true,
            "--full-frame" => match args.next() {
                Some(file) => full_frame = Some(PathBuf::from(file)),
                None => return fail("--full-frame needs a file"),
            },
            other => {
                return fail(&format!(
                    "unknown argument `{other}` (use --out DIR, --check, --full-frame FILE)"
                ));
            }
        }
    }
    let (ply_bytes, json, full) = match build() {
        Ok(files) => files,
        Err(message) => return fail(&message),
    };
    if let Some(path) = &full_frame
        && let Err(e) = std::fs::write(path, &full)
    {
        return fail(&format!("writing {}: {e}", path.display()));
    }
    let files = [("scene.ply", ply_bytes), ("scene.json", json.into_bytes())];
    for (name, bytes) in &files {
        if let Err(message) = generated::write_or_check(&out.join(name), bytes, check) {
            return fail(&message);
        }
    }
    ExitCode::SUCCESS
}

fn fail(message: &str) -> ExitCode {
    eprintln!("make_example_scene: {message}");
    ExitCode::FAILURE
}

/// The two files' contents, and the whole render as a PLY.
fn build() -> Result<(Vec<u8>, String, Vec<u8>), String> {
    let config = GeneratorConfig {
        objects: (OBJECTS, OBJECTS),
        wide_fraction: 0.0,
        ..GeneratorConfig::default()
    };
    let scene = generate(SEED, &config).map_err(|e| e.to_string())?;
    if scene.objects.len() != OBJECTS {
        return Err(format!(
            "seed {SEED} placed {} objects",
            scene.objects.len()
        ));
    }
    let frame = render(&scene, NoiseLevel::Normal, NOISE_SEED).map_err(|e| e.to_string())?;
    let cloud = frame.back_project();
    let rendered = cloud.points.len();

    // Crop in the table frame (the generator's frame): the table around each object's
    // footprint, and everything above it.
    let footprints: Vec<([Real; 2], [Real; 2])> = scene
        .objects
        .iter()
        .map(|o| {
            let aabb = o.shape.aabb(&o.pose);
            (
                [aabb.mins.x - CROP_MARGIN, aabb.mins.y - CROP_MARGIN],
                [aabb.maxs.x + CROP_MARGIN, aabb.maxs.y + CROP_MARGIN],
            )
        })
        .collect();
    let kept: Vec<usize> = (0..rendered)
        .filter(|&i| {
            let p = scene.camera.pose * cloud.points[i];
            let near =
                |(lo, hi): &([Real; 2], [Real; 2])| (0..2).all(|k| lo[k] <= p[k] && p[k] <= hi[k]);
            (-0.01..=0.30).contains(&p.z) && footprints.iter().any(near)
        })
        .collect();
    let cropped = kept.len();
    let kept = subsample(kept, MAX_POINTS, SUBSAMPLE_SEED);
    let points: Vec<Point> = kept.iter().map(|&i| cloud.points[i]).collect();

    let mut per_object = vec![0usize; scene.objects.len() + 1];
    for &i in &kept {
        if let Some(label) = cloud.labels[i] {
            per_object[label as usize] += 1;
        }
    }
    for o in &scene.objects {
        let n = per_object[o.label as usize];
        if n < MIN_OBJECT_POINTS {
            return Err(format!("{} has only {n} points in the cloud", o.name));
        }
        println!("{:<12} {n:>6} points", o.name);
    }
    println!("table        {:>6} points", per_object[0]);
    println!(
        "rendered {rendered} points, {cropped} after the crop, {} kept",
        points.len()
    );

    let record = CloudRecord {
        file: "scene.ply".into(),
        frame: "camera".into(),
        noise: NoiseLevel::Normal.as_str().into(),
        noise_seed: NOISE_SEED,
        points: points.len(),
        // Part of the committed files, checked byte for byte against the generator: the
        // path stays the one they were written from.
        processing: format!(
            "rendered 640x480 by core/examples/make_example_scene.rs; kept points with table-frame \
             z in [-0.01, 0.30] m within {CROP_MARGIN} m of an object's footprint ({cropped} of \
             {rendered}); uniform subsample to at most {MAX_POINTS} (seed {SUBSAMPLE_SEED}), \
             image order kept; binary little-endian float32 x y z"
        ),
    };
    let json = scene.in_camera_frame().to_json(Some(&record));
    Ok((
        ply::encode_binary_le(&points, None),
        json,
        ply::encode_binary_le(&cloud.points, None),
    ))
}

/// At most `max` of `indices`, chosen uniformly by a seeded partial Fisher–Yates shuffle, in
/// their original order.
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
