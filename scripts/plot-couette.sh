#!/usr/bin/env bash
# Fig. 14 of the paper from scripts/couette-profiles.py's CSV, with gnuplot as
# scripts/plot-paper.sh draws the others: v_theta(r) / v_theta(R_1) and <dv_theta^2>(r)
# against (r - R_1) / (R_2 - R_1), one series per window of rotations, error bars over
# seeds.
# Usage: scripts/plot-couette.sh OUT_DIR   (reads OUT_DIR/data/fig14-profiles.csv)
set -euo pipefail
OUT=${1:?usage: plot-couette.sh OUT_DIR}
CSV=$OUT/data/fig14-profiles.csv
command -v gnuplot >/dev/null || { echo "plot-couette: gnuplot is missing (apt-get install gnuplot-nox)" >&2; exit 1; }
clause() {  # clause Y_COLUMN ERROR_COLUMN: one series per window
  local out="" window
  for window in $(awk -F, 'NR > 1 { print $1 }' "$CSV" | sort -u); do
    out+="${out:+, }'$CSV' using 3:(strcol(1) eq '$window' ? \$$1 : 1/0):$2 with yerrorlines lw 2 pt 7 title 'rotations $window'"
  done
  echo "$out"
}
gnuplot -e "set terminal pngcairo size 900,650 font ',12'; set output '$OUT/fig14-vtheta.png';
  set datafile separator ','; set key inside top right opaque box;
  set xlabel '(r - R_1) / (R_2 - R_1)'; set ylabel 'v_{/Symbol q}(r) / v_{/Symbol q}(R_1)';
  set title 'Fig. 14(b): Couette cell, phi = 0.845, b_n = 0.0375, Omega = 0.01';
  plot $(clause 5 6), 0.1 with lines dt 2 lc rgb 'gray' title 'band edge: 0.1'" && echo "plot-couette: wrote $OUT/fig14-vtheta.png"
gnuplot -e "set terminal pngcairo size 900,650 font ',12'; set output '$OUT/fig14-dvtheta2.png';
  set datafile separator ','; set key inside top right opaque box; set logscale y;
  set xlabel '(r - R_1) / (R_2 - R_1)'; set ylabel '<{/Symbol d}v_{/Symbol q}^2>(r)';
  set title 'Fig. 14(a): Couette cell, phi = 0.845, b_n = 0.0375, Omega = 0.01';
  plot $(clause 7 8)" && echo "plot-couette: wrote $OUT/fig14-dvtheta2.png"
