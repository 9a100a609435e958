"""Every built-in case validates, builds and runs two steps (resolution overrides keep it fast)."""

import json

import pytest

from sphidem.case.loader import builtin_names
from sphidem.run import simulation

FAST = {
    "grain-pack": ["grain_lattice.0.count=20"],
    "sphere-entry": ["fluid.dp=0.008"],
    "cube-settle": ["fluid.dp=0.008"],
    "dam-break": ["fluid.dp=0.04"],
    # a short settling (the CT pack's full one is 72 500 DEM steps); the full settling is
    # tested on the cube pack in test_dam_break_grains.py
    "dam-break-grains": ["pack.settle_time=0.05"],
}


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_case_runs_two_steps(tmp_path, name):
    case, source, scene, run_dir = simulation.prepare(name, FAST.get(name, []), out=str(tmp_path / name))
    summary = simulation.start(case, source, scene, run_dir, max_steps=2)
    assert summary["status"] == "interrupted" and summary["steps"] == 2
    assert json.loads((run_dir / "summary.json").read_text())["steps"] == 2
    assert (run_dir / "case.toml").exists() and (run_dir / "log.txt").exists()
