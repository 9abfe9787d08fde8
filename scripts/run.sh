#!/usr/bin/env bash
# Usage: scripts/run.sh [wbe model-info arguments...]
# Builds the `wbe` program with the dev preset (build/dev) and shows what it knows about a robot,
# by default iCubGenova04: joints, F/T sensors, sub-models, mass. Arguments go to
# `wbe model-info`, e.g. scripts/run.sh --json, or scripts/run.sh --model iCubGenova01.
# Run scripts/setup.sh once first.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/build.sh dev --target wbe
args=("$@")
have_model=0
for arg in "${args[@]}"; do
  case "${arg}" in
    --model | --model=* | -m) have_model=1 ;;
  esac
done
if ((have_model == 0)); then
  args=(--model iCubGenova04 "${args[@]}")
fi
exec build/dev/service/wbe model-info "${args[@]}"
