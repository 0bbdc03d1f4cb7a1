#!/bin/sh
# Regenerates reports/fidelity_hydrostone_300psi.{csv,md,svg}: the fidelity ladder of the
# hydrostone scene at 300 psi (scenes/hydrostone_300psi.toml, Table 4.1/4.2), every axis,
# 2 packings, on 2 worker threads. 19 minutes on 2 shared cores at a load of 5-8.
set -e
cd "$(dirname "$0")/.."
out=target/fidelity_hydrostone_300psi
cargo run --release -- fidelity scenes/hydrostone_300psi.toml --out "$out" --packings 2 --threads 2
for ext in csv md svg; do
    cp "$out/fidelity.$ext" "reports/fidelity_hydrostone_300psi.$ext"
done
# The hand-written reading of the numbers (rate criterion, reference, front) follows the table.
cat reports/fidelity_hydrostone_300psi.notes.md >> reports/fidelity_hydrostone_300psi.md
