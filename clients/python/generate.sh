#!/usr/bin/env bash
# Generates the Python gRPC stubs of grasp.v1 (grasp/v1/grasp_pb2.py, grasp_pb2_grpc.py) from
# api/grasp/v1/grasp.proto with grpcio-tools, into OUT_DIR (default clients/python/gen, not
# committed: the proto is the one source):
#   clients/python/generate.sh [OUT_DIR]
# Run it with the Python of the clients' virtualenv first on PATH (or set PYTHON).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$here/gen}"
python="${PYTHON:-python3}"
mkdir -p "$out"
"$python" -m grpc_tools.protoc -I "$root/api" --python_out="$out" --grpc_python_out="$out" \
  "$root/api/grasp/v1/grasp.proto"
echo "stubs in $out"
