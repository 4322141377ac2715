//! The GraspNet-1Billion-style evaluator (SPEC step 9 and Metrics, the paper's §3.1): the closing
//! simulation against known shapes or a point cloud, the force-closure test, the benchmark
//! metrics and the antipodal ground-truth sampler. The benchmark, the training-data generator and
//! `/evaluate` all call this one implementation; the task benchmark of Fig. 9 judges task
//! success with it (`task_judge`) and pools precision–recall curves (`pr_curve`,
//! `task_benchmark`).

pub mod closing;
pub mod closing_cloud;
pub mod contact_normal;
pub mod evaluate;
pub mod force_closure;
pub mod ground_truth;
pub mod metrics;
pub mod pr_curve;
pub mod request;
pub mod stepping;
pub mod task_benchmark;
pub mod task_judge;
pub mod verdict;

pub use closing::Evaluator;
pub use closing_cloud::CloudEvaluator;
pub use evaluate::{CloudSummary, EvaluateResponse, EvaluatedObject, evaluate};
pub use force_closure::FRICTION_LEVELS;
pub use ground_truth::{GroundTruthConfig, GroundTruthGrasp};
pub use metrics::{AngleError, Metrics, MetricsConfig};
pub use pr_curve::{PrCurve, PrPoint, ScoredScene};
pub use request::{
    EvalLimits, EvalObject, EvalScene, EvalTarget, EvaluateRequest, GroundTruthInput, ObjectSource,
};
pub use stepping::Side;
pub use task_judge::{TaskJudge, TaskOutcome, TaskVerdict};
pub use verdict::{ClosingOutcome, Contact, EvalConfig, Verdict, VerdictReason};

#[cfg(test)]
mod fixtures;
#[cfg(test)]
mod mesh_tests;
