# Sourced by docker/run-scenario.sh and docker/test.sh: the Compose command and helpers.

# Compose v2 (`docker compose`) where installed, else v1 (`docker-compose`).
compose() {
  if docker compose version >/dev/null 2>&1; then
    docker compose -f docker/compose.yaml -p "$project" "$@"
  else
    docker-compose -f docker/compose.yaml -p "$project" "$@"
  fi
}

log() { printf '[%s %s] %s\n' "$(basename "$0")" "$(date -u +%H:%M:%S)" "$*" >&2; }

# The container ids of the graspd replicas.
replicas() {
  compose ps -q graspd
}

health_of() {
  docker inspect -f '{{.State.Health.Status}}' "$1" 2>/dev/null || echo gone
}

# Waits until every given container reports healthy (at most $2 seconds for all).
wait_healthy() {
  local ids=$1 limit=${2:-120} start=$SECONDS id
  for id in $ids; do
    while [ "$(health_of "$id")" != healthy ]; do
      if (( SECONDS - start > limit )); then
        log "container $id not healthy after ${limit}s:"; docker logs --tail 30 "$id" >&2; return 1
      fi
      sleep 1
    done
  done
}
