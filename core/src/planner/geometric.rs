//! The geometric planner: a GPD-style baseline (Ten Pas, Gualtieri, Saenko, Platt, "Grasp Pose
//! Detection in Point Clouds", IJRR 2017), kept as `planner: "geometric"` and as the fallback when
//! no network is loaded.
//!
//! For every sampled contact p with normal n the closing axis is x = n (x = −n is the same grasp
//! turned by Rz(π), so it is not generated twice). The approach z turns about x in `approaches`
//! steps starting from the camera ray projected onto the plane ⟂ x, and the hand is placed at a
//! few `depths` (how far p sits behind the finger tips). As in GPD, the points between the
//! fingers then fix the opening and the hand is re-centered on them along x.
//!
//! The k-d tree is queried once per contact; the rotations and depths reuse that point set.

use crate::grasp::Grasp;
use crate::gripper::{GripperGeometry, grow_run};
use crate::math::{Point, Pose, Real, Rotation, UnitVector, Vector, na};
use crate::report::{RejectReason, Rejections};
use crate::rng::SplitMix64;
use crate::view::SceneView;
use rayon::prelude::*;

#[derive(Debug, Clone, PartialEq)]
pub struct GeometricConfig {
    /// Approach directions per contact, evenly spaced about the closing axis (GPD uses 8).
    pub approaches: usize,
    /// Distances (m) from the finger tips to the contact along the approach. With the default
    /// 0.045 m fingers, 0.01–0.03 keeps the contact on the pads and the palm off the object.
    pub depths: Vec<Real>,
    /// Approaches more than this angle (rad) from the camera ray are not generated: a
    /// camera-side arm cannot come from behind the object. 100° keeps side grasps.
    pub max_view_angle: Real,
    /// Opening beyond the object's extent on each side (m), capped by the gripper's stroke.
    pub width_margin: Real,
    /// ε of eq. 2.12 (m): a finger needs its thickness + margin + ε of free space to pass.
    pub clearance: Real,
    /// Random offset of each contact's first approach, as a fraction of the angular step, so
    /// that a seed's candidates do not all share the same angular grid.
    pub angle_jitter: Real,
    /// Contacts used at most; a seeded random subset when there are more samples.
    pub max_contacts: usize,
    /// Step (m) of the finger placements tried along the closing axis.
    pub placement_step: Real,
}

impl Default for GeometricConfig {
    fn default() -> Self {
        Self {
            approaches: 8,
            depths: vec![0.010, 0.020, 0.030],
            max_view_angle: 100f64.to_radians(),
            width_margin: 0.005,
            clearance: 0.005,
            angle_jitter: 0.5,
            max_contacts: 1024,
            placement_step: 0.005,
        }
    }
}

/// A contact's neighbor in the contact frame: a along the closing axis x, (b, c) along (u, x × u).
#[derive(Debug, Clone, Copy)]
struct Local {
    a: Real,
    b: Real,
    c: Real,
}

/// Generates candidates with the view prior as their score: (1 + cos ∠(z, camera ray)) / 2.
///
/// For each rotation and depth the fully open hand slides along x (GPD's finger placements) over
/// offsets that keep p between the pads; among the placements whose fingers are clear of the
/// points of the footprint, the one holding the most points is kept, shrunk to those points and
/// re-centered on them. When no placement is clear the hand placement is counted under
/// [`RejectReason::TooWide`] (the run of points through the footprint is wider than the stroke) or
/// [`RejectReason::CollisionCloud`] and not returned. Deterministic for a given `rng`
/// state; the order follows the samples.
pub fn generate_candidates(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &GeometricConfig,
    rng: &mut SplitMix64,
    rejections: &mut Rejections,
) -> Vec<Grasp> {
    let contacts = choose_contacts(view.samples(), config.max_contacts, rng);
    let normals = view.normals();
    let axes: Vec<(usize, UnitVector)> = contacts
        .iter()
        .map(|&i| (i, UnitVector::new_normalize(normals[i])))
        .collect();
    generate_with_axes(view, gripper, config, &axes, rng, rejections)
}

