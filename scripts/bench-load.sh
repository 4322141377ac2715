#!/usr/bin/env bash
# The load table of docs/BENCHMARKS.md in one command: starts graspd (release binaries of
# --bin-dir) on spare ports, runs `grasp-cli bench load` closed-loop at each concurrency over REST
# and gRPC on one cloud, and writes one JSON report per run plus table.md (p50/p90/p99, plans/s,
# status counts, the server's peak RSS) to OUT_DIR.
#
#   usage: scripts/bench-load.sh OUT_DIR [--bin-dir DIR] [--cloud FILE] [--concurrency "1 2 4 8"]
#                                [--duration SECONDS] [--max-grasps N] [-- graspd flags...]
#   e.g.   scripts/bench-load.sh /tmp/load --cloud examples/scene.ply --duration 20
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:?usage: scripts/bench-load.sh OUT_DIR [options]}"
shift
bin_dir=target/release
cloud=examples/scene.ply
concurrency="1 2 4 8"
duration=20
max_grasps=10
server_flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --bin-dir) bin_dir="$2"; shift 2 ;;
    --cloud) cloud="$2"; shift 2 ;;
    --concurrency) concurrency="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --max-grasps) max_grasps="$2"; shift 2 ;;
    --) shift; server_flags=("$@"); break ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
http_port=18480
grpc_port=50480
. scripts/lib/graspd.sh
trap stop_graspd EXIT
start_graspd "$bin_dir/graspd" "$out/graspd.log" "$http_port" "$grpc_port" --log-format json \
  "${server_flags[@]}"
request="$out/request.json"
echo "{\"max_grasps\": ${max_grasps}}" >"$request"
# One warm-up plan per transport: the first request builds lazily initialised state.
for transport in rest grpc; do
  grpc_flag=(); server="http://127.0.0.1:${http_port}"
  if [ "$transport" = grpc ]; then grpc_flag=(--grpc); server="http://127.0.0.1:${grpc_port}"; fi
  "$bin_dir/grasp-cli" bench load --request "$request" --cloud "$cloud" --requests 2 \
    --server "$server" "${grpc_flag[@]}" --json >/dev/null
  for c in $concurrency; do
    "$bin_dir/grasp-cli" bench load --request "$request" --cloud "$cloud" --concurrency "$c" \
      --duration "$duration" --server "$server" "${grpc_flag[@]}" --json \
      --out "$out/${transport}-c${c}.json" >/dev/null
    echo "$transport c=$c done" >&2
  done
done
peak_rss_kb=$(awk '/VmHWM/ {print $2}' "/proc/${server_pid}/status")
python3 - "$out" "$cloud" "$duration" "$peak_rss_kb" "$concurrency" <<'PY'
import json, pathlib, sys
out, cloud, duration, rss_kb, conc = sys.argv[1:6]
rows = ["| transport | concurrency | plans/s | p50 ms | p90 ms | p99 ms | statuses | refused: with Retry-After, p99 ms |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |"]
for transport in ("rest", "grpc"):
    for c in conc.split():
        r = json.loads(pathlib.Path(out, f"{transport}-c{c}.json").read_text())
        lat = r["latency_ms"]
        statuses = ", ".join(f"{k}: {v}" for k, v in sorted(r["statuses"].items()))
        refused = r.get("refused")
        refused = (f"{refused['with_retry_after']} of {refused['count']}, "
                   f"{refused['latency_ms']['p99']:.1f}") if refused else "none"
        rows.append(f"| {transport} | {c} | {r['ok_per_s']:.1f} | {lat['p50']:.1f} | "
                    f"{lat['p90']:.1f} | {lat['p99']:.1f} | {statuses} | {refused} |")
rows.append("")
rows.append(f"Cloud `{cloud}`, {duration} s per row, server peak RSS {int(rss_kb) / 1024:.0f} MB.")
pathlib.Path(out, "table.md").write_text("\n".join(rows) + "\n")
print("\n".join(rows))
PY
