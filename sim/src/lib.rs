//! graspd's offline tooling on top of `grasp-core`: synthetic scenes (generation, resting poses,
//! the simulated depth camera, its noise and occlusion, functional scenes), the generators of the
//! committed examples and object models, the quality and task benchmark drivers with their
//! precision–recall curves and SVG plots, and the training-label writer. The service (`graspd`)
//! does not link it.

pub mod eval;
pub mod plot;
pub mod scene;
pub mod training;