/// [`generate_candidates`] on given (contact index, closing axis) pairs instead of the sampled
/// contacts and their normals: a caller that knows the closing axis it needs (a task's required
/// force direction, `pipeline::task_stage`) builds the hands about that axis. Draws one jitter
/// per pair from `rng`.
pub fn generate_with_axes(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &GeometricConfig,
    contacts: &[(usize, UnitVector)],
    rng: &mut SplitMix64,
    rejections: &mut Rejections,
) -> Vec<Grasp> {
    let steps = config.approaches.max(1);
    // One jitter per pair, drawn in pair order before the hands are built in parallel, so a
    // seed gives the same candidates in the same order at any thread count.
    let jittered: Vec<(usize, UnitVector, Real)> = contacts
        .iter()
        .map(|&(i, x)| (i, x, config.angle_jitter * (rng.uniform() - 0.5)))
        .collect();
    build_hands(
        view,
        gripper,
        config,
        &jittered,
        rejections,
        |hands, &(i, x, jitter)| {
            let turns =
                (0..steps).map(|k| std::f64::consts::TAU * (k as Real + jitter) / steps as Real);
            hands.at(i, x, turns)
        },
    )
}

/// Hands with a chosen approach: for each (contact index, closing axis x, approach z ⟂ x), the
/// hands whose approach is z turned about x by each angle of `turns` (rad), at every depth,
/// placed and scored as [`generate_candidates`] places and scores its own. A caller that knows
/// where the free space is (a task's part stands off its mount: approach towards the mount,
/// `task::task_approaches`) builds those hands exactly instead of hoping the sampled turns come
/// near them.
pub fn generate_with_approaches(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &GeometricConfig,
    hands: &[(usize, UnitVector, UnitVector)],
    turns: &[Real],
    rejections: &mut Rejections,
) -> Vec<Grasp> {
    build_hands(view, gripper, config, hands, rejections, |h, &(i, x, z)| {
        let start = h.turn_of(i, &x, &z);
        h.at(i, x, turns.iter().map(|t| start + t))
    })
}

/// Builds every contact's hands with `at` in parallel and collects them in contact order (the
/// same candidates and counts at any thread count), counting failed placements.
fn build_hands<T: Sync>(
    view: &SceneView,
    gripper: &GripperGeometry,
    config: &GeometricConfig,
    contacts: &[T],
    rejections: &mut Rejections,
    at: impl Fn(&Hands<'_>, &T) -> Vec<Result<Grasp, RejectReason>> + Sync,
) -> Vec<Grasp> {
    let depths: Vec<Real> = usable_depths(gripper, config).collect();
    if depths.is_empty() {
        return Vec::new();
    }
    let half_depth = 0.5 * gripper.finger_depth;
    let max_w = gripper.max_width;
    let fit = HandFit::new(gripper, config);
    let zone = fit.zone;
    let (d_min, d_max) = depth_range(gripper, config);
    // Radius about the closing axis that holds the fingers' footprint at every rotation and depth.
    let reach_z = (gripper.finger_length - d_min).max(d_max);
    let r_axis_sq = reach_z * reach_z + half_depth * half_depth;
    let along = 0.5 * max_w + zone;
    let radius = (along * along + r_axis_sq).sqrt();
    let hands = Hands {
        view,
        depths: &depths,
        half_depth,
        max_w,
        fit: &fit,
        r_axis_sq,
        radius,
        cos_view: config.max_view_angle.cos(),
        tip: gripper.finger_tip_z,
    };
    let per_contact: Vec<Vec<Result<Grasp, RejectReason>>> =
        contacts.par_iter().map(|c| at(&hands, c)).collect();
    let mut out = Vec::new();
    for result in per_contact.into_iter().flatten() {
        match result {
            Ok(grasp) => out.push(grasp),
            Err(reason) => rejections.add(reason),
        }
    }
    out
}

/// What every contact's hands share in [`build_hands`].
struct Hands<'a> {
    view: &'a SceneView<'a>,
    depths: &'a [Real],
    half_depth: Real,
    max_w: Real,
    fit: &'a HandFit,
    r_axis_sq: Real,
    radius: Real,
    cos_view: Real,
    tip: Real,
}

