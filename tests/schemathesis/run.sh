#!/usr/bin/env bash
# Schemathesis against a running graspd, as .ci/run runs it:
#   tests/schemathesis/run.sh GRASPD_HTTP_URL [REPORT_DIR]
# Makes a virtualenv with the pinned packages (target/schemathesis-venv, reused when present;
# $SCHEMATHESIS_VENV overrides it), then runs every check of Schemathesis on the repository's
# openapi.yaml with the settings of schemathesis.toml (fixed seed, bounded examples) and the
# repairs of hooks.py, in the examples and fuzzing phases: the coverage phase derives its cases
# from every keyword of the schema and takes over 9 minutes on 2 cores against the debug server.
# Exits non-zero on any failure; the JUnit report is kept in REPORT_DIR (default a new temporary
# directory, printed at the end).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
url="${1:?usage: tests/schemathesis/run.sh GRASPD_HTTP_URL [REPORT_DIR]}"
reports="${2:-$(mktemp -d)}"

venv="${SCHEMATHESIS_VENV:-$root/target/schemathesis-venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check -r "$here/requirements.txt"

mkdir -p "$reports"
status=0
# The hooks module is imported by name from its directory.
PYTHONPATH="$here${PYTHONPATH:+:$PYTHONPATH}" SCHEMATHESIS_HOOKS=hooks \
  "$venv/bin/schemathesis" --config-file "$here/schemathesis.toml" run "$root/openapi.yaml" \
  --url "$url" --checks all --phases examples,fuzzing --report junit --report-junit-path "$reports/junit.xml" \
  --no-color || status=$?
echo "schemathesis report: $reports/junit.xml"
exit "$status"
