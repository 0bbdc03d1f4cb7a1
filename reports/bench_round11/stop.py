#!/usr/bin/env python3
"""The main job's answer (`reports/calibration_hydrostone/calibrated.toml`) over its 7 packings
at its 4 pressures, each test stopped 10 % and 5 % below its peak (0.1 % strain past it both
times), at the balanced preset on one thread each, two runs at a time; prints the shearing
steps of each stop, their ratio, and whether the peak, E and nu (linear_auto) are the same to
the bit.

Usage (from the repository root, after `cargo build --release`):
  python3 reports/bench_round11/stop.py OUT
"""
import json, os, re, subprocess, sys
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.abspath(__file__)) + "/../.."
BASE = open(f"{ROOT}/reports/calibration_hydrostone/calibrated.toml").read()
TRIAX = os.path.abspath(f"{ROOT}/target/release/triax")


def run(out, seed, psi, drop):
    d = f"{out}/s{seed}_{psi}psi_drop{drop}"
    os.makedirs(d, exist_ok=True)
    t = BASE.replace("threads = 0", "threads = 1")
    t = re.sub(r"\nseed = .*", f"\nseed = {seed}", t)
    t = re.sub(r"confining = .*", f'confining = "{psi} psi"', t)
    t = re.sub(r"post_peak_drop = .*", f"post_peak_drop = {drop}", t)
    open(f"{d}/scene.toml", "w").write(t)
    subprocess.run([TRIAX, "simulate", f"{d}/scene.toml", "--out", f"{d}/o", "--quiet",
                    "--fidelity", "balanced"], check=True, capture_output=True)
    s = json.load(open(f"{d}/o/summary.json"))
    e = {m["method"]: m["value_pa"] for m in s["youngs_modulus"]}
    nu = {m["method"]: m["value"] for m in s["poisson_ratio"]}
    return (s["steps"] - s["consolidation_steps"],
            (s["peak"]["deviator_stress_pa"], e["linear_auto"], nu["linear_auto"]))


def main():
    out = os.path.abspath(sys.argv[1])
    jobs = [(s, p, d) for s in range(1, 8) for p in (300, 500, 700, 1000) for d in (0.1, 0.05)]
    with ThreadPoolExecutor(2) as pool:
        res = dict(zip(jobs, pool.map(lambda j: run(out, *j), jobs)))
    for p in (300, 500, 700, 1000):
        old = sum(res[(s, p, 0.1)][0] for s in range(1, 8))
        new = sum(res[(s, p, 0.05)][0] for s in range(1, 8))
        same = all(res[(s, p, 0.1)][1] == res[(s, p, 0.05)][1] for s in range(1, 8))
        print(f"{p:5d} psi: shearing steps {old} -> {new} (x{new / old:.3f}); "
              f"peak, E and nu the same to the bit: {same}")
    old = sum(v[0] for k, v in res.items() if k[2] == 0.1)
    new = sum(v[0] for k, v in res.items() if k[2] == 0.05)
    print(f"all: {old} -> {new} shearing steps (x{new / old:.3f})")


main()
