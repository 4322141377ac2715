//! Table-plane estimate by RANSAC (Fischler & Bolles 1981), DESIGN.md §4 stage 5: the plane is
//! removed from the cloud before sampling and kept as an obstacle for the scene constraints of
//! eq. 2.12.
//!
//! Hypotheses are planes through 3 random points, scored by their inlier count on a fixed random
//! subset of the cloud (a sample of 20 000 estimates the inlier fraction to about ±0.4 %, one
//! binomial standard deviation at 50 %, which is enough to rank hypotheses and keeps each one
//! O(1) in the cloud size). The iteration count adapts to the best inlier ratio w found so far,
//! k = ln(1 − confidence) / ln(1 − w³) (Hartley & Zisserman, Multiple View Geometry, §4.7.1).
//! The winner is refined by least squares (PCA of its inliers on the whole cloud).

use crate::cloud::PointCloud;
use crate::error::{Error, Result};
use crate::geometry::Plane;
use crate::math::{Point, Real, UnitVector, Vector, na};
use crate::rng::SplitMix64;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RansacConfig {
    /// Largest point–plane distance of an inlier (m). 0.008 m is about 3σ of the
    /// low-light depth noise (σ = 3 mm), so nearly all true table points count.
    pub distance_threshold: Real,
    /// Upper bound on the hypotheses drawn, whatever the adaptive count says.
    pub max_iterations: usize,
    /// The plane must hold at least this fraction of the points, or no table is reported. A
    /// floor against fitting an object face when the table is out of view, not a tuned value.
    pub min_inlier_fraction: Real,
    /// Probability of drawing at least one all-inlier sample, for the adaptive count.
    pub confidence: Real,
    /// `(up, max_tilt)`: only planes whose normal is within `max_tilt` (rad, in [0, π/2]) of
    /// ±`up` are accepted, e.g. to prefer the table over a wall.
    pub max_tilt_from: Option<(UnitVector, Real)>,
    /// Points the hypotheses are scored on (all of them when the cloud is smaller).
    pub score_sample: usize,
    /// A hypothesis with more than this fraction of the scored points [`BEHIND_NEAR`] to
    /// [`BEHIND_FAR`] beyond it (on the side away from the camera) supports nothing and is not
    /// the table. A door leaf or a cabinet front seen by a low camera is often the dominant
    /// plane of its view (the shipped door example: 16 000 of 30 000 points on the leaf, 12 000 on
    /// the table), and the table behind it leaves 26 % of the points more than 2 cm beyond it;
    /// the true table has none there.
    pub max_behind_fraction: Real,
}

/// Nearest distance (m) beyond a plane that counts against it as a support: depth noise
/// (σ = 3 mm at 0.7 m, growing with depth², 14 mm at 1.5 m) keeps a table's own points nearer.
pub const BEHIND_NEAR: Real = 0.05;

/// Farthest distance (m) beyond a plane that counts against it: a floor seen past a worktable's
/// edge lies 0.6 m or more below it, and does not.
pub const BEHIND_FAR: Real = 0.4;

impl Default for RansacConfig {
    fn default() -> Self {
        Self {
            distance_threshold: 0.008,
            max_iterations: 1000,
            min_inlier_fraction: 0.1,
            confidence: 0.999,
            max_tilt_from: None,
            score_sample: 20_000,
            max_behind_fraction: 0.05,
        }
    }
}

