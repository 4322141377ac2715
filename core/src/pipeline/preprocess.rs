//! DESIGN.md §4 stages 2–7, once: sanitize → crop → voxel → table → normals → FPS sample.
//!
//! `/plan` ([`crate::pipeline::Pipeline::plan`]) and the network's training-data generator call
//! this one function, so the clouds the network is trained on and the clouds it is served are
//! made by the same code (models/NETWORK_CONTRACT.md).

use crate::cloud::plane::RansacConfig;
use crate::cloud::prepare::{PrepareOptions, PreparedObjects, TableSource, prepare};
use crate::cloud::{PointCloud, RawCloud, crop, fps};
use crate::error::{Error, Result};
use crate::geometry::{Aabb, Plane};
use crate::math::{Point, Real};
use crate::pipeline::CloudStats;
use crate::report::Timings;
use crate::rng::SplitMix64;
use crate::view::ObjectCloud;

/// Preprocessing parameters (DESIGN.md §4). Not per request: they are properties of the
/// sensor and of the deployment, set once at startup.
#[derive(Debug, Clone, PartialEq)]
pub struct PreprocessConfig {
    /// Points nearer to / farther from the viewpoint than this are dropped (m): a depth camera's
    /// working range (the simulated sensor sees 0.5–0.9 m scenes; 0.1–3 m leaves room).
    pub min_range: Real,
    pub max_range: Real,
    /// Voxel edge (m): 3 mm keeps the 10 mm fingers' clearance checks dense (≥ 3 points across a
    /// finger) while cutting a 640×480 view to tens of thousands of points.
    pub voxel_size: Real,
    pub ransac: RansacConfig,
    /// Points closer than this to the table plane are the table (m); equal to RANSAC's inlier
    /// threshold so that what RANSAC called table is removed.
    pub table_margin: Real,
    /// Neighbors of the kNN-PCA normals: 16 points span ~1 cm at 3 mm voxels.
    pub normal_neighbors: usize,
}

impl Default for PreprocessConfig {
    fn default() -> Self {
        let ransac = RansacConfig::default();
        Self {
            min_range: 0.1,
            max_range: 3.0,
            voxel_size: 0.003,
            table_margin: ransac.distance_threshold,
            ransac,
            normal_neighbors: 16,
        }
    }
}

/// The per-call inputs of preprocessing (the parts of a `/plan` request it reads).
#[derive(Debug, Clone, Copy)]
pub struct PreprocessInput<'a> {
    /// The camera center in the cloud's frame: range crop and normal orientation use it.
    pub viewpoint: Point,
    pub workspace: Option<&'a Aabb>,
    /// The table plane when known; otherwise RANSAC estimates it.
    pub table: Option<Plane>,
    /// Points kept by farthest point sampling (paper eq. 2.5).
    pub num_points: usize,
}

/// What preprocessing produced.
#[derive(Debug)]
pub struct Preprocessed {
    /// The table plane found (or given), facing the viewpoint.
    pub table: Option<Plane>,
    /// `None` when nothing stands on the table: a valid scene with no grasp, not an error.
    pub objects: Option<ObjectCloud>,
    pub stats: CloudStats,
}

/// Runs the stages on a decoded cloud, recording each under its stage name in `timings`
/// ("sanitize", "crop", "voxel", "table", "normals", "sample"). Randomness (RANSAC, the first FPS
/// point) is drawn from `rng`: a fork for RANSAC, then one draw for FPS, in that order.
pub fn preprocess(
    raw: RawCloud,
    config: &PreprocessConfig,
    input: &PreprocessInput<'_>,
    rng: &mut SplitMix64,
    timings: &mut Timings,
) -> Result<Preprocessed> {
    let mut stats = CloudStats::default();
    let viewpoint = input.viewpoint;
    let sanitized = timings.measure("sanitize", || PointCloud::sanitize(raw))?;
    stats.input_points = sanitized.input_points;
    stats.dropped_non_finite = sanitized.dropped_non_finite;

    let cropped = timings.measure("crop", || -> Result<PointCloud> {
        let before = sanitized.cloud.len();
        let in_range = crop::crop_range(
            &sanitized.cloud,
            config.min_range,
            config.max_range,
            &viewpoint,
        )?
        .ok_or(Error::NothingLeft {
            stage: "the camera range crop (0.1 m to 3 m from the viewpoint)",
            before,
        })?;
        match input.workspace {
            Some(workspace) => crop::crop(&in_range, workspace).ok_or(Error::NothingLeft {
                stage: "the workspace crop",
                before: in_range.len(),
            }),
            None => Ok(in_range),
        }
    })?;
    drop(sanitized);
    stats.after_crop = cropped.len();

    // Voxelizing before RANSAC gives the same plane on a tenth of the points: the table is what
    // dominates a raw view.
    let options = PrepareOptions {
        voxel_size: config.voxel_size,
        table: input
            .table
            .map_or(TableSource::Estimate, TableSource::Given),
        ransac: config.ransac,
        table_margin: config.table_margin,
        margin_reference_distance: None,
        speckle: None,
        normal_neighbors: config.normal_neighbors,
        viewpoint,
    };
    let prepared = prepare(&cropped, &options, rng, timings)?;
    drop(cropped);
    stats.table_inliers = prepared.on_table;
    stats.after_voxel = prepared.after_voxel;
    let table = prepared.table;
    let Some(PreparedObjects { cloud, index }) = prepared.objects else {
        return Ok(Preprocessed {
            table,
            objects: None,
            stats,
        });
    };

    let samples = timings.measure("sample", || {
        let first = rng.below(cloud.len());
        fps::farthest_point_sampling(cloud.points(), input.num_points, first)
    })?;
    stats.points_used = samples.len();
    Ok(Preprocessed {
        table,
        objects: Some(ObjectCloud {
            cloud,
            index,
            samples,
        }),
        stats,
    })
}
