//! The scene constraints of eq. 2.12 (DESIGN.md §4 stage 10) and the stability term of the score.
//!
//! C_scene(g) = 1 iff d(g, O) > ε and n·s > 0: the gripper keeps a clearance ε from every
//! obstacle O (the observed points outside the closing region, the table plane and the declared
//! boxes), and each pad touches a surface whose normal n faces it. Here s is the direction from a
//! contact towards the pad touching it (+x for the right pad at x = +w/2, −x for the left), so
//! n·s > 0 is the paper's "angle between closing direction and normal below 90°". An antipodal
//! check follows: both contact normals inside the friction cone of half-angle atan μ.
//!
//! Checks run cheapest first and the first failure is the candidate's [`RejectReason`]:
//! table, obstacles, the palm in unobserved space (hidden; or inside a registered model, where
//! that model casts the shadow: [`crate::constraints::known`]), a cloud point within ε of the
//! palm behind its face (cloud collision), no contact, too wide, any other point within ε of a
//! part (cloud collision), contact normal, antipodal.

use crate::cloud::index::Neighbor;
use crate::eval::first_contact::{nearest_line_of_action, within_normal_radius};
use crate::eval::force_closure;
use crate::geometry::{OrientedBox, Plane};
use crate::grasp::Grasp;
use crate::gripper::{GripperGeometry, PointClass, box_distance, grow_run};
use crate::math::{Point, Pose, Real, UnitVector, Vector};
use crate::report::{RejectReason, Rejections};
use crate::view::SceneView;
use rayon::prelude::*;

/// Weights of the stability term; they sum to 1 so that the quality stays in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualityWeights {
    pub friction_margin: Real,
    pub support: Real,
    pub centering: Real,
}

impl Default for QualityWeights {
    /// The friction-cone margin dominates (it is what force closure depends on); support and
    /// centering break ties between grasps that are equally antipodal.
    fn default() -> Self {
        Self {
            friction_margin: 0.5,
            support: 0.3,
            centering: 0.2,
        }
    }
}

/// Default of [`SceneConfig::hidden_depth`]: every unobserved point behind a surface counts as
/// occupied. Thickness priors of 5 and 8 cm returned 1–2 more grasps per scene on the validation
/// set at the same precision@10, with the palm colliding 2–5× as often on occluded scenes
/// (docs/BENCHMARKS.md), so the default stays the strict rule.
pub const HIDDEN_DEPTH: Real = Real::INFINITY;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneConfig {
    /// ε of eq. 2.12 (m): the request's `clearance`, default 0.005.
    pub clearance: Real,
    /// Friction coefficient μ of each contact's normal test against its pad's axis: the friction
    /// cone's half-angle is atan μ. 0.5 is the middle of GraspNet-1Billion's μ range (0.2 to 1.2).
    pub friction: Real,
    /// Largest μ force closure may need on the line between the two contacts (the evaluator's
    /// test, Nguyen 1988): the evaluator's success threshold, 0.8. A margin below it (0.6)
    /// returned fewer grasps at the same precision@10 on the validation set (docs/BENCHMARKS.md).
    pub line_friction: Real,
    /// Fewest observed points in the closing region for the grasp to hold anything.
    pub min_closing_points: usize,
    /// Points within this distance (m) of the outermost closing point along x are what a pad
    /// touches: about one voxel of the dense cloud, so a pad's patch is one layer of points.
    pub contact_band: Real,
    /// How deep (m) behind an observed surface unobserved space counts as occupied for the palm
    /// ([`crate::constraints::visibility::VisibilityMap::is_hidden`]): a thickness prior of the objects a two-finger gripper
    /// holds.
    pub hidden_depth: Real,
    pub weights: QualityWeights,
}

impl SceneConfig {
    /// The clearance kept from the table plane: at most [`TABLE_CLEARANCE`], since the plane is
    /// fitted to thousands of points and known far better than any one observed point.
    pub fn table_clearance(&self) -> Real {
        self.clearance.min(TABLE_CLEARANCE)
    }
}

/// The table's clearance (m): the fitted plane is within 0.1° and 0.6 mm of the true one on the
/// benchmark's renders (docs/BENCHMARKS.md) and within 0.03° and 0.1 mm at the grasps on the
/// shipped example, so 2 mm keeps the fingers off it with a margin, where the observed points'
/// 5 mm kept the gripper off most low objects (cans on their side, utensils, lids).
pub const TABLE_CLEARANCE: Real = 0.002;

impl Default for SceneConfig {
    fn default() -> Self {
        Self {
            clearance: 0.005,
            friction: 0.5,
            line_friction: 0.8,
            min_closing_points: 3,
            contact_band: 0.003,
            hidden_depth: HIDDEN_DEPTH,
            weights: QualityWeights::default(),
        }
    }
}

/// What a pad touches, in the cloud frame: the first point it reaches nearest the line of action
/// ([`crate::eval::first_contact`], the evaluator's rule) and the surface normal there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub point: Point,
    /// Mean unit normal of the patch's points within
    /// [`crate::eval::first_contact::NORMAL_RADIUS`] of `point` (on the pad), facing the pad.
    pub normal: UnitVector,
    /// Angle (rad) between the inward normal and the line to the other pad's contact: what the
    /// friction cone must hold.
    pub cone_angle: Real,
    /// Observed points in the patch.
    pub points: usize,
    /// False when the contact surface faces away from the camera: the normal is then the assumed
    /// one (the pad axis) and only the silhouette edge of the object was observed there.
    pub observed: bool,
}

