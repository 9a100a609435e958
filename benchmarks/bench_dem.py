"""DEM speed on a settling pack of real CT grains: grain-steps and node-steps per second.

    .venv/bin/python benchmarks/bench_dem.py [--grains 216] [--steps 300] [--serial]

Builds the grain-pack case, lets it fall until contacts form, then times ``--steps`` steps.
"""

import argparse
import time

import numba

from sphidem.dem import DemSolver
from sphidem.run import simulation


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--grains", type=int, default=216)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--serial", action="store_true")
    args = ap.parse_args()
    case, source, scene, _ = simulation.prepare("grain-pack", [f"grain_lattice.0.count={args.grains}",
                                                               "dem.gravity=[0.0, 0.0, -400.0]"], out="/tmp/unused")
    solver = DemSolver(scene.model, parallel=not args.serial)
    state = scene.state
    for _ in range(15000):  # strong gravity: the pack lands and piles up
        solver.step(state)
    t = time.perf_counter()
    for _ in range(args.steps):
        solver.step(state)
    el = time.perf_counter() - t
    m = scene.model
    print(f"{m.n_grains} grains, {m.n_nodes} nodes, {solver.report.pairs} candidate pairs, "
          f"{solver.report.contact_nodes} nodes in contact; threads {1 if args.serial else numba.get_num_threads()}")
    print(f"{args.steps / el * m.n_grains:.3e} grain-steps/s, {args.steps / el * m.n_nodes:.3e} node-steps/s, "
          f"{el / args.steps * 1e3:.2f} ms/step")


if __name__ == "__main__":
    main()
