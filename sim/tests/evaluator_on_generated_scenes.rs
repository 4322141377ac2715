//! The evaluator and its ground-truth sampler (`grasp_core::eval`) on generated clutter: the
//! properties that hold on any scene, checked on scenes of the generator.

use grasp_core::eval::ground_truth::sample;
use grasp_core::eval::metrics::{self, MetricsConfig};
use grasp_core::eval::{EvalConfig, Evaluator, GroundTruthConfig, GroundTruthGrasp};
use grasp_core::grasp::Grasp;
use grasp_core::gripper::GripperGeometry;
use grasp_core::math::{Pose, Rotation, Vector};
use grasp_core::rng::SplitMix64;
use grasp_core::scene::{Label, Scene};
use grasp_core::testing::top_down;
use grasp_sim::scene::{GeneratorConfig, generate};

#[test]
fn a_grasp_and_its_half_turn_get_the_same_verdict() {
    let s = generate(11, &GeneratorConfig::default()).unwrap();
    let e = Evaluator::new(&s, GripperGeometry::default(), EvalConfig::default()).unwrap();
    let mut rng = SplitMix64::new(5);
    let mut closed = 0;
    for o in &s.objects {
        for _ in 0..20 {
            let c = o.pose.translation.vector;
            let grasp = top_down(
                c.x + rng.range(-0.01, 0.01),
                c.y + rng.range(-0.01, 0.01),
                c.z + rng.range(0.0, 0.04),
                rng.range(0.0, 3.2),
            );
            let (a, b) = (
                e.evaluate(&grasp).unwrap(),
                e.evaluate(&grasp.flipped()).unwrap(),
            );
            assert_eq!((a.reason, a.quality_mu), (b.reason, b.quality_mu));
            if let (Some([a0, a1]), Some([b0, b1])) = (a.contacts, b.contacts) {
                closed += 1;
                assert!((a0.point - b1.point).norm() < 1e-6 && (a1.point - b0.point).norm() < 1e-6);
            }
        }
    }
    assert!(closed > 0, "no grasp closed on anything");
}

#[test]
fn open_collisions_agree_with_the_scene_query() {
    // Oracle: the prefiltered test equals the scene module's brute-force box collisions.
    let s = generate(3, &GeneratorConfig::default()).unwrap();
    let g = GripperGeometry::default();
    let e = Evaluator::new(&s, g, EvalConfig::default()).unwrap();
    let mut rng = SplitMix64::new(9);
    for _ in 0..300 {
        let pose = Pose::from_parts(
            Vector::new(
                rng.range(-0.2, 0.2),
                rng.range(-0.15, 0.15),
                rng.range(0.0, 0.15),
            )
            .into(),
            Rotation::from_scaled_axis(rng.unit_vector() * rng.range(0.0, 3.1)),
        );
        let brute = s.collides(&g.parts_at(&pose, g.max_width)).unwrap();
        let open_collision = e.open_collision(&pose).unwrap().is_some();
        assert_eq!(open_collision, brute, "{pose:?}");
    }
}

fn five_objects() -> Scene {
    let config = GeneratorConfig {
        objects: (5, 5),
        wide_fraction: 0.0,
        ..GeneratorConfig::default()
    };
    generate(21, &config).unwrap()
}

fn config() -> GroundTruthConfig {
    GroundTruthConfig {
        samples_per_object: 24,
        ..GroundTruthConfig::default()
    }
}

/// Up to `n` ground-truth grasps taken round-robin over the objects.
fn spread(gt: &[GroundTruthGrasp], n: usize) -> Vec<Grasp> {
    let mut labels: Vec<Label> = gt.iter().map(|g| g.object_label).collect();
    labels.dedup();
    let per: Vec<Vec<Grasp>> = labels
        .iter()
        .map(|&l| {
            gt.iter()
                .filter(|g| g.object_label == l)
                .map(|g| g.grasp)
                .collect()
        })
        .collect();
    let mut out = Vec::new();
    for i in 0.. {
        if out.len() == n || per.iter().all(|p| p.len() <= i) {
            break;
        }
        out.extend(per.iter().filter_map(|p| p.get(i)).take(n - out.len()));
    }
    out
}

#[test]
fn ground_truth_is_deterministic_and_valid() {
    let s = five_objects();
    let e = Evaluator::new(&s, GripperGeometry::default(), EvalConfig::default()).unwrap();
    let a = sample(&e, &config(), 7).unwrap();
    let b = sample(&e, &config(), 7).unwrap();
    assert_eq!(a, b);
    assert!(a.len() >= 50, "only {} ground-truth grasps", a.len());
    assert_ne!(a, sample(&e, &config(), 8).unwrap());
    for g in &a {
        assert!(g.quality_mu <= 0.8);
        let v = e.evaluate(&g.grasp).unwrap();
        assert!(v.success && v.object == Some(g.object_label));
    }
}

#[test]
fn ground_truth_fed_back_is_perfect_and_perturbed_is_worse() {
    let s = five_objects();
    let e = Evaluator::new(&s, GripperGeometry::default(), EvalConfig::default()).unwrap();
    let gt = sample(&e, &config(), 3).unwrap();
    let mc = MetricsConfig::default();
    let fed = spread(&gt, 50);
    assert_eq!(fed.len(), 50);
    let m = metrics::compute(&fed, &e.evaluate_all(&fed).unwrap(), &gt, &mc).unwrap();
    for (k, p) in &m.precision_at {
        assert_eq!(*p, 1.0, "precision@{k}");
    }
    assert_eq!(m.recall, Some(1.0));
    assert_eq!(m.f1, Some(1.0));
    assert!(m.angle_error.unwrap().median < 1e-9);
    let all = gt.iter().map(|g| g.grasp).collect::<Vec<_>>();
    let full = metrics::compute(&all, &e.evaluate_all(&all).unwrap(), &gt, &mc).unwrap();
    assert_eq!(full.coverage, Some(1.0));

    // 2–4 cm and 20–40° away from each fed grasp.
    let mut rng = SplitMix64::new(1);
    let perturbed: Vec<Grasp> = fed
        .iter()
        .map(|g| {
            let shift = rng.unit_vector() * rng.range(0.02, 0.04);
            let turn =
                Rotation::from_scaled_axis(rng.unit_vector() * rng.range(20.0, 40.0).to_radians());
            Grasp {
                pose: Pose::from_parts(
                    (g.pose.translation.vector + shift).into(),
                    turn * g.pose.rotation,
                ),
                ..*g
            }
        })
        .collect();
    let p = metrics::compute(&perturbed, &e.evaluate_all(&perturbed).unwrap(), &gt, &mc).unwrap();
    let p50 = |m: &metrics::Metrics| m.precision_at.iter().find(|x| x.0 == 50).unwrap().1;
    assert!(p50(&p) < 0.8, "perturbed precision@50 {}", p50(&p));
    assert!(p.ap < m.ap, "perturbed AP {} vs {}", p.ap, m.ap);
    assert!(p.coverage.unwrap() < m.coverage.unwrap());

    // T and T·Rz(π) are the same grasps: identical metrics.
    let flipped: Vec<Grasp> = fed.iter().map(Grasp::flipped).collect();
    let f = metrics::compute(&flipped, &e.evaluate_all(&flipped).unwrap(), &gt, &mc).unwrap();
    assert_eq!(f.precision_at, m.precision_at);
    assert_eq!((f.ap, f.recall, f.coverage), (m.ap, m.recall, m.coverage));
    assert_eq!(f.effective_grasps, m.effective_grasps);
    assert!(f.angle_error.unwrap().mean < 1e-6);
}
