"""DEM speed on a settling pack of real CT grains: grain-steps and node-steps per second.

    .venv/bin/python benchmarks/bench_dem.py [--grains 216] [--steps 300] [--serial]
    python benchmarks/bench_dem.py --backend cuda [--grains 18] [--steps 500]

Builds the grain-pack case, lets it fall until contacts form (on the CPU), then times ``--steps``
steps; with ``--backend cuda`` on the device, as one advance of that many sub-steps (the
coupling's unit: the poses cross once, the springs stay on the device).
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
    ap.add_argument("--backend", default="cpu", choices=("cpu", "cuda"))
    args = ap.parse_args()
    case, source, scene, _ = simulation.prepare("grain-pack", [f"grain_lattice.0.count={args.grains}",
                                                               "dem.gravity=[0.0, 0.0, -400.0]"], out="/tmp/unused")
    solver = DemSolver(scene.model, parallel=not args.serial)
    state = scene.state
    for _ in range(15000):  # strong gravity: the pack lands and piles up
        solver.step(state)
    where = f"threads {1 if args.serial else numba.get_num_threads()}"
    if args.backend == "cuda":
        from numba import cuda

        from sphidem.backends.cuda.dem import CudaDemSolver, CudaDemState

        solver, state = CudaDemSolver(scene.model), CudaDemState.of(state)
        solver.advance(state, solver.dt, 2)  # compiles the kernels
        cuda.synchronize()
        t = time.perf_counter()
        solver.advance(state, solver.dt, args.steps)  # ends with the poses' copy back: synchronised
        el = time.perf_counter() - t
        name = getattr(cuda.get_current_device(), "name", "simulator")
        where = f"GPU {name.decode() if isinstance(name, bytes) else name}, {solver.retries} advances redone"
    else:
        t = time.perf_counter()
        for _ in range(args.steps):
            solver.step(state)
        el = time.perf_counter() - t
    m = scene.model
    print(f"{m.n_grains} grains, {m.n_nodes} nodes, {solver.report.pairs} candidate pairs, "
          f"{solver.report.contact_nodes} nodes in contact; {where}")
    print(f"{args.steps / el * m.n_grains:.3e} grain-steps/s, {args.steps / el * m.n_nodes:.3e} node-steps/s, "
          f"{el / args.steps * 1e3:.2f} ms/step")


if __name__ == "__main__":
    main()
