#!/usr/bin/env bash
# Usage: scripts/run.sh [--seconds N] [--domain N] [--scenario FILE] [--duration S] [--wbe PATH]
#                       [--logs DIR]
# The demo (README's first command after scripts/setup.sh): builds `wbe` with the dev preset
# (build/dev), then on a loopback-only DDS domain starts
#   * `wbe serve` on its embedded default configuration (config/icub.yaml compiled in),
#   * `wbe sim --dds --realtime` on config/scenarios/demo.yaml: the simulated iCub holding a
#     pose while scripted pushes hit its hands (restarted every 60 s),
#   * scripts/wbe_view.py, a live view of per-limb tau_e and the contact wrenches (10 Hz).
# Ctrl-C (or SIGTERM) stops all three within a second; so does the view ending (--seconds N: the
# view stops after N s) or any of them exiting. Logs: build/dev/demo/{serve,sim}.log.
# Options: --domain (default: $WBE_DOMAIN, else 42), --scenario and --duration (the sim's scenario
# and its length [s] per run), --wbe (use this wbe, do not build), --logs (the log directory).
# From another terminal, subscribe as docs/dds.md shows, e.g.
#   CYCLONEDDS_URI=file://$PWD/config/cyclonedds-loopback.xml \
#     build/dev/service/wbe echo rt/wbe/left_arm/external_torques --domain 42
# Run scripts/setup.sh once first. The robot model summary is `build/dev/service/wbe model-info`.
#
# How it stops (issue 17): each child runs in its own process group (job control, set -m), so
# none inherits SIGINT as ignored, as a background job of a non-interactive shell would; on
# Ctrl-C, SIGTERM or the first child's exit, the script sends SIGINT to every group, waits up to
# 1 s, then SIGKILLs what is left. A group holds the restart loop and its current `wbe sim`, so
# the loop starts no new run and leaves no orphan.
set -euo pipefail
# A shell that started us in the background may have made SIGINT ignored, and bash cannot trap
# a signal ignored at entry: start again with SIGINT at its default.
if [[ -z "${WBE_RUN_SH_SIGNALS:-}" ]]; then
  export WBE_RUN_SH_SIGNALS=1
  exec env --default-signal=INT "${BASH}" "${BASH_SOURCE[0]}" "$@"
fi
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root="$(pwd)"
seconds=0
domain="${WBE_DOMAIN:-42}"
scenario="${root}/config/scenarios/demo.yaml"
duration=""
wbe=""
logs="${root}/build/dev/demo"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="${2:?--seconds needs a number}"; shift 2 ;;
    --domain) domain="${2:?--domain needs a number}"; shift 2 ;;
    --scenario) scenario="$(realpath "${2:?--scenario needs a file}")"; shift 2 ;;
    --duration) duration="${2:?--duration needs seconds}"; shift 2 ;;
    --wbe) wbe="$(realpath "${2:?--wbe needs a path}")"; shift 2 ;;
    --logs) logs="$(realpath -m "${2:?--logs needs a directory}")"; shift 2 ;;
    *) echo "scripts/run.sh: unknown option '$1' (see the usage at the top of the script)" >&2
       exit 2 ;;
  esac
done
if [[ -z "${wbe}" ]]; then
  scripts/build.sh dev --target wbe
  wbe="${root}/build/dev/service/wbe"
fi
mkdir -p "${logs}"
export CYCLONEDDS_URI="file://${root}/config/cyclonedds-loopback.xml"
export PYTHONPATH="${root}/.deps/python${PYTHONPATH:+:${PYTHONPATH}}"
# --rt: SCHED_FIFO for the plant when the system allows it (said once when not): at normal
# priority its 1 kHz pacing waits for a CPU behind the service (docs/dds.md, "Pacing").
sim_args=(--dds --realtime --rt --domain "${domain}" --scenario "${scenario}")
if [[ -n "${duration}" ]]; then
  sim_args+=(--duration "${duration}")
fi
view_args=(--domain "${domain}")
if [[ "${seconds}" != "0" ]]; then
  view_args+=(--seconds "${seconds}")
fi

groups=()  # one process group per child: its leader's pid
status=0
alive() {
  local g
  for g in "${groups[@]}"; do
    if kill -0 -- "-${g}" 2>/dev/null; then
      return 0
    fi
  done
  return 1
}
cleanup() {
  trap '' INT TERM HUP  # a second Ctrl-C must not cut the cleanup short
  trap - EXIT
  local g i
  for g in "${groups[@]}"; do
    kill -INT -- "-${g}" 2>/dev/null || true
  done
  for ((i = 0; i < 20 && ${#groups[@]} > 0; ++i)); do  # up to 1 s
    alive || break
    sleep 0.05
  done
  for g in "${groups[@]}"; do
    if kill -KILL -- "-${g}" 2>/dev/null; then
      echo "demo: process group ${g} did not stop within 1 s on SIGINT: killed" >&2
    fi
  done
  wait 2>/dev/null || true
  echo "demo: stopped (logs in ${logs})"
  exit "${status}"
}
trap cleanup EXIT
trap cleanup INT TERM HUP

set -m  # each background job its own process group, SIGINT not ignored
"${wbe}" serve --domain "${domain}" 2>"${logs}/serve.log" &
groups+=($!)
(
  while true; do
    "${wbe}" sim "${sim_args[@]}" >>"${logs}/sim.log" 2>&1 || exit 1
  done
) &
groups+=($!)
python3 "${root}/scripts/wbe_view.py" "${view_args[@]}" &
groups+=($!)
view=$!
set +m
# Until the first child ends: the view (Ctrl-C in it, --seconds) or a failure of the others.
wait -n || true
if kill -0 "${view}" 2>/dev/null; then
  echo "demo: wbe serve or the sim ended first (see ${logs}/serve.log, sim.log)" >&2
  status=1
fi
cleanup