impl RansacConfig {
    pub fn validate(&self) -> Result<()> {
        let (t, f, c) = (
            self.distance_threshold,
            self.min_inlier_fraction,
            self.confidence,
        );
        let tilt_ok = self.max_tilt_from.is_none_or(|(up, tilt)| {
            up.iter().all(|v| v.is_finite()) && (0.0..=std::f64::consts::FRAC_PI_2).contains(&tilt)
        });
        let problem = if !(t.is_finite() && t > 0.0) {
            Some((
                "distance_threshold",
                format!("must be a positive finite length, got {t} m"),
            ))
        } else if self.max_iterations == 0 {
            Some(("max_iterations", "must be at least 1".to_owned()))
        } else if !(f > 0.0 && f <= 1.0) {
            Some(("min_inlier_fraction", format!("must be in (0, 1], got {f}")))
        } else if !(c > 0.0 && c < 1.0) {
            Some(("confidence", format!("must be in (0, 1), got {c}")))
        } else if !tilt_ok {
            let tilt = self.max_tilt_from.map_or(0.0, |(_, t)| t);
            Some((
                "max_tilt_from",
                format!("tilt must be in [0, π/2] rad and up finite, got {tilt} rad"),
            ))
        } else if !(0.0..=1.0).contains(&self.max_behind_fraction) {
            Some((
                "max_behind_fraction",
                format!("must be in [0, 1], got {}", self.max_behind_fraction),
            ))
        } else if self.score_sample < 3 {
            Some((
                "score_sample",
                format!("must be at least 3, got {}", self.score_sample),
            ))
        } else {
            None
        };
        match problem {
            Some((field, reason)) => Err(Error::invalid(format!("ransac.{field}"), reason)),
            None => Ok(()),
        }
    }
}

/// The estimated plane (normal towards the viewpoint) and the indices of its inliers.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneFit {
    pub plane: Plane,
    pub inliers: Vec<usize>,
}

/// The dominant plane of `points`, or `Ok(None)` when no plane holds `min_inlier_fraction` of
/// them (or there are fewer than 3 points). Deterministic given the state of `rng`.
pub fn fit_table_plane(
    points: &[Point],
    config: &RansacConfig,
    viewpoint: &Point,
    rng: &mut SplitMix64,
) -> Result<Option<PlaneFit>> {
    config.validate()?;
    if points.len() < 3 {
        return Ok(None);
    }
    let sample = ScoreSample::draw(points, config.score_sample, rng);
    let t = config.distance_threshold;
    let tilt_ok = |n: &UnitVector| match config.max_tilt_from {
        Some((up, tilt)) => n.dot(&up).abs() >= tilt.cos() - 1e-12,
        None => true,
    };

    let m = sample.len();
    let max_behind = config.max_behind_fraction * m as Real;
    let min_inliers = config.min_inlier_fraction * m as Real;
    // The best hypothesis that supports (nothing lies beyond it), and the best of any; the
    // latter answers only when no hypothesis supports (a cloud with points all around).
    let mut supporting: Option<(Plane, usize)> = None;
    let mut any: Option<(Plane, usize)> = None;
    let mut needed = config.max_iterations;
    let mut iteration = 0;
    while iteration < needed.min(config.max_iterations) {
        iteration += 1;
        let (a, b, c) = distinct_triple(m, rng);
        let Some(plane) = plane_through(&sample.point(a), &sample.point(b), &sample.point(c))
        else {
            continue;
        };
        if !tilt_ok(&plane.normal) {
            continue;
        }
        let count = sample.count_inliers(&plane, t);
        let better = |best: &Option<(Plane, usize)>| best.is_none_or(|(_, n)| count > n);
        // The adaptive count follows the supporting hypotheses only: a dominant plane that
        // supports nothing (the leaf) must not stop the search before the table is drawn.
        if better(&any) {
            any = Some((plane, count));
        }
        // A support must hold the table's share of the points (a plane along the cloud's far
        // boundary supports everything and holds nothing); its test costs a pass too, so it
        // runs only on a would-be best.
        if better(&supporting)
            && count as Real >= min_inliers
            && sample.count_behind(&plane.facing(viewpoint)) as Real <= max_behind
        {
            supporting = Some((plane, count));
            needed = adaptive_iterations(count as Real / m as Real, config.confidence);
        }
    }
    let Some((mut plane, _)) = supporting.or(any) else {
        return Ok(None);
    };

    // Two least-squares rounds: the first moves the plane from the 3-point hypothesis to the
    // inlier centroid, the second re-fits on the inliers of the refined plane.
    let mut inliers = inliers_of(points, &plane, t);
    for _ in 0..2 {
        match refit(points, &inliers) {
            Some(refined) if tilt_ok(&refined.normal) => {
                plane = refined;
                inliers = inliers_of(points, &plane, t);
            }
            _ => break,
        }
    }
    if (inliers.len() as Real) < config.min_inlier_fraction * points.len() as Real {
        return Ok(None);
    }
    Ok(Some(PlaneFit {
        plane: plane.facing(viewpoint),
        inliers,
    }))
}

