"""``sphidem validate``: run the validation cases and tabulate each measured quantity against
its reference and tolerance (DESIGN §7, shared/reference/README.md)."""

from __future__ import annotations

import csv
import json
import logging
from pathlib import Path

import numpy as np

from . import simulation
from .case_plots import reference

log = logging.getLogger("sphidem")

# name: (built-in case, --set overrides)
CASES = {
    "hydrostatic": ("hydrostatic", []),
    "floating-box": ("floating-box", []),
    "sphere-entry-860": ("sphere-entry", ["grains.0.density=860.0"]),
    "sphere-entry-1140": ("sphere-entry", ["grains.0.density=1140.0"]),
    "sphere-entry-2300": ("sphere-entry", ["grains.0.density=2300.0"]),
    "cube-settle": ("cube-settle", []),
    "dam-break": ("dam-break", []),
}
DEFAULT = ["hydrostatic", "floating-box", "sphere-entry-860", "sphere-entry-1140", "sphere-entry-2300", "cube-settle"]


def _rows(name, case, ref: dict):
    """(quantity, measured, reference, tolerance, pass) rows of one finished case."""
    rows = []
    if name == "hydrostatic":
        z = np.asarray(ref["z"])
        err = np.asarray(ref["relative_error"])
        k = int(np.argmin(abs(z - 0.5 * max(b.max[2] for b in case.fluid.blocks))))
        rows.append(("mid-depth pressure / ρg(H − z) − 1", err[k], 0.0, 0.02, abs(err[k]) <= 0.02))
    elif name == "floating-box":
        e = ref["error_fraction_of_h"]
        rows.append(("draft error / box height", e, 0.0, 0.02, abs(e) <= 0.02))
        if "heave_period_s" in ref:
            lo, hi, T = ref["heave_period_no_added_mass_s"], ref["heave_period_added_mass_s"], ref["heave_period_s"]
            rows.append(("heave period (s), between no added mass and rigid-lid added mass", T,
                         f"{lo:.4g}-{hi:.4g}", "band", bool(lo <= T <= hi)))
    elif name.startswith("sphere-entry"):
        summary = reference("sphere_water_entry_summary.csv")
        rho = ref["density"]
        for tq in (0.02, 0.05):
            key = f"depth_at_{tq}s"
            if key not in ref:
                continue
            band = summary[f"z_at_{tq}s"][summary["rho_s"] == rho]
            lo, hi = float(np.nanmin(band)), float(np.nanmax(band))
            rows.append((f"depth at {tq} s (m), model band C_d 0.2-0.5", ref[key], f"{lo:.4g}-{hi:.4g}", "band",
                         lo <= ref[key] <= hi))
    elif name == "cube-settle" and "rms_fraction_of_travel" in ref:
        rows.append(("RMS displacement error / travel", ref["rms_fraction_of_travel"], 0.0, 0.1,
                     ref["rms_fraction_of_travel"] <= 0.1))
    return rows


def validate(names, dp=None, out: Path = Path("runs/validate")) -> list:
    out = Path(out)
    table = []
    for name in names or DEFAULT:
        if name not in CASES:
            from ..errors import InputError

            raise InputError(name, f"not a validation case; known: {', '.join(CASES)}")
        builtin, sets = CASES[name]
        run_dir = out / name
        case, source, scene, run_dir = simulation.prepare(builtin, sets, dp=dp, out=str(run_dir))
        if (run_dir / "summary.json").exists():
            summary = json.loads((run_dir / "summary.json").read_text())
            log.info("%s: reusing the finished run in %s", name, run_dir)
        else:
            log.info("%s: running in %s", name, run_dir)
            summary = simulation.start(case, source, scene, run_dir)
        ref = summary.get("reference", {})
        for row in _rows(name, case, ref):
            table.append((name, case.fluid.dp if case.fluid else None, *row))
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "validation.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "dp", "quantity", "measured", "reference", "tolerance", "pass"])
        w.writerows(table)
    with open(out / "validation.md", "w") as fh:
        fh.write("| case | dp (m) | quantity | measured | reference | tolerance | pass |\n|---|---|---|---|---|---|---|\n")
        for r in table:
            fh.write("| " + " | ".join(f"{x:.4g}" if isinstance(x, float) else str(x) for x in r[:-1])
                     + f" | {'yes' if r[-1] else 'NO'} |\n")
    return table
