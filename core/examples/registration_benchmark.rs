//! Registration accuracy and speed on synthetic partial views (registration issue, item 5):
//! each functional object model (door lever, drawer pull, kettle at nominal size) at a random
//! pose on the table, rendered by the benchmark's camera at each SPEC noise level, with 0/25/50%
//! of its visible surface removed, preprocessed like `/plan` (3 mm voxels, RANSAC table removal,
//! kNN normals), then PPF + ICP. Prints a Markdown table and, with `--export DIR`, writes every
//! case (scene and model clouds with normals, true pose) for `tools/registration_reference/`,
//! which runs OpenCV's `ppf_match_3d` and Open3D's ICP on the very same inputs.
//!
//! `cargo run -p grasp-core --release --example registration_benchmark -- --trials 10 [--export DIR]`
//!
//! Occlusion is a contiguous loss: the view's object points beyond a plane of random
//! orientation through the object are dropped until the requested share is gone, like a nearer
//! object covering one side of it.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use grasp_core::cloud::index::PointIndex;
use grasp_core::cloud::plane::{RansacConfig, fit_table_plane, split_by_plane};
use grasp_core::cloud::{PointCloud, normals, voxel};
use grasp_core::math::{Point, Pose, Real, Rotation, UnitVector, Vector, pose_to_row_major};
use grasp_core::registration::{PpfConfig, PpfModel, RegistrationConfig, Upright, register};
use grasp_core::rng::SplitMix64;
use grasp_core::scene::generate::{TABLE_HALF_EXTENTS, look_at};
use grasp_core::scene::surface::{sample_surface, thin};
use grasp_core::scene::{
    Camera, FunctionalKind, FunctionalObject, NoiseLevel, Scene, SceneFrame, Table, render,
};

/// Model cloud spacing (m): about the 3 mm voxel of the scene side.
const MODEL_SPACING: Real = 0.003;
const VOXEL: Real = 0.003;
const SUCCESS_ROTATION_DEG: Real = 2.0;
/// Tilt allowed by the upright prior: a RANSAC table normal is good to a degree or two.
const UPRIGHT_TILT_DEG: Real = 10.0;
const SUCCESS_TRANSLATION_M: Real = 0.005;

struct Args {
    trials: usize,
    export: Option<PathBuf>,
    seed: u64,
    only: Option<String>,
}

fn parse_args() -> Args {
    let mut args = Args {
        trials: 10,
        export: None,
        seed: 1,
        only: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = || it.next().unwrap_or_else(|| panic!("{a} needs a value"));
        match a.as_str() {
            "--trials" => args.trials = value().parse().expect("--trials N"),
            "--seed" => args.seed = value().parse().expect("--seed N"),
            "--export" => args.export = Some(PathBuf::from(value())),
            "--only" => args.only = Some(value()),
            other => panic!("unknown argument {other}; see the file's doc comment"),
        }
    }
    args
}

fn model_cloud(object: &FunctionalObject) -> PointCloud {
    let parts = object.place(&Pose::identity(), 1);
    let samples = sample_surface(&parts, 400_000, &mut SplitMix64::new(11)).unwrap();
    let samples = thin(&samples, MODEL_SPACING).unwrap();
    let (points, normals): (Vec<Point>, Vec<Vector>) =
        samples.iter().map(|s| (s.point, s.normal)).unzip();
    PointCloud::new(points)
        .unwrap()
        .with_normals(normals)
        .unwrap()
}

/// The object alone on the table at a random pose, seen from the benchmark's camera range.
fn view_scene(object: &FunctionalObject, rng: &mut SplitMix64) -> (Scene, Pose) {
    let yaw = rng.range(-1.0, 1.0);
    let pose = Pose::from_parts(
        Vector::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05), 0.0).into(),
        Rotation::from_axis_angle(&Vector::z_axis(), yaw),
    );
    let target = object.task.transformed(&pose).origin;
    let elevation = rng.range(30.0_f64, 80.0).to_radians();
    let distance = rng.range(0.5, 0.9);
    let azimuth = -std::f64::consts::FRAC_PI_2 + rng.range(-0.26, 0.26);
    let eye = target
        + Vector::new(
            elevation.cos() * azimuth.cos(),
            elevation.cos() * azimuth.sin(),
            elevation.sin(),
        ) * distance;
    let scene = Scene {
        frame: SceneFrame::Table,
        seed: 0,
        table: Table {
            pose: Pose::identity(),
            half_extents: Vector::from(TABLE_HALF_EXTENTS),
        },
        objects: object.place(&pose, 1),
        camera: Camera::spec(look_at(&eye, &target)),
    };
    (scene, pose)
}

