"""Lobovsky et al. (2014) dam break (H = 0.3 m): run (resumably) and keep the probe time series.

    NUMBA_NUM_THREADS=1 .venv/bin/python docs/validation/lobovsky/run_lobovsky.py --dp 0.01 --boundary dbc

The run goes through `sphidem run` (guards, checkpoints, fluid exclusion) into
runs/lobovsky-<boundary>-<dp>mm; run the same command again to resume an interrupted run
(bitwise; ``--parallel`` resumes on the threaded kernels, with the same results). The wall
pressure probes sit half a spacing inside the fluid, at x = 1.61 − dp/2.
When the run has finished, writes docs/validation/lobovsky/lobovsky_<boundary>_dp<mm>mm_probes.csv
(t, p_sensor1-4 Pa, level_H1-H4 m) and ..._summary.json, and copies the run's leaks.csv to
docs/validation/leaks/after/dam-break_<boundary>_<mm>mm.csv.
"""

import argparse
import json
import shutil
from pathlib import Path

from sphidem.run import simulation

HERE = Path(__file__).parent
SENSOR_Z = (0.003, 0.015, 0.03, 0.08)  # m, Lobovsky et al. 2014, H = 300 mm
TANK_X, MID_Y = 1.61, 0.075


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dp", type=float, default=0.01)
    ap.add_argument("--boundary", default="dbc", choices=("dbc", "mdbc"))
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--probe-dt", type=float, default=0.002)
    ap.add_argument("--out", default=None)
    ap.add_argument("--parallel", action="store_true",
                    help="threaded kernels (NUMBA_NUM_THREADS); same results as the serial default, bitwise")
    a = ap.parse_args()
    tag = f"lobovsky_{a.boundary}_dp{a.dp * 1000:g}mm"
    run_dir = Path(a.out or f"runs/lobovsky-{a.boundary}-{a.dp * 1000:g}mm")
    done = run_dir / "summary.json"
    if done.exists() and json.loads(done.read_text())["status"] == "completed":
        summary = json.loads(done.read_text())
    elif (run_dir / "checkpoint.npz").exists():
        summary = simulation.resume(run_dir, parallel=a.parallel)
    else:
        x = TANK_X - 0.5 * a.dp
        sensors = ", ".join(f'{{ name = "sensor{i + 1}", point = [{x:.6g}, {MID_Y}, {z}] }}'
                            for i, z in enumerate(SENSOR_Z))
        sets = [f'sph.boundary="{a.boundary}"', f"probes.pressure=[{sensors}]", f"probes.every={a.probe_dt}",
                "output.vtk_times=[0.0, 0.25, 0.5, 0.75, 1.0]", "run.parallel=false", "output.leaks=true"]
        case, source, scene, run_dir = simulation.prepare("dam-break", sets, dp=a.dp, t_end=a.t_end,
                                                          out=str(run_dir), parallel=False)
        summary = simulation.start(case, source, scene, run_dir, parallel=False)
    print(json.dumps({k: summary.get(k) for k in ("status", "final_time", "steps", "wall_time_s", "particles",
                                                   "particle_steps_per_second", "fluid_excluded")}))
    if summary["status"] != "completed":
        raise SystemExit(f"{run_dir}: {summary['status']}: {summary.get('message', '')}")
    shutil.copy(run_dir / "probes.csv", HERE / f"{tag}_probes.csv")
    if (run_dir / "leaks.csv").exists():
        shutil.copy(run_dir / "leaks.csv", HERE.parent / "leaks" / "after" / f"dam-break_{a.boundary}_{a.dp * 1000:g}mm.csv")
    (HERE / f"{tag}_summary.json").write_text(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
