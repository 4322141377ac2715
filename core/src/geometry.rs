//! Small geometric domain shapes shared by preprocessing, constraints and evaluation.

use crate::error::{Error, Result};
use crate::math::parry::query;
use crate::math::parry::shape::Shape;
use crate::math::{Point, Pose, Real, UnitVector, Vector};

/// A plane n·p + d = 0 with `normal` pointing to the side the objects stand on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub normal: UnitVector,
    pub d: Real,
}

impl Plane {
    /// Normals whose every component is within this of zero are taken for the zero vector.
    pub const MIN_NORMAL_COMPONENT: Real = 1e-9;
    /// The largest |d| accepted: with the smallest normal, a plane 10¹⁵ m away, far beyond any
    /// scene and still finite after normalizing.
    pub const MAX_OFFSET: Real = 1e6;

    /// The plane n·p + d = 0 for any finite `normal` with a component beyond
    /// [`Self::MIN_NORMAL_COMPONENT`] in size and |d| ≤ [`Self::MAX_OFFSET`], rescaled to a unit
    /// normal. The rules are per number, not on |n|, so that the REST contract can state them
    /// exactly; dividing by the largest component before normalizing keeps |n| finite for
    /// components near `f64::MAX`.
    pub fn new(normal: Vector, d: Real) -> Result<Self> {
        let largest = normal.amax();
        if !(normal.iter().all(|v| v.is_finite())
            && largest > Self::MIN_NORMAL_COMPONENT
            && d.abs() <= Self::MAX_OFFSET)
        {
            return Err(Error::invalid(
                "plane",
                format!(
                    "normal must be finite with a component beyond {:e} in size, and |d| at most \
                     {:e} (normal {:?}, d {d})",
                    Self::MIN_NORMAL_COMPONENT,
                    Self::MAX_OFFSET,
                    normal.as_slice()
                ),
            ));
        }
        let scaled = normal / largest;
        let norm = scaled.norm();
        Ok(Self {
            normal: UnitVector::new_unchecked(scaled / norm),
            d: d / largest / norm,
        })
    }

    /// The plane through `point` with the given normal.
    pub fn through(point: &Point, normal: UnitVector) -> Self {
        Self {
            normal,
            d: -normal.dot(&point.coords),
        }
    }

    /// Positive on the side the normal points to.
    pub fn signed_distance(&self, p: &Point) -> Real {
        self.normal.dot(&p.coords) + self.d
    }

    /// The same plane with its normal turned so that `viewpoint` is on the positive side.
    pub fn facing(self, viewpoint: &Point) -> Self {
        if self.signed_distance(viewpoint) >= 0.0 {
            self
        } else {
            Self {
                normal: -self.normal,
                d: -self.d,
            }
        }
    }
}

/// Axis-aligned box, e.g. the workspace crop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: Point,
    pub max: Point,
}

impl Aabb {
    pub fn new(min: Point, max: Point) -> Result<Self> {
        let finite = min.iter().chain(max.iter()).all(|v| v.is_finite());
        if !finite || (0..3).any(|i| min[i] > max[i]) {
            return Err(Error::invalid(
                "workspace",
                format!("min {min:?} must be finite and not above max {max:?} on every axis"),
            ));
        }
        Ok(Self { min, max })
    }

    pub fn contains(&self, p: &Point) -> bool {
        (0..3).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }
}

/// An oriented box: an obstacle declared in a request, or a part of a gripper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedBox {
    /// Pose of the box center in the request's frame.
    pub pose: Pose,
    pub half_extents: Vector,
}

impl OrientedBox {
    pub fn new(pose: Pose, half_extents: Vector) -> Result<Self> {
        if !half_extents.iter().all(|h| h.is_finite() && *h > 0.0) {
            return Err(Error::invalid(
                "obstacle",
                format!("box half extents must be positive and finite, got {half_extents:?}"),
            ));
        }
        Ok(Self { pose, half_extents })
    }

    /// Signed distance from `p` to the box surface (negative inside).
    pub fn signed_distance(&self, p: &Point) -> Real {
        let local = self.pose.inverse_transform_point(p);
        let q = local.coords.abs() - self.half_extents;
        let outside = q.map(|v| v.max(0.0)).norm();
        let inside = q.max().min(0.0);
        outside + inside
    }

    /// The eight corners in the box's parent frame.
    pub fn corners(&self) -> [Point; 8] {
        let h = self.half_extents;
        let mut out = [Point::origin(); 8];
        for (i, corner) in out.iter_mut().enumerate() {
            let sx = if i & 1 == 0 { -1.0 } else { 1.0 };
            let sy = if i & 2 == 0 { -1.0 } else { 1.0 };
            let sz = if i & 4 == 0 { -1.0 } else { 1.0 };
            *corner = self.pose * Point::new(sx * h.x, sy * h.y, sz * h.z);
        }
        out
    }
}

