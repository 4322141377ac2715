//! Registration accuracy and speed on synthetic partial views (DESIGN.md §6): each functional
//! object model (door lever, drawer pull, kettle at nominal size) at a random pose on the table,
//! rendered by the benchmark's camera at each noise level of DESIGN.md §8, with 0/25/50% of its
//! visible surface removed, prepared by `registration::prepare_scene` (3 mm voxels, RANSAC table
//! removal with a depth-scaled margin, speckle components, kNN normals), then PPF + ICP. Prints a
//! Markdown table and, with `--export DIR`, writes every case (scene and model clouds with normals,
//! true pose, our pose and stage times, the table normal) for `tools/registration_reference/`,
//! which runs OpenCV's `ppf_match_3d` and Open3D's ICP on the very same inputs.
//!
//! `cargo run -p grasp-sim --release --example registration_benchmark -- --trials 10 [--export DIR]`
//!
//! Occlusion is a contiguous loss: the view's object points beyond a plane of random
//! orientation through the object are dropped until the requested share is gone, like a nearer
//! object covering one side of it.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use grasp_core::cloud::PointCloud;
use grasp_core::cloud::index::PointIndex;
use grasp_core::math::{Point, Pose, Real, Rotation, UnitVector, Vector, pose_to_row_major};
use grasp_core::registration::request::{RegistrationModel, UPRIGHT_TILT};
use grasp_core::registration::{
    PreparedScene, RegistrationConfig, ScenePrepConfig, Upright, prepare_scene, register,
};
use grasp_core::rng::SplitMix64;
use grasp_core::scene::shape::TABLE_LABEL;
use grasp_core::scene::{Camera, Scene, SceneFrame, Table};
use grasp_core::task::{FunctionalKind, FunctionalObject};
use grasp_sim::scene::generate::{TABLE_HALF_EXTENTS, look_at};
use grasp_sim::scene::render::LabeledCloud;
use grasp_sim::scene::{NoiseLevel, render};

const SUCCESS_ROTATION_DEG: Real = 2.0;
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
        camera: Camera::simulated_sensor(look_at(&eye, &target)),
    };
    (scene, pose)
}

/// The occlusion cut on the rendered view (object pixels only, the table stays), then the
/// registration's own scene preparation (`prepare_scene`: voxels, RANSAC table, speckle
/// components, normals). `None` when nothing is left.
fn scene_cloud(
    view: LabeledCloud,
    occlusion: Real,
    rng: &mut SplitMix64,
) -> Option<(PreparedScene, PointCloud, UnitVector)> {
    let LabeledCloud { mut points, labels } = view;
    if occlusion > 0.0 {
        let on_object = |l: &Option<u32>| l.is_some_and(|l| l != TABLE_LABEL);
        let object: Vec<Point> = points
            .iter()
            .zip(&labels)
            .filter(|(_, l)| on_object(l))
            .map(|(p, _)| *p)
            .collect();
        if object.is_empty() {
            return None;
        }
        let centroid =
            object.iter().fold(Vector::zeros(), |s, p| s + p.coords) / object.len() as Real;
        let dir = rng.unit_vector();
        let mut order: Vec<Real> = object
            .iter()
            .map(|p| (p.coords - centroid).dot(&dir))
            .collect();
        order.sort_by(Real::total_cmp);
        let cut = order[((1.0 - occlusion) * (order.len() - 1) as Real) as usize];
        points = points
            .into_iter()
            .zip(&labels)
            .filter(|(p, l)| !on_object(l) || (p.coords - centroid).dot(&dir) <= cut)
            .map(|(p, _)| p)
            .collect();
    }
    let prepared = prepare_scene(
        &PointCloud::new(points).ok()?,
        &ScenePrepConfig::default(),
        rng,
    )
    .ok()?;
    let cloud = prepared.cloud.clone()?;
    let up = prepared.table?.normal;
    Some((prepared, cloud, up))
}