impl Hands<'_> {
    /// The camera-ray frame about closing axis `x` at point `p`: (u, w = x × u) with u the ray ⟂
    /// x, and the length of the ray's component ⟂ x. Turn θ about x is the approach
    /// z = u cos θ + w sin θ.
    fn ray_frame(&self, p: &Point, x: &UnitVector) -> (Vector, Vector, Real) {
        let ray = p - self.view.viewpoint;
        let ray = if ray.norm() > 1e-9 {
            ray.normalize()
        } else {
            -x.into_inner()
        };
        let (u, ray_perp) = perpendicular(x, &ray);
        (u, x.cross(&u), ray_perp)
    }

    /// The turn about `x` at sample `i` whose approach is `z` (⟂ x).
    fn turn_of(&self, i: usize, x: &UnitVector, z: &UnitVector) -> Real {
        let (u, w, _) = self.ray_frame(&self.view.points()[i], x);
        z.dot(&w).atan2(z.dot(&u))
    }

    /// The hands about closing axis `x` at sample `i`, every turn (rad from the camera ray's
    /// direction ⟂ x) and depth in order: a placed grasp, or why the placement failed. Turns
    /// more than the configured view angle from the camera ray are not built.
    fn at(
        &self,
        i: usize,
        x: UnitVector,
        turns: impl Iterator<Item = Real>,
    ) -> Vec<Result<Grasp, RejectReason>> {
        let view = self.view;
        let points = view.points();
        let (half_depth, tip) = (self.half_depth, self.tip);
        let mut out = Vec::new();
        let mut local: Vec<Local> = Vec::new();
        let mut slab: Vec<(Real, Real)> = Vec::new();
        let mut xs: Vec<Real> = Vec::new();
        let p = points[i];
        let (u, w, ray_perp) = self.ray_frame(&p, &x);

        for n in view
            .index()
            .within(&(p - *x * (0.5 * self.max_w)), self.radius)
        {
            let d = points[n.index] - p;
            let (b, c) = (u.dot(&d), w.dot(&d));
            if b * b + c * c <= self.r_axis_sq {
                local.push(Local { a: x.dot(&d), b, c });
            }
        }

        // Sorted along x once: the slabs and footprints below keep this order. Unstable is
        // enough: the fit reads only the coordinates in ascending order.
        local.sort_unstable_by(|l, m| l.a.total_cmp(&m.a));

        for theta in turns {
            let (sin, cos) = theta.sin_cos();
            // z·ray = cos θ · |ray ⟂ x| since the ray has no component along x × u.
            let view_cos = cos * ray_perp;
            if view_cos < self.cos_view {
                continue;
            }
            let z = u * cos + w * sin;
            slab.clear();
            // y = z × x = −cos θ·(x × u) + sin θ·u, so y·d = −c cos θ + b sin θ.
            slab.extend(
                local
                    .iter()
                    .filter(|l| (l.b * sin - l.c * cos).abs() <= half_depth)
                    .map(|l| (l.a, l.b * cos + l.c * sin)),
            );
            let rotation = frame(&x, &z);
            for &depth in self.depths {
                out.push(self.fit.fit(&slab, depth, &mut xs).map(|(center, width)| {
                    let origin = p + *x * center - z * (tip - depth);
                    Grasp {
                        pose: Pose::from_parts(na::Translation3::from(origin.coords), rotation),
                        width,
                        score: 0.5 * (1.0 + view_cos),
                    }
                }));
            }
        }
        out
    }
}

/// GPD's finger placement for one hand orientation and depth, shared by the sampled hands above
/// and by [`place_hand`].
struct HandFit {
    finger_length: Real,
    max_w: Real,
    margin: Real,
    /// Free space a finger needs beside the object: its thickness, the opening margin and ε.
    zone: Real,
    step: Real,
}

impl HandFit {
    fn new(gripper: &GripperGeometry, config: &GeometricConfig) -> Self {
        let margin = config.width_margin.max(0.0);
        Self {
            finger_length: gripper.finger_length,
            max_w: gripper.max_width,
            margin,
            zone: gripper.finger_thickness + margin + config.clearance.max(0.0),
            step: config.placement_step,
        }
    }

