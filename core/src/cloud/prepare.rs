//! The one preparation chain of an observed cloud, shared by `/plan`, by registration and by
//! the functional plan's registration: voxel grid → table plane (estimated by RANSAC, given, or
//! none) → table split → removal of small components (optional) → kNN-PCA normals oriented to
//! the camera. The callers differ only in [`PrepareOptions`].

use crate::cloud::components::drop_small_components;
use crate::cloud::index::PointIndex;
use crate::cloud::plane::{RansacConfig, fit_table_plane, split_by_plane};
use crate::cloud::{PointCloud, normals, voxel};
use crate::error::{Error, Result};
use crate::geometry::Plane;
use crate::math::{Point, Real};
use crate::report::Timings;
use crate::rng::SplitMix64;

/// Where the table plane comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TableSource {
    /// RANSAC on the voxelized view; a view without a dominant plane is used whole.
    Estimate,
    /// A known plane (turned to face the camera).
    Given(Plane),
    /// The cloud holds the objects only (already segmented).
    None,
}

/// Drops the connected components of fewer than `min_points` points, linked within `radius`
/// (m): the speckle a noisy table leaves above the split ([`crate::cloud::components`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeckleFilter {
    pub radius: Real,
    pub min_points: usize,
}

/// How a cloud is prepared.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrepareOptions {
    /// Voxel edge (m).
    pub voxel_size: Real,
    pub table: TableSource,
    /// RANSAC's parameters when the table is estimated.
    pub ransac: RansacConfig,
    /// Points within this of the table plane are the table (m) ...
    pub table_margin: Real,
    /// ... at this distance from the camera and nearer; farther, the margin grows as the square
    /// of the distance (structured-light depth noise: Khoshelham & Elberink, Sensors 12(2), 2012,
    /// random error ∝ z²). `None` keeps the margin fixed.
    pub margin_reference_distance: Option<Real>,
    /// `None` keeps every component.
    pub speckle: Option<SpeckleFilter>,
    /// k of the kNN-PCA normals.
    pub normal_neighbors: usize,
    /// Camera position in the cloud's frame: normals and the table plane face it.
    pub viewpoint: Point,
}

/// The objects above the table with unit normals facing the camera, and the spatial index over
/// them.
#[derive(Debug)]
pub struct PreparedObjects {
    pub cloud: PointCloud,
    pub index: PointIndex,
}

/// What [`prepare`] produced.
#[derive(Debug)]
pub struct PreparedCloud {
    /// `None` when nothing is left above the table: a valid scene without objects, not an
    /// error.
    pub objects: Option<PreparedObjects>,
    /// The table plane used, its normal facing the camera.
    pub table: Option<Plane>,
    pub after_voxel: usize,
    /// Points within the fixed margin of the table plane (0 without a table).
    pub on_table: usize,
    /// Points the table split removed: on the table, under it, or inside the depth-scaled
    /// margin (0 without a table).
    pub table_points: usize,
    /// Points dropped with the small components.
    pub speckle_points: usize,
}

/// Runs the chain on `cloud`, recording its stages in `timings` ("voxel", "table",
/// "components" when the speckle filter is on, "normals"). RANSAC draws from a fork of `rng`,
/// and only when the table is estimated.
pub fn prepare(
    cloud: &PointCloud,
    options: &PrepareOptions,
    rng: &mut SplitMix64,
    timings: &mut Timings,
) -> Result<PreparedCloud> {
    let dense = timings.measure("voxel", || {
        voxel::voxel_downsample(cloud, options.voxel_size)
    })?;
    let (table, split) = timings.measure("table", || -> Result<_> {
        let table = table_plane(&dense, options, rng)?;
        let split = match &table {
            Some(plane) => split_table(&dense, plane, options)?,
            None => TableSplit {
                above: Some(dense.clone()),
                on_table: 0,
                removed: 0,
            },
        };
        Ok((table, split))
    })?;
    let mut prepared = PreparedCloud {
        objects: None,
        table,
        after_voxel: dense.len(),
        on_table: split.on_table,
        table_points: split.removed,
        speckle_points: 0,
    };
    drop(dense);
    let Some(mut above) = split.above else {
        return Ok(prepared);
    };
    if let Some(speckle) = options.speckle {
        let filtered = timings.measure("components", || {
            drop_small_components(&above, speckle.radius, speckle.min_points)
        })?;
        prepared.speckle_points = filtered.dropped_points;
        let Some(kept) = filtered.kept else {
            return Ok(prepared);
        };
        above = kept;
    }
    let objects = timings.measure("normals", || {
        with_normals(above, options.normal_neighbors, &options.viewpoint)
    })?;
    prepared.objects = Some(objects);
    Ok(prepared)
}

