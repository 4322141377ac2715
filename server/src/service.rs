//! The one service both transports call: runs the CPU-heavy core calls (the planning pipeline,
//! the evaluator, the registration) on the blocking pool, behind one admission queue
//! ([`Admission`]) and a timeout, counted by the in-flight gauge. The transports hand it their
//! request undecoded: converting the wire request to the core's (base64, clouds, meshes) runs
//! under the admission permit on the blocking pool, so a burst of large uploads waits in the
//! queue instead of decoding at once on the async workers.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::admission::Admission;
use crate::config::Config;
use crate::error::{ErrorKind, ServiceError};
use crate::metrics::{Metrics, Operation};
use crate::telemetry::{self, Ran};
use grasp_core::eval::{EvalLimits, EvaluateRequest, EvaluateResponse};
use grasp_core::pipeline::{Pipeline, PlanRequest, PlanResponse};
use grasp_core::registration::{ModelLibrary, RegisterRequest, RegisterResponse, run_register};
use grasp_core::scene::ObjectLibrary;
use opentelemetry::KeyValue;

#[derive(Debug, Clone)]
pub struct GraspService {
    inner: Arc<Inner>,
}

#[derive(Debug)]
struct Inner {
    pipeline: Arc<Pipeline>,
    objects: Arc<ObjectLibrary>,
    eval_limits: EvalLimits,
    admission: Admission,
    timeout: Duration,
    metrics: Arc<Metrics>,
    ready: AtomicBool,
    /// Registration models by id, each built once (see [`GraspService::warm_models`]).
    models: Arc<ModelLibrary>,
}

impl GraspService {
    /// A service that is not ready yet (see [`GraspService::set_ready`]).
    pub fn new(pipeline: Pipeline, config: &Config, metrics: Arc<Metrics>) -> Self {
        Self::with_objects(pipeline, ObjectLibrary::default(), config, metrics)
    }

    /// As [`GraspService::new`], with the objects `/evaluate` may name by id.
    pub fn with_objects(
        pipeline: Pipeline,
        objects: ObjectLibrary,
        config: &Config,
        metrics: Arc<Metrics>,
    ) -> Self {
        let max_concurrent = config.max_concurrent_plans.max(1);
        // One model library for `/register` and for `/plan`'s functional tasks.
        let models = Arc::clone(pipeline.models());
        Self {
            inner: Arc::new(Inner {
                pipeline: Arc::new(pipeline),
                objects: Arc::new(objects),
                eval_limits: EvalLimits::default(),
                admission: Admission::new(
                    max_concurrent,
                    config.queue_limit(),
                    config.max_queue_wait,
                )
                .with_waiting_gauge(metrics.plans_queued().clone()),
                timeout: config.request_timeout,
                metrics,
                ready: AtomicBool::new(false),
                models,
            }),
        }
    }

    pub fn metrics(&self) -> &Arc<Metrics> {
        &self.inner.metrics
    }

    pub fn pipeline(&self) -> &Pipeline {
        &self.inner.pipeline
    }

    /// Ready once the pipeline (and its model) is loaded; not ready again once shutdown begins.
    pub fn is_ready(&self) -> bool {
        self.inner.ready.load(Ordering::Acquire)
    }

    pub fn set_ready(&self, ready: bool) {
        self.inner.ready.store(ready, Ordering::Release);
    }

