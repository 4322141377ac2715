//! Synthetic scenes with known geometry: primitives and meshes on a table, rendered by a simulated
//! depth camera (the example scene, the benchmark and the training data come from here).

pub mod description;
pub mod functional;
pub mod functional_example;
pub mod functional_model;
pub mod functional_scene;
pub mod generate;
pub mod json;
pub mod library;
pub mod mesh;
pub mod noise;
pub mod occlusion;
pub mod query;
mod raycast;
pub mod render;
pub mod resting;
pub mod shape;
pub mod spec;
pub mod stl;
pub mod surface;
pub mod ycb;

pub use description::{Camera, Scene, SceneFrame, Table};
pub use functional::{FunctionalKind, FunctionalObject, FunctionalPart, TaskFrame};
pub use functional_example::{ExampleFiles, FunctionalTruth, build_example, example_config};
pub use functional_model::{object_model_id, object_model_json};
pub use functional_scene::{FunctionalScene, generate_functional};
pub use generate::{GeneratorConfig, ObjectSource, generate, generate_with};
pub use json::{CloudRecord, MeshResolver};
pub use library::{LibraryObject, ObjectLibrary};
pub use mesh::Mesh;
pub use noise::{NoiseLevel, NoiseParams};
pub use occlusion::{OCCLUSION_LEVELS, OcclusionVariant, occlusion_series};
pub use query::Obstacle;
pub use render::{DepthFrame, LabeledCloud, render};
pub use shape::{Label, ObjectShape, SceneObject, TABLE_LABEL};
pub use spec::ShapeSpec;
pub use ycb::{Split, YcbLibrary, YcbObject};

#[cfg(test)]
pub(crate) mod fixtures;
#[cfg(test)]
mod shipped_example;
