#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) in their own build tree, seeds them
# with CRC-valid frames, known-good lines and text files, and runs each for a bounded time.
#   test/fuzz/run_fuzz.sh [SECONDS_PER_TARGET]     (default 30; build dir: build/fuzz, or
#                                                   LOCOPUSH_FUZZ_BUILD)
# Prints the executions per target; exits non-zero if any target found a crash, a leak, an
# undefined behaviour or a broken invariant (the input is kept in build/fuzz/findings/).
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${LOCOPUSH_FUZZ_BUILD:-$root/build/fuzz}
seconds=${1:-30}
targets=(fuzz_mavlink fuzz_can_codecs fuzz_candump fuzz_path_csv fuzz_obstacles fuzz_config fuzz_robot_config)

CC=clang CXX=clang++ cmake -S "$root/test/fuzz" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null \
  || { echo "run_fuzz: configure failed"; exit 2; }
cmake --build "$build" -j2 >/dev/null || { echo "run_fuzz: build failed"; exit 2; }
rm -rf "$build/corpus" "$build/findings"
"$build/fuzz_seeds" "$build/corpus" || exit 2

failed=0
for t in "${targets[@]}"; do
  mkdir -p "$build/corpus/$t" "$build/findings/$t"
  "$build/$t" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=1024 \
    -artifact_prefix="$build/findings/$t/" "$build/corpus/$t" > "$build/$t.log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/$t.log")
  if [ $rc -eq 0 ]; then
    printf '%-16s %12s executions in %ss, no finding\n' "$t" "${execs:-?}" "$seconds"
  else
    printf '%-16s FINDING (exit %d), see %s and %s\n' "$t" $rc "$build/$t.log" "$build/findings/$t"
    grep -m5 -E "ERROR|SUMMARY|runtime error" "$build/$t.log"
    failed=1
  fi
done
exit $failed
