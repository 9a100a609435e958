"""Benchmark: 3D Lobovsky dam break with ≥ 100 000 fluid particles, h = 2 dp.

Prints fluid particle-steps per second (one step = one full symplectic step: two interactions)
on 1 and 2 threads, each in its own process (NUMBA_NUM_THREADS is read at numba import), and
the time split between the parts of a step.

    .venv/bin/python benchmarks/bench_sph_dambreak.py [--dp 0.006] [--steps 10] [--threads 1 2]
    python benchmarks/bench_sph_dambreak.py --backend cuda [--dp 0.003] [--steps 50] [--precision mixed]

With ``--backend cuda`` the step runs on the GPU (one process; the split is not measured there:
the kernels run asynchronously, and only the whole step is timed, the device synchronised at its
end). One symplectic step evaluates the forces twice: interactions/s (DualSPHysics' unit of
speed, one particle's force evaluation) are twice the particle-steps/s. ``--precision mixed``:
float32 pair arithmetic (``run.precision``). ``--integrator verlet``: the Verlet step
(``sph.integrator``), one interaction a step, so interactions/s equal particle-steps/s.
"""

import argparse
import json
import os
import subprocess
import sys
import time


def worker(dp, steps, warmup, boundary, backend="cpu", precision="float64", integrator="symplectic"):
    import numpy as np

    from sphidem.sph import dam_break_case
    from sphidem.sph.neighbours import build_cell_list

    case = dam_break_case(dp, boundary=boundary, backend=backend, precision=precision, integrator=integrator)
    s = case.system
    for _ in range(warmup):
        s.step()
    if backend == "cuda":
        from numba import cuda

        cuda.synchronize()
        t0 = time.perf_counter()
        for _ in range(steps):
            s.step()
        cuda.synchronize()
        wall = time.perf_counter() - t0
        name = getattr(cuda.get_current_device(), "name", "simulator")
        print(json.dumps({"threads": 0, "backend": "cuda",
                          "device": name.decode() if isinstance(name, bytes) else str(name),
                          "n_fluid": s.n_fluid, "n_boundary": s.n_bound, "steps": steps, "wall_s": wall,
                          "particle_steps_per_s": s.n_fluid * steps / wall, "split_s": {}, "boundary": boundary,
                          "dp": dp, "precision": precision, "integrator": integrator,
                          "max_v": float(np.abs(s.state.fluid_v).max())}))
        return
    # where the time goes: wrap the parts of one force evaluation
    timers = {"cell_lists": 0.0, "mdbc": 0.0, "pressure": 0.0, "fluid_pass": 0.0,
              "boundary_pass": 0.0}

    def timed(name, fn):
        def wrapper(*a, **k):
            t0 = time.perf_counter()
            r = fn(*a, **k)
            timers[name] += time.perf_counter() - t0
            return r
        return wrapper

    import sphidem.backends.cpu.fluid as cpu_fluid
    cpu_fluid.build_cell_list = timed("cell_lists", build_cell_list)
    b = s.backend
    b._mdbc = timed("mdbc", b._mdbc)
    b._pressure = timed("pressure", b._pressure)
    b._fluid_pass = timed("fluid_pass", b._fluid_pass)
    b._bpass = timed("boundary_pass", b._bpass)
    t0 = time.perf_counter()
    for _ in range(steps):
        s.step()
    wall = time.perf_counter() - t0
    timers["other (updates, dt, resort, NaN check)"] = wall - sum(timers.values())
    import numba
    print(json.dumps({"threads": numba.get_num_threads(), "n_fluid": s.n_fluid,
                      "n_boundary": s.n_bound, "steps": steps, "wall_s": wall,
                      "particle_steps_per_s": s.n_fluid * steps / wall,
                      "split_s": timers, "boundary": boundary, "dp": dp, "precision": precision,
                      "integrator": integrator, "max_v": float(np.abs(s.state.fluid_v).max())}))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--dp", type=float, default=0.006)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--boundary", default="dbc")
    ap.add_argument("--backend", default="cpu", choices=("cpu", "cuda"))
    ap.add_argument("--precision", default="float64", choices=("float64", "mixed"))
    ap.add_argument("--integrator", default="symplectic", choices=("symplectic", "verlet"))
    ap.add_argument("--worker", action="store_true")
    a = ap.parse_args()
    if a.worker:
        worker(a.dp, a.steps, a.warmup, a.boundary, a.backend, a.precision, a.integrator)
        return
    for nt in (a.threads if a.backend == "cpu" else [0]):
        env = dict(os.environ, NUMBA_NUM_THREADS=str(nt)) if nt else dict(os.environ)
        out = subprocess.run([sys.executable, __file__, "--worker", "--dp", str(a.dp),
                              "--steps", str(a.steps), "--warmup", str(a.warmup),
                              "--boundary", a.boundary, "--backend", a.backend, "--precision", a.precision,
                               "--integrator", a.integrator],
                             env=env, capture_output=True, text=True, check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        where = f"GPU {r['device']}" if a.backend == "cuda" else f"threads={r['threads']}"
        per_step = 1 if r["integrator"] == "verlet" else 2
        print(f"{where} boundary={r['boundary']} precision={r['precision']} integrator={r['integrator']} "
              f"dp={r['dp']} fluid={r['n_fluid']} boundary_particles={r['n_boundary']} steps={r['steps']} "
              f"wall={r['wall_s']:.2f}s particle-steps/s={r['particle_steps_per_s']:.3e} "
              f"interactions/s={per_step * r['particle_steps_per_s']:.3e}")
        for k, v in r["split_s"].items():
            print(f"    {k:40s} {v:8.3f} s  {100 * v / r['wall_s']:5.1f} %")


if __name__ == "__main__":
    main()
