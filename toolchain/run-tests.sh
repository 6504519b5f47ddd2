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

failed=()
for suite in "${suites[@]}"; do
  echo "=== suite: ${suite} ==="
  start=$(date +%s)
  if [ "${suite}" = fuzz ]; then
    if ! test/fuzz/run_fuzz.sh "${LOCOPUSH_FUZZ_SECONDS:-20}"; then failed+=("${suite}"); fi
  elif ! cmake --workflow --preset "${suite}"; then
    failed+=("${suite}")
  fi
  echo "=== suite ${suite}: $(( $(date +%s) - start )) s ==="
done

if [ ${#failed[@]} -ne 0 ]; then
  echo "FAILED suites: ${failed[*]}"
  exit 1
fi
echo "all suites passed: ${suites[*]}"
