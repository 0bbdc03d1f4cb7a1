#!/bin/bash
# Interleaved A/B of two triax builds on `triax bench`, one run after the other:
#   OLD=<binary> NEW=<binary> bash reports/bench_round12/ab.sh LOG SCENE N STEPS PAIRS [THREADS]
# Both read the same packing, PACKINGS/SCENE_N.txt (PACKINGS defaults to target/bench_packings;
# made by genesis on the first run). Each line: time, scene, N, threads, build, M particle-steps/s
# (wall clock and from CPU time) and the end state (lateral stress, axial strain), which must
# be the same for both builds. The medians of the pairs close the log.
set -euo pipefail
log=$1; scene=$2; n=$3; steps=$4; pairs=$5; threads=${6:-1}
: "${OLD:?OLD names the baseline binary}" "${NEW:?NEW names the binary under test}"
packings=${PACKINGS:-target/bench_packings}
mkdir -p "$packings"
for r in $(seq 1 "$pairs"); do
  for v in OLD NEW; do
    "${!v}" bench --scene "$scene" --particles "$n" --steps "$steps" --threads "$threads" \
      --packing "$packings/${scene}_$n.txt" --json | python3 -c "import json,sys
d=json.load(sys.stdin)
print('$(date +%H:%M:%S)', '$scene', $n, 'threads', $threads, '$v', '%.3f M/s' % (d['particle_steps_per_s']/1e6),
      'cpu %.3f M/s' % (d['particles']*d['steps']/d['cpu_s']/1e6), 'lateral', repr(d['lateral_stress']),
      'strain', repr(d['axial_strain']))" >> "$log"
  done
done
python3 - "$log" "$scene" "$n" "$threads" <<'PY'
import statistics, sys
log, scene, n, threads = sys.argv[1:]
rows = [l.split() for l in open(log) if l.split()[1:5] == [scene, n, 'threads', threads]]
rate = {v: [float(r[6]) for r in rows if r[5] == v] for v in ('OLD', 'NEW')}
end = {v: {tuple(r[11:]) for r in rows if r[5] == v} for v in ('OLD', 'NEW')}
with open(log, 'a') as f:
    print(f'# {scene} {n} threads {threads}: median OLD {statistics.median(rate["OLD"]):.3f}, '
          f'NEW {statistics.median(rate["NEW"]):.3f} M/s over {len(rate["NEW"])} pairs, '
          f'NEW/OLD {statistics.median(rate["NEW"]) / statistics.median(rate["OLD"]):.3f}; '
          f'end states {"the same" if end["OLD"] == end["NEW"] and len(end["OLD"]) == 1 else "DIFFER"}', file=f)
PY