    /// Plans grasps for the request `decode` yields. `Overloaded` when the queue is full or the
    /// wait for a slot runs out, `Timeout` after `request_timeout` or at the caller's own
    /// deadline, whichever comes first.
    pub async fn plan(
        &self,
        caller_deadline: Option<Instant>,
        decode: impl FnOnce() -> Result<PlanRequest, ServiceError> + Send + 'static,
    ) -> Result<PlanResponse, ServiceError> {
        let pipeline = Arc::clone(&self.inner.pipeline);
        let result = self
            .run_blocking("planning", caller_deadline, move |deadline| {
                Ran::measure(
                    || {
                        let mut request = decode()?;
                        request.deadline = Some(deadline);
                        Ok(request)
                    },
                    |request| Ok(pipeline.plan(&request)?),
                )
            })
            .await;
        match &result {
            Ok((r, ran)) => {
                telemetry::export_work("plan", ran, &r.timings, || {
                    vec![
                        KeyValue::new("graspd.points.input", count(r.cloud.input_points)),
                        KeyValue::new("graspd.points.used", count(r.cloud.points_used)),
                        KeyValue::new("graspd.candidates", count(r.candidates)),
                        KeyValue::new("graspd.rejected", count(r.rejected.total())),
                        KeyValue::new("graspd.grasps", count(r.grasps.len())),
                        KeyValue::new("graspd.model", r.model.name.clone()),
                    ]
                });
                self.inner
                    .metrics
                    .observe_stages(Operation::Plan, &r.timings);
                let timings: Vec<String> = r
                    .timings
                    .iter()
                    .map(|(stage, ms)| format!("{stage}={ms:.2}"))
                    .collect();
                tracing::info!(
                    input_points = r.cloud.input_points,
                    dropped_non_finite = r.cloud.dropped_non_finite,
                    points_used = r.cloud.points_used,
                    candidates = r.candidates,
                    rejected = r.rejected.total(),
                    grasps = r.grasps.len(),
                    total_ms = r.timings.total_ms(),
                    timings_ms = %timings.join(","),
                    model = %r.model.name,
                    "planned"
                );
            }
            Err(e) => tracing::info!(code = e.code(), message = e.message(), "plan refused"),
        }
        result.map(|(r, _)| r)
    }

    /// Scores grasps (`/evaluate`), under the same limit and timeout as planning.
    pub async fn evaluate(
        &self,
        caller_deadline: Option<Instant>,
        decode: impl FnOnce() -> Result<EvaluateRequest, ServiceError> + Send + 'static,
    ) -> Result<EvaluateResponse, ServiceError> {
        let objects = Arc::clone(&self.inner.objects);
        let limits = self.inner.eval_limits;
        let result = self
            .run_blocking("evaluation", caller_deadline, move |_| {
                Ran::measure(decode, |request| {
                    Ok(grasp_core::eval::evaluate(request, &limits, &objects)?)
                })
            })
            .await;
        match &result {
            Ok((r, ran)) => {
                telemetry::export_work("evaluate", ran, &r.timings, || {
                    vec![
                        KeyValue::new("graspd.grasps", count(r.metrics.grasps)),
                        KeyValue::new("graspd.successes", count(r.metrics.successes)),
                        KeyValue::new("graspd.objects", count(r.objects.len())),
                    ]
                });
                self.inner
                    .metrics
                    .observe_stages(Operation::Evaluate, &r.timings);
                tracing::info!(
                    grasps = r.metrics.grasps,
                    successes = r.metrics.successes,
                    objects = r.objects.len(),
                    total_ms = r.timings.total_ms(),
                    "evaluated"
                );
            }
            Err(e) => tracing::info!(code = e.code(), message = e.message(), "evaluation refused"),
        }
        result.map(|(r, _)| r)
    }

