cd /work/main
echo "# $(date -u) commit $(git rev-parse --short HEAD) (working tree: engine unchanged)"
echo "## benches/scaling.sh sand 2000 15000 100000"
bash benches/scaling.sh sand 2000 15000 100000
echo "## raw JSON, sand 15000, 1 and 2 threads"
for t in 1 2; do ./target/release/triax bench --scene sand --particles 15000 --steps 2000 --threads $t --json; done
echo "## benches/peers.sh 2000 2 sand"
bash benches/peers.sh 2000 2 sand
echo "# $(date -u)"
