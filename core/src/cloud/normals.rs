//! Surface normals by kNN PCA (DESIGN.md §4 stage 6), used by the contact condition n·s > 0 of
//! eq. 2.12 and by the PPF features of eq. 2.8.
//!
//! The normal at a point is the eigenvector of the smallest eigenvalue of its k-neighborhood's
//! covariance (the least-squares plane's normal; Hoppe et al., SIGGRAPH 1992), turned so that
//! n · (viewpoint − p) > 0: a depth camera only sees surfaces that face it.

use crate::cloud::index::PointIndex;
use crate::error::{Error, Result};
use crate::math::{Point, Real, Vector, na};
use rayon::prelude::*;

/// Largest accepted neighborhood: normals cost O(k) per point, and k comes from configuration.
pub const MAX_K: usize = 256;

/// A neighborhood whose second spread is below this fraction of its first (variance ratio
/// λ₁/λ₂, i.e. a spread ratio of 1 %) is a line: its smallest eigenvector is arbitrary.
const LINE_RATIO: Real = 1e-4;

/// Neighborhoods whose largest variance is below this (m², i.e. a 1 µm spread) are one point.
const POINT_VARIANCE: Real = 1e-12;

/// One camera-facing unit normal per point of `points`, from its `k` nearest neighbors (the
/// point included). Errors when `k` is not in 3..=[`MAX_K`].
pub fn estimate_normals(points: &[Point], k: usize, viewpoint: &Point) -> Result<Vec<Vector>> {
    estimate_normals_at(points, points, k, viewpoint)
}

/// Normals at `queries` (e.g. the FPS samples) from their `k` nearest neighbors in `cloud`
/// (e.g. the denser voxel cloud), camera-facing.
pub fn estimate_normals_at(
    cloud: &[Point],
    queries: &[Point],
    k: usize,
    viewpoint: &Point,
) -> Result<Vec<Vector>> {
    check_k(k)?;
    match PointIndex::new(cloud) {
        Some(index) => estimate_normals_with_index(&index, cloud, queries, k, viewpoint),
        None => Ok(queries
            .iter()
            .map(|q| view_direction(q, viewpoint))
            .collect()),
    }
}

/// As [`estimate_normals_at`], reusing an index built over `cloud` (the same slice).
pub fn estimate_normals_with_index(
    index: &PointIndex,
    cloud: &[Point],
    queries: &[Point],
    k: usize,
    viewpoint: &Point,
) -> Result<Vec<Vector>> {
    check_k(k)?;
    if index.len() != cloud.len() {
        return Err(Error::Internal(format!(
            "normals: index over {} points used with a cloud of {}",
            index.len(),
            cloud.len()
        )));
    }
    // Each normal depends on its own neighborhood only: in parallel, in query order.
    Ok(queries
        .par_iter()
        .map(|q| {
            let neighbors: Vec<Point> =
                index.nearest(q, k).iter().map(|n| cloud[n.index]).collect();
            normal_of(q, &neighbors, viewpoint)
        })
        .collect())
}

fn check_k(k: usize) -> Result<()> {
    if !(3..=MAX_K).contains(&k) {
        return Err(Error::invalid(
            "normals k",
            format!("must be in 3..={MAX_K} (a plane needs 3 points), got {k}"),
        ));
    }
    Ok(())
}

