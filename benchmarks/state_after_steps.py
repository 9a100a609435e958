"""The state of a case after N steps, to compare two versions of the code (round-off, not speed).

    .venv/bin/python benchmarks/state_after_steps.py dump CASE --steps 100 --out A.npz [--set k=v ...]
    .venv/bin/python benchmarks/state_after_steps.py compare A.npz B.npz

``dump`` runs the case from t = 0 (outputs off) and saves every fluid and boundary array and
the grains' state, each fluid particle under its original id. ``compare`` prints, per array,
the largest absolute difference and the largest difference relative to the array's largest
magnitude.
"""

import argparse
import sys
import tempfile

import numpy as np


def dump(case, steps, out, sets):
    from sphidem.run import simulation

    c, source, scene, run_dir = simulation.prepare(case, sets, out=tempfile.mkdtemp() + "/run")
    c.output.vtk = False
    c.case.t_end = 1e9
    run = simulation.Run(c, source, scene, run_dir)
    run.run(max_steps=steps)
    arrays = {"steps": np.array(run.steps), "t": np.array(run.t)}
    f = run.fluid
    if f is not None:
        order = np.argsort(f.state.fluid_id)
        for name in ("fluid_x", "fluid_v", "fluid_rho", "fluid_id"):
            arrays[name] = getattr(f.state, name)[order]
        border = np.argsort(f.state.bound_id)
        arrays["bound_x"] = f.state.bound.x[border]
        arrays["bound_v"] = f.state.bound.v[border]
        arrays["bound_rho"] = f.state.bound_rho[border]
        arrays["bound_acc"] = f.state.bound_acc[border]
    if run.state is not None:
        for name in ("x", "q", "v", "omega"):
            if hasattr(run.state, name):
                arrays["grain_" + name] = np.asarray(getattr(run.state, name))
    np.savez(out, **arrays)
    print(f"{case}: {int(arrays['steps'])} steps to t = {float(arrays['t']):.6g} s -> {out}")


def compare(a, b):
    A, B = np.load(a), np.load(b)
    worst = 0.0
    for name in sorted(set(A.files) | set(B.files)):
        if name not in A.files or name not in B.files:
            print(f"{name:12s} only in {'A' if name in A.files else 'B'}")
            continue
        x, y = A[name], B[name]
        if x.shape != y.shape:
            print(f"{name:12s} shapes differ: {x.shape} vs {y.shape}")
            worst = np.inf
            continue
        d = float(np.max(np.abs(x.astype(float) - y.astype(float)))) if x.size else 0.0
        scale = float(np.max(np.abs(x))) if x.size else 0.0
        rel = d / scale if scale > 0 else d
        worst = max(worst, rel)
        print(f"{name:12s} max |A − B| = {d:.3e}   relative {rel:.2e}")
    print(f"largest relative difference {worst:.2e}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump")
    d.add_argument("case")
    d.add_argument("--steps", type=int, default=100)
    d.add_argument("--out", required=True)
    d.add_argument("--set", dest="sets", action="append", default=[])
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    args = ap.parse_args()
    if args.cmd == "dump":
        dump(args.case, args.steps, args.out, args.sets)
    else:
        compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
