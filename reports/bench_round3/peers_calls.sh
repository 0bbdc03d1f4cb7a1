cd /work/main
date; echo "== peers 2000 1 sand"; bash benches/peers.sh 2000 1 sand
for n in 2000 15000; do for t in 1 2; do echo "== peers $n $t hydrostone"; bash benches/peers.sh $n $t hydrostone; done; done
date
