//! The learned planner's Rust side (models/NETWORK_CONTRACT.md): the neighborhood indexing fed
//! to the ONNX graph, the network input, the model and its decoding, and the `.npy` format of its
//! fixtures and training shards.

pub mod decode;
pub mod indexing;
pub mod input;
pub mod model;
pub mod npy;

pub use indexing::{IndexingConfig, NetworkIndices};
pub use input::NetworkInput;
pub use model::{ModelMeta, NetworkModel, NetworkOutput};
