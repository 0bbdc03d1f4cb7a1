#!/usr/bin/env bash
# A/B of two triax binaries on `triax bench`, side by side: A and B run at the same time,
# one core each (taskset), the cores swapped every round.
#   bash reports/bench_round7/ab.sh SCENE PARTICLES STEPS ROUNDS BINARY_A BINARY_B
# Prints per run: scene, binary, M particle-steps per CPU second, per wall second, and the
# lateral stress at the end (Pa; equal to the bit when the two builds compute the same).
set -euo pipefail
scene=$1 n=$2 steps=$3 rounds=$4 a=$5 b=$6
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$rounds"); do
  if [ $((r % 2)) -eq 1 ]; then bins=("$a" "$b"); else bins=("$b" "$a"); fi
  for core in 0 1; do
    taskset -c $core "${bins[$core]}" bench --scene "$scene" --particles "$n" --steps "$steps" \
      --threads 1 --json > "$tmp/$core.json" 2>/dev/null &
  done
  wait
  for core in 0 1; do
    python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
rate = d['particles'] * d['steps']
print(sys.argv[2], sys.argv[3], round(rate / d['cpu_s'] / 1e6, 3), round(d['particle_steps_per_s'] / 1e6, 3), d['lateral_stress'])
" "$tmp/$core.json" "$scene" "$(basename "${bins[$core]}")"
  done
done
