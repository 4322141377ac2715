//! The task benchmark of Fig. 9: task success judged on the TRUE scene with the core's evaluator
//! (`task_judge`), precision–recall curves pooled over scenes (`pr_curve`), and the driver that
//! generates the functional scenes and runs the planners on them (`task_benchmark`).

pub mod pr_curve;
pub mod task_benchmark;
pub mod task_judge;

pub use pr_curve::{PrCurve, PrPoint, ScoredScene};
pub use task_judge::{TaskJudge, TaskOutcome, TaskVerdict};
