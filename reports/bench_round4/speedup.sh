# 2-thread speed-up at 15000 balls, triax and LAMMPS interleaved, so that each pair of triax
# runs has LAMMPS's own speed-up of the same minutes beside it (the machine's 2-thread noise).
#   bash speedup.sh [REPS]
cd /work/main
REPS=${1:-4}
T=./target/release/triax
cargo build --release --quiet --bin triax
rate() { python3 -c 'import json,sys
for l in sys.stdin:
    if l.startswith("{"): print(json.loads(l)["particle_steps_per_s"]/1e6); break'; }
echo "# $(date -u) commit $(git rev-parse --short HEAD); M particle-steps/s"
echo "rep scene 1t 2t speed-up | lammps 1 2 speed-up"
for r in $(seq "$REPS"); do
  for scene in sand hydrostone; do
    a=$($T bench --scene $scene --particles 15000 --steps 1500 --threads 1 --json | rate)
    b=$($T bench --scene $scene --particles 15000 --steps 1500 --threads 2 --json | rate)
    if [ $scene = sand ]; then
      l1=$(QUIET=0 bash /work/peers_rw/lammps/run_bench.sh 15000 1 | rate)
      l2=$(QUIET=0 bash /work/peers_rw/lammps/run_bench.sh 15000 2 | rate)
      lam=$(python3 -c "print(f'{$l1:.2f} {$l2:.2f} {$l2/$l1:.2f}')")
    else lam="-"; fi
    python3 -c "print(f'$r $scene {$a:.2f} {$b:.2f} {$b/$a:.2f} | $lam')"
  done
done
echo "# $(date -u)"
