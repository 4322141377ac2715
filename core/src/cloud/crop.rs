//! Workspace crop (DESIGN.md §4 stage 3): keep the points inside the robot's
//! workspace box, and optionally drop points implausibly near to or far from the camera (sensor
//! returns from the lens housing or from the far background).

use crate::cloud::PointCloud;
use crate::error::{Error, Result};
use crate::geometry::Aabb;
use crate::math::{Point, Real};

/// The points of `cloud` inside `workspace` (bounds inclusive), normals following;
/// `None` when nothing is left.
pub fn crop(cloud: &PointCloud, workspace: &Aabb) -> Option<PointCloud> {
    cloud.filter(|p| workspace.contains(p))
}

/// The points whose Euclidean distance to `viewpoint` lies in `[min_range, max_range]`;
/// `Ok(None)` when nothing is left.
///
/// The range is the distance to the camera center, not the optical-axis depth `z`, so that the
/// cut does not depend on the frame the cloud is expressed in. Errors when the bounds are not
/// finite, negative or inverted.
pub fn crop_range(
    cloud: &PointCloud,
    min_range: Real,
    max_range: Real,
    viewpoint: &Point,
) -> Result<Option<PointCloud>> {
    if !(min_range.is_finite() && max_range.is_finite() && min_range >= 0.0) {
        return Err(Error::invalid(
            "range",
            format!("bounds must be finite and non-negative, got [{min_range}, {max_range}] m"),
        ));
    }
    if min_range > max_range {
        return Err(Error::invalid(
            "range",
            format!("min {min_range} m is above max {max_range} m"),
        ));
    }
    if !viewpoint.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid("viewpoint", "must be finite"));
    }
    // Squared distances: no square root per point.
    let (lo, hi) = (min_range * min_range, max_range * max_range);
    Ok(cloud.filter(|p| {
        let d2 = (p - viewpoint).norm_squared();
        d2 >= lo && d2 <= hi
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;

    fn line_cloud() -> PointCloud {
        let points = (0..10)
            .map(|i| Point::new(0.0, 0.0, i as Real * 0.1))
            .collect();
        PointCloud::new(points).unwrap()
    }

    #[test]
    fn crop_keeps_points_inside_inclusive_bounds() {
        let cloud = line_cloud();
        let ws = Aabb::new(Point::new(-1.0, -1.0, 0.2), Point::new(1.0, 1.0, 0.5)).unwrap();
        let out = crop(&cloud, &ws).unwrap();
        let z: Vec<Real> = out.points().iter().map(|p| p.z).collect();
        assert_eq!(z.len(), 4, "{z:?}");
        assert!(z.iter().all(|&v| (0.2 - 1e-12..=0.5 + 1e-12).contains(&v)));
    }

    #[test]
    fn crop_keeps_normals_aligned_and_reports_empty() {
        let cloud = PointCloud::new(vec![Point::new(0.0, 0.0, 1.0), Point::new(5.0, 0.0, 1.0)])
            .unwrap()
            .with_normals(vec![Vector::x(), Vector::y()])
            .unwrap();
        let ws = Aabb::new(Point::new(4.0, -1.0, 0.0), Point::new(6.0, 1.0, 2.0)).unwrap();
        let out = crop(&cloud, &ws).unwrap();
        assert_eq!(out.points(), &[Point::new(5.0, 0.0, 1.0)]);
        assert_eq!(out.normals().unwrap(), &[Vector::y()]);
        let far = Aabb::new(Point::new(10.0, 10.0, 10.0), Point::new(11.0, 11.0, 11.0)).unwrap();
        assert!(crop(&cloud, &far).is_none());
    }

    #[test]
    fn crop_range_uses_distance_to_the_viewpoint() {
        let cloud = line_cloud();
        // Viewpoint at z = 0.9: distances 0.9, 0.8, ..., 0.0.
        let view = Point::new(0.0, 0.0, 0.9);
        let out = crop_range(&cloud, 0.25, 0.55, &view).unwrap().unwrap();
        let mut z: Vec<Real> = out.points().iter().map(|p| p.z).collect();
        z.sort_by(Real::total_cmp);
        assert_eq!(z.len(), 3, "{z:?}");
        assert!((z[0] - 0.4).abs() < 1e-12 && (z[2] - 0.6).abs() < 1e-12);
        assert!(crop_range(&cloud, 5.0, 6.0, &view).unwrap().is_none());
    }

    #[test]
    fn crop_range_rejects_bad_bounds() {
        let cloud = line_cloud();
        let o = Point::origin();
        assert!(crop_range(&cloud, 0.5, 0.2, &o).is_err());
        assert!(crop_range(&cloud, -0.1, 0.2, &o).is_err());
        assert!(crop_range(&cloud, 0.0, Real::NAN, &o).is_err());
        assert!(crop_range(&cloud, 0.0, 1.0, &Point::new(Real::INFINITY, 0.0, 0.0)).is_err());
    }
}
