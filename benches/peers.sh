#!/bin/bash
# Runs `triax bench` and the peer DEM codes on the equivalent scene one after the other, and
# prints each peer's particle-steps/s and the ratio triax / peer.
#   bash benches/peers.sh [N] [THREADS] [SCENE]     (default 15000 1 sand)
# SCENE sand: LAMMPS, LIGGGHTS and YADE on the unbonded sand; hydrostone: YADE's bonded
# (cohesive, moment law) scene, the only peer with a bonded-particle model.
# Peers are driven by their scripts in /work/shared/peers (see its README.md), run from a
# copy in target/peers (they write logs, converted data and packings beside them; PEERS_DIR
# names a folder to run in place instead). What they need is set up first, untimed: the
# Debian packages lammps, liggghts, yade and time are installed if missing (apt-get, as root
# or through sudo), and the YADE packing yade/packs/sand_N.txt that every peer starts from is
# made if missing (about 1 min for N = 2000, 25-45 min for 15000 on a 2-core host; kept
# for the next run). A peer that still cannot run is reported and skipped. triax keeps its own
# packing in target/bench_packings (`triax bench --packing`), made by genesis on the first run.
set -u
N=${1:-15000}; T=${2:-1}; SCENE=${3:-sand}
case $SCENE in sand|hydrostone) ;; *) echo "SCENE must be sand or hydrostone, not $SCENE" >&2; exit 2;; esac
for v in "$N" "$T"; do
  case $v in ''|*[!0-9]*) echo "N and THREADS must be whole numbers, not $N and $T" >&2; exit 2;; esac
done
N=$((10#$N)); T=$((10#$T))
if [ "$N" -lt 100 ] || [ "$T" -lt 1 ]; then echo "N must be at least 100 and THREADS at least 1" >&2; exit 2; fi
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
TRIAX="$ROOT/target/release/triax"
if [ -n "${PEERS_DIR:-}" ]; then
  PEERS=$(cd "$PEERS_DIR" && pwd) || { echo "no peer scripts at $PEERS_DIR" >&2; exit 1; }
else
  SOURCE=/work/shared/peers
  if [ ! -d "$SOURCE" ]; then echo "no peer scripts at $SOURCE (set PEERS_DIR)" >&2; exit 1; fi
  PEERS="$ROOT/target/peers"
  # -u: newer scripts replace older copies; packings made here stay.
  mkdir -p "$PEERS" && cp -ru "$SOURCE/." "$PEERS/" && chmod -R u+w "$PEERS" \
    || { echo "could not copy $SOURCE to $PEERS" >&2; exit 1; }
fi
export PEERS_DIR="$PEERS" # the YADE script finds its packings through it
(cd "$ROOT" && cargo build --release --quiet --bin triax) || exit 1
if [ "$SCENE" = hydrostone ]; then PACKAGES="time yade"; else PACKAGES="time lammps liggghts yade"; fi
if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo -n"; fi
apt_get() { $SUDO env DEBIAN_FRONTEND=noninteractive apt-get "$@" >/dev/null 2>&1; }
for pkg in $PACKAGES; do
  case $pkg in lammps) bin=lmp;; time) bin=/usr/bin/time;; *) bin=$pkg;; esac
  command -v "$bin" >/dev/null && continue
  echo "installing $pkg (Debian package)"
  apt_get install -y --no-install-recommends "$pkg" \
    || { apt_get update -q && apt_get install -y --no-install-recommends "$pkg"; } \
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
mkdir -p "$ROOT/target/bench_packings"
ours=$("$TRIAX" bench --scene "$SCENE" --particles "$N" --threads "$T" --steps "$STEPS" \
  --packing "$ROOT/target/bench_packings/${SCENE}_$N.txt" --json | rate)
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
