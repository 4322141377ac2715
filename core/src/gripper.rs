//! The parallel-jaw gripper model (DESIGN.md §2: Robotiq 2F-85-like default geometry).
//!
//! One implementation serves the planner, the scene-constraint filter, the evaluator and the data
//! generator, so that they cannot disagree about where the fingers are.

use crate::error::{Error, Result};
use crate::geometry::OrientedBox;
use crate::math::parry::shape::Cuboid;
use crate::math::{Point, Pose, Real, Vector};

/// Gripper dimensions in the TCP frame (+z approach, +x closing, origin between the pads).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperGeometry {
    /// Largest opening between the finger pads (m).
    pub max_width: Real,
    /// Finger size along the closing axis x (m).
    pub finger_thickness: Real,
    /// Finger size along y (m); the palm has the same depth.
    pub finger_depth: Real,
    /// Finger size along the approach axis z (m).
    pub finger_length: Real,
    /// z of the finger tips in the TCP frame (m); the fingers span
    /// [finger_tip_z - finger_length, finger_tip_z] and the palm face sits at the lower end.
    pub finger_tip_z: Real,
    /// Palm size along z (m), below the palm face.
    pub palm_thickness: Real,
    /// Gripper mass (kg), the payload of the robot's dynamics.
    pub mass: Real,
}

impl Default for GripperGeometry {
    /// DESIGN.md §2 defaults: opening 0.085 m; fingers 0.010 × 0.022 × 0.045 spanning z ∈ [−0.035,
    /// 0.010]; palm z ∈ [−0.055, −0.035]; 0.925 kg (Robotiq 2F-85 datasheet mass).
    fn default() -> Self {
        Self {
            max_width: 0.085,
            finger_thickness: 0.010,
            finger_depth: 0.022,
            finger_length: 0.045,
            finger_tip_z: 0.010,
            palm_thickness: 0.020,
            mass: 0.925,
        }
    }
}

/// Per-request changes to the default gripper, field by field (unset = keep). Both transports
/// build one of these from their wire types, so the override rule is written once.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GripperOverrides {
    pub max_width: Option<Real>,
    pub finger_thickness: Option<Real>,
    pub finger_depth: Option<Real>,
    pub finger_length: Option<Real>,
    pub finger_tip_z: Option<Real>,
    pub palm_thickness: Option<Real>,
    pub mass: Option<Real>,
}

impl GripperOverrides {
    /// Replaces every field of `geometry` that is set here (validation stays with
    /// [`GripperGeometry::validate`]).
    pub fn apply(&self, geometry: &mut GripperGeometry) {
        let GripperOverrides {
            max_width,
            finger_thickness,
            finger_depth,
            finger_length,
            finger_tip_z,
            palm_thickness,
            mass,
        } = *self;
        let fields = [
            (&mut geometry.max_width, max_width),
            (&mut geometry.finger_thickness, finger_thickness),
            (&mut geometry.finger_depth, finger_depth),
            (&mut geometry.finger_length, finger_length),
            (&mut geometry.finger_tip_z, finger_tip_z),
            (&mut geometry.palm_thickness, palm_thickness),
            (&mut geometry.mass, mass),
        ];
        for (slot, value) in fields {
            if let Some(v) = value {
                *slot = v;
            }
        }
    }
}

impl GripperGeometry {
    /// The largest accepted length (m): every dimension is in (0, this], `finger_tip_z` within
    /// ± this.
    pub const MAX_SIZE: Real = 1.0;
    /// The largest accepted mass (kg), in (0, this].
    pub const MAX_MASS: Real = 50.0;

