//! Exact geometric questions about a scene's ground truth: does a gripper (a set of boxes) hit an
//! object or the table, and which object is a point on.

use crate::error::{Error, Result};
use crate::geometry::OrientedBox;
use crate::math::parry::query::{self, PointQuery};
use crate::math::parry::shape::{Cuboid, Shape};
use crate::math::{Point, Pose, Real};
use crate::scene::description::Scene;
use crate::scene::shape::{Label, TABLE_LABEL};

/// What a gripper box hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Obstacle {
    Table,
    Object(Label),
}

pub use crate::geometry::shape_distance as distance;

impl Scene {
    /// The table and the objects that any of `boxes` (poses in the scene's frame) intersects,
    /// sorted, without duplicates. Touching counts as intersecting.
    pub fn collisions(&self, boxes: &[OrientedBox]) -> Result<Vec<Obstacle>> {
        let slab = self.table.slab();
        let slab_pose = self.table.slab_pose();
        let mut hits = Vec::new();
        for b in boxes {
            let cuboid = Cuboid::new(b.half_extents);
            if intersects(&b.pose, &cuboid, &slab_pose, &slab)? {
                hits.push(Obstacle::Table);
            }
            for o in &self.objects {
                if o.shape.intersects_cuboid(&o.pose, &b.pose, &cuboid)? {
                    hits.push(Obstacle::Object(o.label));
                }
            }
        }
        hits.sort_unstable();
        hits.dedup();
        Ok(hits)
    }

    /// Whether any of `boxes` intersects the table or an object.
    pub fn collides(&self, boxes: &[OrientedBox]) -> Result<bool> {
        Ok(!self.collisions(boxes)?.is_empty())
    }

    /// The label of the surface nearest to `p` (the table is [`TABLE_LABEL`]), when it is within
    /// `max_distance`; a point inside a shape is at distance 0 from it.
    pub fn label_at(&self, p: &Point, max_distance: Real) -> Option<Label> {
        let mut best = (
            self.table
                .slab()
                .distance_to_point(&self.table.slab_pose(), p, true),
            TABLE_LABEL,
        );
        for o in &self.objects {
            let d = o.shape.distance_to_point(&o.pose, p);
            if d < best.0 {
                best = (d, o.label);
            }
        }
        (best.0 <= max_distance).then_some(best.1)
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Rotation, Vector};
    use crate::rng::SplitMix64;
    use crate::scene::shape::ObjectShape;
    use crate::testing::{facing_table, object};
    use proptest::prelude::*;

    fn two_objects() -> Scene {
        let mut scene = facing_table(0.8, 64, 48);
        scene.objects.push(object(
            1,
            ObjectShape::sphere(0.03).unwrap(),
            Pose::translation(-0.1, 0.0, 0.77),
        ));
        scene.objects.push(object(
            2,
            ObjectShape::cylinder(0.02, 0.05).unwrap(),
            Pose::translation(0.1, 0.0, 0.78),
        ));
        scene
    }

    fn finger(x: Real, z: Real) -> OrientedBox {
        OrientedBox::new(
            Pose::translation(x, 0.0, z),
            Vector::new(0.005, 0.011, 0.0225),
        )
        .unwrap()
    }

    #[test]
    fn gripper_boxes_hit_objects_and_table() {
        let scene = two_objects();
        assert_eq!(scene.collisions(&[finger(0.0, 0.7)]).unwrap(), vec![]);
        assert_eq!(
            scene
                .collisions(&[finger(-0.1, 0.74), finger(0.1, 0.5)])
                .unwrap(),
            vec![Obstacle::Object(1)]
        );
        // Reaching below the table top (at z = 0.8, normal towards −z) hits the slab.
        assert_eq!(
            scene
                .collisions(&[finger(0.0, 0.79), finger(0.0, 0.81)])
                .unwrap(),
            vec![Obstacle::Table]
        );
        assert!(scene.collides(&[finger(0.115, 0.75)]).unwrap());
        assert!(!scene.collides(&[finger(0.14, 0.75)]).unwrap());
    }