/// A candidate that satisfies eq. 2.12.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accepted {
    pub grasp: Grasp,
    /// The friction coefficient force closure needs on the line between the two contacts
    /// (Nguyen 1988: tan of the larger cone angle), as the evaluator measures it; a contact held
    /// at the silhouette counts with its assumed normal.
    pub friction: Real,
    /// Stability term in [0, 1] (see [`check_near`]).
    pub quality: Real,
    /// The ranking score: the candidate's own score times `quality`, in [0, 1].
    pub score: Real,
    /// Left pad (x = −w/2), right pad (x = +w/2).
    pub contacts: [Contact; 2],
    /// x (TCP frame) of the outermost observed points between the pads, left and right.
    pub span: (Real, Real),
}

/// Checks one grasp as [`filter`] does (lifted off the table where that clears it); queries the
/// index for the points around the gripper.
pub fn check(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    grasp: &Grasp,
) -> Result<Accepted, RejectReason> {
    let grasp = lift_off_table(view, gripper, config, grasp).unwrap_or(*grasp);
    check_queried(view, gripper, config, &grasp)
}

/// [`check_near`] on the points the index holds around the gripper at `grasp`.
fn check_queried(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    grasp: &Grasp,
) -> Result<Accepted, RejectReason> {
    let (center, radius) = gripper.bounding_ball(config.clearance);
    let neighbors = view.index().within(&(grasp.pose * center), radius);
    check_near(view, gripper, config, grasp, &neighbors)
}

/// Checks every candidate, counts the rejected ones by reason and returns the accepted ones in
/// the order of the input.
pub fn filter(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    candidates: &[Grasp],
    rejections: &mut Rejections,
) -> Vec<Accepted> {
    verdicts(view, gripper, config, candidates)
        .into_iter()
        .filter_map(|verdict| match verdict {
            Ok(a) => Some(a),
            Err(reason) => {
                rejections.add(reason);
                None
            }
        })
        .collect()
}

/// [`filter`]'s verdict for each candidate, in the order of the input (for callers that need to
/// know which candidate failed, e.g. `/plan`'s `return_rejected`).
pub fn verdicts(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    candidates: &[Grasp],
) -> Vec<Result<Accepted, RejectReason>> {
    // Chunks of consecutive candidates in parallel, each with its own neighbor cache; the
    // verdict of a candidate does not depend on the cache, so the result is the same at any
    // thread count.
    candidates
        .par_chunks(VERDICT_CHUNK)
        .flat_map_iter(|chunk| chunk_verdicts(view, gripper, config, chunk))
        .collect()
}

/// Candidates per parallel task of [`verdicts`]: enough that a task amortizes its neighbor
/// queries over one contact's rotations and depths (5 spins of the network's hands, up to 8 × 4
/// of the geometric planner's), few enough to balance two to a few tens of threads.
const VERDICT_CHUNK: usize = 64;

fn chunk_verdicts(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    candidates: &[Grasp],
) -> Vec<Result<Accepted, RejectReason>> {
    let (center, radius) = gripper.bounding_ball(config.clearance);
    // Consecutive candidates (one contact's rotations and depths) lie close together: one query
    // of a slightly larger ball serves every candidate whose own ball it contains.
    let reach = radius + CACHE_SLACK;
    let mut cache: Option<(Point, Vec<Neighbor>)> = None;
    let mut out = Vec::with_capacity(candidates.len());
    for grasp in candidates {
        let lifted = lift_off_table(view, gripper, config, grasp);
        let grasp = lifted.as_ref().unwrap_or(grasp);
        let verdict = clear_of_table_and_obstacles(view, gripper, config, grasp).and_then(|()| {
            let c = grasp.pose * center;
            let fresh = match &cache {
                Some((cached, _)) => (c - cached).norm() > CACHE_SLACK,
                None => true,
            };
            if fresh {
                cache = Some((c, view.index().within(&c, reach)));
            }
            let neighbors = cache.as_ref().map_or(&[][..], |(_, n)| n.as_slice());
            check_points(view, gripper, config, grasp, neighbors)
        });
        out.push(verdict);
    }
    out
}

/// A candidate whose fingers reach into the table's clearance, moved back along its approach
/// until they clear it, when that takes at most [`MAX_LIFT`] (the contact then sits nearer the
/// finger tips, still on the pads: the checks that follow verify it). `None` when the candidate
/// already clears the table or cannot be lifted clear. Low objects (cans on their side,
/// utensils, lids) are held near the table, where a depth chosen for the object alone puts the
/// finger tips into it.
fn lift_off_table(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    grasp: &Grasp,
) -> Option<Grasp> {
    let table = view.table.as_ref()?;
    let lowest = lowest_corner(table, &gripper.parts_at(&grasp.pose, grasp.width));
    let clearance = config.table_clearance();
    if lowest > clearance {
        return None;
    }
    // Backing off along −approach raises every point by −approach·n per metre.
    let rise = -grasp.approach().dot(&table.normal);
    if rise < MIN_LIFT_RISE {
        return None;
    }
    let back = (clearance - lowest + LIFT_SLACK) / rise;
    (back <= MAX_LIFT).then(|| Grasp {
        pose: Pose::from_parts(
            (grasp.pose.translation.vector - grasp.approach() * back).into(),
            grasp.pose.rotation,
        ),
        ..*grasp
    })
}

/// The height above `table` of the lowest corner of the gripper's `parts`.
fn lowest_corner(table: &Plane, parts: &[OrientedBox; 3]) -> Real {
    parts
        .iter()
        .flat_map(|b| b.corners())
        .map(|c| table.signed_distance(&c))
        .fold(Real::INFINITY, Real::min)
}

/// Farthest (m) a candidate is moved back to clear the table: 1.5 cm keeps a contact seated
/// 3 cm behind the finger tips (the deepest of the geometric planner's depths) on the pads.
const MAX_LIFT: Real = 0.015;

/// Approaches more horizontal than this (the cosine with the table's normal) gain too little
/// height per metre backed off to be lifted.
const MIN_LIFT_RISE: Real = 0.3;

/// Height (m) left above the clearance after a lift, so rounding does not fail it again.
const LIFT_SLACK: Real = 2e-4;

