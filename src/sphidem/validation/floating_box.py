"""A flat box (100 × 100 × 50 mm) of 600 kg/m³ floats: its draft against Archimedes'
d = (ρs/ρf) h, its heave period between the periods without and with added mass."""

from __future__ import annotations

from .registry import ValidationCase, keep, run_dir
from .runs import simulate
from .table import Row

TOLERANCE = 0.02  # of h: 1 mm on a 30 mm draft, a tenth of the 10 mm spacing it is resolved with


def run(dp, out, runs, quick=False, threads=None):
    rd = run_dir(runs, dp, quick)
    # no shorter quick run: the draft is the centre of the heave's last period, which has to
    # have decayed for a 2 % reading (at 0.6 s it is −6 %)
    case, summary = simulate("floating-box", dp=dp, run_dir=rd, threads=threads)
    keep(rd, out, {"floating_box_draft.png": "floating-box.png"})
    ref = summary["reference"]
    e = ref["error_fraction_of_h"]
    rows = [Row("draft error / box height", e, 0.0, f"±{TOLERANCE:.0%}", abs(e) <= TOLERANCE)]
    if ref.get("heave_period_s") is not None:
        lo, hi, T = ref["heave_period_no_added_mass_s"], ref["heave_period_added_mass_s"], ref["heave_period_s"]
        rows.append(Row("heave period (s), between no added mass and rigid-lid added mass", T, f"{lo:.4g}-{hi:.4g}",
                        "band", bool(lo <= T <= hi)))
    return rows


CASE = ValidationCase(
    name="floating-box", folder="floating_box", what="flat box of 600 kg/m³ released at half its draft, mDBC, Verlet, 1 s",
    reference="Archimedes; heave period 2π√(d/g) to the added-mass period", dp=0.01, quick_dp=0.01,
    seconds=253, quick_seconds=253, run=run)
