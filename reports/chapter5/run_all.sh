#!/usr/bin/env bash
# Regenerates the studies of reports/chapter5 (the shipped studies/, local backend, all
# cores): `reports/chapter5/run_all.sh layers rate ...` (no argument: every study). Each
# study's folder is its output; wall times are appended to run_all.log. TRIAX may name a
# triax binary to use instead of `cargo run --release`.
set -euo pipefail
cd "$(dirname "$0")/../.."
triax=${TRIAX:-"cargo run --release --quiet --"}
studies=("$@")
if [ ${#studies[@]} -eq 0 ]; then
  studies=(one_vs_half_inch layers boundary interface_friction roughness edge height rate thickness_hydrostone thickness_sand)
fi
for name in "${studies[@]}"; do
  start=$(date +%s)
  $triax study "studies/$name.toml" --out "reports/chapter5/$name" --quiet --resume
  echo "$name: $(( $(date +%s) - start )) s wall" >> reports/chapter5/run_all.log
done
