#!/bin/bash
# Genesis cost per step, two builds side by side: for each seed, the Table 4.1 sand scene
# (scenes/sand_300psi.toml, 15102 balls, sheared only to 0.05 % strain) runs under OLD and
# NEW at once, one thread each, and the genesis figures of each summary.json are printed
# (steps, wall-clock s, microseconds per step), with OLD's time per step over NEW's.
#   bash reports/bench_round14/genesis_ab.sh OLD_TRIAX NEW_TRIAX SEED...
# Genesis takes a seed-dependent number of steps (its stress corrections stop on
# equilibrium), so builds are compared per step.
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: $0 OLD_TRIAX NEW_TRIAX SEED..." >&2; exit 2; }
OLD=$1 NEW=$2; shift 2
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-5s %-4s %7s %9s %10s %9s\n' seed run steps "wall s" "us/step" "old/new"
for seed in "$@"; do
  sed -e "s/^seed = .*/seed = $seed/" -e 's/^axial_strain_limit = .*/axial_strain_limit = 0.0005/' \
    "$ROOT/scenes/sand_300psi.toml" > "$WORK/scene.toml"
  for run in old new; do
    bin=$OLD; [ "$run" = new ] && bin=$NEW
    "$bin" simulate "$WORK/scene.toml" --out "$WORK/$run" --threads 1 --quiet >/dev/null 2>&1 &
  done
  wait
  python3 - "$seed" "$WORK" <<'PY'
import json, sys
seed, work = sys.argv[1], sys.argv[2]
per = {}
for run in ("old", "new"):
    g = json.load(open(f"{work}/{run}/summary.json"))["genesis"]
    per[run] = g["wall_time_s"] / g["steps"]
    print(f"{seed:<5} {run:<4} {g['steps']:7d} {g['wall_time_s']:9.1f} {per[run]*1e6:10.0f}"
          + (f" {per['old']/per['new']:9.2f}" if run == "new" else ""))
PY
done
