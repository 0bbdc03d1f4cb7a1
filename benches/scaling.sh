#!/bin/bash
# Cost per particle-step against size and threads: runs `triax bench` on one scene at each
# particle count, on 1 and 2 threads, one run after the other, and prints M particle-steps/s,
# the engine's working set (engine bytes per particle x N), the 2-thread speed-up and the
# streaming rate the same threads reach through a buffer of that size (GB/s).
#   bash benches/scaling.sh [sand|hydrostone] [N ...]     (default: sand 1000 2000 ... 100000)
# Each run times about 2e7 particle-steps (at least 200 steps). Where the rate falls as the
# working set outgrows the caches, compare it with the streaming rate (docs/bench.md).
# Packings are kept in target/bench_packings (`triax bench --packing`): genesis runs once
# per scene and size.
set -euo pipefail
SCENE=${1:-sand}
case $SCENE in sand|hydrostone) ;; *) echo "SCENE must be sand or hydrostone, not $SCENE" >&2; exit 2;; esac
shift || true
SIZES=${*:-1000 2000 3000 4000 6000 10000 15000 30000 100000}
for n in $SIZES; do
  case $n in ''|*[!0-9]*) echo "particle counts must be whole numbers, not $n" >&2; exit 2;; esac
done
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
TRIAX="$ROOT/target/release/triax"
(cd "$ROOT" && cargo build --release --quiet --bin triax)
PACKINGS="$ROOT/target/bench_packings"
mkdir -p "$PACKINGS"
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-8s %8s %10s %10s %9s %14s\n' N "set MB" "1 thread" "2 threads" speed-up "stream GB/s"
for n in $SIZES; do
  steps=$(( 20000000 / n )); [ "$steps" -lt 200 ] && steps=200
  line=$(for t in 1 2; do
    "$TRIAX" bench --scene "$SCENE" --particles "$n" --steps "$steps" --threads "$t" \
      --packing "$PACKINGS/${SCENE}_$n.txt" --json
  done | python3 -c 'import json,sys
runs=[json.loads(l) for l in sys.stdin if l.startswith("{")]
one,two=runs[0]["particle_steps_per_s"],runs[1]["particle_steps_per_s"]
mb=runs[0]["engine_bytes_per_particle"]*runs[0]["particles"]/1e6
s1,s2=runs[0]["stream_bytes_per_s"]/1e9,runs[1]["stream_bytes_per_s"]/1e9
print(f"{mb:8.1f} {one/1e6:10.2f} {two/1e6:10.2f} {two/one:9.2f} {s1:6.1f} / {s2:5.1f}")')
  printf '%-8s %s\n' "$n" "$line"
done
