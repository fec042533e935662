#!/usr/bin/env bash
# Runs each fuzz target for RUNS executions (default 1,100,000), one after the other, from the
# committed seeds (fuzz/seeds/TARGET, plus walking2.c3d for c3d, plus fuzz/seeds-local/TARGET
# when make_seeds.py wrote it from shared/), and prints the last libFuzzer
# status line of each (execution count, coverage, corpus). Stops at the first crash, leaving it
# in artifacts/TARGET/. Usage: fuzz/run_campaign.sh [TARGET...]   (default: all targets)
set -euo pipefail
cd "$(dirname "$0")"
RUNS="${RUNS:-1100000}"
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(c3d text gltf osim markerset session analyze)
declare -A max_len=([c3d]=65536 [text]=65536 [gltf]=16384 [osim]=65536 [markerset]=8192 [session]=4096 [analyze]=512)
mkdir -p logs
for t in "${targets[@]}"; do
  mkdir -p "corpus/$t" "artifacts/$t"
  cp -n seeds/"$t"/* "corpus/$t/"
  # Seeds cut at run time from files that are not committed (make_seeds.py), when present.
  if [ -d "seeds-local/$t" ]; then cp -n seeds-local/"$t"/* "corpus/$t/"; fi
  [ "$t" = c3d ] && cp -n ../tests/data/walking2.c3d "corpus/$t/"
  start=$(date +%s)
  RUSTC_BOOTSTRAP=1 nice -n 19 cargo fuzz run -s none "$t" "corpus/$t" -- \
    -runs="$RUNS" -rss_limit_mb=2048 -timeout=10 -max_len="${max_len[$t]}" \
    -artifact_prefix="artifacts/$t/" -print_final_stats=1 > "logs/$t.log" 2>&1 || {
      echo "$t: stopped (see fuzz/logs/$t.log and fuzz/artifacts/$t/)"; exit 1; }
  secs=$(( $(date +%s) - start ))
  echo "$t: $(grep -E '^#[0-9]+' "logs/$t.log" | tail -1) ($secs s, corpus $(ls "corpus/$t" | wc -l) files)"
done
