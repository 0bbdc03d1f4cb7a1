#!/bin/bash
# The whole side-by-side table of docs/bench.md, one run after the other: benches/peers.sh
# for every row with peers (sand and hydrostone, 2000 and 15000 balls, 1 and 2 threads; it
# sets up missing peers and packings first, untimed), then benches/scaling.sh for each scene
# at 2000, 15000 and 100000 (no peer has a packing of 100000).
#   bash benches/side_by_side.sh > side_by_side.log 2>&1
cd "$(dirname "$0")/.."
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
