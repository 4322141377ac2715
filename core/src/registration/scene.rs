//! The scene side of registration: a raw camera view made ready for PPF + ICP, the same way for
//! `/register`, for `/plan` with an object model and for the benchmark: the preparation chain of
//! [`crate::cloud::prepare`] with a depth-scaled table margin and the removal of the small
//! components the split leaves behind (see [`crate::cloud::components`]).

pub use crate::cloud::prepare::TableSource;

use crate::cloud::PointCloud;
use crate::cloud::plane::RansacConfig;
use crate::cloud::prepare::{PrepareOptions, SpeckleFilter, prepare};
use crate::error::{Error, Result};
use crate::geometry::Plane;
use crate::math::{Point, Real};
use crate::report::Timings;
use crate::rng::SplitMix64;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenePrepConfig {
    /// Voxel edge (m), as `/plan` (3 mm).
    pub voxel_size: Real,
    pub table: TableSource,
    pub ransac: RansacConfig,
    /// Points within this of the table plane are the table (m): RANSAC's inlier threshold ...
    pub table_margin: Real,
    /// ... at this distance from the camera and nearer; farther, the margin grows as the
    /// square of the distance, the law of structured-light depth noise (Khoshelham & Elberink,
    /// Sensors 12(2), 2012: random error ∝ z²). A fixed margin keeps the far table's noise
    /// tail: on the benchmark's low-light kettle views (σ ≈ 6 mm at 1 m) 8 mm left 8000
    /// table points, more than the kettle's own 6000, in components that percolate. `None`
    /// keeps the margin fixed.
    pub margin_reference_distance: Option<Real>,
    /// Link radius of the components (m): 2.5 voxels joins the voxel representatives of one
    /// surface (up to √3 voxels apart on a slanted surface, more across the saturated and
    /// dropped-out pixels of a noisy view) without bridging the table's speckle.
    pub component_radius: Real,
    /// Components with fewer points are dropped. On the registration benchmark's low-light
    /// kettle views the speckle left above the table formed components of at most a dozen points
    /// at 2.5 voxels, while the smallest functional part seen alone (a 10 mm drawer bar) holds
    /// ~40 points at 3 mm voxels.
    pub min_component_points: usize,
    /// kNN of the normals, as `/plan` (16 points span ~1 cm at 3 mm voxels).
    pub normal_neighbors: usize,
    /// Camera position in the cloud's frame (normals face it).
    pub viewpoint: Point,
}

impl Default for ScenePrepConfig {
    fn default() -> Self {
        let ransac = RansacConfig::default();
        Self {
            voxel_size: 0.003,
            table: TableSource::Estimate,
            table_margin: ransac.distance_threshold,
            margin_reference_distance: Some(0.7),
            ransac,
            component_radius: 0.0075,
            min_component_points: 25,
            normal_neighbors: 16,
            viewpoint: Point::origin(),
        }
    }
}

/// A scene ready for [`super::register`].
#[derive(Debug, Clone)]
pub struct PreparedScene {
    /// With normals; `None` when nothing is left above the table (a valid scene without the
    /// object: registration reports fitness 0, not an error).
    pub cloud: Option<PointCloud>,
    /// The table plane used, its normal facing the camera (the support plane of the upright
    /// prior).
    pub table: Option<Plane>,
    pub after_voxel: usize,
    pub table_points: usize,
    pub speckle_points: usize,
    pub timings: Timings,
}

impl ScenePrepConfig {
    /// These settings as options of the one preparation chain.
    pub fn options(&self) -> PrepareOptions {
        PrepareOptions {
            voxel_size: self.voxel_size,
            table: self.table,
            ransac: self.ransac,
            table_margin: self.table_margin,
            margin_reference_distance: self.margin_reference_distance,
            speckle: Some(SpeckleFilter {
                radius: self.component_radius,
                min_points: self.min_component_points,
            }),
            normal_neighbors: self.normal_neighbors,
            viewpoint: self.viewpoint,
        }
    }
}

/// Prepares `cloud` (camera frame, no normals needed) for registration.
pub fn prepare_scene(
    cloud: &PointCloud,
    config: &ScenePrepConfig,
    rng: &mut SplitMix64,
) -> Result<PreparedScene> {
    if !(config.voxel_size.is_finite() && config.voxel_size > 0.0) {
        return Err(Error::invalid(
            "voxel_size",
            format!("must be positive, got {}", config.voxel_size),
        ));
    }
    let mut timings = Timings::default();
    let prepared = prepare(cloud, &config.options(), rng, &mut timings)?;
    Ok(PreparedScene {
        cloud: prepared.objects.map(|o| o.cloud),
        table: prepared.table,
        after_voxel: prepared.after_voxel,
        table_points: prepared.table_points,
        speckle_points: prepared.speckle_points,
        timings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{UnitVector, Vector};

    #[test]
    fn a_box_on_a_noisy_table_keeps_the_box_and_its_normals() {
        let mut rng = SplitMix64::new(9);
        let mut points = Vec::new();
        // Table at depth 1 m facing the camera (normal −z), σ = 6 mm: the low-light noise at 1 m.
        for i in 0..200 {
            for j in 0..200 {
                let (x, y) = (-0.3 + i as Real * 0.003, -0.3 + j as Real * 0.003);
                points.push(Point::new(x, y, 1.0 + 0.006 * rng.normal()));
            }
        }
        // A 6 cm cube face 5 cm in front of the table.
        for i in 0..20 {
            for j in 0..20 {
                points.push(Point::new(
                    i as Real * 0.003,
                    j as Real * 0.003,
                    0.95 + 0.001 * rng.normal(),
                ));
            }
        }
        let cloud = PointCloud::new(points).unwrap();
        let table = Plane::new(-Vector::z(), 1.0).unwrap();
        let config = ScenePrepConfig {
            table: TableSource::Given(table),
            ..ScenePrepConfig::default()
        };
        let p = prepare_scene(&cloud, &config, &mut rng).unwrap();
        let kept = p.cloud.unwrap();
        assert!(p.speckle_points > 100, "{}", p.speckle_points);
        // Only the face (and at most a few table points touching nothing) remains.
        let on_face = kept.points().iter().filter(|q| q.z < 0.97).count();
        assert!(
            on_face >= 380 && kept.len() <= on_face + 10,
            "{} {}",
            on_face,
            kept.len()
        );
        let up: UnitVector = p.table.unwrap().normal;
        assert!(up.z < -0.99);
        assert!(kept.normals().unwrap().iter().all(|n| n.z < 0.0));
    }

    #[test]
    fn nothing_above_the_table_is_no_cloud_not_an_error() {
        let points: Vec<Point> = (0..100)
            .map(|i| Point::new(i as Real * 0.01, 0.0, 1.0))
            .collect();
        let config = ScenePrepConfig {
            table: TableSource::Given(Plane::new(-Vector::z(), 1.0).unwrap()),
            ..ScenePrepConfig::default()
        };
        let p = prepare_scene(
            &PointCloud::new(points).unwrap(),
            &config,
            &mut SplitMix64::new(1),
        )
        .unwrap();
        assert!(p.cloud.is_none() && p.table_points == 100);
    }
}