/// How far (m) a candidate's query ball may sit from the cached one in [`filter`].
const CACHE_SLACK: Real = 0.015;

/// Checks one grasp against the given neighborhood, which must hold every cloud point within the
/// gripper's [`GripperGeometry::bounding_ball`] grown by ε (points beyond it are ignored anyway).
///
/// Quality (in [0, 1]) = w_f·margin + w_s·support + w_c·centering, with
/// - margin = 1 − max(θ_left, θ_right) / atan μ, θ the angle of a contact normal to its pad axis;
/// - support = min over the pads of min(1, z extent of the pad's patch / (finger length / 2)):
///   a contact that runs along the finger resists torques about the closing axis's normal;
/// - centering = 1 − |x of the contacts' midpoint| / (w / 2): the fingers close symmetrically, so
///   an off-center object is pushed before it is held.
pub fn check_near(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    grasp: &Grasp,
    neighbors: &[Neighbor],
) -> Result<Accepted, RejectReason> {
    clear_of_table_and_obstacles(view, gripper, config, grasp)?;
    check_points(view, gripper, config, grasp, neighbors)
}

/// Checks (b) and (c): every part corner more than ε above the table, every part more than ε
/// from every declared box.
fn clear_of_table_and_obstacles(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    grasp: &Grasp,
) -> Result<(), RejectReason> {
    let eps = config.clearance;
    let parts = gripper.parts_at(&grasp.pose, grasp.width);
    if let Some(table) = &view.table
        && lowest_corner(table, &parts) <= config.table_clearance()
    {
        return Err(RejectReason::CollisionTable);
    }
    if view.obstacles.iter().any(|o| near_box(&parts, o, eps)) {
        return Err(RejectReason::CollisionObstacle);
    }
    if let Some(visibility) = view.visibility {
        for q in palm_samples(&parts[2]) {
            let Some(surface) = visibility.occluder(&q, eps, config.hidden_depth) else {
                continue;
            };
            match view.known {
                // Hidden behind the registered object: the model says whether q is inside it.
                Some(known) if known.is_surface(&surface) => {
                    if known.distance(&q) <= eps {
                        return Err(RejectReason::CollisionModel);
                    }
                }
                _ => return Err(RejectReason::CollisionHidden),
            }
        }
    }
    Ok(())
}

/// The checks on the observed points: (a), (d), (e), (f), (g) and the quality.
fn check_points(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    grasp: &Grasp,
    neighbors: &[Neighbor],
) -> Result<Accepted, RejectReason> {
    let accepted = check_observed_points(view, gripper, config, grasp, neighbors)?;
    let hidden = accepted.contacts.map(|c| !c.observed);
    if hidden == [false, false] {
        return Ok(accepted);
    }
    // The far side of a curved object bulges past its silhouette where the camera cannot see it
    // (a cylinder seen at an angle is widest behind its visible outline), so each finger on a
    // hidden side opens by a further HIDDEN_SIDE_MARGIN, and the widened grasp must pass again.
    let opened = [-1.0, 1.0]
        .iter()
        .zip(hidden)
        .filter(|(_, h)| *h)
        .map(|(side, _)| *side)
        .collect::<Vec<Real>>();
    let width = grasp.width + HIDDEN_SIDE_MARGIN * opened.len() as Real;
    if width > gripper.max_width {
        return Err(RejectReason::TooWide);
    }
    let side: Real = opened.iter().sum();
    let shift = grasp.pose.rotation * Vector::x() * (side * 0.5 * HIDDEN_SIDE_MARGIN);
    let widened = Grasp {
        pose: Pose::from_parts(
            (grasp.pose.translation.vector + shift).into(),
            grasp.pose.rotation,
        ),
        width,
        ..*grasp
    };
    // Widened, a tilted gripper's finger reaches lower: the table and boxes are checked again.
    clear_of_table_and_obstacles(view, gripper, config, &widened)?;
    check_observed_points(view, gripper, config, &widened, neighbors)
}

/// Whether a pad whose observed patch fails the contact tests may be touching a surface the
/// camera cannot see. A single view shows no surface whose outward normal (for a pad contact: the
/// pad axis) points away from the camera, such as the far side of a box seen from above at an
/// angle; the pad's patch is then the silhouette edge of a visible face, whose normals say nothing
/// about the contact. That holds when
/// - the pad axis points away from the viewpoint,
/// - the patch normals are about perpendicular to the pad axis (|cos| ≤ SILHOUETTE_MAX_COS): the
///   edge of a face that runs along the closing axis; normals turned towards the other pad mean
///   the pad sits inside the object under an observed face, and normals turned towards the pad
///   are an observed (and failed) contact,
/// - the closing axis is near perpendicular to the line of sight: a convex section of radius r
///   seen φ off that perpendicular hides up to r(1 − cos φ) past its outline (≤ 5.4 mm for
///   r = 4 cm at φ = 30°, inside HIDDEN_SIDE_MARGIN).
fn is_silhouette(view: &SceneView, point: &Point, pad_axis: &Vector, facing: Real) -> bool {
    let to_camera = view.viewpoint - point;
    let sight_cos = pad_axis.dot(&to_camera) / to_camera.norm().max(1e-12);
    sight_cos < 0.0 && sight_cos > -HIDDEN_MAX_SIGHT_COS && facing.abs() <= SILHOUETTE_MAX_COS
}

/// Largest |cos| between a silhouette patch's normal and the pad axis (~70° to 110°).
const SILHOUETTE_MAX_COS: Real = 0.35;

/// Extra opening (m) on the side of a pad whose contact surface the camera cannot see.
const HIDDEN_SIDE_MARGIN: Real = 0.01;

/// Largest |cos| between a hidden pad's axis and the line of sight: sin 30°.
const HIDDEN_MAX_SIGHT_COS: Real = 0.5;