/// The view's cloud preprocessed like `/plan`: voxels, RANSAC table removal, normals; then the
/// occlusion cut. `None` when too little is left.
fn scene_cloud(
    points: Vec<Point>,
    occlusion: Real,
    rng: &mut SplitMix64,
) -> Option<(PointCloud, UnitVector)> {
    let viewpoint = Point::origin();
    let dense = voxel::voxel_downsample(&PointCloud::new(points).ok()?, VOXEL).ok()?;
    let ransac = RansacConfig::default();
    let plane = fit_table_plane(dense.points(), &ransac, &viewpoint, rng)
        .ok()??
        .plane;
    let above = split_by_plane(&dense, &plane, ransac.distance_threshold)
        .ok()?
        .above?;
    let mut kept: Vec<Point> = above.points().to_vec();
    if occlusion > 0.0 {
        let centroid = kept.iter().fold(Vector::zeros(), |s, p| s + p.coords) / kept.len() as Real;
        let dir = rng.unit_vector();
        let mut order: Vec<Real> = kept
            .iter()
            .map(|p| (p.coords - centroid).dot(&dir))
            .collect();
        order.sort_by(Real::total_cmp);
        let cut = order[((1.0 - occlusion) * (order.len() - 1) as Real) as usize];
        kept.retain(|p| (p.coords - centroid).dot(&dir) <= cut);
    }
    if kept.len() < 50 {
        return None;
    }
    let index = PointIndex::new(&kept)?;
    let n = normals::estimate_normals_with_index(&index, &kept, &kept, 16, &viewpoint).ok()?;
    let cloud = PointCloud::new(kept).ok()?.with_normals(n).ok()?;
    Some((cloud, plane.normal))
}

#[derive(Default)]
struct Tally {
    trials: usize,
    successes: usize,
    rotation_deg: Vec<Real>,
    translation_mm: Vec<Real>,
    ppf_ms: Real,
    icp_ms: Real,
}

fn median(v: &mut [Real]) -> Real {
    if v.is_empty() {
        return Real::NAN;
    }
    v.sort_by(Real::total_cmp);
    v[v.len() / 2]
}

fn write_cloud(path: &std::path::Path, cloud: &PointCloud) {
    let mut text = String::new();
    let normals = cloud.normals().unwrap();
    for (p, n) in cloud.points().iter().zip(normals) {
        writeln!(text, "{} {} {} {} {} {}", p.x, p.y, p.z, n.x, n.y, n.z).unwrap();
    }
    std::fs::write(path, text).unwrap();
}

