#!/usr/bin/env bash
# One command: builds the images, starts graspd replicas behind nginx, runs the fixed load
# scenario, prints its report and tears everything down.
#   docker/run-scenario.sh [--replicas 3] [--bin-dir target/release] [--duration 30] [--concurrency 4]
# The report is also left in docker/out/report.json.
set -euo pipefail
cd "$(dirname "$0")/.."
source docker/common.sh

replicas_n=3
bin_dir=target/release
export GRASPD_LOAD_DURATION=30 GRASPD_LOAD_CONCURRENCY=4
while [ $# -gt 0 ]; do
  case "$1" in
    --replicas) replicas_n=$2; shift 2 ;;
    --bin-dir) bin_dir=$2; shift 2 ;;
    --duration) GRASPD_LOAD_DURATION=$2; shift 2 ;;
    --concurrency) GRASPD_LOAD_CONCURRENCY=$2; shift 2 ;;
    *) echo "usage: $0 [--replicas N] [--bin-dir DIR] [--duration S] [--concurrency N]" >&2; exit 2 ;;
  esac
done
project=${GRASPD_COMPOSE_PROJECT:-graspd-scenario}
export GRASPD_REPORT_DIR="$PWD/docker/out"
# Published ports out of the way of a graspd running on the host.
export GRASPD_HTTP_PORT=${GRASPD_HTTP_PORT:-18090} GRASPD_GRPC_PORT=${GRASPD_GRPC_PORT:-50591}

docker/build.sh --bin-dir "$bin_dir"
trap 'compose --profile load down -v --remove-orphans >/dev/null 2>&1 || true' EXIT
mkdir -p "$GRASPD_REPORT_DIR"
# The load generator runs as an unprivileged user in its container.
chmod a+rwx "$GRASPD_REPORT_DIR"
rm -f "$GRASPD_REPORT_DIR/report.json"
log "starting $replicas_n graspd replicas behind nginx"
compose up -d --scale "graspd=$replicas_n" lb
wait_healthy "$(replicas)" 180
log "running the scenario: concurrency $GRASPD_LOAD_CONCURRENCY for ${GRASPD_LOAD_DURATION}s over REST"
compose --profile load run --rm -T load
cat "$GRASPD_REPORT_DIR/report.json"
