//! End-to-end registration tests: PPF + ICP on noisy partial views of an asymmetric lever and a
//! box, clutter, a scene without the object, and the refused inputs.

use super::*;
use crate::cloud::PointCloud;
use crate::error::Error;
use crate::math::{Point, Pose, Real, Vector};
use crate::rng::SplitMix64;
use crate::testing::{self, box_pose_error, pose_error};

const MAX_ROTATION_DEG: Real = 2.0;
const MAX_TRANSLATION: Real = 0.005;

/// Registers `trials` random poses of `surface(seed)` seen from the camera with σ = 1 mm, and
/// returns the number within 2° / 5 mm.
fn success_count(
    model_cloud: &PointCloud,
    surface: impl Fn(u64) -> PointCloud,
    error: impl Fn(&Pose, &Pose) -> (Real, Real),
    trials: u64,
    seed: u64,
) -> usize {
    let model = PpfModel::build(model_cloud, &PpfConfig::default()).unwrap();
    let mut successes = 0;
    for trial in 0..trials {
        let mut rng = SplitMix64::new(seed + trial);
        let truth = testing::random_pose(&mut rng);
        let scene = testing::view(&surface(1000 + trial), &truth, 0.001, &mut rng);
        let r = register(
            &model,
            model_cloud,
            &scene,
            &RegistrationConfig::default(),
            &mut rng,
        )
        .unwrap();
        let (rot, trans) = error(&r.pose, &truth);
        let ok = rot.to_degrees() < MAX_ROTATION_DEG && trans < MAX_TRANSLATION;
        if ok {
            successes += 1;
        } else {
            eprintln!(
                "trial {trial}: {:.2}° {:.1} mm, fitness {:.3}, {} scene points",
                rot.to_degrees(),
                trans * 1e3,
                r.fitness,
                scene.len()
            );
        }
    }
    successes
}

#[test]
fn lever_is_found_in_at_least_95_percent_of_random_partial_views() {
    let model_cloud = testing::lever_cloud(2000, 1);
    let trials = 40;
    let ok = success_count(
        &model_cloud,
        |s| testing::lever_cloud(3000, s),
        pose_error,
        trials,
        7000,
    );
    eprintln!("lever: {ok}/{trials} within 2° / 5 mm");
    assert!(ok * 100 >= 95 * trials as usize, "lever: {ok}/{trials}");
}

#[test]
fn box_is_found_in_at_least_95_percent_of_random_partial_views() {
    let dims = [0.1, 0.07, 0.05];
    let model_cloud = testing::box_cloud(dims, 2000, 2);
    let trials = 40;
    let ok = success_count(
        &model_cloud,
        |s| testing::box_cloud(dims, 3000, s),
        box_pose_error,
        trials,
        8000,
    );
    eprintln!("box: {ok}/{trials} within 2° / 5 mm (modulo the box's symmetries)");
    assert!(ok * 100 >= 95 * trials as usize, "box: {ok}/{trials}");
}

fn with_wall(object: &PointCloud, rng: &mut SplitMix64) -> PointCloud {
    let (mut points, mut normals) = object.clone().into_parts();
    let mut normals = normals.take().unwrap();
    let (wp, wn) = testing::wall(0.7, 0.3, 3000, rng);
    points.extend(wp);
    normals.extend(wn);
    PointCloud::new(points)
        .unwrap()
        .with_normals(normals)
        .unwrap()
}

