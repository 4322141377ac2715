//! Point clouds: the domain type, the wire-format readers and the preprocessing stages.

pub mod components;
pub mod crop;
pub mod fps;
pub mod index;
pub mod io;
pub mod normals;
pub mod plane;
mod point_cloud;
pub mod prepare;
pub mod voxel;

pub use point_cloud::{PointCloud, RawCloud, Sanitized};
pub use prepare::{PrepareOptions, PreparedCloud, PreparedObjects, prepare};
