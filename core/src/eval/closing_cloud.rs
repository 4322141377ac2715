//! The closing simulation against a point cloud, for scenes whose shapes are unknown (`/evaluate`
//! with `cloud` instead of `scene`; DESIGN.md §7).
//!
//! The gripper boxes of [`GripperGeometry`] are tested against the points with the same stepping
//! as the shape variant ([`close_fingers`]): a point inside a part of the opened gripper is a
//! collision (the points between the pads are the object, as in eq. 2.12); a finger touches when
//! a point enters its box. The fingers start at the grasp's width plus
//! [`EvalConfig::opening_margin`], as in the shape variant. A pad touches the points within
//! `contact_band` of the first point it reaches; its contact is the one nearest the line of
//! action ([`crate::eval::first_contact`]), and the normal there is the mean of the touched
//! points' normals within [`crate::eval::first_contact::NORMAL_RADIUS`] of it (one estimated normal is too noisy to decide
//! force closure alone); normals are turned to face the pad (estimated normals carry no
//! reliable outward sign; the surface a pad touches faces it).
//! With per-point labels the touched object is the patch's majority label, and a finger reaching
//! table points (or a table plane, when given) is a collision; without labels the object is
//! unknown and `DifferentObjects` cannot be detected.

use crate::cloud::PointCloud;
use crate::cloud::index::PointIndex;
use crate::error::{Error, Result};
use crate::eval::closing::{check_pose, finger_at};
use crate::eval::first_contact::{nearest_line_of_action, within_normal_radius};
use crate::eval::stepping::{Side, Touch, close_fingers};
use crate::eval::verdict::{ClosingOutcome, Contact, EvalConfig, Verdict};
use crate::geometry::{OrientedBox, Plane};
use crate::grasp::Grasp;
use crate::gripper::GripperGeometry;
use crate::math::{Point, Pose, Real, UnitVector, Vector};
use crate::scene::{Label, Obstacle, TABLE_LABEL};

/// The evaluator over a cloud with normals (and optionally labels and the table plane).
#[derive(Debug)]
pub struct CloudEvaluator<'a> {
    points: &'a [Point],
    normals: &'a [Vector],
    labels: Option<&'a [Option<Label>]>,
    index: PointIndex,
    table: Option<Plane>,
    gripper: GripperGeometry,
    config: EvalConfig,
}

/// A point near the gripper: its coordinates in the TCP frame and its index in the cloud.
#[derive(Debug, Clone, Copy)]
struct Local {
    p: Point,
    index: usize,
}

impl<'a> CloudEvaluator<'a> {
    /// `labels`, when given, has one entry per point (`None`: unlabeled point, e.g. background).
    /// The cloud must carry normals: kNN PCA normals from preprocessing, or the sensor's.
    pub fn new(
        cloud: &'a PointCloud,
        labels: Option<&'a [Option<Label>]>,
        table: Option<Plane>,
        gripper: GripperGeometry,
        config: EvalConfig,
    ) -> Result<Self> {
        gripper.validate()?;
        config.validate()?;
        let normals = cloud.normals().ok_or_else(|| {
            Error::invalid(
                "cloud",
                "the cloud-only evaluator needs per-point normals; none were given",
            )
        })?;
        if let Some(l) = labels
            && l.len() != cloud.len()
        {
            return Err(Error::invalid(
                "labels",
                format!("{} labels for {} points", l.len(), cloud.len()),
            ));
        }
        let index = PointIndex::new(cloud.points())
            .ok_or_else(|| Error::Internal("k-d tree of a non-empty cloud".into()))?;
        Ok(Self {
            points: cloud.points(),
            normals,
            labels,
            index,
            table,
            gripper,
            config,
        })
    }

    pub fn evaluate(&self, grasp: &Grasp) -> Result<Verdict> {
        Ok(Verdict::from_closing(self.close(grasp)?, &self.config))
    }

    pub fn evaluate_all(&self, grasps: &[Grasp]) -> Result<Vec<Verdict>> {
        grasps
            .iter()
            .enumerate()
            .map(|(i, g)| {
                self.evaluate(g)
                    .map_err(|e| Error::invalid(format!("grasps[{i}]"), e.to_string()))
            })
            .collect()
    }

    fn label(&self, index: usize) -> Option<Label> {
        self.labels.and_then(|l| l[index])
    }

