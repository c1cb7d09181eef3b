#!/usr/bin/env bash
# Plots the paper's figures from the data a shearflow server serves (its aggregate
# routes, as CSV) into PNG files, with gnuplot.
# Usage: scripts/plot-paper.sh URL OUT_DIR [POINT_QUERY]
#   POINT_QUERY: extra spec keys of the points (default: the paper's geometry and
#   sampling and time step, "L_y=72.7&aspect=0.25&sample_interval=20&dt=0.04")
set -euo pipefail
URL=${1:?usage: plot-paper.sh URL OUT_DIR [POINT_QUERY]}
OUT=${2:?usage: plot-paper.sh URL OUT_DIR [POINT_QUERY]}
POINT=${3:-L_y=72.7&aspect=0.25&sample_interval=20&dt=0.04}
mkdir -p "$OUT/data"
command -v gnuplot >/dev/null || { echo "plot-paper: gnuplot is missing (apt-get install gnuplot-nox)" >&2; exit 1; }

# fetch NAME ROUTE?QUERY: the route's CSV into data/NAME.csv; false when it has no data.
fetch() {
  local name=$1 route=$2
  if curl -sf "$URL$route&format=csv" -o "$OUT/data/$name.csv" && [ "$(wc -l < "$OUT/data/$name.csv")" -gt 1 ]; then
    echo "plot-paper: $name <- $route"
  else
    echo "plot-paper: $name: no data at $route (skipped)"
    rm -f "$OUT/data/$name.csv"
    return 1
  fi
}

# split CSV COLUMN: one file per value of a column (after the header), named CSV.VALUE.
split_by() {
  local csv=$1 column=$2
  rm -f "$csv".*
  awk -F, -v c="$column" -v base="$csv" 'NR == 1 { header = $0; next }
    { file = base "." $c; if (!(file in seen)) { print header > file; seen[file] = 1 } print >> file }' "$csv"
}

col() {  # col CSV NAME: the 1-based index of the column called NAME in CSV's header
  awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == name) print i; exit }' "$1"
}

plot() {  # plot FILE GNUPLOT_COMMANDS
  gnuplot -e "set terminal pngcairo size 900,650 font ',12'; set output '$OUT/$1'; set datafile separator ','; set key inside top left opaque box; $2" \
    && echo "plot-paper: wrote $OUT/$1" \
    || { rm -f "$OUT/$1"; echo "plot-paper: $1 not drawn (gnuplot failed: no valid points in its data?)" >&2; }
}