    /// The box mesh collides exactly where the box primitive does, including fingers wholly
    /// inside it (which parry's surface test alone would call free).
    #[test]
    fn a_box_mesh_collides_like_the_box_primitive() {
        let h = Vector::new(0.04, 0.05, 0.03);
        let pose = Pose::from_parts(
            Vector::new(0.0, 0.0, 0.75).into(),
            Rotation::from_euler_angles(0.0, 0.0, 0.4),
        );
        let scenes = [
            ObjectShape::cuboid(h).unwrap(),
            crate::scene::shape::box_mesh(h),
        ]
        .map(|shape| {
            let mut scene = facing_table(0.8, 64, 48);
            scene.objects.push(object(1, shape, pose));
            scene
        });
        let inside = finger(0.0, 0.75);
        assert_eq!(
            scenes[1].collisions(&[inside]).unwrap(),
            vec![Obstacle::Object(1)]
        );
        let mut rng = SplitMix64::new(4);
        let mut hits = 0;
        for _ in 0..400 {
            let b = OrientedBox::new(
                Pose::from_parts(
                    Vector::new(
                        rng.range(-0.08, 0.08),
                        rng.range(-0.08, 0.08),
                        rng.range(0.68, 0.8),
                    )
                    .into(),
                    Rotation::from_scaled_axis(rng.unit_vector() * rng.range(0.0, 3.0)),
                ),
                Vector::new(0.005, 0.011, 0.0225),
            )
            .unwrap();
            let [a, m] = [&scenes[0], &scenes[1]].map(|s| s.collisions(&[b]).unwrap());
            assert_eq!(a, m, "{b:?}");
            hits += a.contains(&Obstacle::Object(1)) as usize;
        }
        assert!(
            hits > 50 && hits < 350,
            "{hits} of 400 boxes hit the object"
        );
    }

    #[test]
    fn label_lookup_by_nearest_surface() {
        let scene = two_objects();
        assert_eq!(scene.label_at(&Point::new(-0.1, 0.0, 0.74), 1e-6), Some(1));
        assert_eq!(scene.label_at(&Point::new(0.1, 0.0, 0.76), 0.001), Some(2));
        assert_eq!(
            scene.label_at(&Point::new(0.0, 0.3, 0.8), 1e-9),
            Some(TABLE_LABEL)
        );
        assert_eq!(scene.label_at(&Point::new(0.0, 0.0, 0.3), 0.01), None);
    }

    #[test]
    fn cuboid_distance_works_around_the_parry_bug() {
        let slab = Cuboid::new(Vector::new(0.5, 0.4, 0.02));
        let small = Cuboid::new(Vector::new(0.06, 0.02, 0.045));
        let slab_pose = Pose::translation(0.0, 0.0, -0.02);
        let above = Pose::from_parts(
            Vector::new(0.14, 0.07, 0.045 + 0.003).into(),
            Rotation::from_axis_angle(&Vector::z_axis(), 0.9),
        );
        let d = distance(&slab_pose, &slab, &above, &small).unwrap();
        assert!((d - 0.003).abs() < 1e-9, "distance {d}");
    }

    proptest! {
        /// Oracle: the distance between two boxes is zero exactly when parry's SAT intersection
        /// test says they meet, and never exceeds the distance from a sampled point of one box
        /// to the other.
        #[test]
        fn cuboid_distance_agrees_with_sampling_and_sat(seed in any::<u64>()) {
            let mut rng = SplitMix64::new(seed);
            let draw = |rng: &mut SplitMix64| {
                let half = Vector::new(rng.range(0.01, 0.3), rng.range(0.01, 0.3), rng.range(0.01, 0.3));
                let pose = Pose::from_parts(
                    (rng.unit_vector() * rng.range(0.0, 0.5)).into(),
                    Rotation::from_scaled_axis(rng.unit_vector() * rng.range(0.0, 3.1)),
                );
                (Cuboid::new(half), pose)
            };
            let (c1, p1) = draw(&mut rng);
            let (c2, p2) = draw(&mut rng);
            let d = distance(&p1, &c1, &p2, &c2).unwrap();
            let meet = query::intersection_test(&p1, &c1, &p2, &c2).unwrap();
            prop_assert_eq!(meet, d <= 1e-12, "distance {} intersect {}", d, meet);
            // Surface points of box 1 projected onto box 2: the distance cannot exceed theirs.
            for _ in 0..200 {
                let local = c1.half_extents.component_mul(&Vector::new(
                    rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)));
                let q = p1 * Point::from(local);
                let dq = c2.distance_to_point(&p2, &q, true);
                prop_assert!(d <= dq + 1e-9, "distance {} above a sampled pair {}", d, dq);
            }
        }
    }
}
