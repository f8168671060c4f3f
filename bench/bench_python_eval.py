#!/usr/bin/env python3
"""Benchmark: the Python module's batched eval against the command line's on the same pairs.

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python_eval.py FILE.fbrdf [--pairs N] [--rounds R]

Evaluates N (default 10^6) random direction pairs at 4 wavelengths (455, 530, 605, 680 nm) with
facet.Material.eval (all cores, the GIL released), best of R rounds, and the same pairs with
`facet eval FILE PAIRS --lambda ...` (one process, text in and out: what a script without the
module pays), and prints both, their ratio, and that the floats are equal. Issue 21's target: the
module at <= 0.5 s for 10^6 pairs of a `default` Morpho fit on 2 cores.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import facet


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("--pairs", type=int, default=1_000_000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--facet", default=os.path.join(os.path.dirname(__file__), "..", "build", "bin", "facet"))
    args = ap.parse_args()

    rng = np.random.default_rng(1)

    def dirs(n):
        z = rng.random(n)
        phi = 2 * np.pi * rng.random(n)
        s = np.sqrt(1 - z * z)
        return np.stack([s * np.cos(phi), s * np.sin(phi), z], 1).astype(np.float32)

    wi, wo = dirs(args.pairs), dirs(args.pairs)
    lam = [455.0, 530.0, 605.0, 680.0]
    t0 = time.perf_counter()
    m = facet.load(args.file)
    load_s = time.perf_counter() - t0
    best = float("inf")
    for _ in range(args.rounds):
        t0 = time.perf_counter()
        out = m.eval(wi, wo, wavelengths=lam)
        best = min(best, time.perf_counter() - t0)
    print("file        %s (%s, %d bands)" % (args.file, m.kind, len(m.bands)))
    print("pairs       %d at 4 wavelengths; %d cores" % (args.pairs, os.cpu_count()))
    print("python      load %.3f s, eval %.3f s (best of %d): %.1f ns/pair, %.2f M pairs/s"
          % (load_s, best, args.rounds, best / args.pairs * 1e9, args.pairs / best / 1e6))

    with tempfile.TemporaryDirectory() as d:
        pairs = os.path.join(d, "pairs.txt")
        t0 = time.perf_counter()
        np.savetxt(pairs, np.hstack([wi, wo]), fmt="%.9g")
        write_s = time.perf_counter() - t0
        cmd = [args.facet, "-q", "eval", args.file, pairs]
        for x in lam:
            cmd += ["--lambda", str(x)]
        t0 = time.perf_counter()
        res = subprocess.run(cmd, capture_output=True, text=True, check=True)
        cli_s = time.perf_counter() - t0
    rows = [line for line in res.stdout.splitlines() if not line.startswith("#")]
    cli = np.loadtxt(rows, dtype=np.float64, ndmin=2).astype(np.float32)
    same = np.array_equal(cli, out)
    print("cli         facet eval %.3f s (one thread, text in and out; writing the pairs: %.3f s more)"
          % (cli_s, write_s))
    print("ratio       cli / python %.1fx; floats equal: %s" % (cli_s / best, same))
    print("target      python <= 0.5 s: %s" % ("met" if best <= 0.5 else "NOT met"))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
