//! The closing simulation against known shapes (DESIGN.md §7, the paper's §3.1).
//!
//! The gripper of [`GripperGeometry`] is placed at the grasp opened to its width plus
//! [`EvalConfig::opening_margin`] (GraspNet-1Billion's placement; at most `max_width`). If the
//! opened fingers or the palm intersect the table or an object, the grasp is a collision. Then both
//! fingers advance towards each other in `step` increments; a finger stops at the last free
//! position before it would intersect an object, and the other keeps closing until it touches
//! too or meets the stopped pad. That is the quasi-static model of a self-centring parallel
//! gripper: the first pad pushes the object along the closing axis without turning it, which
//! leaves the touched points (the object's extreme points inside the pad's footprint) where they
//! are, so the contacts are measured on the object in place: each pad's first contact and the
//! surface normal there ([`crate::eval::first_contact`]). A finger that reaches the table, or
//! two objects in one step, while closing is a collision.
//!
//! Cost: every object's bounding box is computed once; per grasp only the objects whose box
//! meets the gripper's bounding ball are tested, and per step only those whose box meets the
//! finger's. parry's exact tests (SAT for boxes, GJK otherwise) run on what remains.

use crate::error::{Error, Result};
use crate::eval::first_contact::nearest_line_of_action;
use crate::eval::stepping::{Side, Touch, close_fingers};
use crate::eval::verdict::{ClosingOutcome, Contact, EvalConfig, Verdict};
use crate::grasp::Grasp;
use crate::gripper::GripperGeometry;
use crate::math::parry::bounding_volume::{Aabb as ParryAabb, BoundingVolume};
use crate::math::parry::query::{self, Ray};
use crate::math::parry::shape::{Cuboid, Shape};
use crate::math::{Point, Pose, Real, UnitVector, Vector};
use crate::scene::{Label, Obstacle, Scene, SceneObject, Table};

/// The evaluator over a scene of known shapes: the table slab (optional) and the objects.
#[derive(Debug)]
pub struct Evaluator<'a> {
    table: Option<Table>,
    objects: &'a [SceneObject],
    bounds: Vec<ParryAabb>,
    gripper: GripperGeometry,
    config: EvalConfig,
    /// The rigid body of each object (`bodies[i]` for `objects[i]`; by default its own label).
    bodies: Vec<Label>,
}

impl<'a> Evaluator<'a> {
    /// Evaluates in the scene's frame against its table and objects.
    pub fn new(scene: &'a Scene, gripper: GripperGeometry, config: EvalConfig) -> Result<Self> {
        scene.validate()?;
        Self::from_parts(Some(scene.table), &scene.objects, gripper, config)
    }

    /// Evaluates against `objects` and an optional table (what `/evaluate` sends), all posed in
    /// the grasps' frame. Object labels must be unique and ≥ 1.
    pub fn from_parts(
        table: Option<Table>,
        objects: &'a [SceneObject],
        gripper: GripperGeometry,
        config: EvalConfig,
    ) -> Result<Self> {
        gripper.validate()?;
        config.validate()?;
        let mut labels: Vec<Label> = objects.iter().map(|o| o.label).collect();
        labels.sort_unstable();
        if labels.first() == Some(&crate::scene::TABLE_LABEL)
            || labels.windows(2).any(|w| w[0] == w[1])
        {
            return Err(Error::invalid(
                "scene objects",
                format!("labels must be unique and at least 1, got {labels:?}"),
            ));
        }
        let bounds = objects.iter().map(|o| o.shape.aabb(&o.pose)).collect();
        Ok(Self {
            table,
            objects,
            bounds,
            gripper,
            config,
            bodies: objects.iter().map(|o| o.label).collect(),
        })
    }

