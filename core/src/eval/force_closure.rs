//! Two-finger force closure under Coulomb friction (DESIGN.md §7).
//!
//! Nguyen (1988), "Constructing force-closure grasps", IJRR 7(3): two point contacts with
//! friction coefficient μ form a force-closure grasp iff the segment joining them lies inside
//! both friction cones, i.e. the angle between each contact's inward normal and the direction to
//! the other contact is at most atan μ. GraspNet-1Billion (Fang et al., CVPR 2020) labels and
//! evaluates grasps with this test for μ ∈ {0.2, 0.4, …, 1.2} and calls the smallest μ that
//! holds the grasp's quality (lower is better).

use crate::eval::verdict::Contact;
use crate::math::{Point, Real, Vector};

/// The friction coefficients of GraspNet-1Billion's evaluation, ascending.
pub const FRICTION_LEVELS: [Real; 6] = [0.2, 0.4, 0.6, 0.8, 1.0, 1.2];

/// Contacts closer than this (m) define no line of action.
const MIN_SEPARATION: Real = 1e-6;

/// Slack (rad) on the cone test, so that exactly parallel faces computed in floating point pass
/// at every μ and a cone angle of exactly atan μ counts as inside.
const ANGLE_SLACK: Real = 1e-9;

/// Unsigned angle between two vectors, accurate near 0 and π (atan2 of |a×b| and a·b).
fn angle(a: &Vector, b: &Vector) -> Real {
    a.cross(b).norm().atan2(a.dot(b))
}

/// For each contact, the angle between its inward normal and the direction to the other contact;
/// `None` when the contacts coincide.
pub fn cone_angles(contacts: &[Contact; 2]) -> Option<[Real; 2]> {
    cone_angles_between(
        [contacts[0].point, contacts[1].point],
        [
            contacts[0].normal.into_inner(),
            contacts[1].normal.into_inner(),
        ],
    )
}

/// [`cone_angles`] of two contact points with their outward unit normals (each facing its pad),
/// for callers with their own contact type (the planner's scene filter).
pub fn cone_angles_between(points: [Point; 2], normals: [Vector; 2]) -> Option<[Real; 2]> {
    let d = points[1] - points[0];
    let len = d.norm();
    if len.is_nan() || len <= MIN_SEPARATION {
        return None;
    }
    let u = d / len;
    Some([angle(&-normals[0], &u), angle(&-normals[1], &-u)])
}

/// The smallest friction coefficient at which the pair is force closure: tan of the larger cone
/// angle; `None` when no finite μ suffices (a cone angle ≥ 90°) or the contacts coincide.
pub fn min_friction(contacts: &[Contact; 2]) -> Option<Real> {
    let [a, b] = cone_angles(contacts)?;
    let worst = a.max(b);
    (worst < std::f64::consts::FRAC_PI_2).then(|| worst.tan())
}

/// Whether the line through the contacts lies inside both friction cones of half-angle atan μ.
pub fn holds(contacts: &[Contact; 2], mu: Real) -> bool {
    if !(mu.is_finite() && mu >= 0.0) {
        return false;
    }
    let half_angle = mu.atan() + ANGLE_SLACK;
    cone_angles(contacts).is_some_and(|[a, b]| a <= half_angle && b <= half_angle)
}

