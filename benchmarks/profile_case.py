"""Where a step's time goes in a case: fluid pass, boundary pass, mDBC, cell lists, DEM
sub-steps, grain particles, guards, outputs and the Python around them, per step.

    .venv/bin/python benchmarks/profile_case.py demo [--steps 200] [--threads 1 2] [--set k=v ...]

Each thread count runs in its own process (the thread count is fixed when numba starts). The
case runs ``--warmup`` steps first (compilation, the dam's first motion), then ``--steps`` steps
are timed with every part wrapped by a timer; VTK output is off, the tables and probes stay on
their schedules. Prints fluid particle-steps per second and the split in ms per step.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time


def worker(case, steps, warmup, sets):
    import numba

    import sphidem.backends.cpu.fluid as cpu_fluid
    import sphidem.sph.integrator as integrator
    from sphidem.run import simulation

    timers = {}

    def wrap(owner, name, label):
        fn = getattr(owner, name)

        def timed(*a, **k):
            t0 = time.perf_counter()
            r = fn(*a, **k)
            timers[label] = timers.get(label, 0.0) + time.perf_counter() - t0
            return r
        setattr(owner, name, timed)

    c, source, scene, run_dir = simulation.prepare(case, sets, out=tempfile.mkdtemp() + "/run")
    c.output.vtk = False
    run = simulation.Run(c, source, scene, run_dir)
    run.run(max_steps=warmup)
    f = run.fluid
    if f is not None:
        wrap(cpu_fluid, "build_cell_list", "cell lists")
        wrap(cpu_fluid, "pack_columns", "pack columns")
        for attr, label in (("_pressure", "pressure"), ("_mdbc", "mDBC"), ("_fluid_pass", "fluid pass"),
                            ("_bpass", "boundary pass")):
            wrap(f.backend, attr, label)
        wrap(f, "body_loads", "fluid load on grains")
        wrap(integrator, "time_step", "time step")
        wrap(f, "check_finite", "NaN check")
    if run.coupled is not None:
        wrap(run.coupled, "place_particles", "grain particles")
    if run.solver is not None:
        wrap(run.solver, "step", "DEM sub-steps")
    wrap(run, "_guard", "guards")
    wrap(run, "_write_snapshot", "outputs")
    wrap(run, "_probe", "probes")
    c.case.t_end = 1e9
    n0 = run.steps
    t0 = time.perf_counter()
    run.run(max_steps=steps)
    wall = time.perf_counter() - t0
    n = run.steps - n0
    work = f.n_fluid if f is not None else run.model.n_grains
    timers["rest (Python)"] = wall - sum(timers.values())
    print(json.dumps({"case": case, "threads": numba.get_num_threads(), "layer": numba.threading_layer(),
                      "fluid": f.n_fluid if f else 0, "boundary": f.n_bound if f else 0, "steps": n,
                      "wall_s": wall, "ms_per_step": 1e3 * wall / n, "work_steps_per_s": work * n / wall,
                      "split_ms": {k: 1e3 * v / n for k, v in timers.items()}}))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--set", dest="sets", action="append", default=[])
    ap.add_argument("--worker", action="store_true")
    a = ap.parse_args()
    if a.worker:
        worker(a.case, a.steps, a.warmup, a.sets)
        return
    for nt in a.threads:
        env = dict(os.environ, SPHIDEM_THREADS=str(nt))
        cmd = [sys.executable, __file__, a.case, "--worker", "--steps", str(a.steps), "--warmup", str(a.warmup)]
        cmd += [x for s in a.sets for x in ("--set", s)]
        out = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if out.returncode:
            sys.exit(out.stderr)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        unit = "particle-steps/s" if r["fluid"] else "grain-steps/s"
        print(f"{r['case']}: threads={r['threads']} ({r['layer']}) fluid={r['fluid']} boundary={r['boundary']} "
              f"steps={r['steps']} {r['ms_per_step']:.2f} ms/step {r['work_steps_per_s']:.3e} {unit}")
        for k, v in sorted(r["split_ms"].items(), key=lambda kv: -kv[1]):
            print(f"    {k:22s} {v:8.3f} ms/step {100 * v / r['ms_per_step']:5.1f} %")


if __name__ == "__main__":
    main()
