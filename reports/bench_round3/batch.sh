cd /work/main
date; echo "== scaling sand"; bash benches/scaling.sh sand
echo "== base binary (no serial threshold), 2 threads"
for n in 2000 3000 4000 6000; do for t in 1 2; do /tmp/triax_base bench --scene sand --particles $n --steps $((20000000/n)) --threads $t --json; done; done
date; echo "== scaling hydrostone"; bash benches/scaling.sh hydrostone 2000 15000 100000
date; echo "== peers 15000 1"; bash benches/peers.sh 15000 1
echo "== peers 15000 2"; bash benches/peers.sh 15000 2
echo "== peers 2000 2"; bash benches/peers.sh 2000 2
date
