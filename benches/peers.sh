#!/bin/bash
# Runs `triax bench` and the peer DEM codes on the equivalent scene one after the other, and
# prints each peer's particle-steps/s and the ratio triax / peer.
#   bash benches/peers.sh [N] [THREADS] [SCENE]     (default 15000 1 sand)
# SCENE sand: LAMMPS, LIGGGHTS and YADE on the unbonded sand; hydrostone: YADE's bonded
# (cohesive, moment law) scene, the only peer with a bonded-particle model.
# Peers are driven by their scripts in /work/shared/peers (see its README.md); they need the
# Debian packages lammps, liggghts, yade and the YADE packing yade/packs/sand_N.txt. Whatever
# is missing is reported and skipped.
set -u
N=${1:-15000}; T=${2:-1}; SCENE=${3:-sand}
case $SCENE in sand|hydrostone) ;; *) echo "SCENE must be sand or hydrostone, not $SCENE" >&2; exit 2;; esac
case "$N$T" in ''|*[!0-9]*) echo "N and THREADS must be whole numbers, not $N and $T" >&2; exit 2;; esac
PEERS=${PEERS_DIR:-/work/shared/peers}
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
TRIAX="$ROOT/target/release/triax"
(cd "$ROOT" && cargo build --release --quiet --bin triax) || exit 1
rate() { python3 -c 'import json,sys
for line in sys.stdin:
    line=line.strip()
    if line.startswith("{"):
        print(json.loads(line)["particle_steps_per_s"]); break'; }
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
ours=$("$TRIAX" bench --scene "$SCENE" --particles "$N" --threads "$T" --steps 2000 --json | rate)
if [ -z "$ours" ]; then echo "triax bench failed" >&2; exit 1; fi
printf '%-10s %12.3e particle-steps/s\n' triax "$ours"
run_peer() { # name binary script args...
  local name=$1 bin=$2; shift 2
  if ! command -v "$bin" >/dev/null; then
    echo "$name: not installed (apt-get install -y $name), skipped"; return
  fi
  if [ ! -f "$PEERS/yade/packs/sand_$N.txt" ]; then
    echo "$name: no packing $PEERS/yade/packs/sand_$N.txt (make it with: cd $PEERS && yade -n -x -j1 yade/triax.py prep $N), skipped"; return
  fi
  local r; r=$(QUIET=0 bash "$@" | rate)
  if [ -z "$r" ]; then echo "$name: run failed, skipped"; return; fi
  printf '%-10s %12.3e particle-steps/s   triax/%s = %.2f\n' "$name" "$r" "$name" \
    "$(python3 -c "print($ours/$r)")"
}
if [ "$SCENE" = hydrostone ]; then
  run_peer yade yade "$PEERS/yade/run_bench.sh" "$N" "$T" hydro
else
  run_peer lammps lmp "$PEERS/lammps/run_bench.sh" "$N" "$T"
  run_peer liggghts liggghts "$PEERS/liggghts/run_bench.sh" "$N" "$T"
  run_peer yade yade "$PEERS/yade/run_bench.sh" "$N" "$T" sand
fi