    /// Rejects dimensions that are non-finite, non-positive or physically absurd (> 1 m).
    pub fn validate(&self) -> Result<()> {
        let size = Self::MAX_SIZE;
        // (name, value, upper bound, unit)
        let fields = [
            ("max_width", self.max_width, size, "m"),
            ("finger_thickness", self.finger_thickness, size, "m"),
            ("finger_depth", self.finger_depth, size, "m"),
            ("finger_length", self.finger_length, size, "m"),
            ("palm_thickness", self.palm_thickness, size, "m"),
            ("mass", self.mass, Self::MAX_MASS, "kg"),
        ];
        for (name, value, max, unit) in fields {
            if !(value.is_finite() && value > 0.0 && value <= max) {
                return Err(Error::invalid(
                    format!("gripper.{name}"),
                    format!("must be positive and at most {max} {unit}, got {value}"),
                ));
            }
        }
        if !(self.finger_tip_z.is_finite() && self.finger_tip_z.abs() <= size) {
            return Err(Error::invalid(
                "gripper.finger_tip_z",
                format!("must be finite and within ±1 m, got {}", self.finger_tip_z),
            ));
        }
        Ok(())
    }

    /// z of the palm face (the grasp base point lies on it): −0.035 with the defaults.
    pub fn palm_face_z(&self) -> Real {
        self.finger_tip_z - self.finger_length
    }
}

/// One rigid part of the gripper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GripperPart {
    /// The finger at x = −w/2 (its pad faces +x).
    LeftFinger,
    /// The finger at x = +w/2 (its pad faces −x).
    RightFinger,
    Palm,
}

impl GripperPart {
    /// The order of [`GripperGeometry::parts`].
    pub const ALL: [GripperPart; 3] = [
        GripperPart::LeftFinger,
        GripperPart::RightFinger,
        GripperPart::Palm,
    ];
}

/// Where a point (in the TCP frame) lies relative to a gripper opened to some width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointClass {
    /// Between the pads: the object being grasped (excluded from collision tests, eq. 2.12).
    Closing,
    /// Within the clearance of a part (or inside it), with the distance to its surface.
    Collision(GripperPart, Real),
    /// Neither.
    Clear,
}

/// An axis-aligned box in the TCP frame; every part is one, so point tests need no rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LocalBox {
    min: [Real; 3],
    max: [Real; 3],
}

impl LocalBox {
    /// Euclidean distance from `p` to the box (0 inside).
    fn distance(&self, p: &Point) -> Real {
        let mut sq = 0.0;
        for i in 0..3 {
            let d = (self.min[i] - p[i]).max(p[i] - self.max[i]).max(0.0);
            sq += d * d;
        }
        sq.sqrt()
    }

    fn contains(&self, p: &Point) -> bool {
        (0..3).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }

    fn to_oriented(self) -> OrientedBox {
        let c = Vector::from_fn(|i, _| 0.5 * (self.min[i] + self.max[i]));
        let h = Vector::from_fn(|i, _| 0.5 * (self.max[i] - self.min[i]));
        OrientedBox {
            pose: Pose::translation(c.x, c.y, c.z),
            half_extents: h,
        }
    }
}

impl GripperGeometry {
    /// Half the palm's x size: it spans the outer faces of the fingers opened to `max_width`.
    pub fn palm_half_width(&self) -> Real {
        0.5 * self.max_width + self.finger_thickness
    }

    /// `width` clamped to the opening range [0, max_width] (NaN counts as 0).
    pub fn clamp_width(&self, width: Real) -> Real {
        if width.is_nan() {
            0.0
        } else {
            width.clamp(0.0, self.max_width)
        }
    }

    fn local_parts(&self, width: Real) -> [LocalBox; 3] {
        let half = 0.5 * self.clamp_width(width);
        let hy = 0.5 * self.finger_depth;
        let (z0, z1) = (self.palm_face_z(), self.finger_tip_z);
        let t = self.finger_thickness;
        let pw = self.palm_half_width();
        [
            LocalBox {
                min: [-half - t, -hy, z0],
                max: [-half, hy, z1],
            },
            LocalBox {
                min: [half, -hy, z0],
                max: [half + t, hy, z1],
            },
            LocalBox {
                min: [-pw, -hy, z0 - self.palm_thickness],
                max: [pw, hy, z0],
            },
        ]
    }

    fn local_closing(&self, width: Real) -> LocalBox {
        let half = 0.5 * self.clamp_width(width);
        let hy = 0.5 * self.finger_depth;
        LocalBox {
            min: [-half, -hy, self.palm_face_z()],
            max: [half, hy, self.finger_tip_z],
        }
    }