series_plot() {  # series_plot PATTERN USING TITLE_PREFIX: 'plot' clause over split files
  local clause="" file value
  for file in $1; do
    value=${file##*.csv.}
    clause+="${clause:+, }'$file' using $2 with lines lw 2 title '$3$value'"
  done
  echo "$clause"
}

# Fig. 2 and 6: profiles at u = 0.364 at the paper's times.
if fetch profiles "/api/v1/curves/profiles?phi=0.9&u=0.364&$POINT&times=520,1000,2000,20000"; then
  split_by "$OUT/data/profiles.csv" 1
  plot fig2-vx-profiles.png "set xlabel 'y / L_y'; set ylabel '<v_x(y)> / u'; set title 'Fig. 2: phi = 0.90, u = 0.364'; plot $(series_plot "$OUT/data/profiles.csv.*" '3:4' 't = ')"
  plot fig6-dvy2-profiles.png "set xlabel 'y / L_y'; set ylabel '<{/Symbol d}v_y^2>'; set logscale y; set title 'Fig. 6: phi = 0.90, u = 0.364'; plot $(series_plot "$OUT/data/profiles.csv.*" '3:8' 't = ')"
fi

# Fig. 3: <Delta(t)>_y for every u, with the 0.05 line.
if fetch nonlinearity "/api/v1/curves/nonlinearity?phi=0.9&$POINT"; then
  split_by "$OUT/data/nonlinearity.csv" 1
  plot fig3-nonlinearity.png "set xlabel 't'; set ylabel '<{/Symbol D}(t)>_y'; set logscale x; set yrange [0:1.5]; set title 'Fig. 3: phi = 0.90, b_n = 0.0375 (profiles averaged over t +- 15 %)'; plot $(series_plot "$OUT/data/nonlinearity.csv.*" '3:5' 'u = '), 0.05 with lines dt 2 lc 'black' title '0.05'"
fi

# Fig. 4: (t_l - t_s)/t_s against u - u_l with the fitted power law.
if fetch tl "/api/v1/tables/tl?phi=0.9&$POINT"; then
  fit=$(awk -F, 'NR == 2 { print $8, $9, $11, $6 }' "$OUT/data/tl.csv")
  read -r A beta u_l t_s <<< "$fit"
  if [ -n "${beta:-}" ] && [ -n "${t_s:-}" ] && [ "$t_s" != "" ]; then
    r=$(col "$OUT/data/tl.csv" resolved)
    # The axes span the points with a t_l (and their error bars), so that they fill the plot.
    range=$(awk -F, -v ul="$u_l" 'NR > 1 && $4 != "" && $4 + 0 > $6 + 0 && $1 - ul > 0 {
        x = $1 - ul; y = ($4 - $6) / $6; e = ($5 == "" ? 0 : $5 / $6)
        lo = (y - e > 0.2 * y ? y - e : 0.2 * y); hi = y + e
        if (!n++) { x0 = x1 = x; y0 = lo; y1 = hi }
        if (x < x0) x0 = x; if (x > x1) x1 = x; if (lo < y0) y0 = lo; if (hi > y1) y1 = hi }
      END { if (n) printf "set xrange [%g:%g]; set yrange [%g:%g];", x0 / 1.4, x1 * 1.4, y0 / 1.3, y1 * 1.3 }' "$OUT/data/tl.csv")
    plot fig4-tl-u.png "set xlabel 'u - u_l'; set ylabel '(t_l - t_s) / t_s'; set logscale xy; set key bottom right; set ytics (1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 70, 100, 200); $range set title sprintf('Fig. 4: beta = %.3f, u_l = %.4f', $beta, $u_l); f(x) = $A * x**$beta / $t_s; g(x) = f(x) * (x / x0)**(0.5 - $beta); x0 = 0.3; plot '$OUT/data/tl.csv' using (\$1 - $u_l):(strcol($r) eq 'true' ? (\$4 - \$6) / \$6 : NaN):(valid(5) ? \$5 / \$6 : 0) with yerrorbars pt 7 ps 1.5 title 't_l(u), in the fit', '' using (\$1 - $u_l):(strcol($r) eq 'true' ? NaN : (\$4 - \$6) / \$6):(valid(5) ? \$5 / \$6 : 0) with yerrorbars pt 6 ps 1.5 title 'unresolved (left out)', f(x) with lines title sprintf('fit, slope %.2f', $beta), g(x) with lines dt 2 lc 'black' title 'slope 0.5 (paper)'"
  fi
fi

# Fig. 5: t_l against phi and against 1/b_n.
if fetch tl_phi "/api/v1/tables/tl_phi?u=0.364&$POINT"; then
  plot fig5a-tl-phi.png "set xlabel '{/Symbol f}'; set ylabel 't_l'; set logscale y; set title 'Fig. 5a: u = 0.364'; plot '$OUT/data/tl_phi.csv' using 1:4:5 with yerrorlines pt 7 title 't_l'"
fi
if fetch tl_bn "/api/v1/tables/tl_bn?u=0.364&phi=0.9&$POINT"; then
  # The paper's slope-0.14 line, through our standard point (b_n = 0.0375), for comparison.
  t0=$(awk -F, -v c="$(col "$OUT/data/tl_bn.csv" t_l)" 'NR > 1 && $1 == 0.0375 { print $c }' "$OUT/data/tl_bn.csv")
  paper_line=""
  [ -n "$t0" ] && paper_line=", $t0 * (x * 0.0375)**0.14 with lines dt 2 lc 'black' title 'slope 0.14 (paper)'"
  plot fig5b-tl-bn.png "set xlabel '1 / b_n'; set ylabel 't_l'; set logscale xy; set key top left; set title 'Fig. 5b: phi = 0.90, u = 0.364'; plot '$OUT/data/tl_bn.csv' using 2:5:6 with yerrorlines pt 7 title 't_l'$paper_line"
fi

# Fig. 10: <sigma_xy>_t against u, with sigma_0. The wall stress |F_x|/L_x is what the
# yield runs apply, so it is the one set beside sigma_0; the virial stress beside it.
if fetch stress_u "/api/v1/tables/stress?phi=0.9&vary=u&$POINT"; then
  csv=$OUT/data/stress_u.csv
  w=$(col "$csv" wall_stress) we=$(col "$csv" wall_stress_error)
  sigma_0=$(awk -F, -v c="$(col "$csv" sigma_0)" 'NR == 2 { print $c }' "$csv")
  sigma_line=""
  [ -n "${sigma_0:-}" ] && sigma_line=", $sigma_0 with lines dt 2 lc 'black' title '{/Symbol s}_0'"
  plot fig10-stress-u.png "set xlabel 'u'; set ylabel '<{/Symbol s}_{xy}>_t'; set logscale x; set title 'Fig. 10: phi = 0.90'; plot '$csv' using 1:$w:(valid($we) ? column($we) : 0) with yerrorlines pt 7 title '|F_x| / L_x (wall)', '' using 1:2 with points pt 6 title 'virial, Eq. (4)'$sigma_line"
fi

# Fig. 1: strain against time under constant stress.
if fetch strain "/api/v1/curves/strain?phi=0.9&$POINT"; then
  split_by "$OUT/data/strain.csv" 1
  plot fig1-yield.png "set xlabel 't'; set ylabel '{/Symbol g} = x / L_y'; set logscale y; set key bottom right; set title 'Fig. 1: phi = 0.90 (ensemble-mean strain; a seed flows once it passes 10)'; plot $(series_plot "$OUT/data/strain.csv.*" '4:5' '{/Symbol s}_{xy} = '), 10 with lines dt 2 lc 'black' title '{/Symbol g} = 10'"
fi

# Fig. 7: <Delta(t)>_y of sheared and vibrated systems, one curve per omega.
if fetch nonlinearity_omega "/api/v1/curves/nonlinearity?phi=0.9&u=0.0727&vary=omega&vibrated_wall=top&reference=linear&$POINT"; then
  split_by "$OUT/data/nonlinearity_omega.csv" 1
  csv=$OUT/data/nonlinearity_omega.csv
  plot fig7-nonlinearity-omega.png "set xlabel 't'; set ylabel '<{/Symbol D}(t)>_y'; set logscale x; set yrange [0:2]; set title 'Fig. 7: u = 0.0727, top wall vibrated, against the linear profile'; plot $(series_plot "$csv.*" "$(col "$csv" time):$(col "$csv" smoothed_delta)" '{/Symbol w} = '), 0.05 with lines dt 2 lc 'black' title '0.05'"
fi

# T_g of the quiescent packing at phi = 0.90 (protocol glass, tables/tg: any box): tau(T)
# with its Vogel-Fulcher fit, and T_g for Fig. 8(a)'s dotted line.
tg_line=", 1e-3 with lines dt 3 lw 2 lc 'black' title 'the paper: T_g ≈ {/Symbol D}T_0 ≈ 10^{-3}'"
if fetch tg "/api/v1/tables/tg?phi=0.9"; then
  csv=$OUT/data/tg.csv
  read -r tau_0 A T_0 T_g T_g_error < <(awk -F, -v a="$(col "$csv" tau_0)" -v b="$(col "$csv" A)" \
    -v c="$(col "$csv" T_0)" -v d="$(col "$csv" T_g)" -v e="$(col "$csv" T_g_error)" 'NR == 2 { print $a, $b, $c, $d, $e }' "$csv")
  if [ -n "$T_g" ]; then
    tg_label=$(printf 'T_g = %.3g ± %.1e (quiescent, tables/tg)' "$T_g" "$T_g_error")
    tg_line=", $T_g with lines dt 3 lw 2 lc 'black' title '$tg_label'"
    T=$(col "$csv" T); t=$(col "$csv" tau); te=$(col "$csv" tau_error); eq=$(col "$csv" equilibrated)
    plot fig8a-tg-tau.png "set xlabel 'T = <{/Symbol d}v_y^2>'; set ylabel '{/Symbol t}'; set logscale y; set key top right;
      set title 'T_g: {/Symbol t}(T) of the quiescent packing, phi = 0.90, Vogel-Fulcher fit';
      set arrow from $T_g, graph 0 to $T_g, graph 1 nohead dt 3 lw 2 lc 'black'; set label '$tg_label' at $T_g, graph 0.05 offset 0.5, 0;
      vf(x) = x > $T_0 ? $tau_0 * exp($A / (x - $T_0)) : 1/0; set samples 400; set xrange [0.8 * $(awk -F, -v c="$T" 'NR > 1 { m = (NR == 2 || $c < m) ? $c : m } END { print m }' "$csv"):*]; set yrange [*:1e4];
      plot '$csv' using $T:(strcol($eq) eq 'true' ? column($t) : 1/0):$te with yerrorbars pt 7 lc 1 title '{/Symbol t}: C(k_0, {/Symbol t}) = 1/e, equilibrated (fitted)',
           '$csv' using $T:(strcol($eq) eq 'true' ? 1/0 : column($t)):$te with yerrorbars pt 6 lc 2 title 'not equilibrated (left out)',
           vf(x) with lines lw 2 lc 'black' title sprintf('{/Symbol t}_0 exp[A / (T - T_0)]: {/Symbol t}_0 = %.3g, A = %.3g, T_0 = %.2g', $tau_0, $A, $T_0),
           100 * $(awk -F, -v c="$t" 'NR == 2 { print $c }' "$csv") with lines dt 2 lc 'gray' title '100 {/Symbol t} of the liquid (T_g convention)'"
  fi
fi

# Figs. 8 and 9: time-averaged <dv_y^2>, phi and v_x/u profiles, u = 0.0727, one curve
# per omega, with the top (Fig. 8) or the bottom (Fig. 9) wall vibrated; in (a) the
# dotted line is T_g as served (the paper's ~1e-3 while tables/tg has none).
profile_panels() {  # profile_panels PNG CSV TITLE [LINE_IN_A]: LINE_IN_A a plot clause added to (a)
  local csv=$2 y v p d
  y=$(col "$csv" y_over_L_y); v=$(col "$csv" v_x_over_u); p=$(col "$csv" phi); d=$(col "$csv" dvy2)
  gnuplot -e "set terminal pngcairo size 1500,520 font ',11'; set output '$OUT/$1'; set datafile separator ',';
    set multiplot layout 1,3 title '$3'; set key top left; set xlabel 'y / L_y';
    set ylabel '<{/Symbol d}v_y^2>_t'; set logscale y; set title '(a)'; set key bottom right; plot $(series_plot "$csv.*" "$y:$d" '{/Symbol w} = ')${4:-};
    unset logscale y; set key bottom center; set ylabel '<{/Symbol f}>_t'; set title '(b)'; plot $(series_plot "$csv.*" "$y:$p" '{/Symbol w} = ');
    set key top left; set ylabel '<v_x>_t / u'; set title '(c)'; plot $(series_plot "$csv.*" "$y:$v" '{/Symbol w} = '); unset multiplot" \
    && echo "plot-paper: wrote $OUT/$1" \
    || { rm -f "$OUT/$1"; echo "plot-paper: $1 not drawn (gnuplot failed: no valid points in its data?)" >&2; }
}
for wall in top bottom; do
  figure=$([ "$wall" = top ] && echo 8 || echo 9)
  if fetch "steady_profiles_$wall" "/api/v1/curves/steady_profiles?phi=0.9&u=0.0727&vibrated_wall=$wall&$POINT"; then
    split_by "$OUT/data/steady_profiles_$wall.csv" 1
    profile_panels "fig$figure-profiles-$wall.png" "$OUT/data/steady_profiles_$wall.csv" \
      "Fig. $figure: u = 0.0727, $wall wall vibrated, time averages over t >= t_end / 2" \
      "$([ "$figure" = 8 ] && echo "$tg_line")"
  fi
done

# Fig. 11: <sigma_xy>_t against omega for three u (top wall vibrated), with sigma_0; and
# Fig. 12: the time-averaged v_x/u profiles at those u (shear bands), with their widths.
stress_clause="" band_clause=""
for u in 0.00727 0.0727 0.727; do
  if fetch "stress_omega_$u" "/api/v1/tables/stress?phi=0.9&u=$u&vary=omega&vibrated_wall=top&$POINT"; then
    csv=$OUT/data/stress_omega_$u.csv
    e=$(col "$csv" wall_stress_error)  # empty with one seed: no bar
    # The wall stress (what the yield runs apply) against sigma_0; the virial beside it.
    stress_clause+="${stress_clause:+, }'$csv' using 1:$(col "$csv" wall_stress):(valid($e) ? column($e) : 0) with yerrorlines pt 7 lw 2 title 'u = $u, |F_x| / L_x'"
    stress_clause+=", '$csv' using 1:$(col "$csv" stress) with points pt 6 title 'u = $u, virial'"
    sigma_0=$(awk -F, -v c="$(col "$csv" sigma_0)" 'NR == 2 { print $c }' "$csv")
  fi
  fetch "delta_t_$u" "/api/v1/tables/delta_t?phi=0.9&u=$u&$POINT" || true
  # At the threshold that reproduces the paper's linear / nonlinear words (REPRODUCTION.md).
  fetch "delta_t_${u}_threshold0.2" "/api/v1/tables/delta_t?phi=0.9&u=$u&threshold=0.2&$POINT" || true
  if fetch "steady_profiles_u$u" "/api/v1/curves/steady_profiles?phi=0.9&u=$u&vibrated_wall=top&$POINT"; then
    split_by "$OUT/data/steady_profiles_u$u.csv" 1
    csv=$OUT/data/steady_profiles_u$u.csv
    band_clause+="set title 'u = $u'; plot $(series_plot "$csv.*" "$(col "$csv" y_over_L_y):$(col "$csv" v_x_over_u)" '{/Symbol w} = ');"
  fi
done
if [ -n "$stress_clause" ]; then
  sigma_line=""
  [ -n "${sigma_0:-}" ] && sigma_line=", $sigma_0 with lines dt 2 lc 'black' title '{/Symbol s}_0'"
  plot fig11-stress-omega.png "set xlabel '{/Symbol w}'; set ylabel '<{/Symbol s}_{xy}>_t'; set logscale y; set title 'Fig. 11: phi = 0.90, top wall vibrated'; plot $stress_clause$sigma_line"
fi
if [ -n "$band_clause" ]; then
  gnuplot -e "set terminal pngcairo size 1500,520 font ',11'; set output '$OUT/fig12-shear-bands.png'; set datafile separator ',';
    set multiplot layout 1,3 title 'Fig. 12: <v_x>_t / u, top wall vibrated'; set key top left; set xlabel 'y / L_y'; set ylabel '<v_x>_t / u'; set yrange [-0.1:1.1];
    $band_clause unset multiplot" && echo "plot-paper: wrote $OUT/fig12-shear-bands.png"
  # Where the flow is: the heights at which <v_x>_t / u first passes 0.1 and 0.9 (a
  # linear profile: about 0.1 and 0.9; a shear band at the top wall: both near 1).
  { echo "u,vibrated_wall,omega,y_at_0.1,y_at_0.9,width"
    for csv in "$OUT"/data/steady_profiles_u*.csv "$OUT"/data/steady_profiles_bottom.csv; do
      [ -f "$csv" ] || continue
      case $csv in
        *_bottom.csv) u=0.0727; wall=bottom ;;
        *) u=${csv##*_u}; u=${u%.csv}; wall=top ;;
      esac
      awk -F, -v u="$u" -v wall="$wall" -v o="$(col "$csv" omega)" -v y="$(col "$csv" y_over_L_y)" \
          -v v="$(col "$csv" v_x_over_u)" '
        function emit() { if (lo == "") lo = 1; if (hi == "") hi = 1
                          printf "%s,%s,%s,%.3f,%.3f,%.3f\n", u, wall, last, lo, hi, hi - lo }
        NR == 1 { next }
        { if ($o != last) { if (last != "") emit(); last = $o; lo = ""; hi = ""; py = 0; pv = 0 }
          if (lo == "" && $v >= 0.1) lo = ($v == pv) ? $y : py + ($y - py) * (0.1 - pv) / ($v - pv)
          if (hi == "" && $v >= 0.9) hi = ($v == pv) ? $y : py + ($y - py) * (0.9 - pv) / ($v - pv)
          py = $y; pv = $v }
        END { if (last != "") emit() }' "$csv"
    done; } > "$OUT/data/shear_bands.csv" && echo "plot-paper: wrote $OUT/data/shear_bands.csv"
fi

# t_s from the shear-wave jobs, as a table.
fetch ts "/api/v1/tables/ts?L_y=72.7" || true
rm -f "$OUT"/data/*.csv.*  # the per-series files gnuplot read
