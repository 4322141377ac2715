# graspd as users run it: N replicas (default 3) behind nginx, and a load generator.
#   docker/build.sh                                  # the images (no registry needed)
#   docker-compose -f docker/compose.yaml -p graspd up -d --scale graspd=3 lb
#   docker-compose -f docker/compose.yaml -p graspd run --rm load    # the fixed scenario
#   docker-compose -f docker/compose.yaml -p graspd down
# (`docker compose` works the same.) docker/run-scenario.sh does all of it in one command.
services:
  graspd:
    image: ${GRASPD_IMAGE:-graspd:local}
    environment:
      # One plan per core: graspd's default admission limit is the CPU count it sees, which in
      # a container is the host's; set it to the cores each replica may use.
      GRASPD_MAX_CONCURRENT_PLANS: ${GRASPD_MAX_CONCURRENT_PLANS:-2}
      # Serve on for 2 s after SIGTERM with readiness down, then drain for up to 35 s (≥ the
      # 30 s request timeout).
      GRASPD_SHUTDOWN_DELAY: "2"
      GRASPD_SHUTDOWN_GRACE: "35"
      GRASPD_LOG_FORMAT: json
      RUST_LOG: warn
    stop_grace_period: 40s
    healthcheck:
      test: ["CMD", "/usr/local/bin/graspd-healthcheck"]
      interval: 2s
      timeout: 3s
      retries: 3
      start_period: 60s
    restart: "no"

  lb:
    image: ${GRASPD_LB_IMAGE:-graspd-lb:bookworm}
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    ports:
      - "${GRASPD_HTTP_PORT:-8080}:8080"
      - "${GRASPD_GRPC_PORT:-50051}:50051"
    depends_on:
      graspd:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/lb-health"]
      interval: 2s
      timeout: 2s
      retries: 3

  # The fixed scenario: the example scene, network planner, 4 requests in flight for 30 s over
  # REST, the JSON report written to ${GRASPD_REPORT_DIR:-./out}/report.json.
  load:
    image: ${GRASPD_LOAD_IMAGE:-grasp-load:local}
    profiles: ["load"]
    depends_on:
      lb:
        condition: service_healthy
    volumes:
      - ${GRASPD_REPORT_DIR:-./out}:/reports
    command:
      - bench
      - load
      - --server=http://lb:8080
      - --request=scenario/plan.json
      - --cloud=examples/scene.ply
      - --concurrency=${GRASPD_LOAD_CONCURRENCY:-4}
      - --duration=${GRASPD_LOAD_DURATION:-30}
      - --out=/reports/report.json
