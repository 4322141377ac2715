//! Scenes with known geometry: the solid shapes (primitives and meshes), their ray casting,
//! distance and surface queries, the scene description (table, objects, camera) and its file
//! form, and the object library that `/evaluate` names objects from (model files and the YCB
//! meshes). Generating and rendering scenes is the offline tooling's (`grasp-sim`).

pub mod description;
pub mod json;
pub mod library;
pub mod mesh;
pub mod query;
mod raycast;
pub mod shape;
pub mod spec;
pub mod stl;
pub mod surface;
pub mod ycb;

pub use description::{Camera, Scene, SceneFrame, Table};
pub use json::{CloudRecord, MeshResolver};
pub use library::{LibraryObject, ObjectLibrary};
pub use mesh::Mesh;
pub use query::Obstacle;
pub use shape::{Label, ObjectShape, SceneObject, TABLE_LABEL};
pub use spec::ShapeSpec;
pub use ycb::{Split, YcbSplit};

#[cfg(test)]
mod tests;
