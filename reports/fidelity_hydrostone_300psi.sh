#!/bin/sh
# Regenerates reports/fidelity_hydrostone_300psi.{csv,md,svg}: the fidelity ladder of the
# hydrostone scene at 300 psi (scenes/hydrostone_300psi.toml, Table 4.1/4.2), every axis,
# 2 packings, on 2 worker threads. 28 minutes on 2 quiet cores (the four 15102-ball runs at
# 2.5/s and 1.25/s take most of it).
set -e
cd "$(dirname "$0")/.."
out=target/fidelity_hydrostone_300psi
cargo run --release -- fidelity scenes/hydrostone_300psi.toml --out "$out" --packings 2 --threads 2
for ext in csv md svg; do
    cp "$out/fidelity.$ext" "reports/fidelity_hydrostone_300psi.$ext"
done
# The hand-written reading of the numbers (rate criterion, reference, front) follows the table.
cat reports/fidelity_hydrostone_300psi.notes.md >> reports/fidelity_hydrostone_300psi.md