    /// Left finger, right finger and palm opened to `width`, in the TCP frame (DESIGN.md §2:
    /// fingers at x = ±w/2 measured at the inner pad faces, z ∈ [palm face, finger tip]; palm below
    /// the face).
    pub fn parts(&self, width: Real) -> [OrientedBox; 3] {
        self.local_parts(width).map(LocalBox::to_oriented)
    }

    /// The parts of a gripper at `pose` (TCP frame → cloud frame).
    pub fn parts_at(&self, pose: &Pose, width: Real) -> [OrientedBox; 3] {
        self.parts(width).map(|b| OrientedBox {
            pose: pose * b.pose,
            ..b
        })
    }

    /// The parts as parry cuboids with their poses in the cloud frame, for exact shape queries.
    pub fn shapes_at(&self, pose: &Pose, width: Real) -> [(Pose, Cuboid); 3] {
        self.parts_at(pose, width).map(|b| cuboid(&b))
    }

    /// The box swept between the pads, in the TCP frame: x ∈ [−w/2, w/2], y within the finger
    /// depth, z over the finger span. Its x extent is zero for `width` = 0.
    pub fn closing_region(&self, width: Real) -> OrientedBox {
        self.local_closing(width).to_oriented()
    }

    /// Center and radius (TCP frame) of a ball that holds every part and the closing region at any
    /// width, grown by `margin`: the radius of the neighborhood query for collision tests.
    pub fn bounding_ball(&self, margin: Real) -> (Point, Real) {
        let z_lo = self.palm_face_z() - self.palm_thickness;
        let z_hi = self.finger_tip_z;
        let center = Point::new(0.0, 0.0, 0.5 * (z_lo + z_hi));
        let half = Vector::new(
            // The palm is the widest part: it spans the fingers at full opening.
            self.palm_half_width(),
            0.5 * self.finger_depth,
            0.5 * (z_hi - z_lo),
        );
        (center, half.norm() + margin.max(0.0))
    }

    /// The gripper opened to `width`, its boxes computed once for many point tests.
    pub fn opened(&self, width: Real) -> OpenGripper {
        let closing = self.local_closing(width);
        OpenGripper {
            parts: self.local_parts(width),
            closing,
            footprint: LocalBox {
                min: [Real::NEG_INFINITY, closing.min[1], closing.min[2]],
                max: [Real::INFINITY, closing.max[1], closing.max[2]],
            },
        }
    }

    /// Whether `p` (TCP frame) lies in the closing region of a gripper opened to `width`.
    pub fn in_closing_region(&self, width: Real, p: &Point) -> bool {
        self.opened(width).in_closing_region(p)
    }

    /// The part nearest to `p` (TCP frame) and its distance (0 when `p` is inside it).
    pub fn nearest_part(&self, width: Real, p: &Point) -> (GripperPart, Real) {
        self.opened(width).nearest_part(p)
    }

    /// See [`OpenGripper::classify`].
    pub fn classify(&self, width: Real, clearance: Real, p: &Point) -> PointClass {
        self.opened(width).classify(clearance, p)
    }

    /// See [`OpenGripper::in_footprint`].
    pub fn in_footprint(&self, p: &Point) -> bool {
        self.opened(0.0).in_footprint(p)
    }
}

/// A gripper opened to one width: the point tests of the TCP frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpenGripper {
    parts: [LocalBox; 3],
    closing: LocalBox,
    footprint: LocalBox,
}

impl OpenGripper {
    pub fn in_closing_region(&self, p: &Point) -> bool {
        self.closing.contains(p)
    }

    /// Whether `p` lies strictly between the planes of the two pads and over the finger span in z,
    /// but beside the closing region in y. No part can reach such a point: the fingers sweep only
    /// their own depth in y as they close, and the palm lies below the palm face. It is typically
    /// the grasped object continuing past the pads, so the clearance ε of eq. 2.12 (which is
    /// about what a part could hit) does not apply to it.
    fn between_pad_planes(&self, p: &Point) -> bool {
        let c = &self.closing;
        p.x > c.min[0] && p.x < c.max[0] && p.z >= c.min[2] && p.z <= c.max[2]
    }

