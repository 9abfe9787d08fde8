#!/usr/bin/env bash
# Usage: bench/run_dds_latency.sh [BUILD_DIR] [SECONDS] [-- SERVE_ARG...]
# The service-latency benchmark of docs/benchmarks.md, on loopback: wbe_bench_dds_latency
# (wbe serve as its own process, 1 kHz, SECONDS s, default 10) and, in the same run, ddsperf
# ping-pong at 1 kHz with a 1 KiB payload (about the size of a joint-state sample) for the
# cost of DDS itself; then both as one table, with the goals of issue 14 beside them.
# BUILD_DIR defaults to build/release (scripts/build.sh release). Arguments after `--` go to
# `wbe serve` (e.g. -- --rt). WBE_BENCH_DOMAIN (default 97; ddsperf uses the next one).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build="${1:-build/release}"
seconds="${2:-10}"
shift $(( $# < 2 ? $# : 2 ))
serve_args=()
if [[ "${1:-}" == "--" ]]; then
  shift
  for a in "$@"; do
    serve_args+=(--serve-arg "$a")
  done
fi
domain="${WBE_BENCH_DOMAIN:-97}"
export CYCLONEDDS_URI="file://$(pwd)/config/cyclonedds-loopback.xml"
out="$(mktemp -d)"
trap 'rm -rf "${out}"' EXIT
echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs);" \
  "load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== wbe_bench_dds_latency (${build}, ${seconds} s at 1 kHz, domain ${domain})"
status=0
"${build}/bench/wbe_bench_dds_latency" --wbe "${build}/service/wbe" --domain "${domain}" \
  --seconds "${seconds}" "${serve_args[@]}" | tee "${out}/wbe.json" || status=$?
echo "== ddsperf ping-pong, 1 kHz, 1 KiB (domain $((domain + 1)); round trip = two one-way hops)"
ddsperf -i "$((domain + 1))" pong >/dev/null 2>&1 &
pong=$!
trap 'kill ${pong} 2>/dev/null || true; rm -rf "${out}"' EXIT
ddsperf -i "$((domain + 1))" -D "${seconds}" ping 1000Hz size 1024 >"${out}/ddsperf.txt" 2>&1 || true
kill "${pong}" 2>/dev/null || true
echo "== load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "${out}/wbe.json" "${out}/ddsperf.txt" <<'PY'
import json, re, statistics, sys
wbe = json.load(open(sys.argv[1]))
# ddsperf prints one line per second: "... 50% 35.181us 90% ... 99% 46.778us max 53.996us cnt 998"
lines = [l for l in open(sys.argv[2]) if " 50% " in l and " cnt " in l]
num = lambda key, l: float(re.search(key + r" ([0-9.]+)us", l).group(1))
p50 = statistics.median(num("50%", l) for l in lines) if lines else float("nan")
p99 = statistics.median(num("99%", l) for l in lines) if lines else float("nan")
mx = max((num("max", l) for l in lines), default=float("nan"))
cnt = sum(int(re.search(r"cnt (\d+)", l).group(1)) for l in lines)
rows = [("sample -> left_arm setpoints (first)", "setpoints_left_arm", p50 / 2 + 20, None),
        ("sample -> every limb's setpoints", "setpoints_all_limbs", p50 / 2 + 20, None),
        ("sample -> estimate (rt/wbe/estimate)", "estimate", None, None),
        ("sample -> left_arm tau_e", "tau_e_left_arm", None, None),
        ("sample -> every limb's tau_e", "tau_e_all_limbs", p50, 2 * p99),
        ("sample -> setpoints_done (last write)", "setpoints_done", None, None)]
fmt = "| {:<40} | {:>9} | {:>9} | {:>9} | {:>5} | {:>5} | {:<26} |"
print(fmt.format("path", "p50 us", "p99 us", "max us", "lost", "late", "goal (issue 14)"))
print("|" + "|".join("-" * (w + 2) for w in (40, 9, 9, 9, 5, 5, 26)) + "|")
for label, key, g50, g99 in rows:
    r = wbe[key]
    if r is None:
        print(fmt.format(label, "off", "", "", "", "", "dds.outputs rate 0"))
        continue
    goal = []
    if g50 is not None:
        goal.append("p50 <= %.1f: %s" % (g50, "yes" if r["p50"] <= g50 else "NO"))
    if g99 is not None:
        goal.append("p99 <= %.1f: %s" % (g99, "yes" if r["p99"] <= g99 else "NO"))
    print(fmt.format(label, "%.1f" % r["p50"], "%.1f" % r["p99"], "%.1f" % r["max"],
                     r["lost"], r["late"], "; ".join(goal)))
print(fmt.format("ddsperf 1 KiB round trip (per-s median)", "%.1f" % p50, "%.1f" % p99,
                 "%.1f" % mx, "", "", "%d round trips" % cnt))
print(fmt.format("ddsperf one hop (round trip / 2)", "%.1f" % (p50 / 2), "%.1f" % (p99 / 2),
                 "", "", "", ""))
cpu, rss = 100 * wbe["serve_cpu_share"], wbe["serve_rss_mb"]
print("wbe serve at %g Hz: %.1f %% of a core (goal <= 5 %%: %s), %.1f MB RSS (goal <= 20 MB: %s);"
      " %d samples, lost on any path: %s" %
      (wbe["rate_hz"], cpu, "yes" if cpu <= 5 else "NO", rss, "yes" if rss <= 20 else "NO",
       wbe["samples"], max(wbe[k]["lost"] for _, k, _, _ in rows if wbe[k] is not None)))
PY
exit "${status}"
