//! The evaluator's cost: 50 grasps on a 5-object generated scene (it runs inside `/evaluate`, so it
//! must stay within milliseconds), the cloud variant on the same grasps, and ground-truth sampling.

use criterion::{Criterion, criterion_group, criterion_main};
use grasp_core::cloud::PointCloud;
use grasp_core::eval::{CloudEvaluator, EvalConfig, Evaluator, GroundTruthConfig, ground_truth};
use grasp_core::grasp::Grasp;
use grasp_core::gripper::GripperGeometry;
use grasp_core::math::{Point, Pose, Rotation, Vector};
use grasp_core::rng::SplitMix64;
use grasp_sim::scene::{GeneratorConfig, NoiseLevel, generate, render};

fn bench(c: &mut Criterion) {
    let config = GeneratorConfig {
        objects: (5, 5),
        ..GeneratorConfig::default()
    };
    let scene = generate(21, &config).unwrap();
    let gripper = GripperGeometry::default();
    let eval = Evaluator::new(&scene, gripper, EvalConfig::default()).unwrap();
    let gt = ground_truth::sample(&eval, &GroundTruthConfig::default(), 1).unwrap();
    // Half ground truth (they close and run the contact search), half perturbed ones.
    let mut rng = SplitMix64::new(2);
    let grasps: Vec<Grasp> = (0..50)
        .map(|i| {
            let g = gt[(i * 7919) % gt.len()].grasp;
            if i % 2 == 0 {
                g
            } else {
                Grasp {
                    pose: Pose::from_parts(
                        (g.pose.translation.vector + rng.unit_vector() * 0.02).into(),
                        Rotation::from_scaled_axis(rng.unit_vector() * 0.4) * g.pose.rotation,
                    ),
                    ..g
                }
            }
        })
        .collect();
    c.bench_function("eval/shapes_50_grasps_5_objects", |b| {
        b.iter(|| eval.evaluate_all(&grasps).unwrap())
    });

    let frame = render(&scene, NoiseLevel::None, 0).unwrap();
    let labeled = frame.back_project();
    // Exact normals from the shapes stand in for the kNN PCA estimate (not in main yet).
    let world: Vec<Point> = labeled
        .points
        .iter()
        .map(|p| scene.camera.pose * p)
        .collect();
    let normals: Vec<Vector> = world
        .iter()
        .zip(&labeled.labels)
        .map(|(p, label)| {
            let object = label.and_then(|l| scene.object(l));
            object
                .and_then(|o| {
                    let local = o.pose.inverse_transform_point(p);
                    let proj = o.shape.as_shape().project_local_point(&local, false);
                    let n = o.pose.rotation * (local - proj.point);
                    (n.norm() > 1e-9).then(|| n.normalize())
                })
                .unwrap_or_else(|| scene.table.plane().normal.into_inner())
        })
        .collect();
    let cloud = PointCloud::new(world)
        .unwrap()
        .with_normals(normals)
        .unwrap();
    let cloud_eval = CloudEvaluator::new(
        &cloud,
        Some(&labeled.labels),
        Some(scene.table.plane()),
        gripper,
        EvalConfig::default(),
    )
    .unwrap();
    c.bench_function("eval/cloud_50_grasps_5_objects", |b| {
        b.iter(|| cloud_eval.evaluate_all(&grasps).unwrap())
    });

    let small = GroundTruthConfig {
        samples_per_object: 16,
        ..GroundTruthConfig::default()
    };
    c.bench_function("eval/ground_truth_16_samples_5_objects", |b| {
        b.iter(|| ground_truth::sample(&eval, &small, 3).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
