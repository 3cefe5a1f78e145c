#!/usr/bin/env bash
# Comparison of `gsashape design` algorithms (trust region against the older NLopt defaults),
# as tabulated in docs/benchmarks.md, section "GSA shaper design (trust region)".
#   benchmarks/design_compare.sh [BINARY] [OUT_DIR]
# BINARY defaults to build/bin/gsashape, OUT_DIR to /tmp/gsashape-design-compare. Every run is
# the whole command (optimiser, independent quadrature check, classic comparison), timed with
# /usr/bin/time; the 1-minute load average is taken just before each run. Runs go back to back.
# Prints one CSV line per run; each result JSON stays in OUT_DIR. A run that exceeds
# TIMEOUT_S (default 720 s) is killed and reported with status "timeout".
set -uo pipefail
bin=${1:-build/bin/gsashape}
out=${2:-/tmp/gsashape-design-compare}
timeout_s=${TIMEOUT_S:-720}
mkdir -p "$out"

echo "run,algorithm,estimator,objective_estimator,objective_check,evaluations,flights,wall_s,user_s,status,converged,kkt_residual,kkt_threshold,load1,constraints"

run() {  # name, algorithm label, estimator label, flags...
  local name=$1 alg=$2 est=$3; shift 3
  local load1 rc
  load1=$(cut -d' ' -f1 /proc/loadavg)
  /usr/bin/time -f "%e %U" -o "$out/$name.time" \
    timeout "$timeout_s" "$bin" design "$@" --json >"$out/$name.json" 2>"$out/$name.err"
  rc=$?
  read -r wall user < <(tail -n1 "$out/$name.time")
  if [ "$rc" -ne 0 ] || ! jq -e . "$out/$name.json" >/dev/null 2>&1; then
    local st=failed; [ "$rc" -eq 124 ] && st=timeout
    echo "$name,$alg,$est,,,,,$wall,$user,$st(rc=$rc),,,,$load1,"
    return
  fi
  jq -r --arg n "$name" --arg a "$alg" --arg e "$est" --arg w "$wall" --arg u "$user" --arg l "$load1" '
    [ $n, $a, $e,
      (.objective.value | tostring), (.check.objective | tostring),
      (.evaluations | tostring), (.flights | tostring), $w, $u,
      (.status | tostring), (.converged | tostring),
      (.optimality.kkt_residual | tostring), (.optimality.threshold | tostring), $l,
      ([.constraints[]? | "\(.name) surrogate=\(.surrogate) check=\(.check) satisfied=\(.satisfied)"]
        | join("; "))
    ] | map(if test("[,\"]") then "\"" + gsub("\""; "\"\"") + "\"" else . end) | join(",")' \
    "$out/$name.json"
}

old=(--estimator pce --start robust --random-starts 0)
run 1a-standard       trust-region  auto  --check quadrature
run 1b-standard       auglag-bobyqa pce   --check quadrature --algorithm auglag-bobyqa "${old[@]}"
run 1c-standard       slsqp         pce   --check quadrature --algorithm slsqp "${old[@]}" --max-evaluations 3000
run 1d-standard       slsqp-fd      pce   --check quadrature --algorithm slsqp "${old[@]}" --max-evaluations 3000 --gradients differences
run 2a-shapley        trust-region  auto  --check quadrature --shapley-limit L:alpha:0.85
run 2b-shapley        cobyla        pce   --check quadrature --algorithm cobyla "${old[@]}" --shapley-limit L:alpha:0.85
run 3-redesign        trust-region  auto  --check quadrature --mass 0.5:2 --length 0.5:3
run 4-standard-repeat trust-region  auto  --check quadrature
