#!/usr/bin/env bash
# End-to-end browser test of graspd's /viewer against a running server:
#   tests/browser/run.sh http://127.0.0.1:8080 [screenshot.png]
# Makes a virtualenv with the pinned Playwright (target/browser-venv, reused when present) and
# drives the system Chromium (`chromium` on PATH, or $CHROMIUM) headless. Fails on any console
# or page error.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
url="${1:?usage: tests/browser/run.sh GRASPD_HTTP_URL [screenshot.png]}"
screenshot="${2:-$root/target/viewer.png}"

chromium="${CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}"
if [ -z "$chromium" ]; then
  echo "no chromium on PATH: apt-get install chromium (or set CHROMIUM)" >&2
  exit 1
fi

venv="${BROWSER_TEST_VENV:-$root/target/browser-venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check -r "$here/requirements.txt"

mkdir -p "$(dirname "$screenshot")"
exec "$venv/bin/python" "$here/viewer_test.py" --url "$url" --chromium "$chromium" \
  --screenshot "$screenshot"
