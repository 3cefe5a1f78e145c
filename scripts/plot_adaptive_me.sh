#!/usr/bin/env bash
# Figures of the adaptive multi-element PCE (issue 19): for each case of
# bench_adaptive_me, a heat map of R_alpha (the reference nodes) with the final
# elements drawn as rectangles and the flown nodes as points.
#
#   scripts/plot_adaptive_me.sh BENCH_OUT_DIR [FIGURE_DIR=docs/figures]
#
# BENCH_OUT_DIR is bench_adaptive_me's --out (grid_<case>.csv, elements_<case>.csv,
# nodes_<case>.csv). Writes FIGURE_DIR/adaptive_me_<case>.png.
set -euo pipefail
dir=${1:?usage: plot_adaptive_me.sh BENCH_OUT_DIR [FIGURE_DIR]}
fig=${2:-docs/figures}
mkdir -p "$fig"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for grid in "$dir"/grid_*.csv; do
  case=$(basename "$grid" .csv)
  case=${case#grid_}
  # pm3d wants scans separated by blank lines: a new scan whenever the mass changes.
  awk -F, 'NR > 1 { if (NR > 2 && $1 != m) print ""; m = $1; print $1, $2, $3 }' "$grid" \
    > "$tmp/grid.dat"
  awk -F, 'NR > 1 { printf "set object %d rect from %s,%s to %s,%s front fs empty border lc rgb \"white\" lw 2\n", NR, $1, $3, $2, $4 }' \
    "$dir/elements_$case.csv" > "$tmp/rects.gp"
  awk -F, 'NR > 1 { print $1, $2 }' "$dir/nodes_$case.csv" > "$tmp/nodes.dat"
  flights=$(($(wc -l < "$dir/nodes_$case.csv") - 1))
  elements=$(($(wc -l < "$dir/elements_$case.csv") - 1))
  gnuplot <<GP
set terminal pngcairo size 900,700 font ',11'
set output '$fig/adaptive_me_$case.png'
set termoption noenhanced
set title '$case: R_alpha [deg], $elements adaptive elements, $flights flights'
set xlabel 'payload mass m [kg]'
set ylabel 'cable length L [m]'
set view map
set pm3d map interpolate 1,1
set palette rgb 33,13,10
set key off
set autoscale fix
load '$tmp/rects.gp'
splot '$tmp/grid.dat' using 1:2:3 with pm3d, \
      '$tmp/nodes.dat' using 1:2:(0) with points pt 7 ps 0.8 lc rgb 'black'
GP
  echo "wrote $fig/adaptive_me_$case.png"
done
