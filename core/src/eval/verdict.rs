//! What the evaluator says about one grasp (DESIGN.md §7, `/evaluate`'s `verdicts`), and the knobs
//! shared by the shape and the cloud variants of the closing simulation.

use crate::error::{Error, Result};
use crate::eval::force_closure::{self, FRICTION_LEVELS};
use crate::math::{Point, Real, UnitVector};
use crate::scene::{Label, Obstacle};

/// Configuration of the closing simulation and of the success criterion.
/// The largest friction coefficient a success may be asked to hold at, in (0, this].
pub const MAX_FRICTION_THRESHOLD: Real = 10.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalConfig {
    /// Distance each finger advances per closing step (m): DESIGN.md §7 and the paper's §3.1
    /// ("a fixed step size (1 mm)").
    pub step: Real,
    /// A grasp succeeds when force closure holds at this friction coefficient
    /// (DESIGN.md §7: success is force closure at μ ≤ 0.8 by default).
    pub friction_threshold: Real,
    /// Spacing (m) of the grid of rays cast from a locked pad to find the patch it touches.
    /// 1 mm resolves the pad (22 × 45 mm) into 23 × 46 rays, as fine as a 1 mm cloud.
    pub patch_spacing: Real,
    /// The surface within this depth (m), along the closing axis, of the first point a pad
    /// reaches is its contact patch (both variants): one step, the resolution of the simulation.
    /// A flat face gives its whole overlap with the pad, a curved one a cap around the tangent
    /// point, an edge a strip of each face that meets there.
    pub contact_band: Real,
    /// The fingers start at the grasp's width plus this margin (m), at most the gripper's
    /// opening: GraspNet-1Billion's evaluation places the gripper at the predicted width, so a
    /// width narrower than the object is a collision and neighbours beyond the opening do not
    /// count. A margin of at least the gripper's opening starts fully open (the paper's §3.1).
    pub opening_margin: Real,
}

impl Default for EvalConfig {
    fn default() -> Self {
        Self {
            step: 0.001,
            friction_threshold: 0.8,
            patch_spacing: 0.001,
            contact_band: 0.001,
            opening_margin: 0.01,
        }
    }
}

impl EvalConfig {
    /// The pad separation the closing starts from for a grasp of `width`.
    pub fn opening(&self, width: Real, max_width: Real) -> Real {
        let width = if width.is_finite() {
            width.max(0.0)
        } else {
            max_width
        };
        (width + self.opening_margin).min(max_width)
    }

    pub fn validate(&self) -> Result<()> {
        // (name, value, lower bound exclusive, upper bound inclusive)
        let fields = [
            ("step", self.step, 1e-5, 0.01),
            (
                "friction_threshold",
                self.friction_threshold,
                0.0,
                MAX_FRICTION_THRESHOLD,
            ),
            ("patch_spacing", self.patch_spacing, 1e-4, 0.02),
            ("contact_band", self.contact_band, 0.0, 0.02),
        ];
        for (name, value, lo, hi) in fields {
            if !(value.is_finite() && value > lo && value <= hi) {
                return Err(Error::invalid(
                    format!("eval.{name}"),
                    format!("must be in ({lo}, {hi}], got {value}"),
                ));
            }
        }
        if !(self.opening_margin.is_finite() && (0.0..=1.0).contains(&self.opening_margin)) {
            return Err(Error::invalid(
                "eval.opening_margin",
                format!("must be in [0, 1], got {}", self.opening_margin),
            ));
        }
        Ok(())
    }
}

/// Where a pad touches the object, in the frame of the grasp and the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub point: Point,
    /// Outward unit surface normal of the object at `point` (it faces the pad); force closure
    /// uses the inward normal −`normal`.
    pub normal: UnitVector,
    /// The object touched (`None` for an unlabeled cloud).
    pub object: Option<Label>,
}

crate::named_enum! {
    /// Why a grasp failed, or `Ok`. [`VerdictReason::as_str`] gives the API's `reason` strings.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub enum VerdictReason: "verdict reason" {
        Ok = "ok",
        /// The opened gripper, or a finger while closing, intersects the table or an object other
        /// than the one it closes on (touching counts).
        Collision = "collision",
        /// A finger met the other pad without touching anything.
        NoContact = "no_contact",
        /// The two pads stopped on two different objects.
        DifferentObjects = "different_objects",
        /// The pads touch one object, but force closure fails at the success threshold.
        NoForceClosure = "no_force_closure",
    }
}

/// The result of the closing simulation, before force closure is tested.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClosingOutcome {
    /// What was hit, when known (an unlabeled cloud point is `None`).
    Collision(Option<Obstacle>),
    NoContact,
    /// Left pad (x = −w/2 side), right pad.
    DifferentObjects([Contact; 2]),
    /// Both pads on one object; `width` is the pad separation when both stopped.
    Closed {
        contacts: [Contact; 2],
        width: Real,
    },
}

