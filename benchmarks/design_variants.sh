#!/usr/bin/env bash
# Variants of `gsashape design` on the three benchmark problems (issue 13,
# docs/benchmarks.md), run by hand:
#   benchmarks/design_variants.sh BIN OUT_DIR 'LABEL=FLAGS' ['LABEL=FLAGS' ...]
# e.g. '1e-3=--stall-tolerance 1e-3' '1e-5=--stall-tolerance 1e-5', or
# 'fd=--gradients differences' 'sens=--gradients sensitivity'. FLAGS starting
# with 'bin:PATH' run the binary PATH instead of BIN (e.g. an older build:
# 'before=bin:/tmp/old/build/bin/gsashape' 'after=').
# Each problem (standard, Shapley, redesign; or PROBLEMS, entries 'NAME:FLAGS'
# separated by ';') runs every variant back to back, REPEATS times (default
# 2), so the variants share the machine's load; one Markdown row per run:
# objective by the estimator and by the check, estimates, flights, wall and user
# time [s], how it stopped, residual / threshold. The JSONs stay in OUT_DIR.
set -euo pipefail
bin=$1; out=$2; shift 2
mkdir -p "$out"
IFS=';' read -r -a problems <<< "${PROBLEMS:-standard:;shapley:--shapley-limit L:alpha:0.85;redesign:--mass 0.5:2 --length 0.5:3}"
for rep in $(seq "${REPEATS:-2}"); do
  for prob in "${problems[@]}"; do
    name=${prob%%:*}; args=${prob#*:}
    for variant in "$@"; do
      label=${variant%%=*}; flags=${variant#*=}; run_bin=$bin
      if [[ $flags == bin:* ]]; then
        flags=${flags#bin:}; run_bin=${flags%% *}
        [[ $flags == *" "* ]] && flags=${flags#* } || flags=
      fi
      json="$out/${name}_${label}_$rep.json"
      # shellcheck disable=SC2086 # the flags are words
      /usr/bin/time -f "%e %U" -o "$out/t.txt" "$run_bin" design --json $flags $args \
        > "$json" 2>/dev/null || true
      read -r wall user < "$out/t.txt"
      python3 - "$json" "$name" "$label" "$wall" "$user" <<'PY'
import json, sys
path, name, label, wall, user = sys.argv[1:]
j = json.load(open(path))
sh = [c["check"] for c in j["constraints"] if "check" in c]
check = "**%.4f**" % j["check"]["objective"] + (" (Sh_L %.3f)" % sh[0] if sh else "")
stop = "converged" if j["converged"] else j["status"]
o = j["optimality"]
print("| %s | %s | %.4f | %s | %d | %d | %s | %s | %s | %.3f / %.4f |" % (
    name, label, j["objective"]["value"], check, j["evaluations"], j["flights"], wall, user,
    stop, o["kkt_residual"], o["threshold"]))
PY
    done
  done
done
