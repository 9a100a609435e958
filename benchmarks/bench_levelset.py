"""Level-set evaluation speed: transform + trilinear φ + analytic gradient, per node.

Prints node evaluations per second on one core and on all cores. Usage:

    .venv/bin/python benchmarks/bench_levelset.py [--nodes 4000000] [--repeat 7]
"""

import argparse
import os
import platform
import time

import numba
import numpy as np

from sphidem.grains import library
from sphidem.grains import levelset_kernels as lk


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--nodes", type=int, default=4_000_000)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    shape = library.ct_sample(label=5)[0].shape
    rng = np.random.default_rng(0)
    # node positions of another grain, in world coordinates around this grain
    pts = rng.uniform(-1, 1, (args.nodes, 3)) * shape.bounding_radius
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    shift = rng.normal(size=3) * 1e-4
    out_phi = np.empty(args.nodes)
    out_grad = np.empty((args.nodes, 3))
    inv = 1.0 / shape.phi_spacing
    print(f"grain: ct-sample label 5, level-set grid {shape.phi.shape}, {args.nodes} nodes per call")
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, numba {numba.__version__}")
    for threads in sorted({1, numba.config.NUMBA_NUM_THREADS}):
        numba.set_num_threads(threads)
        lk.eval_transformed(shape.phi, shape.phi_origin, inv, rot, shift, pts, out_phi, out_grad)
        best = np.inf
        for _ in range(args.repeat):
            t = time.perf_counter()
            lk.eval_transformed(shape.phi, shape.phi_origin, inv, rot, shift, pts, out_phi, out_grad)
            best = min(best, time.perf_counter() - t)
        rate = args.nodes / best
        print(f"threads={threads}: {rate:.3e} node evaluations/s ({rate / threads:.3e} per core-second)")


if __name__ == "__main__":
    main()
