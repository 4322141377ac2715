//! Grasp candidate generators and the scene they read.

pub mod geometric;

pub use geometric::{
    AxisNeighborhood, GeometricConfig, generate_candidates, generate_with_approaches,
    generate_with_axes, place_hand,
};

pub use crate::view::SceneView;