/// Distance between two placed shapes (0 when they intersect).
///
/// parry3d 0.25.3's `query::distance` is wrong for two cuboids: `distance_cuboid_cuboid` applies
/// `pos12` to a closest point that is already in the first shape's frame, so a 0.06 m box lying
/// 3 mm above a table slab comes out 0.44 m away. Cuboid pairs therefore go through parry's
/// GJK distance for support-map shapes, which is exact for convex shapes.
pub fn shape_distance(
    pose1: &Pose,
    shape1: &dyn Shape,
    pose2: &Pose,
    shape2: &dyn Shape,
) -> Result<Real> {
    let unsupported = |_| {
        Error::Internal(format!(
            "no distance query for {:?} vs {:?}",
            shape1.shape_type(),
            shape2.shape_type()
        ))
    };
    match (shape1.as_cuboid(), shape2.as_cuboid()) {
        (Some(c1), Some(c2)) => Ok(query::details::distance_support_map_support_map(
            &pose1.inv_mul(pose2),
            c1,
            c2,
        )),
        _ => query::distance(pose1, shape1, pose2, shape2).map_err(unsupported),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_takes_any_normal_with_a_component_beyond_the_minimum() {
        let tiny = Plane::MIN_NORMAL_COMPONENT;
        for normal in [
            Vector::new(0.0, 0.0, 2.0 * tiny),
            Vector::new(f64::MAX, f64::MAX, -f64::MAX),
            Vector::new(-3.0, 4.0, 0.0),
        ] {
            let plane = Plane::new(normal, -Plane::MAX_OFFSET).unwrap();
            assert!((plane.normal.norm() - 1.0).abs() < 1e-12);
            assert!(plane.d.is_finite() && plane.d < 0.0);
            let direction = (normal / normal.amax()).normalize();
            assert!(plane.normal.dot(&direction) > 1.0 - 1e-12);
        }
        let plane = Plane::new(Vector::new(0.0, 0.0, 2.0), 1.0).unwrap();
        assert_eq!((plane.normal.into_inner(), plane.d), (Vector::z(), 0.5));
    }

    #[test]
    fn a_plane_refuses_a_zero_or_non_finite_normal_and_a_far_offset() {
        let tiny = Plane::MIN_NORMAL_COMPONENT;
        assert!(Plane::new(Vector::new(tiny, -tiny, tiny), 0.0).is_err());
        assert!(Plane::new(Vector::zeros(), 0.0).is_err());
        assert!(Plane::new(Vector::new(f64::NAN, 0.0, 1.0), 0.0).is_err());
        assert!(Plane::new(Vector::new(f64::INFINITY, 0.0, 1.0), 0.0).is_err());
        assert!(Plane::new(Vector::z(), 1.0001 * Plane::MAX_OFFSET).is_err());
        assert!(Plane::new(Vector::z(), f64::NAN).is_err());
    }

    #[test]
    fn plane_signed_distance_and_facing() {
        let plane = Plane::new(Vector::new(0.0, 0.0, 2.0), -2.0).unwrap();
        assert!((plane.signed_distance(&Point::new(5.0, 1.0, 3.0)) - 2.0).abs() < 1e-12);
        let flipped = plane.facing(&Point::new(0.0, 0.0, -10.0));
        assert!(flipped.signed_distance(&Point::new(0.0, 0.0, -10.0)) > 0.0);
        assert!(Plane::new(Vector::zeros(), 1.0).is_err());
    }

    #[test]
    fn box_signed_distance() {
        let b =
            OrientedBox::new(Pose::translation(1.0, 0.0, 0.0), Vector::new(0.5, 0.5, 0.5)).unwrap();
        assert!((b.signed_distance(&Point::new(1.0, 0.0, 0.0)) + 0.5).abs() < 1e-12);
        assert!((b.signed_distance(&Point::new(2.5, 0.0, 0.0)) - 1.0).abs() < 1e-12);
        assert!(OrientedBox::new(Pose::identity(), Vector::new(0.0, 1.0, 1.0)).is_err());
    }

    #[test]
    fn aabb_rejects_inverted_bounds() {
        assert!(Aabb::new(Point::new(1.0, 0.0, 0.0), Point::new(0.0, 1.0, 1.0)).is_err());
        let a = Aabb::new(Point::origin(), Point::new(1.0, 1.0, 1.0)).unwrap();
        assert!(a.contains(&Point::new(0.5, 0.5, 0.5)));
        assert!(!a.contains(&Point::new(1.5, 0.5, 0.5)));
    }
}
