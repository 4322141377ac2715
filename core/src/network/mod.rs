//! The learned planner's Rust side (models/NETWORK_CONTRACT.md): the neighborhood indexing fed
//! to the ONNX graph, the network input, training labels and the `.npy` shard writer.

pub mod decode;
pub mod indexing;
pub mod input;
pub mod labels;
pub mod model;
pub mod npy;
pub mod shard;

pub use indexing::{IndexingConfig, NetworkIndices};
pub use input::NetworkInput;
pub use labels::{LabelConfig, LabelGrasp, PointLabels, label_grasps, label_points};
pub use model::{ModelMeta, NetworkModel, NetworkOutput};
pub use shard::{ShardBuffer, TrainingSample};