/// Refines an accepted grasp on the observed points, as a self-centring gripper closing on them
/// would settle: the closing axis turned towards the contact normals (the bisector of the two
/// inward normals, or the one observed normal; at most [`MAX_ALIGNMENT`]), the TCP centred
/// between the contacts along that axis, and the width cut to the observed span plus
/// [`WIDTH_MARGIN`] per side. Each step is checked again with every test of eq. 2.12 on a fresh
/// neighborhood; the refined grasp replaces the original only if it passes and needs no more
/// friction. A loose width lets the opened fingers reach neighbours and hides how wide the
/// object is; an axis a few degrees off the normals is the commonest force-closure failure.
/// It costs two neighborhood queries and checks, so the planner runs it on the grasps it is
/// about to return, in rank order, not on every accepted candidate.
///
/// `known_axis`: the closing axis a registered part's faces ask for
/// ([`crate::task::PartGeometry::face_axis`]). The pads then turn onto it instead of the observed
/// normals, which on a part a centimetre or two across blend its faces (a lever's top face with
/// its front), and the turn is kept whenever it passes: the friction the observed normals
/// suggest is what it corrects.
pub fn refine(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    original: Accepted,
    known_axis: Option<UnitVector>,
) -> Accepted {
    let check = |grasp: &Grasp| check_queried(view, gripper, config, grasp).ok();
    let turned = |pose| {
        check(&Grasp {
            pose,
            ..original.grasp
        })
    };
    let settled = match known_axis {
        Some(axis) => turn_onto(&original.grasp.pose, &axis, MAX_KNOWN_ALIGNMENT).and_then(turned),
        None => aligned_pose(&original)
            .and_then(turned)
            .filter(|a| a.friction <= original.friction),
    }
    .unwrap_or(original);
    let (lo, hi) = settled.span;
    let pose = settled.grasp.pose;
    let shift = pose.rotation * Vector::x() * (0.5 * (lo + hi));
    let tight = Grasp {
        pose: Pose::from_parts((pose.translation.vector + shift).into(), pose.rotation),
        width: (hi - lo + 2.0 * WIDTH_MARGIN).min(gripper.max_width),
        ..settled.grasp
    };
    match check(&tight) {
        Some(a) if a.friction <= settled.friction + FRICTION_TOLERANCE => a,
        _ => settled,
    }
}

/// The pose with its closing axis turned (about the TCP, by the smallest rotation) onto the
/// direction the contact normals ask for; `None` when it is already there or the normals
/// disagree by more than [`MAX_ALIGNMENT`].
fn aligned_pose(accepted: &Accepted) -> Option<Pose> {
    let [left, right] = accepted.contacts;
    // Inward normals: the left contact's points along +x, the right's along −x.
    let wanted = match (left.observed, right.observed) {
        (true, true) => -left.normal.into_inner() + right.normal.into_inner(),
        (true, false) => -left.normal.into_inner(),
        (false, true) => right.normal.into_inner(),
        (false, false) => return None,
    };
    let wanted = UnitVector::try_new(wanted, 1e-9)?;
    turn_onto(&accepted.grasp.pose, &wanted, MAX_ALIGNMENT)
}

/// `pose` with its closing axis turned onto `wanted` (either sign: T ≡ T·Rz(π)) by the smallest
/// rotation about the TCP; `None` when the turn is below [`MIN_ALIGNMENT`] or above `max`.
fn turn_onto(pose: &Pose, wanted: &UnitVector, max: Real) -> Option<Pose> {
    let axis = pose.rotation * Vector::x();
    let target = if axis.dot(wanted) < 0.0 {
        -wanted.into_inner()
    } else {
        wanted.into_inner()
    };
    let turn = crate::math::Rotation::rotation_between(&axis, &target)?;
    let angle = turn.angle();
    if !(MIN_ALIGNMENT..=max).contains(&angle) {
        return None;
    }
    Some(Pose::from_parts(pose.translation, turn * pose.rotation))
}

/// Largest turn (rad) of the closing axis towards the normals: 15°, beyond which the normals are
/// more likely noise or a second surface than the face the pads hold.
const MAX_ALIGNMENT: Real = 0.261_799_39;

/// Largest turn (rad) onto a registered part's face: 25°, within the task filter's 30° of the
/// required direction, so the hands that eq. 2.13 admits can all be turned flat on the part.
const MAX_KNOWN_ALIGNMENT: Real = 0.436_332_31;

/// Turns below this (rad, 0.5°) are not worth another check.
const MIN_ALIGNMENT: Real = 0.008_726_65;

/// Free space (m) left between each pad and the observed surface it closes on: the evaluator
/// opens another `EvalConfig::opening_margin` beyond it, and a 3 mm voxel's noise fits inside.
pub const WIDTH_MARGIN: Real = 0.004;

/// A tightened grasp may need this much more friction (tan of the angle) than the loose one:
/// re-centring moves the contacts by at most a voxel.
const FRICTION_TOLERANCE: Real = 0.02;

/// The observed points of one grasp's neighborhood that the open gripper's parts meet.
struct ClosingRegion {
    /// Points between the pads (grasp frame) with their cloud index.
    closing: Vec<(Point, usize)>,
    /// x of every point inside the fingers' footprint (grasp frame), ascending.
    footprint_x: Vec<Real>,
    /// A point beside or under a finger: a collision unless the object runs past the pads (then
    /// the grasp is too wide, which [`width_run`] reports first).
    finger_side_collision: bool,
    /// The grasp frame's axes in the cloud frame (the rotation's columns).
    axes: [Vector; 3],
}

