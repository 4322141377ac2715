//! Synthetic scenes with known geometry: primitives and meshes on a table, rendered by a simulated
//! depth camera (the example scene, the benchmark and the training data come from here).

pub mod description;
pub mod functional;
pub mod functional_scene;
pub mod generate;
pub mod json;
pub mod library;
pub mod noise;
pub mod query;
mod raycast;
pub mod render;
pub mod shape;
pub mod spec;
pub mod surface;

pub use description::{Camera, Scene, SceneFrame, Table};
pub use functional::{FunctionalKind, FunctionalObject, FunctionalPart, TaskFrame};
pub use functional_scene::{FunctionalScene, generate_functional};
pub use generate::{GeneratorConfig, generate};
pub use json::CloudRecord;
pub use library::{LibraryObject, ObjectLibrary};
pub use noise::{NoiseLevel, NoiseParams};
pub use query::Obstacle;
pub use render::{DepthFrame, LabeledCloud, render};
pub use shape::{Label, ObjectShape, SceneObject, TABLE_LABEL};
pub use spec::ShapeSpec;

#[cfg(test)]
mod fixtures;
#[cfg(test)]
mod shipped_example;
