#!/usr/bin/env bash
# The Python example clients against a running graspd, as .ci/run runs them:
#   clients/python/run.sh GRASPD_HTTP_URL GRASPD_GRPC_URL
# Makes a virtualenv with the pinned packages (target/python-clients-venv, reused when present;
# $CLIENTS_VENV overrides it), generates the gRPC stubs into a temporary directory, then plans
# examples/scene.ply and the drawer_pull task of examples/functional over REST and over gRPC,
# sends examples/grpc_plan_request.json (protobuf JSON, as grpcurl takes it) over gRPC, checks
# the README's grpcurl bodies against the proto, and runs both --demo-error paths, which must
# exit 1 with the refusal naming the field at fault.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
http_url="${1:?usage: clients/python/run.sh GRASPD_HTTP_URL GRASPD_GRPC_URL}"
grpc_url="${2:?usage: clients/python/run.sh GRASPD_HTTP_URL GRASPD_GRPC_URL}"
# grpcio takes host:port, not a URL.
grpc_target="${grpc_url#*://}"

venv="${CLIENTS_VENV:-$root/target/python-clients-venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check -r "$here/requirements.txt"
python="$venv/bin/python"

stubs="$(mktemp -d)"
trap 'rm -rf "$stubs"' EXIT
PYTHON="$python" "$here/generate.sh" "$stubs"

# `expect STATUS PATTERN... -- COMMAND...`: COMMAND must exit with STATUS and print a line
# matching each extended regex PATTERN.
expect() {
  local want="$1" patterns=() output status=0
  shift
  while [ "$1" != "--" ]; do patterns+=("$1"); shift; done
  shift
  echo "+ ${*#"$root/"}"
  output="$("$@" 2>&1)" || status=$?
  printf '%s\n' "$output"
  if [ "$status" -ne "$want" ]; then
    echo "expected exit status $want, got $status: $*" >&2
    return 1
  fi
  for pattern in "${patterns[@]}"; do
    grep -qE -- "$pattern" <<<"$output" || { echo "no line matches \`$pattern\`: $*" >&2; return 1; }
  done
}
planned='^[1-9][0-9]* grasps from'
rest=("$python" "$here/rest_client.py" --url "$http_url")
grpc=("$python" "$here/grpc_client.py" --stubs "$stubs" --target "$grpc_target")
drawer="$root/examples/functional/drawer_pull.ply"

expect 0 "$planned" "^rejected: " -- "${rest[@]}" --cloud "$root/examples/scene.ply"
expect 0 "$planned" "^task frame \(registration\)" -- "${rest[@]}" --cloud "$drawer" --task drawer_pull
expect 0 "$planned" "^rejected: REJECT_REASON_" -- "${grpc[@]}" --cloud "$root/examples/scene.ply"
expect 0 "$planned" "^task frame \(TASK_FRAME_SOURCE_REGISTRATION\)" \
  -- "${grpc[@]}" --cloud "$drawer" --task drawer_pull
expect 0 "$planned" -- "${grpc[@]}" --request-json "$root/examples/grpc_plan_request.json"
expect 0 "^Plan: a valid PlanRequest" "^Register: a valid RegisterRequest" \
  -- "$python" "$here/check_grpcurl_examples.py" --stubs "$stubs" "$root/README.md"
# The refusals, as the clients document them: exit 1 and the field at fault named.
expect 1 "^refused: HTTP 400 invalid_argument, field max_grasps" \
  -- "${rest[@]}" --demo-error
expect 1 "^refused: INVALID_ARGUMENT" "ErrorInfo reason INVALID_ARGUMENT, domain graspd" \
  "BadRequest field task\.kind" -- "${grpc[@]}" --demo-error
echo "Python clients: all passed"
