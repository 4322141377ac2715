//! Synthetic scenes on the core's shapes: primitives and meshes placed at rest on a table and
//! rendered by a simulated depth camera (the example scene, the benchmark and the training data
//! come from here), the functional scenes of the task benchmark, and the generators of the
//! committed functional examples and object models.

pub mod functional_example;
pub mod functional_model;
pub mod functional_scene;
pub mod generate;
pub mod noise;
pub mod occlusion;
pub mod render;
pub mod resting;
pub mod ycb;

pub use functional_example::{ExampleFiles, build_example, example_config};
pub use functional_model::{object_model_id, object_model_json};
pub use functional_scene::{FunctionalScene, generate_functional, generate_functional_varied};
pub use generate::{GeneratorConfig, ObjectSource, generate, generate_with};
pub use noise::{NoiseLevel, NoiseParams};
pub use occlusion::{OCCLUSION_LEVELS, OcclusionVariant, occlusion_series};
pub use render::{DepthFrame, LabeledCloud, render};
pub use ycb::{YcbLibrary, YcbObject};
