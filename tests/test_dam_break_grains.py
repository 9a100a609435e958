"""The paper's §4 case: cube and irregular packs of equal mass and volume, settled, then run.

Tolerances: the issue asks equal mass and volume to 0.5 %. Volumes are measured here again by
sampling each grain's own level set (as the contacts see it) on a fine grid, independent of
the volume the shape carries, so a wrong scaling of the level set would show.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from sphidem.case import loader
from sphidem.case.scene import build_scene
from sphidem.dem.solver import DemSolver
from sphidem.errors import InputError
from sphidem.run import settling, simulation
from sphidem.study.dam_break_shapes import compare

COARSE = ["fluid.dp=0.05", "pack.settle_time=0.03", "output.every=0.002", "probes.every=0.002"]
R_EQ, RHO = 0.0375, 1250.0


def _levelset_volume(shape, refine: int = 3) -> float:
    """Volume of φ > 0 as the contacts see it: trilinear φ sampled at the centres of a grid
    ``refine`` times finer than the level-set grid."""
    step = shape.phi_spacing / refine
    n = (np.array(shape.phi.shape) - 1) * refine
    axes = [shape.phi_origin[a] + step * (np.arange(n[a]) + 0.5) for a in range(3)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    phi, _ = shape.phi_grad(pts)
    return float(np.count_nonzero(phi > 0.0) * step**3)


@pytest.fixture(scope="module")
def pack_runs(tmp_path_factory):
    """Both packs run for a few steps at dp = 50 mm; {shape: (case, scene, run_dir, summary)}."""
    out = tmp_path_factory.mktemp("dam-break-shapes")
    runs = {}
    for shape in ("cube", "irregular"):
        case, source, scene, run_dir = simulation.prepare("dam-break-grains", [*COARSE, f'pack.shape="{shape}"'],
                                                          out=str(out / shape))
        summary = simulation.start(case, source, scene, run_dir, max_steps=4)
        runs[shape] = (case, scene, run_dir, summary)
    return out, runs


def test_both_packs_have_equal_mass_and_volume(pack_runs):
    _, runs = pack_runs
    target_v = 18 * 4.0 / 3.0 * np.pi * R_EQ**3
    totals = {}
    for shape, (case, scene, run_dir, summary) in runs.items():
        m = scene.model
        assert m.n_grains == 18
        shapes = [m.shapes[k] for k in m.grain_shape]
        volume = sum(_levelset_volume(s) for s in shapes)
        mass = float(m.grain_mass.sum())
        assert volume == pytest.approx(target_v, rel=5e-3), shape
        assert mass == pytest.approx(RHO * target_v, rel=5e-3), shape
        totals[shape] = (volume, mass)
        assert summary["steps"] == 4 and summary["particles"]["fluid"] > 0
    assert totals["cube"][0] == pytest.approx(totals["irregular"][0], rel=5e-3)
    assert totals["cube"][1] == pytest.approx(totals["irregular"][1], rel=5e-3)
    # the irregular pack is real CT grains of several shapes, the cube pack one cube side 1.612 R_eq
    irregular = runs["irregular"][1].model
    assert len({int(k) for k in irregular.grain_shape}) > 5
    cube = runs["cube"][1].model.shapes[0]
    side = np.ptp(cube.nodes, axis=0).max()
    assert side == pytest.approx((4 * np.pi / 3) ** (1 / 3) * R_EQ, rel=0.05)  # nodes sit inside the faces


def test_run_writes_the_figure_quantities(pack_runs):
    out, runs = pack_runs
    for shape, (case, scene, run_dir, summary) in runs.items():
        assert (run_dir / "settled.npz").exists()
        assert (run_dir / "probes.csv").read_text().splitlines()[0].endswith("volume_downstream")
    # the per-run table comes at the end of a completed run; the study compares what the runs wrote
    head = compare(out)
    rows = (out / "comparison.csv").read_text().splitlines()
    assert rows[0].startswith("t,cube_mean_dx") and rows[0].endswith("velocity_difference")
    assert len(rows) > 2
    assert json.loads((out / "comparison.json").read_text()) == head
    for name in ("fig17_fluid_kinetic_energy", "fig18_mean_displacement", "fig19_top_grain", "fig20_mean_velocity",
                 "water_behind_pack", "fig13_irregular_velocity", "fig16_cube_pressure"):
        assert (out / f"{name}.png").stat().st_size > 1000
    # the fluid has not reached the pack yet: all water still upstream, 0.3 × 0.4 × 0.3 m³
    assert head["cube"]["final_water_upstream_m3"] == pytest.approx(0.036, rel=1e-9)
    # the three regions tile the tank: their volumes add up to all the water at every sample
    probes = np.genfromtxt(runs["irregular"][2] / "probes.csv", delimiter=",", names=True)
    total = probes["volume_upstream"] + probes["volume_pack"] + probes["volume_downstream"]
    np.testing.assert_allclose(total, 0.3 * 0.4 * 0.3, rtol=1e-12)


def test_cubes_settle_into_stacks_at_rest():
    """In the mould, aligned cubes drop onto the floor and onto each other: centres at (k + ½)·side."""
    case, source, base = loader.load_case("dam-break-grains", ['pack.shape="cube"', "pack.settle_time=0.5"])
    scene = build_scene(case, source, base)
    solver = DemSolver(scene.model)
    report = settling.settle(solver, scene.state, case)
    assert report["settled"] and report["kinetic_over_released"] < case.pack.settle_tolerance
    side = (4 * np.pi / 3) ** (1 / 3) * R_EQ
    z = np.sort(scene.state.x[:, 2])
    # overlap under the weight of one cube on ~100 nodes of k_n = 3e4 N/m is ~1e-6 m: 0.2 mm is generous
    assert z[:9] == pytest.approx(np.full(9, 0.5 * side), abs=2e-4)
    assert z[9:] == pytest.approx(np.full(9, 1.5 * side), abs=2e-4)
    assert np.all(scene.state.v == 0.0) and scene.state.t == 0.0
    assert scene.state.wall_ft.shape[1] == scene.model.wall_point.shape[0]  # the mould is gone


def test_settled_state_is_reused_and_checked(pack_runs, tmp_path):
    _, runs = pack_runs
    cube_dir = runs["cube"][2]
    case, source, scene, _ = simulation.prepare(
        "dam-break-grains", [*COARSE, 'pack.shape="cube"', f'pack.settled_file="{cube_dir / "settled.npz"}"'])
    assert scene.settle_report == {"loaded": str(cube_dir / "settled.npz")}
    np.testing.assert_array_equal(scene.state.x, np.load(cube_dir / "settled.npz")["x"])
    with pytest.raises(InputError, match="settled for another pack") as err:
        simulation.prepare("dam-break-grains", [*COARSE, 'pack.shape="irregular"',
                                                f'pack.settled_file="{cube_dir / "settled.npz"}"'])
    assert "settled.npz" in str(err.value)


def test_resumed_pack_run_is_bitwise(pack_runs, tmp_path):
    """Resume rebuilds the fluid around the settled grains (settled.npz), not the unsettled lattice."""
    _, runs = pack_runs
    case, source, scene, run_dir = simulation.prepare("dam-break-grains", [*COARSE, 'pack.shape="irregular"'],
                                                      out=str(tmp_path / "irregular"))
    simulation.start(case, source, scene, run_dir, max_steps=2)
    simulation.resume(run_dir, max_steps=2)
    a = np.load(run_dir / "checkpoint.npz")
    b = np.load(runs["irregular"][2] / "checkpoint.npz")
    for key in ("dem_x", "dem_q", "dem_L", "run_f_fluid_x", "run_f_fluid_rho"):
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_bad_pack_input_is_one_line():
    with pytest.raises(InputError, match="does not fit in the tank"):
        simulation.prepare("dam-break-grains", [*COARSE, "pack.center=[0.1, 0.2]"])
    with pytest.raises(InputError, match="pack.shape"):
        loader.load_case("dam-break-grains", ['pack.shape="sphere"'])


@pytest.mark.slow
def test_study_side_by_side_equals_one_after_the_other(tmp_path):
    """`study --side-by-side` (two worker processes, serial kernels) gives the same runs as the
    packs one after the other in this process (threaded kernels), then compares: grain positions
    bitwise, orientations and fluid positions to 1e-12 (m). The worker processes compile or load
    their own kernels: on a cold numba cache they differed from this process's in the last bits
    of the fluid positions (seen on a fresh clone, bitwise on a warm cache; the vectorised pair
    sums may be grouped differently by another compilation), and the orientations already
    differed in the last bits before the pair loops were vectorised (not traced yet)."""
    from sphidem.run import checkpoint
    from sphidem.study.dam_break_shapes import run_packs

    sets = [*COARSE, "case.t_end=0.004"]
    a = run_packs(tmp_path / "one-after-the-other", sets=sets)
    b = run_packs(tmp_path / "side-by-side", sets=sets, side_by_side=True)
    for shape in ("cube", "irregular"):
        assert a[shape]["status"] == b[shape]["status"] == "completed"
        assert a[shape]["steps"] == b[shape]["steps"] > 0
        sa, xa = checkpoint.load(tmp_path / "one-after-the-other" / shape)
        sb, xb = checkpoint.load(tmp_path / "side-by-side" / shape)
        assert np.array_equal(sa.x, sb.x), shape
        assert np.abs(sa.q - sb.q).max() < 1e-12, (shape, np.abs(sa.q - sb.q).max())
        assert xa["f_fluid_x"].shape == xb["f_fluid_x"].shape, shape
        assert np.abs(xa["f_fluid_x"] - xb["f_fluid_x"]).max() < 1e-12, shape
    head = compare(tmp_path / "side-by-side")
    assert set(head) >= {"cube", "irregular"}