/// Checks (a), (d), (e), (f), (g) on the observed points and the stability term: the closing
/// region, the run of points the fingers must span, each pad's contact, the quality.
fn check_observed_points(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    grasp: &Grasp,
    neighbors: &[Neighbor],
) -> Result<Accepted, RejectReason> {
    let width = gripper.clamp_width(grasp.width);
    let region = closing_region(view, gripper, config, grasp, width, neighbors)?;
    let (x_min, x_max) = width_run(gripper, config, &region)?;
    let pad_axis = region.axes[0];
    let (mut left, left_len) = pad_contact(view, config, &region, -pad_axis, x_min)?;
    let (mut right, right_len) = pad_contact(view, config, &region, pad_axis, x_max)?;
    // (g) on the line between the contacts, which is what force closure tests (Nguyen 1988):
    // a pad axis inside both cones says nothing when the contacts are offset along the pads.
    let [cone_left, cone_right] = force_closure::cone_angles_between(
        [left.point, right.point],
        [left.normal.into_inner(), right.normal.into_inner()],
    )
    .unwrap_or([std::f64::consts::FRAC_PI_2; 2]);
    left.cone_angle = cone_left;
    right.cone_angle = cone_right;
    let cone_limit = config.line_friction.max(0.0).atan();
    if cone_left.max(cone_right) > cone_limit {
        return Err(RejectReason::NotAntipodal);
    }
    let friction = cone_left.max(cone_right).tan();
    let quality = stability(
        gripper,
        config,
        [&left, &right],
        [left_len, right_len],
        0.5 * (x_min + x_max),
        width,
    );
    Ok(Accepted {
        grasp: *grasp,
        friction,
        quality,
        score: (grasp.score.clamp(0.0, 1.0) * quality).clamp(0.0, 1.0),
        contacts: [left, right],
        span: (x_min, x_max),
    })
}

/// Sorts the neighbors into the closing region, the fingers' footprint and the finger-side
/// collisions of the gripper opened to `width`; a point within ε behind the palm face is a
/// cloud collision at once.
fn closing_region(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &SceneConfig,
    grasp: &Grasp,
    width: Real,
    neighbors: &[Neighbor],
) -> Result<ClosingRegion, RejectReason> {
    let eps = config.clearance;
    // Local coordinates through the transposed rotation, rejecting by |y| first: every part and
    // the closing region lie within the finger depth in y, so most neighbors cost one dot product.
    let rot = grasp.pose.rotation.to_rotation_matrix();
    let axes = [
        rot.matrix().column(0).into_owned(),
        rot.matrix().column(1).into_owned(),
        rot.matrix().column(2).into_owned(),
    ];
    let origin = grasp.pose.translation.vector;
    let y_reach = 0.5 * gripper.finger_depth + eps;
    let points = view.points();
    let open = gripper.opened(width);
    let palm_face = gripper.palm_face_z();
    let mut region = ClosingRegion {
        closing: Vec::new(),
        footprint_x: Vec::new(),
        finger_side_collision: false,
        axes,
    };
    for n in neighbors {
        let d = points[n.index].coords - origin;
        let y = axes[1].dot(&d);
        if y.abs() > y_reach {
            continue;
        }
        let local = Point::new(axes[0].dot(&d), y, axes[2].dot(&d));
        let in_footprint = open.in_footprint(&local);
        match open.classify(eps, &local) {
            PointClass::Closing => region.closing.push((local, n.index)),
            // Beside or under a finger a point may be the object itself running past the pads
            // (too wide, decided later); behind the palm face it is an obstacle at once.
            PointClass::Collision(..) if local.z >= palm_face => {
                region.finger_side_collision = true
            }
            PointClass::Collision(..) => return Err(RejectReason::CollisionCloud),
            PointClass::Clear => {}
        }
        if in_footprint {
            region.footprint_x.push(local.x);
        }
    }
    region.footprint_x.sort_by(Real::total_cmp);
    Ok(region)
}

/// The closing region's extent along x, after checks (d) no contact, (e) too wide (the run of
/// footprint points a finger cannot pass between, grown from the closing region) and (a) for
/// the finger sides.
fn width_run(
    gripper: &GripperGeometry,
    config: &SceneConfig,
    region: &ClosingRegion,
) -> Result<(Real, Real), RejectReason> {
    let eps = config.clearance;
    if region.closing.len() < config.min_closing_points.max(1) {
        return Err(RejectReason::NoContact);
    }
    let (x_min, x_max) = region
        .closing
        .iter()
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), (p, _)| {
            (lo.min(p.x), hi.max(p.x))
        });
    // A finger needs its thickness plus ε on both sides to pass between two points.
    let gap = gripper.finger_thickness + 2.0 * eps;
    let (run_lo, run_hi) = grow_run(&region.footprint_x, x_min, x_max, gap);
    if run_hi - run_lo > gripper.max_width {
        return Err(RejectReason::TooWide);
    }
    if region.finger_side_collision {
        return Err(RejectReason::CollisionCloud);
    }
    Ok((x_min, x_max))
}