    /// Declares each group of labels the parts of one rigid body (a functional object's
    /// primitives: the lever, its neck and rose, the leaf). The parts stay separate shapes, so
    /// every inside test is exact (a union mesh's is not at the joints), but a finger touching
    /// two parts of one body at once holds that body rather than being wedged between two
    /// objects, and pads on two parts of it closed on one object. A pad's contact is on the
    /// part it met first in scene order.
    pub fn with_rigid_groups(mut self, groups: &[Vec<Label>]) -> Self {
        for (i, o) in self.objects.iter().enumerate() {
            if let Some(group) = groups.iter().find(|g| g.contains(&o.label)) {
                self.bodies[i] = group.iter().copied().min().unwrap_or(o.label);
            }
        }
        self
    }

    fn body_of(&self, label: Label) -> Label {
        self.objects
            .iter()
            .position(|o| o.label == label)
            .map_or(label, |i| self.bodies[i])
    }

    pub fn gripper(&self) -> &GripperGeometry {
        &self.gripper
    }

    pub fn config(&self) -> &EvalConfig {
        &self.config
    }

    pub fn objects(&self) -> &'a [SceneObject] {
        self.objects
    }

    /// The verdict on one grasp; an error only for a non-finite pose.
    pub fn evaluate(&self, grasp: &Grasp) -> Result<Verdict> {
        Ok(Verdict::from_closing(self.close(grasp)?, &self.config))
    }

    /// Verdicts in the order of `grasps`.
    pub fn evaluate_all(&self, grasps: &[Grasp]) -> Result<Vec<Verdict>> {
        grasps
            .iter()
            .enumerate()
            .map(|(i, g)| {
                self.evaluate(g).map_err(|e| match e {
                    Error::InvalidArgument { reason, .. } => {
                        Error::invalid(format!("grasps[{i}].pose"), reason)
                    }
                    other => other,
                })
            })
            .collect()
    }

    /// The objects that can touch a gripper at `pose`: those whose bounding box meets the
    /// gripper's bounding ball (which holds every part at any opening).
    fn candidates(&self, pose: &Pose) -> Vec<usize> {
        let (center, radius) = self.gripper.bounding_ball(0.0);
        let center = pose * center;
        (0..self.objects.len())
            .filter(|&i| aabb_ball_distance(&self.bounds[i], &center) <= radius)
            .collect()
    }

    /// What the gripper opened to `max_width` at `pose` hits, if anything.
    pub fn open_collision(&self, pose: &Pose) -> Result<Option<Obstacle>> {
        let candidates = self.candidates(pose);
        self.open_hit_at(pose, self.gripper.max_width, &candidates)
    }

    fn open_hit_at(
        &self,
        pose: &Pose,
        opening: Real,
        candidates: &[usize],
    ) -> Result<Option<Obstacle>> {
        let g = &self.gripper;
        for (part_pose, cuboid) in g.shapes_at(pose, opening) {
            match self.touch_box(&part_pose, &cuboid, candidates)? {
                Touch::Free => {}
                Touch::Object(label) => return Ok(label.map(Obstacle::Object)),
                Touch::Collision(hit) => return Ok(hit),
            }
        }
        Ok(None)
    }

    /// Runs the closing simulation for one grasp.
    pub fn close(&self, grasp: &Grasp) -> Result<ClosingOutcome> {
        check_pose(&grasp.pose)?;
        let pose = grasp.pose;
        let g = &self.gripper;
        let candidates = self.candidates(&pose);
        let opening = self.config.opening(grasp.width, g.max_width);
        if let Some(hit) = self.open_hit_at(&pose, opening, &candidates)? {
            return Ok(ClosingOutcome::Collision(Some(hit)));
        }
        let mut fault = None;
        let closing = close_fingers(0.5 * opening, self.config.step, |side, x| {
            let (p, c) = finger_at(g, &pose, side, x);
            self.touch_box(&p, &c, &candidates).unwrap_or_else(|e| {
                fault = Some(e);
                Touch::Collision(None)
            })
        });
        if let Some(e) = fault {
            return Err(e);
        }
        let locked = match closing {
            Ok(locked) => locked,
            Err(outcome) => return Ok(outcome),
        };
        let contacts = Side::BOTH.map(|side| {
            let i = side.index();
            let label = locked.objects[i].expect("shape contacts carry labels");
            self.contact(&pose, side, locked.pad_x[i], label)
        });
        let width = locked.pad_x[1] - locked.pad_x[0];
        let bodies = locked.objects.map(|l| l.map(|l| self.body_of(l)));
        Ok(if bodies[0] == bodies[1] {
            ClosingOutcome::Closed { contacts, width }
        } else {
            ClosingOutcome::DifferentObjects(contacts)
        })
    }

    /// What a gripper box placed at `pose` touches among the table and the `candidates`.
    fn touch_box(&self, pose: &Pose, cuboid: &Cuboid, candidates: &[usize]) -> Result<Touch> {
        if let Some(table) = &self.table
            && intersects(pose, cuboid, &table.slab_pose(), &table.slab())?
        {
            return Ok(Touch::Collision(Some(Obstacle::Table)));
        }
        let aabb = cuboid.compute_aabb(pose);
        let mut hit: Option<(Label, Label)> = None;
        for &i in candidates {
            let o = &self.objects[i];
            if !aabb.intersects(&self.bounds[i])
                || !o.shape.intersects_cuboid(&o.pose, pose, cuboid)?
            {
                continue;
            }
            match hit {
                // Another part of the body already touched.
                Some((_, body)) if body == self.bodies[i] => {}
                // Wedged against two objects at once.
                Some(_) => return Ok(Touch::Collision(Some(Obstacle::Object(o.label)))),
                None => hit = Some((o.label, self.bodies[i])),
            }
        }
        Ok(hit.map_or(Touch::Free, |(l, _)| Touch::Object(Some(l))))
    }

    /// Where a locked pad touches object `label`: rays from a grid over the pad face along the
    /// finger's travel find the surface it reaches; the hits within the contact band (one
    /// closing step) of the first are touched in the same step, and the one nearest the line of
    /// action is the contact ([`crate::eval::first_contact`]), pressed along the surface normal
    /// of the first touch: the pad settles within the step onto the surface it reached first. A
    /// simulation that advances a millimetre per step cannot order touches within that
    /// millimetre: a face tilted 0.6° to a 22 mm pad (a registration's error) would otherwise
    /// put the two contacts at the pads' opposite ends and fail force closure on a grasp any pad
    /// holds, while on a curved surface the first touch is the tangent point, whose normal is
    /// the pad's (a ball between parallel pads is held across its centre). When no ray reaches the object (it
    /// touches the pad's rim), GJK's closest point is the contact.
    fn contact(&self, pose: &Pose, side: Side, pad_x: Real, label: Label) -> Contact {
        let object = self
            .objects
            .iter()
            .find(|o| o.label == label)
            .expect("locked on a scene object");
        let g = &self.gripper;
        let dir = pose.rotation * (Vector::x() * side.advance());
        // The finger stopped at most one step (plus the meeting clamp) short of the object.
        let reach = 2.0 * self.config.step + self.config.contact_band;
        let hy = 0.5 * g.finger_depth;
        let (z0, z1) = (g.palm_face_z(), g.finger_tip_z);
        let [ny, nz] = pad_ray_grid(g, &self.config);
        // (distance along the travel, hit point, outward normal, pad position (y, z))
        let mut hits: Vec<(Real, Point, Vector, [Real; 2])> = Vec::new();
        for iy in 0..ny {
            let y = -hy + 2.0 * hy * iy as Real / (ny - 1) as Real;
            for iz in 0..nz {
                let z = z0 + (z1 - z0) * iz as Real / (nz - 1) as Real;
                let origin = pose * Point::new(pad_x, y, z);
                if let Some((t, n)) =
                    object
                        .shape
                        .cast_ray(&object.pose, &Ray::new(origin, dir), reach)
                    && n.norm() > 0.5
                {
                    hits.push((t, origin + dir * t, n, [y, z]));
                }
            }
        }
        let first_hit = hits.iter().min_by(|a, b| a.0.total_cmp(&b.0));
        let first = first_hit.map_or(Real::INFINITY, |h| h.0);
        let touched = hits
            .iter()
            .filter(|h| h.0 <= first + self.config.contact_band)
            .map(|h| (h, h.3));
        let (finger_pose, cuboid) = finger_at(g, pose, side, pad_x);
        let exact = || closest_contact(&finger_pose, &cuboid, object, reach);
        if let (Some(&(_, point, _, _)), Some(&(t, _, normal, _))) =
            (nearest_line_of_action(touched), first_hit)
        {
            // A ray starting on the surface (a pad that starts touching) has no outward normal
            // to give: GJK's separating direction is the normal there.
            let normal = if t > RAY_ON_SURFACE && normal.dot(&-dir) > 0.0 {
                UnitVector::new_normalize(normal)
            } else {
                exact().map_or(UnitVector::new_normalize(-dir), |c| c.normal)
            };
            return Contact {
                point,
                normal,
                object: Some(label),
            };
        }
        exact().unwrap_or(Contact {
            // Neither rays nor GJK located it (a non-convex shape): the pad center, facing it.
            point: pose * Point::new(pad_x, 0.0, 0.5 * (z0 + z1)),
            normal: UnitVector::new_normalize(-dir),
            object: Some(label),
        })
    }
}