    fn obstacle(&self, index: usize) -> Option<Obstacle> {
        self.label(index).map(|l| {
            if l == TABLE_LABEL {
                Obstacle::Table
            } else {
                Obstacle::Object(l)
            }
        })
    }

    fn below_table(&self, b: &OrientedBox) -> bool {
        self.table
            .is_some_and(|t| b.corners().iter().any(|c| t.signed_distance(c) < 0.0))
    }

    /// The majority label of `patch` (ties to the smaller label); `None` without labels.
    fn majority(&self, patch: &[Local]) -> Option<Label> {
        let mut labels: Vec<Label> = patch.iter().filter_map(|l| self.label(l.index)).collect();
        labels.sort_unstable();
        let mut best: Option<(usize, Label)> = None;
        for run in labels.chunk_by(|a, b| a == b) {
            if best.is_none_or(|(n, _)| run.len() > n) {
                best = Some((run.len(), run[0]));
            }
        }
        best.map(|(_, l)| l)
    }

    pub fn close(&self, grasp: &Grasp) -> Result<ClosingOutcome> {
        check_pose(&grasp.pose)?;
        let pose = grasp.pose;
        let g = &self.gripper;
        let opening = self.config.opening(grasp.width, g.max_width);
        let half_open = 0.5 * opening;
        if g.parts_at(&pose, opening)
            .iter()
            .any(|b| self.below_table(b))
        {
            return Ok(ClosingOutcome::Collision(Some(Obstacle::Table)));
        }
        let (center, radius) = g.bounding_ball(0.0);
        let near: Vec<Local> = self
            .index
            .within(&(pose * center), radius)
            .into_iter()
            .map(|n| Local {
                p: pose.inverse_transform_point(&self.points[n.index]),
                index: n.index,
            })
            .collect();
        if let Some(hit) = near.iter().find(|l| g.nearest_part(opening, &l.p).1 <= 0.0) {
            return Ok(ClosingOutcome::Collision(self.obstacle(hit.index)));
        }
        // The object between the pads, ascending along the closing axis.
        let mut between: Vec<Local> = near
            .into_iter()
            .filter(|l| g.in_footprint(&l.p) && l.p.x.abs() < half_open)
            .collect();
        between.sort_by(|a, b| a.p.x.total_cmp(&b.p.x));
        let t = g.finger_thickness;
        let closing = close_fingers(half_open, self.config.step, |side, x| {
            let (finger_pose, cuboid) = finger_at(g, &pose, side, x);
            let finger = OrientedBox {
                pose: finger_pose,
                half_extents: cuboid.half_extents,
            };
            if self.below_table(&finger) {
                return Touch::Collision(Some(Obstacle::Table));
            }
            let (lo, hi) = match side {
                Side::Left => (x - t, x),
                Side::Right => (x, x + t),
            };
            let inside = slice_between(&between, lo, hi);
            if inside.is_empty() {
                return Touch::Free;
            }
            match self.majority(inside) {
                Some(TABLE_LABEL) => Touch::Collision(Some(Obstacle::Table)),
                label => Touch::Object(label),
            }
        });
        let locked = match closing {
            Ok(locked) => locked,
            Err(outcome) => return Ok(outcome),
        };
        let contacts = Side::BOTH.map(|side| self.contact(&pose, side, &between));
        let width = locked.pad_x[1] - locked.pad_x[0];
        Ok(if locked.objects[0] == locked.objects[1] {
            ClosingOutcome::Closed { contacts, width }
        } else {
            ClosingOutcome::DifferentObjects(contacts)
        })
    }

    /// The patch of the first points the pad of `side` reaches (`between` is sorted by x and
    /// non-empty once a pad has touched).
    fn contact(&self, pose: &Pose, side: Side, between: &[Local]) -> Contact {
        let band = self.config.contact_band;
        let patch = match side {
            Side::Left => {
                let first = between[0].p.x;
                slice_between(between, first, first + band)
            }
            Side::Right => {
                let first = between[between.len() - 1].p.x;
                slice_between(between, first - band, first)
            }
        };
        // Direction from the surface towards this pad (TCP frame → cloud frame).
        let towards_pad = pose.rotation * (Vector::x() * -side.advance());
        let facing = |n: Vector| if n.dot(&towards_pad) < 0.0 { -n } else { n };
        let first = nearest_line_of_action(patch.iter().map(|l| (l, [l.p.y, l.p.z])))
            .expect("a touched pad has a patch");
        let near_first = |l: &&Local| within_normal_radius([first.p.y, first.p.z], [l.p.y, l.p.z]);
        let normal = patch
            .iter()
            .filter(near_first)
            .fold(Vector::zeros(), |sum, l| {
                sum + facing(self.normals[l.index])
            });
        Contact {
            point: self.points[first.index],
            normal: UnitVector::try_new(normal, 1e-12)
                .unwrap_or_else(|| UnitVector::new_normalize(towards_pad)),
            object: self.majority(patch),
        }
    }
}

