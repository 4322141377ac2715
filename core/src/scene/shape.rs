//! The objects of a synthetic scene: a parry3d shape, a pose, an instance label and a name.
//!
//! The shapes are parry's own types so that the renderer's ray casts and the evaluator's exact
//! collision checks run on one geometry. Callers use the solid queries of [`ObjectShape`]
//! (`contains_point`, `distance_to_point`, `distance_to`, `intersects_cuboid`, `closest_contact`,
//! `exit`, `cast_ray`), never a match on the variant: parry answers its own queries on a
//! triangle mesh as on a surface, and these methods give every shape, meshes included, the
//! semantics of a solid.

use crate::error::{Error, Result};
use crate::math::parry::bounding_volume::Aabb as ParryAabb;
use crate::math::parry::query::{self, Ray, RayCast};
use crate::math::parry::shape::{Ball, Capsule, Cuboid, Cylinder, Shape};
use crate::math::{Point, Pose, Real, UnitVector, Vector};
use crate::scene::mesh::Mesh;
use crate::scene::raycast;
use std::sync::Arc;

/// Instance label of a pixel or point: 0 is the table, k ≥ 1 is the object with label k.
pub type Label = u32;

/// The label of the table in label images and point labels.
pub const TABLE_LABEL: Label = 0;

/// Largest dimension (m) accepted for a primitive: a tabletop object beyond 1 m is a malformed
/// scene file, not a grasping problem.
pub const MAX_DIMENSION: Real = 1.0;

pub use crate::scene::mesh::{MAX_MESH_FACES, MAX_MESH_VERTICES};

/// The geometry of an object in its own frame, centered at the origin. Cylinder and capsule axes
/// run along the local +y axis (parry's convention).
#[derive(Debug, Clone)]
pub enum ObjectShape {
    Box(Cuboid),
    Cylinder(Cylinder),
    Sphere(Ball),
    /// A cylinder of `half_height` with hemispherical caps of `radius` (total length
    /// 2·half_height + 2·radius).
    Capsule(Capsule),
    /// A closed triangle mesh with outward-facing (counter-clockwise seen from outside) faces,
    /// a solid (see [`Mesh`]); shared, since scenes are cloned freely and a YCB mesh is tens of
    /// thousands of triangles.
    Mesh(Arc<Mesh>),
}

impl ObjectShape {
    pub fn cuboid(half_extents: Vector) -> Result<Self> {
        for (axis, h) in ["x", "y", "z"].iter().zip(half_extents.iter()) {
            check_dimension(&format!("box half extent {axis}"), *h)?;
        }
        Ok(ObjectShape::Box(Cuboid::new(half_extents)))
    }

    pub fn cylinder(radius: Real, half_height: Real) -> Result<Self> {
        check_dimension("cylinder radius", radius)?;
        check_dimension("cylinder half height", half_height)?;
        Ok(ObjectShape::Cylinder(Cylinder::new(half_height, radius)))
    }

    pub fn sphere(radius: Real) -> Result<Self> {
        check_dimension("sphere radius", radius)?;
        Ok(ObjectShape::Sphere(Ball::new(radius)))
    }

    pub fn capsule(radius: Real, half_height: Real) -> Result<Self> {
        check_dimension("capsule radius", radius)?;
        check_dimension("capsule half height", half_height)?;
        Ok(ObjectShape::Capsule(Capsule::new_y(half_height, radius)))
    }

    /// A triangle mesh from untrusted vertices and faces, see [`Mesh::new`].
    pub fn mesh(vertices: Vec<Point>, faces: Vec<[u32; 3]>) -> Result<Self> {
        Ok(ObjectShape::Mesh(Arc::new(Mesh::new(vertices, faces)?)))
    }

