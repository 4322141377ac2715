//! Geometry the scene filter knows without having seen it: a registered object model placed in
//! the cloud frame (the door with its lever, the cabinet with its pull, the kettle).
//!
//! The visibility rule ([`crate::constraints::visibility`]) treats all space behind an observed
//! surface as occupied, because a single view cannot tell the unseen back of an object from the
//! free space behind it. Around a functional part that rule rejects nearly every hand: the part
//! is thin and stands a few centimetres off a large surface (a lever 45–60 mm off its leaf, a bar
//! 25–35 mm off its cabinet, a grip 40–50 mm off the kettle body), so the part's own shadow and
//! the mount's unseen sides fill the space a palm passes through. Where the surface that hides
//! a point belongs to the registered model, the model says what is behind it: occupied inside
//! the model, free outside it.

use crate::math::{Point, Pose, Real};
use crate::scene::shape::ObjectShape;

/// A registered object: its parts placed in the cloud frame.
#[derive(Debug, Clone)]
pub struct KnownObject {
    parts: Vec<(ObjectShape, Pose)>,
    surface_tolerance: Real,
}

/// How far (m) an observed point may lie from the placed model and still be its surface: the
/// 5 mm registration error the model library is held to (DESIGN.md §6) plus the 3σ depth noise of
/// a normal-light view (4.5 mm), rounded up. Points farther off belong to something the model
/// does not describe (a distractor in front of it), whose shadow stays occupied.
pub const SURFACE_TOLERANCE: Real = 0.01;

impl KnownObject {
    /// The object made of `parts` (shape, pose in the cloud frame).
    pub fn new(parts: Vec<(ObjectShape, Pose)>) -> Self {
        Self {
            parts,
            surface_tolerance: SURFACE_TOLERANCE,
        }
    }

    /// Distance (m) from `p` to the nearest part (0 inside one).
    pub fn distance(&self, p: &Point) -> Real {
        self.parts
            .iter()
            .map(|(shape, pose)| shape.distance_to_point(pose, p))
            .fold(Real::INFINITY, Real::min)
    }

    /// Whether an observed `surface` point lies on the model: the shadow it casts is then the
    /// model's, and the model says what fills it.
    pub fn is_surface(&self, surface: &Point) -> bool {
        self.distance(surface) <= self.surface_tolerance
    }

    pub fn parts(&self) -> &[(ObjectShape, Pose)] {
        &self.parts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;

    #[test]
    fn distance_is_to_the_nearest_part_and_zero_inside() {
        let known = KnownObject::new(vec![
            (
                ObjectShape::cuboid(Vector::new(0.1, 0.01, 0.1)).unwrap(),
                Pose::translation(0.0, 0.0, 1.0),
            ),
            (
                ObjectShape::sphere(0.02).unwrap(),
                Pose::translation(0.0, -0.05, 1.0),
            ),
        ]);
        assert_eq!(known.distance(&Point::new(0.0, 0.0, 1.0)), 0.0);
        assert!((known.distance(&Point::new(0.0, 0.03, 1.0)) - 0.02).abs() < 1e-9);
        assert!((known.distance(&Point::new(0.0, -0.1, 1.0)) - 0.03).abs() < 1e-9);
        assert!(known.is_surface(&Point::new(0.05, 0.015, 1.0)));
        assert!(!known.is_surface(&Point::new(0.05, 0.03, 1.0)));
    }
}