#[derive(Default)]
struct Tally {
    trials: usize,
    successes: usize,
    rotation_deg: Vec<Real>,
    translation_mm: Vec<Real>,
    prep_ms: Real,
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
        // The same model `/register` serves (surface sampling + PPF table, timed together).
        let build = Instant::now();
        let library_model = RegistrationModel::functional(kind).unwrap();
        let build_ms = build.elapsed().as_secs_f64() * 1e3;
        let (model, model_cloud) = (&library_model.ppf, &library_model.cloud);
        if let Some(dir) = &args.export {
            write_cloud(
                &dir.join(format!("{}_model.txt", kind.as_str())),
                model_cloud,
            );
        }
        for level in levels {
            for occlusion in occlusions {
                let mut tally = Tally::default();
                let mut rng = SplitMix64::new(args.seed ^ (kind as u64) << 40);
                for trial in 0..args.trials {
                    let (scene, object_pose) = view_scene(&object, &mut rng);
                    let frame = render(&scene, level, rng.next_u64()).unwrap();
                    let Some((prepared, cloud, table_up)) =
                        scene_cloud(frame.back_project(), occlusion, &mut rng)
                    else {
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
                        max_tilt: UPRIGHT_TILT,
                    });
                    let result =
                        register(model, model_cloud, &cloud, &config, &mut rng.fork()).unwrap();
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
                        let true_up = (scene.camera.pose.inverse() * Vector::z()).normalize();
                        eprintln!(
                            "{} {} {occlusion}: voxels {} table {} speckle {} kept {}, table tilt {:.1}°; \
                             truth fit {:.3} estimate fit {:.3} (reported {:.3}) axis {:?}",
                            kind.as_str(),
                            level.as_str(),
                            prepared.after_voxel,
                            prepared.table_points,
                            prepared.speckle_points,
                            cloud.len(),
                            table_up.angle(&true_up).to_degrees(),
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
                    tally.prep_ms += prepared.timings.iter().map(|(_, ms)| ms).sum::<Real>();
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
                        let row = |p: &Pose| pose_to_row_major(p).map(|v| v.to_string()).join(" ");
                        std::fs::write(dir.join(format!("{name}_truth.txt")), row(&truth) + "\n")
                            .unwrap();
                        // Our estimate and stage times (ms), and the support-plane normal the
                        // upright prior used, so the reference script scores every method alike.
                        let ours = format!(
                            "{}\n{} {}\n{} {} {}\n",
                            row(&result.pose),
                            result.timings.get("registration_ppf").unwrap_or(0.0),
                            result.timings.get("registration_icp").unwrap_or(0.0),
                            table_up.x,
                            table_up.y,
                            table_up.z
                        );
                        std::fs::write(dir.join(format!("{name}_ours.txt")), ours).unwrap();
                    }
                }
                let n = tally.trials.max(1) as Real;
                writeln!(
                    rows,
                    "| {} | {} | {:.0}% | {}/{} | {:.2} | {:.2} | {:.1} | {:.1} | {:.1} | {:.0} |",
                    kind.as_str(),
                    level.as_str(),
                    occlusion * 100.0,
                    tally.successes,
                    tally.trials,
                    median(&mut tally.rotation_deg.clone()),
                    median(&mut tally.translation_mm.clone()),
                    tally.prep_ms / n,
                    tally.ppf_ms / n,
                    tally.icp_ms / n,
                    build_ms,
                )
                .unwrap();
                total.trials += tally.trials;
                total.successes += tally.successes;
                total.rotation_deg.extend(tally.rotation_deg);
                total.translation_mm.extend(tally.translation_mm);
                total.prep_ms += tally.prep_ms;
                total.ppf_ms += tally.ppf_ms;
                total.icp_ms += tally.icp_ms;
            }
        }
    }
    println!(
        "| object | noise | occlusion | success (≤{SUCCESS_ROTATION_DEG}°, ≤{} mm) | median rot (°) | median trans (mm) | scene prep (ms) | PPF (ms) | ICP (ms) | model build (ms) |",
        SUCCESS_TRANSLATION_M * 1e3
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    print!("{rows}");
    let n = total.trials.max(1) as Real;
    println!(
        "| **all** | | | {}/{} ({:.1}%) | {:.2} | {:.2} | {:.1} | {:.1} | {:.1} | |",
        total.successes,
        total.trials,
        100.0 * total.successes as Real / n,
        median(&mut total.rotation_deg),
        median(&mut total.translation_mm),
        total.prep_ms / n,
        total.ppf_ms / n,
        total.icp_ms / n,
    );
}