    /// The hand's offset along the closing axis from the contact and its opening, from the slab
    /// of points (closing-axis coordinate, approach coordinate) within the fingers' depth of the
    /// hand's y = 0 plane, contact at the origin, ascending in the closing-axis coordinate. The
    /// contact sits at TCP z = tip − depth; the footprint spans [palm face, tip].
    fn fit(
        &self,
        slab: &[(Real, Real)],
        depth: Real,
        xs: &mut Vec<Real>,
    ) -> Result<(Real, Real), RejectReason> {
        xs.clear();
        xs.extend(
            slab.iter()
                .filter(|(_, zr)| *zr >= depth - self.finger_length && *zr <= depth)
                .map(|(a, _)| *a),
        );
        let Some((lo, hi)) = place(xs, self.max_w, self.zone, self.step) else {
            // No opening fits: an object run wider than the stroke, or clutter.
            let (run_lo, run_hi) = grow_run(xs, 0.0, 0.0, self.zone);
            return Err(if run_hi - run_lo > self.max_w {
                RejectReason::TooWide
            } else {
                RejectReason::CollisionCloud
            });
        };
        let width = (hi - lo + 2.0 * self.margin).min(self.max_w);
        Ok((0.5 * (lo + hi), width))
    }
}

/// The cloud around one contact for hands closing along one axis, gathered once for every hand
/// [`place_hand`] tries there (the hands turned about that axis): the offsets of the points such
/// a hand can hold, sorted by their coordinate along the axis, so that the sort is paid once per
/// contact rather than once per hand.
#[derive(Debug, Clone)]
pub struct AxisNeighborhood {
    contact: Point,
    closing: UnitVector,
    /// (coordinate along the closing axis, offset from the contact), ascending.
    points: Vec<(Real, Vector)>,
}

impl AxisNeighborhood {
    pub fn gather(
        view: &SceneView,
        gripper: &GripperGeometry,
        config: &GeometricConfig,
        contact: Point,
        closing: UnitVector,
    ) -> Self {
        let (d_min, d_max) = depth_range(gripper, config);
        let zone = HandFit::new(gripper, config).zone;
        // Pads at s ± w/2 for s in [−w/2, w/2], plus the clear zone; the footprint's z extent
        // at the extreme depths; half the finger depth across.
        let along = gripper.max_width + zone;
        let reach = (gripper.finger_length - d_min).max(d_max).max(0.0);
        let half_depth = 0.5 * gripper.finger_depth;
        let radius = (along * along + reach * reach + half_depth * half_depth).sqrt();
        // A point a hand can hold lies within half the finger depth of the hand's plane and
        // within the finger length along the approach ([`HandFit::fit`]'s footprint), so within
        // this distance of the closing axis whatever the hand's turn about it.
        let axis_reach_sq = half_depth * half_depth + gripper.finger_length * gripper.finger_length;
        let points = view.points();
        let mut held: Vec<(Real, Vector)> = view
            .index()
            .within(&contact, radius)
            .into_iter()
            .filter_map(|n| {
                let d = points[n.index] - contact;
                let a = d.dot(&closing);
                (d.norm_squared() - a * a <= axis_reach_sq).then_some((a, d))
            })
            .collect();
        // Unstable is enough: the hands read only the coordinates in ascending order, which
        // are the same whichever order equal ones take.
        held.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
        Self {
            contact,
            closing,
            points: held,
        }
    }
}

/// The configured depths a hand can use: finite, positive, within the finger length.
fn usable_depths<'a>(
    gripper: &'a GripperGeometry,
    config: &'a GeometricConfig,
) -> impl Iterator<Item = Real> + 'a {
    config
        .depths
        .iter()
        .copied()
        .filter(|d| d.is_finite() && *d > 0.0 && *d <= gripper.finger_length)
}

/// The [`usable_depths`] as (min, max); (∞, 0) when none.
fn depth_range(gripper: &GripperGeometry, config: &GeometricConfig) -> (Real, Real) {
    usable_depths(gripper, config).fold((Real::INFINITY, 0.0 as Real), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    })
}

