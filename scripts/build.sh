#!/usr/bin/env bash
# Usage: scripts/build.sh [preset] [cmake --build arguments...]
# Configures and builds one preset from CMakePresets.json (dev, asan, release, ci; default dev)
# into build/<preset>, with 2 jobs. For example: scripts/build.sh dev --target wbe
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
preset="${1:-dev}"
shift || true
cmake --preset "${preset}" >/dev/null
exec cmake --build --preset "${preset}" "$@"
