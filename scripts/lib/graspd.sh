# Sourced by the benchmark scripts: a graspd of their own on loopback ports.
#   start_graspd BIN LOG HTTP_PORT GRPC_PORT [graspd flags...]
# starts BIN in the background with its output in LOG, sets server_pid and returns once /readyz
# answers (exits the script, showing the log, if graspd dies or is not ready in 30 s);
# stop_graspd sends SIGTERM and waits, for the scripts' EXIT traps (harmless before a start).
server_pid=
start_graspd() {
  local bin="$1" log="$2" http_port="$3" grpc_port="$4"
  shift 4
  "$bin" --http-addr "127.0.0.1:${http_port}" --grpc-addr "127.0.0.1:${grpc_port}" "$@" \
    >"$log" 2>&1 &
  server_pid=$!
  for _ in $(seq 1 150); do
    curl -fsS "http://127.0.0.1:${http_port}/readyz" >/dev/null 2>&1 && return 0
    kill -0 "$server_pid" 2>/dev/null || { echo "graspd exited early:"; cat "$log"; exit 1; }
    sleep 0.2
  done
  echo "graspd was not ready within 30 s:"; cat "$log"; exit 1
}
stop_graspd() {
  [ -n "$server_pid" ] || return 0
  kill -TERM "$server_pid" 2>/dev/null || true
  wait "$server_pid" 2>/dev/null || true
}
