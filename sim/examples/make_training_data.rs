//! Writes the network's training data (models/NETWORK_CONTRACT.md, "Training data shards").
//!
//! `cargo run -p grasp-sim --release --example make_training_data -- --out /work/data/train-v1
//!  --scenes N --seed S --shard-size M [--views V] [--threads T] [--num-points 1024]
//!  [--gt-samples K] [--objects primitives|ycb-train|mixed]`
//!
//! `ycb-train` and `mixed` (each object a YCB TRAIN mesh with probability 1/2, else a primitive)
//! need the meshes: `export GRASPD_YCB_DIR="$(tools/ycb/setup.sh | tail -n 1)"`. Only the TRAIN
//! split is loaded (`YcbLibrary::load(dir, Split::Train)` refuses TEST objects by name).
//!
//! For each scene seed S, S+1, …, S+N−1 (S ≥ [`MIN_TRAIN_SEED`]: the benchmark's TEST scenes use
//! seeds below it, so training never sees a test scene): generate the scene, sample its
//! ground-truth grasps once (table frame) and their contacts with the evaluator, then take V
//! views: the scene's own camera and V−1 cameras drawn from the generator's camera
//! distribution, each rendered at a random noise level of DESIGN.md §8, preprocessed by
//! `grasp_core::pipeline::preprocess` exactly as `/plan` does (viewpoint = the camera), indexed
//! and labeled. Re-rendering reuses the ground truth, the expensive part.
//!
//! Deterministic from the arguments (any `--threads`): scenes are written in seed order.
//!
//! `--gt-samples` (default 128) counts surface points per object (ray hits; see
//! `GroundTruthConfig::samples_per_object`). Data written before that change counted rays, ~5
//! rays per hit on the primitives: /work/data/train-v1's 512 rays were ≈ 100 hits.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

use grasp_core::cloud::RawCloud;
use grasp_core::eval::{EvalConfig, Evaluator, GroundTruthConfig, ground_truth};
use grasp_core::gripper::GripperGeometry;
use grasp_core::math::Point;
use grasp_core::network::NetworkInput;
use grasp_core::network::indexing::{self, IndexingConfig};
use grasp_core::pipeline::{PreprocessConfig, PreprocessInput, Timings, preprocess};
use grasp_core::rng::SplitMix64;
use grasp_core::scene::{Camera, Scene, Split};
use grasp_sim::scene::generate::draw_camera_pose;
use grasp_sim::scene::{GeneratorConfig, NoiseLevel, YcbLibrary, generate_with, render};
use grasp_sim::training::{LabelConfig, ShardBuffer, TrainingSample, label_grasps, label_points};

/// Training scene seeds start here; the benchmark's TEST scenes are below (contract rule).
const MIN_TRAIN_SEED: u64 = 1_000_000;
/// A view whose object cloud has fewer points than this (of N) is skipped: a barely visible
/// scene teaches nothing and would be mostly repeated points.
const MIN_OBJECT_POINTS_FRACTION: usize = 4;
/// The lighting levels of DESIGN.md §8 (no exact renders: the network is served real sensor data).
const LEVELS: [NoiseLevel; 3] = [
    NoiseLevel::Normal,
    NoiseLevel::LowLight,
    NoiseLevel::HighLight,
];

/// Where the objects come from: TRAIN-split YCB meshes only (data/ycb_split.json).
#[derive(Debug, Clone, Copy, PartialEq)]
enum ObjectSource {
    Primitives,
    YcbTrain,
    Mixed,
}

impl ObjectSource {
    fn parse(s: &str) -> Result<Self, String> {
        match s {
            "primitives" => Ok(Self::Primitives),
            "ycb-train" => Ok(Self::YcbTrain),
            "mixed" => Ok(Self::Mixed),
            other => Err(format!(
                "unknown --objects `{other}` (primitives | ycb-train | mixed)"
            )),
        }
    }
    fn as_str(self) -> &'static str {
        match self {
            Self::Primitives => "primitives",
            Self::YcbTrain => "ycb-train",
            Self::Mixed => "mixed",
        }
    }

    fn generator_source(self) -> grasp_sim::scene::ObjectSource {
        use grasp_sim::scene::ObjectSource as Source;
        match self {
            Self::Primitives => Source::Primitives,
            Self::YcbTrain => Source::Ycb(Split::Train),
            Self::Mixed => Source::Mixed {
                split: Split::Train,
                ycb_fraction: 0.5,
            },
        }
    }
}

