#!/usr/bin/env bash
# Builds the core benchmarks with the `release` preset's flags and runs wbe and Pinocchio back to
# back in one run, then prints the medians and the wbe/Pinocchio ratios (see docs/benchmarks.md).
#
# Usage: bench/run_core_bench.sh [--no-pinocchio] [extra Google Benchmark flags...]
#   Installs Pinocchio's wheel first (bench/setup_pinocchio.sh) unless --no-pinocchio.
#   Env: WBE_BENCH_CPU (default 1) is the core to pin to with taskset; WBE_BENCH_REPETITIONS
#   (default 10).
set -euo pipefail

repo_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${repo_dir}"

with_pinocchio=1
extra_flags=()
for arg in "$@"; do
  case "${arg}" in
    --no-pinocchio) with_pinocchio=0 ;;
    *) extra_flags+=("${arg}") ;;
  esac
done
repetitions="${WBE_BENCH_REPETITIONS:-10}"
cpu="${WBE_BENCH_CPU:-1}"

if [[ "${with_pinocchio}" == 1 ]]; then
  bash bench/setup_pinocchio.sh
fi

# Configure with the release preset's flags, in a directory of our own (build/bench-release) and
# without the test suites, so that neither a half-written test tree nor another user of
# build/release gets in the way. Fall back to an equivalent plain configuration when the preset
# is missing.
build_dir="${repo_dir}/build/bench-release"
if cmake --list-presets 2>/dev/null | grep -q '"release"'; then
  cmake --preset release -B "${build_dir}" -DWBE_BUILD_TESTS=OFF >/dev/null
else
  cmake -S . -B "${build_dir}" -G Ninja -DCMAKE_BUILD_TYPE=Release -DWBE_BUILD_TESTS=OFF >/dev/null
fi
build=(cmake --build "${build_dir}" -j2)
targets=(wbe_bench_core)
if [[ "${with_pinocchio}" == 1 ]]; then
  targets+=(wbe_bench_pinocchio)
fi
"${build[@]}" --target "${targets[@]}"

pin=()
if command -v taskset >/dev/null && taskset -c "${cpu}" true 2>/dev/null; then
  pin=(taskset -c "${cpu}")
  echo "Pinned to CPU ${cpu} with taskset"
else
  echo "taskset unavailable or CPU ${cpu} not usable: not pinned"
fi

out_dir="${build_dir}/bench-results/$(date +%Y%m%d-%H%M%S)"
mkdir -p "${out_dir}"
flags=(--benchmark_repetitions="${repetitions}" --benchmark_report_aggregates_only=true
       --benchmark_enable_random_interleaving=true)

{
  echo "date: $(date -Iseconds)"
  echo "cpu: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) online"
  echo "compiler: $(c++ --version | head -n1)"
  echo "flags: $(sed -n 's/^CMAKE_CXX_FLAGS_RELEASE:STRING=//p' "${build_dir}/CMakeCache.txt")"
  echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "${out_dir}/machine.txt"

echo "== wbe"
"${pin[@]}" "${build_dir}/bench/wbe_bench_core" "${flags[@]}" \
  --benchmark_out="${out_dir}/wbe.json" --benchmark_out_format=json "${extra_flags[@]}"
if [[ "${with_pinocchio}" == 1 ]]; then
  echo "== Pinocchio"
  "${pin[@]}" "${build_dir}/bench/wbe_bench_pinocchio" "${flags[@]}" \
    --benchmark_out="${out_dir}/pinocchio.json" --benchmark_out_format=json "${extra_flags[@]}"
fi

echo "== Summary (median of ${repetitions} repetitions; results in ${out_dir})"
python3 - "${out_dir}" <<'EOF'
import json, os, sys

out_dir = sys.argv[1]

def medians(path):
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        data = json.load(f)
    result = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b.get("time_unit", "ns")]
        result[b["run_name"]] = (b["cpu_time"] * scale, b["real_time"] * scale)
    return result

wbe = medians(os.path.join(out_dir, "wbe.json"))
pin = medians(os.path.join(out_dir, "pinocchio.json"))
ops = ["Rnea", "ForwardKinematics", "ForwardKinematicsPositions", "FrameJacobian",
       "FkPositionsAndFrameJacobian", "Crba"]
rows = []
header = ("operation", "wbe 33 bodies", "wbe 37 bodies", "Pinocchio", "wbe/Pinocchio")
for op in ops:
    w = wbe.get(f"Wbe/{op}/NoSensors")
    w4 = wbe.get(f"Wbe/{op}/FourSensors")
    p = pin.get(f"Pinocchio/{op}")
    ratio = f"{w[0] / p[0]:.2f} ({w[1] / p[1]:.2f})" if w and p else "-"
    fmt = lambda v: f"{v[0]:.3f} ({v[1]:.3f})" if v else "-"
    rows.append((op, fmt(w), fmt(w4), fmt(p), ratio))
widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
print("median CPU time in us (real time in parentheses); ratios of the medians, CPU (real)")
for r in [header] + rows:
    print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))
with open(os.path.join(out_dir, "summary.txt"), "w") as f:
    for r in [header] + rows:
        f.write("\t".join(str(c) for c in r) + "\n")
EOF
