//! Placing a functional task in the scene (DESIGN.md §4 stage 8): the request's explicit frame, or
//! the registration (PPF + ICP, eqs. 2.8–2.11) of the task's object model in the pipeline's already
//! prepared object cloud, followed by a refinement of the functional part alone.
//!
//! Why the second step: the model library holds one nominal object per task, while real doors,
//! drawers and kettles vary (`task::functional` draws lever lengths of 10–14 cm, spindles 5–7 cm
//! from the edge of 30–45 cm leaves, kettle radii of 7–9 cm). The whole-object fit is dominated by
//! the large mount (the leaf, the cabinet, the body) and leaves the handle centimeters off,
//! which is more than the task filter's part tolerance; and a box-like mount seen from one side
//! fits just as well turned by π about the vertical (front for back), which puts the modelled
//! handle behind it. The functional group (the functional part and the non-mount parts joined to
//! it: lever + neck + rose, bar + posts, grip + links) is a small rigid model whose own
//! dimensions vary little, so it is ICP-refined from the whole-object pose and from that pose
//! turned by π about the model's up axis, and the better refinement places the task frame and
//! the part labels.

use crate::cloud::PointCloud;
use crate::constraints::known::KnownObject;
use crate::error::Result;
use crate::geometry::Plane;
use crate::math::parry::query;
use crate::math::{Point, Pose, Real, Rotation, UnitVector, Vector};
use crate::registration::request::UPRIGHT_TILT;
use crate::registration::{
    IcpConfig, IcpTarget, ModelLibrary, Registration, RegistrationConfig, RegistrationModel,
    ScenePrepConfig, TableSource, Upright, icp, prepare_scene, register,
};
use crate::report::Timings;
use crate::rng::SplitMix64;
use crate::task::FunctionalObject;
use crate::task::PartGeometry;
use crate::task::PlanTask;
use crate::task::{FrameSource, ObjectRegistration, TaskGeometry, TaskReport};

/// Registrations below this fitness (the fraction of camera-facing model points within the
/// final 8 mm ICP gate of the scene) are not trusted to place a task frame: the plan then
/// returns no grasp and says why. A pose that explains under a third of what the camera should
/// see of the object is a guess (the door lever model in the pick example's primitives reaches
/// 0.1–0.3, `task_tests`).
pub const MIN_REGISTRATION_FITNESS: Real = 1.0 / 3.0;

/// The functional group's refinement must explain at least this fraction of its camera-facing
/// model points within [`PART_FINE_GATE`]: half of a handle found is a handle located.
pub const MIN_PART_FITNESS: Real = 0.5;

/// First gate of the group's ICP (m): wide enough to pull in a handle 2 cm off (the spread of
/// the handle's position on its mount across the drawn dimensions), narrower than the 25 mm a
/// drawer bar stands off its cabinet, the smallest gap from a functional part to its mount.
const PART_COARSE_GATE: Real = 0.02;
/// Second gate (m): 4σ of the normal-light depth noise (1.5 mm).
const PART_FINE_GATE: Real = 0.006;

/// Parts closer than this (m) are joined (the generator's parts touch to within 0.5 mm).
const JOINED: Real = 1e-3;

/// Places `task`: the request's frame as given, or the registration of its model in `scene`
/// (the pipeline's object cloud above `table`, camera frame).
pub fn locate_task(
    task: &PlanTask,
    models: &ModelLibrary,
    scene: &PointCloud,
    table: Option<Plane>,
    viewpoint: Point,
    rng: &mut SplitMix64,
    timings: &mut Timings,
) -> Result<(TaskReport, Option<TaskGeometry>)> {
    let mut report = TaskReport {
        kind: task.kind,
        frame: task.frame,
        source: task.frame.map(|_| FrameSource::Request),
        registration: None,
        unresolved: None,
    };
    if let Some(frame) = task.frame {
        let geometry = TaskGeometry {
            descriptor: task.descriptor.clone(),
            frame,
            parts: None,
            known: None,
            mount_direction: None,
        };
        return Ok((report, Some(geometry)));
    }
    let Some(model_id) = task.descriptor.model_id.as_deref() else {
        // `resolve_task` refuses a custom task with neither; kept as a plain answer.
        report.unresolved = Some("the task has neither a frame nor a model to register".into());
        return Ok((report, None));
    };
    let model = models.get(model_id)?;
    let (Some(model_frame), Some(object)) = (model.task, model.object.as_ref()) else {
        report.unresolved = Some(format!(
            "model `{model_id}` has no task frame or part labels"
        ));
        return Ok((report, None));
    };
    let Some((cloud, registration)) =
        register_model(&model, scene, table, viewpoint, rng, timings)?
    else {
        report.unresolved = Some("no scene points are left to register the model in".into());
        return Ok((report, None));
    };
    let fitness = registration.fitness;
    let pose = registration.pose;
    if fitness < MIN_REGISTRATION_FITNESS {
        report.unresolved = Some(format!(
            "registration of `{model_id}` reached fitness {fitness:.3}, below the \
             {MIN_REGISTRATION_FITNESS:.3} needed to trust its task frame; no grasp is returned \
             for the task"
        ));
        report.registration = Some(registration);
        return Ok((report, None));
    }
    let refined = timings.measure("registration_part", || {
        refine_functional_group(&model, object, &cloud, &pose, viewpoint)
    })?;
    report.registration = Some(ObjectRegistration {
        part_pose: refined.map(|(p, _)| p),
        part_fitness: refined.map(|(_, f)| f),
        ..registration
    });
    let Some((part_pose, _)) = refined.filter(|(_, f)| *f >= MIN_PART_FITNESS) else {
        report.unresolved = Some(format!(
            "the functional part of `{model_id}` was not found near the registered object \
             (refined fitness {:.3}, {MIN_PART_FITNESS:.3} needed); no grasp is returned for \
             the task",
            refined.map_or(0.0, |(_, f)| f)
        ));
        return Ok((report, None));
    };
    let frame = model_frame.transformed(&part_pose);
    report.frame = Some(frame);
    report.source = Some(FrameSource::Registration);
    let geometry = TaskGeometry {
        descriptor: task.descriptor.clone(),
        frame,
        parts: Some(PartGeometry::new(object, &part_pose)),
        known: Some(known_object(object, &pose, &part_pose)),
        mount_direction: mount_direction(object).map(|d| part_pose.rotation * d),
    };
    Ok((report, Some(geometry)))
}

