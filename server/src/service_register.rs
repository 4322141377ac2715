//! [`GraspService::register`]: `/register` and `Register` on the blocking pool, behind the same
//! concurrency limit and timeout as planning (both are seconds of CPU at worst).

use std::sync::Arc;

use grasp_core::registration::{RegisterRequest, RegisterResponse, run_register};

use super::GraspService;
use crate::error::{ErrorKind, ServiceError};

impl GraspService {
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

    pub async fn register(
        &self,
        request: RegisterRequest,
    ) -> Result<RegisterResponse, ServiceError> {
        let inner = &self.inner;
        let permit = Arc::clone(&inner.permits)
            .try_acquire_owned()
            .map_err(|_| {
                ServiceError::new(
                    ErrorKind::Overloaded,
                    "overloaded",
                    format!(
                        "{} requests are already running, the limit of this server; retry later",
                        inner.max_concurrent
                    ),
                )
            })?;
        let models = Arc::clone(&inner.models);
        let limits = inner.pipeline.limits().decode;
        let task = tokio::task::spawn_blocking(move || {
            let _permit = permit;
            run_register(&models, &request, &limits)
        });
        let result = match tokio::time::timeout(inner.timeout, task).await {
            Err(_) => Err(ServiceError::new(
                ErrorKind::Timeout,
                "timeout",
                format!(
                    "registration took longer than the server's limit of {:.3} s",
                    inner.timeout.as_secs_f64()
                ),
            )),
            Ok(Err(join)) => Err(ServiceError::new(
                ErrorKind::Internal,
                "internal",
                format!("the registration task failed: {join}"),
            )),
            Ok(Ok(result)) => result.map_err(ServiceError::from),
        };
        match &result {
            Ok(r) => tracing::info!(
                model = %r.model_id,
                fitness = r.fitness,
                rmse = r.rmse,
                hypotheses = r.hypotheses.len(),
                total_ms = r.timings.total_ms(),
                "registered"
            ),
            Err(e) => tracing::info!(code = e.code(), message = e.message(), "register refused"),
        }
        result
    }
}