/// The smallest μ of the ascending `levels` at which force closure holds.
pub fn quality(contacts: &[Contact; 2], levels: &[Real]) -> Option<Real> {
    levels.iter().copied().find(|&mu| holds(contacts, mu))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Point, Pose, Rotation, UnitVector};
    use crate::rng::SplitMix64;
    use proptest::prelude::*;

    fn contact(p: Point, n: Vector) -> Contact {
        Contact {
            point: p,
            normal: UnitVector::new_normalize(n),
            object: Some(1),
        }
    }

    /// Two contacts on the x axis at ±0.02 whose outward normals are tilted by `a0`, `a1` (rad)
    /// from ∓x towards +y.
    fn pair(a0: Real, a1: Real) -> [Contact; 2] {
        [
            contact(
                Point::new(-0.02, 0.0, 0.0),
                Vector::new(-a0.cos(), a0.sin(), 0.0),
            ),
            contact(
                Point::new(0.02, 0.0, 0.0),
                Vector::new(a1.cos(), a1.sin(), 0.0),
            ),
        ]
    }

    #[test]
    fn opposite_faces_hold_at_the_lowest_level() {
        let c = pair(0.0, 0.0);
        assert_eq!(quality(&c, &FRICTION_LEVELS), Some(0.2));
        assert!(min_friction(&c).unwrap() < 1e-12);
    }

    #[test]
    fn the_worse_cone_decides() {
        // tan 15° = 0.268: fails at 0.2, holds at 0.4.
        let c = pair(0.0, 15f64.to_radians());
        assert_eq!(quality(&c, &FRICTION_LEVELS), Some(0.4));
        assert!(!holds(&c, 0.2) && holds(&c, 0.4));
        // tan 50° = 1.19: only μ = 1.2 holds.
        let c = pair(50f64.to_radians(), 10f64.to_radians());
        assert_eq!(quality(&c, &FRICTION_LEVELS), Some(1.2));
        // tan 60° = 1.73: none does.
        let c = pair(60f64.to_radians(), 0.0);
        assert_eq!(quality(&c, &FRICTION_LEVELS), None);
    }

    #[test]
    fn normals_facing_away_never_hold() {
        // Outward normals pointing towards each other: the pads would pull, not push.
        let c = [
            contact(Point::new(-0.02, 0.0, 0.0), Vector::x()),
            contact(Point::new(0.02, 0.0, 0.0), -Vector::x()),
        ];
        assert_eq!(min_friction(&c), None);
        assert!(!holds(&c, 1e6));
    }

    #[test]
    fn coincident_contacts_define_no_grasp() {
        let p = Point::new(0.1, 0.0, 0.0);
        let c = [contact(p, -Vector::x()), contact(p, Vector::x())];
        assert_eq!(cone_angles(&c), None);
        assert_eq!(quality(&c, &FRICTION_LEVELS), None);
    }

    proptest! {
        /// Oracle: the cone test equals the brute-force check that the unit line direction is
        /// within atan μ of each inward normal by the dot product; it is invariant under rigid
        /// motions and under swapping the contacts, and monotone in μ.
        #[test]
        fn cone_test_matches_dot_products(seed in any::<u64>()) {
            let mut rng = SplitMix64::new(seed);
            let c = [
                contact(Point::from(rng.unit_vector() * 0.05), rng.unit_vector()),
                contact(Point::from(rng.unit_vector() * 0.05), rng.unit_vector()),
            ];
            let u = (c[1].point - c[0].point).normalize();
            for mu in FRICTION_LEVELS {
                let cos = mu.atan().cos();
                let d0 = (-c[0].normal.into_inner()).dot(&u);
                let d1 = (-c[1].normal.into_inner()).dot(&-u);
                let margin = (d0 - cos).abs().min((d1 - cos).abs());
                if margin > 1e-9 {
                    prop_assert_eq!(holds(&c, mu), d0 >= cos && d1 >= cos);
                }
            }
            let motion = Pose::from_parts(
                (rng.unit_vector() * 0.3).into(),
                Rotation::from_scaled_axis(rng.unit_vector() * rng.range(0.0, 3.0)),
            );
            let moved = c.map(|k| Contact {
                point: motion * k.point,
                normal: motion.rotation * k.normal,
                ..k
            });
            let swapped = [c[1], c[0]];
            let q = quality(&c, &FRICTION_LEVELS);
            prop_assert_eq!(q, quality(&moved, &FRICTION_LEVELS));
            prop_assert_eq!(q, quality(&swapped, &FRICTION_LEVELS));
            if let Some(q) = q {
                prop_assert!(FRICTION_LEVELS.iter().filter(|&&m| m >= q).all(|&m| holds(&c, m)));
            }
        }
    }
}