#[derive(Debug, Clone)]
struct Args {
    out: PathBuf,
    scenes: usize,
    seed: u64,
    shard_size: usize,
    views: usize,
    threads: usize,
    num_points: usize,
    gt_samples: usize,
    objects: ObjectSource,
    /// The TRAIN meshes, loaded once when `objects` needs them.
    ycb: Option<std::sync::Arc<YcbLibrary>>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        out: PathBuf::new(),
        scenes: 0,
        seed: MIN_TRAIN_SEED,
        shard_size: 64,
        views: 4,
        threads: 1,
        num_points: 1024,
        gt_samples: 128,
        objects: ObjectSource::Primitives,
        ycb: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let num = |v: &str| {
            v.parse::<u64>()
                .map_err(|_| format!("{flag}: `{v}` is not a non-negative integer"))
        };
        match flag.as_str() {
            "--out" => args.out = PathBuf::from(value),
            "--scenes" => args.scenes = num(&value)? as usize,
            "--seed" => args.seed = num(&value)?,
            "--shard-size" => args.shard_size = num(&value)? as usize,
            "--views" => args.views = num(&value)? as usize,
            "--threads" => args.threads = num(&value)? as usize,
            "--num-points" => args.num_points = num(&value)? as usize,
            "--gt-samples" => args.gt_samples = num(&value)? as usize,
            "--objects" => args.objects = ObjectSource::parse(&value)?,
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    if args.objects != ObjectSource::Primitives {
        let dir = grasp_core::scene::ycb::dir_from_env()
            .ok_or("--objects ycb-train and mixed need GRASPD_YCB_DIR (tools/ycb/setup.sh)")?;
        let library = YcbLibrary::load(&dir, Split::Train).map_err(|e| e.to_string())?;
        args.ycb = Some(std::sync::Arc::new(library));
    }
    if args.out.as_os_str().is_empty() || args.scenes == 0 {
        return Err("--out DIR and --scenes N (> 0) are required".into());
    }
    if args.seed < MIN_TRAIN_SEED {
        return Err(format!(
            "--seed must be ≥ {MIN_TRAIN_SEED}: lower seeds are reserved for the benchmark's \
             TEST scenes"
        ));
    }
    if args.shard_size == 0 || args.views == 0 || args.threads == 0 || args.gt_samples == 0 {
        return Err("--shard-size, --views, --threads and --gt-samples must be positive".into());
    }
    if !(indexing::MIN_POINTS..=4096).contains(&args.num_points) {
        return Err(format!(
            "--num-points must be in {}..=4096",
            indexing::MIN_POINTS
        ));
    }
    Ok(args)
}

/// What one scene produced, and where its time went.
struct SceneResult {
    samples: Vec<TrainingSample>,
    ground_truth: usize,
    skipped_views: usize,
    gt_ms: f64,
    views_ms: f64,
}

fn process_scene(args: &Args, seed: u64) -> grasp_core::Result<SceneResult> {
    let generator = GeneratorConfig {
        source: args.objects.generator_source(),
        ..GeneratorConfig::default()
    };
    let gripper = GripperGeometry::default();
    let scene = generate_with(seed, &generator, args.ycb.as_deref())?;
    let start = Instant::now();
    let evaluator = Evaluator::new(&scene, gripper, EvalConfig::default())?;
    let gt_config = GroundTruthConfig {
        samples_per_object: args.gt_samples,
        ..GroundTruthConfig::default()
    };
    let gt = ground_truth::sample(&evaluator, &gt_config, seed)?;
    let grasps = label_grasps(&evaluator, &gt)?;
    let gt_ms = start.elapsed().as_secs_f64() * 1e3;

    let start = Instant::now();
    // Stream disjoint from the generator's own (it seeds SplitMix64 with `seed` directly).
    let mut rng = SplitMix64::new(seed ^ 0x7261_696e_5f76_6965);
    let mut samples = Vec::new();
    let mut skipped_views = 0;
    for view in 0..args.views {
        let camera = if view == 0 {
            scene.camera
        } else {
            Camera::simulated_sensor(draw_camera_pose(&mut rng, &generator))
        };
        let level = LEVELS[rng.below(LEVELS.len())];
        let noise_seed = rng.next_u64();
        let mut preprocess_rng = rng.fork();
        let viewed = Scene {
            camera,
            ..scene.clone()
        };
        let cloud = render(&viewed, level, noise_seed)?.back_project();
        let raw = RawCloud {
            points: cloud.points,
            normals: None,
        };
        let input = PreprocessInput {
            viewpoint: Point::origin(),
            workspace: None,
            table: None,
            num_points: args.num_points,
        };
        let pre = match preprocess(
            raw,
            &PreprocessConfig::default(),
            &input,
            &mut preprocess_rng,
            &mut Timings::default(),
        ) {
            Ok(pre) => pre,
            // A view of nothing but table (or nothing at all) is a valid miss, not a failure.
            Err(e) if e.kind() == grasp_core::ErrorKind::InvalidArgument => {
                skipped_views += 1;
                continue;
            }
            Err(e) => return Err(e),
        };
        let Some(objects) = pre
            .objects
            .filter(|o| o.samples.len() * MIN_OBJECT_POINTS_FRACTION >= args.num_points)
        else {
            skipped_views += 1;
            continue;
        };
        let net = NetworkInput::new(&objects, args.num_points, &IndexingConfig::default())?;
        let to_camera = camera.pose.inverse();
        let in_camera: Vec<_> = grasps.iter().map(|g| g.transformed(&to_camera)).collect();
        let labels = label_points(
            &net.points,
            &net.centroid,
            &Point::origin(),
            &in_camera,
            &gripper,
            &LabelConfig::default(),
        );
        samples.push(TrainingSample {
            input: net,
            labels,
            scene_seed: seed,
            view,
        });
    }
    Ok(SceneResult {
        samples,
        ground_truth: grasps.len(),
        skipped_views,
        gt_ms,
        views_ms: start.elapsed().as_secs_f64() * 1e3,
    })
}

fn git_commit() -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()?;
    let dirty = std::process::Command::new("git")
        .args(["status", "--porcelain", "--untracked-files=no"])
        .output()
        .ok()
        .is_some_and(|o| !o.stdout.is_empty());
    out.status.success().then(|| {
        let hash = String::from_utf8_lossy(&out.stdout).trim().to_owned();
        if dirty { format!("{hash}-dirty") } else { hash }
    })
}