fn main() {
    let args = parse_args();
    let levels = [
        NoiseLevel::Normal,
        NoiseLevel::LowLight,
        NoiseLevel::HighLight,
    ];
    let occlusions = [0.0, 0.25, 0.5];
    let mut rows = String::new();
    let mut total = Tally::default();
    if let Some(dir) = &args.export {
        std::fs::create_dir_all(dir).unwrap();
    }
    for kind in FunctionalKind::ALL {
        if args.only.as_ref().is_some_and(|o| o != kind.as_str()) {
            continue;
        }
        let object = FunctionalObject::nominal(kind).unwrap();
        let model_cloud = model_cloud(&object);
        let build = Instant::now();
        let model = PpfModel::build(&model_cloud, &PpfConfig::default()).unwrap();
        let build_ms = build.elapsed().as_secs_f64() * 1e3;
        if let Some(dir) = &args.export {
            write_cloud(
                &dir.join(format!("{}_model.txt", kind.as_str())),
                &model_cloud,
            );
        }
        for level in levels {
            for occlusion in occlusions {
                let mut tally = Tally::default();
                let mut rng = SplitMix64::new(args.seed ^ (kind as u64) << 40);
                for trial in 0..args.trials {
                    let (scene, object_pose) = view_scene(&object, &mut rng);
                    let frame = render(&scene, level, rng.next_u64()).unwrap();
                    let points = frame.back_project().points;
                    let Some((cloud, table_up)) = scene_cloud(points, occlusion, &mut rng) else {
                        tally.trials += 1;
                        continue;
                    };
                    // Ground truth in the camera frame: model → table → camera.
                    let truth = scene.camera.pose.inverse() * object_pose;
                    // The objects stand on the table: model +z along the table normal.
                    let mut config = RegistrationConfig::default();
                    config.ppf.upright = Some(Upright {
                        model_up: Vector::z_axis(),
                        scene_up: table_up,
                        max_tilt: UPRIGHT_TILT_DEG.to_radians(),
                    });
                    let result =
                        register(&model, &model_cloud, &cloud, &config, &mut rng.fork()).unwrap();
                    if std::env::var_os("REG_DEBUG").is_some() {
                        let index = PointIndex::new(cloud.points()).unwrap();
                        let fit = |pose: &Pose| {
                            let d: Vec<Real> = model_cloud
                                .points()
                                .iter()
                                .map(|p| index.nearest_one(&(pose * p)).distance_squared.sqrt())
                                .collect();
                            d.iter().filter(|&&d| d < 0.003).count() as Real / d.len() as Real
                        };
                        eprintln!(
                            "truth fit {:.3} estimate fit {:.3} (reported {:.3}) axis {:?}",
                            fit(&truth),
                            fit(&result.pose),
                            result.fitness,
                            (truth.inverse() * result.pose).rotation.axis()
                        );
                    }
                    let rot = result.pose.rotation.angle_to(&truth.rotation).to_degrees();
                    let trans = (result.pose.translation.vector - truth.translation.vector).norm();
                    tally.trials += 1;
                    tally.successes +=
                        (rot <= SUCCESS_ROTATION_DEG && trans <= SUCCESS_TRANSLATION_M) as usize;
                    tally.rotation_deg.push(rot);
                    tally.translation_mm.push(trans * 1e3);
                    tally.ppf_ms += result.timings.get("registration_ppf").unwrap_or(0.0);
                    tally.icp_ms += result.timings.get("registration_icp").unwrap_or(0.0);
                    if let Some(dir) = &args.export {
                        let name = format!(
                            "{}_{}_{}_{trial}",
                            kind.as_str(),
                            level.as_str(),
                            (occlusion * 100.0) as u32
                        );
                        write_cloud(&dir.join(format!("{name}_scene.txt")), &cloud);
                        let pose = pose_to_row_major(&truth).map(|v| v.to_string()).join(" ");
                        std::fs::write(dir.join(format!("{name}_truth.txt")), pose + "\n").unwrap();
                    }
                }
                let n = tally.trials.max(1) as Real;
                writeln!(
                    rows,
                    "| {} | {} | {:.0}% | {}/{} | {:.2} | {:.2} | {:.1} | {:.1} | {:.0} |",
                    kind.as_str(),
                    level.as_str(),
                    occlusion * 100.0,
                    tally.successes,
                    tally.trials,
                    median(&mut tally.rotation_deg.clone()),
                    median(&mut tally.translation_mm.clone()),
                    tally.ppf_ms / n,
                    tally.icp_ms / n,
                    build_ms,
                )
                .unwrap();
                total.trials += tally.trials;
                total.successes += tally.successes;
                total.rotation_deg.extend(tally.rotation_deg);
                total.translation_mm.extend(tally.translation_mm);
                total.ppf_ms += tally.ppf_ms;
                total.icp_ms += tally.icp_ms;
            }
        }
    }
    println!(
        "| object | noise | occlusion | success (≤{SUCCESS_ROTATION_DEG}°, ≤{} mm) | median rot (°) | median trans (mm) | PPF (ms) | ICP (ms) | model build (ms) |",
        SUCCESS_TRANSLATION_M * 1e3
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    print!("{rows}");
    let n = total.trials.max(1) as Real;
    println!(
        "| **all** | | | {}/{} ({:.1}%) | {:.2} | {:.2} | {:.1} | {:.1} | |",
        total.successes,
        total.trials,
        100.0 * total.successes as Real / n,
        median(&mut total.rotation_deg),
        median(&mut total.translation_mm),
        total.ppf_ms / n,
        total.icp_ms / n,
    );
}
