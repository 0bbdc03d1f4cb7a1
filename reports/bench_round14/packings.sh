#!/bin/bash
# Packing statistics of two builds' genesis: for each seed, the main job's calibrated scene
# (CALIBRATED, e.g. reports/calibration_hydrostone/calibrated.toml, at its 300 psi) runs at
# the balanced preset under OLD and NEW at once, one thread each; prints each run's peak
# deviator (MPa), porosity, coordination number, bonds per ball, floaters and genesis steps,
# then per build the mean +- sd of each and the peak's relative sd.
#   bash reports/bench_round14/packings.sh OLD_TRIAX NEW_TRIAX CALIBRATED SEED...
set -euo pipefail
[ $# -ge 4 ] || { echo "usage: $0 OLD_TRIAX NEW_TRIAX CALIBRATED SEED..." >&2; exit 2; }
OLD=$1 NEW=$2 BASE=$3; shift 3
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
grep -q '^seed = 1$' "$BASE" || { echo "$BASE has no 'seed = 1' line" >&2; exit 2; }
echo "build peak_MPa porosity coordination bonds_per_ball floaters genesis_steps seed"
for seed in "$@"; do
  sed "s/^seed = 1$/seed = $seed/" "$BASE" > "$WORK/scene.toml"
  for run in old new; do
    bin=$OLD; [ "$run" = new ] && bin=$NEW
    "$bin" simulate "$WORK/scene.toml" --fidelity balanced --out "$WORK/$run" --threads 1 \
      --quiet >/dev/null 2>&1 &
  done
  wait
  for run in old new; do
    python3 -c 'import json, sys
d = json.load(open(sys.argv[1])); g, p = d["genesis"], d["packing"]
print(sys.argv[2], d["peak"]["deviator_stress_pa"] / 1e6, g["porosity"], p["coordination_number"],
      p["bonds_per_ball"], g["floaters"], g["steps"], sys.argv[3])' "$WORK/$run/summary.json" "$run" "$seed"
  done
done | tee "$WORK/rows.txt"
python3 - "$WORK/rows.txt" <<'PY'
import statistics as st, sys
rows = [l.split() for l in open(sys.argv[1])]
names = ["peak", "porosity", "coordination", "bonds/ball", "floaters", "steps"]
for build in ("old", "new"):
    cols = list(zip(*[list(map(float, r[1:7])) for r in rows if r[0] == build]))
    stats = " ".join(f"{n} {st.mean(c):.4g} +- {st.stdev(c):.3g}" for n, c in zip(names, cols))
    print(f"{build} ({len(cols[0])} packings): {stats}; peak relative sd "
          f"{100 * st.stdev(cols[0]) / st.mean(cols[0]):.2f} %")
PY
