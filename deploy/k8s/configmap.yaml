# graspd's flags, as the environment variables `graspd --help` lists.
apiVersion: v1
kind: ConfigMap
metadata:
  name: graspd
  labels:
    app.kubernetes.io/name: graspd
data:
  GRASPD_HTTP_ADDR: "0.0.0.0:8080"
  GRASPD_GRPC_ADDR: "0.0.0.0:50051"
  # Plans computed at once: the CPUs the pod may use (its CPU limit). Beyond it graspd answers
  # 503 / UNAVAILABLE at once instead of queueing, so clients retry on another replica.
  GRASPD_MAX_CONCURRENT_PLANS: "2"
  GRASPD_REQUEST_TIMEOUT: "30"
  # After SIGTERM: readiness and gRPC health NOT_SERVING while still serving for 2 s (clients
  # that health-check over gRPC move away), then at most 35 s to drain (≥ the request timeout).
  GRASPD_SHUTDOWN_DELAY: "2"
  GRASPD_SHUTDOWN_GRACE: "35"
  GRASPD_OBJECTS_DIR: "/opt/graspd/models/objects"
  GRASPD_LOG_FORMAT: "json"
  RUST_LOG: "info"
