# Round 4 (12 Dec 2026): the side-by-side table of docs/bench.md, one run after the other.
# The peers' folder is a writable copy of /work/shared/peers (read-only in this session, and
# without its YADE packings, which were made again: yade -n -x -j1 yade/triax.py prep 2000|15000).
cd /work/main
export PEERS_DIR=/work/peers_rw
echo "# $(date -u) commit $(git rev-parse --short HEAD)"
for scene in sand hydrostone; do
  for n in 2000 15000; do
    for t in 1 2; do
      echo "== benches/peers.sh $n $t $scene"
      bash benches/peers.sh $n $t $scene
    done
  done
done
for scene in sand hydrostone; do
  echo "== benches/scaling.sh $scene 2000 15000 100000"
  bash benches/scaling.sh $scene 2000 15000 100000
done
echo "# $(date -u)"