    /// Registers a model in a scene (`/register`), under the same limit and timeout as planning
    /// (both are seconds of CPU at worst).
    pub async fn register(
        &self,
        caller_deadline: Option<Instant>,
        decode: impl FnOnce() -> Result<RegisterRequest, ServiceError> + Send + 'static,
    ) -> Result<RegisterResponse, ServiceError> {
        let models = Arc::clone(&self.inner.models);
        let limits = self.inner.pipeline.limits().decode;
        let result = self
            .run_blocking("registration", caller_deadline, move |_| {
                Ran::measure(decode, |request| {
                    Ok(run_register(&models, &request, &limits)?)
                })
            })
            .await;
        match &result {
            Ok((r, ran)) => {
                telemetry::export_work("register", ran, &r.timings, || {
                    vec![
                        KeyValue::new("graspd.model_id", r.model_id.clone()),
                        KeyValue::new("graspd.fitness", r.fitness),
                        KeyValue::new("graspd.rmse", r.rmse),
                        KeyValue::new("graspd.hypotheses", count(r.hypotheses.len())),
                    ]
                });
                self.inner
                    .metrics
                    .observe_stages(Operation::Register, &r.timings);
                tracing::info!(
                    model = %r.model_id,
                    fitness = r.fitness,
                    rmse = r.rmse,
                    hypotheses = r.hypotheses.len(),
                    total_ms = r.timings.total_ms(),
                    "registered"
                );
            }
            Err(e) => tracing::info!(code = e.code(), message = e.message(), "register refused"),
        }
        result.map(|(r, _)| r)
    }

    /// Builds every library model (PPF tables) now; the server calls it at startup on the
    /// blocking pool so that the first request does not pay for it.
    pub async fn warm_models(&self) -> Result<(), ServiceError> {
        let models = Arc::clone(&self.inner.models);
        tokio::task::spawn_blocking(move || models.warm())
            .await
            .map_err(|e| {
                ServiceError::new(ErrorKind::Internal, "internal", format!("warm-up: {e}"))
            })?
            .map_err(ServiceError::from)
    }

    /// The one admission path of plan, evaluate and register: waits for a permit
    /// ([`Admission::admit`], within the request's deadline), then runs `work` on the blocking
    /// pool holding it, counted by the in-flight gauge. `work` gets the call's deadline: a plan
    /// checks it between its stages and stops past it, freeing its permit. A timed-out call keeps
    /// its permit until it really finishes, so abandoned work still counts against the limit.
    async fn run_blocking<T: Send + 'static>(
        &self,
        what: &'static str,
        caller_deadline: Option<Instant>,
        work: impl FnOnce(Instant) -> Result<T, ServiceError> + Send + 'static,
    ) -> Result<T, ServiceError> {
        let inner = &self.inner;
        let server_deadline = Instant::now() + inner.timeout;
        let deadline = caller_deadline.map_or(server_deadline, |d| d.min(server_deadline));
        let permit = inner.admission.admit(deadline).await?;
        let in_flight = inner.metrics.plan_started();
        let service = Arc::clone(inner);
        let task = tokio::task::spawn_blocking(move || {
            let _permit = permit;
            let _in_flight = in_flight;
            let start = Instant::now();
            let result = work(deadline);
            service.admission.record_service_time(start.elapsed());
            result
        });
        match tokio::time::timeout_at(deadline.into(), task).await {
            Err(_) => Err(ServiceError::new(
                ErrorKind::Timeout,
                "timeout",
                if deadline < server_deadline {
                    format!("{what} did not finish within the caller's deadline")
                } else {
                    format!(
                        "{what} took longer than the server's limit of {:.3} s",
                        inner.timeout.as_secs_f64()
                    )
                },
            )),
            Ok(Err(join)) => Err(ServiceError::new(
                ErrorKind::Internal,
                "internal",
                format!("the {what} task failed: {join}"),
            )),
            Ok(Ok(result)) => result,
        }
    }
}

/// A count as an OpenTelemetry integer attribute (which is signed).
fn count(n: usize) -> i64 {
    i64::try_from(n).unwrap_or(i64::MAX)
}

#[cfg(test)]
mod tests {
    use grasp_core::cloud::io::CloudInput;
    use grasp_core::math::Point;
    use grasp_core::registration::ModelSource;

    use super::*;

    fn service(max: usize) -> GraspService {
        let mut config = Config::local();
        config.max_concurrent_plans = max;
        // No queue: a call that finds every slot taken is refused at once.
        config.max_queued_plans = Some(0);
        GraspService::new(Pipeline::default(), &config, Arc::default())
    }

