#!/usr/bin/env bash
# Tests across containers: three graspd replicas behind nginx, loaded by grasp-cli in its own
# container.
#   1. load spreads over every replica, for REST and for gRPC (one HTTP/2 connection);
#   2. killing a replica under load loses at most the requests in flight on it, and nginx stops
#      sending to it within a few seconds;
#   3. a rolling restart (SIGTERM one replica at a time, each waiting for the last to be healthy)
#      under load, over REST and gRPC at once, fails no request.
#   docker/test.sh [--bin-dir target/debug]
# Exits 0 with "skipped: no Docker daemon" where `docker info` fails.
set -euo pipefail
cd "$(dirname "$0")/.."
source docker/common.sh

bin_dir=target/debug
while [ $# -gt 0 ]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    *) echo "usage: $0 [--bin-dir DIR]" >&2; exit 2 ;;
  esac
done
if ! docker info >/dev/null 2>&1; then
  echo "skipped: no Docker daemon (docker info failed): container tests not run"
  exit 0
fi

project=graspd-test
export GRASPD_IMAGE=graspd:test GRASPD_LOAD_IMAGE=grasp-load:test GRASPD_MAX_CONCURRENT_PLANS=2
export GRASPD_HTTP_PORT=${GRASPD_HTTP_PORT:-18190} GRASPD_GRPC_PORT=${GRASPD_GRPC_PORT:-50691}
export GRASPD_REPORT_DIR
GRASPD_REPORT_DIR=$(mktemp -d)
chmod a+rwx "$GRASPD_REPORT_DIR"
# The geometric planner keeps the debug build's requests short; the network planner is the
# scenario's (run-scenario.sh) and the benchmark's.
request='{"planner": "geometric", "max_grasps": 5}'
printf '%s\n' "$request" >"$GRASPD_REPORT_DIR/request.json"

cleanup() {
  compose --profile load down -v --remove-orphans >/dev/null 2>&1 || true
  rm -rf "$GRASPD_REPORT_DIR"
}
trap cleanup EXIT
failures=0
fail() { log "FAIL: $*"; failures=$((failures + 1)); }
pass() { log "ok: $*"; }

docker/build.sh --bin-dir "$bin_dir" --tag graspd:test
compose up -d --scale graspd=3 lb
wait_healthy "$(replicas)" 180
lb=$(compose ps -q lb)
wait_healthy "$lb" 30

# `grasp-cli bench load` in the load image, through nginx; the JSON report on stdout. No deps:
# `run` would otherwise start the replicas a test has stopped.
load() {
  compose --profile load run --rm -T --no-deps load bench load --json --server "$@" \
    --request /reports/request.json --cloud examples/scene.ply
}
json_field() { python3 -c 'import json, sys; r = json.load(sys.stdin); print(eval(sys.argv[1], {}, {"r": r}))' "$1"; }

# Successful /plan requests a replica has answered, by transport, from its /metrics.
plans_served() {
  local id=$1 transport=$2
  docker exec "$id" curl -fsS http://127.0.0.1:8080/metrics \
    | awk -v t="$transport" '
        $1 ~ "^graspd_requests_total[{]transport=\"" t "\"" && $1 ~ /[Pp]lan"/ &&
        ($1 ~ /status="200"/ || $1 ~ /status="Ok"/) { n += $2 }
        END { print n + 0 }'
}

# --- 1. spread -------------------------------------------------------------------------------
for transport in http grpc; do
  ids=$(replicas)
  declare -A before=()
  for id in $ids; do before[$id]=$(plans_served "$id" "$transport"); done
  if [ "$transport" = grpc ]; then
    # One worker: every request on one HTTP/2 connection to nginx.
    report=$(load http://lb:50051 --grpc --concurrency 1 --requests 18)
  else
    report=$(load http://lb:8080 --concurrency 3 --requests 18)
  fi
  ok=$(json_field 'r["ok"]' <<<"$report")
  counts=()
  for id in $ids; do counts+=($(( $(plans_served "$id" "$transport") - before[$id] ))); done
  log "$transport: $ok of 18 ok; per replica: ${counts[*]}"
  [ "$ok" = 18 ] || fail "$transport spread run: $report"
  for n in "${counts[@]}"; do
    [ "$n" -ge 1 ] || fail "$transport: a replica got no request (${counts[*]})"
  done
  [ "$failures" = 0 ] && pass "$transport requests spread over all 3 replicas (${counts[*]})"
done

# --- 2. killing a replica under load ---------------------------------------------------------
concurrency=4
load http://lb:8080 --concurrency "$concurrency" --duration 12 >"$GRASPD_REPORT_DIR/kill.json" &
load_pid=$!
sleep 4
# sed reads to the end: `head` would close the pipe early, and the SIGPIPE compose may then get
# fails the assignment under pipefail and ends the script without a word.
victim=$(replicas | sed -n 1p)
victim_ip=$(docker inspect -f '{{range .NetworkSettings.Networks}}{{.IPAddress}}{{end}}' "$victim")
docker kill -s KILL "$victim" >/dev/null
killed_at=$(date -u +%s)
log "killed replica ${victim:0:12} ($victim_ip) under load"
wait "$load_pid"
failed=$(json_field 'r["failed"]' <"$GRASPD_REPORT_DIR/kill.json")
ok=$(json_field 'r["ok"]' <"$GRASPD_REPORT_DIR/kill.json")
log "replica kill: $ok ok, $failed failed; statuses $(json_field 'r["statuses"]' <"$GRASPD_REPORT_DIR/kill.json")"
[ "$failed" -le "$concurrency" ] || fail "replica kill lost $failed requests, more than the $concurrency in flight"
# nginx's own record of connections to the dead address: none later than 3 s after the kill.
last_attempt=$(docker logs -t "$lb" 2>&1 | grep -F "$victim_ip" | tail -n 1 | cut -d' ' -f1 || true)
if [ -n "$last_attempt" ]; then
  last_s=$(date -u -d "$last_attempt" +%s)
  (( last_s - killed_at <= 3 )) || fail "nginx still tried the killed replica $(( last_s - killed_at ))s after the kill"
  log "nginx's last attempt on the killed replica: $(( last_s - killed_at ))s after the kill"
fi
after=$(load http://lb:8080 --concurrency "$concurrency" --requests 8)
[ "$(json_field 'r["failed"]' <<<"$after")" = 0 ] || fail "requests failed after the kill: $after"
[ "$failures" = 0 ] && pass "replica kill: $failed lost (at most $concurrency in flight), none afterwards"
echo "{\"kill_failed\": $failed, \"kill_ok\": $ok}" >"$GRASPD_REPORT_DIR/kill-summary.json"
docker start "$victim" >/dev/null
wait_healthy "$(replicas)" 180

# --- 3. rolling restart under load -----------------------------------------------------------
# Two requests in flight in all, the admission limit of one replica: with a replica down the
# others have room for every request, so any failure is the restart's. (nginx retries a REST
# 503 elsewhere, but gRPC's UNAVAILABLE reaches the client.)
duration=${GRASPD_TEST_ROLLING_DURATION:-90}
load http://lb:8080 --concurrency 1 --duration "$duration" >"$GRASPD_REPORT_DIR/rolling-rest.json" &
rest_pid=$!
load http://lb:50051 --grpc --concurrency 1 --duration "$duration" >"$GRASPD_REPORT_DIR/rolling-grpc.json" &
grpc_pid=$!
sleep 3
for id in $(replicas); do
  log "restarting replica ${id:0:12} (SIGTERM, then start)"
  docker restart -t 30 "$id" >/dev/null
  wait_healthy "$id" 180
done
if ! kill -0 "$rest_pid" 2>/dev/null || ! kill -0 "$grpc_pid" 2>/dev/null; then
  fail "the load ended before the rolling restart did: raise GRASPD_TEST_ROLLING_DURATION"
fi
wait "$rest_pid" "$grpc_pid"
for t in rest grpc; do
  f=$GRASPD_REPORT_DIR/rolling-$t.json
  log "rolling restart, $t: $(json_field 'r["ok"]' <"$f") ok, $(json_field 'r["failed"]' <"$f") failed; statuses $(json_field 'r["statuses"]' <"$f")"
  [ "$(json_field 'r["failed"]' <"$f")" = 0 ] || fail "rolling restart failed $t requests: $(cat "$f")"
done
[ "$failures" = 0 ] && pass "rolling restart under REST and gRPC load: no failed request"

if [ "$failures" != 0 ]; then
  log "$failures check(s) failed"
  exit 1
fi
log "all container tests passed"