/// The contact of the pad on `pad_axis` (the direction from the contact towards the pad), whose
/// patch is the closing points within the contact band of `edge`, and the patch's extent along
/// the finger (z). Checks (f) n·s > 0 and the friction cone about the pad's axis on the mean
/// normal near the contact (one noisy normal does not veto a grasp), unless the patch is a
/// silhouette ([`is_silhouette`]). The contact's cone angle is its normal's angle to the pad's
/// axis; [`check_observed_points`] replaces it with the angle to the line between the contacts.
fn pad_contact(
    view: &SceneView,
    config: &SceneConfig,
    region: &ClosingRegion,
    pad_axis: Vector,
    edge: Real,
) -> Result<(Contact, Real), RejectReason> {
    let points = view.points();
    let normals = view.normals();
    let cos_limit = config.friction.max(0.0).atan().cos();
    let patch: Vec<&(Point, usize)> = region
        .closing
        .iter()
        .filter(|(p, _)| (p.x - edge).abs() <= config.contact_band)
        .collect();
    let (z_lo, z_hi) = patch
        .iter()
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), (p, _)| {
            (lo.min(p.z), hi.max(p.z))
        });
    let count = patch.len();
    let &&(first, first_index) = nearest_line_of_action(patch.iter().map(|c| (c, [c.0.y, c.0.z])))
        .expect("the outermost closing point lies in its own patch");
    let point = points[first_index];
    let sum_n = patch
        .iter()
        .filter(|(p, _)| within_normal_radius([first.y, first.z], [p.y, p.z]))
        .fold(Vector::zeros(), |sum, (_, i)| sum + normals[*i]);
    let normal = UnitVector::try_new(sum_n, 1e-9);
    let observed = match normal {
        None => Err(RejectReason::ContactNormal),
        Some(n) => {
            let cos = n.dot(&pad_axis);
            if cos <= 0.0 {
                Err(RejectReason::ContactNormal)
            } else if cos < cos_limit {
                Err(RejectReason::NotAntipodal)
            } else {
                Ok((n, cos))
            }
        }
    };
    let contact = match observed {
        Ok((normal, cos)) => Contact {
            point,
            normal,
            cone_angle: cos.clamp(-1.0, 1.0).acos(),
            points: count,
            observed: true,
        },
        Err(reason) => {
            let facing = normal.map_or(0.0, |n| n.dot(&pad_axis));
            if !is_silhouette(view, &point, &pad_axis, facing) {
                return Err(reason);
            }
            // Held at the silhouette: the normal assumed is the pad's axis.
            Contact {
                point,
                normal: UnitVector::new_normalize(pad_axis),
                cone_angle: 0.0,
                points: count,
                observed: false,
            }
        }
    };
    Ok((contact, z_hi - z_lo))
}

/// The stability term of [`check_near`] from the two pads' contacts, their patches' extents
/// along the fingers, the contacts' midpoint along x and the opening `width`.
fn stability(
    gripper: &GripperGeometry,
    config: &SceneConfig,
    [left, right]: [&Contact; 2],
    [left_len, right_len]: [Real; 2],
    mid: Real,
    width: Real,
) -> Real {
    let w = config.weights;
    let cone = config.friction.max(1e-9).atan();
    let margin = 1.0 - left.cone_angle.max(right.cone_angle) / cone;
    let half_len = 0.5 * gripper.finger_length;
    let support = (left_len.min(right_len) / half_len).min(1.0);
    let centering = 1.0 - (mid.abs() / (0.5 * width).max(1e-9)).min(1.0);
    (w.friction_margin * margin + w.support * support + w.centering * centering).clamp(0.0, 1.0)
}

/// A 3 × 3 × 2 grid over the palm box (corners, edge midpoints, face centers): dense enough that
/// an object's hidden back cannot slip between the samples of a 10 cm palm unnoticed.
fn palm_samples(palm: &OrientedBox) -> [Point; 18] {
    let h = palm.half_extents;
    let mut out = [Point::origin(); 18];
    let mut k = 0;
    for sx in [-1.0, 0.0, 1.0] {
        for sy in [-1.0, 0.0, 1.0] {
            for sz in [-1.0, 1.0] {
                out[k] = palm.pose * Point::new(sx * h.x, sy * h.y, sz * h.z);
                k += 1;
            }
        }
    }
    out
}

