#!/usr/bin/env bash
# Builds and runs every test suite: native (all labels), ASan+UBSan (unit), the libFuzzer
# targets for a bounded time (LOCOPUSH_FUZZ_SECONDS per target, default 20), and the aarch64
# cross build under qemu-aarch64 (unit). Each CTest suite ends with CTest's summary; the
# script fails if any suite fails.
# Usage: toolchain/run-tests.sh [host|asan|fuzz|aarch64|a1-x86 ...]
set -uo pipefail
cd "$(dirname "$0")/.."

suites=("$@")
if [ ${#suites[@]} -eq 0 ]; then suites=(host asan fuzz aarch64); fi

# Each suite's output is also kept in build/suite-logs/SUITE.log: when one fails, the end of
# its log is printed again after the last suite, where a CI page that shows only the tail of
# the run still shows why.
logs=build/suite-logs
mkdir -p "${logs}"
failed=()
for suite in "${suites[@]}"; do
  echo "=== suite: ${suite} ==="
  start=$(date +%s)
  if [ "${suite}" = fuzz ]; then
    test/fuzz/run_fuzz.sh "${LOCOPUSH_FUZZ_SECONDS:-20}" 2>&1 | tee "${logs}/${suite}.log"
  else
    cmake --workflow --preset "${suite}" 2>&1 | tee "${logs}/${suite}.log"
  fi
  if [ "${PIPESTATUS[0]}" -ne 0 ]; then failed+=("${suite}"); fi
  echo "=== suite ${suite}: $(( $(date +%s) - start )) s ==="
done

if [ ${#failed[@]} -ne 0 ]; then
  for suite in "${failed[@]}"; do
    echo "--- the end of suite ${suite}'s output (${logs}/${suite}.log) ---"
    grep -v "^ *Start \|Test *#.*Passed" "${logs}/${suite}.log" | tail -n 25
  done
  echo "FAILED suites: ${failed[*]}"
  exit 1
fi
echo "all suites passed: ${suites[*]}"
