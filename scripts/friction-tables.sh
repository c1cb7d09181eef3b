#!/bin/bash
# The served CSVs behind docs/REPRODUCTION.md's "Dynamic friction (b_t)" and "A sheared
# system held at a uniform temperature" (examples/paper/friction.json,
# uniform-temperature*.json), written as served into OUT_DIR (a point without data is
# reported and skipped).
# Usage: scripts/friction-tables.sh URL OUT_DIR [FIG_DIR]
#   FIG_DIR: also draw friction-nonlinearity.png there (gnuplot): <Delta(t)>_y of each b_t,
#   against the linear profile and against the late reference.
set -euo pipefail
URL=${1:?usage: friction-tables.sh URL OUT_DIR}
OUT=${2:?usage: friction-tables.sh URL OUT_DIR}
mkdir -p "$OUT"
CELL="L_y=36.35&aspect=0.25&dt=0.04&sample_interval=20"
get() {  # get FILE ROUTE?QUERY
  curl -sf "$URL$2&format=csv" -o "$OUT/$1" && echo "friction-tables: $1 <- $2" ||
    { echo "friction-tables: $1: no data at $2" >&2; rm -f "$OUT/$1"; }
}
for b in 0 0.00452 0.0452; do
  P="phi=0.84&b_n=0.00452&b_t=$b&$CELL"
  get "friction_tl_bt$b.csv" "/api/v1/tables/tl?$P"
  get "friction_nonlinearity_bt$b.csv" "/api/v1/curves/nonlinearity?$P"
  get "friction_tl_linear_bt$b.csv" "/api/v1/tables/tl?$P&reference=linear"
  get "friction_nonlinearity_linear_bt$b.csv" "/api/v1/curves/nonlinearity?$P&reference=linear"
done
# The half-height cell over u (uniform-temperature.json, -below-tg.json), then the standard
# cell at u = 0.0727 (uniform-temperature-standard-cell.json, files uniform_L72.7_*).
for cell in "36.35:" "72.7:_L72.7"; do
  L=${cell%%:*} tag=${cell#*:}
  for T in 0.003 0.001 0.0005 0; do
    P="phi=0.9&b_n=0.0375&bulk_temperature=$T&L_y=$L&aspect=0.25&dt=0.04&sample_interval=20"
    get "uniform${tag}_tl_T$T.csv" "/api/v1/tables/tl?$P"
    get "uniform${tag}_steady_profiles_T$T.csv" "/api/v1/curves/steady_profiles?$P&vary=u"
    get "uniform${tag}_nonlinearity_linear_T$T.csv" "/api/v1/curves/nonlinearity?$P&reference=linear"
  done
done
FIG=${3:-}
if [ -n "$FIG" ] && command -v gnuplot >/dev/null; then
  mkdir -p "$FIG"
  clause="" colour=0
  for b in 0 0.00452 0.0452; do
    colour=$((colour + 1))
    for ref in linear late; do
      f=$OUT/friction_nonlinearity${ref/late/}_bt$b.csv; f=${f/nonlinearitylinear/nonlinearity_linear}
      [ -f "$f" ] || continue
      seeds=$(awk -F, 'NR == 2 { print $2 }' "$f")
      clause+="${clause:+, }'$f' using 3:5 with lines lw 2 lc $colour dt $([ $ref = linear ] && echo 1 || echo 2) title 'b_t = $b ($seeds seeds), $ref reference'"
    done
  done
  gnuplot -e "set terminal pngcairo size 900,650 font ',12'; set output '$FIG/friction-nonlinearity.png'; set datafile separator ',';
    set xlabel 't'; set ylabel 'smoothed <{/Symbol D}(t)>_y'; set logscale x; set xrange [10:2e5]; set yrange [0:1]; set key top right;
    set title 'phi = 0.84, u = 0.364, e = 0.99 (b_n = 0.00452), L_y = 36.35: with and without b_t';
    plot $clause, 0.05 with lines lc 'black' dt 3 title 'threshold 0.05'" && echo "friction-tables: wrote $FIG/friction-nonlinearity.png"
fi
