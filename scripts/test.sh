#!/usr/bin/env bash
# Configures, builds (2 jobs) and tests wbe with the `ci` preset: AddressSanitizer + UBSan,
# warnings as errors, benchmarks compiled. The build goes to build/ci. Then the `fuzz` workflow:
# the libFuzzer targets (build/fuzz), each 20 s. This is the command
# README.md gives and .ci/run runs. Run scripts/setup.sh once first. At the end it prints the
# scenario suite's table (tests/scenarios, docs/scenarios.md).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
table=build/ci/tests/scenarios/results/table.txt
rm -f "${table}"
status=0
cmake --workflow --preset ci || status=$?
# Then every libFuzzer target for 20 s (clang-14, ASan + UBSan; build/fuzz; docs/fuzzing.md).
cmake --workflow --preset fuzz || status=$?
if [[ -f "${table}" ]]; then
  printf '\nScenario suite (docs/scenarios.md):\n'
  cat "${table}"
fi
exit "${status}"