/// The registered object in the cloud frame: the functional group where its own refinement put
/// it, the other parts (the mount above all) where the whole-object registration did, turned by
/// π about the up axis when the group's refinement chose that turn.
fn known_object(object: &FunctionalObject, pose: &Pose, part_pose: &Pose) -> KnownObject {
    let turned = pose * half_turn();
    let mount_pose = if turned.rotation.angle_to(&part_pose.rotation)
        < pose.rotation.angle_to(&part_pose.rotation)
    {
        turned
    } else {
        *pose
    };
    let group = functional_group(object);
    KnownObject::new(
        object
            .parts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let placed = if group.contains(&i) {
                    part_pose
                } else {
                    &mount_pose
                };
                (p.shape.clone(), placed * p.pose)
            })
            .collect(),
    )
}

/// π about the model's up axis (z): a box-like mount fits as well front for back.
fn half_turn() -> Pose {
    Pose::from_parts(
        Vector::zeros().into(),
        Rotation::from_axis_angle(&Vector::z_axis(), std::f64::consts::PI),
    )
}

/// The mount of `object`: its largest part by bounding volume (the leaf, the cabinet, the body).
fn mount(object: &FunctionalObject) -> Option<usize> {
    let volume = |i: usize| {
        let p = &object.parts[i];
        let b = p.shape.aabb(&p.pose);
        (b.maxs - b.mins).product()
    };
    (0..object.parts.len()).max_by(|&a, &b| volume(a).total_cmp(&volume(b)))
}

/// The direction (object frame) from the functional parts' centre to the nearest point of the
/// mount; `None` without a functional part or a mount apart from it.
pub fn mount_direction(object: &FunctionalObject) -> Option<UnitVector> {
    let mount = mount(object)?;
    let functional: Vec<usize> = object.functional_parts().collect();
    if functional.is_empty() || functional.contains(&mount) {
        return None;
    }
    let center = functional
        .iter()
        .map(|&i| object.parts[i].pose.translation.vector)
        .sum::<Vector>()
        / functional.len() as Real;
    let m = &object.parts[mount];
    let nearest = m
        .shape
        .as_shape()
        .project_point(&m.pose, &center.into(), true)
        .point;
    UnitVector::try_new(nearest.coords - center, 1e-6)
}

/// Registers `model` in the scene: the registration's scene preparation on the plan's object
/// cloud, then PPF + ICP. `None` when no scene point is left to register in.
fn register_model(
    model: &RegistrationModel,
    scene: &PointCloud,
    table: Option<Plane>,
    viewpoint: Point,
    rng: &mut SplitMix64,
    timings: &mut Timings,
) -> Result<Option<(PointCloud, ObjectRegistration)>> {
    // `scene` is the plan's prepared cloud (voxelized, above the table, with normals). It runs
    // through the chain again with registration's options, which are not the plan's: the
    // depth-scaled table margin and the speckle filter drop points the plan keeps, and the
    // normals are then re-estimated over the neighborhoods that remain. Re-voxelizing on the
    // same 3 mm grid keeps each centroid in its own cell.
    let prep = ScenePrepConfig {
        table: table.map_or(TableSource::None, TableSource::Given),
        viewpoint,
        ..ScenePrepConfig::default()
    };
    let prepared = timings.measure("registration_scene", || {
        prepare_scene(scene, &prep, &mut rng.fork())
    })?;
    let Some(cloud) = prepared.cloud else {
        return Ok(None);
    };
    let mut config = RegistrationConfig {
        viewpoint: Some(viewpoint),
        ..RegistrationConfig::default()
    };
    if let (Some(up), Some(table)) = (model.up, prepared.table) {
        config.ppf.upright = Some(Upright {
            model_up: up,
            scene_up: table.normal,
            max_tilt: UPRIGHT_TILT,
        });
    }
    let Registration {
        pose,
        fitness,
        rmse,
        iterations,
        converged,
        hypotheses: _,
        timings: stages,
    } = register(&model.ppf, &model.cloud, &cloud, &config, &mut rng.fork())?;
    for (stage, ms) in stages.iter() {
        timings.record(stage, ms);
    }
    let registration = ObjectRegistration {
        model_id: model.id.clone(),
        pose,
        fitness,
        rmse,
        iterations,
        converged,
        part_pose: None,
        part_fitness: None,
    };
    Ok(Some((cloud, registration)))
}