    /// Whether `p` lies in the fingers' footprint: within the finger depth in y and the finger
    /// span in z, at any x. The object between the pads is measured along x there.
    pub fn in_footprint(&self, p: &Point) -> bool {
        self.footprint.contains(p)
    }

    /// The part nearest to `p` and its distance (0 when `p` is inside it).
    pub fn nearest_part(&self, p: &Point) -> (GripperPart, Real) {
        let mut best = (GripperPart::LeftFinger, Real::INFINITY);
        for (part, b) in GripperPart::ALL.into_iter().zip(self.parts.iter()) {
            let d = b.distance(p);
            if d < best.1 {
                best = (part, d);
            }
        }
        best
    }

    /// Classifies `p`: in the closing region, within `clearance` of a part, or clear. A point in
    /// the closing region is never a collision, as eq. 2.12 measures the clearance to the
    /// obstacles, not to the object being grasped.
    pub fn classify(&self, clearance: Real, p: &Point) -> PointClass {
        if self.in_closing_region(p) {
            return PointClass::Closing;
        }
        if self.between_pad_planes(p) {
            return PointClass::Clear;
        }
        let (part, d) = self.nearest_part(p);
        if d <= clearance {
            PointClass::Collision(part, d)
        } else {
            PointClass::Clear
        }
    }
}

/// Grows the interval [lo, hi] along x over the ascending coordinates `xs` while the next point is
/// at most `gap` beyond the current end: the extent of the object that holds [lo, hi], as a finger
/// (which needs `gap` of free space) cannot be slid between points closer than that.
pub fn grow_run(xs: &[Real], mut lo: Real, mut hi: Real, gap: Real) -> (Real, Real) {
    {
        debug_assert!(xs.windows(2).all(|w| w[0] <= w[1]));
        let first_above = xs.partition_point(|&x| x <= hi);
        for &x in &xs[first_above..] {
            if x - hi > gap {
                break;
            }
            hi = x;
        }
        let first_not_below = xs.partition_point(|&x| x < lo);
        for &x in xs[..first_not_below].iter().rev() {
            if lo - x > gap {
                break;
            }
            lo = x;
        }
        (lo, hi)
    }
}

/// A box as a parry cuboid and its pose.
pub fn cuboid(b: &OrientedBox) -> (Pose, Cuboid) {
    (b.pose, Cuboid::new(b.half_extents))
}

