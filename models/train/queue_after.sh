#!/usr/bin/env bash
# Runs a command once process PID has exited (queues a second training run behind the first
# on the 2 shared cores instead of running both at half speed).
# Usage: models/train/queue_after.sh PID COMMAND...
set -euo pipefail
pid="$1"
shift
while kill -0 "$pid" 2>/dev/null; do sleep 60; done
exec "$@"
