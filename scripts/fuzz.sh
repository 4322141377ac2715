#!/usr/bin/env bash
# Runs every cargo-fuzz target in fuzz/ for SECONDS each (default 600) with libFuzzer and
# AddressSanitizer, one after another, and prints one line per target: executions, corpus
# size, and whether it found a crash (artifacts in fuzz/artifacts/<target>/).
#   scripts/fuzz.sh [SECONDS] [TARGET...]
# Needs a nightly toolchain (`rustup toolchain list`) and cargo-fuzz (`cargo install cargo-fuzz`).
# The corpora grow under fuzz/corpus/ (not committed; the seeds in fuzz/seeds/ are).
set -euo pipefail
cd "$(dirname "$0")/../fuzz"
seconds=${1:-600}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(cargo +nightly fuzz list)
fi
cargo +nightly fuzz build >/dev/null
mkdir -p logs
status=0
for target in "${targets[@]}"; do
  mkdir -p "corpus/$target"
  seeds=()
  [ -d "seeds/$target" ] && seeds=("seeds/$target")
  log="logs/$target.log"
  if cargo +nightly fuzz run "$target" "corpus/$target" "${seeds[@]}" -- \
      -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      >"$log" 2>&1; then
    verdict="no crash"
  else
    verdict="CRASH (see $log and artifacts/$target/)"
    status=1
  fi
  execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  corpus=$(find "corpus/$target" -type f | wc -l)
  printf '%-16s %6ss  %12s executions  %6s corpus inputs  %s\n' \
    "$target" "$seconds" "${execs:-?}" "$corpus" "$verdict"
done
exit "$status"
