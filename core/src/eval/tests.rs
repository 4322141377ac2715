//! The evaluator and the ground-truth sampler on triangle meshes: a box mesh must get the box
//! primitive's answers, and a non-convex mesh must be treated as the solid it is (a gripper can
//! close on one wall of a channel, which a convex-hull model would call a collision).

use crate::eval::closing::Evaluator;
use crate::eval::ground_truth::{self, GroundTruthConfig};
use crate::eval::verdict::{EvalConfig, Verdict, VerdictReason};
use crate::grasp::Grasp;
use crate::gripper::GripperGeometry;
use crate::math::{Pose, Real, Rotation, Vector};
use crate::rng::SplitMix64;
use crate::scene::shape::box_mesh;
use crate::scene::{ObjectShape, Obstacle, Scene};
use crate::testing::u_channel;
use crate::testing::{object, scene, top_down};

const H: [Real; 3] = [0.02, 0.03, 0.04];

/// A tilted box on the table as the primitive and as its 12-triangle mesh, plus a sphere beside
/// it (so that two-object outcomes occur too).
fn box_scenes() -> [Scene; 2] {
    let h = Vector::from(H);
    let pose = Pose::from_parts(
        Vector::new(0.0, 0.0, h.z).into(),
        Rotation::from_axis_angle(&Vector::z_axis(), 0.6),
    );
    [ObjectShape::cuboid(h).unwrap(), box_mesh(h)].map(|shape| {
        scene(vec![
            object(1, shape, pose),
            object(
                2,
                ObjectShape::sphere(0.02).unwrap(),
                Pose::translation(0.07, 0.0, 0.02),
            ),
        ])
    })
}

fn evaluator(scene: &Scene) -> Evaluator<'_> {
    Evaluator::new(scene, GripperGeometry::default(), EvalConfig::default()).unwrap()
}

fn same_verdict(a: &Verdict, b: &Verdict) -> bool {
    let close = |x: Option<Real>, y: Option<Real>| match (x, y) {
        (Some(x), Some(y)) => (x - y).abs() < 1e-6,
        (None, None) => true,
        _ => false,
    };
    let contacts = match (a.contacts, b.contacts) {
        (Some(ca), Some(cb)) => ca.iter().zip(&cb).all(|(p, q)| {
            (p.point - q.point).norm() < 1e-6
                && (p.normal.into_inner() - q.normal.into_inner()).norm() < 1e-6
        }),
        (None, None) => true,
        _ => false,
    };
    a.reason == b.reason
        && a.quality_mu == b.quality_mu
        && a.object == b.object
        && a.collided_with == b.collided_with
        && close(a.closed_width, b.closed_width)
        && contacts
}

#[test]
fn box_mesh_verdicts_equal_the_box_primitive() {
    let scenes = box_scenes();
    let [prim, mesh] = [&scenes[0], &scenes[1]].map(evaluator);
    let mut rng = SplitMix64::new(17);
    let mut counts = std::collections::HashMap::new();
    for _ in 0..400 {
        let grasp = Grasp {
            pose: Pose::from_parts(
                Vector::new(
                    rng.range(-0.04, 0.09),
                    rng.range(-0.04, 0.04),
                    rng.range(0.0, 0.12),
                )
                .into(),
                Rotation::from_scaled_axis(rng.unit_vector() * rng.range(0.0, 3.1)),
            ),
            width: 0.05,
            score: 1.0,
        };
        let (a, b) = (
            prim.evaluate(&grasp).unwrap(),
            mesh.evaluate(&grasp).unwrap(),
        );
        assert!(
            same_verdict(&a, &b),
            "{grasp:?}\nprimitive {a:?}\nmesh {b:?}"
        );
        *counts.entry(a.reason).or_insert(0) += 1;
    }
    // Top-down grasps across the box (random yaw): many close.
    for _ in 0..100 {
        let grasp = top_down(
            rng.range(-0.01, 0.01),
            rng.range(-0.01, 0.01),
            rng.range(0.04, 0.09),
            rng.range(0.0, 3.2),
        );
        let (a, b) = (
            prim.evaluate(&grasp).unwrap(),
            mesh.evaluate(&grasp).unwrap(),
        );
        assert!(
            same_verdict(&a, &b),
            "{grasp:?}\nprimitive {a:?}\nmesh {b:?}"
        );
        *counts.entry(a.reason).or_insert(0) += 1;
    }
    for reason in [
        VerdictReason::Ok,
        VerdictReason::Collision,
        VerdictReason::NoContact,
    ] {
        assert!(counts.get(&reason).copied().unwrap_or(0) >= 5, "{counts:?}");
    }
}

