//! Stable resting poses of a rigid object on a horizontal plane, from its convex hull.
//!
//! A rigid object rests on a plane on a face of its convex hull; the pose is quasi-statically
//! stable when the center of mass projects (along the face normal) inside that face (Goldberg,
//! Mirtich, Zhuang, Craig, Carlisle, Canny, "Part pose statistics: estimators and experiments",
//! IEEE T-RA 15(5), 1999, §II). Scanned meshes tessellate a flat side into many hull facets a
//! fraction of a degree apart, of which only the one under the center of mass would count;
//! facets whose normals lie within [`MERGE_ANGLE_DEG`] of each other are therefore merged into
//! one face (its normal the area-weighted mean), and the object rests on that face's lowest
//! hull vertices. Each stable face is drawn with probability proportional to the solid angle it
//! subtends at the center of mass, Goldberg et al.'s quasi-static estimate (the share of random
//! drop orientations whose center of mass lies above the face), normalized over the stable
//! faces: the flow from unstable faces into their stable neighbours is not traced.

use grasp_core::error::{Error, Result};
use grasp_core::math::parry::transformation::try_convex_hull;
use grasp_core::math::{Point, Pose, Real, Rotation, Vector};
use grasp_core::rng::SplitMix64;

/// Hull facets whose normals are within this angle form one resting face.
pub const MERGE_ANGLE_DEG: Real = 2.0;

/// Faces whose center-of-mass foot lies closer than this to the face's boundary (m) are not
/// counted as stable: a nudge would tip them.
const STABILITY_MARGIN: Real = 1e-4;

/// One stable way for an object to lie on the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestingPose {
    /// Rotation of the object frame that turns the face's outward normal to −z (down).
    pub rotation: Rotation,
    /// Height of the object's origin above the table when resting (m): the object frame's origin
    /// sits at (x, y, `height`) with the face's lowest vertices on z = 0.
    pub height: Real,
    /// Probability of this pose among the object's stable poses (they sum to 1).
    pub probability: Real,
}

impl RestingPose {
    /// The object's pose on the table plane z = 0 at (x, y), turned by `yaw` about +z.
    pub fn placed(&self, x: Real, y: Real, yaw: Real) -> Pose {
        let yaw = Rotation::from_axis_angle(&Vector::z_axis(), yaw);
        Pose::from_parts(Vector::new(x, y, self.height).into(), yaw * self.rotation)
    }
}

/// The stable resting poses of a solid with these surface `vertices` (object frame) and center
/// of mass `com`, most probable first.
pub fn stable_poses(vertices: &[Point], com: &Point) -> Result<Vec<RestingPose>> {
    let (hull, triangles) = try_convex_hull(vertices)
        .map_err(|e| Error::invalid("mesh", format!("no convex hull: {e:?}")))?;
    // Hull facets: unit normal, area, solid angle at the com.
    let mut facets: Vec<(Vector, Real, Real, [u32; 3])> = triangles
        .iter()
        .filter_map(|&t| {
            let [a, b, c] = t.map(|i| hull[i as usize]);
            let cross = (b - a).cross(&(c - a));
            let area = 0.5 * cross.norm();
            (area > 0.0).then(|| (cross / (2.0 * area), area, solid_angle(com, &a, &b, &c), t))
        })
        .collect();
    facets.sort_by(|x, y| y.1.total_cmp(&x.1));
    let cos_merge = MERGE_ANGLE_DEG.to_radians().cos();
    // Greedy clustering around the largest facets.
    let mut faces: Vec<Face> = Vec::new();
    for (n, area, omega, t) in facets {
        match faces.iter_mut().find(|f| f.seed.dot(&n) >= cos_merge) {
            Some(face) => face.add(n, area, omega, t),
            None => {
                let mut face = Face {
                    seed: n,
                    ..Face::default()
                };
                face.add(n, area, omega, t);
                faces.push(face);
            }
        }
    }
    let mut poses: Vec<RestingPose> = faces.iter().filter_map(|f| f.resting(&hull, com)).collect();
    let total: Real = poses.iter().map(|p| p.probability).sum();
    if poses.is_empty() || total.is_nan() || total <= 0.0 {
        return Err(Error::invalid(
            "mesh",
            "no stable resting face (center of mass outside every hull face)",
        ));
    }
    for p in &mut poses {
        p.probability /= total;
    }
    poses.sort_by(|a, b| b.probability.total_cmp(&a.probability));
    Ok(poses)
}

/// Draws a pose with the poses' probabilities.
pub fn draw<'a>(poses: &'a [RestingPose], rng: &mut SplitMix64) -> Option<&'a RestingPose> {
    let mut u = rng.uniform();
    for p in poses {
        if u < p.probability {
            return Some(p);
        }
        u -= p.probability;
    }
    poses.last()
}

#[derive(Debug, Default)]
struct Face {
    seed: Vector,
    weighted_normal: Vector,
    solid_angle: Real,
    triangles: Vec<[u32; 3]>,
}

impl Face {
    fn add(&mut self, n: Vector, area: Real, omega: Real, t: [u32; 3]) {
        self.weighted_normal += n * area;
        self.solid_angle += omega;
        self.triangles.push(t);
    }

