#!/usr/bin/env bash
# Usage: bench/run_dds_latency_secured.sh [BUILD_DIR] [SECONDS] [ROUNDS]
# The service-latency benchmark (bench/dds_latency.cpp) unsecured and with DDS Security
# (docs/security.md: scripts/make_pki.sh's demo identities; tau_e signed, the setpoints
# encrypted), A/B interleaved over ROUNDS rounds (default 3) of SECONDS s (default 10) each, so
# that the load of a shared machine hits both alike. BUILD_DIR defaults to build/release.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build="${1:-build/release}"
seconds="${2:-10}"
rounds="${3:-3}"
export CYCLONEDDS_URI="file://$(pwd)/config/cyclonedds-loopback.xml"
pki="$(mktemp -d)"
trap 'rm -rf "${pki}"' EXIT
scripts/make_pki.sh "${pki}" >/dev/null
echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs);" \
  "load average $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "${rounds}"); do
  for mode in unsecured secured; do
    args=(--wbe "${build}/service/wbe" --domain 212 --seconds "${seconds}")
    if [[ "${mode}" == secured ]]; then
      args+=(--security "${pki}")
    fi
    echo "round ${r} ${mode}: $("${build}/bench/wbe_bench_dds_latency" "${args[@]}")"
  done
done
echo "== load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
