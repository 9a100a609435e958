"""``sphidem validate``: the list of cases, the table it writes, judged here against the
tolerances again, and the reuse of finished cases."""

import csv

import pytest

from cli_helpers import run_cli
from sphidem.validation import CASES, validate
from sphidem.validation import table


def test_list_names_every_case_with_its_resolution_and_time(capsys):
    code, out, _ = run_cli(["validate", "--list"], capsys)
    assert code == 0
    lines = [ln for ln in out.splitlines() if ln.startswith("| ") and not ln.startswith("| case")]
    assert [ln.split(" | ")[0][2:] for ln in lines] == list(CASES)
    for c in CASES.values():
        assert c.seconds > 0 and c.quick_seconds > 0, c.name
        assert c.quick_seconds <= c.seconds, c.name


def test_unknown_case_is_a_clear_error(capsys):
    code, _, err = run_cli(["validate", "no-such-case", "--out", "/nonexistent/x"], capsys)
    assert code == 2
    assert "no-such-case" in err and "known:" in err and "hydrostatic" in err


def test_table_round_trip(tmp_path):
    rows = [table.Row("a", 0.0125, 0.0, "±2 %", True, case="x", dp=0.01, commit="abc", date="2026-12-21"),
            table.Row("b", 0.4, "0.3-0.5", "band", False, case="y"),
            table.Row("c", 2.5, 2.45, "—", None, case="z")]
    table.write(rows, tmp_path / "t.csv", tmp_path / "t.md")
    back = table.read(tmp_path / "t.csv")
    assert [(r.quantity, r.measured, r.reference, r.passed, r.dp) for r in back] == \
        [(r.quantity, r.measured, r.reference, r.passed, r.dp) for r in rows]
    md = (tmp_path / "t.md").read_text()
    assert "| pass |" in md and "| miss |" in md and "| — |" in md


def _band(text):
    lo, hi = text.split(" ")[0].split("-")
    return float(lo), float(hi)


@pytest.mark.slow
def test_quick_validation_of_hydrostatic_and_restitution_passes(tmp_path):
    """The quick preset of a fluid case and a DEM case: every row of validation.csv is within its
    case's tolerance (recomputed here from the measured values: 2 % of ρg(H − z) at mid-depth;
    the restitution asked, within each contact's tolerance), and a second call reads the finished
    cases back instead of rerunning them. (The coupled cases run the same machinery; the
    floating box's draft is tested in tests/test_coupling.py, its quick validation takes 4 min.)"""
    from sphidem.validation import restitution

    rows = validate(["hydrostatic", "dem-restitution"], out=tmp_path, quick=True, threads=1)
    with open(tmp_path / "validation.csv", newline="") as fh:
        written = list(csv.DictReader(fh))
    assert len(written) == len(rows) == 1 + len(restitution.TOLERANCE)
    by = {(r["case"], r["quantity"].split(",")[0]): r for r in written}
    hydro = by[("hydrostatic", "pressure at mid-depth / ρg(H − z) − 1")]
    assert abs(float(hydro["measured"])) <= 0.02 and hydro["pass"] == "pass" and float(hydro["dp"]) == 0.01
    for name, tol in restitution.TOLERANCE.items():
        r = next(r for r in written if r["case"] == "dem-restitution" and r["quantity"].startswith(name))
        assert float(r["measured"]) <= tol and r["pass"] == "pass", r
    for r in written:
        assert r["commit"] and r["date"]
    assert (tmp_path / "hydrostatic" / "hydrostatic.png").exists()
    assert (tmp_path / "dem_restitution" / "restitution.png").exists()
    stamps = {p: p.stat().st_mtime_ns for p in (tmp_path / "hydrostatic" / "hydrostatic.csv",
                                                  tmp_path / "dem_restitution" / "dem-restitution.csv")}
    again = validate(["dem-restitution", "hydrostatic"], out=tmp_path, quick=True)
    assert sorted(r.measured for r in again) == sorted(float(r["measured"]) for r in written)
    for p, stamp in stamps.items():
        assert p.stat().st_mtime_ns == stamp, p


def test_a_case_whose_run_fails_gets_a_failed_row_and_the_others_go_on(tmp_path, monkeypatch):
    """An unstable simulation is one 'miss' row naming it, not a traceback that loses the table."""
    import dataclasses

    import sphidem.validation as v
    from sphidem.validation.runs import CaseFailed

    def broken(dp, out, runs, quick=False, threads=None):
        raise CaseFailed("runs/x: unstable at t = 0.1 s: non-finite fluid state")

    monkeypatch.setitem(v.CASES, "broken", dataclasses.replace(v.CASES["levelset-accuracy"], name="broken",
                                                               folder="broken", run=broken))
    rows = validate(["broken", "levelset-accuracy"], out=tmp_path, quick=True)
    assert rows[0].passed is False and "unstable" in rows[0].quantity and rows[0].case == "broken"
    assert [r.passed for r in rows[1:]] == [True, True, True]
    assert "| broken |" in (tmp_path / "validation.md").read_text()