/// The gripper closes on the right wall of a U channel: one finger in the slot, one outside.
/// The contacts are the wall's two faces with their outward normals.
#[test]
fn the_gripper_closes_on_one_wall_of_a_channel() {
    let (a, t) = (0.05, 0.006);
    let s = scene(vec![object(
        1,
        u_channel(a, t, 0.05, 0.03),
        Pose::identity(),
    )]);
    let e = evaluator(&s);
    let v = e.evaluate(&top_down(a - 0.5 * t, 0.0, 0.03, 0.0)).unwrap();
    assert_eq!(v.reason, VerdictReason::Ok, "{v:?}");
    assert_eq!(v.quality_mu, Some(0.2));
    let [left, right] = v.contacts.unwrap();
    assert!((left.point.x - (a - t)).abs() < 1e-9, "{left:?}");
    assert!((right.point.x - a).abs() < 1e-9, "{right:?}");
    assert!(left.normal.x < -0.999 && right.normal.x > 0.999);
    // The whole wall face is touched at once: the contact is on the line of action (z = 0.03).
    assert!((left.point.z - 0.03).abs() < 1e-9, "{left:?}");
    let w = v.closed_width.unwrap();
    assert!((t..=t + 0.002).contains(&w), "width {w}");
    // Straddling the whole channel fully opened puts the fingers into both walls.
    let straddle = Grasp {
        width: 0.075,
        ..top_down(0.0, 0.0, 0.03, 0.0)
    };
    let v = e.evaluate(&straddle).unwrap();
    assert_eq!(v.reason, VerdictReason::Collision);
    assert_eq!(v.collided_with, Some(Obstacle::Object(1)));
    // Lower, the finger tips would reach into the floor.
    let v = e.evaluate(&top_down(a - 0.5 * t, 0.0, 0.012, 0.0)).unwrap();
    assert_eq!(v.reason, VerdictReason::Collision);
}

/// Ground truth on the box mesh: about as many grasps as on the primitive (the samples are the
/// same rays, so only ties at edges can differ), and every one valid on both.
#[test]
fn box_mesh_ground_truth_matches_the_primitive() {
    let scenes = box_scenes();
    let [prim, mesh] = [&scenes[0], &scenes[1]].map(evaluator);
    let config = GroundTruthConfig {
        samples_per_object: 64,
        ..GroundTruthConfig::default()
    };
    let gp = ground_truth::sample(&prim, &config, 5).unwrap();
    let gm = ground_truth::sample(&mesh, &config, 5).unwrap();
    let on_box =
        |g: &[ground_truth::GroundTruthGrasp]| g.iter().filter(|g| g.object_label == 1).count();
    let (np, nm) = (on_box(&gp), on_box(&gm));
    assert!(np >= 50, "only {np} ground-truth grasps on the box");
    eprintln!("ground truth on the box: primitive {np}, mesh {nm}");
    assert!(np.abs_diff(nm) * 20 <= np, "primitive {np} vs mesh {nm}");
    for g in gm.iter().filter(|g| g.object_label == 1) {
        assert!(prim.evaluate(&g.grasp).unwrap().success, "{g:?}");
    }
}

/// Ground truth on the channel includes grasps across a single wall (width ≈ the wall), which
/// the exit ray finds and the evaluator accepts.
#[test]
fn channel_ground_truth_holds_single_walls() {
    let (a, t) = (0.05, 0.006);
    let s = scene(vec![object(
        1,
        u_channel(a, t, 0.05, 0.03),
        Pose::identity(),
    )]);
    let e = evaluator(&s);
    let config = GroundTruthConfig {
        samples_per_object: 200,
        ..GroundTruthConfig::default()
    };
    let gt = ground_truth::sample(&e, &config, 2).unwrap();
    let walls = gt.iter().filter(|g| g.grasp.width < t + 1e-6).count();
    assert!(walls >= 10, "{walls} single-wall grasps of {}", gt.len());
    for g in &gt {
        let v = e.evaluate(&g.grasp).unwrap();
        assert!(v.success);
        let [l, r] = v.contacts.unwrap();
        // Every contact is on the channel's surface.
        for p in [l.point, r.point] {
            let d = s.objects[0]
                .shape
                .as_shape()
                .distance_to_point(&Pose::identity(), &p, false);
            // 0.1 mm: a tenth of the closing step. Contacts found at an edge of the channel
            // (pairs across the whole object, sampled since the far-side chord was added) sit
            // ~1e-5 m off the surface; face contacts are exact.
            assert!(d < 1e-4, "{p:?} is {d} off the surface");
        }
    }
}

/// A channel narrower than the opening is also held across both walls (a cup across its
/// diameter): the sampler pairs an outer-wall point with the far side of the whole object, not
/// only with the other side of its own wall.
#[test]
fn channel_ground_truth_holds_the_whole_channel_when_it_fits() {
    let (a, t) = (0.03, 0.006);
    let s = scene(vec![object(
        1,
        u_channel(a, t, 0.05, 0.03),
        Pose::identity(),
    )]);
    let e = evaluator(&s);
    let config = GroundTruthConfig {
        samples_per_object: 200,
        ..GroundTruthConfig::default()
    };
    let gt = ground_truth::sample(&e, &config, 2).unwrap();
    let across = gt
        .iter()
        .filter(|g| (g.grasp.width - 2.0 * a).abs() < 1e-3)
        .count();
    assert!(
        across >= 10,
        "{across} grasps across the channel of {}",
        gt.len()
    );
    // Across one wall, the inner finger opens only 1 cm past it (the grasp's width plus the
    // opening margin) and fits in the 4.8 cm slot: single walls are held too.
    assert!(gt.iter().any(|g| g.grasp.width < t + 1e-6));
}
