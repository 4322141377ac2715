//! Object pose registration (paper §2.2, eqs. 2.8–2.11, Fig. 5): PPF coarse estimation (Drost et
//! al. 2010) and ICP refinement.

mod cluster;
mod feature;
pub mod icp;
pub mod kabsch;
pub mod matching;
pub mod ppf;
pub mod register;
pub mod request;
mod request_fields;
mod sampling;
pub mod scene;

#[cfg(test)]
mod tests;

pub use icp::{IcpConfig, IcpMethod, IcpResult, IcpTarget, icp};
pub use kabsch::rigid_transform;
pub use matching::{
    MAX_SCENE_POINTS, MIN_SCENE_POINTS, PoseHypothesis, PpfMatchConfig, Upright, match_scene,
};
pub use ppf::{
    MAX_MODEL_POINTS, MAX_SAMPLED_MODEL_POINTS, MIN_SAMPLED_MODEL_POINTS, PpfConfig, PpfModel,
};
pub use register::{MAX_ICP_MODEL_POINTS, Registration, RegistrationConfig, register};
pub use request::{
    MAX_ICP_ITERATIONS, MAX_INLINE_MODEL_POINTS, ModelLibrary, ModelSource, RegisterRequest,
    RegisterResponse, RegistrationModel, TableChoice, run_register,
};
pub use scene::{PreparedScene, ScenePrepConfig, TableSource, prepare_scene};
