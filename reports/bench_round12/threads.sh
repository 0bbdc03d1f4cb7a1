#!/bin/bash
# The 2-thread speed-up against the one-thread step of each build, in interleaved triples:
#   OLD=<binary> NEW=<binary> bash reports/bench_round12/threads.sh LOG SCENE N STEPS ROUNDS
# Each round runs NEW on 1 thread, NEW on 2 and OLD on 2 (packing as in ab.sh), one after the
# other; a line per run as in ab.sh.
set -euo pipefail
log=$1; scene=$2; n=$3; steps=$4; rounds=$5
: "${OLD:?OLD names the baseline binary}" "${NEW:?NEW names the binary under test}"
packings=${PACKINGS:-target/bench_packings}
mkdir -p "$packings"
for r in $(seq 1 "$rounds"); do
  for run in "NEW 1" "NEW 2" "OLD 2"; do
    set -- $run
    "${!1}" bench --scene "$scene" --particles "$n" --steps "$steps" --threads "$2" \
      --packing "$packings/${scene}_$n.txt" --json | python3 -c "import json,sys
d=json.load(sys.stdin)
print('$(date +%H:%M:%S)', '$scene', $n, 'threads', $2, '$1', '%.3f M/s' % (d['particle_steps_per_s']/1e6),
      'lateral', repr(d['lateral_stress']))" >> "$log"
  done
done