    /// Takes a slot as a running call would, until it is dropped.
    async fn hold_slot(s: &GraspService) -> crate::admission::Admitted {
        s.inner
            .admission
            .admit(Instant::now() + Duration::from_secs(10))
            .await
            .unwrap()
    }

    #[tokio::test]
    async fn core_errors_come_back_with_their_kind() {
        let s = service(2);
        let mut r = PlanRequest::new(CloudInput::points(vec![Point::origin()]));
        r.max_grasps = 0;
        let e = s.plan(None, move || Ok(r)).await.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(e.message().contains("max_grasps"), "{e}");
        assert_eq!(s.metrics().plans_in_flight(), 0);
    }

    #[tokio::test]
    async fn saturated_service_is_overloaded_with_a_retry_hint() {
        let s = service(1);
        let held = hold_slot(&s).await;
        let r = PlanRequest::new(CloudInput::points(vec![Point::origin()]));
        let again = r.clone();
        let e = s.plan(None, move || Ok(again)).await.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Overloaded);
        assert!(e.message().contains('1'), "{e}");
        assert!(e.retry_after().is_some());
        drop(held);
        assert_ne!(
            s.plan(None, move || Ok(r)).await.unwrap_err().kind(),
            ErrorKind::Overloaded
        );
    }

    #[tokio::test]
    async fn requests_are_decoded_only_once_admitted() {
        let s = service(1);
        let held = hold_slot(&s).await;
        let decoded = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&decoded);
        let e = s
            .plan(None, move || {
                flag.store(true, Ordering::Release);
                Err(ServiceError::new(ErrorKind::InvalidArgument, "bad", "bad"))
            })
            .await
            .unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Overloaded);
        assert!(!decoded.load(Ordering::Acquire));
        drop(held);
    }

    #[tokio::test]
    async fn a_call_past_the_callers_deadline_times_out_and_its_slot_comes_back() {
        let s = service(1);
        let slow_decode = || {
            // Longer than the caller's budget, as a large upload's decoding would be.
            std::thread::sleep(Duration::from_millis(200));
            Ok(PlanRequest::new(CloudInput::points(vec![Point::origin()])))
        };
        let deadline = Instant::now() + Duration::from_millis(20);
        let e = s.plan(Some(deadline), slow_decode).await.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Timeout);
        assert!(e.message().contains("caller's deadline"), "{e}");
        // The abandoned work stops at its first stage boundary (its deadline has passed) and
        // gives the slot back; until then a new call would be refused (no queue here).
        for _ in 0..200 {
            if s.metrics().plans_in_flight() == 0 {
                break;
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        assert_eq!(s.metrics().plans_in_flight(), 0);
        let r = PlanRequest::new(CloudInput::points(vec![Point::origin()]));
        assert_ne!(
            s.plan(None, move || Ok(r)).await.unwrap_err().kind(),
            ErrorKind::Overloaded
        );
    }

    #[tokio::test]
    async fn registration_is_admitted_like_planning() {
        let s = service(1);
        let held = hold_slot(&s).await;
        let r = RegisterRequest::new(
            CloudInput::points(vec![Point::origin()]),
            ModelSource::Id("door_handle".into()),
        );
        let again = r.clone();
        let e = s.register(None, move || Ok(again)).await.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Overloaded);
        drop(held);
        // Admitted now: a one-point scene registers nothing, which is an answer, not an error.
        let response = s
            .register(None, move || Ok(r))
            .await
            .expect("admitted once the permit is free");
        assert_eq!(response.fitness, 0.0);
        assert_eq!(s.metrics().plans_in_flight(), 0);
        let text = s.metrics().render();
        assert!(
            text.contains(r#"graspd_stage_duration_seconds_count{route="register",stage="#),
            "{text}"
        );
    }
}