/// The camera-facing PCA normal at `q` of `neighbors`, with fallbacks for degenerate
/// neighborhoods: fewer than 3 points or all coincident → the view direction; collinear → the
/// direction perpendicular to the line nearest to the view direction.
fn normal_of(q: &Point, neighbors: &[Point], viewpoint: &Point) -> Vector {
    if neighbors.len() < 3 {
        return view_direction(q, viewpoint);
    }
    // Moments about the query point: neighbors are near it, so no precision is lost far from
    // the origin.
    let mut sum = Vector::zeros();
    let mut outer = na::Matrix3::<Real>::zeros();
    for p in neighbors {
        let d = p - q;
        sum += d;
        outer += d * d.transpose();
    }
    let n = neighbors.len() as Real;
    let mean = sum / n;
    let covariance = outer / n - mean * mean.transpose();
    let eigen = na::SymmetricEigen::new(covariance);
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let [_, middle, largest] = order.map(|i| eigen.eigenvalues[i]);
    if largest <= POINT_VARIANCE {
        return view_direction(q, viewpoint);
    }
    let toward = viewpoint - q;
    let normal = if middle <= LINE_RATIO * largest {
        let line = eigen.eigenvectors.column(order[2]).into_owned();
        let perpendicular = toward - line * line.dot(&toward);
        match perpendicular.try_normalize(1e-12) {
            Some(p) => p,
            None => return view_direction(q, viewpoint),
        }
    } else {
        eigen.eigenvectors.column(order[0]).normalize()
    };
    if normal.dot(&toward) < 0.0 {
        -normal
    } else {
        normal
    }
}