/// The evaluator's judgement of one grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    pub success: bool,
    pub reason: VerdictReason,
    /// The smallest μ of [`FRICTION_LEVELS`] at which force closure holds (GraspNet-1Billion's
    /// grasp quality); `None` when it holds at none or the pads did not close on one object.
    pub quality_mu: Option<Real>,
    /// The exact friction coefficient force closure needs (tan of the larger cone angle).
    pub min_mu: Option<Real>,
    /// Left pad, right pad (also reported for `DifferentObjects`).
    pub contacts: Option<[Contact; 2]>,
    /// The object grasped, when both pads touch the same labeled object.
    pub object: Option<Label>,
    /// Pad separation when both pads stopped (m).
    pub closed_width: Option<Real>,
    /// What the gripper hit, for `Collision`.
    pub collided_with: Option<Obstacle>,
}

impl Verdict {
    fn failure(reason: VerdictReason) -> Self {
        Self {
            success: false,
            reason,
            quality_mu: None,
            min_mu: None,
            contacts: None,
            object: None,
            closed_width: None,
            collided_with: None,
        }
    }

    /// Applies the force-closure test (Nguyen 1988) to a closing outcome: success iff both pads
    /// closed on one object and force closure holds at `config.friction_threshold`.
    pub fn from_closing(outcome: ClosingOutcome, config: &EvalConfig) -> Self {
        match outcome {
            ClosingOutcome::Collision(hit) => Self {
                collided_with: hit,
                ..Self::failure(VerdictReason::Collision)
            },
            ClosingOutcome::NoContact => Self::failure(VerdictReason::NoContact),
            ClosingOutcome::DifferentObjects(contacts) => Self {
                contacts: Some(contacts),
                ..Self::failure(VerdictReason::DifferentObjects)
            },
            ClosingOutcome::Closed { contacts, width } => {
                let holds = force_closure::holds(&contacts, config.friction_threshold);
                Self {
                    success: holds,
                    reason: if holds {
                        VerdictReason::Ok
                    } else {
                        VerdictReason::NoForceClosure
                    },
                    quality_mu: force_closure::quality(&contacts, &FRICTION_LEVELS),
                    min_mu: force_closure::min_friction(&contacts),
                    contacts: Some(contacts),
                    object: contacts[0].object,
                    closed_width: Some(width),
                    collided_with: None,
                }
            }
        }
    }

    /// Whether the pads closed on one object and force closure holds at `mu` (the per-μ
    /// success of GraspNet's AP).
    pub fn succeeds_at(&self, mu: Real) -> bool {
        matches!(
            self.reason,
            VerdictReason::Ok | VerdictReason::NoForceClosure
        ) && self.contacts.is_some_and(|c| force_closure::holds(&c, mu))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;

    fn contact(x: Real, n: Vector) -> Contact {
        Contact {
            point: Point::new(x, 0.0, 0.0),
            normal: UnitVector::new_normalize(n),
            object: Some(3),
        }
    }

    #[test]
    fn reasons_have_distinct_api_names() {
        let mut names: Vec<&str> = VerdictReason::ALL.iter().map(|r| r.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), VerdictReason::ALL.len());
    }

    #[test]
    fn threshold_decides_success() {
        // Normals tilted by 40°: force closure needs μ ≥ tan 40° = 0.839.
        let t = 40f64.to_radians();
        let contacts = [
            contact(-0.02, Vector::new(-t.cos(), t.sin(), 0.0)),
            contact(0.02, Vector::new(1.0, 0.0, 0.0)),
        ];
        let outcome = ClosingOutcome::Closed {
            contacts,
            width: 0.04,
        };
        let strict = Verdict::from_closing(outcome, &EvalConfig::default());
        assert_eq!(strict.reason, VerdictReason::NoForceClosure);
        assert_eq!(strict.quality_mu, Some(1.0));
        assert!((strict.min_mu.unwrap() - t.tan()).abs() < 1e-9);
        assert!(!strict.succeeds_at(0.8) && strict.succeeds_at(1.0));
        let lenient = EvalConfig {
            friction_threshold: 0.9,
            ..EvalConfig::default()
        };
        let v = Verdict::from_closing(outcome, &lenient);
        assert!(v.success && v.object == Some(3));
    }

    #[test]
    fn config_validation_names_the_field() {
        let bad = EvalConfig {
            step: 0.0,
            ..EvalConfig::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("eval.step")
        );
        assert!(EvalConfig::default().validate().is_ok());
    }
}