#[test]
fn lever_in_front_of_a_wall_and_a_scene_without_it() {
    let model_cloud = testing::lever_cloud(2000, 1);
    let model = PpfModel::build(&model_cloud, &PpfConfig::default()).unwrap();
    let config = RegistrationConfig::default();
    let mut rng = SplitMix64::new(31);
    let truth = testing::random_pose(&mut rng);
    let object = testing::view(&testing::lever_cloud(3000, 77), &truth, 0.001, &mut rng);
    let scene = with_wall(&object, &mut rng);
    let found = register(&model, &model_cloud, &scene, &config, &mut rng).unwrap();
    let (rot, trans) = pose_error(&found.pose, &truth);
    assert!(
        rot.to_degrees() < MAX_ROTATION_DEG && trans < MAX_TRANSLATION,
        "{rot} {trans}"
    );
    assert!(!found.hypotheses.is_empty());
    assert!(
        found
            .timings
            .iter()
            .any(|(stage, _)| stage == "registration_ppf")
    );

    // No lever: the same wall and a ball of about the lever's size.
    let mut ball_rng = SplitMix64::new(32);
    let (ball, ball_normals): (Vec<Point>, Vec<Vector>) = (0..1500)
        .map(|_| {
            let n = ball_rng.unit_vector();
            (Point::new(0.0, 0.0, 0.5) + n * 0.04, n)
        })
        .filter(|(p, n)| n.dot(&p.coords) < 0.0)
        .unzip();
    let ball = PointCloud::new(ball)
        .unwrap()
        .with_normals(ball_normals)
        .unwrap();
    let absent = register(
        &model,
        &model_cloud,
        &with_wall(&ball, &mut rng),
        &config,
        &mut rng,
    )
    .unwrap();
    eprintln!(
        "fitness with the lever {:.3}, without {:.3}",
        found.fitness, absent.fitness
    );
    assert!(
        absent.fitness < 0.5 * found.fitness,
        "{} vs {}",
        absent.fitness,
        found.fitness
    );
}

// Line 14: hypotheses estimated in T_init's frame and composed with it land in the scene frame.
#[test]
fn an_initial_pose_is_composed_into_the_scene_frame() {
    let model_cloud = testing::lever_cloud(2000, 1);
    let model = PpfModel::build(&model_cloud, &PpfConfig::default()).unwrap();
    let mut rng = SplitMix64::new(41);
    let truth = testing::random_pose(&mut rng);
    let scene = testing::view(&testing::lever_cloud(3000, 78), &truth, 0.001, &mut rng);
    let config = RegistrationConfig {
        init_pose: Some(testing::random_pose(&mut rng)),
        ..RegistrationConfig::default()
    };
    let r = register(&model, &model_cloud, &scene, &config, &mut rng).unwrap();
    let (rot, trans) = pose_error(&r.pose, &truth);
    assert!(
        rot.to_degrees() < MAX_ROTATION_DEG && trans < MAX_TRANSLATION,
        "{rot} {trans}"
    );
    let (rot, trans) = pose_error(&r.hypotheses[0].pose, &truth);
    assert!(rot.to_degrees() < 15.0 && trans < 0.02, "{rot} {trans}");
}

#[test]
fn refused_inputs_say_why() {
    let model_cloud = testing::lever_cloud(500, 1);
    let model = PpfModel::build(&model_cloud, &PpfConfig::default()).unwrap();
    let config = RegistrationConfig::default();
    let mut rng = SplitMix64::new(1);
    let bare = PointCloud::new(model_cloud.points().to_vec()).unwrap();
    let err = register(&model, &model_cloud, &bare, &config, &mut rng).unwrap_err();
    assert!(matches!(err, Error::InvalidArgument { .. }) && err.to_string().contains("normals"));
    let two = PointCloud::new(vec![Point::origin(), Point::new(0.0, 0.0, 1.0)])
        .unwrap()
        .with_normals(vec![Vector::z(); 2])
        .unwrap();
    let err = register(&model, &model_cloud, &two, &config, &mut rng).unwrap_err();
    assert!(err.to_string().contains("2 points, fewer than 3"), "{err}");
    let err = register(&model, &two, &model_cloud, &config, &mut rng).unwrap_err();
    assert!(err.to_string().contains("fewer than 3"), "{err}");
    let bad = RegistrationConfig {
        ppf: PpfMatchConfig {
            epsilon: 0.0,
            ..PpfMatchConfig::default()
        },
        ..config
    };
    assert!(register(&model, &model_cloud, &model_cloud, &bad, &mut rng).is_err());
}
