#!/usr/bin/env bash
# Usage: scripts/run.sh [--seconds N]
# The demo (README's first command after scripts/setup.sh): builds `wbe` with the dev preset
# (build/dev), then on a loopback-only DDS domain starts
#   * `wbe serve` on its embedded default configuration (config/icub.yaml compiled in),
#   * `wbe sim --dds --realtime` on config/scenarios/demo.yaml: the simulated iCub holding a
#     pose while scripted pushes hit its hands (restarted every 60 s),
#   * scripts/wbe_view.py, a live view of per-limb tau_e and the contact wrenches (10 Hz).
# Ctrl-C stops all three. Logs: build/dev/demo/{serve,sim}.log. Environment: WBE_DOMAIN (the
# DDS domain id, default 42). From another terminal, subscribe as docs/dds.md shows, e.g.
#   CYCLONEDDS_URI=file://$PWD/config/cyclonedds-loopback.xml \
#     build/dev/service/wbe echo rt/wbe/left_arm/external_torques --domain 42
# Run scripts/setup.sh once first. The robot model summary is `build/dev/service/wbe model-info`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root="$(pwd)"
seconds=0
if [[ "${1:-}" == "--seconds" ]]; then
  seconds="${2:?--seconds needs a number}"
fi
scripts/build.sh dev --target wbe
wbe="${root}/build/dev/service/wbe"
domain="${WBE_DOMAIN:-42}"
logs="${root}/build/dev/demo"
mkdir -p "${logs}"
export CYCLONEDDS_URI="file://${root}/config/cyclonedds-loopback.xml"
export PYTHONPATH="${root}/.deps/python${PYTHONPATH:+:${PYTHONPATH}}"

pids=()
cleanup() {
  trap - EXIT INT TERM
  for pid in "${pids[@]}"; do
    kill -INT "${pid}" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    wait "${pid}" 2>/dev/null || true
  done
  echo "demo: stopped (logs in ${logs})"
}
trap cleanup EXIT INT TERM

"${wbe}" serve --domain "${domain}" 2>"${logs}/serve.log" &
pids+=($!)
(
  trap 'kill -INT "${sim_pid:-0}" 2>/dev/null; exit 0' INT TERM
  while true; do
    "${wbe}" sim --dds --realtime --domain "${domain}" \
      --scenario "${root}/config/scenarios/demo.yaml" >>"${logs}/sim.log" 2>&1 &
    sim_pid=$!
    wait "${sim_pid}" || exit 1
  done
) &
pids+=($!)
view_args=(--domain "${domain}")
if [[ "${seconds}" != "0" ]]; then
  view_args+=(--seconds "${seconds}")
fi
python3 "${root}/scripts/wbe_view.py" "${view_args[@]}"