/// GPD's finger placement for a hand whose orientation another stage chose (the network's
/// predicted rotation, `network::decode`): the hand keeps `grasp`'s rotation and the depth at
/// which it holds the neighborhood's contact (clamped to the configured depths, which keep the
/// contact on the pads and the palm off the object), slides along its closing axis to the clear
/// placement that holds the most points with the contact between the pads, and closes to those
/// points plus the width margin, exactly as the sampled hands of [`generate_candidates`] do. The
/// grasp's score is kept. A regressed position is off by ~1–2 cm (the network's validation
/// error), more than the finger clearance, so without this the fingers of most learned grasps
/// intersect the cloud; Contact-GraspNet avoids the same error by anchoring its grasps on the
/// contact point.
pub fn place_hand(
    around: &AxisNeighborhood,
    gripper: &GripperGeometry,
    config: &GeometricConfig,
    grasp: &Grasp,
) -> Result<Grasp, RejectReason> {
    let fit = HandFit::new(gripper, config);
    let rotation = grasp.pose.rotation;
    let (x, y, z) = (
        rotation * Vector::x(),
        rotation * Vector::y(),
        rotation * Vector::z(),
    );
    debug_assert!(
        (x - around.closing.into_inner()).norm() < 1e-9,
        "the neighborhood is sorted along another closing axis"
    );
    let tip = gripper.finger_tip_z;
    let (d_min, d_max) = depth_range(gripper, config);
    if d_min > d_max {
        return Err(RejectReason::NoContact);
    }
    let contact = around.contact;
    let held_z = (contact - Point::from(grasp.pose.translation.vector)).dot(&z);
    let depth = (tip - held_z).clamp(d_min, d_max);
    let half_depth = 0.5 * gripper.finger_depth;
    // Already ascending along x: the neighborhood is sorted along this closing axis.
    let slab: Vec<(Real, Real)> = around
        .points
        .iter()
        .filter(|(_, d)| d.dot(&y).abs() <= half_depth)
        .map(|(a, d)| (*a, d.dot(&z)))
        .collect();
    let (center, width) = fit.fit(&slab, depth, &mut Vec::new())?;
    let origin = contact + x * center - z * (tip - depth);
    Ok(Grasp {
        pose: Pose::from_parts(na::Translation3::from(origin.coords), rotation),
        width,
        score: grasp.score,
    })
}

/// The best clear placement of the open hand over the ascending footprint coordinates `xs`
/// (p at 0): the extent [lo, hi] of the points between the pads. A placement at offset s is clear
/// when no point lies within `zone` outside either pad, [s − w/2 − zone, s − w/2) and
/// (s + w/2, s + w/2 + zone], with w the full opening.
fn place(xs: &[Real], max_w: Real, zone: Real, step: Real) -> Option<(Real, Real)> {
    let half = 0.5 * max_w;
    let steps = (max_w / step.max(1e-4)).ceil() as usize;
    let below = |v: Real| xs.partition_point(|&x| x < v);
    let not_above = |v: Real| xs.partition_point(|&x| x <= v);
    let mut best: Option<(usize, Real, Real)> = None;
    for j in 0..=steps {
        let s = -half + max_w * j as Real / steps as Real;
        let (left, right) = (s - half, s + half);
        let first = below(left);
        let end = not_above(right);
        let left_clear = below(left - zone) == first;
        let right_clear = not_above(right + zone) == end;
        if !(left_clear && right_clear) || end <= first {
            continue;
        }
        let count = end - first;
        if best.is_none_or(|(c, _, _)| count > c) {
            best = Some((count, xs[first], xs[end - 1]));
        }
    }
    best.map(|(_, lo, hi)| (lo, hi))
}

/// The samples to use: all of them, or a seeded random subset of `max` in ascending order.
fn choose_contacts(samples: &[usize], max: usize, rng: &mut SplitMix64) -> Vec<usize> {
    let mut chosen = samples.to_vec();
    if chosen.len() > max {
        // Partial Fisher–Yates: the first `max` entries are a uniform random subset.
        for k in 0..max {
            let j = k + rng.below(chosen.len() - k);
            chosen.swap(k, j);
        }
        chosen.truncate(max);
        chosen.sort_unstable();
    }
    chosen
}

