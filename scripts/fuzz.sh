#!/usr/bin/env bash
# Runs every libFuzzer harness of a `make fuzz` build for FUZZ_SECONDS each and prints, per
# harness, the wall time, the executions and the crashes (docs/fuzzing.md).
#   scripts/fuzz.sh BUILD_DIR
# Environment: FUZZ_SECONDS (default 60) per harness; FUZZ_PARALLEL (default 1) harnesses at
# a time; FUZZ_TIMEOUT (default 10) seconds of wall time one input may take before it counts
# as a hang (libFuzzer's clock is the wall: on a loaded machine raise it, and replay a
# timeout-* file alone to tell a hang from starvation); FUZZ_ONLY (a grep -E regex of harness names); FUZZ_NICE (default 19: idle CPU only);
# FUZZ_OUT (default BUILD_DIR/fuzz-runs): per harness a working corpus (seeded from
# tests/fuzz/corpus/<harness>, never written back), crash-*/leak-*/timeout-*/oom-* files and
# the log.
set -euo pipefail
BUILD=${1:?usage: scripts/fuzz.sh BUILD_DIR}
SECONDS_EACH=${FUZZ_SECONDS:-60}
PARALLEL=${FUZZ_PARALLEL:-1}
NICE=${FUZZ_NICE:-19}
OUT=${FUZZ_OUT:-$BUILD/fuzz-runs}
SRC=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$OUT"

harnesses=()
for f in "$BUILD"/fuzz/fuzz_*; do
  [ -x "$f" ] || continue
  name=$(basename "$f"); name=${name#fuzz_}
  if [ -n "${FUZZ_ONLY:-}" ] && ! grep -Eq "$FUZZ_ONLY" <<<"$name"; then continue; fi
  harnesses+=("$name")
done
[ ${#harnesses[@]} -gt 0 ] || { echo "fuzz: no harnesses in $BUILD/fuzz" >&2; exit 1; }

run_one() {
  local name=$1 dir=$OUT/$1
  mkdir -p "$dir/corpus" "$dir/artifacts"
  cp -n "$SRC/tests/fuzz/corpus/$name"/* "$dir/corpus/" 2>/dev/null || true
  local start=$(date +%s)
  # -rss_limit_mb / -malloc_limit_mb: "unbounded memory on a small input" is a finding.
  # -timeout: one input taking longer than FUZZ_TIMEOUT s is a hang. -max_len: small inputs.
  # The CPU seconds (user + system) go to $dir/cpu_s: on a shared machine they, not the wall
  # time, say how much fuzzing a harness got.
  local TIMEFORMAT='%3U %3S'
  { time ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 UBSAN_OPTIONS=print_stacktrace=1 \
      nice -n "$NICE" "$BUILD/fuzz/fuzz_$name" "$dir/corpus" -max_total_time="$SECONDS_EACH" \
      -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout="${FUZZ_TIMEOUT:-10}" -max_len=4096 -print_final_stats=1 \
      -artifact_prefix="$dir/artifacts/" >"$dir/log.txt" 2>&1 || true; } 2>"$dir/time.txt"
  awk '{printf "%.0f\n", $1 + $2}' "$dir/time.txt" >"$dir/cpu_s"
  echo $(( $(date +%s) - start )) >"$dir/wall_s"
}

running=0
for name in "${harnesses[@]}"; do
  run_one "$name" &
  running=$((running + 1))
  if [ "$running" -ge "$PARALLEL" ]; then wait -n || true; running=$((running - 1)); fi
done
wait

printf '%-22s %8s %8s %14s %8s %8s\n' harness wall_s cpu_s executions crashes corpus
status=0
for name in "${harnesses[@]}"; do
  dir=$OUT/$name
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$dir/log.txt" | tail -1 | awk '{print $2}')
  # slow-unit-* files (an input slower than 10 s of wall time) are not findings by themselves.
  crashes=$(find "$dir/artifacts" -type f ! -name 'slow-unit-*' | wc -l)
  corpus=$(find "$dir/corpus" -type f | wc -l)
  printf '%-22s %8s %8s %14s %8s %8s\n' "$name" "$(cat "$dir/wall_s")" "$(cat "$dir/cpu_s")" "${execs:-?}" \
    "$crashes" "$corpus"
  if [ "$crashes" -gt 0 ]; then
    status=1
    find "$dir/artifacts" -type f ! -name 'slow-unit-*' | sed 's/^/    /'
  fi
done
[ "$status" -eq 0 ] || echo "fuzz: findings above (logs in $OUT/<harness>/log.txt)" >&2
exit $status
