#!/usr/bin/env bash
# Builds the fuzz preset (clang, libFuzzer, ASan + UBSan) and runs each fuzz
# target for SECONDS (default 30) on a copy of its seed corpus in fuzz/corpus/.
# A crash, leak, sanitizer report, escaping non-vitruvian exception, hang
# (> 10 s on one input) or memory use over 2 GB stops the run with a non-zero
# exit and leaves the input in build/fuzz/findings/<target>/.
# Usage: scripts/fuzz.sh [TARGET|all] [SECONDS]   (FUZZ_BUILD=0: skip the build, for
# several runs side by side)
set -euo pipefail
cd "$(dirname "$0")/.."
target="${1:-all}"
seconds="${2:-30}"
all=(model_toml tracker_config localize_config pose_jsonl ground_truth keypoints bvh pcd ply pfm
     depth_png calibration)
if [ "$target" = all ]; then targets=("${all[@]}"); else targets=("$target"); fi

if [ "${FUZZ_BUILD:-1}" != 0 ]; then
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz -j "$(nproc)"
fi

status=0
printf '%-16s %8s %12s %8s %s\n' target seconds executions coverage result
for t in "${targets[@]}"; do
  bin="build/fuzz/fuzz/${t}_fuzz"
  [ -x "$bin" ] || { echo "fuzz.sh: no target '$t' (one of: ${all[*]})" >&2; exit 2; }
  work="build/fuzz/corpus/$t" findings="build/fuzz/findings/$t" log="build/fuzz/$t.log"
  rm -rf "$work" "$findings"
  mkdir -p "$work" "$findings"
  cp fuzz/corpus/"$t"/* "$work"/ 2>/dev/null || true
  result=ok
  if ! ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 \
       UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
       "$bin" "$work" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
       -max_len=65536 -print_final_stats=1 -artifact_prefix="$findings/" >"$log" 2>&1; then
    result="FINDING (see $log and $findings/)"
    status=1
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  printf '%-16s %8s %12s %8s %s\n' "$t" "$seconds" "${execs:-?}" "${cov:-?}" "$result"
done
exit $status