/// A unit vector ⟂ x: the camera ray's component ⟂ x when there is one, and the length of that
/// component (0 when the ray runs along x, where any perpendicular is as good as another).
fn perpendicular(x: &UnitVector, ray: &Vector) -> (Vector, Real) {
    let perp = ray - x.into_inner() * x.dot(ray);
    let len = perp.norm();
    if len > 1e-6 {
        return (perp / len, len);
    }
    let axis = if x.x.abs() < 0.9 {
        Vector::x()
    } else {
        Vector::y()
    };
    let any = axis - x.into_inner() * x.dot(&axis);
    (any.normalize(), 0.0)
}

/// The TCP rotation with columns (x, y = z × x, z).
fn frame(x: &UnitVector, z: &Vector) -> Rotation {
    let y = z.cross(x);
    let m = na::Matrix3::from_columns(&[x.into_inner(), y, *z]);
    Rotation::from_rotation_matrix(&na::Rotation3::from_matrix_unchecked(m))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Point;
    use crate::testing::tabletop::{Builder, VIEWPOINT, table};

    fn box_scene() -> Builder {
        let mut b = Builder::new(0.003, 5);
        b.cuboid(
            Pose::translation(0.0, 0.0, 0.05),
            Vector::new(0.025, 0.03, 0.05),
        );
        b
    }

    #[test]
    fn candidates_are_deterministic_for_a_seed() {
        let b = box_scene();
        let (cloud, index) = b.build();
        let samples: Vec<usize> = (0..cloud.len()).step_by(7).collect();
        let view = SceneView::new(&cloud, &index, &samples, VIEWPOINT)
            .unwrap()
            .with_table(Some(table()));
        let config = GeometricConfig {
            max_contacts: 50,
            ..GeometricConfig::default()
        };
        let run = |seed| {
            let mut rej = Rejections::default();
            let out = generate_candidates(
                &view,
                &GripperGeometry::default(),
                &config,
                &mut SplitMix64::new(seed),
                &mut rej,
            );
            (out, rej)
        };
        let (a, ra) = run(3);
        let (b, rb) = run(3);
        let (c, _) = run(4);
        assert!(!a.is_empty());
        assert_eq!(a, b);
        assert_eq!(ra, rb);
        assert_ne!(a, c);
    }

    /// The sample in the middle of the box scene's +x face (the box is 0.05 m across x).
    fn middle_of_the_x_face(index: &crate::cloud::index::PointIndex) -> usize {
        index.nearest_one(&Point::new(0.025, 0.0, 0.05)).index
    }

    #[test]
    fn candidates_are_centered_on_the_object_and_fit_it() {
        let (cloud, index) = box_scene().build();
        let gripper = GripperGeometry::default();
        let samples = [middle_of_the_x_face(&index)];
        let view = SceneView::new(&cloud, &index, &samples, VIEWPOINT).unwrap();
        let mut rej = Rejections::default();
        let config = GeometricConfig {
            angle_jitter: 0.0,
            ..GeometricConfig::default()
        };
        let out = generate_candidates(&view, &gripper, &config, &mut SplitMix64::new(1), &mut rej);
        assert!(!out.is_empty());
        for g in &out {
            assert!((g.closing() - Vector::x()).norm() < 1e-9);
            assert!(g.approach().x.abs() < 1e-9);
            assert!(g.width <= gripper.max_width + 1e-12);
            assert!(g.score >= 0.0 && g.score <= 1.0);
        }
        // Approaches that look along the ray put the object between the pads at x ≈ 0, 0.06 wide.
        let top_down = out
            .iter()
            .find(|g| g.approach().z < -0.9)
            .expect("a top-down approach");
        assert!(
            top_down.position().x.abs() < 0.003,
            "{:?}",
            top_down.position()
        );
        assert!((top_down.width - 0.06).abs() < 0.004, "{}", top_down.width);
    }

    #[test]
    fn hands_with_a_chosen_approach_come_from_it() {
        let (cloud, index) = box_scene().build();
        let gripper = GripperGeometry::default();
        let i = middle_of_the_x_face(&index);
        let samples = [i];
        let view = SceneView::new(&cloud, &index, &samples, VIEWPOINT).unwrap();
        let config = GeometricConfig::default();
        // Closing along x, approaching horizontally along +y (from the −y side).
        let x = UnitVector::new_normalize(Vector::x());
        let z = UnitVector::new_normalize(Vector::y());
        let turns = [-0.2, 0.0, 0.2];
        let mut rej = Rejections::default();
        let out =
            generate_with_approaches(&view, &gripper, &config, &[(i, x, z)], &turns, &mut rej);
        assert_eq!(out.len() + rej.total(), turns.len() * config.depths.len());
        assert!(!out.is_empty(), "{rej:?}");
        for g in &out {
            assert!((g.closing() - Vector::x()).norm() < 1e-9);
            let off = g.approach().angle(&Vector::y());
            assert!(off < 0.2 + 1e-9, "{off}");
            assert!((g.width - 0.06).abs() < 0.004, "{}", g.width);
        }
        assert!(out.iter().any(|g| g.approach().angle(&Vector::y()) < 1e-9));
    }

    /// A top-down hand over the box's x faces, its origin `dx` off the box center along x and
    /// `dz` above the top: how a learned grasp's regressed position misses.
    fn top_down_hand(dx: Real, dz: Real) -> Grasp {
        // Columns x = +x, y = z × x = +y, z = −z: approach straight down.
        let m = na::Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
        let rotation = Rotation::from_matrix(&m);
        Grasp {
            pose: Pose::from_parts(na::Translation3::new(dx, 0.0, 0.1 + dz), rotation),
            width: 0.04,
            score: 0.7,
        }
    }

    #[test]
    fn place_hand_recenters_a_missed_hand_on_the_object_and_keeps_its_orientation() {
        let (cloud, index) = box_scene().build();
        let gripper = GripperGeometry::default();
        let samples: Vec<usize> = (0..cloud.len()).collect();
        let view = SceneView::new(&cloud, &index, &samples, VIEWPOINT).unwrap();
        let config = GeometricConfig::default();
        // The contact: the middle of the +x face, 2 cm below the top.
        let contact = cloud.points()[index.nearest_one(&Point::new(0.025, 0.0, 0.08)).index];
        // 1.5 cm off along x (a finger inside the box) and 1 cm high.
        let missed = top_down_hand(0.015, 0.01);
        let closing = UnitVector::new_normalize(missed.closing());
        let around = AxisNeighborhood::gather(&view, &gripper, &config, contact, closing);
        let placed = place_hand(&around, &gripper, &config, &missed).unwrap();
        assert_eq!(placed.pose.rotation, missed.pose.rotation);
        assert_eq!(placed.score, missed.score);
        assert!(placed.position().x.abs() < 0.003, "{:?}", placed.position());
        assert!((placed.width - 0.06).abs() < 0.004, "{}", placed.width);
        // The contact sits at a configured depth behind the finger tips.
        let depth =
            gripper.finger_tip_z - (contact - Point::from(placed.position())).dot(&-Vector::z());
        assert!((0.010 - 1e-9..=0.030 + 1e-9).contains(&depth), "{depth}");
    }

    #[test]
    fn place_hand_refuses_an_object_wider_than_the_stroke() {
        let mut b = Builder::new(0.003, 5);
        b.cuboid(
            Pose::translation(0.0, 0.0, 0.05),
            Vector::new(0.06, 0.03, 0.05),
        );
        let (cloud, index) = b.build();
        let samples: Vec<usize> = (0..cloud.len()).collect();
        let view = SceneView::new(&cloud, &index, &samples, VIEWPOINT).unwrap();
        let contact = cloud.points()[index.nearest_one(&Point::new(0.06, 0.0, 0.08)).index];
        let (gripper, config) = (GripperGeometry::default(), GeometricConfig::default());
        let hand = top_down_hand(0.0, 0.0);
        let closing = UnitVector::new_normalize(hand.closing());
        let around = AxisNeighborhood::gather(&view, &gripper, &config, contact, closing);
        let got = place_hand(&around, &gripper, &config, &hand);
        assert_eq!(got, Err(RejectReason::TooWide));
    }
}