    /// Short lowercase name of the shape ("box", "cylinder", "sphere", "capsule", "mesh").
    pub fn kind(&self) -> &'static str {
        match self {
            ObjectShape::Box(_) => "box",
            ObjectShape::Cylinder(_) => "cylinder",
            ObjectShape::Sphere(_) => "sphere",
            ObjectShape::Capsule(_) => "capsule",
            ObjectShape::Mesh(_) => "mesh",
        }
    }

    /// The parry shape, for ray casts, point queries and collision tests.
    pub fn as_shape(&self) -> &dyn Shape {
        match self {
            ObjectShape::Box(s) => s,
            ObjectShape::Cylinder(s) => s,
            ObjectShape::Sphere(s) => s,
            ObjectShape::Capsule(s) => s,
            ObjectShape::Mesh(s) => s.trimesh(),
        }
    }

    /// First hit of `ray` (in the pose's parent frame) on the shape placed at `pose`, within
    /// `max_toi` (in units of the ray direction); a ray starting inside hits at 0. The normal
    /// is the outward unit normal in the parent frame.
    pub fn cast_ray(&self, pose: &Pose, ray: &Ray, max_toi: Real) -> Option<(Real, Vector)> {
        let local = ray.inverse_transform_by(pose);
        let hit = match self {
            // parry's cuboid and ball casts are closed-form (slab test, quadratic).
            ObjectShape::Box(s) => s
                .cast_local_ray_and_get_normal(&local, max_toi, true)
                .map(|h| (h.time_of_impact, h.normal)),
            ObjectShape::Sphere(s) => s
                .cast_local_ray_and_get_normal(&local, max_toi, true)
                .map(|h| (h.time_of_impact, h.normal)),
            ObjectShape::Cylinder(s) => raycast::cylinder(s.half_height, s.radius, &local, max_toi),
            ObjectShape::Capsule(s) => raycast::capsule(s.half_height(), s.radius, &local, max_toi),
            // A mesh is a surface to the ray cast: the face normal is turned against the ray, so
            // it is outward for every first hit from outside whatever the face winding.
            ObjectShape::Mesh(s) => {
                s.cast_local_ray_and_get_normal(&local, max_toi, true)
                    .map(|h| {
                        let n = if h.normal.dot(&local.dir) > 0.0 {
                            -h.normal
                        } else {
                            h.normal
                        };
                        (h.time_of_impact, n)
                    })
            }
        };
        hit.map(|(t, n)| (t, pose.rotation * n))
    }

    /// Whether `p` (in the pose's parent frame) is inside or on the solid shape placed at `pose`.
    /// A mesh uses parry's pseudo-normal test, which needs the closed, outward-oriented mesh that
    /// [`ObjectShape::mesh`] asks for.
    pub fn contains_point(&self, pose: &Pose, p: &Point) -> bool {
        self.as_shape().contains_point(pose, p)
    }

    /// Distance from `p` to the solid shape placed at `pose`: 0 inside. parry's `distance_to_point`
    /// treats a mesh as a surface even when `solid` is asked for, so meshes take the containment
    /// test first.
    pub fn distance_to_point(&self, pose: &Pose, p: &Point) -> Real {
        match self {
            ObjectShape::Mesh(_) if self.contains_point(pose, p) => 0.0,
            _ => self.as_shape().distance_to_point(pose, p, true),
        }
    }

    /// Bounding box of the shape placed at `pose`, in the pose's parent frame.
    pub fn aabb(&self, pose: &Pose) -> ParryAabb {
        self.as_shape().compute_aabb(pose)
    }

    /// A point of the solid in its own frame: the center of a primitive, a vertex of a mesh.
    fn interior_point(&self) -> Point {
        match self {
            ObjectShape::Mesh(m) => m.vertices()[0],
            _ => Point::origin(),
        }
    }

    /// Whether the solid shape placed at `pose` and the solid box `cuboid` at `box_pose` meet
    /// (touching counts). For a mesh, a box entirely inside it counts, see
    /// [`Mesh::intersects_cuboid`].
    pub fn intersects_cuboid(&self, pose: &Pose, box_pose: &Pose, cuboid: &Cuboid) -> Result<bool> {
        match self {
            ObjectShape::Mesh(m) => m.intersects_cuboid(pose, box_pose, cuboid),
            _ => query::intersection_test(box_pose, cuboid, pose, self.as_shape()).map_err(|_| {
                Error::Internal(format!(
                    "no intersection test for a cuboid vs {:?}",
                    self.as_shape().shape_type()
                ))
            }),
        }
    }

    /// Distance between the solid shapes placed at `pose` and `other_pose`: 0 when they meet,
    /// including one mesh entirely inside the other shape (parry measures a mesh's surface).
    pub fn distance_to(&self, pose: &Pose, other: &ObjectShape, other_pose: &Pose) -> Result<Real> {
        let d =
            crate::geometry::shape_distance(pose, self.as_shape(), other_pose, other.as_shape())?;
        let has_mesh =
            matches!(self, ObjectShape::Mesh(_)) || matches!(other, ObjectShape::Mesh(_));
        if d > 0.0
            && has_mesh
            && (self.contains_point(pose, &(other_pose * other.interior_point()))
                || other.contains_point(other_pose, &(pose * self.interior_point())))
        {
            return Ok(0.0);
        }
        Ok(d)
    }

    /// The closest points of the convex shape `other` (at `other_pose`, outside this one) and
    /// this shape's surface within `prediction`: the point on this shape and its outward normal
    /// there, in the parent frame. GJK's separating direction lies in the normal cone at the
    /// closest point: the face normal on a face, the direction to `other` at an edge or vertex.
    pub fn closest_contact(
        &self,
        pose: &Pose,
        other_pose: &Pose,
        other: &dyn Shape,
        prediction: Real,
    ) -> Option<(Point, UnitVector)> {
        if let ObjectShape::Mesh(m) = self {
            return m.closest_contact(pose, other_pose, other, prediction);
        }
        let support = self.as_shape().as_support_map()?;
        let other = other.as_support_map()?;
        let pos12 = other_pose.inv_mul(pose);
        let c =
            query::details::contact_support_map_support_map(&pos12, other, support, prediction)?;
        Some((pose * c.point2, pose.rotation * c.normal2))
    }

    /// Where the line from the surface point `p` along `dir` (unit, into the solid; both in the
    /// parent frame) first leaves the solid placed at `pose`, within `max_t`: the distance from
    /// `p` and the outward normal there. A convex primitive is left where a ray cast back from
    /// `max_t` away enters it; a mesh is left at the first exit crossing, which on a
    /// non-convex mesh is the near side of the wall through `p`, not the far side of the object.
    pub fn exit(
        &self,
        pose: &Pose,
        p: &Point,
        dir: &Vector,
        max_t: Real,
    ) -> Option<(Real, Vector)> {
        if let ObjectShape::Mesh(m) = self {
            let local_p = pose.inverse_transform_point(p);
            let local_dir = pose.inverse_transform_vector(dir);
            return m
                .exit(&local_p, &local_dir, max_t)
                .map(|(t, n)| (t, pose.rotation * n));
        }
        let back = Ray::new(p + dir * max_t, -dir);
        let (t, n) = self.cast_ray(pose, &back, max_t)?;
        Some((max_t - t, n))
    }
}

