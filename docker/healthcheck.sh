#!/bin/sh
# graspd's container health check: REST readiness (`/readyz`) and the gRPC health service
# (grpc.health.v1.Health/Check for the whole server) both say serving.
#   healthcheck.sh [http_port] [grpc_port]
# The gRPC check is a plain HTTP/2 POST: an empty HealthCheckRequest is the 5-byte frame header
# 00 00000000 (uncompressed, length 0); SERVING is the response message `status = 1`, i.e. the
# frame 00 00000002 08 01.
set -eu
http_port=${1:-8080}
grpc_port=${2:-50051}
curl -fsS -o /dev/null --max-time 2 "http://127.0.0.1:${http_port}/readyz"
answer=$(printf '\000\000\000\000\000' | curl -sS --max-time 2 --http2-prior-knowledge \
  -H 'content-type: application/grpc' -H 'te: trailers' --data-binary @- \
  "http://127.0.0.1:${grpc_port}/grpc.health.v1.Health/Check" | od -An -tx1 | tr -d ' \n')
[ "$answer" = "00000000020801" ] || { echo "gRPC health: not serving ($answer)" >&2; exit 1; }
