//! Admission control in front of plan, evaluate and register: at most `max_running` calls run
//! at once (one CPU-heavy call per permit), up to `max_queued` more wait for a permit, each for
//! at most its queue budget, and the rest are refused at once with a time to come back.
//!
//! Why a short queue rather than none or a long one: a closed-loop client (a robot controller
//! that re-plans as soon as it has an answer) keeps one request in flight, so two clients per
//! permit must both be served, not half of them refused; but every queued request adds one
//! service time to the latency of those behind it, so the queue is bounded where the admitted
//! requests' latency stays within a few service times (`max_queued` = 2 × `max_running` keeps a
//! full queue's wait at two service times) and time in the queue is bounded by the request's
//! own deadline.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use prometheus_client::metrics::gauge::Gauge;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use crate::error::{ErrorKind, ServiceError};

/// Shortest `Retry-After` (s): the header's unit is whole seconds.
const MIN_RETRY_AFTER: Duration = Duration::from_secs(1);
/// Longest `Retry-After` (s) advised however long the backlog.
const MAX_RETRY_AFTER: Duration = Duration::from_secs(30);
/// Weight of the newest sample in the service-time average (an exponential moving average over
/// about the last 10 calls).
const SERVICE_TIME_WEIGHT: f64 = 0.1;

#[derive(Debug)]
pub struct Admission {
    /// One per call running.
    permits: Arc<Semaphore>,
    /// One per call running or waiting: a call that cannot take one is refused at once. Held
    /// until the call's work ends, with its running permit, so that the count drops the moment
    /// a slot frees (a waiter handed the slot but not yet polled does not hold a place twice).
    tickets: Arc<Semaphore>,
    max_running: usize,
    max_queued: usize,
    max_wait: Duration,
    /// Moving average of a call's service time, in microseconds (0: none measured yet).
    service_us: AtomicU64,
    /// Calls waiting for a permit now.
    waiting: Gauge,
}

/// What an admitted call holds until its work ends: its place in the system and its slot.
#[derive(Debug)]
pub struct Admitted {
    _ticket: OwnedSemaphorePermit,
    _permit: OwnedSemaphorePermit,
}

impl Admission {
    pub fn new(max_running: usize, max_queued: usize, max_wait: Duration) -> Self {
        let max_running = max_running.max(1);
        Self {
            permits: Arc::new(Semaphore::new(max_running)),
            tickets: Arc::new(Semaphore::new(max_running + max_queued)),
            max_running,
            max_queued,
            max_wait,
            service_us: AtomicU64::new(0),
            waiting: Gauge::default(),
        }
    }

    /// Counts the calls waiting for a permit in `waiting` (the metrics' queue gauge).
    pub fn with_waiting_gauge(self, waiting: Gauge) -> Self {
        Self { waiting, ..self }
    }

    /// A slot to run one call, waiting in the queue until `deadline` or the queue's own limit,
    /// whichever comes first. Refused (`Overloaded`, with a retry hint) when the queue is full or
    /// the wait runs out.
    pub async fn admit(&self, deadline: Instant) -> Result<Admitted, ServiceError> {
        let Ok(ticket) = Arc::clone(&self.tickets).try_acquire_owned() else {
            return Err(self.refusal(format!(
                "{} calls are running and {} waiting, the limits of this server",
                self.max_running, self.max_queued
            )));
        };
        let start = Instant::now();
        let wait_until = deadline.min(start + self.max_wait);
        let acquire = Arc::clone(&self.permits).acquire_owned();
        let waiting = Waiting::enter(&self.waiting);
        let acquired = tokio::time::timeout_at(wait_until.into(), acquire).await;
        drop(waiting);
        match acquired {
            Ok(Ok(permit)) => Ok(Admitted {
                _ticket: ticket,
                _permit: permit,
            }),
            // The semaphore is never closed; a closed one would refuse the same way.
            Ok(Err(_)) | Err(_) => {
                drop(ticket);
                Err(self.refusal(format!(
                    "no slot freed in {:.3} s in the queue ({} calls running)",
                    start.elapsed().as_secs_f64(),
                    self.max_running
                )))
            }
        }
    }

    /// Calls waiting for a permit now.
    pub fn waiting(&self) -> i64 {
        self.waiting.get()
    }

    /// Calls running or waiting now.
    fn in_system(&self) -> usize {
        (self.max_running + self.max_queued).saturating_sub(self.tickets.available_permits())
    }

    /// Records how long one admitted call ran, for the retry hint.
    pub fn record_service_time(&self, elapsed: Duration) {
        let sample = elapsed.as_micros().min(u64::MAX as u128) as f64;
        // A lost update between two concurrent calls only drops one sample of an average.
        let old = self.service_us.load(Ordering::Relaxed) as f64;
        let new = if old == 0.0 {
            sample
        } else {
            old + SERVICE_TIME_WEIGHT * (sample - old)
        };
        self.service_us.store(new as u64, Ordering::Relaxed);
    }