/// Ray hits nearer than this (m) start on the surface.
const RAY_ON_SURFACE: Real = 1e-7;

/// The finger of `side` with its pad at `pad_x` (TCP frame): the gripper's finger box at width 0
/// (pad on the TCP's x = 0) shifted along x.
/// Rays across and along a pad face (y, z) that find its contact patch: one every
/// `patch_spacing`, the pad's edges included. Also what a request's work budget counts.
pub fn pad_ray_grid(g: &GripperGeometry, config: &EvalConfig) -> [usize; 2] {
    let across = (g.finger_depth / config.patch_spacing).ceil() as usize + 1;
    let along = ((g.finger_tip_z - g.palm_face_z()) / config.patch_spacing).ceil() as usize + 1;
    [across, along]
}

pub fn finger_at(g: &GripperGeometry, pose: &Pose, side: Side, pad_x: Real) -> (Pose, Cuboid) {
    let shifted = pose * Pose::translation(pad_x, 0.0, 0.0);
    g.shapes_at(&shifted, 0.0)[side.index()]
}

/// GJK closest points between a finger and an object within `prediction` (per nearby triangle on
/// a mesh): the point on the object and its outward normal there.
fn closest_contact(
    finger_pose: &Pose,
    finger: &Cuboid,
    object: &SceneObject,
    prediction: Real,
) -> Option<Contact> {
    let (point, normal) =
        object
            .shape
            .closest_contact(&object.pose, finger_pose, finger, prediction)?;
    Some(Contact {
        point,
        normal,
        object: Some(object.label),
    })
}

