//! The training data of the learned planner (models/NETWORK_CONTRACT.md): per-point labels from
//! the evaluator's ground truth and the `.npy` shards they are written to.

pub mod labels;
pub mod shard;

pub use labels::{LabelConfig, LabelGrasp, PointLabels, label_grasps, label_points};
pub use shard::{ShardBuffer, TrainingSample};