    /// The resting pose on this face when the com's foot lies inside it.
    fn resting(&self, hull: &[Point], com: &Point) -> Option<RestingPose> {
        let n = self.weighted_normal.try_normalize(1e-12)?;
        // The support plane along n (the face's outermost hull point) and the face's polygon
        // projected onto it, in a basis (e1, e2) of the plane.
        let e1 = n.cross(&if n.x.abs() < 0.9 {
            Vector::x()
        } else {
            Vector::y()
        });
        let e1 = e1.normalize();
        let e2 = n.cross(&e1);
        let flat = |p: &Point| (p.coords.dot(&e1), p.coords.dot(&e2));
        let mut points: Vec<(Real, Real)> = self
            .triangles
            .iter()
            .flatten()
            .map(|&i| flat(&hull[i as usize]))
            .collect();
        let polygon = convex_hull_2d(&mut points);
        if polygon.len() < 3 || !inside(&polygon, flat(com), STABILITY_MARGIN) {
            return None;
        }
        let rotation = Rotation::rotation_between(&n, &-Vector::z())
            .unwrap_or_else(|| Rotation::from_axis_angle(&Vector::x_axis(), std::f64::consts::PI));
        let lowest = hull
            .iter()
            .map(|p| (rotation * p).z)
            .fold(Real::INFINITY, Real::min);
        Some(RestingPose {
            rotation,
            height: -lowest,
            probability: self.solid_angle,
        })
    }
}

/// Solid angle of triangle (a, b, c) seen from `o` (Van Oosterom & Strackee, "The solid angle of
/// a plane triangle", IEEE T-BME 30(2), 1983).
fn solid_angle(o: &Point, a: &Point, b: &Point, c: &Point) -> Real {
    let (r1, r2, r3) = (a - o, b - o, c - o);
    let (l1, l2, l3) = (r1.norm(), r2.norm(), r3.norm());
    let numerator = r1.dot(&r2.cross(&r3));
    let denominator = l1 * l2 * l3 + r1.dot(&r2) * l3 + r1.dot(&r3) * l2 + r2.dot(&r3) * l1;
    (2.0 * numerator.atan2(denominator)).abs()
}

/// Counter-clockwise convex hull of 2-D points (Andrew's monotone chain), sorting `points`.
fn convex_hull_2d(points: &mut [(Real, Real)]) -> Vec<(Real, Real)> {
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let cross = |o: (Real, Real), a: (Real, Real), b: (Real, Real)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(Real, Real)> = Vec::with_capacity(points.len() + 1);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(Real, Real)>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Whether `p` lies inside the counter-clockwise convex `polygon`, at least `margin` from every
/// edge.
fn inside(polygon: &[(Real, Real)], p: (Real, Real), margin: Real) -> bool {
    (0..polygon.len()).all(|i| {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        let (ex, ey) = (b.0 - a.0, b.1 - a.1);
        let length = (ex * ex + ey * ey).sqrt();
        length > 0.0 && (ex * (p.1 - a.1) - ey * (p.0 - a.0)) / length >= margin
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_core::scene::shape::{ObjectShape, box_mesh};
    use grasp_core::testing::u_channel;

    fn vertices(shape: &ObjectShape) -> Vec<Point> {
        match shape {
            ObjectShape::Mesh(m) => m.vertices().to_vec(),
            _ => unreachable!("a mesh fixture"),
        }
    }

    #[test]
    fn a_box_rests_on_its_six_faces_by_solid_angle() {
        let h = Vector::new(0.01, 0.02, 0.04);
        let poses = stable_poses(&vertices(&box_mesh(h)), &Point::origin()).unwrap();
        assert_eq!(poses.len(), 6);
        let total: Real = poses.iter().map(|p| p.probability).sum();
        assert!((total - 1.0).abs() < 1e-12);
        // The two largest faces (normal ±x, 0.04 × 0.08) subtend the largest solid angles: the
        // box lies flat most often, at height 0.01.
        assert!((poses[0].height - 0.01).abs() < 1e-12 && (poses[1].height - 0.01).abs() < 1e-12);
        assert!((poses[5].height - 0.04).abs() < 1e-12);
        assert!(poses[0].probability > poses[2].probability);
        assert!(poses[2].probability > poses[4].probability);
        // A cube: six faces of solid angle 4π/6 each.
        let cube =
            stable_poses(&vertices(&box_mesh(Vector::repeat(0.02))), &Point::origin()).unwrap();
        assert!(
            cube.iter()
                .all(|p| (p.probability - 1.0 / 6.0).abs() < 1e-9)
        );
        for p in &poses {
            let placed = p.placed(0.1, -0.2, 0.7);
            let lowest = vertices(&box_mesh(h))
                .iter()
                .map(|v| (placed * v).z)
                .fold(Real::INFINITY, Real::min);
            assert!(lowest.abs() < 1e-12, "lowest z {lowest}");
        }
    }

    #[test]
    fn faces_the_center_of_mass_overhangs_are_unstable() {
        // A U channel's hull is its bounding box: six stable faces with the mass inside; with the
        // mass (hypothetically) beyond the +x side only the ±x faces hold it.
        let u = u_channel(0.05, 0.006, 0.05, 0.03);
        let v = vertices(&u);
        let centered = stable_poses(&v, &Point::new(0.0, 0.0, 0.02)).unwrap();
        assert_eq!(centered.len(), 6);
        let shifted = stable_poses(&v, &Point::new(0.06, 0.0, 0.02)).unwrap();
        assert_eq!(shifted.len(), 2);
        for p in &shifted {
            let down = p.rotation.inverse() * -Vector::z();
            assert!(down.x.abs() > 1.0 - 1e-12, "{down:?}");
        }
        let mut rng = SplitMix64::new(1);
        let mut seen = vec![0; centered.len()];
        for _ in 0..6000 {
            let p = draw(&centered, &mut rng).unwrap();
            seen[centered.iter().position(|q| q == p).unwrap()] += 1;
        }
        for (p, n) in centered.iter().zip(&seen) {
            let expected = p.probability * 6000.0;
            assert!(
                (*n as Real - expected).abs() < 5.0 * expected.sqrt() + 1.0,
                "{n} vs {expected}"
            );
        }
    }
}