fn meta(args: &Args, commit: &Option<String>, origins: &[(u64, usize)]) -> serde_json::Value {
    let ix = IndexingConfig::default();
    let (s1, s2) = indexing::level_sizes(args.num_points);
    let labels = LabelConfig::default();
    serde_json::json!({
        "contract_version": 2,
        "samples": origins.len(),
        "n": args.num_points, "s1": s1, "s2": s2,
        "r1": ix.r1, "k1": ix.k1, "r2": ix.r2, "k2": ix.k2,
        "g": labels.grasps_per_point,
        "contact_radius": labels.contact_radius,
        "scene_seeds": origins.iter().map(|o| o.0).collect::<Vec<_>>(),
        "views": origins.iter().map(|o| o.1).collect::<Vec<_>>(),
        "objects": args.objects.as_str(),
        "split": "train",
        "git_commit": commit,
        "generator": {
            "first_seed": args.seed, "scenes": args.scenes, "views_per_scene": args.views,
            "gt_samples_per_object": args.gt_samples,
            "noise_levels": LEVELS.map(NoiseLevel::as_str),
            "scene_generator": "grasp_sim::scene::GeneratorConfig::default()",
            "preprocess": "grasp_core::pipeline::PreprocessConfig::default()",
        },
    })
}

fn run(args: &Args) -> Result<(), String> {
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let commit = git_commit();
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<(usize, grasp_core::Result<SceneResult>)>();
    let start = Instant::now();
    std::thread::scope(|scope| -> Result<(), String> {
        for _ in 0..args.threads {
            let tx = tx.clone();
            let next = &next;
            scope.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= args.scenes {
                        break;
                    }
                    let result = process_scene(args, args.seed + i as u64);
                    if tx.send((i, result)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        let mut pending = BTreeMap::new();
        let (mut done, mut shard, mut written, mut gt_total) = (0usize, 0usize, 0usize, 0usize);
        let (mut skipped, mut positives, mut gt_ms, mut views_ms) = (0usize, 0usize, 0.0, 0.0);
        let mut buffer = ShardBuffer::default();
        for (i, result) in rx {
            let result = result.map_err(|e| {
                next.store(args.scenes, Ordering::Relaxed);
                format!("scene seed {}: {e}", args.seed + i as u64)
            })?;
            pending.insert(i, result);
            while let Some(r) = pending.remove(&done) {
                done += 1;
                gt_total += r.ground_truth;
                skipped += r.skipped_views;
                gt_ms += r.gt_ms;
                views_ms += r.views_ms;
                for s in r.samples {
                    positives += s.labels.positives();
                    buffer.push(s).map_err(|e| e.to_string())?;
                    if buffer.len() == args.shard_size {
                        written += write_shard(args, &commit, &mut buffer, shard)?;
                        shard += 1;
                    }
                }
                let secs = start.elapsed().as_secs_f64();
                println!(
                    "scene {done}/{}: {} samples written + {} buffered, {} views skipped, \
                     {gt_total} GT grasps, {:.1}% positive points, {:.3} scenes/s \
                     (GT {:.0} ms/scene, views {:.0} ms/scene)",
                    args.scenes,
                    written,
                    buffer.len(),
                    skipped,
                    100.0 * positives as f64
                        / ((written + buffer.len()).max(1) * args.num_points) as f64,
                    done as f64 / secs,
                    gt_ms / done as f64,
                    views_ms / done as f64,
                );
            }
        }
        written += write_shard(args, &commit, &mut buffer, shard)?;
        println!(
            "done: {written} samples from {done} scenes in {:.1} s",
            start.elapsed().as_secs_f64()
        );
        Ok(())
    })
}

fn write_shard(
    args: &Args,
    commit: &Option<String>,
    buffer: &mut ShardBuffer,
    shard: usize,
) -> Result<usize, String> {
    if buffer.is_empty() {
        return Ok(0);
    }
    let dir: PathBuf = Path::new(&args.out).join(format!("shard_{shard:05}"));
    if dir.exists() {
        return Err(format!("{} exists; use a fresh --out", dir.display()));
    }
    let meta = meta(args, commit, &buffer.origins());
    buffer.write(&dir, &meta).map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    match parse_args().and_then(|args| run(&args)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("make_training_data: {message}");
            ExitCode::FAILURE
        }
    }
}
