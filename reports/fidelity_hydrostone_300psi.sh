#!/bin/sh
# Regenerates reports/fidelity_hydrostone_300psi.{csv,md,svg}: the fidelity ladder of the
# hydrostone scene at 300 psi (scenes/hydrostone_300psi.toml, Table 4.1/4.2), every axis,
# 2 packings, on 2 worker threads. About 25-40 minutes on 2 shared cores.
set -e
cd "$(dirname "$0")/.."
out=target/fidelity_hydrostone_300psi
cargo run --release -- fidelity scenes/hydrostone_300psi.toml --out "$out" --packings 2 --threads 2
for ext in csv md svg; do
    cp "$out/fidelity.$ext" "reports/fidelity_hydrostone_300psi.$ext"
done
