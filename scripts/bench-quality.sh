#!/usr/bin/env bash
# The quality benchmark of docs/BENCHMARKS.md in one command: fetches the YCB meshes
# (tools/ycb/setup.sh), builds the release binaries, starts graspd with them on spare ports,
# runs `grasp-cli bench quality` on the committed set and writes the report (report.md, SVG
# figures, runs.json) to OUT_DIR, then stops the server.
#
#   usage: scripts/bench-quality.sh [OUT_DIR] [grasp-cli bench quality flags...]
#   e.g.   scripts/bench-quality.sh docs/bench/quality --planners geometric,network
#   env:   GRASPD_MODEL=path.onnx serves that network model for `planner: network`.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-bench-quality}"
shift || true
ycb_dir="${GRASPD_YCB_DIR:-$(tools/ycb/setup.sh | tail -n 1)}"
cargo build --release --locked -p grasp-server -p grasp-cli --bins
http_port=18380
grpc_port=50380
log=$(mktemp)
./target/release/graspd --http-addr "127.0.0.1:${http_port}" --grpc-addr "127.0.0.1:${grpc_port}" \
  --ycb-dir "$ycb_dir" >"$log" 2>&1 &
server_pid=$!
trap 'kill -TERM "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true' EXIT
for _ in $(seq 1 150); do
  curl -fsS "http://127.0.0.1:${http_port}/readyz" >/dev/null 2>&1 && break
  kill -0 "$server_pid" 2>/dev/null || { echo "graspd exited early:"; cat "$log"; exit 1; }
  sleep 0.2
done
./target/release/grasp-cli bench quality --scenes benchmarks/quality-v1 \
  --server "http://127.0.0.1:${http_port}" --out "$out" "$@"
