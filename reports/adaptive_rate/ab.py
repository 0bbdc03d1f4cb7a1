#!/usr/bin/env python3
"""The adaptive loading rate, A/B: a scene at a constant rate and with each
`[loading.adaptive_rate]` variant, over packings and confining pressures; prints per variant
and pressure the paired mean differences against the constant rate (%, with standard
errors) of the peak deviator, E and nu (tangent at 50 % of the peak, and the auto-linear
window 45-70 %), and the ratio of the mean shearing steps.

Usage (from the repository root, after `cargo build --release`):
  python3 reports/adaptive_rate/ab.py SCENE.toml OUT_DIR SEEDS PSI [--fidelity P] VARIANT...
VARIANT is name:key=value,key=value (e.g. f2:fast_factor=2,resume_drop=0.05).
Runs go 2 at a time (WORKERS=N to change); TRIAX=PATH runs another binary; with
PACKINGS=DIR every run of seed S reads DIR/sS.txt where that file exists (a packing kept from
an earlier run, so its genesis is not repeated). A run whose folder already holds its scene
and a summary made by the same binary (its path, in binary.txt) is read, not run again.
Each seed's packing is generated once (by its constant-rate run at the first pressure) and
read back by every other run of that seed, so a scene run with --fidelity must already be at
that preset's resolution.
"""
import json, os, statistics as st, subprocess, sys, time
from concurrent.futures import ThreadPoolExecutor

TRIAX = os.path.abspath(os.environ.get("TRIAX", "target/release/triax"))
PACKINGS = os.environ.get("PACKINGS")


def scene(base, seed, psi, body, packing):
    text = base.replace("threads = 0", "threads = 1")
    text = "\n".join(
        f"seed = {seed}" + (f'\npacking = "{packing}"' if packing else "")
        if line.startswith("seed = ") else
        f'confining = "{psi} psi"' if line.startswith("confining = ") else line
        for line in text.splitlines())
    if body:
        text += "\n[loading.adaptive_rate]\n" + body.replace(",", "\n")
    return text + "\n"


def main():
    args = sys.argv[1:]
    fidelity = []
    if "--fidelity" in args:
        i = args.index("--fidelity")
        fidelity = ["--fidelity", args[i + 1]]
        del args[i:i + 2]
    path, out, seeds, pressures, *variants = args
    base = open(path).read()
    seeds = [int(s) for s in seeds.split(",")]
    pressures = pressures.split(",")
    modes = {"constant": ""}
    for v in variants:
        name, body = v.split(":", 1)
        modes[name] = ",".join(kv.replace("=", " = ") for kv in body.split(","))
    first = pressures[0]

    def run(job):
        name, seed, psi = job
        d = os.path.abspath(f"{out}/{name}_s{seed}_{psi}psi")
        os.makedirs(d, exist_ok=True)
        packing = None
        kept = PACKINGS and os.path.abspath(f"{PACKINGS}/s{seed}.txt")
        if kept and os.path.exists(kept):
            packing = kept
        elif (name, psi) != ("constant", first):
            packing = os.path.abspath(f"{out}/constant_s{seed}_{first}psi/o/packing.txt")
            while not os.path.exists(packing.replace("packing.txt", "summary.json")):
                time.sleep(5)
        text = scene(base, seed, psi, modes[name], packing)
        made_by = f"{d}/binary.txt"
        done = os.path.exists(f"{d}/o/summary.json") and os.path.exists(made_by)
        if done and open(f"{d}/scene.toml").read() == text and open(made_by).read() == TRIAX:
            return (name, seed, psi), result(d)
        open(f"{d}/scene.toml", "w").write(text)
        if os.path.exists(made_by):
            os.remove(made_by)
        r = subprocess.run([TRIAX, "simulate", f"{d}/scene.toml", "--out", f"{d}/o", "--quiet",
                            *fidelity], capture_output=True, text=True)
        if r.returncode:
            sys.exit(f"{d}: {r.stderr}")
        open(made_by, "w").write(TRIAX)
        return (name, seed, psi), result(d)

    def result(d):
        j = json.load(open(f"{d}/o/summary.json"))
        e = {m["method"]: m["value_pa"] for m in j["youngs_modulus"]}
        nu = {m["method"]: m["value"] for m in j["poisson_ratio"]}
        return dict(
            peak=j["peak"]["deviator_stress_pa"], E=e["tangent_50"], E_auto=e["linear_auto"],
            nu=nu["tangent_50"], nu_auto=nu["linear_auto"],
            shear_steps=j["steps"] - j["consolidation_steps"],
            run_s=j["wall_time_s"] - j["genesis"]["wall_time_s"],
            confinement=j["confining"]["mean_applied_pa"] / j["confining"]["target_pa"],
            warnings=[w for w in j["warnings"] if "adaptive_rate" in w])

    # Constant runs at the first pressure first: they make the packings.
    jobs = [("constant", s, first) for s in seeds]
    jobs += [(m, s, p) for m in modes for s in seeds for p in pressures
             if (m, p) != ("constant", first)]
    with ThreadPoolExecutor(int(os.environ.get("WORKERS", "2"))) as pool:
        res = dict(pool.map(run, jobs))
    json.dump({"/".join(map(str, k)): v for k, v in res.items()},
              open(f"{out}/results.json", "w"), indent=1)
    for name in modes:
        for psi in pressures:
            pairs = [(res[(name, s, psi)], res[("constant", s, psi)]) for s in seeds]

            def diff(key):
                d = [100 * (a[key] / b[key] - 1) for a, b in pairs]
                se = st.stdev(d) / len(d) ** 0.5 if len(d) > 1 else 0.0
                return f"{st.mean(d):+.2f} +- {se:.2f}"
            steps = st.mean(a["shear_steps"] for a, _ in pairs) / st.mean(
                b["shear_steps"] for _, b in pairs)
            warned = sum(len(a["warnings"]) for a, _ in pairs)
            print(f"{name:10s} {psi:>5s} psi: peak {diff('peak')}, E {diff('E')}, "
                  f"E auto {diff('E_auto')}, nu {diff('nu')}, nu auto {diff('nu_auto')}, "
                  f"confinement {diff('confinement')}, shear steps x{steps:.3f}, warnings {warned}")


main()
