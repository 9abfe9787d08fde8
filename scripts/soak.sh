#!/usr/bin/env bash
# Usage: scripts/soak.sh [--seconds S] [--domain N] [--wbe PATH] [--out DIR] [--report-loss]
# The soak of issue 15 (docs/faults.md): `wbe serve` and `wbe sim --dds --realtime` (the demo
# scenario, config/scenarios/demo.yaml) for S seconds of real time (default 1800), both niced,
# the plant with --rt (SCHED_FIFO where allowed; its pacing line goes into the summary),
# on a loopback domain (default 216). Every 5 s it records wbe serve's resident memory
# (DIR/rss.csv). At the end it reads the service's status with `wbe echo status`, stops wbe
# serve with SIGINT and checks:
#   * RSS growth <= 1 MB, from the first sample after the warm-up (min(60 s, S/10)) to the end;
#   * no sample lost: wbe serve estimated exactly as many joint states as the plant stepped,
#     and dropped none;
#   * no estimator error.
# Prints one JSON line with the figures (also DIR/summary.json) and exits 0 when all hold.
# --report-loss: count the lost samples but do not fail on them (ctest's short run: in real time
# on a loaded shared machine, a stall of the VM longer than the inputs' 16-sample history loses
# samples whatever the service does).
# DIR defaults to build/soak; WBE to build/release/service/wbe, else build/dev/service/wbe.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds=1800
domain=216
wbe=""
out="build/soak"
report_loss=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --wbe) wbe="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --report-loss) report_loss=1; shift ;;
    *) echo "usage: $0 [--seconds S] [--domain N] [--wbe PATH] [--out DIR] [--report-loss]" >&2
       exit 2 ;;
  esac
done
if [[ -z "${wbe}" ]]; then
  for candidate in build/release/service/wbe build/dev/service/wbe; do
    if [[ -x "${candidate}" ]]; then wbe="${candidate}"; break; fi
  done
fi
[[ -x "${wbe}" ]] || { echo "soak.sh: no wbe program (build it, or give --wbe PATH)" >&2; exit 2; }
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$(pwd)/config/cyclonedds-loopback.xml}"
mkdir -p "${out}"
exec python3 scripts/soak.py "${wbe}" "${seconds}" "${domain}" "${out}" "${report_loss}"
