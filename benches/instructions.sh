#!/bin/bash
# Instructions per particle-step of `triax bench`'s timed steps, counted by valgrind's
# callgrind inside the timed loop alone (`bench::timed_steps`): a count that does not depend
# on the host's load, where timings on a shared host vary by 10-40 % between runs. A change
# that leaves the results the same to the bit (the lateral stress column) and cuts the count
# is worth timing; the count is no timing (a cache miss or a division costs more than an
# addition), so confirm a gain with interleaved timed pairs (reports/bench_round15/ab.sh).
#   bash benches/instructions.sh [SCENE] [N] [STEPS] [BIN ...]
# Defaults: sand 2000 500, and target/release/triax (built first). With several binaries
# the last column is each one's count over the first's. One thread; packings are kept in
# target/bench_packings (`triax bench --packing`). Needs valgrind (apt-get install valgrind);
# about a minute per binary at the defaults.
set -euo pipefail
SCENE=${1:-sand}; N=${2:-2000}; STEPS=${3:-500}
case $SCENE in sand|hydrostone) ;; *) echo "SCENE must be sand or hydrostone, not $SCENE" >&2; exit 2;; esac
for v in "$N" "$STEPS"; do
  case $v in ''|*[!0-9]*) echo "N and STEPS must be whole numbers, not $N and $STEPS" >&2; exit 2;; esac
done
N=$((10#$N)); STEPS=$((10#$STEPS))
if [ "$N" -lt 1 ] || [ "$STEPS" -lt 1 ]; then echo "N and STEPS must be at least 1" >&2; exit 2; fi
shift $(( $# < 3 ? $# : 3 ))
command -v valgrind >/dev/null || { echo "valgrind is not installed (apt-get install valgrind)" >&2; exit 1; }
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
if [ $# -eq 0 ]; then
  (cd "$ROOT" && cargo build --release --quiet --bin triax)
  set -- "$ROOT/target/release/triax"
fi
PACKINGS="$ROOT/target/bench_packings"
mkdir -p "$PACKINGS"
PACKING="$PACKINGS/${SCENE}_$N.txt"
# A missing packing is made first, outside valgrind.
[ -f "$PACKING" ] || "$1" bench --scene "$SCENE" --particles "$N" --steps 1 --threads 1 \
  --packing "$PACKING" --quiet >/dev/null
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
printf '%-28s %-10s %7s %14s %18s %8s\n' binary scene N "Ir/part-step" "lateral stress Pa" ratio
first=""
for bin in "$@"; do
  valgrind --tool=callgrind --toggle-collect='triax::bench::timed_steps' \
    --callgrind-out-file="$OUT/cg.out" "$bin" bench --scene "$SCENE" --particles "$N" \
    --steps "$STEPS" --threads 1 --packing "$PACKING" --json --quiet >"$OUT/json" 2>"$OUT/log" ||
    { cat "$OUT/log" >&2; echo "$bin failed under valgrind" >&2; exit 1; }
  ir=$(sed -n 's/^summary: //p' "$OUT/cg.out")
  if [ -z "$ir" ] || [ "$ir" -eq 0 ]; then
    echo "$bin: no instructions counted in bench::timed_steps (a build without that function?)" >&2
    exit 1
  fi
  stress=$(python3 -c 'import json,sys
print([json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")][0]["lateral_stress"])' "$OUT/json")
  [ -z "$first" ] && first=$ir
  read -r per ratio < <(python3 -c "print(f'{$ir / ($N * $STEPS):.1f} {$ir / $first:.4f}')")
  printf '%-28s %-10s %7s %14s %18s %8s\n' "$bin" "$SCENE" "$N" "$per" "$stress" "$ratio"
done
