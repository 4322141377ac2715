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
. scripts/lib/graspd.sh
trap stop_graspd EXIT
start_graspd ./target/release/graspd "$(mktemp)" "$http_port" "$grpc_port" --ycb-dir "$ycb_dir"
./target/release/grasp-cli bench quality --scenes benchmarks/quality-v1 \
  --server "http://127.0.0.1:${http_port}" --out "$out" "$@"
