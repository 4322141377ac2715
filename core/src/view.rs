//! What the candidate generators, the network's input and the scene constraints read of a
//! prepared scene: the object cloud with its index and FPS sample, and the view over it with the
//! table, the obstacles and the free space.

use crate::cloud::PointCloud;
use crate::cloud::index::PointIndex;
use crate::constraints::known::KnownObject;
use crate::constraints::visibility::VisibilityMap;
use crate::error::{Error, Result};
use crate::geometry::{OrientedBox, Plane};
use crate::math::{Point, Vector};

/// The object points above the table, with their normals, index and FPS sample.
#[derive(Debug)]
pub struct ObjectCloud {
    /// Object points with unit normals oriented to the viewpoint.
    pub cloud: PointCloud,
    /// Spatial index over `cloud`'s points.
    pub index: PointIndex,
    /// FPS indices into `cloud` in selection order (prefix-consistent: the first k are FPS-k).
    pub samples: Vec<usize>,
}

/// What the planners and the scene constraints see of a preprocessed scene.
///
/// Invariants (checked by [`SceneView::new`]): the cloud carries unit normals oriented towards the
/// camera, the index was built over exactly this cloud, every sample indexes the cloud.
#[derive(Debug, Clone, Copy)]
pub struct SceneView<'a> {
    cloud: &'a PointCloud,
    normals: &'a [Vector],
    index: &'a PointIndex,
    samples: &'a [usize],
    /// The support plane (normal towards the objects), if one was found or given.
    pub table: Option<Plane>,
    /// Declared obstacle boxes, in the cloud frame.
    pub obstacles: &'a [OrientedBox],
    /// The camera center in the cloud frame.
    pub viewpoint: Point,
    /// Free space as seen from the viewpoint; without it, hidden space is not checked.
    pub visibility: Option<&'a VisibilityMap>,
    /// A registered object whose geometry stands in for the unobserved space it explains.
    pub known: Option<&'a KnownObject>,
}

impl<'a> SceneView<'a> {
    /// `cloud`: the dense (voxelized) observed points above the table, with normals; `index`:
    /// over `cloud`; `samples`: indices into `cloud` of the contact candidates (FPS).
    pub fn new(
        cloud: &'a PointCloud,
        index: &'a PointIndex,
        samples: &'a [usize],
        viewpoint: Point,
    ) -> Result<Self> {
        let normals = cloud.normals().ok_or_else(|| {
            Error::invalid("cloud", "the planner needs normals; none were estimated")
        })?;
        if index.len() != cloud.len() {
            return Err(Error::Internal(format!(
                "the point index has {} points but the cloud {}",
                index.len(),
                cloud.len()
            )));
        }
        if let Some(&bad) = samples.iter().find(|&&i| i >= cloud.len()) {
            return Err(Error::Internal(format!(
                "sample index {bad} is outside the cloud of {} points",
                cloud.len()
            )));
        }
        if !viewpoint.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid("viewpoint", "must be finite"));
        }
        Ok(Self {
            cloud,
            normals,
            index,
            samples,
            table: None,
            obstacles: &[],
            viewpoint,
            visibility: None,
            known: None,
        })
    }

    pub fn with_table(self, table: Option<Plane>) -> Self {
        Self { table, ..self }
    }

    pub fn with_obstacles(self, obstacles: &'a [OrientedBox]) -> Self {
        Self { obstacles, ..self }
    }

    pub fn with_visibility(self, visibility: Option<&'a VisibilityMap>) -> Self {
        Self { visibility, ..self }
    }

    pub fn with_known(self, known: Option<&'a KnownObject>) -> Self {
        Self { known, ..self }
    }

    pub fn cloud(&self) -> &'a PointCloud {
        self.cloud
    }

    pub fn points(&self) -> &'a [Point] {
        self.cloud.points()
    }

    /// Unit normals, one per point, oriented towards the camera.
    pub fn normals(&self) -> &'a [Vector] {
        self.normals
    }

    pub fn index(&self) -> &'a PointIndex {
        self.index
    }

    pub fn samples(&self) -> &'a [usize] {
        self.samples
    }
}
