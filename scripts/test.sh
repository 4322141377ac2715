#!/usr/bin/env bash
# The test command of the README: every unit, property, golden-fixture and end-to-end test of the
# workspace. End-to-end tests start graspd in-process on 127.0.0.1:0 unless GRASPD_HTTP_URL and
# GRASPD_GRPC_URL point them at a running server.
set -euo pipefail
cd "$(dirname "$0")/.."
# The end-to-end tests run the grasp-cli binary, which `cargo test` builds only as a test harness.
# All targets, not just the binaries: `--bins` alone resolves the dependencies' features without
# the dev-dependencies and so builds them a second time beside what `cargo test` needs.
cargo build --workspace --all-targets --locked
cargo test --workspace --locked "$@"