/// How a cloud splits around a plane.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneSplit {
    /// Points more than `margin` above the plane (on its normal's side): the objects.
    pub above: Option<PointCloud>,
    /// Points within `margin` of the plane (the table itself).
    pub on_plane: usize,
    /// Points more than `margin` below it (under the table: noise or the floor), dropped.
    pub below: usize,
}

/// Splits `cloud` by signed distance to `plane`. Takes a plane rather than a [`PlaneFit`] so a
/// table given in the request is handled the same way as an estimated one.
pub fn split_by_plane(cloud: &PointCloud, plane: &Plane, margin: Real) -> Result<PlaneSplit> {
    if !(margin.is_finite() && margin >= 0.0) {
        return Err(Error::invalid(
            "plane margin",
            format!("must be a non-negative finite length, got {margin} m"),
        ));
    }
    let (mut on_plane, mut below) = (0, 0);
    let mut keep = Vec::new();
    for (i, p) in cloud.points().iter().enumerate() {
        let d = plane.signed_distance(p);
        if d > margin {
            keep.push(i);
        } else if d >= -margin {
            on_plane += 1;
        } else {
            below += 1;
        }
    }
    Ok(PlaneSplit {
        above: cloud.select(&keep),
        on_plane,
        below,
    })
}

/// k = ln(1 − confidence) / ln(1 − w³), saturating at `usize::MAX` for tiny w.
fn adaptive_iterations(w: Real, confidence: Real) -> usize {
    let all_inliers = w.powi(3);
    if all_inliers >= 1.0 {
        return 1;
    }
    let k = (1.0 - confidence).ln() / (1.0 - all_inliers).ln();
    if k.is_finite() {
        k.ceil().max(1.0) as usize
    } else {
        usize::MAX
    }
}

/// Three distinct indices below `m` (m ≥ 3).
fn distinct_triple(m: usize, rng: &mut SplitMix64) -> (usize, usize, usize) {
    let a = rng.below(m);
    let mut b = rng.below(m - 1);
    if b >= a {
        b += 1;
    }
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let mut c = rng.below(m - 2);
    if c >= lo {
        c += 1;
    }
    if c >= hi {
        c += 1;
    }
    (a, b, c)
}

/// The plane through three points; `None` when they are (nearly) collinear.
fn plane_through(a: &Point, b: &Point, c: &Point) -> Option<Plane> {
    let (u, v) = (b - a, c - a);
    let n = u.cross(&v);
    // |u × v| = |u||v| sin θ: reject samples within ~0.06° of collinear, whose normal is noise.
    if n.norm() <= 1e-3 * u.norm() * v.norm() {
        return None;
    }
    Some(Plane::through(a, UnitVector::new_normalize(n)))
}

fn inliers_of(points: &[Point], plane: &Plane, t: Real) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| plane.signed_distance(&points[i]).abs() <= t)
        .collect()
}

