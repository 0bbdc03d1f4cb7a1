#!/bin/bash
# Runs `triax bench` and the peer DEM codes on the equivalent scene one after the other, and
# prints each peer's particle-steps/s and the ratio triax / peer.
#   bash benches/peers.sh [N] [THREADS] [SCENE]     (default 15000 1 sand)
# SCENE sand: LAMMPS, LIGGGHTS and YADE on the unbonded sand; hydrostone: YADE's bonded
# (cohesive, moment law) scene, the only peer with a bonded-particle model.
# Peers are driven by their scripts in /work/shared/peers (PEERS_DIR; see its README.md). What
# they need is set up first, untimed: the Debian packages lammps, liggghts, yade are installed
# if missing (apt-get, as root or through sudo), the folder is copied to target/peers if it is
# read-only, and the YADE packing yade/packs/sand_N.txt that every peer starts from is made if
# missing (about 1 min for N = 2000, 25-45 min for 15000 on this machine class; kept for the
# next run). A peer that still cannot run is reported and skipped.
set -u
N=${1:-15000}; T=${2:-1}; SCENE=${3:-sand}
case $SCENE in sand|hydrostone) ;; *) echo "SCENE must be sand or hydrostone, not $SCENE" >&2; exit 2;; esac
case "$N$T" in ''|*[!0-9]*) echo "N and THREADS must be whole numbers, not $N and $T" >&2; exit 2;; esac
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
TRIAX="$ROOT/target/release/triax"
PEERS=${PEERS_DIR:-/work/shared/peers}
if [ ! -d "$PEERS" ]; then echo "no peer scripts at $PEERS (set PEERS_DIR)" >&2; exit 1; fi
if [ ! -w "$PEERS" ]; then # the scripts write logs, converted data and packings beside them
  mkdir -p "$ROOT/target/peers" && cp -rn "$PEERS/." "$ROOT/target/peers/" && chmod -R u+w "$ROOT/target/peers"
  PEERS="$ROOT/target/peers"
fi
export PEERS_DIR="$PEERS" # the YADE script finds its packings through it
(cd "$ROOT" && cargo build --release --quiet --bin triax) || exit 1
if [ "$SCENE" = hydrostone ]; then PACKAGES="yade"; else PACKAGES="lammps liggghts yade"; fi
for pkg in $PACKAGES; do
  bin=$pkg; [ "$pkg" = lammps ] && bin=lmp
  command -v "$bin" >/dev/null && continue
  echo "installing $pkg (Debian package)"
  if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo -n"; fi
  $SUDO apt-get install -y --no-install-recommends "$pkg" >/dev/null 2>&1 \
    || { $SUDO apt-get update -q >/dev/null 2>&1 && $SUDO apt-get install -y --no-install-recommends "$pkg" >/dev/null 2>&1; } \
    || echo "$pkg: could not be installed"
done
PACK="$PEERS/yade/packs/sand_$N.txt"
if [ ! -f "$PACK" ] && command -v yade >/dev/null; then
  echo "making the YADE packing of $N balls (untimed; kept in $PEERS/yade/packs)"
  (cd "$PEERS" && mkdir -p yade/logs && yade -n -x -j1 yade/triax.py prep "$N" > "yade/logs/prep_$N.log" 2>&1) \
    || echo "packing failed: see $PEERS/yade/logs/prep_$N.log"
fi
rate() { python3 -c 'import json,sys
for line in sys.stdin:
    line=line.strip()
    if line.startswith("{") and "particle_steps_per_s" in json.loads(line):
        print(json.loads(line)["particle_steps_per_s"]); break'; }
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
# About 2e7 particle-steps, at least 2000 steps: long enough to time at small N.
STEPS=$(( 20000000 / N )); [ "$STEPS" -lt 2000 ] && STEPS=2000
ours=$("$TRIAX" bench --scene "$SCENE" --particles "$N" --threads "$T" --steps "$STEPS" --json | rate)
if [ -z "$ours" ]; then echo "triax bench failed" >&2; exit 1; fi
printf '%-10s %12.3e particle-steps/s\n' triax "$ours"
run_peer() { # name binary script args...
  local name=$1 bin=$2; shift 2
  if ! command -v "$bin" >/dev/null; then echo "$name: not installed, skipped"; return; fi
  if [ ! -f "$PACK" ]; then echo "$name: no packing $PACK, skipped"; return; fi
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
