#!/usr/bin/env bash
# Configures, builds (2 jobs) and tests wbe with the `ci` preset: AddressSanitizer + UBSan,
# warnings as errors, benchmarks compiled. The build goes to build/ci. This is the command
# README.md gives and .ci/run runs. Run scripts/setup.sh once first.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exec cmake --workflow --preset ci
