#!/usr/bin/env bash
# The trust region's stall tolerance (issue 13, docs/benchmarks.md, "The stall
# tolerance's default"), run by hand:
#   benchmarks/design_stall.sh BIN OUT_DIR [TOLERANCES]
# The three benchmark problems (standard, Shapley, redesign), each with every
# tolerance (default "1e-3 1e-5") back to back, twice, so the load is shared;
# prints one Markdown row per run: objective by the estimator and by the check,
# estimates, flights, wall and user time [s], how it stopped, residual / threshold.
set -euo pipefail
bin=$1; out=$2; mkdir -p "$out"
tolerances=${3:-1e-3 1e-5}
for rep in 1 2; do
for prob in "standard:" "shapley:--shapley-limit L:alpha:0.85" "redesign:--mass 0.5:2 --length 0.5:3"; do
  name=${prob%%:*}; args=${prob#*:}
  for st in $tolerances; do
    /usr/bin/time -f "%e %U" -o "$out/t.txt" "$bin" design --json --stall-tolerance "$st" $args \
      > "$out/${name}_${st}_$rep.json" 2>/dev/null || true
    read -r wall user < "$out/t.txt"
    python3 - "$out/${name}_${st}_$rep.json" "$name" "$st" "$wall" "$user" <<'PY'
import json, sys
path, name, st, wall, user = sys.argv[1:]
j = json.load(open(path))
sh = [c["check"] for c in j["constraints"] if "check" in c]
check = "**%.4f**" % j["check"]["objective"] + (" (Sh_L %.3f)" % sh[0] if sh else "")
stop = "converged" if j["converged"] else j["status"]
o = j["optimality"]
print("| %s | %s | %.4f | %s | %d | %d | %s | %s | %s | %.3f / %.4f |" % (
    name, st, j["objective"]["value"], check, j["evaluations"], j["flights"], wall, user, stop,
    o["kkt_residual"], o["threshold"]))
PY
  done
done
done
