#!/bin/bash
# Interleaved pairs of two triax builds on the 15000-ball bench scene, one thread:
#   PACKINGS=DIR bash reports/bench_round15/ab.sh A B SCENE STEPS PAIRS
# Each line: binary, M particle-steps per CPU second of the timed steps, run_s, axial strain,
# lateral stress (Pa), build_s. The packing DIR/SCENE_15000.txt (default DIR /tmp/packs) is
# made by the first run if missing.
set -eu
A=$1; B=$2; S=$3; ST=$4; P=$5
PACKS=${PACKINGS:-/tmp/packs}
mkdir -p "$PACKS"
for _ in $(seq "$P"); do
  for bin in "$A" "$B"; do
    "$bin" bench --scene "$S" --particles 15000 --steps "$ST" \
      --packing "$PACKS/${S}_15000.txt" --json --quiet 2>/dev/null | python3 -c "
import json, sys
for l in sys.stdin:
    if l.startswith('{'):
        d = json.loads(l)
        print('$(basename "$bin")', '%.3f' % (15000 * $ST / d['cpu_s'] / 1e6), d['run_s'],
              d['axial_strain'], d['lateral_stress'], d['build_s'])"
  done
done
