#!/usr/bin/env bash
# Sampled mutation testing of the physics and analysis modules with cargo-mutants: every
# 20th (brittleness) or 40th (the others) mutant of each module, round robin over the file
# order, each against the integration (and unit) tests that cover the module, in release.
# A full run of these modules is about 1100 mutants at 2-4 min each on 2 cores (build
# dominated), so the scores here are estimates from the sample; pass SHARD=0/1 for all.
# Run from the repository root in a scratch copy (the mutants are applied in place):
#   git worktree add ../mut HEAD && cp -a target ../mut/ && (cd ../mut && bash reports/mutants/run.sh)
set -euo pipefail
command -v cargo-mutants >/dev/null || cargo install cargo-mutants --locked
out=${OUT:-mutants}
run() {
  local name=$1 glob=$2 shard=$3
  shift 3
  cargo mutants --in-place --profile release --no-shuffle --sharding round-robin \
    --shard "${SHARD:-$shard}" -f "$glob" -o "$out/$name" --baseline skip \
    --timeout 300 --build-timeout 900 -- "$@" || true
}
run law 'src/dem/law/*.rs' 0/20 --test lib -- dem:: extremes::
run bond 'src/dem/bond/*.rs' 0/40 --test lib -- dem:: extremes::
run brittleness src/analysis/brittleness.rs 0/20 --lib --test lib -- analysis:: report::
run envelope src/analysis/envelope.rs 0/40 --lib --test lib -- analysis:: report::
run boundary 'src/scene/triaxial/boundary/*.rs' 0/40 --lib --test lib -- scene::triaxial triaxial:: extremes::triaxial