fn intersects(pose1: &Pose, shape1: &dyn Shape, pose2: &Pose, shape2: &dyn Shape) -> Result<bool> {
    query::intersection_test(pose1, shape1, pose2, shape2).map_err(|_| {
        Error::Internal(format!(
            "no intersection test for {:?} vs {:?}",
            shape1.shape_type(),
            shape2.shape_type()
        ))
    })
}

fn aabb_ball_distance(aabb: &ParryAabb, p: &Point) -> Real {
    let d = (aabb.mins - p).sup(&(p - aabb.maxs)).sup(&Vector::zeros());
    d.norm()
}

/// Rejects a pose with NaN/Inf, which the geometric queries would not survive meaningfully.
pub fn check_pose(pose: &Pose) -> Result<()> {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion().coords;
    if t.iter().chain(q.iter()).all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(
            "grasp pose",
            format!("must be finite, got translation {t:?}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::verdict::VerdictReason;
    use crate::scene::ObjectShape;
    use crate::testing::{box_on_table, object, scene, top_down};

    fn verdict(scene: &Scene, grasp: &Grasp) -> Verdict {
        Evaluator::new(scene, GripperGeometry::default(), EvalConfig::default())
            .unwrap()
            .evaluate(grasp)
            .unwrap()
    }

    fn one_box() -> Scene {
        scene(vec![box_on_table(
            1,
            0.0,
            0.0,
            Vector::new(0.02, 0.03, 0.04),
        )])
    }

    #[test]
    fn a_box_between_the_pads_succeeds() {
        let v = verdict(&one_box(), &top_down(0.0, 0.0, 0.06, 0.0));
        assert_eq!(v.reason, VerdictReason::Ok, "{v:?}");
        assert!(v.success);
        assert_eq!(v.quality_mu, Some(0.2));
        assert_eq!(v.object, Some(1));
        let [left, right] = v.contacts.unwrap();
        // The pads touch the faces x = ±0.02, whose outward normals face them.
        assert!((left.point.x + 0.02).abs() < 1e-9 && (right.point.x - 0.02).abs() < 1e-9);
        assert!(left.normal.x < -0.999 && right.normal.x > 0.999);
        // The whole face is touched at once: the contact is its point on the line of action
        // (the closing axis through the TCP, world z = 0.06).
        assert!((left.point.z - 0.06).abs() < 1e-9, "{left:?}");
        // Each pad stops less than one step short of its face.
        let w = v.closed_width.unwrap();
        assert!((0.04..=0.042).contains(&w), "width {w}");
    }

    #[test]
    fn a_finger_through_the_object_is_a_collision() {
        let v = verdict(&one_box(), &top_down(0.04, 0.0, 0.06, 0.0));
        assert_eq!(v.reason, VerdictReason::Collision);
        assert_eq!(v.collided_with, Some(Obstacle::Object(1)));
        // The palm resting on the box top (z = 0.08) collides too.
        let v = verdict(&one_box(), &top_down(0.0, 0.0, 0.04, 0.0));
        assert_eq!(v.reason, VerdictReason::Collision);
    }

    #[test]
    fn fingers_in_the_table_are_a_collision() {
        let v = verdict(&one_box(), &top_down(0.2, 0.0, 0.005, 0.0));
        assert_eq!(v.reason, VerdictReason::Collision);
        assert_eq!(v.collided_with, Some(Obstacle::Table));
    }

    #[test]
    fn a_grasp_in_free_air_has_no_contact() {
        let v = verdict(&one_box(), &top_down(0.3, 0.3, 0.2, 0.0));
        assert_eq!(v.reason, VerdictReason::NoContact);
        assert!(!v.success && v.contacts.is_none());
    }

    #[test]
    fn a_sphere_succeeds_at_the_lowest_friction() {
        let s = scene(vec![object(
            1,
            ObjectShape::sphere(0.03).unwrap(),
            Pose::translation(0.0, 0.0, 0.03),
        )]);
        // Centered, and off-center within the footprint (the first pad pushes the ball).
        for grasp in [
            top_down(0.0, 0.0, 0.03, 0.7),
            top_down(0.012, 0.004, 0.035, -0.3),
        ] {
            // Opened fully: an off-center grasp must clear the ball.
            let grasp = Grasp {
                width: 0.075,
                ..grasp
            };
            let v = verdict(&s, &grasp);
            assert_eq!(v.reason, VerdictReason::Ok, "{v:?}");
            assert_eq!(v.quality_mu, Some(0.2), "{v:?}");
            let [a, b] = v.contacts.unwrap();
            assert!(
                ((a.point - b.point).norm() - 0.06).abs() < 2e-3,
                "{a:?} {b:?}"
            );
        }
    }

    #[test]
    fn pads_on_two_objects_fail() {
        let h = Vector::new(0.01, 0.03, 0.04);
        let s = scene(vec![
            box_on_table(1, -0.025, 0.0, h),
            box_on_table(2, 0.025, 0.0, h),
        ]);
        let grasp = Grasp {
            width: 0.075,
            ..top_down(0.0, 0.0, 0.06, 0.0)
        };
        let v = verdict(&s, &grasp);
        assert_eq!(v.reason, VerdictReason::DifferentObjects);
        let [l, r] = v.contacts.unwrap();
        assert_eq!((l.object, r.object), (Some(1), Some(2)));
        assert!(v.object.is_none() && !v.success);
    }

    #[test]
    fn the_fingers_start_at_the_grasps_width() {
        // The 4 cm box: a grasp 3 cm wide opens to 4 cm and starts on the faces' line, one
        // 2 cm wide opens to 3 cm and starts inside the box.
        let v = verdict(
            &one_box(),
            &Grasp {
                width: 0.02,
                ..top_down(0.0, 0.0, 0.06, 0.0)
            },
        );
        assert_eq!(v.reason, VerdictReason::Collision, "{v:?}");
        assert_eq!(v.collided_with, Some(Obstacle::Object(1)));
        let v = verdict(
            &one_box(),
            &Grasp {
                width: 0.032,
                ..top_down(0.0, 0.0, 0.06, 0.0)
            },
        );
        assert_eq!(v.reason, VerdictReason::Ok, "{v:?}");
        // A neighbour 5 mm beyond a finger of the fully opened gripper is no obstacle to a
        // grasp opened to the box's width plus the margin.
        let h = Vector::new(0.02, 0.03, 0.04);
        let s = scene(vec![
            box_on_table(1, 0.0, 0.0, h),
            box_on_table(2, 0.0625, 0.0, h),
        ]);
        let open = Grasp {
            width: 0.085,
            ..top_down(0.0, 0.0, 0.06, 0.0)
        };
        assert_eq!(verdict(&s, &open).reason, VerdictReason::Collision);
        let fitted = Grasp {
            width: 0.045,
            ..top_down(0.0, 0.0, 0.06, 0.0)
        };
        assert_eq!(verdict(&s, &fitted).reason, VerdictReason::Ok);
    }

    #[test]
    fn pads_on_box_edges_get_a_face_normal() {
        // The box turned 45° about z: the pads close on two vertical edges. Each contact takes
        // one face's normal, 45° off the line between the contacts, so force closure needs
        // μ = 1 and fails at 0.8 (the pads' own normal would call it perfectly antipodal).
        let mut s = scene(vec![box_on_table(
            1,
            0.0,
            0.0,
            Vector::new(0.02, 0.02, 0.04),
        )]);
        s.objects[0].pose.rotation =
            crate::math::Rotation::from_axis_angle(&Vector::z_axis(), std::f64::consts::FRAC_PI_4);
        let v = verdict(
            &s,
            &Grasp {
                width: 0.06,
                ..top_down(0.0, 0.0, 0.06, 0.0)
            },
        );
        assert_eq!(v.reason, VerdictReason::NoForceClosure, "{v:?}");
        let mu = v.min_mu.unwrap();
        assert!((mu - 1.0).abs() < 0.05, "{mu}");
    }

    #[test]
    fn a_non_finite_pose_is_an_error() {
        let s = one_box();
        let e = Evaluator::new(&s, GripperGeometry::default(), EvalConfig::default()).unwrap();
        let mut g = top_down(0.0, 0.0, 0.06, 0.0);
        g.pose.translation.vector.x = Real::NAN;
        let err = e
            .evaluate_all(&[top_down(0.0, 0.0, 0.06, 0.0), g])
            .unwrap_err();
        assert!(err.to_string().contains("grasps[1]"), "{err}");
    }
}