/// The table plane of `options.table`, facing the camera.
fn table_plane(
    dense: &PointCloud,
    options: &PrepareOptions,
    rng: &mut SplitMix64,
) -> Result<Option<Plane>> {
    let viewpoint = options.viewpoint;
    Ok(match options.table {
        TableSource::Estimate => {
            fit_table_plane(dense.points(), &options.ransac, &viewpoint, &mut rng.fork())?
                .map(|fit| fit.plane)
        }
        TableSource::Given(plane) => Some(plane.facing(&viewpoint)),
        TableSource::None => None,
    })
}

struct TableSplit {
    above: Option<PointCloud>,
    on_table: usize,
    removed: usize,
}

/// The points above the table's margin, fixed or depth-scaled.
fn split_table(dense: &PointCloud, plane: &Plane, options: &PrepareOptions) -> Result<TableSplit> {
    let split = split_by_plane(dense, plane, options.table_margin)?;
    let viewpoint = options.viewpoint;
    let above = match (split.above, options.margin_reference_distance) {
        (Some(above), Some(reference)) => above.filter(|p| {
            let scale = ((p - viewpoint).norm() / reference).max(1.0).powi(2);
            plane.signed_distance(p) > options.table_margin * scale
        }),
        (above, _) => above,
    };
    let kept = above.as_ref().map_or(0, PointCloud::len);
    Ok(TableSplit {
        above,
        on_table: split.on_plane,
        removed: dense.len() - kept,
    })
}

/// `cloud` with kNN-PCA normals of `k` neighbors turned towards `viewpoint`, and its index.
pub fn with_normals(cloud: PointCloud, k: usize, viewpoint: &Point) -> Result<PreparedObjects> {
    let index = PointIndex::new(cloud.points())
        .ok_or_else(|| Error::Internal("a PointCloud is never empty".into()))?;
    let normals =
        normals::estimate_normals_with_index(&index, cloud.points(), cloud.points(), k, viewpoint)?;
    Ok(PreparedObjects {
        cloud: cloud.with_normals(normals)?,
        index,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;

    fn options(table: TableSource) -> PrepareOptions {
        PrepareOptions {
            voxel_size: 0.003,
            table,
            ransac: RansacConfig::default(),
            table_margin: 0.008,
            margin_reference_distance: None,
            speckle: None,
            normal_neighbors: 16,
            viewpoint: Point::origin(),
        }
    }

    /// A 20 × 20 table at depth 1 m, a 10 × 10 face 5 cm in front of it and 5 points behind it.
    fn scene() -> PointCloud {
        let grid = |n: usize, z: Real| {
            (0..n * n).map(move |k| Point::new((k % n) as Real * 0.01, (k / n) as Real * 0.01, z))
        };
        let behind = (0..5).map(|i| Point::new(i as Real * 0.01, 0.0, 1.05));
        PointCloud::new(grid(20, 1.0).chain(grid(10, 0.95)).chain(behind).collect()).unwrap()
    }

    #[test]
    fn the_split_counts_the_table_and_keeps_what_stands_on_it_with_normals() {
        let table = Plane::new(Vector::z(), -1.0).unwrap();
        let mut timings = Timings::default();
        let prepared = prepare(
            &scene(),
            &options(TableSource::Given(table)),
            &mut SplitMix64::new(1),
            &mut timings,
        )
        .unwrap();
        assert_eq!(prepared.after_voxel, 505);
        assert_eq!((prepared.on_table, prepared.table_points), (400, 405));
        // The given plane is turned to face the camera.
        assert!(prepared.table.unwrap().normal.z < -0.99);
        let objects = prepared.objects.unwrap();
        assert_eq!(objects.cloud.len(), 100);
        assert_eq!(objects.index.len(), 100);
        assert!(objects.cloud.normals().unwrap().iter().all(|n| n.z < -0.99));
        let stages: Vec<_> = timings.iter().map(|(s, _)| s).collect();
        assert_eq!(stages, ["voxel", "table", "normals"]);
    }

    #[test]
    fn without_a_table_everything_is_kept() {
        let mut timings = Timings::default();
        let prepared = prepare(
            &scene(),
            &options(TableSource::None),
            &mut SplitMix64::new(1),
            &mut timings,
        )
        .unwrap();
        assert!(prepared.table.is_none());
        assert_eq!((prepared.on_table, prepared.table_points), (0, 0));
        assert_eq!(prepared.objects.unwrap().cloud.len(), 505);
    }
}
