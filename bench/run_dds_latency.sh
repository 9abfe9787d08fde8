#!/usr/bin/env bash
# Usage: bench/run_dds_latency.sh [BUILD_DIR] [SECONDS]
# The service-latency benchmark of docs/benchmarks.md, on loopback: wbe_bench_dds_latency
# (wbe serve as its own process, 1 kHz, SECONDS s, default 10) and, in the same run, ddsperf
# ping-pong at 1 kHz with a 1 KiB payload (about the size of a joint-state sample) for the
# cost of DDS itself. BUILD_DIR defaults to build/release (scripts/build.sh release).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build="${1:-build/release}"
seconds="${2:-10}"
export CYCLONEDDS_URI="file://$(pwd)/config/cyclonedds-loopback.xml"
echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs);" \
  "load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== wbe_bench_dds_latency (${build}, ${seconds} s at 1 kHz)"
"${build}/bench/wbe_bench_dds_latency" --wbe "${build}/service/wbe" --domain 97 \
  --seconds "${seconds}"
echo "== ddsperf ping-pong, 1 kHz, 1 KiB (domain 98; round trip = two one-way hops)"
ddsperf -i 98 pong >/dev/null 2>&1 &
pong=$!
trap 'kill ${pong} 2>/dev/null || true' EXIT
ddsperf -i 98 -D "${seconds}" ping 1000Hz size 1024 2>&1 | tail -n 3