/// Least-squares plane of the points at `indices`: through their centroid, normal along the
/// covariance's smallest-eigenvalue eigenvector. `None` for fewer than 3 points.
fn refit(points: &[Point], indices: &[usize]) -> Option<Plane> {
    if indices.len() < 3 {
        return None;
    }
    // Moments about the first point, so that far-from-origin clouds do not lose precision.
    let origin = points[indices[0]];
    let mut sum = Vector::zeros();
    let mut outer = na::Matrix3::<Real>::zeros();
    for &i in indices {
        let q = points[i] - origin;
        sum += q;
        outer += q * q.transpose();
    }
    let n = indices.len() as Real;
    let mean = sum / n;
    let covariance = outer / n - mean * mean.transpose();
    let eigen = na::SymmetricEigen::new(covariance);
    let smallest = eigen.eigenvalues.imin();
    let normal = eigen.eigenvectors.column(smallest).into_owned();
    let normal = UnitVector::try_new(normal, 1e-9)?;
    Some(Plane::through(&(origin + mean), normal))
}

/// A fixed random subset of the cloud in flat arrays, for scoring hypotheses.
#[derive(Debug)]
struct ScoreSample {
    xs: Vec<Real>,
    ys: Vec<Real>,
    zs: Vec<Real>,
}

impl ScoreSample {
    fn draw(points: &[Point], size: usize, rng: &mut SplitMix64) -> Self {
        let chosen: Vec<usize> = if size >= points.len() {
            (0..points.len()).collect()
        } else {
            // Partial Fisher–Yates: `size` distinct indices.
            let mut all: Vec<usize> = (0..points.len()).collect();
            for i in 0..size {
                let j = i + rng.below(all.len() - i);
                all.swap(i, j);
            }
            all.truncate(size);
            all
        };
        Self {
            xs: chosen.iter().map(|&i| points[i].x).collect(),
            ys: chosen.iter().map(|&i| points[i].y).collect(),
            zs: chosen.iter().map(|&i| points[i].z).collect(),
        }
    }

    fn len(&self) -> usize {
        self.xs.len()
    }

    fn point(&self, i: usize) -> Point {
        Point::new(self.xs[i], self.ys[i], self.zs[i])
    }

    /// Points from [`BEHIND_NEAR`] to [`BEHIND_FAR`] on the far side of `plane` (its normal
    /// faces the camera).
    fn count_behind(&self, plane: &Plane) -> usize {
        let (nx, ny, nz, d) = (plane.normal.x, plane.normal.y, plane.normal.z, plane.d);
        self.xs
            .iter()
            .zip(&self.ys)
            .zip(&self.zs)
            .map(|((&x, &y), &z)| {
                let depth = -(nx * x + ny * y + nz * z + d);
                usize::from((BEHIND_NEAR..=BEHIND_FAR).contains(&depth))
            })
            .sum()
    }

