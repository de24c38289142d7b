#!/bin/sh
# The cost of recording the adaptive law's signals (run.record_signals) and
# of the loop's own probes, measured side by side: PAIRS interleaved pairs
# of real-time runs (on, off, on, off, …) of SECONDS each at 1 kHz, then the
# median over each arm of misses, compute and step percentiles, and of the
# per-tick probe and signal-recording costs from ticks.csv.
# Usage: scripts/measure-signal-cost.sh [PAIRS] [SECONDS] [OUT]
set -eu
PAIRS=${1:-5}
SECONDS_EACH=${2:-10}
OUT=${3:-runs/signal-cost}
BIN=${MANNHIL:-target/release/mannhil}
mkdir -p "$OUT"
i=0
while [ "$i" -lt "$PAIRS" ]; do
    for arm in true false; do
        "$BIN" run configs/ex1_mann_n4.toml --no-report \
            --set run.duration_s="$SECONDS_EACH" --set run.record_signals="$arm" \
            --out "$OUT/$arm-$i" >/dev/null 2>&1
    done
    i=$((i + 1))
done
python3 - "$OUT" <<'PY'
import csv, json, os, statistics, sys
out = sys.argv[1]
def q(v, p):
    v = sorted(v); return v[round((len(v) - 1) * p)] if v else float("nan")
arms = {"true": [], "false": []}
for d in sorted(os.listdir(out)):
    arm = d.split("-")[0]
    r = json.load(open(os.path.join(out, d, "report.json")))
    rows = list(csv.DictReader(open(os.path.join(out, d, "ticks.csv"))))
    probe = [int(x["probe_ns"]) for x in rows]
    sig = [int(x["signals_ns"]) for x in rows]
    L = r["latency_ns"]
    arms[arm].append({
        "misses": r["deadline"]["misses"], "unexplained": r["deadline"]["unexplained"],
        "compute_p50": L["compute"]["p50"], "compute_p99": L["compute"]["p99"],
        "step_p50": L["step_total"]["p50"], "step_p99": L["step_total"]["p99"],
        "probe_p50": q(probe, .5), "probe_p99": q(probe, .99),
        "signals_p50": q(sig, .5), "signals_p99": q(sig, .99)})
keys = list(arms["true"][0].keys())
print(f"{'median over runs':<18}" + "".join(f"{k:>13}" for k in keys))
for arm, runs in arms.items():
    label = "signals on" if arm == "true" else "signals off"
    print(f"{label + f' ({len(runs)})':<18}" + "".join(f"{statistics.median(r[k] for r in runs):>13.0f}" for k in keys))
PY
