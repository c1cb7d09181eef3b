#!/usr/bin/env bash
# Fig. 13: snapshots of the Couette cell at rotations 2, 6 and 19 (and the prepared
# state) with the tracers marked, from a local run of one seed of the paper's point.
# The run stops at the sample ends nearest each rotation (t = 1260, 3780, 11940 at
# Omega = 0.01, sample_interval 20: rotations 2.005, 6.016, 19.003), each leg resumed
# from the last, so the states are those of the served job of the same seed
# (bit-exact resume). Cost: 19 rotations of one seed, about 1/4 of a job.
# Usage: scripts/couette-snapshots.sh OUT_DIR [SEED]
set -euo pipefail
OUT=${1:?usage: couette-snapshots.sh OUT_DIR [SEED]}
SEED=${2:-1}
BIN=${SHEARFLOW_BIN:-build/bin}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$OUT/data"
spec() {  # spec T_END: the paper's point (examples/paper/couette.json) for seed SEED
  python3 - "$1" "$SEED" <<'PY'
import json, sys
base = json.load(open("examples/paper/couette.json"))["base"]
base.update({"t_end": float(sys.argv[1]), "seed": int(sys.argv[2])})
print(json.dumps(base))
PY
}
snapshot() {  # snapshot NAME: the current checkpoint as CSV (species,x,y,radius,tracer)
  "$BIN/shearflow" export --spec "$WORK/spec.json" --format xyz --out "$WORK/$1.xyz" \
    ${2:+--checkpoint "$WORK/run/checkpoint.bin"}
  python3 - "$WORK/$1.xyz" "$WORK/run/samples.jsonl" "$OUT/data/$1.csv" "${2:-}" <<'PY'
import json, sys
xyz, samples, out, resumed = sys.argv[1:5]
lines = open(xyz).read().splitlines()[2:]
tracers = []
if resumed:
    last = json.loads(open(samples).read().splitlines()[-1])
    t = last["tracers"]
    tracers = [(t[2 * k], t[2 * k + 1]) for k in range(len(t) // 2)]
with open(out, "w") as f:
    f.write("species,x,y,radius,tracer\n")
    for line in lines:
        species, x, y, _, radius = line.split()[:5]
        x, y = float(x), float(y)
        mark = next((k + 1 for k, (tx, ty) in enumerate(tracers)
                     if abs(tx - x) < 1e-9 and abs(ty - y) < 1e-9), 0)
        f.write(f"{species},{x:.6f},{y:.6f},{radius},{mark}\n")
PY
}
spec 20 > "$WORK/spec.json"
snapshot fig13-rot0
resume=""
for leg in "2 1260" "6 3780" "19 11940"; do
  set -- $leg
  spec "$2" > "$WORK/spec.json"
  nice -n 15 "$BIN/shearflow" run --spec "$WORK/spec.json" --out "$WORK/run" $resume 2>&1 | tail -1
  resume="--resume $WORK/run/checkpoint.bin"
  snapshot "fig13-rot$1" resumed
done
for name in fig13-rot0 fig13-rot2 fig13-rot6 fig13-rot19; do
  gnuplot -e "set terminal pngcairo size 800,800 font ',12'; set output '$OUT/$name.png';
    set datafile separator ','; set size square; set xrange [-23:23]; set yrange [-23:23];
    set title 'Fig. 13: ${name#fig13-rot} rotations, phi = 0.845, b_n = 0.0375, Omega = 0.01 (seed $SEED)';
    set style fill solid 0.6 noborder; unset key;
    plot '$OUT/data/$name.csv' using 2:(\$5 == 0 && (strcol(1) eq 'S' || strcol(1) eq 'L') ? \$3 : 1/0):4 with circles lc rgb '#9a9a9a',
         '' using 2:(strcol(1) eq 'IR' ? \$3 : 1/0):4 with circles lc rgb '#2060c0',
         '' using 2:(strcol(1) eq 'OR' ? \$3 : 1/0):4 with circles lc rgb '#303030',
         '' using 2:(\$5 > 0 && \$5 <= 2 ? \$3 : 1/0):4 with circles lc rgb '#e02020' fs solid 1,
         '' using 2:(\$5 > 2 ? \$3 : 1/0):4 with circles lc rgb '#f0a000' fs solid 1" \
    && echo "couette-snapshots: wrote $OUT/$name.png"
done
