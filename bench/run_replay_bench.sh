#!/usr/bin/env bash
# `wbe replay` throughput (docs/benchmarks.md, "wbe replay at the speed of the estimator"):
# samples/s on a 10 000- and a 100 000-sample log of about 4.3 KB a line, with 1 and 2 threads,
# the simdjson reader (default) and the hand-written reference reader (WBE_REPLAY_JSON=reference)
# interleaved run by run in one session, so that both see the same machine load. With
# --callgrind, also the instructions per sample of a one-thread 10k run of each reader (a
# measure that does not depend on the load).
#
#   bench/run_replay_bench.sh [BUILD_DIR] [RUNS] [--callgrind]
#
# BUILD_DIR (default build/dev) must hold service/wbe and tests/replay/replay_generate.
set -euo pipefail
build=${1:-build/dev}
runs=${2:-3}
callgrind=${3:-}
wbe=$build/service/wbe
generate=$build/tests/replay/replay_generate
data=$build/replay_bench
mkdir -p "$data"
flags=(--model iCubGenova04 --sensors l_arm_ft,r_arm_ft,l_leg_ft,r_leg_ft
       --contacts root_link,l_hand,r_hand,l_sole,r_sole)

for n in 10000 100000; do
  if [[ ! -s $data/samples_$n.jsonl ]]; then
    "$generate" --samples "$n" --seed 3 --output "$data/samples_$n.jsonl" >/dev/null
  fi
done
echo "# $(date -u +%FT%TZ), $(nproc) CPUs, load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# $(awk '{n++; b+=length($0)+1} END {printf "%d lines, %.2f KB a line", n, b/n/1000}' \
  "$data/samples_10000.jsonl")"

# The loop time of one run, from the summary line "..., N thread(s), S s".
loop_seconds() {
  sed -n 's/.*, \([0-9.e+-]*\) s$/\1/p' | tail -1
}

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

printf '%-8s %-9s %-7s %-28s %-10s %s\n' samples reader threads "loop [s] (runs)" median \
  "samples/s"
for n in 10000 100000; do
  for threads in 1 2; do
    declare -A times=()
    for ((r = 0; r < runs; r++)); do
      for reader in simdjson reference; do
        env_value=""
        [[ $reader == reference ]] && env_value=reference
        s=$(WBE_REPLAY_JSON=$env_value OMP_NUM_THREADS=$threads "$wbe" replay "${flags[@]}" \
              --input "$data/samples_$n.jsonl" --output /dev/null 2>&1 | loop_seconds)
        times[$reader]+="$s "
      done
    done
    for reader in simdjson reference; do
      m=$(tr ' ' '\n' <<<"${times[$reader]}" | grep . | median)
      printf '%-8s %-9s %-7s %-28s %-10s %.0f\n' "$n" "$reader" "$threads" "${times[$reader]}" \
        "$m" "$(awk -v n="$n" -v m="$m" 'BEGIN {print n / m}')"
    done
    unset times
  done
done

if [[ $callgrind == --callgrind ]]; then
  echo "# callgrind, 1 thread, instructions of the whole process / samples"
  for reader in simdjson reference; do
    env_value=""
    [[ $reader == reference ]] && env_value=reference
    for n in 1000 10000; do
      head -n "$n" "$data/samples_10000.jsonl" >"$data/head_$n.jsonl"
      WBE_REPLAY_JSON=$env_value OMP_NUM_THREADS=1 valgrind --tool=callgrind \
        --callgrind-out-file="$data/callgrind.$reader.$n" "$wbe" replay "${flags[@]}" \
        --input "$data/head_$n.jsonl" --output /dev/null >/dev/null 2>"$data/callgrind.$reader.$n.log"
      ir[$n]=$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$data/callgrind.$reader.$n.log")
    done
    # The difference of the two runs divides out the setup (model loading, estimators).
    awk -v r="$reader" -v a="${ir[1000]}" -v b="${ir[10000]}" \
      'BEGIN {printf "%-9s %.0f instructions per sample (10k run %.3g, 1k run %.3g)\n",
              r, (b - a) / 9000, b, a}'
  done
fi
