#!/usr/bin/env bash
# Benchmark of `gsashape design` (issue 7), run by hand:
#   benchmarks/design_benchmark.sh [OUT_DIR]
# In one run, on the paper's bounds:
#   1. the standard GSA design with each NLopt algorithm (PCE estimator),
#   2. the Shapley variant and a redesign for other bounds (COBYLA),
#   3. the paper's formulation, the Monte Carlo estimator at 10,000 flights
#      per evaluation, for a fixed number of evaluations, scaled to the
#      evaluation count of the PCE run (a full run would take hours).
# Prints a Markdown table; every result JSON stays in OUT_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${GSASHAPE_BIN:-build/bin/gsashape}
out=${1:-/tmp/gsashape-design-bench}
mc_evaluations=${MC_EVALUATIONS:-2}
mkdir -p "$out"

run() {  # name, flags...
  local name=$1; shift
  local t0 t1
  t0=$(date +%s%N)
  "$bin" design "$@" --json --out "$out/$name.json" >/dev/null 2>"$out/$name.err" || true
  t1=$(date +%s%N)
  echo "$name $(( (t1 - t0) / 1000000 ))e-3" >>"$out/times.txt"
}

: >"$out/times.txt"
algorithms=${ALGORITHMS:-auglag-bobyqa cobyla slsqp}
for alg in $algorithms; do run "std-$alg" --algorithm "$alg"; done
run shapley-auglag-bobyqa --shapley-limit L:alpha:0.85
run redesign-auglag-bobyqa --mass 0.5:2 --length 0.5:3
run mc-estimator --estimator mc --samples 2500 --max-evaluations "$mc_evaluations" \
    --check-flights 0 --no-comparison

python3 - "$out" <<'PY'
import json, sys, os
out = sys.argv[1]
times = dict(l.split() for l in open(os.path.join(out, "times.txt")))
rows = []
def load(n):
    p = os.path.join(out, n + ".json")
    return json.load(open(p)) if os.path.exists(p) and os.path.getsize(p) else None
print("| run | wall [s] | evaluations | flights | status | objective (surrogate) | objective (MC check) | mu_a pce/mc | mu_b pce/mc | constraints |")
print("|---|---|---|---|---|---|---|---|---|---|")
for n in [k for k in times if k != "mc-estimator"]:
    r = load(n)
    if r is None:
        print(f"| {n} | {float(times[n]):.1f} | failed: see {n}.err | | | | | | | |"); continue
    s, c = r["surrogate"]["outputs"], r["check"]["outputs"]
    ma = f'{s["range_alpha_deg"]["mean"]:.4f}/{c["range_alpha_deg"]["mean"]:.4f}'
    mb = f'{s["range_beta_deg"]["mean"]:.4f}/{c["range_beta_deg"]["mean"]:.4f}'
    cons = "; ".join(f'{k["name"]}: {k["surrogate"]:.4f}/{k["check"]:.4f} {"ok" if k["satisfied"] else "VIOLATED"}' for k in r["constraints"]) or "-"
    print(f'| {n} | {float(times[n]):.1f} | {r["iterations"]} | {r["flights"]} | {r["status"]} | {r["objective"]["value"]:.4f} | {r["check"]["objective"]:.4f} | {ma} | {mb} | {cons} |')
mc = load("mc-estimator"); pce = load("std-auglag-bobyqa")
if mc and pce:
    per_eval = float(times["mc-estimator"]) / max(1, mc["iterations"])
    scaled = per_eval * pce["iterations"]
    print()
    print(f'MC estimator: {mc["iterations"]} evaluations of {mc["flights_per_evaluation"]} flights in {float(times["mc-estimator"]):.1f} s '
          f'= {per_eval:.1f} s per evaluation; scaled to the PCE run\'s {pce["iterations"]} evaluations: {scaled:.0f} s '
          f'({scaled/3600:.2f} h), {scaled/float(times["std-auglag-bobyqa"]):.0f}x the PCE design\'s {float(times["std-auglag-bobyqa"]):.1f} s.')
PY