/// The unit vector from `q` towards the camera; −z (towards a camera looking along +z in the
/// optical frame) when `q` is the viewpoint itself.
fn view_direction(q: &Point, viewpoint: &Point) -> Vector {
    (viewpoint - q)
        .try_normalize(1e-12)
        .unwrap_or_else(|| -Vector::z())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use proptest::prelude::*;

    fn facing(n: &Vector, p: &Point, viewpoint: &Point) -> bool {
        n.dot(&(viewpoint - p)) > 0.0
    }

    /// Angle between two directions, ignoring sign.
    fn line_angle(a: &Vector, b: &Vector) -> Real {
        (a.dot(b).abs() / (a.norm() * b.norm())).min(1.0).acos()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]

        #[test]
        fn sphere_normals_are_radial_and_face_the_camera(
            seed in any::<u64>(),
            radius in 0.03f64..0.15,
            cx in -0.2f64..0.2,
            cz in 0.4f64..1.0,
        ) {
            let mut rng = SplitMix64::new(seed);
            let center = Point::new(cx, -0.02, cz);
            let points: Vec<Point> = (0..3000).map(|_| center + rng.unit_vector() * radius).collect();
            let viewpoint = Point::origin();
            let normals = estimate_normals(&points, 16, &viewpoint).unwrap();
            let mut errors = Vec::with_capacity(points.len());
            for (p, n) in points.iter().zip(&normals) {
                prop_assert!((n.norm() - 1.0).abs() < 1e-9);
                prop_assert!(facing(n, p, &viewpoint));
                errors.push(line_angle(n, &(p - center)).to_degrees());
            }
            // Uniform random samples leave some neighborhoods one-sided, which tilts their
            // least-squares plane on a curved surface: bound the typical and the worst error.
            errors.sort_by(Real::total_cmp);
            let mean = errors.iter().sum::<Real>() / errors.len() as Real;
            let p99 = errors[errors.len() * 99 / 100];
            let worst = errors[errors.len() - 1];
            prop_assert!(mean < 1.5 && p99 < 4.0 && worst < 8.0, "mean {}° p99 {}° worst {}°", mean, p99, worst);
        }

        #[test]
        fn noisy_plane_normals_match_the_truth(seed in any::<u64>(), side in -0.3f64..0.3) {
            let mut rng = SplitMix64::new(seed);
            let truth = rng.unit_vector();
            let helper = if truth.x.abs() < 0.9 { Vector::x() } else { Vector::y() };
            let u = truth.cross(&helper).normalize();
            let v = truth.cross(&u);
            let origin = Point::new(0.0, 0.1, 0.7);
            // 1 cm spacing with 0.3 mm noise along the normal, as a voxelized tabletop.
            let points: Vec<Point> = (0..30)
                .flat_map(|i| (0..30).map(move |j| (i, j)))
                .map(|(i, j)| {
                    origin + u * (i as Real * 0.01) + v * (j as Real * 0.01)
                        + truth * (0.0003 * rng.normal())
                })
                .collect();
            let viewpoint = origin + truth * 0.5 + u * side;
            let normals = estimate_normals(&points, 12, &viewpoint).unwrap();
            let mut errors = Vec::with_capacity(normals.len());
            for (p, n) in points.iter().zip(&normals) {
                prop_assert!(facing(n, p, &viewpoint));
                errors.push(n.dot(&truth).clamp(-1.0, 1.0).acos().to_degrees());
            }
            // The noise tilts each 12-point fit by about σ / the neighborhood's spread (~1°); the
            // one-sided neighborhoods of the border points tilt most, and the worst of 900
            // points is a tail statistic: bound the typical error tightly and the worst loosely.
            let mean = errors.iter().sum::<Real>() / errors.len() as Real;
            let worst = errors.iter().copied().fold(0.0, Real::max);
            prop_assert!(mean < 1.0 && worst < 6.0, "mean {}° worst {}°", mean, worst);
        }
    }

    #[test]
    fn queries_against_a_denser_cloud_match_the_full_estimate() {
        let mut rng = SplitMix64::new(2);
        let points: Vec<Point> = (0..3000)
            .map(|_| Point::new(0.0, 0.0, 0.5) + rng.unit_vector() * 0.1)
            .collect();
        let view = Point::new(0.0, 0.0, -0.2);
        let all = estimate_normals(&points, 10, &view).unwrap();
        let picks = [5, 700, 2999];
        let queries: Vec<Point> = picks.iter().map(|&i| points[i]).collect();
        let some = estimate_normals_at(&points, &queries, 10, &view).unwrap();
        for (n, &i) in some.iter().zip(&picks) {
            assert!((n - all[i]).norm() < 1e-12);
        }
        let index = PointIndex::new(&points[..100]).unwrap();
        assert!(estimate_normals_with_index(&index, &points, &queries, 10, &view).is_err());
    }

    #[test]
    fn degenerate_neighborhoods_fall_back_to_the_view() {
        let view = Point::new(0.0, 0.0, 0.0);
        // Two points: too few for a plane.
        let two = [Point::new(0.0, 0.0, 1.0), Point::new(0.01, 0.0, 1.0)];
        let n = estimate_normals(&two, 8, &view).unwrap();
        assert!((n[0] - Vector::new(0.0, 0.0, -1.0)).norm() < 1e-12);
        // Coincident points.
        let same = [Point::new(0.0, 0.3, 0.4); 5];
        let n = estimate_normals(&same, 4, &view).unwrap();
        assert!((n[0] - Vector::new(0.0, -0.6, -0.8)).norm() < 1e-12);
        // A line along x at z = 1: the normal is perpendicular to it and faces the camera.
        let line: Vec<Point> = (0..20)
            .map(|i| Point::new(0.2 + i as Real * 0.01, 0.0, 1.0))
            .collect();
        for (p, n) in line.iter().zip(estimate_normals(&line, 6, &view).unwrap()) {
            assert!(n.x.abs() < 1e-9, "{n:?}");
            assert!(facing(&n, p, &view));
        }
        // A query at the viewpoint itself.
        let at_view = estimate_normals_at(&two, &[Point::origin()], 8, &Point::origin()).unwrap();
        assert_eq!(at_view[0], -Vector::z());
        assert_eq!(estimate_normals_at(&[], &two, 8, &view).unwrap().len(), 2);
    }

    #[test]
    fn k_is_validated() {
        let pts = [Point::origin(); 4];
        assert!(estimate_normals(&pts, 2, &Point::origin()).is_err());
        assert!(estimate_normals(&pts, MAX_K + 1, &Point::origin()).is_err());
        assert!(estimate_normals(&pts, 3, &Point::origin()).is_ok());
    }
}