/// Whether any part is within `eps` of the box: a bounding-sphere test first, then parry's exact
/// cuboid distance.
fn near_box(parts: &[OrientedBox; 3], obstacle: &OrientedBox, eps: Real) -> bool {
    let r_obs = obstacle.half_extents.norm();
    parts.iter().any(|part| {
        let apart = (part.pose.translation.vector - obstacle.pose.translation.vector).norm();
        apart <= r_obs + part.half_extents.norm() + eps && box_distance(part, obstacle) <= eps
    })
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::cloud::PointCloud;
    use crate::cloud::index::PointIndex;
    use crate::math::{Pose, Rotation, na};
    use crate::planner::{GeometricConfig, generate_candidates};
    use crate::rng::SplitMix64;
    use crate::testing::tabletop::{Builder, VIEWPOINT, table};

    /// Approach −z (down onto the table), closing +x; TCP at height `h`.
    fn top_down(x: Real, y: Real, h: Real, width: Real) -> Grasp {
        let m = na::Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
        let rotation = Rotation::from_rotation_matrix(&na::Rotation3::from_matrix_unchecked(m));
        Grasp {
            pose: Pose::from_parts(na::Translation3::new(x, y, h), rotation),
            width,
            score: 1.0,
        }
    }

    /// A 0.05 (x) × 0.06 (y) × 0.10 (z) box standing at the origin, plus whatever `extra` adds.
    fn scene(extra: impl FnOnce(&mut Builder)) -> (PointCloud, PointIndex) {
        let mut b = Builder::new(0.003, 9);
        b.cuboid(
            Pose::translation(0.0, 0.0, 0.05),
            Vector::new(0.025, 0.03, 0.05),
        );
        extra(&mut b);
        b.build()
    }

    fn verdict(
        cloud: &PointCloud,
        index: &PointIndex,
        obstacles: &[OrientedBox],
        grasp: &Grasp,
    ) -> Result<Accepted, RejectReason> {
        let view = SceneView::new(cloud, index, &[], VIEWPOINT)
            .unwrap()
            .with_table(Some(table()))
            .with_obstacles(obstacles);
        check(
            &view,
            &GripperGeometry::default(),
            &SceneConfig::default(),
            grasp,
        )
    }

    #[test]
    fn a_box_between_the_pads_is_an_antipodal_grasp() {
        let (cloud, index) = scene(|_| {});
        let a = verdict(&cloud, &index, &[], &top_down(0.0, 0.0, 0.08, 0.07)).unwrap();
        let [left, right] = a.contacts;
        assert!(left.normal.dot(&-Vector::x()) > 0.95, "{:?}", left.normal);
        assert!(right.normal.dot(&Vector::x()) > 0.95, "{:?}", right.normal);
        assert!((left.point.x + 0.025).abs() < 0.003 && (right.point.x - 0.025).abs() < 0.003);
        assert!(a.quality > 0.5 && a.quality <= 1.0, "{}", a.quality);
        assert!((a.score - a.quality).abs() < 1e-12);
    }

    #[test]
    fn planned_grasps_on_a_box_pinch_opposite_faces() {
        let (cloud, index) = scene(|_| {});
        let samples: Vec<usize> = (0..cloud.len()).step_by(5).collect();
        let view = SceneView::new(&cloud, &index, &samples, VIEWPOINT)
            .unwrap()
            .with_table(Some(table()));
        let gripper = GripperGeometry::default();
        let mut rejections = Rejections::default();
        let mut rng = SplitMix64::new(2);
        let config = GeometricConfig::default();
        let candidates = generate_candidates(&view, &gripper, &config, &mut rng, &mut rejections);
        let accepted = filter(
            &view,
            &gripper,
            &SceneConfig::default(),
            &candidates,
            &mut rejections,
        );
        assert!(
            accepted.len() > 20,
            "{} of {}",
            accepted.len(),
            candidates.len()
        );
        let cone = SceneConfig::default().friction.atan().cos();
        for a in &accepted {
            let [left, right] = a.contacts;
            assert!(left.normal.dot(&right.normal) < -(2.0 * cone * cone - 1.0) + 1e-9);
            assert!(left.normal.dot(&-a.grasp.closing()) >= cone - 1e-9);
            assert!(right.normal.dot(&a.grasp.closing()) >= cone - 1e-9);
            assert!((0.0..=1.0).contains(&a.score));
        }
        // The batch filter's shared neighborhoods give the same verdicts as one query each.
        let mut by_filter = Rejections::default();
        let mut one_by_one = Rejections::default();
        let again = filter(
            &view,
            &gripper,
            &SceneConfig::default(),
            &candidates,
            &mut by_filter,
        );
        let single: Vec<Accepted> = candidates
            .iter()
            .filter_map(|g| {
                check(&view, &gripper, &SceneConfig::default(), g)
                    .map_err(|r| one_by_one.add(r))
                    .ok()
            })
            .collect();
        // The neighbors come in another order, so the sums may differ in the last bits.
        assert_eq!(again.len(), single.len());
        for (a, b) in again.iter().zip(&single) {
            assert_eq!(a.grasp, b.grasp);
            assert!((a.score - b.score).abs() < 1e-9);
        }
        assert_eq!(by_filter, one_by_one);
        assert_eq!(by_filter.total(), candidates.len() - accepted.len());
    }

    #[test]
    fn a_finger_through_the_table_is_a_table_collision() {
        let (cloud, index) = scene(|_| {});
        // The finger tips reach z = h − 0.010 = −0.015, through the table by more than a lift
        // can clear.
        let g = top_down(0.2, 0.0, -0.005, 0.05);
        assert_eq!(
            verdict(&cloud, &index, &[], &g).unwrap_err(),
            RejectReason::CollisionTable
        );
    }

    #[test]
    fn a_grasp_near_the_table_is_lifted_clear_of_it() {
        let (cloud, index) = scene(|_| {});
        let view = SceneView::new(&cloud, &index, &[], VIEWPOINT)
            .unwrap()
            .with_table(Some(table()));
        let gripper = GripperGeometry::default();
        let config = SceneConfig::default();
        // The finger tips at z = 0.001, inside the table's clearance: backed off 1.2 mm + slack.
        let g = top_down(0.2, 0.0, 0.011, 0.05);
        let lifted = lift_off_table(&view, &gripper, &config, &g).unwrap();
        let tips = lifted.pose.translation.vector.z - gripper.finger_tip_z;
        assert!(
            (tips - config.table_clearance() - LIFT_SLACK).abs() < 1e-9,
            "tips at {tips}"
        );
        assert_eq!(lifted.pose.rotation, g.pose.rotation);
        // Already clear: untouched; too deep or approaching sideways: not lifted.
        assert!(lift_off_table(&view, &gripper, &config, &top_down(0.2, 0.0, 0.05, 0.0)).is_none());
        assert!(
            lift_off_table(&view, &gripper, &config, &top_down(0.2, 0.0, -0.005, 0.0)).is_none()
        );
    }

    #[test]
    fn a_declared_box_at_the_palm_is_an_obstacle_collision() {
        let (cloud, index) = scene(|_| {});
        let lid = OrientedBox::new(
            Pose::translation(0.0, 0.0, 0.15),
            Vector::new(0.05, 0.05, 0.02),
        )
        .unwrap();
        let g = top_down(0.0, 0.0, 0.08, 0.07);
        assert_eq!(
            verdict(&cloud, &index, &[lid], &g).unwrap_err(),
            RejectReason::CollisionObstacle
        );
        // The same box 3 cm higher is clear.
        let high = OrientedBox {
            pose: Pose::translation(0.0, 0.0, 0.18),
            ..lid
        };
        assert!(verdict(&cloud, &index, &[high], &g).is_ok());
    }

    #[test]
    fn a_second_object_beside_a_finger_is_a_cloud_collision() {
        // The right finger spans x ∈ [0.035, 0.045]; the neighbor's face is 3 mm beyond it.
        let (cloud, index) = scene(|b| {
            b.cuboid(
                Pose::translation(0.058, 0.0, 0.05),
                Vector::new(0.01, 0.02, 0.05),
            );
        });
        let g = top_down(0.0, 0.0, 0.08, 0.07);
        assert_eq!(
            verdict(&cloud, &index, &[], &g).unwrap_err(),
            RejectReason::CollisionCloud
        );
    }

    #[test]
    fn a_grasp_in_free_air_has_no_contact() {
        let (cloud, index) = scene(|_| {});
        let g = top_down(0.3, 0.3, 0.1, 0.05);
        assert_eq!(
            verdict(&cloud, &index, &[], &g).unwrap_err(),
            RejectReason::NoContact
        );
    }

    #[test]
    fn an_object_wider_than_the_stroke_is_too_wide() {
        let mut b = Builder::new(0.003, 4);
        // 0.12 m across: the fingers come down on its top face, clear of its sides.
        b.cuboid(
            Pose::translation(0.0, 0.0, 0.05),
            Vector::new(0.06, 0.03, 0.05),
        );
        let (cloud, index) = b.build();
        let g = top_down(0.0, 0.0, 0.08, 0.085);
        assert_eq!(
            verdict(&cloud, &index, &[], &g).unwrap_err(),
            RejectReason::TooWide
        );
    }

    #[test]
    fn a_one_sided_pinch_fails_the_contact_condition() {
        // One observed face (normal +x) between the pads: the left pad would touch a surface
        // turned away from it, as when the far side of an object is not seen.
        let mut points = Vec::new();
        for i in 0..=20 {
            for k in 1..=33 {
                points.push(Point::new(
                    0.025,
                    -0.03 + 0.003 * i as Real,
                    0.003 * k as Real,
                ));
            }
        }
        let normals = vec![Vector::x(); points.len()];
        let cloud = PointCloud::new(points)
            .unwrap()
            .with_normals(normals)
            .unwrap();
        let index = PointIndex::new(cloud.points()).unwrap();
        let g = top_down(0.025, 0.0, 0.08, 0.02);
        assert_eq!(
            verdict(&cloud, &index, &[], &g).unwrap_err(),
            RejectReason::ContactNormal
        );
    }

    #[test]
    fn contacts_outside_the_friction_cone_are_not_antipodal() {
        // A wedge: both faces tilted 35° from the closing axis, beyond atan 0.5 = 26.6°.
        let tilt = 35f64.to_radians();
        let mut points = Vec::new();
        let mut normals = Vec::new();
        for side in [-1.0, 1.0] {
            let n = Vector::new(side * tilt.cos(), 0.0, tilt.sin());
            for i in 0..=10 {
                for k in 0..=15 {
                    let z = 0.05 + 0.003 * k as Real;
                    // Faces meet at the apex x = 0, z = 0.05 + 0.03 / tan(tilt) and open downwards.
                    let x = side * (0.03 - (z - 0.05) * tilt.tan()).max(0.0);
                    points.push(Point::new(x, -0.015 + 0.003 * i as Real, z));
                    normals.push(n);
                }
            }
        }
        let cloud = PointCloud::new(points)
            .unwrap()
            .with_normals(normals)
            .unwrap();
        let index = PointIndex::new(cloud.points()).unwrap();
        let g = top_down(0.0, 0.0, 0.065, 0.07);
        assert_eq!(
            verdict(&cloud, &index, &[], &g).unwrap_err(),
            RejectReason::NotAntipodal
        );
    }

    fn random_scene(seed: u64) -> Builder {
        let mut rng = SplitMix64::new(seed);
        let mut b = Builder::new(0.004, seed);
        for k in 0..1 + rng.below(3) {
            let (x, y) = (
                -0.15 + 0.1 * k as Real + rng.range(-0.02, 0.02),
                rng.range(-0.05, 0.05),
            );
            let kind = rng.below(3);
            if kind == 0 {
                let half = Vector::new(
                    rng.range(0.01, 0.05),
                    rng.range(0.01, 0.05),
                    rng.range(0.02, 0.06),
                );
                let turn = Rotation::from_axis_angle(&Vector::z_axis(), rng.range(0.0, 3.0));
                b.cuboid(
                    Pose::from_parts(na::Translation3::new(x, y, half.z), turn),
                    half,
                );
            } else if kind == 1 {
                b.cylinder(x, y, rng.range(0.01, 0.05), rng.range(0.03, 0.12));
            } else {
                let r = rng.range(0.02, 0.05);
                b.sphere(Point::new(x, y, r * rng.range(0.6, 1.0)), r);
            }
        }
        b
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(8))]
        // Oracle: every accepted grasp against every cloud point, through OrientedBox's own
        // signed distance (not the gripper's local-box code the filter uses).
        #[test]
        fn accepted_grasps_keep_their_clearance(seed in 0u64..10_000) {
            let (cloud, index) = random_scene(seed).build();
            let samples: Vec<usize> = (0..cloud.len()).step_by(23).collect();
            let view = SceneView::new(&cloud, &index, &samples, VIEWPOINT)
                .unwrap()
                .with_table(Some(table()));
            let gripper = GripperGeometry::default();
            let config = SceneConfig::default();
            let mut rejections = Rejections::default();
            let candidates = generate_candidates(
                &view, &gripper, &GeometricConfig::default(), &mut SplitMix64::new(seed), &mut rejections,
            );
            prop_assert!(!candidates.is_empty());
            let accepted = filter(&view, &gripper, &config, &candidates, &mut rejections);
            for a in &accepted {
                let parts = gripper.parts_at(&a.grasp.pose, a.grasp.width);
                let region = gripper.closing_region(a.grasp.width);
                let region = OrientedBox { pose: a.grasp.pose * region.pose, ..region };
                let half = 0.5 * a.grasp.width;
                for p in cloud.points() {
                    if region.signed_distance(p) <= 1e-9 {
                        continue;
                    }
                    // Strictly between the pad planes over the finger span (beside the closing
                    // region in y) no part can reach a point: exempt by `OpenGripper::classify`.
                    let local = a.grasp.pose.inverse_transform_point(p);
                    if local.x.abs() < half - 1e-9
                        && local.z >= gripper.palm_face_z()
                        && local.z <= gripper.finger_tip_z
                    {
                        continue;
                    }
                    for part in &parts {
                        prop_assert!(part.signed_distance(p) > config.clearance - 1e-9);
                    }
                }
                for part in &parts {
                    for c in part.corners() {
                        prop_assert!(table().signed_distance(&c) > config.table_clearance());
                    }
                }
            }
        }
    }
}
