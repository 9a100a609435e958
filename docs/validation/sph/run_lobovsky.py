"""Lobovsky et al. (2014) dam break (H = 0.3 m): run and keep the probe time series.

    NUMBA_NUM_THREADS=1 .venv/bin/python docs/validation/sph/run_lobovsky.py --dp 0.015 --boundary dbc

Writes docs/validation/sph/lobovsky_<boundary>_dp<mm>mm_probes.csv (t, sensor1-4 Pa, H1-H4 m)
and ..._summary.json; the run directory (VTK) goes to a temporary folder.
"""

import argparse
import json
import os
import shutil
import tempfile

from sphidem.sph import run_fluid_case

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dp", type=float, default=0.015)
    ap.add_argument("--boundary", default="dbc")
    ap.add_argument("--t-end", type=float, default=1.25)
    ap.add_argument("--probe-dt", type=float, default=0.002)
    a = ap.parse_args()
    tag = f"lobovsky_{a.boundary}_dp{a.dp * 1000:g}mm"
    out = tempfile.mkdtemp(prefix=tag)
    run_fluid_case("dam-break", a.dp, a.t_end, out, probe_dt=a.probe_dt, boundary=a.boundary)
    shutil.copy(os.path.join(out, "probes.csv"), os.path.join(HERE, f"{tag}_probes.csv"))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(HERE, f"{tag}_summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    shutil.rmtree(out)
    print(json.dumps({k: summary[k] for k in ("steps", "n_fluid", "n_boundary", "wall_time_s",
                                              "particle_steps_per_s")}))


if __name__ == "__main__":
    main()
