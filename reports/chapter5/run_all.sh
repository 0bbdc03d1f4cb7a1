#!/usr/bin/env bash
# Regenerates every study of reports/chapter5 (the shipped studies/ on the local backend,
# both cores). Each study's folder is its output; timings go to run_all.log.
set -euo pipefail
cd "$(dirname "$0")/../.."
for study in "$@"; do
  name=$(basename "$study" .toml)
  start=$(date +%s)
  cargo run --release --quiet -- study "studies/$name.toml" --out "reports/chapter5/$name" --quiet --resume
  echo "$name: $(( $(date +%s) - start )) s wall" >> reports/chapter5/run_all.log
done
