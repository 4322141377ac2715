//! The GraspNet-1Billion-style evaluator (DESIGN.md §7, the paper's §3.1): the closing
//! simulation against known shapes or a point cloud, the force-closure test, the benchmark
//! metrics and the antipodal ground-truth sampler. `/evaluate`, the benchmark, the training-data
//! generator and the task benchmark of Fig. 9 (`grasp-sim`) all call this one implementation.

pub mod closing;
pub mod closing_cloud;
pub mod evaluate;
pub mod first_contact;
pub mod force_closure;
pub mod ground_truth;
pub mod metrics;
pub mod request;
pub mod stepping;
pub mod verdict;

pub use closing::Evaluator;
pub use closing_cloud::CloudEvaluator;
pub use evaluate::{CloudSummary, EvaluateResponse, EvaluatedObject, evaluate};
pub use force_closure::FRICTION_LEVELS;
pub use ground_truth::{GroundTruthConfig, GroundTruthGrasp};
pub use metrics::{AngleError, Metrics, MetricsConfig};
pub use request::{
    EvalLimits, EvalObject, EvalScene, EvalTarget, EvaluateRequest, GroundTruthInput, ObjectSource,
};
pub use stepping::Side;
pub use verdict::{
    ClosingOutcome, Contact, EvalConfig, MAX_FRICTION_THRESHOLD, Verdict, VerdictReason,
};

#[cfg(test)]
mod tests;