/// Indices of the functional group of `object`: its functional parts and the parts joined to
/// them through parts other than the mount (the largest part by bounding volume).
pub fn functional_group(object: &FunctionalObject) -> Vec<usize> {
    let mount = mount(object);
    let mut group: Vec<usize> = object.functional_parts().collect();
    let mut frontier = group.clone();
    while let Some(i) = frontier.pop() {
        for j in 0..object.parts.len() {
            if group.contains(&j) || Some(j) == mount {
                continue;
            }
            let (a, b) = (&object.parts[i], &object.parts[j]);
            let joined = query::distance(&a.pose, a.shape.as_shape(), &b.pose, b.shape.as_shape())
                .is_ok_and(|d| d < JOINED);
            if joined {
                group.push(j);
                frontier.push(j);
            }
        }
    }
    group.sort_unstable();
    group
}

/// ICP of the functional group's model points from `pose` and from `pose` turned by π about
/// the model's up axis (z); the better result (pose, fitness), `None` without group points.
fn refine_functional_group(
    model: &RegistrationModel,
    object: &FunctionalObject,
    scene: &PointCloud,
    pose: &Pose,
    viewpoint: Point,
) -> Result<Option<(Pose, Real)>> {
    let group = functional_group(object);
    let normals = model.cloud.normals();
    let mut points = Vec::new();
    let mut point_normals = Vec::new();
    for (i, p) in model.cloud.points().iter().enumerate() {
        if model
            .part_of
            .get(i)
            .is_some_and(|part| group.contains(part))
        {
            points.push(*p);
            if let Some(n) = normals {
                point_normals.push(n[i]);
            }
        }
    }
    if points.len() < 3 {
        return Ok(None);
    }
    let source_normals = (point_normals.len() == points.len()).then_some(&point_normals[..]);
    let target = IcpTarget::new(scene);
    let pass = |gate: Real| IcpConfig {
        max_correspondence_distance: gate,
        viewpoint: Some(viewpoint),
        ..IcpConfig::default()
    };
    let turn = half_turn();
    let mut best: Option<(Pose, Real, Real)> = None;
    for start in [*pose, pose * turn] {
        let coarse = icp(
            &points,
            source_normals,
            &target,
            &start,
            &pass(PART_COARSE_GATE),
        )?;
        let fine = icp(
            &points,
            source_normals,
            &target,
            &coarse.pose,
            &pass(PART_FINE_GATE),
        )?;
        let better = best.is_none_or(|(_, f, rmse)| {
            if (fine.fitness - f).abs() > 0.01 {
                fine.fitness > f
            } else {
                fine.rmse < rmse
            }
        });
        if better {
            best = Some((fine.pose, fine.fitness, fine.rmse));
        }
    }
    Ok(best.map(|(p, f, _)| (p, f)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::FunctionalKind;

    #[test]
    fn hands_reach_each_part_from_its_free_side() {
        let direction = |kind| mount_direction(&FunctionalObject::nominal(kind).unwrap()).unwrap();
        // The lever and the bar stand off the −y face of their leaf and cabinet; the kettle's
        // grip stands out on +x of its body.
        let cases = [
            (FunctionalKind::DoorHandle, Vector::y()),
            (FunctionalKind::DrawerPull, Vector::y()),
            (FunctionalKind::KettleHandle, -Vector::x()),
        ];
        for (kind, expected) in cases {
            let d = direction(kind);
            assert!(d.dot(&expected) > 0.999, "{kind:?}: {d:?}");
        }
    }

    #[test]
    fn functional_groups_are_the_handle_and_what_holds_it_but_not_the_mount() {
        let names = |kind| {
            let o = FunctionalObject::nominal(kind).unwrap();
            functional_group(&o)
                .into_iter()
                .map(|i| o.parts[i].name)
                .collect::<Vec<_>>()
        };
        assert_eq!(names(FunctionalKind::DoorHandle), ["rose", "neck", "lever"]);
        assert_eq!(names(FunctionalKind::DrawerPull), ["post", "post", "bar"]);
        assert_eq!(
            names(FunctionalKind::KettleHandle),
            ["handle_link", "handle", "handle_link"]
        );
    }
}