    /// When a refused client should come back: the time the running calls and the queue ahead
    /// of it take to drain at the measured service time, in whole seconds within
    /// [`MIN_RETRY_AFTER`, `MAX_RETRY_AFTER`].
    pub fn retry_after(&self) -> Duration {
        let service = Duration::from_micros(self.service_us.load(Ordering::Relaxed));
        let ahead = self.in_system().max(self.max_running) as u32;
        let drain = service * ahead / self.max_running as u32;
        Duration::from_secs(drain.as_secs_f64().ceil() as u64)
            .clamp(MIN_RETRY_AFTER, MAX_RETRY_AFTER)
    }

    fn refusal(&self, message: String) -> ServiceError {
        ServiceError::new(
            ErrorKind::Overloaded,
            "overloaded",
            format!("{message}; retry later"),
        )
        .with_retry_after(self.retry_after())
    }
}

/// One call counted as waiting, until dropped: also when the caller gives up (a REST client that
/// disconnects drops its handler's future mid-wait).
struct Waiting<'a>(&'a Gauge);

impl<'a> Waiting<'a> {
    fn enter(gauge: &'a Gauge) -> Self {
        gauge.inc();
        Self(gauge)
    }
}

impl Drop for Waiting<'_> {
    fn drop(&mut self) {
        self.0.dec();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A caller admitted by `deadline`, spawned, once it holds a place: `in_system` places are
    /// then taken.
    async fn queue_behind(
        admission: &Arc<Admission>,
        deadline: Instant,
        in_system: usize,
    ) -> tokio::task::JoinHandle<Result<(), ServiceError>> {
        let waiter = tokio::spawn({
            let admission = Arc::clone(admission);
            async move { admission.admit(deadline).await.map(drop) }
        });
        while admission.in_system() < in_system {
            tokio::task::yield_now().await;
        }
        waiter
    }

    #[tokio::test]
    async fn a_full_server_queues_up_to_its_limit_then_refuses_with_a_retry_hint() {
        let admission = Arc::new(Admission::new(1, 1, Duration::from_secs(5)));
        let far = Instant::now() + Duration::from_secs(10);
        let running = admission.admit(far).await.unwrap();
        // The second waits in the queue ...
        let queued = queue_behind(&admission, far, 2).await;
        assert_eq!(admission.waiting(), 1);
        // ... the third finds the queue full and is refused at once.
        let refused = admission.admit(far).await.unwrap_err();
        assert_eq!(refused.kind(), ErrorKind::Overloaded);
        assert!(refused.retry_after().unwrap() >= MIN_RETRY_AFTER);
        drop(running);
        queued.await.unwrap().unwrap();
        assert_eq!(admission.in_system(), 0);
        assert_eq!(admission.waiting(), 0);
    }

    #[tokio::test]
    async fn a_caller_that_gives_up_in_the_queue_is_no_longer_counted_as_waiting() {
        let gauge = Gauge::default();
        let admission = Arc::new(
            Admission::new(1, 1, Duration::from_secs(5)).with_waiting_gauge(gauge.clone()),
        );
        let far = Instant::now() + Duration::from_secs(10);
        let _running = admission.admit(far).await.unwrap();
        let waiter = queue_behind(&admission, far, 2).await;
        assert_eq!(gauge.get(), 1);
        waiter.abort();
        assert!(waiter.await.unwrap_err().is_cancelled());
        assert_eq!(gauge.get(), 0);
        assert_eq!(admission.in_system(), 1);
    }

    #[tokio::test]
    async fn a_queued_call_gives_up_at_its_deadline() {
        let admission = Admission::new(1, 4, Duration::from_secs(5));
        let _running = admission
            .admit(Instant::now() + Duration::from_secs(10))
            .await
            .unwrap();
        let start = Instant::now();
        let err = admission
            .admit(start + Duration::from_millis(50))
            .await
            .unwrap_err();
        assert_eq!(err.code(), "overloaded");
        assert!(start.elapsed() >= Duration::from_millis(50));
        assert!(start.elapsed() < Duration::from_secs(2));
        assert_eq!(admission.in_system(), 1);
        assert_eq!(admission.waiting(), 0);
    }

    #[tokio::test]
    async fn a_slot_handed_to_a_waiter_does_not_count_twice() {
        // One slot, one place in the queue: a caller that re-sends the moment its call ends
        // must find the place its predecessor's waiter left, even before that waiter runs.
        let admission = Arc::new(Admission::new(1, 1, Duration::from_secs(5)));
        let far = Instant::now() + Duration::from_secs(10);
        let first = admission.admit(far).await.unwrap();
        let waiter = queue_behind(&admission, far, 2).await;
        drop(first);
        // The waiter holds the slot now but may not have been polled; the next caller queues.
        let next = tokio::spawn({
            let admission = Arc::clone(&admission);
            async move { admission.admit(far).await.map(drop) }
        });
        waiter.await.unwrap().unwrap();
        next.await.unwrap().unwrap();
    }

    #[test]
    fn the_retry_hint_follows_the_measured_service_time() {
        let admission = Admission::new(2, 4, Duration::from_secs(1));
        assert_eq!(admission.retry_after(), MIN_RETRY_AFTER);
        admission.record_service_time(Duration::from_secs(3));
        // Two running at 3 s each on two permits: 3 s to drain.
        assert_eq!(admission.retry_after(), Duration::from_secs(3));
        admission.record_service_time(Duration::from_secs(1000));
        assert_eq!(admission.retry_after(), MAX_RETRY_AFTER);
    }
}