/// Exact distance between two boxes (0 when they overlap), by parry's GJK on cuboids.
pub fn box_distance(a: &OrientedBox, b: &OrientedBox) -> Real {
    let (pa, ca) = cuboid(a);
    let (pb, cb) = cuboid(b);
    // Not parry's `query::distance`, which is wrong for cuboid pairs in 0.25.3 (see
    // `geometry::shape_distance`); cuboids always take the GJK path there, which cannot fail.
    crate::geometry::shape_distance(&pa, &ca, &pb, &cb).unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rotation;
    use crate::math::na::Translation3;

    fn extent(b: &OrientedBox) -> ([Real; 3], [Real; 3]) {
        let c = b.pose.translation.vector;
        let h = b.half_extents;
        (
            [c.x - h.x, c.y - h.y, c.z - h.z],
            [c.x + h.x, c.y + h.y, c.z + h.z],
        )
    }

    fn assert_close(a: [Real; 3], b: [Real; 3]) {
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-12, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn parts_sit_where_the_spec_puts_them() {
        let g = GripperGeometry::default();
        let [left, right, palm] = g.parts(0.06);
        let (lo, hi) = extent(&left);
        assert_close(lo, [-0.040, -0.011, -0.035]);
        assert_close(hi, [-0.030, 0.011, 0.010]);
        let (lo, hi) = extent(&right);
        assert_close(lo, [0.030, -0.011, -0.035]);
        assert_close(hi, [0.040, 0.011, 0.010]);
        // The palm does not move with the fingers: as wide as the fingers fully open.
        let (lo, hi) = extent(&palm);
        assert_close(lo, [-0.0525, -0.011, -0.055]);
        assert_close(hi, [0.0525, 0.011, -0.035]);
        let (lo, hi) = extent(&g.closing_region(0.06));
        assert_close(lo, [-0.030, -0.011, -0.035]);
        assert_close(hi, [0.030, 0.011, 0.010]);
        // Widths beyond the stroke are clamped.
        let (lo, _) = extent(&g.parts(1.0)[0]);
        assert!((lo[0] + 0.0525).abs() < 1e-12);
    }

    #[test]
    fn corners_follow_the_pose() {
        let g = GripperGeometry::default();
        let pose = Pose::from_parts(
            Translation3::new(0.1, 0.2, 0.3),
            Rotation::from_euler_angles(0.3, -0.2, 1.0),
        );
        for (local, world) in g.parts(0.05).iter().zip(g.parts_at(&pose, 0.05).iter()) {
            for (a, b) in local.corners().iter().zip(world.corners().iter()) {
                assert!((pose * a - b).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn classification_matches_the_box_distances() {
        let g = GripperGeometry::default();
        let w = 0.05;
        let eps = 0.005;
        let cases = [
            (Point::new(0.0, 0.0, 0.0), PointClass::Closing),
            (Point::new(0.024, 0.01, -0.03), PointClass::Closing),
            (Point::new(0.0, 0.0, 0.02), PointClass::Clear),
            (Point::new(0.0, 0.03, 0.0), PointClass::Clear),
            (
                Point::new(0.03, 0.0, 0.0),
                PointClass::Collision(GripperPart::RightFinger, 0.0),
            ),
            (
                Point::new(-0.030, 0.0, 0.013),
                PointClass::Collision(GripperPart::LeftFinger, 0.003),
            ),
            (
                Point::new(0.05, 0.0, -0.059),
                PointClass::Collision(GripperPart::Palm, 0.004),
            ),
        ];
        for (p, want) in cases {
            match (g.classify(w, eps, &p), want) {
                (PointClass::Collision(a, da), PointClass::Collision(b, db)) => {
                    assert_eq!(a, b, "{p:?}");
                    assert!((da - db).abs() < 1e-9, "{p:?}: {da} vs {db}");
                }
                (got, want) => assert_eq!(got, want, "{p:?}"),
            }
        }
    }

    #[test]
    fn the_bounding_ball_holds_every_corner() {
        let g = GripperGeometry::default();
        let (c, r) = g.bounding_ball(0.0);
        for w in [0.0, 0.03, g.max_width] {
            for part in g.parts(w) {
                for corner in part.corners() {
                    assert!((corner - c).norm() <= r + 1e-12);
                }
            }
        }
    }

    #[test]
    fn box_distance_agrees_with_separated_and_overlapping_boxes() {
        let h = Vector::new(0.01, 0.01, 0.01);
        let a = OrientedBox::new(Pose::identity(), h).unwrap();
        let b = OrientedBox::new(Pose::translation(0.05, 0.0, 0.0), h).unwrap();
        assert!((box_distance(&a, &b) - 0.03).abs() < 1e-9);
        let c = OrientedBox::new(Pose::translation(0.015, 0.0, 0.0), h).unwrap();
        assert_eq!(box_distance(&a, &c), 0.0);
    }
}

#[cfg(test)]
mod override_tests {
    use super::*;

    #[test]
    fn overrides_replace_only_the_fields_they_set() {
        let mut g = GripperGeometry::default();
        GripperOverrides {
            max_width: Some(0.14),
            mass: Some(1.5),
            ..GripperOverrides::default()
        }
        .apply(&mut g);
        assert_eq!(g.max_width, 0.14);
        assert_eq!(g.mass, 1.5);
        let d = GripperGeometry::default();
        assert_eq!(
            (g.finger_thickness, g.finger_depth, g.finger_length),
            (d.finger_thickness, d.finger_depth, d.finger_length)
        );
        assert_eq!(
            (g.finger_tip_z, g.palm_thickness),
            (d.finger_tip_z, d.palm_thickness)
        );
    }
}