    fn count_inliers(&self, plane: &Plane, t: Real) -> usize {
        let (nx, ny, nz, d) = (plane.normal.x, plane.normal.y, plane.normal.z, plane.d);
        self.xs
            .iter()
            .zip(&self.ys)
            .zip(&self.zs)
            .map(|((&x, &y), &z)| usize::from((nx * x + ny * y + nz * z + d).abs() <= t))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Two unit vectors spanning the plane orthogonal to `n`.
    fn tangents(n: &Vector) -> (Vector, Vector) {
        let helper = if n.x.abs() < 0.9 {
            Vector::x()
        } else {
            Vector::y()
        };
        let u = n.cross(&helper).normalize();
        (u, n.cross(&u))
    }

    /// `inliers` noisy points on the plane through `center` with normal `n` (a 1 m square) and
    /// `outliers` uniform in the cube of side 1 m around `center`.
    fn scene(
        rng: &mut SplitMix64,
        n: &Vector,
        center: &Point,
        inliers: usize,
        outliers: usize,
        sigma: Real,
    ) -> Vec<Point> {
        let (u, v) = tangents(n);
        let mut points: Vec<Point> = (0..inliers)
            .map(|_| {
                center
                    + u * rng.range(-0.5, 0.5)
                    + v * rng.range(-0.5, 0.5)
                    + n * (sigma * rng.normal())
            })
            .collect();
        points.extend((0..outliers).map(|_| {
            center
                + Vector::new(
                    rng.range(-0.5, 0.5),
                    rng.range(-0.5, 0.5),
                    rng.range(-0.5, 0.5),
                )
        }));
        points
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        // 60 % inliers with 2 mm noise, 40 % outliers: the refined plane is within 2° and 3 mm.
        #[test]
        fn recovers_a_known_plane(seed in any::<u64>(), offset in -1.5f64..1.5) {
            let mut rng = SplitMix64::new(seed);
            let n = rng.unit_vector();
            let center = Point::from(n * -offset);
            let points = scene(&mut rng, &n, &center, 3000, 2000, 0.002);
            let viewpoint = center + n;
            let fit = fit_table_plane(&points, &RansacConfig::default(), &viewpoint, &mut rng)
                .unwrap()
                .expect("a plane holding 60 % of the points");
            let angle = fit.plane.normal.dot(&n).clamp(-1.0, 1.0).acos();
            prop_assert!(angle < 2f64.to_radians(), "normal off by {}°", angle.to_degrees());
            prop_assert!(fit.plane.signed_distance(&center).abs() < 0.003);
            prop_assert!(fit.plane.signed_distance(&viewpoint) > 0.0);
            // Inliers: nearly all 3000 plane points (the 4σ band holds 99.99 % of them) plus
            // the outliers that happen to fall within 8 mm (~1.6 % of 2000).
            prop_assert!((2950..3100).contains(&fit.inliers.len()), "{} inliers", fit.inliers.len());
        }
    }

    #[test]
    fn same_seed_same_fit() {
        let mut rng = SplitMix64::new(5);
        let points = scene(
            &mut rng,
            &Vector::z(),
            &Point::new(0.0, 0.0, 0.8),
            2000,
            2000,
            0.003,
        );
        let run = |seed| {
            let mut rng = SplitMix64::new(seed);
            fit_table_plane(
                &points,
                &RansacConfig::default(),
                &Point::origin(),
                &mut rng,
            )
            .unwrap()
            .unwrap()
        };
        assert_eq!(run(9), run(9));
        // The camera at the origin looks down +z at the table at z = 0.8: normal towards it.
        assert!(run(9).plane.normal.z < -0.999);
    }

    #[test]
    fn tilt_limit_prefers_the_table_over_a_larger_wall() {
        let mut rng = SplitMix64::new(8);
        let mut points = scene(
            &mut rng,
            &Vector::x(),
            &Point::new(0.3, 0.0, 1.0),
            3000,
            0,
            0.002,
        );
        // The table ends before the wall (x < 0.25): nothing lies behind the wall.
        points.extend(scene(
            &mut rng,
            &Vector::z(),
            &Point::new(-0.25, 0.0, 1.2),
            1500,
            0,
            0.002,
        ));
        let view = Point::origin();
        let free = fit_table_plane(&points, &RansacConfig::default(), &view, &mut rng)
            .unwrap()
            .unwrap();
        assert!(
            free.plane.normal.x.abs() > 0.999,
            "largest plane is the wall"
        );
        let config = RansacConfig {
            max_tilt_from: Some((Vector::z_axis(), 10f64.to_radians())),
            ..RansacConfig::default()
        };
        let table = fit_table_plane(&points, &config, &view, &mut rng)
            .unwrap()
            .unwrap();
        assert!(table.plane.normal.z < -0.999);
        assert!((table.plane.signed_distance(&Point::new(0.0, 0.0, 1.2))).abs() < 0.002);
    }

    #[test]
    fn a_larger_plane_with_the_table_behind_it_is_not_the_table() {
        // A door leaf facing the camera (z = 1, standing on the table: y from −0.8 to 0.2) and
        // the table (y = 0.2, z from 0.7 to 1.7): a third of the table lies behind the leaf.
        let mut rng = SplitMix64::new(5);
        let mut points = scene(
            &mut rng,
            &Vector::z(),
            &Point::new(0.0, -0.3, 1.0),
            3000,
            0,
            0.002,
        );
        points.extend(scene(
            &mut rng,
            &Vector::y(),
            &Point::new(0.0, 0.2, 1.2),
            1500,
            0,
            0.002,
        ));
        let fit = fit_table_plane(
            &points,
            &RansacConfig::default(),
            &Point::origin(),
            &mut rng,
        )
        .unwrap()
        .unwrap();
        assert!(fit.plane.normal.y.abs() > 0.999, "{:?}", fit.plane);
        // Without the support test the leaf, the larger plane, wins.
        let config = RansacConfig {
            max_behind_fraction: 1.0,
            ..RansacConfig::default()
        };
        let leaf = fit_table_plane(&points, &config, &Point::origin(), &mut rng)
            .unwrap()
            .unwrap();
        assert!(leaf.plane.normal.z.abs() > 0.999, "{:?}", leaf.plane);
    }

    #[test]
    fn no_plane_when_the_fraction_is_not_reached() {
        let mut rng = SplitMix64::new(3);
        let points = scene(&mut rng, &Vector::z(), &Point::origin(), 200, 3000, 0.002);
        let config = RansacConfig {
            min_inlier_fraction: 0.3,
            ..RansacConfig::default()
        };
        assert!(
            fit_table_plane(&points, &config, &Point::origin(), &mut rng)
                .unwrap()
                .is_none()
        );
        let few = [Point::origin(), Point::new(1.0, 0.0, 0.0)];
        assert!(
            fit_table_plane(&few, &config, &Point::origin(), &mut rng)
                .unwrap()
                .is_none()
        );
        let collinear: Vec<Point> = (0..50).map(|i| Point::new(i as Real, 0.0, 0.0)).collect();
        assert!(
            fit_table_plane(&collinear, &config, &Point::origin(), &mut rng)
                .unwrap()
                .is_none()
        );
    }

    #[test]
    fn invalid_configs_are_errors() {
        let mut rng = SplitMix64::new(1);
        let points = vec![Point::origin(); 10];
        let breakers: [fn(&mut RansacConfig); 6] = [
            |c| c.distance_threshold = 0.0,
            |c| c.max_iterations = 0,
            |c| c.min_inlier_fraction = 1.5,
            |c| c.confidence = 1.0,
            |c| c.max_tilt_from = Some((Vector::z_axis(), 2.0)),
            |c| c.score_sample = 2,
        ];
        for breaker in breakers {
            let mut config = RansacConfig::default();
            breaker(&mut config);
            let result = fit_table_plane(&points, &config, &Point::origin(), &mut rng);
            assert!(result.is_err(), "{config:?}");
        }
    }

    #[test]
    fn adaptive_count_follows_the_formula() {
        // w = 0.5, p = 0.99: ln(0.01) / ln(1 - 0.125) = 34.5 -> 35.
        assert_eq!(adaptive_iterations(0.5, 0.99), 35);
        assert_eq!(adaptive_iterations(1.0, 0.99), 1);
        assert_eq!(adaptive_iterations(0.0, 0.99), usize::MAX);
    }

    #[test]
    fn split_counts_and_keeps_the_objects() {
        let plane = Plane::new(Vector::z(), 0.0).unwrap();
        let points = vec![
            Point::new(0.0, 0.0, 0.05),
            Point::new(0.0, 0.0, 0.003),
            Point::new(0.0, 0.0, -0.003),
            Point::new(0.0, 0.0, -0.2),
        ];
        let cloud = PointCloud::new(points).unwrap();
        let split = split_by_plane(&cloud, &plane, 0.005).unwrap();
        assert_eq!(split.above.unwrap().points(), &[Point::new(0.0, 0.0, 0.05)]);
        assert_eq!((split.on_plane, split.below), (2, 1));
        let none = split_by_plane(&cloud, &plane, 1.0).unwrap();
        assert!(none.above.is_none());
        assert!(split_by_plane(&cloud, &plane, -0.1).is_err());
    }
}
