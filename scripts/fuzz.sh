#!/usr/bin/env bash
# Builds the libFuzzer targets (the `fuzz` preset: clang-14, ASan + UBSan, into build/fuzz) and
# runs each for SECONDS (default 60), one after the other at nice 19, from its seed corpus
# (tests/fuzz/corpus/<target>/) plus what earlier runs found (build/fuzz/tests/fuzz/corpus/).
# Logs go to build/fuzz/logs/<target>.log; the last line of each is libFuzzer's final stats,
# and the script prints per target its executions per second and coverage (cov, ft). A crash,
# a leak or a UB report stops the script with the target's status; the input is in
# build/fuzz/tests/fuzz/artifacts/. docs/fuzzing.md.
#   scripts/fuzz.sh [SECONDS] [TARGET...]    e.g. scripts/fuzz.sh 600 config replay_line
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
if [[ ${#targets[@]} -eq 0 ]]; then
  targets=(urdf motors config actuators scenario replay_line dds_messages command)
fi
cmake --preset fuzz >/dev/null
# Niced like the runs: a rebuild must not take the CPU from what runs beside (a soak, a
# benchmark).
nice -n 19 cmake --build --preset fuzz
dir=build/fuzz/tests/fuzz
mkdir -p build/fuzz/logs
for t in "${targets[@]}"; do
  mkdir -p "${dir}/corpus/${t}"
  log="build/fuzz/logs/${t}.log"
  printf '%-14s %6s s ... ' "${t}" "${seconds}"
  nice -n 19 "${dir}/fuzz_${t}" -max_total_time="${seconds}" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="${dir}/artifacts/${t}-" \
    "${dir}/corpus/${t}" "tests/fuzz/corpus/${t}" >"${log}" 2>&1 || {
    printf 'FAILED (see %s)\n' "${log}"
    tail -n 40 "${log}"
    exit 1
  }
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "${log}")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "${log}")
  last=$(grep -E '^#[0-9]+' "${log}" | tail -n 1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"${last}")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"${last}")
  printf 'ok: %s runs, %s exec/s, cov %s, ft %s\n' "${runs}" "${rate}" "${cov}" "${ft}"
done
