"""The resolution series of the dam-break-shapes study and its runs on a Dask cluster.

The headline quantities are checked on run tables written here from closed-form motions, so
each value is known exactly (to the interpolation, which is exact for the linear and
piecewise-linear signals used); the verdict on numbers chosen either side of the 10 % bound.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from sphidem.study.resolution_series import TOLERANCE, grain_radius_mm, headline, load_series, series_table, verdict, write_series

COARSE = ["pack.settle_time=0.03", "output.every=0.002", "probes.every=0.002", "case.t_end=0.004"]


def _write(path, header, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def _fake_run(run_dir, speed=0.25, t_end=1.3, n=3):
    """Grains moving at ``speed`` in x from t = 0.2 s (the top one also rising 10 mm/s),
    fluid kinetic energy a triangle peaking at 20 J at t = 0.4 s, upstream water draining from
    36 L at 10 L/s."""
    run_dir.mkdir(parents=True)
    t = np.round(np.arange(0.0, t_end + 1e-9, 0.01), 10)
    rows = []
    for ti in t:
        moving = max(ti - 0.2, 0.0)
        for i in range(n):
            z0 = 0.03 + 0.06 * i
            vx = speed if ti > 0.2 else 0.0
            rz = 0.01 * moving if i == n - 1 else 0.0
            rows.append([ti, i, 0.6 + speed * moving, 0.2, z0 + rz, 1, 0, 0, 0, vx, 0, 0, 0, 0, 0, 0, 0, 0])
    _write(run_dir / "grains.csv", "t,id,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,fx,fy,fz".split(","), rows)
    ke = np.interp(t, [0.0, 0.4, 1.3], [0.0, 20.0, 2.0])
    _write(run_dir / "energy.csv", ["t", "step", "kinetic_energy", "fluid_kinetic_energy"],
           [[ti, k, 0.0, e] for k, (ti, e) in enumerate(zip(t, ke))])
    _write(run_dir / "probes.csv", ["t", "volume_upstream"], [[ti, 0.036 - 0.01 * ti] for ti in t])


def test_headline_quantities_of_known_motions(tmp_path):
    _fake_run(tmp_path / "run")
    q = headline(tmp_path / "run")
    assert q["mean_dx_0.3s"] == pytest.approx(0.25 * 0.1e3)
    assert q["mean_dx_1.3s"] == pytest.approx(0.25 * 1.1e3)
    assert q["mean_dz_1.3s"] == pytest.approx(0.01 * 1.1e3 / 3)  # only the top one of 3 rises
    assert q["peak_mean_speed"] == pytest.approx(0.25)
    assert q["peak_mean_speed_time"] == pytest.approx(0.21)  # the first snapshot after 0.2 s
    assert q["peak_fluid_kinetic_energy"] == pytest.approx(20.0)
    assert q["fluid_kinetic_energy_0.9s"] == pytest.approx(20.0 - 18.0 * 0.5 / 0.9)
    assert q["water_upstream_1.3s"] == pytest.approx(36.0 - 13.0)
    assert q["top_grain_dx_1.3s"] == pytest.approx(275.0)
    assert q["top_grain_dz_1.3s"] == pytest.approx(11.0)
    assert q["top_grain_peak_z"] == pytest.approx(11.0)


def test_a_run_that_stopped_early_has_no_value_after_it(tmp_path):
    _fake_run(tmp_path / "run", t_end=0.5)
    q = headline(tmp_path / "run")
    assert math.isnan(q["mean_dx_0.9s"]) and math.isnan(q["fluid_kinetic_energy_1.3s"])
    assert q["mean_dx_0.3s"] == pytest.approx(25.0)


def test_verdict_compares_the_two_finest():
    assert TOLERANCE == 0.10
    rel, ok = verdict({0.02: 100.0, 0.0125: 300.0, 0.008: 105.0, 0.005: 100.0})
    assert rel == pytest.approx(0.05) and ok is True
    rel, ok = verdict({0.02: 100.0, 0.0125: 89.0})  # 11 % of the finer value
    assert rel == pytest.approx(11.0 / 89.0) and ok is False
    rel, ok = verdict({0.02: 100.0, 0.0125: float("nan"), 0.008: 95.0})  # 12.5 mm did not get there
    assert rel == pytest.approx(5.0 / 95.0) and ok is True
    assert verdict({0.02: 100.0})[1] is None
    assert verdict({0.02: 2.0, 0.01: 0.0}) == (1.0, False)


def test_a_displacement_near_zero_is_judged_against_the_grain_radius():
    """The cube pack's Z displacements of the 20 / 12.5 mm series: 0.6 mm against 3e-5 mm is a
    difference of 2e6 % of the finer value, but 1.7 % of R = 37.5 mm (both hardly moved); 4.6
    against 0.49 mm is 11 % of R: not converged. A value above R is judged against itself."""
    rel, ok = verdict({0.02: -0.633, 0.0125: 3.135e-05}, floor=37.5)
    assert rel == pytest.approx(0.633 / 37.5, rel=1e-3) and ok is True
    rel, ok = verdict({0.02: 4.598, 0.0125: 0.4862}, floor=37.5)
    assert rel == pytest.approx(4.1118 / 37.5, rel=1e-3) and ok is False
    assert verdict({0.02: 317.5, 0.0125: 286.5}, floor=37.5)[0] == pytest.approx(31.0 / 286.5)
    assert grain_radius_mm() == pytest.approx(37.5)  # the built-in dam-break-grains pack


def test_series_judges_displacements_against_the_radius_and_other_units_against_themselves(tmp_path):
    _fake_run(tmp_path / "a" / "cube", speed=0.25)
    _fake_run(tmp_path / "b" / "cube", speed=0.25)
    known = {0.02: {"cube": {"mean_dz_0.3s": 2.0, "fluid_kinetic_energy_1.3s": 2.0}}}
    rows = {r["quantity"]: r for r in series_table({0.0125: {"cube": tmp_path / "a" / "cube"}}, known, radius_mm=10.0)}
    dz = rows["mean_dz_0.3s"]  # 2 mm against 0 (the fake top grain rises from 0.2 s on): 20 % of R
    assert dz["values"][0.0125] == pytest.approx(0.1 * 10.0 / 3)
    assert dz["relative_difference"] == pytest.approx((2.0 - 1.0 / 3) / 10.0)
    ke = rows["fluid_kinetic_energy_1.3s"]  # J: against the finer value, however small
    assert ke["relative_difference"] == pytest.approx(0.0)
    write_series(tmp_path, {0.0125: {"cube": tmp_path / "a" / "cube"}}, known, radius_mm=10.0)
    assert "equivalent radius, R = 10 mm" in (tmp_path / "series.md").read_text()


def test_series_table_and_files(tmp_path):
    for dp, speed in ((0.02, 0.30), (0.0125, 0.26), (0.008, 0.25)):
        for shape in ("cube", "irregular"):
            _fake_run(tmp_path / f"dp{dp * 1e3:g}mm" / shape, speed=speed if shape == "cube" else 2 * speed)
    runs = {dp: {s: tmp_path / f"dp{dp * 1e3:g}mm" / s for s in ("cube", "irregular")} for dp in (0.02, 0.0125, 0.008)}
    rows = series_table(runs)
    dx = {r["shape"]: r for r in rows if r["quantity"] == "mean_dx_1.3s"}
    assert dx["cube"]["values"][0.008] == pytest.approx(275.0)
    assert dx["cube"]["relative_difference"] == pytest.approx(0.01 / 0.25)  # 26 against 25 cm
    assert dx["cube"]["converged"] is True
    write_series(tmp_path, runs)
    text = (tmp_path / "series.md").read_text()
    assert "| cube | mean X displacement at 1.3 s | mm | 330 | 286 | 275 | 4.0 % | converged |" in text
    assert (tmp_path / "series.png").stat().st_size > 10_000
    with open(tmp_path / "series.csv") as fh:
        table = list(csv.DictReader(fh))
    assert {r["shape"] for r in table} == {"cube", "irregular"}
    assert table[0]["dp_8mm"] != ""


def test_a_series_extended_from_an_earlier_series_json(tmp_path):
    """The coarse resolutions from an earlier series.json (their run directories gone), the new
    one from its runs: the same table as with every run at hand."""
    dirs = {dp: {s: tmp_path / "runs" / f"dp{dp * 1e3:g}mm" / s for s in ("cube", "irregular")}
            for dp in (0.02, 0.0125, 0.008)}
    for dp, speed in ((0.02, 0.30), (0.0125, 0.26), (0.008, 0.25)):
        for shape, d in dirs[dp].items():
            _fake_run(d, speed=speed if shape == "cube" else 2 * speed)
    (tmp_path / "all").mkdir()
    (tmp_path / "old").mkdir()
    (tmp_path / "new").mkdir()
    full = write_series(tmp_path / "all", dirs)
    write_series(tmp_path / "old", {dp: dirs[dp] for dp in (0.02, 0.0125)})
    known = load_series(tmp_path / "old" / "series.json")
    assert set(known) == {0.02, 0.0125} and known[0.02]["cube"]["mean_dx_1.3s"] == pytest.approx(330.0)
    merged = write_series(tmp_path / "new", {0.008: dirs[0.008]}, known)
    assert [(r["shape"], r["quantity"], r["converged"]) for r in merged] == \
        [(r["shape"], r["quantity"], r["converged"]) for r in full]
    for a, b in zip(merged, full):
        assert a["values"] == pytest.approx(b["values"], nan_ok=True), a["quantity"]
    assert (tmp_path / "new" / "series.md").read_text() == (tmp_path / "all" / "series.md").read_text()


def test_bad_dp_list_is_one_line():
    from sphidem.cli import _dp_list
    from sphidem.errors import InputError

    assert _dp_list(["0.02,0.0125", "0.008"]) == [0.02, 0.0125, 0.008]
    with pytest.raises(InputError, match="--dp.*particle spacing"):
        _dp_list(["0.02,fine"])


@pytest.mark.slow
def test_series_on_a_local_dask_cluster_gives_the_plain_tables(tmp_path):
    """Two resolutions × two packs, a few steps each: on a LocalCluster of 2 single-threaded
    workers and one after the other in this process with the same serial kernels; the same
    series and comparison tables (equal to 1e-9 relative: the workers may compile the kernels
    anew, which can group the vectorised sums differently in the last bits)."""
    pytest.importorskip("dask.distributed")
    from sphidem.study.dam_break_shapes import series

    dps = [0.05, 0.06]
    plain = series(tmp_path / "plain", dps, sets=COARSE, parallel=False)
    dask = series(tmp_path / "dask", dps, sets=COARSE, scheduler="local", workers=2)
    assert len(plain) == len(dask) > 0
    for a, b in zip(plain, dask):
        assert (a["shape"], a["quantity"]) == (b["shape"], b["quantity"])
        for dp in dps:
            assert a["values"][dp] == pytest.approx(b["values"][dp], rel=1e-9, abs=1e-12, nan_ok=True), a["quantity"]
    for dp in ("dp50mm", "dp60mm"):
        with open(tmp_path / "plain" / dp / "comparison.csv") as fa, open(tmp_path / "dask" / dp / "comparison.csv") as fb:
            ra, rb = list(csv.reader(fa)), list(csv.reader(fb))
        assert ra[0] == rb[0] and len(ra) == len(rb) > 2
        for x, y in zip(ra[1:], rb[1:]):
            assert [float(v) if v else np.nan for v in x] == pytest.approx(
                [float(v) if v else np.nan for v in y], rel=1e-9, abs=1e-12, nan_ok=True)


def test_paper_trends_on_known_motions(tmp_path):
    """Cubes at 0.30 m/s, irregular grains at 0.20 m/s, the same water: the motion rows hold,
    the energy rows differ by nothing, the grains never stop (no verdict)."""
    from sphidem.study.paper_trends import write_trends

    _fake_run(tmp_path / "cube", speed=0.30)
    _fake_run(tmp_path / "irregular", speed=0.20)
    rows = {r["quantity"].split(" (")[0].split(",")[0]: r for r in write_trends(tmp_path, 0.02)}
    assert rows["mean X displacement at 0.3 / 0.9 / 1.3 s"]["cube"] == "30 / 210 / 330"
    assert rows["mean X displacement at 0.3 / 0.9 / 1.3 s"]["holds"] is True
    assert rows["peak mean grain speed"]["holds"] is True
    assert rows["(V_irr − V_cube)/V_irr"]["irregular"] == "-0.50" and rows["(V_irr − V_cube)/V_irr"]["holds"] is True
    assert rows["X displacement stops"]["holds"] is None
    assert rows["fluid kinetic energy at impact"]["holds"] is False  # equal is not higher
    assert rows["fluid kinetic energy late"]["holds"] is True
    assert rows["water upstream of x = 0.55 m at 1.3 s"]["holds"] is False
    assert "4 of 8 trends of the paper hold at dp = 20 mm." in (tmp_path / "trends.md").read_text()
