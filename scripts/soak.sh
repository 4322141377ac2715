#!/usr/bin/env bash
# The soak of docs/BENCHMARKS.md in one command: starts graspd (release binaries of --bin-dir) on
# spare ports, measures its capacity (closed loop at concurrency 4 for 20 s: the admission queue
# keeps every core busy), then sends /plan open-loop at half that rate (`grasp-cli bench load
# --rate`) for --duration seconds while sampling the server's resident memory every 10 s.
# Writes capacity.json, soak.json (the load report), rss.csv (seconds since the soak started,
# VmRSS in kB) and summary.md to OUT_DIR, and exits non-zero when RSS after the warm-up is not
# flat within 10 % (max over min) or any request failed.
#
#   usage: scripts/soak.sh OUT_DIR [--bin-dir DIR] [--cloud FILE] [--duration SECONDS]
#                          [--warmup SECONDS] [--rate PLANS_PER_S] [--grpc] [-- graspd flags...]
#   e.g.   scripts/soak.sh /tmp/soak                      # 30 minutes on examples/scene.ply
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:?usage: scripts/soak.sh OUT_DIR [options]}"
shift
bin_dir=target/release
cloud=examples/scene.ply
duration=1800
warmup=300
rate=
transport_flags=()
server_flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --bin-dir) bin_dir="$2"; shift 2 ;;
    --cloud) cloud="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --warmup) warmup="$2"; shift 2 ;;
    --rate) rate="$2"; shift 2 ;;
    --grpc) transport_flags=(--grpc); shift ;;
    --) shift; server_flags=("$@"); break ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
http_port=18490
grpc_port=50490
server="http://127.0.0.1:${http_port}"
[ ${#transport_flags[@]} -gt 0 ] && server="http://127.0.0.1:${grpc_port}"
. scripts/lib/graspd.sh
sampler_pid=
trap 'kill "$sampler_pid" 2>/dev/null || true; stop_graspd' EXIT
start_graspd "$bin_dir/graspd" "$out/graspd.log" "$http_port" "$grpc_port" --log-format json \
  "${server_flags[@]}"
request="$out/request.json"
echo '{"max_grasps": 10}' >"$request"
load() {
  "$bin_dir/grasp-cli" bench load --request "$request" --cloud "$cloud" --server "$server" \
    "${transport_flags[@]}" --json "$@" >/dev/null
}
if [ -z "$rate" ]; then
  load --concurrency 4 --duration 20 --out "$out/capacity.json"
  rate=$(python3 -c 'import json,sys; print(round(json.load(open(sys.argv[1]))["ok_per_s"] / 2, 2))' \
    "$out/capacity.json")
fi
echo "soak: ${rate} plans/s for ${duration} s against ${server}" >&2

rss_kb() { awk '/VmRSS/ {print $2}' "/proc/${server_pid}/status"; }
echo "seconds,rss_kb" >"$out/rss.csv"
start=$(date +%s)
(
  while kill -0 "$server_pid" 2>/dev/null; do
    echo "$(( $(date +%s) - start )),$(rss_kb)" >>"$out/rss.csv"
    sleep 10
  done
) &
sampler_pid=$!
# At most 8 in flight: room for the schedule to catch up after a slow plan without queueing
# more than the server's admission allows.
load --rate "$rate" --concurrency 8 --duration "$duration" --out "$out/soak.json"
kill "$sampler_pid" 2>/dev/null || true
echo "$(( $(date +%s) - start )),$(rss_kb)" >>"$out/rss.csv"
peak_rss_kb=$(awk '/VmHWM/ {print $2}' "/proc/${server_pid}/status")

python3 - "$out" "$cloud" "$duration" "$warmup" "$rate" "$peak_rss_kb" <<'PY'
import csv, json, pathlib, sys
out, cloud, duration, warmup, rate, peak_kb = sys.argv[1:7]
out = pathlib.Path(out)
samples = [(int(r["seconds"]), int(r["rss_kb"])) for r in csv.DictReader(open(out / "rss.csv"))]
steady = [kb for t, kb in samples if t >= int(warmup)]
report = json.loads((out / "soak.json").read_text())
lat = report["latency_ms"] or {}
lo, hi = min(steady), max(steady)
spread = (hi - lo) / lo
flat = spread <= 0.10
clean = report["failed"] == 0
rows = [
    f"Soak: `{cloud}`, {report['run']['transport']}, {rate} plans/s open loop for {duration} s "
    f"(half the measured capacity unless --rate was given), RSS every 10 s.",
    "",
    "| | value |",
    "| --- | --- |",
    f"| requests | {report['requests']} ({report['ok']} ok, {report['failed']} failed) |",
    f"| statuses | {', '.join(f'{k}: {v}' for k, v in sorted(report['statuses'].items()))} |",
    f"| plans/s | {report['ok_per_s']:.2f} |",
    f"| latency p50 / p99 / max ms | {lat.get('p50', 0):.1f} / {lat.get('p99', 0):.1f} / {lat.get('max', 0):.1f} |",
    f"| RSS at start | {samples[0][1] / 1024:.1f} MB |",
    f"| RSS after the {warmup} s warm-up: min / max | {lo / 1024:.1f} / {hi / 1024:.1f} MB |",
    f"| RSS at the end | {samples[-1][1] / 1024:.1f} MB |",
    f"| peak RSS (VmHWM) | {int(peak_kb) / 1024:.1f} MB |",
    f"| spread after warm-up (max / min - 1) | {spread * 100:.1f} % ({'flat' if flat else 'NOT flat'} within 10 %) |",
    "",
]
(out / "summary.md").write_text("\n".join(rows))
print("\n".join(rows))
sys.exit(0 if flat and clean else 1)
PY