fn check_dimension(what: &str, value: Real) -> Result<()> {
    if !(value.is_finite() && value > 0.0 && value <= MAX_DIMENSION) {
        return Err(Error::invalid(
            "scene object",
            format!("{what} must be positive and at most {MAX_DIMENSION} m, got {value}"),
        ));
    }
    Ok(())
}

/// One object of a scene.
#[derive(Debug, Clone)]
pub struct SceneObject {
    /// Instance label, ≥ 1 and unique within a scene (0 is the table).
    pub label: Label,
    pub name: String,
    pub shape: ObjectShape,
    /// Pose of the shape's frame in the scene's frame.
    pub pose: Pose,
}

/// A closed axis-aligned box mesh with outward faces (12 triangles), for tests that compare the
/// mesh path against the `Box` primitive.
#[cfg(any(test, feature = "testing"))]
pub fn box_mesh(h: Vector) -> ObjectShape {
    let vertices = (0..8)
        .map(|i| {
            let sign = |bit: u32| if i & (1 << bit) != 0 { 1.0 } else { -1.0 };
            Point::new(sign(0) * h.x, sign(1) * h.y, sign(2) * h.z)
        })
        .collect();
    // Corner i has x = bit 0, y = bit 1, z = bit 2; two triangles per face, counter-clockwise
    // seen from outside.
    let faces = vec![
        [0, 2, 1],
        [1, 2, 3], // z = -h
        [4, 5, 6],
        [5, 7, 6], // z = +h
        [0, 1, 4],
        [1, 5, 4], // y = -h
        [2, 6, 3],
        [3, 6, 7], // y = +h
        [0, 4, 2],
        [2, 4, 6], // x = -h
        [1, 3, 5],
        [3, 7, 5], // x = +h
    ];
    ObjectShape::mesh(vertices, faces).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rotation;
    use crate::rng::SplitMix64;

    #[test]
    fn constructors_reject_bad_dimensions() {
        assert!(ObjectShape::sphere(0.0).is_err());
        assert!(ObjectShape::sphere(Real::NAN).is_err());
        assert!(ObjectShape::cylinder(0.03, 2.0).is_err());
        assert!(ObjectShape::capsule(-0.01, 0.05).is_err());
        assert!(ObjectShape::cuboid(Vector::new(0.01, 0.0, 0.01)).is_err());
        assert!(ObjectShape::cuboid(Vector::new(0.01, 0.02, 0.03)).is_ok());
    }

    #[test]
    fn cylinder_and_capsule_axes_are_local_y() {
        let cyl = ObjectShape::cylinder(0.02, 0.05).unwrap();
        let aabb = cyl.aabb(&Pose::identity());
        assert!((aabb.maxs.y - 0.05).abs() < 1e-12 && (aabb.maxs.x - 0.02).abs() < 1e-12);
        let cap = ObjectShape::capsule(0.02, 0.05).unwrap();
        let aabb = cap.aabb(&Pose::identity());
        assert!((aabb.maxs.y - 0.07).abs() < 1e-12 && (aabb.maxs.z - 0.02).abs() < 1e-12);
        // A ray down the y axis hits the capsule's cap at y = 0.07.
        let ray = Ray::new(Point::new(0.0, 1.0, 0.0), -Vector::y());
        let toi = cap.as_shape().cast_local_ray(&ray, 10.0, true).unwrap();
        assert!((toi - 0.93).abs() < 1e-9, "toi {toi}");
    }

    #[test]
    fn mesh_constructor_checks_untrusted_input() {
        let tri = || {
            vec![
                Point::origin(),
                Point::new(0.1, 0.0, 0.0),
                Point::new(0.0, 0.1, 0.0),
            ]
        };
        assert!(ObjectShape::mesh(tri(), vec![[0, 1, 2]]).is_ok());
        assert!(ObjectShape::mesh(tri(), vec![]).is_err(), "no faces");
        assert!(
            ObjectShape::mesh(tri(), vec![[0, 1, 3]]).is_err(),
            "index out of range"
        );
        assert!(
            ObjectShape::mesh(tri(), vec![[0, 1, 1]]).is_err(),
            "only degenerate faces"
        );
        let mut far = tri();
        far[2].y = 1.5;
        assert!(
            ObjectShape::mesh(far, vec![[0, 1, 2]]).is_err(),
            "beyond MAX_DIMENSION"
        );
        let mut nan = tri();
        nan[1].x = Real::NAN;
        assert!(
            ObjectShape::mesh(nan, vec![[0, 1, 2]]).is_err(),
            "NaN vertex"
        );
        let many = vec![Point::origin(); MAX_MESH_VERTICES + 1];
        let err = ObjectShape::mesh(many, vec![[0, 1, 2]]).unwrap_err();
        assert_eq!(
            err.kind(),
            crate::error::ErrorKind::PayloadTooLarge,
            "{err}"
        );
    }

    /// The mesh path (parry's BVH ray cast, face normals, pseudo-normal containment) must agree
    /// with the closed-form `Box` primitive on the same box, from random rays and points.
    #[test]
    fn box_mesh_agrees_with_the_box_primitive() {
        let h = Vector::new(0.03, 0.05, 0.02);
        let mesh = box_mesh(h);
        let prim = ObjectShape::cuboid(h).unwrap();
        let pose = Pose::from_parts(
            Vector::new(0.1, -0.05, 0.7).into(),
            Rotation::from_euler_angles(0.3, -0.2, 1.1),
        );
        let mut rng = SplitMix64::new(7);
        let mut hits = 0;
        for _ in 0..500 {
            let origin = pose * Point::from(rng.unit_vector() * 0.3);
            let target = pose
                * Point::from(Vector::new(
                    rng.range(-0.04, 0.04),
                    rng.range(-0.06, 0.06),
                    rng.range(-0.03, 0.03),
                ));
            let ray = Ray::new(origin, (target - origin).normalize());
            let a = mesh.cast_ray(&pose, &ray, 1.0);
            let b = prim.cast_ray(&pose, &ray, 1.0);
            match (a, b) {
                (Some((ta, na)), Some((tb, nb))) => {
                    hits += 1;
                    assert!((ta - tb).abs() < 1e-9, "toi {ta} vs {tb}");
                    // On an edge the two may pick different faces; both then face the ray.
                    assert!(
                        (na - nb).norm() < 1e-9
                            || (na.dot(&ray.dir) < 0.0 && nb.dot(&ray.dir) < 0.0)
                    );
                }
                (None, None) => {}
                other => panic!("mesh and primitive disagree: {other:?}"),
            }
            let p = pose
                * Point::from(Vector::new(
                    rng.range(-0.05, 0.05),
                    rng.range(-0.07, 0.07),
                    rng.range(-0.04, 0.04),
                ));
            let dm = mesh.distance_to_point(&pose, &p);
            let dp = prim.distance_to_point(&pose, &p);
            assert_eq!(
                mesh.contains_point(&pose, &p),
                prim.contains_point(&pose, &p)
            );
            assert!((dm - dp).abs() < 1e-9, "distance {dm} vs {dp} at {p:?}");
        }
        assert!(hits > 300, "only {hits} hits");
        // Solid distances to other shapes and box intersections agree too.
        let others = [
            ObjectShape::sphere(0.02).unwrap(),
            ObjectShape::cuboid(Vector::new(0.01, 0.04, 0.02)).unwrap(),
            ObjectShape::cylinder(0.015, 0.03).unwrap(),
        ];
        for k in 0..300 {
            let other = &others[k % others.len()];
            let other_pose = Pose::from_parts(
                (pose.translation.vector + rng.unit_vector() * rng.range(0.0, 0.12)).into(),
                Rotation::from_scaled_axis(rng.unit_vector() * rng.range(0.0, 3.0)),
            );
            let dm = mesh.distance_to(&pose, other, &other_pose).unwrap();
            let dp = prim.distance_to(&pose, other, &other_pose).unwrap();
            // GJK (against the box, or against each triangle) stops within ~1e-5 m.
            assert!((dm - dp).abs() < 1e-5, "distance {dm} vs {dp}");
            let back = other.distance_to(&other_pose, &mesh, &pose).unwrap();
            assert!((back - dm).abs() < 1e-5, "not symmetric: {back} vs {dm}");
            let c = Cuboid::new(Vector::new(0.005, 0.011, 0.0225));
            assert_eq!(
                mesh.intersects_cuboid(&pose, &other_pose, &c).unwrap(),
                prim.intersects_cuboid(&pose, &other_pose, &c).unwrap()
            );
        }
        assert_eq!(mesh.kind(), "mesh");
        let (am, ap) = (mesh.aabb(&pose), prim.aabb(&pose));
        assert!((am.mins - ap.mins).norm() < 1e-9 && (am.maxs - ap.maxs).norm() < 1e-9);
    }

    /// parry's surface queries see nothing between a mesh and a shape inside it; the solid ones
    /// must: a small box inside a box mesh intersects it and is at distance 0, either way round.
    #[test]
    fn shapes_inside_a_mesh_meet_it() {
        let mesh = box_mesh(Vector::new(0.05, 0.05, 0.05));
        let pose = Pose::translation(0.2, 0.0, 0.5);
        let inner = Cuboid::new(Vector::new(0.005, 0.011, 0.0225));
        let inner_pose = Pose::from_parts(
            Vector::new(0.21, 0.01, 0.49).into(),
            Rotation::from_euler_angles(0.2, 0.4, -0.3),
        );
        let surfaces = query::intersection_test(&inner_pose, &inner, &pose, mesh.as_shape());
        assert_eq!(surfaces.ok(), Some(false), "parry's surface test misses it");
        assert!(mesh.intersects_cuboid(&pose, &inner_pose, &inner).unwrap());
        let ball = ObjectShape::sphere(0.01).unwrap();
        assert_eq!(mesh.distance_to(&pose, &ball, &inner_pose).unwrap(), 0.0);
        assert_eq!(ball.distance_to(&inner_pose, &mesh, &pose).unwrap(), 0.0);
        // A mesh inside a big box: the box engulfs every vertex.
        let small = box_mesh(Vector::new(0.01, 0.01, 0.01));
        let big = Cuboid::new(Vector::new(0.1, 0.1, 0.1));
        assert!(small.intersects_cuboid(&pose, &pose, &big).unwrap());
        // Outside: no false positives.
        let far = Pose::translation(0.4, 0.0, 0.5);
        assert!(!mesh.intersects_cuboid(&pose, &far, &inner).unwrap());
        let d = mesh.distance_to(&pose, &ball, &far).unwrap();
        assert!((d - (0.4 - 0.25 - 0.01)).abs() < 1e-9, "distance {d}");
    }

    /// The exit point of a line through a wall of a non-convex mesh is the wall's other side,
    /// and on a convex shape the far side, as for the primitive.
    #[test]
    fn exits_leave_the_wall_not_the_object() {
        let u = crate::testing::u_channel(0.05, 0.006, 0.05, 0.03);
        let pose = Pose::identity();
        // Entering the right wall's outer face (x = 0.05) going −x: out at x = 0.044.
        let (t, n) = u
            .exit(&pose, &Point::new(0.05, 0.0, 0.03), &-Vector::x(), 0.2)
            .unwrap();
        assert!(
            (t - 0.006).abs() < 1e-9 && (n + Vector::x()).norm() < 1e-12,
            "{t} {n:?}"
        );
        let h = Vector::new(0.03, 0.05, 0.02);
        let pose = Pose::from_parts(
            Vector::new(0.1, 0.0, 0.3).into(),
            Rotation::from_euler_angles(0.1, 0.2, 0.3),
        );
        let p = pose * Point::new(0.03, 0.01, 0.0);
        let dir = pose.rotation * -Vector::x();
        let (tm, nm) = box_mesh(h).exit(&pose, &p, &dir, 0.5).unwrap();
        let (tp, np) = ObjectShape::cuboid(h)
            .unwrap()
            .exit(&pose, &p, &dir, 0.5)
            .unwrap();
        assert!(
            (tm - 0.06).abs() < 1e-9 && (tp - 0.06).abs() < 1e-9,
            "{tm} {tp}"
        );
        assert!((nm - np).norm() < 1e-12);
    }
}
