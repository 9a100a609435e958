"""Coupled SPH–iDEM speed: the sphere-entry case (or a pack case) at a fixed dp, and the
coupling's share.

    .venv/bin/python benchmarks/bench_coupled.py [--dp 0.006] [--steps 30]
    .venv/bin/python benchmarks/bench_coupled.py --case dam-break-grains --dp 0.0125 \
        --set 'pack.shape="cube"' --steps 20        # 18 grains (settled first, DEM only)

Times the coupled step, then the same fluid with the sphere's boundary particles held still
(the fluid alone at equal particle count); the difference is the coupling (loads, DEM
sub-steps, moving the boundary particles).
"""

import argparse
import time

from sphidem.run import simulation


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dp", type=float, default=0.006)
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--case", default="sphere-entry")
    ap.add_argument("--set", dest="sets", action="append", default=[])
    args = ap.parse_args()
    case, source, scene, run_dir = simulation.prepare(args.case, args.sets, dp=args.dp, out="/tmp/unused")
    run = simulation.Run(case, source, scene, "/tmp/bench-coupled")
    f = run.fluid
    for _ in range(3):
        run.coupled.step()
    t = time.perf_counter()
    for _ in range(args.steps):
        run.coupled.step()
    coupled = (time.perf_counter() - t) / args.steps
    # the fluid alone (its steps leave the grains where they are), same particles
    t = time.perf_counter()
    for _ in range(args.steps):
        f.step()
    fluid = (time.perf_counter() - t) / args.steps
    n = f.n_fluid
    grains = run.model.n_grains
    print(f"{args.case}, dp = {args.dp} m: {n} fluid, {f.n_bound} boundary ({run.coupled.n_grain_particles} on "
          f"{grains} grain{'s' if grains > 1 else ''}, {run.model.n_nodes} nodes)")
    print(f"coupled: {n / coupled:.3e} particle-steps/s; fluid alone: {n / fluid:.3e}; "
          f"coupling adds {(coupled / fluid - 1):.1%}")


if __name__ == "__main__":
    main()