/// The run of `sorted` (ascending x) with x in [lo, hi].
fn slice_between(sorted: &[Local], lo: Real, hi: Real) -> &[Local] {
    let start = sorted.partition_point(|l| l.p.x < lo);
    let end = sorted.partition_point(|l| l.p.x <= hi);
    &sorted[start..end.max(start)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::closing::Evaluator;
    use crate::eval::verdict::VerdictReason;
    use crate::grasp::Grasp;
    use crate::rng::SplitMix64;
    use crate::testing::{box_on_table, scene, top_down};

    /// Points on the surface of an axis-aligned box (center `c`, half extents `h`) on a grid of
    /// `spacing`, with outward normals, labeled `label`.
    fn box_surface(
        c: Vector,
        h: Vector,
        spacing: Real,
        label: Label,
    ) -> (Vec<Point>, Vec<Vector>, Vec<Option<Label>>) {
        let (mut pts, mut nrm, mut lab) = (Vec::new(), Vec::new(), Vec::new());
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let nu = (2.0 * h[u] / spacing).round() as usize;
            let nv = (2.0 * h[v] / spacing).round() as usize;
            for sign in [-1.0, 1.0] {
                for i in 0..=nu {
                    for j in 0..=nv {
                        let mut p = c;
                        p[axis] += sign * h[axis];
                        p[u] += -h[u] + 2.0 * h[u] * i as Real / nu as Real;
                        p[v] += -h[v] + 2.0 * h[v] * j as Real / nv as Real;
                        let mut n = Vector::zeros();
                        n[axis] = sign;
                        pts.push(Point::from(p));
                        nrm.push(n);
                        lab.push(Some(label));
                    }
                }
            }
        }
        (pts, nrm, lab)
    }

    /// `grasp` opened to the gripper's maximum, so both variants start fully open.
    fn opened(grasp: Grasp) -> Grasp {
        Grasp {
            width: GripperGeometry::default().max_width,
            ..grasp
        }
    }

    #[test]
    fn the_cloud_variant_agrees_with_the_shapes_on_a_dense_box() {
        let h = Vector::new(0.02, 0.03, 0.04);
        let s = scene(vec![box_on_table(1, 0.0, 0.0, h)]);
        let (pts, nrm, lab) = box_surface(Vector::new(0.0, 0.0, h.z), h, 0.001, 1);
        let cloud = PointCloud::new(pts).unwrap().with_normals(nrm).unwrap();
        let g = GripperGeometry::default();
        let config = EvalConfig::default();
        let shapes = Evaluator::new(&s, g, config).unwrap();
        let table = Some(s.table.plane());
        let points = CloudEvaluator::new(&cloud, Some(&lab), table, g, config).unwrap();
        // Canonical grasps (centered, offset, on faces) agree exactly in reason and quality.
        // Yawed pads meet the box's edges, where the cloud's normal is a mean over both faces
        // and the shape's is one face's: the random sample below measures that difference.
        for (x, y, z, yaw) in [
            (0.0, 0.0, 0.06, 0.0),
            (0.005, -0.01, 0.07, std::f64::consts::FRAC_PI_2),
            (0.045, 0.0, 0.06, 0.0),
            (0.0, 0.0, 0.03, 0.0),
            (0.2, 0.0, 0.06, 0.3),
        ] {
            let grasp = opened(top_down(x, y, z, yaw));
            let (a, b) = (
                shapes.evaluate(&grasp).unwrap(),
                points.evaluate(&grasp).unwrap(),
            );
            assert_eq!(
                (a.reason, a.quality_mu),
                (b.reason, b.quality_mu),
                "{grasp:?}\n{a:?}\n{b:?}"
            );
        }
        // Random grasps: they differ only where a box edge lies within one sample spacing of
        // the pad's footprint boundary, where the 1 mm cloud and the exact surface may disagree.
        let mut rng = SplitMix64::new(4);
        let mut seen = std::collections::HashSet::new();
        let (n, mut same_reason, mut same_quality, mut closed) = (400, 0, 0, 0);
        let (mut close_contacts, mut close_normals) = (0, 0);
        for i in 0..n {
            let grasp = opened(top_down(
                rng.range(-0.04, 0.04),
                rng.range(-0.045, 0.045),
                rng.range(0.02, 0.12),
                rng.range(-0.6, 0.6)
                    + if i % 2 == 0 {
                        0.0
                    } else {
                        std::f64::consts::FRAC_PI_2
                    },
            ));
            let a = shapes.evaluate(&grasp).unwrap();
            let b = points.evaluate(&grasp).unwrap();
            same_reason += usize::from(a.reason == b.reason);
            same_quality += usize::from(a.quality_mu == b.quality_mu);
            if let (Some(ca), Some(cb)) = (a.contacts, b.contacts) {
                closed += 1;
                let pairs = ca.iter().zip(cb.iter());
                close_contacts += usize::from(
                    pairs
                        .clone()
                        .all(|(p, q)| (p.point - q.point).norm() < 2e-3),
                );
                close_normals += usize::from(
                    pairs
                        .clone()
                        .all(|(p, q)| p.normal.dot(&q.normal) > 10f64.to_radians().cos()),
                );
                let (wa, wb) = (a.closed_width.unwrap(), b.closed_width.unwrap());
                // The cloud's extreme point inside the footprint can sit one sample spacing short
                // of the surface's: at most one step per pad.
                assert!((wa - wb).abs() <= 2.0 * config.step + 1e-9, "{wa} vs {wb}");
            }
            seen.insert(a.reason);
        }
        eprintln!(
            "agreement: reason {same_reason}/{n}, quality {same_quality}/{n}, \
             contact points {close_contacts}/{closed}, normals {close_normals}/{closed}"
        );
        // Measured 391/400 reasons and 371/400 qualities. They part where a pad meets a box
        // edge: the shape's contact is the edge's first point with one face's normal, the
        // cloud's is the point nearest the line of action within its band with the mean of the
        // points' normals there (a sampled surface has no edge), so contact points and normals
        // at edges are reported above, not required to agree.
        assert!(
            same_reason as Real >= 0.97 * n as Real,
            "reasons agree on {same_reason}/{n}"
        );
        assert!(
            same_quality as Real >= 0.9 * n as Real,
            "qualities agree on {same_quality}/{n}"
        );
        assert!(closed >= 50, "only {closed} grasps closed");
        // The sample covers successes, collisions and misses.
        for r in [
            VerdictReason::Ok,
            VerdictReason::Collision,
            VerdictReason::NoContact,
        ] {
            assert!(seen.contains(&r), "no {r:?} among {seen:?}");
        }
    }

    #[test]
    fn a_cloud_without_normals_is_rejected() {
        let cloud = PointCloud::new(vec![Point::origin()]).unwrap();
        let err = CloudEvaluator::new(
            &cloud,
            None,
            None,
            GripperGeometry::default(),
            EvalConfig::default(),
        )
        .unwrap_err();
        assert!(err.to_string().contains("normals"), "{err}");
    }

    #[test]
    fn unlabeled_clouds_still_find_contacts() {
        let h = Vector::new(0.02, 0.03, 0.04);
        let (pts, nrm, _) = box_surface(Vector::new(0.0, 0.0, h.z), h, 0.002, 1);
        // Flip half of the normals: the sign of estimated normals is not trusted.
        let nrm: Vec<Vector> = nrm
            .iter()
            .enumerate()
            .map(|(i, n)| if i % 2 == 0 { -n } else { *n })
            .collect();
        let cloud = PointCloud::new(pts).unwrap().with_normals(nrm).unwrap();
        let e = CloudEvaluator::new(
            &cloud,
            None,
            None,
            GripperGeometry::default(),
            EvalConfig::default(),
        )
        .unwrap();
        let v = e.evaluate(&top_down(0.0, 0.0, 0.06, 0.0)).unwrap();
        assert_eq!(v.reason, VerdictReason::Ok, "{v:?}");
        assert_eq!(v.quality_mu, Some(0.2));
        assert_eq!(v.object, None);
    }
}
